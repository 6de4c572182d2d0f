"""Interactive (Bokeh) figures of results, drawn by the rules of the static figures.

What is drawn against what, the curves of one variable (per mode, harmonic, history,
approach and retract), their labels and the display units all come from
``vedapy.results`` (panels.variable_lines, resolve_x, by_direction; display.scale_for)
and from what each tool declares (tools.plot_defaults); this module only turns those
curves into Bokeh figures with zoom, hover and a legend that hides a curve when clicked.
"""
from __future__ import annotations

import numpy as np

from ..results.display import axis_label, scale_for
from ..results.figures import history_panels
from ..results.images import image_channels, image_variables, is_image
from ..results.panels import by_direction, resolve_x, variable_lines
from ..tools import plot_defaults

__all__ = ["curve_figure", "result_figures", "overlay_figures", "image_figures", "plottable",
           "PALETTE"]

PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")
DASHES = {"-": "solid", "--": "dashed", ":": "dotted", "-.": "dashdot", "none": "solid"}
WIDTH, HEIGHT = 520, 300


def _figure(title: str, xlabel: str, ylabel: str):
    from bokeh.models import HoverTool
    from bokeh.plotting import figure
    fig = figure(title=title, x_axis_label=xlabel, y_axis_label=ylabel, width=WIDTH, height=HEIGHT,
                 tools="pan,box_zoom,wheel_zoom,reset,save", active_drag="box_zoom",
                 sizing_mode="stretch_width")
    fig.add_tools(HoverTool(tooltips=[("curve", "@label"), ("x", "@x{0.[0000]}"), ("y", "@y{0.[0000]}")]))
    fig.title.text_font_size = "11pt"
    return fig


def _units(ds, name: str) -> str:
    return ds[name].attrs.get("units", "") if name in ds.variables else ""


def curve_figure(runs, name: str, x: str | None, highlight: int | None = None):
    """One panel: variable `name` of each (dataset, label) in `runs` against `x`; the run
    `highlight` drawn bold and the others faint (the "All" view's selector)."""
    from bokeh.models import ColumnDataSource
    lines, xunits, yunits = [], "", ""
    several = len(runs) > 1
    for k, (ds, label) in enumerate(runs):
        if name not in ds:
            continue
        xn = resolve_x(ds, name, x)
        split = by_direction(ds, xn)
        for ln in variable_lines(ds, name, xn, label=label if several else ""):
            colour = PALETTE[(k if several else ln.index) % len(PALETTE)]
            for part in (split(ln) if split else [ln]):
                lines.append((k, part, colour))
        xunits, yunits = _units(ds, xn), _units(ds, name)
        xlabel = axis_label(xn)
    if not lines:
        return None
    xs = scale_for(xunits, [ln.x for _, ln, _ in lines])
    ys = scale_for(yunits, [ln.y for _, ln, _ in lines])
    first = next(ds for ds, _ in runs if name in ds)
    fig = _figure(first[name].attrs.get("long_name", "") or axis_label(name), xs.label(xlabel),
                  ys.label(axis_label(name)))
    for k, ln, colour in lines:
        keep = np.isfinite(ln.x) & np.isfinite(ln.y)
        src = ColumnDataSource(dict(x=ln.x[keep] * xs.factor, y=ln.y[keep] * ys.factor,
                                    label=[ln.label or name] * int(keep.sum())))
        faint = highlight is not None and k != highlight
        style = dict(color=colour, line_width=3.0 if highlight == k else 1.6,
                     line_alpha=0.25 if faint else 1.0, line_dash=DASHES.get(ln.style.get("ls", "-"), "solid"))
        legend = {"legend_label": ln.label} if ln.label else {}
        if len(ln.x) == 1 or ln.style.get("ls") == "none":
            fig.scatter("x", "y", source=src, size=6, color=colour, alpha=0.25 if faint else 1.0, **legend)
        else:
            fig.line("x", "y", source=src, **style, **legend)
    if fig.legend:
        fig.legend.click_policy = "hide"
        fig.legend.label_text_font_size = "8pt"
        fig.legend.location = "top_left"
        fig.legend.background_fill_alpha = 0.6
    return fig


def plottable(ds) -> list[str]:
    """The variables of `ds` that can be drawn as curves (numeric, not images)."""
    return [n for n, v in ds.data_vars.items() if v.dtype.kind in "fiu" and v.ndim >= 1
            and v.dims != ("y", "x")]


def result_figures(ds, variables=None) -> list:
    """The panels of one result: its tool's variables against its x (tools.plot_defaults,
    or `variables`), then the time histories against time; images as heat maps."""
    if is_image(ds) and not variables:
        return image_figures(ds)
    names, x = plot_defaults(ds)
    names = list(variables) if variables else [n for n in names if n in ds]
    figs = [curve_figure([(ds, "")], n, x) for n in names]
    if not variables:
        figs += [curve_figure([(ds, "")], n, "time") for n in history_panels(ds)]
    return [f for f in figs if f is not None]


def overlay_figures(runs, variables=None, highlight: int | None = None) -> list:
    """VEDA's "All" view: each variable of the runs' tools (or `variables`) with one line
    per run, the run `highlight` bold."""
    if not runs:
        return []
    names = list(variables or [])
    if not names:
        for ds, _ in runs:
            names += [n for n in plot_defaults(ds)[0] if n in ds and n not in names]
    x = plot_defaults(runs[0][0])[1]
    figs = [curve_figure(runs, n, x, highlight) for n in names]
    return [f for f in figs if f is not None]


def image_figures(ds, channels=None) -> list:
    """Heat maps of an image result (y, x): its default channels (results.images), x and y
    in display units, a colour bar each."""
    from bokeh.models import ColorBar, LinearColorMapper
    from bokeh.plotting import figure
    have = image_variables(ds)
    names = [c for c in (channels or image_channels(ds)) if c in have] or have[:4]
    xs = ys = scale_for("m", [ds["x"].values, ds["y"].values])   # one length unit: square pixels
    x, y = ds["x"].values, ds["y"].values
    dx = float(x[1] - x[0]) if x.size > 1 else float(ds.attrs.get("size_x_m", 1e-9))
    dy = float(y[1] - y[0]) if y.size > 1 else float(ds.attrs.get("size_y_m", 2 * y[0]))
    # each pixel centred on its (x, y); row 0 (the first line scanned) at the top, as
    # results.images and Gwyddion show it
    x0, x1 = (x[0] - dx / 2) * xs.factor, (x[-1] + dx / 2) * xs.factor
    y0, y1 = (y[0] - dy / 2) * ys.factor, (y[-1] + dy / 2) * ys.factor
    figs = []
    for name in names:
        data = np.asarray(ds[name].values, dtype=float)
        zs = scale_for(_units(ds, name), [data[np.isfinite(data)]] if np.isfinite(data).any() else [np.zeros(1)])
        shown = data * zs.factor
        lo, hi = (np.nanmin(shown), np.nanmax(shown)) if np.isfinite(shown).any() else (0.0, 1.0)
        mapper = LinearColorMapper(palette="Viridis256", low=lo, high=hi if hi > lo else lo + 1)
        fig = figure(title=axis_label(name), x_axis_label=xs.label("x"), y_axis_label=ys.label("y"),
                     width=WIDTH, height=HEIGHT, tools="pan,box_zoom,wheel_zoom,reset,hover,save",
                     tooltips=[("x", "$x"), ("y", "$y"), (zs.label("value"), "@image")],
                     sizing_mode="stretch_width")
        fig.image(image=[shown], x=x0, y=y0, dw=max(x1 - x0, 1e-12), dh=max(y1 - y0, 1e-12),
                  color_mapper=mapper)
        fig.y_range.flipped = True
        fig.add_layout(ColorBar(color_mapper=mapper, title=zs.unit), "right")
        figs.append(fig)
    return figs
