"""Test helpers: write a lab's recordings (TDMS, MATLAB v5 / v7.3, HDF5, Parquet, CSV) and turn an
engineering-unit virtual-tunnel campaign into one recorded in volts by two six-component balances.

Channels are written under "Group/Name"; each format spells that path its own way
(:func:`channel_name`), as a lab's acquisition would.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from tunnelid.io.campaign_writer import dumps_toml

FORMATS = ("tdms", "mat5", "mat73", "hdf5", "parquet", "csv")
SUFFIX = {"tdms": ".tdms", "mat5": ".mat", "mat73": ".mat", "hdf5": ".h5", "parquet": ".parquet", "csv": ".csv"}


def channel_name(fmt: str, group: str, name: str) -> str:
    """How the channel map names channel ``group/name`` in a file of format ``fmt``."""
    if fmt == "tdms":
        return f"{group}/{name}"
    if fmt in ("mat5", "mat73"):
        return f"{group}.{name}"
    if fmt == "hdf5":
        return f"/{group}/{name}"
    return f"{group}_{name}"


def write_recording(path: Path, fmt: str, groups: dict, *, sample_rate: float, scaled: dict | None = None,
                    time_channel: bool = True) -> None:
    """Write ``groups`` ({group: {name: array}}) in format ``fmt``.

    TDMS channels carry wf_increment / wf_start_offset; without ``time_channel`` the other formats
    still get a ``Time/t`` column (they have no waveform properties). ``scaled`` ({"Group/Name":
    (slope, intercept)}) stores those TDMS channels unscaled with NI linear scaling properties.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    n = len(next(iter(next(iter(groups.values())).values())))
    time = 0.0 + (1.0 / sample_rate) * np.arange(n)
    if fmt != "tdms" or time_channel:
        groups = {"Time": {"t": time}, **groups}
    scaled = scaled or {}
    if fmt == "tdms":
        from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

        objects = [RootObject(properties={"name": path.stem})]
        for group, channels in groups.items():
            objects.append(GroupObject(group))
            for name, values in channels.items():
                properties = {"wf_increment": 1.0 / sample_rate, "wf_start_offset": 0.0, "unit_string": "V"}
                data = np.asarray(values, dtype=float)
                if f"{group}/{name}" in scaled:
                    slope, intercept = scaled[f"{group}/{name}"]
                    data = (data - intercept) / slope
                    properties.update({"NI_Number_Of_Scales": 1, "NI_Scale[0]_Scale_Type": "Linear",
                                       "NI_Scale[0]_Linear_Slope": slope, "NI_Scale[0]_Linear_Y_Intercept": intercept,
                                       "NI_Scale[0]_Linear_Input_Source": 0xFFFFFFFF})
                objects.append(ChannelObject(group, name, data, properties=properties))
        with TdmsWriter(path) as writer:
            writer.write_segment(objects)
    elif fmt == "mat5":
        from scipy.io import savemat

        savemat(path, {group: {name: np.asarray(v, float)[:, None] for name, v in channels.items()}
                       for group, channels in groups.items()})
    elif fmt == "mat73":
        import h5py

        with h5py.File(path, "w", userblock_size=512) as handle:
            for group, channels in groups.items():
                g = handle.create_group(group)
                g.attrs["MATLAB_class"] = np.bytes_("struct")
                for name, values in channels.items():
                    d = g.create_dataset(name, data=np.asarray(values, float)[None, :])  # MATLAB's n x 1, transposed
                    d.attrs["MATLAB_class"] = np.bytes_("double")
        header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Wed Dec 16 12:00:00 2026 HDF5 schema 1.00 ."
        with open(path, "r+b") as handle:
            handle.write(header.ljust(116) + b"\x00" * 8 + b"\x00\x02IM")
    elif fmt == "hdf5":
        import h5py

        with h5py.File(path, "w") as handle:
            for group, channels in groups.items():
                for name, values in channels.items():
                    handle.create_dataset(f"/{group}/{name}", data=np.asarray(values, float))
    else:
        frame = pd.DataFrame({channel_name(fmt, g, n): np.asarray(v, float)
                              for g, channels in groups.items() for n, v in channels.items()})
        if fmt == "parquet":
            frame.to_parquet(path, index=False)
        else:
            frame.to_csv(path, index=False)


# ----------------------------------------------------------------------------- two balances in volts
#: Eccentricities of the two end balances relative to the model's reference point [m].
POSITIONS = {"left": [0.012, -0.55, -0.018], "right": [-0.009, 0.55, 0.021]}


def calibration_matrix(seed: int) -> np.ndarray:
    """A 6x6 calibration matrix [N/V, N m/V] with cross-talk (a few % off the diagonal)."""
    rng = np.random.default_rng(seed)
    diagonal = np.diag([120.0, 95.0, 210.0, 6.0, 4.5, 5.2])
    return diagonal @ (np.eye(6) + 0.04 * rng.standard_normal((6, 6)))


def balance_loads_from_campaign(frame: pd.DataFrame, side: str) -> np.ndarray:
    """The six loads one balance reads (balance axes, at its own centre) for an engineering frame.

    The canonical reference-point loads are the virtual tunnel's: lift = Fz, drag = Fx, moment =
    -My (N mm). Fy, Mx, Mz carry made-up loads so that the calibration's cross-talk matters.
    """
    fx, fz = frame[f"Fx_{side}"].to_numpy(), frame[f"Fz_{side}"].to_numpy()
    my = -1e-3 * frame[f"My_{side}"].to_numpy()
    fy = 0.3 * fz + 0.5
    mx = 0.02 * fz - 0.1 * fx
    mz = 0.01 * fx + 0.003
    force = np.vstack([fx, fy, fz])
    moment = np.vstack([mx, my, mz])
    r = np.asarray(POSITIONS[side])[:, None]
    # the balance reads M_b, and M_b + r x F is the load about the reference point
    return np.vstack([force, moment - np.cross(r, force, axis=0)])


ZERO_VOLTS = {"left": np.array([0.11, -0.05, 0.32, 0.01, -0.2, 0.07]),
              "right": np.array([-0.08, 0.04, 0.27, -0.03, 0.15, 0.02])}
ZERO_DRIFT = {"left": np.array([0.002, 0.0, -0.003, 0.001, 0.004, 0.0]),
              "right": np.array([-0.001, 0.002, 0.003, 0.0, -0.002, 0.001])}


def volts_campaign(engineering: Path, folder: Path, fmt: str, *, scaled_tdms: bool = True,
                   zeros: bool = True, drift_scale: float = 0.05, boxes: tuple | None = None) -> Path:
    """Re-record an engineering-unit virtual-tunnel campaign (LAB_CHANNELS) in volts, format ``fmt``.

    Each run gets a zero record before and after (wind-off balances, constant volts, drifting by
    ``drift_scale`` x ZERO_DRIFT); the run's volts drift linearly between the two. ``boxes``
    (two names) makes the left and right balances carry two boxes of a deck.
    """
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    settings = tomllib.loads((engineering / "campaign.toml").read_text())
    runs = pd.read_csv(engineering / "runs.csv", dtype=str, keep_default_na=False)
    matrices = {"left": calibration_matrix(1), "right": calibration_matrix(2)}
    rows = []
    for row in runs.to_dict("records"):
        frame = pd.read_csv(engineering / row["file"])
        n = len(frame)
        sample_rate = 1e3 / float(np.median(np.diff(frame["time_ms"].to_numpy())))
        motion = {c: frame[c].to_numpy() for c in frame.columns
                  if c != "time_ms" and not c.startswith(("Fx_", "Fz_", "My_"))}
        bal = {}
        fraction = np.arange(n) / (n - 1)
        before = {}
        for side, letter in (("left", "L"), ("right", "R")):
            volts = np.linalg.solve(matrices[side], balance_loads_from_campaign(frame, side))
            if zeros:
                start, end = ZERO_VOLTS[side], ZERO_VOLTS[side] + drift_scale * ZERO_DRIFT[side]
                volts = volts + start[:, None] + (end - start)[:, None] * fraction
                before[side] = (start, end)
            for k in range(6):
                bal[f"{letter}{k + 1}"] = volts[k]
        stem = Path(row["file"]).with_suffix("")
        file = str(stem) + SUFFIX[fmt]
        write_recording(folder / file, fmt, {"Motion": motion, "Bal": bal}, sample_rate=sample_rate,
                        scaled={"Bal/L1": (2.5e-4, -0.3)} if scaled_tdms else None, time_channel=False)
        out = dict(row, file=file)
        if zeros:
            for key, which in (("zero_run", 0), ("zero_run_after", 1)):
                zero_id = f"Z{which}_{row['run_id']}"
                zbal = {f"{letter}{k + 1}": np.full(200, before[side][which][k])
                        for side, letter in (("left", "L"), ("right", "R")) for k in range(6)}
                zmotion = {name: np.zeros(200) for name in motion}
                zfile = f"data/{zero_id}{SUFFIX[fmt]}"
                write_recording(folder / zfile, fmt, {"Motion": zmotion, "Bal": zbal}, sample_rate=sample_rate,
                                time_channel=False)
                rows.append({"run_id": zero_id, "kind": "zero", "file": zfile})
                out[key] = zero_id
        rows.append(out)
    name = lambda g, c: channel_name(fmt, g, c)  # noqa: E731
    kept = {signal: spec for signal, spec in settings["channels"].items()
            if signal not in ("time", "lift", "drag", "moment")}
    first = kept.get("heave", kept.get("pitch", next(iter(kept.values()))))["column"]
    channels = {"time": {"waveform": name("Motion", first)} if fmt == "tdms" else {"column": name("Time", "t"), "unit": "s"}}
    channels.update({signal: {**spec, "column": name("Motion", spec["column"])} for signal, spec in kept.items()})
    document = {k: v for k, v in settings.items() if k != "channels"}
    document["channels"] = channels
    text = dumps_toml(document)
    for side, letter in (("left", "L"), ("right", "R")):
        matrix = ",\n  ".join("[" + ", ".join(repr(float(x)) for x in line) + "]" for line in matrices[side])
        inputs = ", ".join(f'"{name("Bal", f"{letter}{k + 1}")}"' for k in range(6))
        text += (f'\n[[balances]]\nname = "{side}"\ninputs = [{inputs}]\ninput_unit = "V"\n'
                 f"calibration = [\n  {matrix}\n]\nposition_m = {POSITIONS[side]!r}\n")
        if boxes:
            text += f'box = "{boxes[0] if side == "left" else boxes[1]}"\n'
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "campaign.toml").write_text(text, encoding="utf-8")
    table = pd.DataFrame(rows).fillna("")
    table.to_csv(folder / "runs.csv", index=False)
    return folder
