"""STRUCTURE.toml and derivative-table readers, the stability pipeline and `tunnelid flutter`."""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tunnelid.aero.theory import flat_plate_flutter_derivatives
from tunnelid.cli.main import main
from tunnelid.errors import InputError, OptionError
from tunnelid.io.derivative_table import read_derivative_table
from tunnelid.io.structure import read_structure
from tunnelid.pipelines import stability

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data" / "structures"
GOOD = """chord_m = 31.0
air_density_kg_m3 = 1.22
mass_kg_per_m = 22740.0
inertia_kg_m2_per_m = 2.47e6
[[mode]]
dof = "heave"
frequency_hz = 0.100
damping_ratio = 0.003
[[mode]]
dof = "pitch"
frequency_hz = 0.278
damping_ratio = 0.003
"""


def write(tmp_path, text, name="structure.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def plate_table(path, vstar=np.linspace(5.0, 35.0, 7), drop=()):
    d = flat_plate_flutter_derivatives(vstar)
    rows = [{"run_id": f"r{i}", "mean_angle_deg": 0.0, "reduced_velocity": v, "derivative": n,
             "value": d[n][i], "std_error": 0.01}
            for n in d if n not in drop for i, v in enumerate(vstar)]
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_sample_structure_reads():
    structure, document = read_structure(SAMPLE / "iabse_storebaelt.toml")
    assert structure.chord_m == 31.0 and structure.dofs == ("heave", "pitch")
    assert structure.mode("pitch").frequency_hz == 0.278
    assert "IABSE" in document["title"]
    three, _ = read_structure(SAMPLE / "iabse_storebaelt_with_sway.toml")
    assert three.dofs == ("heave", "pitch", "sway")


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace("mass_kg_per_m = 22740.0\n", ""), "missing 'mass_kg_per_m'"),
    (lambda t: t.replace("frequency_hz = 0.278", "frequency_hz = -0.278"), r"\[\[mode\]\] 2: 'frequency_hz' must be positive"),
    (lambda t: t.replace("damping_ratio = 0.003\n[[mode]]", "damping_ratio = 0.3e1\n[[mode]]"), "damping_ratio"),
    (lambda t: t.replace('dof = "pitch"', 'dof = "roll"'), "'dof' must be one of"),
    (lambda t: t.replace('dof = "pitch"', 'dof = "heave"'), "a second 'heave' mode"),
    (lambda t: t.replace("chord_m = 31.0", 'chord_m = "31"'), "'chord_m' must be a number"),
    (lambda t: t + "span_m = 3.0\n", "unknown key"),
    (lambda t: t.replace("chord_m = 31.0", "chord_m = = 31"), "not valid TOML"),
])
def test_bad_structure_files(tmp_path, edit, message):
    path = write(tmp_path, edit(GOOD))
    with pytest.raises(InputError, match=message) as info:
        read_structure(path)
    assert "structure.toml" in str(info.value)


def test_structure_without_pitch(tmp_path):
    text = GOOD.split("[[mode]]\ndof = \"pitch\"")[0]
    with pytest.raises(InputError, match="no 'pitch' mode"):
        read_structure(write(tmp_path, text))


def test_derivative_table_rules(tmp_path):
    path = plate_table(tmp_path / "d.csv")
    table = read_derivative_table(path)
    assert table.names == ("H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4")
    frame = pd.read_csv(path)
    # V* decreasing within a derivative: error naming the line
    bad = frame.copy()
    bad.loc[2, "reduced_velocity"] = 3.0
    bad.to_csv(tmp_path / "bad.csv", index=False)
    with pytest.raises(InputError, match=r"line 4.*reduced velocity 3 follows 10"):
        read_derivative_table(tmp_path / "bad.csv")
    # repeated V* averaged with inverse-variance weights
    rep = pd.concat([frame.iloc[:1].assign(value=-1.0, std_error=0.1),
                     frame.iloc[:1].assign(value=-2.0, std_error=0.2), frame.iloc[1:]])
    rep.to_csv(tmp_path / "rep.csv", index=False)
    v, x, se = read_derivative_table(tmp_path / "rep.csv").points["H1"]
    assert x[0] == pytest.approx((-1 / 0.01 - 2 / 0.04) / (1 / 0.01 + 1 / 0.04))
    assert se[0] == pytest.approx(1 / np.sqrt(1 / 0.01 + 1 / 0.04))
    # missing required column, unknown derivative, non-number, several mean angles, wrong notation
    frame.drop(columns="value").to_csv(tmp_path / "nv.csv", index=False)
    with pytest.raises(InputError, match="lacks column"):
        read_derivative_table(tmp_path / "nv.csv")
    frame.assign(derivative=frame["derivative"].replace("A4", "A7")).to_csv(tmp_path / "a7.csv", index=False)
    with pytest.raises(InputError, match="unknown derivative 'A7'"):
        read_derivative_table(tmp_path / "a7.csv")
    odd = frame.astype({"value": object})
    odd.loc[5, "value"] = "n/a"
    odd.to_csv(tmp_path / "na.csv", index=False)
    with pytest.raises(InputError, match="line 7"):
        read_derivative_table(tmp_path / "na.csv")
    two = pd.concat([frame, frame.assign(mean_angle_deg=3.0)])
    two.to_csv(tmp_path / "two.csv", index=False)
    with pytest.raises(InputError, match="several mean angles"):
        read_derivative_table(tmp_path / "two.csv")
    assert read_derivative_table(tmp_path / "two.csv", mean_angle_deg=3.0).mean_angle_deg == 3.0
    frame.assign(notation="polimi").to_csv(tmp_path / "pm.csv", index=False)
    with pytest.raises(InputError, match="Scanlan tables only"):
        read_derivative_table(tmp_path / "pm.csv")


def test_pipeline_from_a_table(tmp_path):
    path = plate_table(tmp_path / "d.csv")
    options = stability.StabilityOptions(wind_speeds=tuple(np.linspace(5, 150, 146)))
    out = stability.run(SAMPLE / "iabse_storebaelt.toml", path, options)
    assert out.result.flutter_speed_m_s == pytest.approx(77.45, rel=0.005)
    assert any("held at the table's end values" in n for n in out.notes)
    frame = stability.stability_frame(out.result)
    assert list(frame.columns) == list(stability.STABILITY_COLUMNS)
    assert len(frame) == 146 * 2
    doc = stability.flutter_document(out)
    assert doc["critical_mode"] == "pitch" and doc["extrapolated_points"] > 0
    # a table without the derivatives the dofs need, with and without --zero-missing
    partial = plate_table(tmp_path / "p.csv", drop=("A1", "A4"))
    with pytest.raises(InputError, match=r"p\.csv.*A1, A4 are missing"):
        stability.run(SAMPLE / "iabse_storebaelt.toml", partial, options)
    zero = stability.run(SAMPLE / "iabse_storebaelt.toml", partial,
                         stability.StabilityOptions(wind_speeds=options.wind_speeds, zero_missing=True))
    assert zero.result.flutter_speed_m_s != pytest.approx(out.result.flutter_speed_m_s, rel=1e-3)
    with pytest.raises(InputError, match="P1"):
        stability.run(SAMPLE / "iabse_storebaelt_with_sway.toml", path, options)


def test_pipeline_option_errors():
    with pytest.raises(OptionError, match="needs the lift and moment slopes"):
        stability.run(SAMPLE / "iabse_storebaelt.toml", None, stability.StabilityOptions(model="quasi-steady"))
    with pytest.raises(OptionError, match="unknown derivative model"):
        stability.StabilityOptions(model="sears")
    with pytest.raises(OptionError, match="needs a derivative table"):
        stability.run(SAMPLE / "iabse_storebaelt.toml", None, stability.StabilityOptions())


def test_cli_flutter(tmp_path, capsys):
    out = tmp_path / "out"
    status = main(["flutter", "--model", "theodorsen", "--structure", str(SAMPLE / "iabse_storebaelt.toml"),
                   "-o", str(out), "--speeds", "20:120:101"])
    assert status == 0 and (out / "stability.png").exists()
    doc = json.loads((out / "flutter.json").read_text())
    assert doc["flutter_speed_m_s"] == pytest.approx(77.45, rel=0.005)
    assert "flutter at 77.4" in capsys.readouterr().out
    table = pd.read_csv(out / "stability.csv")
    assert set(table["mode"]) == {"heave", "pitch"}
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["inputs"][0]["path"].endswith("iabse_storebaelt.toml")
    # bad input: exit status 2, one line, nothing written
    bad = tmp_path / "bad"
    status = main(["flutter", "--model", "quasi-steady", "--structure", str(SAMPLE / "iabse_storebaelt.toml"),
                   "-o", str(bad)])
    assert status == 2 and not bad.exists()
    assert "needs the lift and moment slopes" in capsys.readouterr().err
    status = main(["flutter", "--model", "theodorsen", "--structure", str(SAMPLE / "iabse_storebaelt.toml"),
                   "-o", str(bad), "--speeds", "5:150"])
    assert status == 2 and "START:STOP:COUNT" in capsys.readouterr().err
    # stable over the sweep: null speed
    status = main(["flutter", "--model", "theodorsen", "--structure", str(SAMPLE / "iabse_storebaelt.toml"),
                   "-o", str(tmp_path / "low"), "--speeds", "5:40:10", "--no-figure", "-q"])
    assert json.loads((tmp_path / "low" / "flutter.json").read_text())["flutter_speed_m_s"] is None


def test_end_to_end_from_the_virtual_tunnel(tmp_path, capsys):
    """Forced-motion sample campaign (Theodorsen plate in the virtual tunnel, V* = 3-16) ->
    `tunnelid fit flutter` -> `tunnelid flutter` on the IABSE structure: within 1 % of 77.45 m/s."""
    campaign = SAMPLE.parent / "flat_plate_forced"
    derivatives = tmp_path / "fd"
    assert main(["fit", "flutter", str(campaign), "-o", str(derivatives), "-q", "--no-figure"]) == 0
    out = tmp_path / "stab"
    assert main(["flutter", str(derivatives / "flutter_derivatives.csv"), "--structure",
                 str(SAMPLE / "iabse_storebaelt.toml"), "-o", str(out), "--no-figure"]) == 0
    doc = json.loads((out / "flutter.json").read_text())
    assert doc["flutter_speed_m_s"] == pytest.approx(77.45, rel=0.01)
    assert "held at the table's end values" in capsys.readouterr().out


def test_quasi_steady_from_a_static_result(tmp_path, capsys):
    """`tunnelid fit static` output -> --static: the slopes at 0 deg feed the model."""
    static_out = tmp_path / "static"
    assert main(["fit", "static", str(SAMPLE.parent / "static_deck"), "-o", str(static_out), "-q",
                 "--no-figure"]) == 0
    from tunnelid.pipelines.stability import static_inputs_at

    inputs = static_inputs_at(static_out, mean_angle_deg=0.0)
    assert inputs.lift_slope == pytest.approx(4.4, rel=0.03)
    assert inputs.moment_slope == pytest.approx(1.2, rel=0.03)
    assert inputs.drag == pytest.approx(0.08, rel=0.02)
    out = tmp_path / "qs"
    assert main(["flutter", "--model", "theodorsen", "--static", str(static_out), "--structure",
                 str(SAMPLE / "iabse_storebaelt.toml"), "-o", str(out), "--speeds", "40:160:121",
                 "--no-figure", "-q"]) == 0
    doc = json.loads((out / "flutter.json").read_text())
    # scaled Theodorsen with K_L = 4.4, K_M = 1.2: 89.7 m/s (docs/stability.md)
    assert doc["flutter_speed_m_s"] == pytest.approx(89.7, rel=0.02)
    assert main(["flutter", "--model", "quasi-steady", "--static", str(static_out), "--lift-slope", "4",
                 "--structure", str(SAMPLE / "iabse_storebaelt.toml"), "-o", str(tmp_path / "x")]) == 2
    assert "not both" in capsys.readouterr().err
    with pytest.raises(InputError, match="outside the table"):
        static_inputs_at(static_out, mean_angle_deg=12.0)


def test_static_inputs_match_the_admittance_interpolation(tmp_path):
    """Between static angles, the stability model and the admittance chi_qs see the same coefficients."""
    import math

    from tunnelid.aero.static import interpolate_quasi_steady
    from tunnelid.io.derivative_table import read_static_curves
    from tunnelid.pipelines.stability import static_inputs_at

    static_out = tmp_path / "static"
    assert main(["fit", "static", str(SAMPLE.parent / "static_deck"), "-o", str(static_out), "-q", "--no-figure"]) == 0
    curves = read_static_curves(static_out)
    slopes = pd.read_csv(static_out / "static_slopes.csv")
    fixed = slopes[slopes["source"] == "fixed"].sort_values("mean_angle_deg")
    np.testing.assert_allclose(curves.values["CL"], fixed["CL"])
    angle = 0.5 * (fixed["mean_angle_deg"].iloc[2] + fixed["mean_angle_deg"].iloc[3])
    here = static_inputs_at(static_out, mean_angle_deg=angle)
    same = interpolate_quasi_steady(angle=math.radians(angle), angles=curves.angles, values=curves.values,
                                    slopes=curves.slopes)
    assert here == same
    # between the two neighbouring angles, and close to their mean (smooth curves)
    lo, hi = fixed["CL"].iloc[2], fixed["CL"].iloc[3]
    assert min(lo, hi) <= here.lift <= max(lo, hi)


def test_quasi_steady_flutter_below_its_validity_range_is_flagged():
    # a flat plate's slopes (K_L = 2 pi, K_M = pi / 2) on the IABSE section: flutter at a low V*
    options = stability.StabilityOptions(model="quasi-steady", lift_slope=2 * math.pi, moment_slope=math.pi / 2,
                                         wind_speeds=tuple(np.linspace(5.0, 150.0, 60)))
    out = stability.run(SAMPLE / "iabse_storebaelt.toml", None, options)
    doc = stability.flutter_document(out)
    assert doc["flutter_speed_m_s"] is not None
    flagged = any("quasi-steady validity range" in note for note in out.notes)
    assert flagged == (doc["flutter_reduced_velocity"] < stability.QUASI_STEADY_MIN_REDUCED_VELOCITY)
    assert flagged, doc
    theodorsen = stability.run(SAMPLE / "iabse_storebaelt.toml", None, replace(options, model="theodorsen"))
    assert not any("validity range" in note for note in theodorsen.notes)
