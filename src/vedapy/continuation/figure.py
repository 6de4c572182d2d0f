"""The continuation's figure: each quantity along the branch against the parameter,
stable parts solid, unstable parts dashed, folds, period doublings and grazings marked;
the branches of twice the period that start at period doublings in their own colour."""
from __future__ import annotations

import numpy as np

from ..results.figures import pyplot
from ..units import display_unit

__all__ = ["continuation_figure", "PANELS"]

PANELS = ("amplitude", "phase", "mean_force", "peak_force_repulsive", "min_gap", "floquet_modulus")
FLOQUET_TOP = 2.0
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")
MARKERS = {"fold": ("o", "fold"), "period_doubling": ("s", "period doubling"),
           "torus": ("D", "torus"), "grazing": ("|", "grazing")}


def _scaled(ds, name):
    values = np.asarray(ds[name].values, dtype=float)
    finite = values[np.isfinite(values)]
    unit, factor = display_unit(ds[name].attrs.get("units", ""), float(np.max(np.abs(finite))) if finite.size else 0.0)
    return values * factor, unit


def _runs(stable: np.ndarray):
    """(first, last, stable) index ranges of equal stability; each run is extended to the
    next run's first point, so that the drawn curve is continuous."""
    out, i = [], 0
    while i < stable.size:
        j = i
        while j + 1 < stable.size and stable[j + 1] == stable[i]:
            j += 1
        out.append((i, min(j + 1, stable.size - 1), bool(stable[i])))
        i = j + 1
    return out


def continuation_figure(ds, panels=PANELS):
    """The branch of a `vedapy continue` result (manual figs 7-8 style, with the unstable
    branch a VEDA approach cannot show)."""
    plt = pyplot()
    names = [n for n in panels if n in ds and np.isfinite(ds[n].values).any()]
    cols = 2
    rows = max(1, (len(names) + 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(10, 2.6 * rows + 0.7), squeeze=False, layout="constrained")
    axes = axes.ravel()
    for ax in axes[len(names):]:
        ax.set_visible(False)
    xname = ds.attrs.get("parameter", "z")
    x, xunit = _scaled(ds, xname)
    stable = ds["stable"].values.astype(bool)
    branch = ds["branch"].values if "branch" in ds else np.zeros(x.size, dtype=int)
    periods = ds["orbit_periods"].values if "orbit_periods" in ds else np.ones(x.size, dtype=int)
    for ax, name in zip(axes, names):
        y, unit = _scaled(ds, name)
        for k in np.unique(branch):
            idx = np.flatnonzero(branch == k)
            # (a colour per orbit period: the pieces of one branch past a discontinuity alike)
            colour = COLOURS[int(np.log2(max(1, int(periods[idx[0]])))) % len(COLOURS)]
            what = "" if periods[idx[0]] == 1 else f", period {int(periods[idx[0]])}"
            for a, b, st in _runs(stable[idx]):
                sel = idx[a:b + 1]
                ax.plot(x[sel], y[sel], color=colour, lw=1.3, ls="-" if st else "--",
                        label=("stable" if st else "unstable") + what)
        for flag, (marker, label) in MARKERS.items():
            if flag in ds and ds[flag].values.any():
                k = ds[flag].values.astype(bool)
                ax.plot(x[k], y[k], marker, color="k", ms=6, mfc="none", ls="none", label=label)
        if name == "floquet_modulus":
            ax.axhline(1.0, color="0.6", lw=0.6, ls=":")
            if np.nanmax(y) > FLOQUET_TOP:       # (far unstable orbits would hide the crossings)
                ax.set_ylim(top=FLOQUET_TOP)
                ax.set_title(f"clipped at {FLOQUET_TOP:g}", fontsize=7, loc="right")
        if name == "phase" and np.nanmin(y) < 90.0 < np.nanmax(y):
            ax.axhline(90.0, color="0.6", lw=0.6, ls=":")
        ax.set_xlabel(f"{xname} [{xunit}]" if xunit else xname)
        label = name.replace("_", " ")
        ax.set_ylabel(f"{label} [{unit}]" if unit else label)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    axes[0].legend(seen.values(), seen.keys(), fontsize=7, loc="best")
    title = ds.attrs.get("example") or ds.attrs.get("title", "continuation")
    status = ds.attrs.get("continuation_status", "")
    fig.suptitle(title + ("" if status == "complete" else f"\n{status}"), fontsize=9)
    return fig
