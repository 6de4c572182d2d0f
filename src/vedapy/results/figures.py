"""The tools' default figures (matplotlib), drawn with the shared panel rules (panels.py):
display units from the data, one line per mode/harmonic/history, noise shown as noise,
constrained layout so that no title or label overlaps or is clipped."""
from __future__ import annotations

import math
import textwrap

import numpy as np

from .display import format_value, noise_tolerance, unit_reference
from .panels import Line, by_direction, draw, draw_variables, variable_lines

__all__ = ["approach_figure", "single_point_figure", "force_viewer_figure",
           "force_distance_figure", "pyplot", "SWEEP_PANELS", "FM_PANELS"]

# panels of the approach figure (manual figs 7-15, 30-40), each the variables drawn in it
# and their legend entries; panels whose variables the result lacks are left out
APPROACH_PANELS = (
    (("amplitude",), ()), (("phase",), ()),
    (("amplitude_2",), ()), (("phase_2",), ()),
    (("harmonic_amplitude",), ()), (("harmonic_phase",), ()),
    (("mean_force",), ()),
    (("peak_force_repulsive", "peak_force_attractive"), ("repulsive", "attractive")),
    (("indentation",), ()), (("contact_time",), ()),
    (("dissipated_energy",), ()), (("virial",), ()),
)
# the frequency sweep's panels (manual figs 54-58): the lock-in beside the Fourier integrals
SWEEP_PANELS = (
    (("amplitude", "lockin_amplitude"), ("Fourier", "lock-in")),
    (("phase", "lockin_phase"), ("Fourier", "lock-in")),
) + APPROACH_PANELS[6:]
# the FM approach's panels (manual III I 1, fig. 72): the FM feedback, then the rest
FM_PANELS = (
    (("frequency_shift",), ()), (("drive_amplitude",), ()),
    (("lockin_amplitude",), ()), (("lockin_phase",), ()),
) + APPROACH_PANELS[6:]
HISTORY_PANELS = ("deflection", "force")


def history_panels(ds) -> list[str]:
    """The time-history variables the tools' figures draw: HISTORY_PANELS, or their
    '_history' names where a per-point variable has the name (contact-scan's deflection)."""
    out = []
    for base in HISTORY_PANELS:
        for name in (base, base + "_history"):
            if name in ds and "time" in ds[name].dims:
                out.append(name)
                break
    return out
DIRECTION_COLOURS = {"approach": {"color": "tab:blue"}, "retract": {"color": "tab:red"}}


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _grid(n: int, cols: int = 2, height: float = 2.5, width: float = 10.0):
    """A figure with n panels in `cols` columns (unused cells hidden), constrained layout."""
    plt = pyplot()
    rows = max(1, math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(width, height * rows + 0.6), squeeze=False,
                             layout="constrained")
    axes = axes.ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, axes[:n]


def _suptitle(fig, text: str, fontsize: float = 9) -> None:
    """The figure title, each line wrapped to the figure's width (never cut off)."""
    chars = max(20, int(fig.get_figwidth() * 72 / (0.55 * fontsize)))
    lines = [textwrap.fill(line, chars) for line in text.split("\n")]
    fig.suptitle("\n".join(lines), fontsize=fontsize)


def _title(ds, default: str) -> str:
    return ds.attrs.get("example") or ds.attrs.get("title") or ds.attrs.get("tool", default)


def approach_figure(ds, x_axis: str | None = None, panels=APPROACH_PANELS):
    """Amplitude, phase (and at the second drive, the harmonics), forces, indentation,
    contact time, dissipation and virial vs Z or A/A0 (manual figs 7-15), and the time
    histories (deflection, force; one line per history). `panels`: the variables of each
    panel and their legend entries (the frequency sweep's: SWEEP_PANELS)."""
    x = x_axis if x_axis in ds.variables else "z"
    # an output undefined for the model (NaN throughout: Attard's indentation) gets no panel
    panels = [(names, legends) for names, legends in panels
              if all(n in ds and np.isfinite(ds[n].values).any() for n in names)]
    hist = history_panels(ds)
    fig, axes = _grid(len(panels) + len(hist))
    for ax, (names, legends) in zip(axes, panels):
        draw_variables(ax, ds, names, x, legends=legends,
                       ylabel="peak force" if names[0] == "peak_force_repulsive" else "")
        lo, hi = ax.get_ylim()
        if names[0] == "phase" and lo < 90.0 < hi:    # attractive (> 90) / repulsive regime
            ax.axhline(90.0, color="0.6", lw=0.6, ls=":")
    for ax, name in zip(axes[len(panels):], hist):
        draw_variables(ax, ds, (name,), "time")
    _suptitle(fig, _title(ds, "AM approach"), 10)
    return fig


def single_point_figure(ds):
    """Deflection, force and gap histories, the phase-space orbit (gap rate vs gap) and,
    with several eigenmodes, the modal responses; the cycle averages in the title."""
    parts = [f"Z = {format_value(float(ds['z']), 'm')}"]
    for name, label in (("amplitude", "A"), ("phase", "phase"), ("mean_force", "mean force"),
                        ("dissipated_energy", "dissipated energy")):
        if name in ds:
            parts.append(f"{label} = {_scalar_text(ds, name)}")
    if "time" not in ds.dims:
        fig, axes = _grid(1, cols=1, height=1.2, width=8)
        axes[0].axis("off")
        axes[0].text(0.5, 0.5, "no time histories in this result (point.history_cycles = 0)",
                     ha="center", va="center", fontsize=9)
    else:
        names = [n for n in ("deflection", "force", "gap") if n in ds]
        modal = "mode_displacement" in ds and ds.sizes.get("mode", 1) > 1
        fig, axes = _grid(len(names) + 1 + modal)
        for ax, name in zip(axes, names):
            draw_variables(ax, ds, (name,), "time")
        draw(axes[len(names)], [Line(ds["gap"].values, ds["gap_rate"].values)], xunits="m",
             yunits="m/s", xlabel="tip-sample gap", ylabel="gap rate", what="phase space")
        axes[len(names)].set_title("phase space", fontsize=8)
        if modal:
            draw_variables(axes[-1], ds, ("mode_displacement",), "time")
    _suptitle(fig, ", ".join(parts))
    return fig


def _scalar_text(ds, name: str) -> str:
    """A scalar result as text in its display unit, '0 (numerical noise)' where it is."""
    value = float(ds[name])
    units = ds[name].attrs.get("units", "")
    ref, _ = unit_reference(ds, name)
    if value == 0.0 or (units not in ("", "1", "deg") and abs(value) <= noise_tolerance(ds) * ref):
        return f"0 (|value| {format_value(abs(value), units, 2)}: numerical noise)" if value else "0"
    return format_value(value, units)


def force_viewer_figure(ds):
    """Force and interaction stiffness vs gap, approach and retract in two colours (manual
    figs 68, 71); timed programs add the gap and the force vs time, and the dissipated
    energy and virial in the title."""
    timed = "time" in ds.dims
    fig, axes = _grid(4 if timed else 2, height=3.0)
    split = by_direction(ds, "gap", DIRECTION_COLOURS)
    for ax, name in zip(axes, ("force", "interaction_stiffness")):
        draw_variables(ax, ds, (name,), "gap", style=split)
        ax.axhline(0.0, color="0.7", lw=0.6, ls=":")
    if timed:
        for ax, name in zip(axes[2:], ("gap", "force")):
            lines = [s for ln in variable_lines(ds, name, "time") for s in split(ln)]
            draw(ax, lines, xunits="s", yunits=ds[name].attrs["units"], xlabel="time",
                 ylabel="tip-sample gap" if name == "gap" else "tip-sample force", legend=False, what=name)
    title = ds.attrs.get("title", "force viewer")
    extra = [f"{label} = {_scalar_text(ds, name)}" for name, label in
             (("dissipated_energy", "dissipated energy"), ("virial", "virial")) if name in ds]
    _suptitle(fig, title + ("\n" + ", ".join(extra) if extra else ""))
    return fig


SCAN_PANELS = (
    (("topography", "sample_height"), ("topography", "sample height")), (("measurement_error",), ()),
    (("amplitude", "lockin_amplitude"), ("Fourier", "lock-in")), (("phase", "lockin_phase"), ("Fourier", "lock-in")),
    (("deflection",), ()), (("deflection_error",), ()),
    # the second drive (bimodal: am-scan-advanced), absent otherwise
    (("amplitude_2", "lockin_amplitude_2"), ("Fourier", "lock-in")), (("phase_2", "lockin_phase_2"), ("Fourier", "lock-in")),
    (("mean_force",), ()),
    (("peak_force_repulsive", "peak_force_attractive"), ("repulsive", "attractive")),
    (("indentation",), ()), (("contact_time",), ()),
    (("dissipated_energy",), ()), (("virial",), ()),
)


def _dash_retrace(line: Line) -> list:
    if line.label.endswith("(retrace)"):
        line.style = {**line.style, "ls": "--"}
    return [line]


def scan_figure(ds, default_title: str = "AM scan"):
    """Topography and sample height, the measurement error, amplitude and phase (Fourier
    and lock-in; of the second drive too when there is one, manual III D) or, in contact
    mode, the deflection and its error, forces, indentation, contact time, dissipation and
    virial vs x: the panels of the variables the result has (manual III B, figs 18-24;
    III K, fig. 74); then the time histories (deflection, force vs time; one line per
    history, labelled with its x), as the approach figure draws them."""
    panels = [(names, legends) for names, legends in SCAN_PANELS        # (along x: not a history)
              if all(n in ds and "x" in ds[n].dims and np.isfinite(ds[n].values).any() for n in names)]
    hist = history_panels(ds)
    fig, axes = _grid(len(panels) + len(hist))
    for ax, name in zip(axes[len(panels):], hist):
        draw_variables(ax, ds, (name,), "time")
    for ax, (names, legends) in zip(axes, panels):
        # a recorded retrace (scan.retrace): dashed beside its trace
        back = tuple(n + "_retrace" for n in names if n != "sample_height" and n + "_retrace" in ds)
        if back:
            legends = tuple(legends or names) + tuple(f"{lg} (retrace)" for n, lg in
                                                      zip(names, legends or names) if n + "_retrace" in back)
        draw_variables(ax, ds, names + back, "x", legends=legends,
                       ylabel="peak force" if names[0].startswith("peak") else "",
                       style=_dash_retrace if back else None)
    _suptitle(fig, _title(ds, default_title), 10)
    return fig


def force_distance_figure(ds):
    """Deflection and force vs Z, approach and retract in two colours (manual figs 59-60,
    63); force vs gap and indentation vs Z beside them (figs 61-62), or, for a model that
    resolves the sample surface (Attard), its displacement under the apex (fig. 66)."""
    fig, axes = _grid(4, height=3.0)
    split = by_direction(ds, "time", DIRECTION_COLOURS)
    last = "surface_displacement" if "surface_displacement" in ds else "indentation"
    for ax, (x, name) in zip(axes, (("z", "deflection"), ("z", "force"), ("gap", "force"), ("z", last))):
        dots = (lambda ln: [Line(s.x, s.y, s.label, {**s.style, "ls": "none", "marker": ".", "ms": 2})
                            for s in split(ln)]) if x == "gap" else split
        draw_variables(ax, ds, (name,), x, style=dots)
        ax.axhline(0.0, color="0.7", lw=0.6, ls=":")
    title = ds.attrs.get("title", "force-distance")
    extra = []
    if "pull_off_force" in ds and np.isfinite(float(ds["pull_off_force"])):
        extra.append(f"pull-off force = {format_value(float(ds['pull_off_force']), 'N')}")
    if "snap_in_z" in ds and np.isfinite(float(ds["snap_in_z"])):
        extra.append(f"snap-in at Z = {format_value(float(ds['snap_in_z']), 'm', 3)}")
    _suptitle(fig, title + ("\n" + ", ".join(extra) if extra else ""))
    return fig

