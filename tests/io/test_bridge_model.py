"""The bridge model folder and the FE mode-shape export readers."""

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tunnelid.errors import InputError, OptionError
from tunnelid.pipelines.bridge_model import read_bridge_model, read_mode_shape_export

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data" / "bridge_single_span"


@pytest.fixture
def folder(tmp_path):
    target = tmp_path / "bridge"
    shutil.copytree(SAMPLE, target)
    return target


def test_sample_folder_reads_with_scanlan_signs(folder):
    model = read_bridge_model(folder)
    deck = model.deck
    assert model.mode_ids == (1, 2, 3, 4, 5)
    assert deck.x_m.size == 41 and deck.chord_m == 31.0 and deck.air_density_kg_m3 == 1.22
    shapes = pd.read_csv(folder / "shapes.csv")
    heave = shapes[shapes["mode"] == 2].sort_values("x_m")["heave"].to_numpy()
    np.testing.assert_allclose(deck.shapes[1, :, 0], -heave)         # h = -heave (Scanlan, down)
    np.testing.assert_allclose(deck.weights_m.sum(), 1600.0)
    assert deck.dofs == ("heave", "pitch", "sway")
    assert model.turbulence.spectrum == "von_karman" and model.admittance == "sears"
    assert model.static.lift_slope == pytest.approx(2 * np.pi)


def test_shuffled_rows_and_uneven_nodes_are_sorted(folder):
    shapes = pd.read_csv(folder / "shapes.csv").sample(frac=1.0, random_state=3)
    shapes.to_csv(folder / "shapes.csv", index=False)
    model = read_bridge_model(folder)
    assert np.all(np.diff(model.deck.x_m) > 0)
    assert model.node_ids == tuple(range(1, 42))


@pytest.mark.parametrize("edit, message", [
    (lambda f: pd.read_csv(f / "modes.csv").assign(damping_ratio=[0.3, 3.0, 0.3, 0.3, 0.3]).to_csv(
        f / "modes.csv", index=False), "damping_ratio must be in"),
    (lambda f: pd.read_csv(f / "shapes.csv").iloc[:-1].to_csv(f / "shapes.csv", index=False), "no row for node"),
    (lambda f: (f / "bridge.toml").write_text((f / "bridge.toml").read_text().replace("chord_m", "chord")),
     "unknown key"),
    (lambda f: (f / "bridge.toml").write_text((f / "bridge.toml").read_text().replace('"ads.csv"', '"none.csv"')),
     "not found"),
    (lambda f: (f / "bridge.toml").write_text((f / "bridge.toml").read_text().replace('"von_karman"', '"vk"')),
     "spectrum"),
])
def test_bad_folders_are_one_line_errors(folder, edit, message):
    edit(folder)
    with pytest.raises(InputError, match=message) as error:
        read_bridge_model(folder)
    assert "\n" not in str(error.value)


def test_csv_export_with_fe_axes_is_mapped(tmp_path):
    """An FE export in its own axes: Z up, Y upwind, RX with the windward edge down."""
    x = np.linspace(0, 100, 5)
    rows = [{"MODE": 1, "NODE": i + 10, "X": xi, "UZ": np.sin(np.pi * xi / 100), "UY": -0.1, "RX": -0.01}
            for i, xi in enumerate(x)]
    pd.DataFrame(rows).to_csv(tmp_path / "export.csv", index=False)
    mapping = {"x_m": "X", "heave": "UZ", "sway": "-UY", "torsion": "-RX"}
    modes, shapes = read_mode_shape_export(tmp_path / "export.csv", mapping=mapping, mode_column="MODE",
                                           node_column="NODE")
    assert modes is None
    np.testing.assert_allclose(shapes["sway"], 0.1)
    np.testing.assert_allclose(shapes["torsion"], 0.01)
    np.testing.assert_allclose(shapes["heave"], np.sin(np.pi * x / 100))
    assert list(shapes.columns) == ["mode", "node", "x_m", "heave", "sway", "torsion"]
    with pytest.raises(InputError, match="no field 'UX'"):
        read_mode_shape_export(tmp_path / "export.csv", mapping=mapping | {"heave": "UX"}, mode_column="MODE",
                               node_column="NODE")
    with pytest.raises(OptionError, match="unknown mapping"):
        read_mode_shape_export(tmp_path / "export.csv", mapping={"roll": "RX"})


def test_json_export_round_trips_into_a_folder(folder, tmp_path):
    model = read_bridge_model(folder)
    shapes = pd.read_csv(folder / "shapes.csv")
    modes = pd.read_csv(folder / "modes.csv")
    document = {"modes": [{"mode": int(m.mode), "frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio,
                           "generalized_mass": m.generalized_mass,
                           "nodes": [{"node": int(r.node), "x": r.x_m, "w": r.heave, "v": r.sway, "theta": r.torsion}
                                     for r in shapes[shapes["mode"] == m.mode].itertuples()]}
                          for m in modes.itertuples()]}
    (tmp_path / "modes.json").write_text(json.dumps(document))
    got_modes, got_shapes = read_mode_shape_export(
        tmp_path / "modes.json", mapping={"x_m": "x", "heave": "w", "sway": "v", "torsion": "theta"})
    got_modes.to_csv(folder / "modes.csv", index=False)
    got_shapes.to_csv(folder / "shapes.csv", index=False)
    again = read_bridge_model(folder)
    np.testing.assert_allclose(again.deck.shapes, model.deck.shapes)
    np.testing.assert_allclose(again.deck.generalized_mass, model.deck.generalized_mass)
