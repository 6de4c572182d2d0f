"""VEDA's output curves (a ``run.xml``'s ``<output>``) as an xarray Dataset with vedapy's
variable names and SI units, so that ``vedapy plot veda.nc mine.nc`` overlays the two.

Each ``<curve>`` holds ``<xy>`` pairs in its axes' units (nm, nN, deg, us, eV per drive
cycle ...), written by Fortran (``3.4929714E+001``; an exponent of three digits takes the
E's place: ``1.234-105``). The curves of a VEDA tool become the variables of the vedapy
tool it maps to (docs/veda-algorithms.md 3, 5): an approach's per-point curves on ``z``
(``amplitude``, ``phase``, ``mean_force`` ...), its time histories on ``history`` and
``time``; a force-distance curve's on ``time`` with ``z`` and ``direction``; the force
viewer's on ``gap``. A curve with no vedapy counterpart is kept as ``veda_<id>`` on its
own dimension, so nothing of the file is lost.
"""
from __future__ import annotations

import re

import numpy as np
import xarray as xr

from ..results.dataset import VARIABLES
from .inputs import VedaFileError, fortran_float, parse_document, read_inputs

__all__ = ["read_curves", "import_results", "Curve", "CURVE_NAMES"]

EV = 1.602176634e-19
# VEDA's axis units -> (SI unit, factor to SI)
_UNITS = {"nm": ("m", 1e-9), "um": ("m", 1e-6), "nN": ("N", 1e-9), "deg": ("deg", 1.0),
          "eV / drive cycle": ("J", EV), "eV": ("J", EV), "us": ("s", 1e-6), "ms": ("s", 1e-3),
          "s": ("s", 1.0), "ND": ("1", 1.0), "": ("1", 1.0), "um/s": ("m/s", 1e-6),
          "um / s": ("m/s", 1e-6), "nm/s": ("m/s", 1e-9), "nN/nm": ("N/m", 1.0), "N/m": ("N/m", 1.0),
          "kHz": ("Hz", 1e3), "Hz": ("Hz", 1.0), "GPa": ("Pa", 1e9), "periods": ("periods", 1.0)}

# per-point curves of the approach tools -> vedapy variables
CURVE_NAMES = {
    "Amp": "amplitude", "Phase": "phase", "LockinR": "lockin_amplitude", "LockinPhase": "lockin_phase",
    "Amp2": "amplitude_2", "Phase2": "phase_2", "LockinAmp2": "lockin_amplitude_2",
    "LockinPhase2": "lockin_phase_2", "MeanForce": "mean_force", "FPeakRep": "peak_force_repulsive",
    "FPeakAtt": "peak_force_attractive", "Pts": "dissipated_energy", "virial": "virial",
    "Indent": "indentation", "tcontact": "contact_time", "NumImpact": "impacts",
}
# time histories n = 1, 2 ...: <prefix><n> (modal responses: eig<mode><n>)
_HISTORIES = {"gap": "gap", "Fts": "force", "Pspace": "gap_rate", "cr": "contact_radius"}


class Curve:
    """One ``<curve>``: id, label, axis labels and units, x and y as written."""

    def __init__(self, ident, label, xlabel, xunits, ylabel, yunits, x, y):
        self.id, self.label = ident, label
        self.xlabel, self.xunits, self.ylabel, self.yunits = xlabel, xunits, ylabel, yunits
        self.x, self.y = x, y

    def si(self, axis: str):
        """(values in SI, SI unit) of the x or y axis."""
        units = self.xunits if axis == "x" else self.yunits
        values = self.x if axis == "x" else self.y
        si_unit, factor = _UNITS.get(units.strip(), (None, None))
        if si_unit is None:
            from ..units import _factor_to_si
            try:
                factor, si_unit = _factor_to_si(units.replace(" ", ""))
            except Exception:       # noqa: BLE001 - pint's many errors: keep VEDA's unit
                return values, units
        return values * factor, si_unit


def _text(el, path):
    node = el.find(path)
    return (node.text or "").strip() if node is not None else ""


def read_curves(path) -> list[Curve]:
    """The curves of a VEDA ``run.xml`` (its ``<output>``), in file order."""
    root = parse_document(path)
    out = root.find("output")
    if out is None:
        raise VedaFileError(f"{path}: has no <output> section: a driver.xml holds VEDA's inputs only; "
                            "the run file VEDA writes (run.xml) has its curves (without --results "
                            "import-veda reads the inputs)")
    curves = []
    for c in out.iter("curve"):
        xy = c.find("component/xy")
        if xy is None:
            continue
        words = (xy.text or "").split()
        if len(words) % 2:
            raise VedaFileError(f"{path}: curve {c.get('id')!r} has an odd number of values "
                                f"({len(words)}); its x y pairs are damaged")
        try:
            values = np.array([fortran_float(w) for w in words], dtype=float).reshape(-1, 2)
        except ValueError as exc:
            raise VedaFileError(f"{path}: curve {c.get('id')!r}: {exc}") from None
        curves.append(Curve(c.get("id") or f"curve{len(curves) + 1}", _text(c, "about/label"),
                            _text(c, "xaxis/label"), _text(c, "xaxis/units"), _text(c, "yaxis/label"),
                            _text(c, "yaxis/units"), values[:, 0], values[:, 1]))
    if not curves:
        raise VedaFileError(f"{path}: its <output> holds no curves (did VEDA's run fail? its "
                            "output string ErrorMessage says why)")
    return curves


def _var(name, dims, data, units, long_name=None, **attrs):
    default_units, default_name = VARIABLES.get(name, (units, name.replace("_", " ")))
    return xr.Variable(dims, np.asarray(data, dtype=float),
                       {"units": units, "long_name": long_name or default_name, **attrs})


def _is_z(c: Curve) -> bool:
    return c.xlabel.lower().startswith("z distance")


def _is_ratio(c: Curve) -> bool:
    return c.xlabel.replace(" ", "").startswith("A_1/A_0")


def import_results(path, veda_tool: str | None = None) -> xr.Dataset:
    """A VEDA ``run.xml``'s curves as a Dataset (SI units, vedapy's variable names); its
    inputs, imported as a vedapy config, in the attribute ``config`` when they map, so
    ``vedapy run veda.nc`` runs vedapy on VEDA's inputs."""
    from .mapping import VEDA_TOOLS, detect_tool, import_inputs
    curves = read_curves(path)
    raw = read_inputs(path)
    tool = veda_tool or detect_tool(raw)
    try:
        imported = import_inputs(path, tool)
    except VedaFileError:
        imported = None
    drive = _drive_frequency(imported)
    builders = {"forceViewer": _force_viewer, "fzcurves_new": _force_distance}
    ds, rest = builders.get(tool, _approach)(curves, drive)
    for c in rest:
        _keep_raw(ds, c)
    ds.attrs.update({"tool": VEDA_TOOLS.get(tool, tool), "source": "VEDA", "veda_tool": tool,
                     "title": f"VEDA's own run ({tool})", "veda_file": str(path)})
    if imported is not None and imported.config is not None:
        ds.attrs["config"] = imported.toml()
        x = imported.config.get("output", {}).get("x_axis")
        if x and x in ds.variables:
            ds.attrs["x_axis"] = x
    return ds


def _drive_frequency(imported) -> float | None:
    try:
        f = imported.config["excitation"]["frequency"]
        f = f[0] if isinstance(f, list) else f
        return float(f.split()[0]) * 1e3
    except (TypeError, KeyError, AttributeError, ValueError):
        try:
            f = imported.config["cantilever"]["f"]
            f = f[0] if isinstance(f, list) else f
            return float(f.split()[0]) * 1e3
        except (TypeError, KeyError, AttributeError, ValueError):
            return None


def _keep_raw(ds: xr.Dataset, c: Curve) -> None:
    """A curve with no vedapy counterpart: ``veda_<id>`` on its own x dimension."""
    dim = f"veda_{c.id}_x"
    x, xu = c.si("x")
    y, yu = c.si("y")
    ds.coords[dim] = xr.Variable(dim, x, {"units": xu, "long_name": c.xlabel or "x"})
    ds[f"veda_{c.id}"] = xr.Variable(dim, y, {"units": yu, "long_name": c.label or c.ylabel})


def _approach(curves, drive):
    """Approach and scan tools: per-point curves on z, time histories on (history, time)."""
    per_point = [c for c in curves if c.id in CURVE_NAMES]
    n = {c.x.size for c in per_point}
    data, coords, rest = {}, {}, []
    if len(n) == 1:
        z_curve = next((c for c in per_point if _is_z(c)), None)
        ratio_curve = next((c for c in per_point if _is_ratio(c)), None)
        dim = "z" if z_curve is not None else "point"
        if z_curve is not None:
            coords["z"] = _var("z", "z", z_curve.si("x")[0], "m")
        if ratio_curve is not None:
            data["amplitude_ratio"] = _var("amplitude_ratio", dim, ratio_curve.x, "1")
        for c in per_point:
            y, units = c.si("y")
            data[CURVE_NAMES[c.id]] = _var(CURVE_NAMES[c.id], dim, y, units, veda_curve=c.id)
    else:
        rest += per_point
    hist, rest_h = _histories([c for c in curves if c.id not in CURVE_NAMES], drive)
    rest += rest_h
    ds = xr.Dataset(data, coords=coords)
    return ds.merge(hist) if hist is not None else ds, rest


_H = re.compile(r"^(gap|Fts|Pspace|cr|eig)(\d+)$")
_RATIO = re.compile(r"A/Ao\s*=\s*([-+0-9.eE]+)")


def _histories(curves, drive):
    """VEDA's time histories: gap<n>, Fts<n>, Pspace<n> (gap rate against the gap),
    cr<n>, eig<mode><n> (x: t/T in drive periods)."""
    groups, rest = {}, []
    for c in curves:
        m = _H.match(c.id)
        if not m:
            rest.append(c)
            continue
        kind, digits = m.groups()
        if kind == "eig":
            if len(digits) < 2:
                rest.append(c)
                continue
            mode, n = int(digits[0]), int(digits[1:])
        else:
            mode, n = 0, int(digits)
        groups.setdefault(n, []).append((kind, mode, c))
    if not groups:
        return None, rest
    numbers = sorted(groups)
    length = max(c.x.size for g in groups.values() for _, _, c in g)
    modes = max([m for g in groups.values() for k, m, _ in g if k == "eig"] or [0])
    arrays = {}
    ratios = np.full(len(numbers), np.nan)
    t = None
    for j, n in enumerate(numbers):
        for kind, mode, c in groups[n]:
            y, units = c.si("y")
            if kind == "eig":
                a = arrays.setdefault("mode_displacement", (np.full((len(numbers), modes, length), np.nan), units))
                a[0][j, mode - 1, :y.size] = y
                if t is None or c.x.size == length:
                    t = c.x
            else:
                name = _HISTORIES[kind]
                a = arrays.setdefault(name, (np.full((len(numbers), length), np.nan), units))
                a[0][j, :y.size] = y
                if kind != "Pspace" and (t is None or c.x.size == length):
                    t = c.x
            r = _RATIO.search(c.label)
            if r:
                ratios[j] = float(r.group(1))
    time = np.arange(length, dtype=float) if t is None else np.asarray(t, float)
    time_units = "periods"
    if drive:
        time, time_units = time / drive, "s"       # t/T in drive periods -> seconds
    data = {}
    for name, (values, units) in arrays.items():
        dims = ("history", "mode", "time") if name == "mode_displacement" else ("history", "time")
        data[name] = _var(name, dims, values, units)
    coords = {"time": xr.Variable("time", time, {"units": time_units, "long_name": "time since the "
                                                  "start of the history (VEDA: t/T)"}),
              "history_amplitude_ratio": xr.Variable("history", ratios, {
                  "units": "1", "long_name": "A/A0 of the history (VEDA's label)"})}
    if modes:
        coords["mode"] = xr.Variable("mode", np.arange(1, modes + 1), {"units": "1", "long_name": "eigenmode number"})
    return xr.Dataset(data, coords=coords), rest


def _force_distance(curves, drive):
    """The FZ tool's curves on VEDA's output samples (time): Z, gap, its rate, force and
    the modal responses against time; deflection and indentation from the approach (_A)
    and retract (_R) curves against Z, which together run over the same samples."""
    by = {c.id: c for c in curves}
    used = set()
    time_curve = by.get("ZT") or by.get("FtsT") or by.get("gapT")
    if time_curve is None:
        return xr.Dataset(), list(curves)
    t = time_curve.x
    data, coords = {}, {"time": _var("time", "time", t, "s", long_name="time since the transient (VEDA)")}
    for cid, name in (("ZT", "z"), ("gapT", "gap"), ("dprT", "gap_rate"), ("FtsT", "force")):
        c = by.get(cid)
        if c is not None and c.x.size == t.size:
            y, units = c.si("y")
            (coords if name == "z" else data)[name] = _var(name, "time", y, units, veda_curve=cid)
            used.add(cid)
    for base, name in (("DeflZ", "deflection"), ("Indent", "indentation"), ("FtsZ", "force_z"),
                       ("gapZ", "gap_z")):
        a, r = by.get(base + "_A"), by.get(base + "_R")
        if a is None or r is None or a.x.size + r.x.size != t.size:
            continue
        y = np.concatenate([a.si("y")[0], r.si("y")[0]])
        if name in ("force_z", "gap_z"):
            used.update({base + "_A", base + "_R"})     # the same samples as FtsT, gapT
            continue
        data[name] = _var(name, "time", y, a.si("y")[1], veda_curve=f"{base}_A + {base}_R")
        used.update({base + "_A", base + "_R"})
        if "direction" not in coords:
            coords["direction"] = xr.Variable("time", np.array(["approach"] * a.x.size + ["retract"] * r.x.size),
                                              {"units": "1", "long_name": "part of the curve (VEDA's _A, _R)"})
    eig = sorted((int(m.group(1)), c) for c in curves if (m := re.match(r"^Eig(\d+)$", c.id)))
    if eig and all(c.x.size == t.size for _, c in eig):
        data["mode_displacement"] = _var("mode_displacement", ("mode", "time"),
                                         np.array([c.si("y")[0] for _, c in eig]), "m")
        coords["mode"] = xr.Variable("mode", [m for m, _ in eig], {"units": "1"})
        used.update(c.id for _, c in eig)
    vel = sorted((int(m.group(1)), c) for c in curves if (m := re.match(r"^EigVel(\d+)$", c.id)))
    if vel and all(c.x.size == t.size for _, c in vel):
        data["mode_velocity"] = _var("mode_velocity", ("mode", "time"),
                                     np.array([c.si("y")[0] for _, c in vel]), "m/s",
                                     long_name="modal velocity dq_i/dt")
        used.update(c.id for _, c in vel)
    return xr.Dataset(data, coords=coords), [c for c in curves if c.id not in used]


def _force_viewer(curves, drive):
    """FtsGap (force at samples 2..N) and FtsGrad (-dF/dd at 1..N) on the gap."""
    by = {c.id: c for c in curves}
    grad, force = by.get("FtsGrad"), by.get("FtsGap")
    base = grad or force
    if base is None:
        return xr.Dataset(), list(curves)
    gap = base.si("x")[0]
    data, used = {}, set()
    coords = {"gap": _var("gap", "gap", gap, "m")}
    if grad is not None:
        data["interaction_stiffness"] = _var("interaction_stiffness", "gap", grad.si("y")[0], "N/m",
                                             veda_curve="FtsGrad")
        used.add("FtsGrad")
    if force is not None:
        fx, (fy, _) = force.si("x")[0], force.si("y")
        values = np.full(gap.size, np.nan)
        # VEDA writes no force at the first sample (F_1 is not evaluated, 5.2)
        offset = gap.size - fx.size
        if offset >= 0 and np.allclose(gap[offset:], fx, rtol=0, atol=1e-15):
            values[offset:] = fy
            data["force"] = _var("force", "gap", values, "N", veda_curve="FtsGap")
            used.add("FtsGap")
    return xr.Dataset(data, coords=coords), [c for c in curves if c.id not in used]
