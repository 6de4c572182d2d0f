"""Figures of images (results on (y, x), tools.raster): one panel per channel, a colour
bar each, lengths in nm (or the display unit the data call for), trace and retrace side by
side.

The image is drawn as Gwyddion and the map files show it: row 0 (the smallest y, the first
line scanned) at the top, x to the right, each pixel centred on its (x, y).
"""
from __future__ import annotations

import numpy as np

from .display import axis_label, scale_for

__all__ = ["IMAGE_CHANNELS", "CONTACT_CHANNELS", "RETRACE", "is_image", "image_variables",
           "image_channels", "image_figure"]

# the channels drawn and exported by default (those a result has), as AFM users look at
# them: AM mode's, and contact mode's (no drive: the controller's error is the deflection's)
IMAGE_CHANNELS = ("topography", "measurement_error", "amplitude_error", "lockin_amplitude",
                  "lockin_phase", "dissipated_energy")
CONTACT_CHANNELS = ("topography", "measurement_error", "deflection_error", "mean_force")
RETRACE = "_retrace"
SIGNED = ("measurement_error", "amplitude_error", "deflection_error")   # a diverging map about 0


def image_channels(ds) -> tuple:
    """The default channels of `ds`: contact mode's where its controller's error is the
    deflection's (a contact scan), else the AM ones."""
    return CONTACT_CHANNELS if "deflection_error" in ds else IMAGE_CHANNELS


def is_image(ds) -> bool:
    """Whether `ds` holds images: variables on (y, x)."""
    return "y" in ds.dims and "x" in ds.dims and any(
        v.dims == ("y", "x") for v in ds.data_vars.values())


def image_variables(ds) -> list[str]:
    """The names of the 2-D (y, x) variables of `ds` (retraces included)."""
    return [n for n, v in ds.data_vars.items() if v.dims == ("y", "x") and v.dtype.kind in "fiu"]


def _extent(ds, xs, ys):
    """(left, right, bottom, top) of the pixels in display units, row 0 at the top."""
    x, y = ds["x"].values, ds["y"].values
    dx = float(x[1] - x[0]) if x.size > 1 else float(ds.attrs.get("size_x_m", 1e-9))
    dy = float(y[1] - y[0]) if y.size > 1 else float(ds.attrs.get("size_y_m", 2 * y[0]))
    return (xs.factor * (x[0] - dx / 2), xs.factor * (x[-1] + dx / 2),
            ys.factor * (y[-1] + dy / 2), ys.factor * (y[0] - dy / 2))


def _draw(fig, ax, ds, name: str, title: str, together=()) -> None:
    """One channel; `together`: the channels drawn beside it (its retrace), which share
    its display unit and colour limits so that the two can be compared."""
    var = ds[name]
    data = np.asarray(var.values, dtype=float)
    units = var.attrs.get("units", "")
    values = np.concatenate([np.asarray(ds[n].values, dtype=float).ravel() for n in (name, *together)])
    finite = values[np.isfinite(values)]
    zs = scale_for(units, [finite] if finite.size else [np.zeros(1)])
    xs = scale_for("m", [ds["x"].values])
    ys = xs       # one length unit on both axes: pixels stay square
    style = {"cmap": "afmhot" if name.startswith("topography") else "viridis"}
    if finite.size:
        style.update(vmin=float(finite.min()) * zs.factor, vmax=float(finite.max()) * zs.factor)
    if name.removesuffix(RETRACE) in SIGNED and finite.size:   # an error: 0 mid-way on a diverging map
        top = float(np.max(np.abs(finite))) * zs.factor or 1.0
        style = {"cmap": "RdBu_r", "vmin": -top, "vmax": top}
    im = ax.imshow(data * zs.factor, origin="upper", extent=_extent(ds, xs, ys), interpolation="nearest",
                   aspect="equal", **style)
    ax.set_xlabel(xs.label("x"))
    ax.set_ylabel(ys.label("y"))
    ax.set_title(title, fontsize=9)
    bar = fig.colorbar(im, ax=ax, shrink=0.9)
    bar.set_label(zs.label(axis_label(name.removesuffix(RETRACE))), fontsize=8)


def image_figure(ds, variables=None, label: str = ""):
    """Images of `ds` (`variables`, default the image_channels(ds) that it has), a row per
    channel, trace and (if recorded) retrace in two columns with one colour scale; by
    default also the time histories (deflection, force vs time), as a line's figure."""
    from .figures import _suptitle, _title, pyplot
    available = image_variables(ds)
    if variables:
        bad = [v for v in variables if v not in available]
        if bad:
            raise ValueError(f"{label + ': ' if label else ''}{bad[0]!r} is not an image of this result; "
                             f"images: {', '.join(available)}")
        names = list(variables)
    else:
        names = [n for n in image_channels(ds) if n in available and np.isfinite(ds[n].values).any()]
        if not names:
            names = [n for n in available if not n.endswith(RETRACE)][:4]
    # a channel's retrace beside it (unless it is named on its own)
    pairs = [(n, n + RETRACE if (not n.endswith(RETRACE) and n + RETRACE in available
                                 and n + RETRACE not in names) else None) for n in names]
    # panels: a channel and its retrace side by side; without retraces, two channels a row
    panels = []
    for trace, retrace in pairs:
        if retrace:
            panels += [(trace, f"{trace}: trace", (retrace,)), (retrace, f"{trace}: retrace", (trace,))]
        elif any(r for _, r in pairs):
            panels += [(trace, trace, ()), None]       # (a row of its own: the columns stay aligned)
        else:
            panels.append((trace, trace, ()))
    from .figures import history_panels
    from .panels import draw_variables
    hist = history_panels(ds) if not variables else []      # the time histories, as a line's figure
    panels += [("time", name, ()) for name in hist]
    cols = 2 if len(panels) > 1 else 1
    rows = -(-len(panels) // cols)
    plt = pyplot()
    x, y = ds["x"].values, ds["y"].values
    width = float(ds.attrs.get("size_x_m", np.ptp(x) or 1.0))
    height = float(ds.attrs.get("size_y_m", np.ptp(y) or width))
    aspect = min(3.0, max(1 / 3, height / width))       # a panel's height / width
    fig, axes = plt.subplots(rows, cols, figsize=(4.8 * cols, (3.4 * aspect + 0.9) * rows + 0.5),
                             squeeze=False, layout="constrained")
    axes = axes.ravel()
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    for ax, panel in zip(axes, panels):
        if panel is None:
            ax.set_visible(False)
            continue
        name, title, together = panel
        if name == "time":          # a time history: one legend, below the first panel
            first = panel is next(p for p in panels if p and p[0] == "time")
            draw_variables(ax, ds, (title,), "time", legend=False)
            if first:
                ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.22))
        else:
            _draw(fig, ax, ds, name, title, together)
    _suptitle(fig, (label + ": " if label else "") + _title(ds, "image"), 10)
    return fig
