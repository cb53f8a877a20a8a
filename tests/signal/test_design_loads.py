"""Design-load statistics against analytical truth: rainflow, DEL, Gumbel extremes."""

import numpy as np
import pytest
from scipy import integrate, stats

from tunnelid.signal.design_loads import design_load_statistics
from tunnelid.signal.extremes import EULER_GAMMA, fit_gumbel
from tunnelid.signal.fatigue import damage_equivalent_load, rainflow_cycles


def test_rainflow_counts_the_astm_e1049_example_as_counted_by_hand():
    # ASTM E1049-85 (2017) Fig. 6 / Table 4: the history -2, 1, -3, 5, -1, 3, -4, 4, -2
    # counted by hand (§5.4.4, residue as half cycles): ranges 3:0.5, 4:1.5, 6:0.5, 8:1.0, 9:0.5
    history = np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2], dtype=float)
    # samples between the reversals and a plateau must not change the count
    dense = np.concatenate([np.linspace(a, b, 7)[:-1] for a, b in zip(history[:-1], history[1:])] + [history[-1:]])
    dense = np.insert(dense, 10, dense[10])
    for series in (history, dense):
        cycles = rainflow_cycles(series)
        counted = {}
        for r, c in zip(np.round(cycles.ranges, 9), cycles.counts):
            counted[r] = counted.get(r, 0.0) + c
        assert counted == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}


@pytest.mark.parametrize("m", [3.0, 5.0, 10.0])
def test_the_del_of_a_pure_sine_at_its_own_frequency_is_its_range(m):
    amplitude, frequency, cycles = 2.5, 0.7, 40
    t = np.arange(cycles * 20 + 1) / (20 * frequency)       # samples on every peak and trough
    x = 1.3 + amplitude * np.cos(2 * np.pi * frequency * t)
    result = damage_equivalent_load(rainflow_cycles(x), m, equivalent_cycles=frequency * t[-1])
    assert result == pytest.approx(2 * amplitude, rel=1e-12)
    # the same damage spread over 1 Hz cycles: DEL scales as (f / f_eq)^(1/m)
    at_1hz = damage_equivalent_load(rainflow_cycles(x), m, equivalent_cycles=1.0 * t[-1])
    assert at_1hz == pytest.approx(2 * amplitude * frequency ** (1 / m), rel=1e-12)


def test_a_gumbel_fit_recovers_a_gumbel_sample_and_the_expected_maximum_of_gaussian_records():
    rng = np.random.default_rng(7)
    sample = stats.gumbel_r.rvs(loc=2.0, scale=0.5, size=4000, random_state=rng)
    fit = fit_gumbel(sample)
    assert fit.location == pytest.approx(2.0, abs=4 * 0.5 * 1.0 / np.sqrt(4000) * 1.1)
    assert fit.scale == pytest.approx(0.5, abs=4 * 0.5 * 0.78 / np.sqrt(4000))
    assert fit.expected == pytest.approx(fit.location + EULER_GAMMA * fit.scale)
    assert fit.quantile(np.exp(-1)) == pytest.approx(fit.location)
    # maxima of 500 seeds of 1000 independent standard normal samples: the exact expected maximum
    # E[max] = ∫ x n φ(x) Φ(x)^(n-1) dx; its sample mean has a standard error ~0.43/sqrt(500) = 0.02
    n = 1000
    exact, _ = integrate.quad(lambda x: x * n * stats.norm.pdf(x) * stats.norm.cdf(x) ** (n - 1), -10, 10)
    maxima = rng.standard_normal((500, n)).max(axis=1)
    assert fit_gumbel(maxima).expected == pytest.approx(exact, abs=0.06)   # 3 standard errors
    with pytest.raises(ValueError, match="two"):
        fit_gumbel([1.0])


def test_design_statistics_pool_the_seeds_and_add_their_damage():
    f, t = 0.5, np.arange(0, 200.0 + 1e-9, 0.05)           # 100 whole cycles, peaks on samples
    a = 1.0 * np.cos(2 * np.pi * f * t)
    b = 3.0 * np.cos(2 * np.pi * f * t)
    s = design_load_statistics([a, b], duration_s=t[-1], percentiles=(50.0,), wohler_exponents=(3.0, 4.0),
                               equivalent_frequency_hz=f)
    assert s.mean == pytest.approx(np.concatenate([a, b]).mean()) and s.maximum == 3.0 and s.minimum == -3.0
    assert s.std == pytest.approx(np.sqrt((1 + 9) / 4), rel=1e-3)       # pooled variance of two cosines
    for m in (3.0, 4.0):
        assert s.dels[m] == pytest.approx((((2.0) ** m + (6.0) ** m) / 2) ** (1 / m), rel=1e-12)
    assert s.seeds == 2 and s.equivalent_cycles == pytest.approx(2 * f * t[-1])
    single = design_load_statistics([a], duration_s=t[-1])
    assert np.isnan(single.expected_max)                                 # no extreme fit from one seed
    with pytest.raises(ValueError, match="percentiles"):
        design_load_statistics([a], duration_s=1.0, percentiles=(100.0,))
