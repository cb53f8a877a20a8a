"""Figure of the 18 flutter derivatives against reduced velocity, with a reference (e.g. Theodorsen's flat plate)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_flutter_derivatives"]


def plot_flutter_derivatives(frame, *, theory=None, theory_label: str = "Theodorsen flat plate",
                             title: str | None = None):
    """A 3 x 6 grid (H, P, A rows; derivatives 1-6 columns) with 2-sigma error bars.

    Parameters
    ----------
    frame : pandas.DataFrame
        The tidy table (``reduced_velocity, derivative, value, std_error``; ``mean_angle_deg``
        when present separates the markers).
    theory : callable, optional
        Reference curves: reduced-velocity array -> {derivative name: values}, drawn as grey lines
        (zero for the derivatives it lacks), e.g.
        :func:`tunnelid.aero.theory.flat_plate_flutter_derivatives` (what ``tunnelid fit flutter``
        draws). None: no reference.
    theory_label : str, optional
        Legend label of the reference curves.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    # No backend switch here: it would replace a notebook's inline backend (no figures shown).
    # The command line chooses Agg itself (cli.main).
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 6, figsize=(17, 8.5), sharex=True, constrained_layout=True)
    vmax = float(frame["reduced_velocity"].max()) if len(frame) else 20.0
    vmin = float(frame["reduced_velocity"].min()) if len(frame) else 1.0
    grid = np.linspace(max(0.5, 0.8 * vmin), 1.1 * vmax, 200)
    plate = theory(grid) if theory is not None else {}
    angles = sorted(frame["mean_angle_deg"].unique()) if "mean_angle_deg" in frame else [None]
    for row, letter in enumerate("HPA"):
        for col in range(6):
            name = f"{letter}{col + 1}"
            ax = axes[row, col]
            if theory is not None:
                ax.plot(grid, plate.get(name, np.zeros_like(grid)), color="0.5", lw=1.2,
                        label=theory_label)
            for angle in angles:
                subset = frame[frame["derivative"] == name]
                if angle is not None:
                    subset = subset[subset["mean_angle_deg"] == angle]
                if len(subset) == 0:
                    continue
                ax.errorbar(subset["reduced_velocity"], subset["value"], yerr=2 * subset["std_error"],
                            fmt="o", ms=4, capsize=2,
                            label=f"measured, {angle:g}°" if angle is not None else "measured")
            ax.set_title(name)
            ax.axhline(0, color="0.85", lw=0.8, zorder=0)
            if row == 2:
                ax.set_xlabel("V* = U/(fB)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize=9)
    fig.suptitle(title or "Flutter derivatives (Scanlan), error bars ±2 standard errors")
    return fig
