"""Default figures of the tools and the overlay plot of ``vedapy plot`` (matplotlib)."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["approach_figure", "overlay_figure", "DISPLAY_UNITS", "display"]

# SI unit -> (display unit, factor) used for plot labels
DISPLAY_UNITS = {"m": ("nm", 1e9), "N": ("nN", 1e9), "s": ("us", 1e6), "J": ("eV", 1 / 1.602176634e-19),
                 "W": ("pW", 1e12), "m/s": ("um/s", 1e6), "deg": ("deg", 1.0), "1": ("", 1.0),
                 "Hz": ("kHz", 1e-3)}


def display(var):
    """(values in display units, axis label) of a Dataset variable."""
    units = var.attrs.get("units", "")
    unit, factor = DISPLAY_UNITS.get(units, (units, 1.0))
    label = var.attrs.get("long_name", var.name)
    return np.asarray(var.values) * factor, f"{label} [{unit}]" if unit else label


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def approach_figure(ds, x_axis: str | None = None):
    """Amplitude, phase, forces, indentation, contact time, dissipation vs Z (manual figs 7-15)."""
    plt = _pyplot()
    dim = "z"
    # an output that is undefined for the model (NaN throughout: Attard's indentation) gets no panel
    names = [n for n in ("amplitude", "phase", "mean_force", "peak_force_repulsive", "indentation",
                         "contact_time", "dissipated_energy", "virial")
             if n in ds and np.isfinite(ds[n].values).any()]
    has_hist = "force" in ds and "time" in ds.dims
    n = len(names) + (2 if has_hist else 0)
    cols = 2
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(10, 2.6 * rows), squeeze=False)
    axes = axes.ravel()
    xvar = ds["amplitude_ratio"] if x_axis == "amplitude_ratio" else ds[dim]
    x, xlabel = display(xvar)
    for ax, name in zip(axes, names):
        y, ylabel = display(ds[name])
        ax.plot(x, y, lw=1.2)
        if name == "peak_force_repulsive" and "peak_force_attractive" in ds:
            y2, _ = display(ds["peak_force_attractive"])
            ax.plot(x, y2, lw=1.2)
            ax.legend(["repulsive", "attractive"], fontsize=7)
            ylabel = "peak force [nN]"
        if name == "phase":
            ax.axhline(90.0, color="0.6", lw=0.6, ls=":")
        ax.set_ylabel(ylabel, fontsize=8)
        ax.set_xlabel(xlabel, fontsize=8)
        ax.tick_params(labelsize=7)
    k = len(names)
    if has_hist:
        t = ds["time"].values * 1e6
        for j in range(ds.sizes["history"]):
            label = f"A/A0={float(ds['history_amplitude_ratio'][j]):.3g}"
            asked = float(ds["history_requested_ratio"][j]) if "history_requested_ratio" in ds else math.nan
            if math.isfinite(asked):
                label += f" (asked {asked:g})"
            axes[k].plot(t, ds["deflection"].values[j] * 1e9, lw=0.8, label=label)
            axes[k + 1].plot(t, ds["force"].values[j] * 1e9, lw=0.8, label=label)
        axes[k].set_ylabel("deflection [nm]", fontsize=8)
        axes[k + 1].set_ylabel("tip-sample force [nN]", fontsize=8)
        for ax in axes[k:k + 2]:
            ax.set_xlabel("time [us]", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.legend(fontsize=7)
        k += 2
    for ax in axes[k:]:
        ax.axis("off")
    fig.suptitle(ds.attrs.get("title", ds.attrs.get("tool", "")), fontsize=10)
    fig.tight_layout()
    return fig


def overlay_figure(datasets, labels, variables):
    """Overlay `variables` of several results against their first dimension (VEDA's "All")."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(variables), 1, figsize=(7, 2.8 * len(variables)), squeeze=False)
    for ax, name in zip(axes[:, 0], variables):
        for ds, label in zip(datasets, labels):
            if name not in ds:
                continue
            var = ds[name]
            xname = var.dims[-1]
            x, xlabel = display(ds[xname])
            y, ylabel = display(var)
            if y.ndim > 1:
                y = y.reshape(-1, y.shape[-1])[0]
            ax.plot(x, y, lw=1.1, label=label)
            ax.set_xlabel(xlabel, fontsize=8)
            ax.set_ylabel(ylabel, fontsize=8)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def single_point_figure(ds):
    """Deflection, force and gap histories, and the phase-space orbit of one operating point."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10, 6))
    if "time" in ds.dims:
        t = ds["time"].values * 1e6
        for ax, name in zip(axes.ravel()[:3], ("deflection", "force", "gap")):
            y, label = display(ds[name])
            ax.plot(t, y, lw=0.9)
            ax.set_xlabel("time [us]", fontsize=8)
            ax.set_ylabel(label, fontsize=8)
        gap, _ = display(ds["gap"])
        rate, _ = display(ds["gap_rate"])
        axes[1, 1].plot(gap, rate, lw=0.8)
        axes[1, 1].set_xlabel("gap [nm]", fontsize=8)
        axes[1, 1].set_ylabel("gap rate [um/s]", fontsize=8)
    text = (f"Z = {float(ds['z']) * 1e9:.3g} nm, A = {float(ds['amplitude']) * 1e9:.4g} nm, "
            f"phase = {float(ds['phase']):.4g} deg, mean force = {float(ds['mean_force']) * 1e9:.4g} nN")
    fig.suptitle(text, fontsize=9)
    fig.tight_layout()
    return fig


def force_viewer_figure(ds):
    """Force and interaction stiffness vs gap, approach and retract in two colours (manual
    figs 68, 71); timed programs add the gap and the force vs time."""
    plt = _pyplot()
    timed = "time" in ds.dims
    fig, axes = plt.subplots(2 if timed else 1, 2, figsize=(10, 6.4 if timed else 3.4), squeeze=False)
    gap = ds["gap"].values * 1e9
    direction = np.asarray(ds["direction"].values).astype(str)
    colours = {"approach": "tab:blue", "retract": "tab:red"}
    for ax, name in zip(axes[0], ("force", "interaction_stiffness")):
        y, ylabel = display(ds[name])
        if name == "interaction_stiffness":
            ylabel = "interaction stiffness k_int = -dF/dd [N/m = nN/nm]"
        for label in ("approach", "retract"):
            sel = direction == label
            if sel.any():
                ax.plot(gap[sel], y[sel], lw=1.2, color=colours[label], label=label)
        ax.axhline(0.0, color="0.7", lw=0.6, ls=":")
        ax.set_xlabel("tip-sample gap [nm]", fontsize=8)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    if timed:
        t = ds["time"].values * 1e6
        for ax, (name, y) in zip(axes[1], (("tip-sample gap [nm]", gap),
                                           ("tip-sample force [nN]", ds["force"].values * 1e9))):
            for label in ("approach", "retract"):
                sel = direction == label
                if sel.any():
                    ax.plot(t[sel], y[sel], lw=1.2, color=colours[label])
            ax.set_xlabel("time [us]", fontsize=8)
            ax.set_ylabel(name, fontsize=8)
            ax.tick_params(labelsize=7)
    title = ds.attrs.get("title", "force viewer")
    if "dissipated_energy" in ds:
        ev = 1.602176634e-19
        title += (f"   dissipated energy = {float(ds['dissipated_energy']) / ev:.4g} eV, "
                  f"virial = {float(ds['virial']) / ev:.4g} eV")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def force_distance_figure(ds):
    """Deflection and force vs Z, approach and retract in two colours (manual figs 59-60,
    63); force vs gap and indentation vs Z beside them (figs 61-62), or, for a model that
    resolves the sample surface (Attard), its displacement under the apex (fig. 66)."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.4))
    z = ds["z"].values * 1e9
    direction = np.asarray(ds["direction"].values).astype(str)
    colours = {"approach": "tab:blue", "retract": "tab:red"}
    last = "surface_displacement" if "surface_displacement" in ds else "indentation"
    panels = (("z", "deflection"), ("z", "force"), ("gap", "force"), ("z", last))
    for ax, (xname, yname) in zip(axes.ravel(), panels):
        x, xlabel = (z, "Z distance [nm]") if xname == "z" else display(ds[xname])
        y, ylabel = display(ds[yname])
        ylabel = {"deflection": "observed deflection [nm]", "force": "tip-sample force [nN]",
                  "indentation": "indentation [nm]",
                  "surface_displacement": "sample surface under the apex u(0) [nm]"}.get(yname, ylabel)
        style = dict(ls="none", marker=".", ms=2) if xname == "gap" else dict(lw=1.1)
        for label in ("approach", "retract"):
            sel = direction == label
            if sel.any():
                ax.plot(x[sel], y[sel], color=colours[label], label=label, **style)
        ax.axhline(0.0, color="0.7", lw=0.6, ls=":")
        ax.set_xlabel(xlabel if xname == "z" else "tip-sample gap [nm]", fontsize=8)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    title = ds.attrs.get("title", "force-distance")
    if "pull_off_force" in ds and np.isfinite(float(ds["pull_off_force"])):
        title += f"   pull-off force = {float(ds['pull_off_force']) * 1e9:.4g} nN"
    if "snap_in_z" in ds and np.isfinite(float(ds["snap_in_z"])):
        title += f", snap-in at Z = {float(ds['snap_in_z']) * 1e9:.3g} nm"
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig
