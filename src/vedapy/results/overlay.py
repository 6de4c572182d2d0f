"""``vedapy plot``: variables of several results overlaid, one panel per variable (like
VEDA's "All" view).

What is drawn follows the results: by default the variables and the x axis their tool
declares (``defaults``: the caller's lookup, tools.plot_defaults for ``vedapy plot``; an
approach's ``output.x_axis`` wins), any variable against any quantity along one of its dimensions with ``x``, one
line per file and per mode, harmonic or time history. A variable no file has, a panel
with nothing to draw, or an x a variable does not run along is an error (ValueError).
"""
from __future__ import annotations

from .display import axis_label, noise_tolerance, unit_reference
from .panels import by_direction, draw, resolve_x, variable_lines

__all__ = ["overlay_figure"]

CURVE_STYLES = ("-", "--", ":", "-.")


def _no_defaults(ds) -> tuple[tuple[str, ...], str | None]:
    return (), ds.attrs.get("x_axis") or None


def _data_names(ds) -> list[str]:
    return [n for n, v in ds.data_vars.items() if v.dtype.kind in "fiu"]


def overlay_figure(datasets, labels, variables=None, x: str | None = None, defaults=None):
    """A figure with one panel per variable of `datasets` (labelled `labels`, e.g. the file
    names), drawn against `x` (default: the first result's tool's x). ``defaults(ds)``
    gives a result's default (variables, x) (tools.plot_defaults; none: no default
    variables, the result's own x axis)."""
    plot_defaults = defaults or _no_defaults
    if variables:
        for name in variables:
            if not any(name in ds for ds in datasets):
                raise ValueError(f"no result has a variable {name!r}; {labels[0]} has: "
                                 f"{', '.join(_data_names(datasets[0]))}")
    else:
        variables = []
        for ds in datasets:
            variables += [n for n in plot_defaults(ds)[0] if n in ds and n not in variables]
        if not variables:
            raise ValueError(f"{labels[0]}: none of its tool's default variables is in the result; "
                             f"choose with --var (it has: {', '.join(_data_names(datasets[0])) or 'none'})")
    explicit = x is not None
    if not explicit:
        x = plot_defaults(datasets[0])[1]

    from .figures import pyplot
    plt = pyplot()
    fig, axes = plt.subplots(len(variables), 1, figsize=(7.5, 2.7 * len(variables) + 0.3),
                             squeeze=False, layout="constrained")
    several = len(datasets) > 1
    for ax, name in zip(axes[:, 0], variables):
        lines, xs, units, ref, who, tol = [], {}, set(), 0.0, "", 0.0
        for k, (ds, label) in enumerate(zip(datasets, labels)):
            if name not in ds:
                continue
            xn = resolve_x(ds, name, x, explicit=explicit, where=label)
            split = by_direction(ds, xn)
            for ln in variable_lines(ds, name, xn, label=label if several else "", where=label):
                # one colour per file (the same in every panel) and a line style per mode,
                # harmonic or history; one file: a colour per curve
                ln.style["color"] = f"C{(k if several else ln.index) % 10}"
                if several and "marker" not in ln.style:
                    ln.style["ls"] = CURVE_STYLES[ln.index % len(CURVE_STYLES)]
                lines += split(ln) if split else [ln]
            xs[xn] = ds[xn].attrs.get("units", "") if xn in ds.variables else ""
            units.add(ds[name].attrs.get("units", ""))
            r, w = unit_reference(ds, name)
            if r > ref:
                ref, who = r, w
            tol = max(tol, noise_tolerance(ds))
        if len(xs) > 1:
            raise ValueError(f"{name}: the results would be drawn against different quantities "
                             f"({', '.join(xs)}); choose one with --x")
        if len(units) > 1:
            raise ValueError(f"{name}: the results store it in different units ({', '.join(sorted(units))})")
        (xn, xunits), = xs.items()
        first = next(ds for ds in datasets if name in ds)
        draw(ax, lines, xunits=xunits, yunits=units.pop(), xlabel=axis_label(xn),
             ylabel=axis_label(name), reference=ref, reference_name=who, tolerance=tol,
             title=first[name].attrs.get("long_name", ""), what=name)
    return fig
