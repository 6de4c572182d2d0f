"""Drawing result variables into one axes: what a variable is drawn against, one line per
mode, harmonic, history or force component, display units, noise views and legends.

Used by the tools' figures and by ``vedapy plot`` (overlay.py), so that every figure
follows the same rules.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from .display import axis_label, format_value, noise_tolerance, noise_view, scale_for, unit_reference

__all__ = ["LINE_DIMS", "MAX_LINES", "Line", "resolve_x", "variable_lines", "by_direction", "draw",
           "draw_variables"]

# dimensions that index separate curves rather than a curve's abscissa
LINE_DIMS = ("history", "mode", "harmonic", "component")
MAX_LINES = 24      # more curves than this in one panel is not a readable figure
MARKERS = ("o", "s", "^", "D", "v")    # single values (one point per curve)


@dataclass
class Line:
    """One curve: SI values and how to draw it."""

    x: np.ndarray
    y: np.ndarray
    label: str = ""
    style: dict = field(default_factory=dict)
    index: int = 0          # which of its variable's curves (mode, harmonic, history ...)


def _where(where: str) -> str:
    return f"{where}: " if where else ""


def resolve_x(ds, name: str, x: str | None = None, *, explicit: bool = False, where: str = "") -> str:
    """The variable (or dimension) that variable `name` of `ds` is drawn against.

    `x` is used when it runs along one of the variable's dimensions (or both are single
    values); otherwise an `explicit` x is an error, and a default one gives way to the
    variable's own dimension (its only dimension that is not one of LINE_DIMS).
    """
    var = ds[name]
    if x is not None:
        if x in ds.variables and ds[x].dtype.kind not in "fiu":
            raise ValueError(f"{_where(where)}--x {x} is not numeric (values like "
                             f"{ds[x].values.ravel()[:1]}); {_x_choices(ds, var)}")
        if x in ds.variables:
            xv = ds[x]
            if (xv.ndim == 1 and xv.dims[0] in var.dims) or (
                    xv.ndim == 0 and all(d in LINE_DIMS for d in var.dims)):
                return x        # (a single value per curve against a single value: points)
            if explicit:
                raise ValueError(f"{_where(where)}{name} (dimensions {_dims(var)}) cannot be drawn "
                                 f"against --x {x} (dimensions {_dims(xv)}); {_x_choices(ds, var)}")
        elif x in var.dims:
            return x
        elif explicit:
            raise ValueError(f"{_where(where)}no variable {x!r} to draw {name} against (--x); "
                             f"{name} runs along {_dims(var)}")
    free = [d for d in var.dims if d not in LINE_DIMS]
    if var.ndim == 0:
        raise ValueError(f"{_where(where)}{name} is a single value: draw it against another "
                         "single value of the results with --x (e.g. single-point results: "
                         "--var amplitude --x z)")
    if len(free) != 1:
        raise ValueError(f"{_where(where)}{name} varies along {_dims(var)}: choose the x axis "
                         f"with --x (one of {', '.join(var.dims)})")
    return free[0]


def _x_choices(ds, var, most: int = 6) -> str:
    """'--x can be: z, amplitude_ratio, ...': what `var` can be drawn against."""
    candidates = [*ds.coords.items(), *ds.data_vars.items()]      # coordinates first
    if var.ndim == 0:
        names = [n for n, v in candidates if v.ndim == 0 and v.dtype.kind in "fiu"]
    else:
        names = [d for d in var.dims if d not in LINE_DIMS]
        names += [n for n, v in candidates
                  if v.ndim == 1 and v.dims[0] in var.dims and v.dtype.kind in "fiu" and n not in names]
    more = ", ..." if len(names) > most else ""
    return f"--x can be: {', '.join(names[:most])}{more}"


def _dims(var) -> str:
    return "(" + ", ".join(var.dims) + ")"


# what a time history is labelled with (those its result has), and the coordinate of what was
# asked for beside each
HISTORY_LABELS = {"history_x": "history_requested_x", "history_y": None,
                  "history_amplitude_ratio": "history_requested_ratio", "history_deflection": None}


def _history_label(ds, i: int) -> str:
    """'x = 5.004 nm (asked 5.000 nm), A/A0 = 0.900', 'A/A0 = 0.547 (asked 0.55)'."""
    parts = []
    for cname, asked_name in HISTORY_LABELS.items():
        c = ds.coords.get(cname)
        if c is None or c.dims != ("history",):
            continue
        units = c.attrs.get("units", "")
        dimensional = units not in ("", "1")

        def show(v, units=units, dimensional=dimensional):
            return format_value(float(v), units) if dimensional else f"{v:.3g}"
        text = f"{axis_label(cname)} = {show(c.values[i])}"
        asked = ds.coords.get(asked_name) if asked_name else None
        if asked is not None and np.isfinite(asked.values[i]) and asked.values[i] != c.values[i]:
            wanted = show(asked.values[i]) if dimensional else f"{asked.values[i]:g}"
            if wanted != show(c.values[i]):
                text += f" (asked {wanted})"
        parts.append(text)
    return ", ".join(parts)


def _group_label(ds, dim: str, i: int) -> str:
    """'mode 2', 'harmonic 7', 'A/A0 = 0.9', 'x = 15.00 nm', 'dmt': the label of entry `i`
    along `dim`."""
    if dim == "history":
        text = _history_label(ds, i)
        if text:
            return text
    for cname, c in ds.coords.items():
        if cname != dim and c.dims == (dim,):
            v = c.values[i]
            if not np.issubdtype(c.dtype, np.number):
                return str(v)
            text = f"{axis_label(cname)} = {v:.3g}"
            asked = ds.coords.get("history_requested_ratio") if dim == "history" else None
            if asked is not None and np.isfinite(asked.values[i]) and asked.values[i] != v:
                text += f" (asked {asked.values[i]:g})"     # a history labels what it holds
            return text
    if dim in ds.coords:
        v = ds.coords[dim].values[i]
        return f"{dim} {v:g}" if np.issubdtype(ds.coords[dim].dtype, np.number) else str(v)
    return f"{dim} {i}"


def variable_lines(ds, name: str, x: str, *, label: str = "", where: str = "") -> list[Line]:
    """The curves of variable `name` against `x` (from resolve_x): one per combination of
    the variable's other dimensions, labelled '<label>: mode 2, A/A0 = 0.9'."""
    var = ds[name]
    if var.dtype.kind not in "fiub":
        raise ValueError(f"{_where(where)}{name} is not numeric (values like {var.values.ravel()[:1]})")
    point = x in ds.variables and ds[x].ndim == 0       # one point per curve
    xdim = None if point else (ds[x].dims[0] if x in ds.variables else x)
    if point:
        xs = np.atleast_1d(float(ds[x]))
    else:
        xs = np.asarray(ds[x].values if x in ds.variables else np.arange(ds.sizes[xdim]), dtype=float)
    groups = [d for d in var.dims if d != xdim]
    count = int(np.prod([ds.sizes[d] for d in groups])) if groups else 1
    if count > MAX_LINES:
        raise ValueError(f"{_where(where)}{name} against {x} would be {count} curves (one per "
                         f"{' x '.join(groups)}); choose another --x or variable")
    lines = []
    for k, idx in enumerate(itertools.product(*(range(ds.sizes[d]) for d in groups))):
        y = np.atleast_1d(np.asarray(var.isel(dict(zip(groups, idx))).values, dtype=float))
        parts = [_group_label(ds, d, i) for d, i in zip(groups, idx)]
        text = ", ".join(parts)
        style = {"marker": MARKERS[k % len(MARKERS)], "ls": "none"} if point else {}
        lines.append(Line(xs, y, f"{label}: {text}" if label and text else (label or text), style, k))
    return lines


# approach and retract parts of a curve (results with a 'direction' coordinate)
DIRECTION_STYLES = {"approach": {"ls": "-"}, "retract": {"ls": "--"}}


def by_direction(ds, x: str, styles=None):
    """A restyler (Line -> Lines) splitting a curve against `x` into its approach and
    retract parts, styled by `styles` (default: solid and dashed), or None if the result
    has no 'direction' along x."""
    xdim = ds[x].dims[0] if x in ds.variables and ds[x].ndim == 1 else x
    if "direction" not in ds.coords or ds["direction"].dims != (xdim,):
        return None
    direction = np.asarray(ds["direction"].values).astype(str)
    styles = styles or DIRECTION_STYLES

    def split(line: Line) -> list[Line]:
        out = []
        for part, style in styles.items():
            sel = direction == part
            if sel.any():
                out.append(Line(line.x[sel], line.y[sel], f"{line.label}: {part}" if line.label else part,
                                {**line.style, **style}))
        return out
    return split


def draw(ax, lines: list[Line], *, xunits: str, yunits: str, xlabel: str, ylabel: str,
         reference: float = 0.0, reference_name: str = "", tolerance: float | None = None,
         title: str = "", legend: bool = True, what: str = "") -> None:
    """Draw `lines` (SI) into `ax` with display units, the noise view of y and a legend.
    An axes with nothing finite to draw is an error (ValueError naming `what`)."""
    if not any(np.isfinite(ln.y).any() and np.isfinite(ln.x).any() for ln in lines):
        raise ValueError(f"nothing to draw for {what or ylabel}: every value is missing (NaN)")
    kw = {} if tolerance is None else {"tolerance": tolerance}
    view = noise_view([ln.y for ln in lines], yunits, reference, reference_name, **kw)
    xview = noise_view([ln.x for ln in lines], xunits, **kw) if len(lines[0].x) > 1 else None
    xs = scale_for(xunits, [ln.x for ln in lines] if xview is None else [[xview.lo, xview.hi]])
    ys = scale_for(yunits, [ln.y for ln in lines] if view is None else [[view.lo, view.hi]])
    # x constant within noise: the curve collapses to a point, which only a marker shows
    dot = {"marker": "o", "ms": 3} if xview is not None else {}
    for ln in lines:
        ax.plot(ln.x * xs.factor, ln.y * ys.factor, label=ln.label or None, **{"lw": 1.1, **dot, **ln.style})
    ax.set_xlabel(xs.label(xlabel), fontsize=8)
    ax.set_ylabel(ys.label(ylabel), fontsize=8)
    ax.tick_params(labelsize=7)
    for axis in (ax.xaxis, ax.yaxis):
        fmt = axis.get_major_formatter()
        if hasattr(fmt, "set_useOffset"):
            fmt.set_useOffset(False)   # offsets such as '1e-7 + 29.99' hide what the values are
    notes = []
    if view is not None:
        ax.set_ylim(view.lo * ys.factor, view.hi * ys.factor)
        notes.append(view.note)
    if xview is not None:
        ax.set_xlim(xview.lo * xs.factor, xview.hi * xs.factor)
        notes.append(f"x: {xview.note}")
    if notes:
        ax.text(0.02, 0.95, "\n".join(notes), transform=ax.transAxes, fontsize=7, va="top", color="0.3")
    if title:
        ax.set_title(title, fontsize=8)
    if legend and any(ln.label for ln in lines):
        ax.legend(fontsize=7)


def draw_variables(ax, ds, names, x: str, *, legends=(), ylabel: str = "", style=None, **kw) -> None:
    """Draw variables `names` (one unit) of one result against `x` into `ax`, each line
    labelled by `legends` (one per name) and its mode/harmonic/history; the noise reference
    is the largest other quantity of that unit in the result. `style(line) -> lines` may
    restyle or split each line (approach and retract in two colours)."""
    lines, ref, who = [], 0.0, ""
    for j, name in enumerate(names):
        for ln in variable_lines(ds, name, x, label=legends[j] if legends else ""):
            lines.extend(style(ln) if style else [ln])
        r, w = unit_reference(ds, name, exclude=names)
        if r > ref:
            ref, who = r, w
    draw(ax, lines, xunits=_units(ds, x), yunits=ds[names[0]].attrs.get("units", ""),
         xlabel=axis_label(x), ylabel=ylabel or axis_label(names[0]), reference=ref,
         reference_name=who, tolerance=noise_tolerance(ds), what=", ".join(names), **kw)


def _units(ds, name: str) -> str:
    return ds[name].attrs.get("units", "") if name in ds.variables else ""
