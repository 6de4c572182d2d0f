"""Building result Datasets: standard variable names (DESIGN.md), SI units, long names."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr


__all__ = ["VARIABLES", "point_variables", "History", "history_dataset", "ScanHistory",
           "scan_history_dataset", "HISTORY_SUFFIX", "variable", "surface_variables"]

# name -> (units, long name)
VARIABLES = {
    "z": ("m", "Z distance"),
    "amplitude": ("m", "first harmonic amplitude (Fourier integral)"),
    "phase": ("deg", "first harmonic phase (Fourier integral)"),
    "amplitude_ratio": ("1", "amplitude / free amplitude A/A0"),
    "amplitude_ratio_2": ("1", "second drive's amplitude / its free amplitude A2/A0,2"),
    "amplitude_2": ("m", "amplitude at the second drive frequency"),
    "phase_2": ("deg", "phase at the second drive frequency"),
    "harmonic_amplitude": ("m", "higher harmonic amplitude"),
    "harmonic_phase": ("deg", "higher harmonic phase"),
    "mean_force": ("N", "mean tip-sample force"),
    "peak_force_repulsive": ("N", "peak repulsive force (maximum of the force)"),
    "peak_force_attractive": ("N", "peak attractive force (minimum of the force)"),
    "indentation": ("m", "maximum indentation"),
    "contact_time": ("s", "contact time per drive cycle"),
    "dissipated_energy": ("J", "tip-sample dissipated energy per drive cycle"),
    "dissipated_power": ("W", "tip-sample dissipated power"),
    "virial": ("J", "tip-sample virial -(1/T) int F q dt"),
    "impacts": ("1", "tip-sample impacts per drive cycle"),
    "min_gap": ("m", "minimum tip-sample gap"),
    "energy_medium": ("J", "energy dissipated to the medium per drive cycle, per mode"),
    "energy_drive": ("J", "energy input by the drive per drive cycle, per mode"),
    "energy_propagated": ("J", "work of the tip-sample force on each mode per drive cycle"),
    "energy_base": ("J", "base-sample work per drive cycle (acoustic drive)"),
    "energy_anczykowski": ("J", "Anczykowski's dissipation formula per drive cycle (eq. 123)"),
    "lockin_amplitude": ("m", "lock-in amplitude (drive 1)"),
    "lockin_phase": ("deg", "lock-in phase (drive 1)"),
    "lockin_amplitude_2": ("m", "lock-in amplitude at the second drive frequency"),
    "lockin_phase_2": ("deg", "lock-in phase at the second drive frequency"),
    "strobe_gap": ("m", "gap at the start of each drive cycle (stroboscopic Poincare section)"),
    "strobe_gap_rate": ("m/s", "gap rate at the start of each drive cycle"),
    "strobe_mode_displacement": ("m", "modal displacement at the start of each drive cycle"),
    "strobe_mode_velocity": ("m/s", "modal velocity at the start of each drive cycle"),
    "impact_phase": ("deg", "drive phase of the first impact of each cycle (impact Poincare section)"),
    "impact_velocity": ("m/s", "gap rate at the first impact of each cycle"),
    "cycle_z": ("m", "Z at the start of the drive cycle"),
    "time": ("s", "time since the start of the history"),
    "deflection": ("m", "observed deflection signal (photodiode or true deflection)"),
    "force": ("N", "tip-sample force"),
    "gap": ("m", "tip-sample gap to the undeformed surface"),
    "gap_rate": ("m/s", "tip-sample gap rate"),
    "interaction_stiffness": ("N/m", "interaction stiffness k_int = -dF/dd"),
    "mode_displacement": ("m", "modal response q_i"),
    "frequency": ("Hz", "drive frequency"),
    "harmonic": ("1", "harmonic number"),
    "mode": ("1", "eigenmode number"),
    "pull_off_force": ("N", "pull-off force: most negative tip-sample force on retract"),
    "snap_in_z": ("m", "Z at which the tip snaps into contact on approach"),
    "radius": ("m", "radial position on the sample surface"),
    "surface_profile": ("m", "sample surface displacement u(r), positive towards the tip"),
    "surface_displacement": ("m", "sample surface displacement under the tip apex u(0)"),
    "pull_off_z": ("m", "Z at which the tip leaves contact on retract"),
    "x": ("m", "scan position (lateral)"),
    "y": ("m", "scan line position (lateral, the slow axis of an image)"),
    "topography": ("m", "measured topography: the Z the controller set, mean over the point"),
    "sample_height": ("m", "true sample height under the tip"),
    "measurement_error": ("m", "topography - sample height"),
    "amplitude_error": ("m", "Fourier amplitude - setpoint amplitude (Asp A0)"),
    "deflection_error": ("m", "deflection - setpoint deflection (contact mode)"),
    "peak_force_error": ("N", "peak force - setpoint peak force (peak force tapping, per Z cycle)"),
    "adhesion": ("N", "adhesion: the largest attractive force of the Z cycle (-min F, 0 if none)"),
    "frequency_shift": ("Hz", "FM: drive frequency the PLL set - initial drive frequency, mean over the point"),
    "frequency_shift_normalized": ("1", "FM: frequency shift / initial drive frequency"),
    "drive_amplitude": ("1", "FM: drive amplitude the amplitude controller set / the free drive "
                              "(apparent dissipation channel)"),
    "phase_error": ("deg", "FM: lock-in phase - the PLL's phase setpoint, mean over the point's samples"),
    # continuation (vedapy continue): per orbit of a continued branch
    "stable": ("1", "the periodic orbit is stable (every Floquet multiplier inside the unit circle)"),
    "fold": ("1", "a fold (saddle-node) of the branch: the parameter turns back here"),
    "period_doubling": ("1", "a Floquet multiplier crosses -1 here (period doubling)"),
    "torus": ("1", "a complex pair of Floquet multipliers crosses the unit circle here (torus bifurcation)"),
    "branch_point": ("1", "a Floquet multiplier crosses +1 here where the branch does not turn (another branch crosses)"),
    "grazing": ("1", "the smallest gap crossed the contact boundary since the previous point"),
    "floquet_multipliers": ("1", "Floquet multipliers (eigenvalues of the monodromy matrix), largest first"),
    "floquet_modulus": ("1", "largest |Floquet multiplier|"),
    "branch": ("1", "the branch the orbit is on (0: the continued one; then the branches that start on it)"),
    "orbit_periods": ("1", "drive periods of the orbit (2: a period-2 orbit)"),
}


def variable(name: str, dims, data, **attrs) -> xr.Variable:
    """An xarray Variable with the standard units and long name of `name`."""
    units, long_name = VARIABLES[name]
    return xr.Variable(dims, np.asarray(data, dtype=float), {"units": units, "long_name": long_name, **attrs})


def surface_variables(params, aux, dim: str):
    """For a model that resolves the sample surface (``params.surface_profile``, Attard):
    (coords, data, attrs) with the surface u(r) at each sample (aux: the model's internal
    states per sample), u under the apex, and the tip radius for movies; empty otherwise."""
    if aux is None or not hasattr(params, "surface_profile"):
        return {}, {}, {}
    radius, prof = params.surface_profile(np.asarray(aux))
    return ({"radius": variable("radius", "radius", radius)},
            {"surface_profile": variable("surface_profile", (dim, "radius"), prof),
             "surface_displacement": variable("surface_displacement", dim, prof[:, 0])},
            {"tip_radius_m": float(params.tip_radius)})


def point_variables(rows: list, setup, *, fourier, n_drives, free_amplitudes, drive_frequency,
                    harmonics, coord: str) -> xr.Dataset:
    """Dataset of per-point observables (rows from observables.window_observables)."""
    dim = coord
    c = np.array([r[coord] for r in rows])
    data = {}
    amp = np.array([r["harmonics"][0][0] for r in rows])
    data["amplitude"] = variable("amplitude", dim, amp)
    data["phase"] = variable("phase", dim, [r["harmonics"][0][1] for r in rows])
    data["amplitude_ratio"] = variable("amplitude_ratio", dim, amp / free_amplitudes[0])
    if n_drives > 1:
        data["amplitude_2"] = variable("amplitude_2", dim, [r["harmonics"][1][0] for r in rows])
        data["phase_2"] = variable("phase_2", dim, [r["harmonics"][1][1] for r in rows])
        data["amplitude_ratio_2"] = variable("amplitude_ratio_2", dim,
                                             data["amplitude_2"].values / free_amplitudes[1])
    if harmonics:
        idx = [n_drives + i for i in range(len(harmonics))]
        data["harmonic_amplitude"] = variable("harmonic_amplitude", (dim, "harmonic"),
                                              [[r["harmonics"][i][0] for i in idx] for r in rows])
        data["harmonic_phase"] = variable("harmonic_phase", (dim, "harmonic"),
                                          [[r["harmonics"][i][1] for i in idx] for r in rows])
    if rows[0].get("lockin"):
        for j, suffix in enumerate(("", "_2")[:len(rows[0]["lockin"])]):
            data[f"lockin_amplitude{suffix}"] = variable(f"lockin_amplitude{suffix}", dim,
                                                         [r["lockin"][j][0] for r in rows])
            data[f"lockin_phase{suffix}"] = variable(f"lockin_phase{suffix}", dim,
                                                     [r["lockin"][j][1] for r in rows])
    for name in ("mean_force", "peak_force_repulsive", "peak_force_attractive", "indentation",
                 "contact_time", "dissipated_energy", "virial", "impacts", "min_gap",
                 "energy_base", "energy_anczykowski"):
        key = "anczykowski" if name == "energy_anczykowski" else name
        if key in rows[0]:
            data[name] = variable(name, dim, [r[key] for r in rows])
    data["dissipated_power"] = variable("dissipated_power", dim,
                                        np.array([r["dissipated_energy"] for r in rows]) * drive_frequency)
    for name in ("energy_medium", "energy_drive", "energy_propagated"):
        data[name] = variable(name, (dim, "mode"), [r[name] for r in rows])
    coords = {dim: variable(coord, dim, c),
              "mode": variable("mode", "mode", np.arange(1, setup.n_modes + 1))}
    if harmonics:
        coords["harmonic"] = variable("harmonic", "harmonic", harmonics)
    return xr.Dataset(data, coords=coords)


@dataclass(frozen=True)
class History:
    """One recorded time history.

    ``ratio`` is the A/A0 the data satisfy: the first-harmonic Fourier amplitude over the
    history's own cycles divided by A0 (observables.window_observables on those cycles);
    ``requested`` the A/A0 asked for in ``output.time_histories`` (NaN: none asked, e.g.
    single-point); ``z`` the Z [m] at its start; ``samples`` (cycles, samples, width).
    """

    ratio: float
    requested: float
    z: float
    samples: np.ndarray


HISTORY_SUFFIX = "_history"     # a history's variable whose name a per-point variable has


def _history_samples(flats: list, setup, time, taken=(), z_reference=None) -> dict:
    """The sampled quantities of time histories (each an (n, width) array of engine
    history rows) on (history, time), (history, mode, time): deflection, force, gap, gap
    rate, modal responses and, with `z_reference` [m] (scans), the topography signal
    Z - z_reference. A history shorter than the longest is padded with NaN. A name in
    `taken` (a per-point variable of the result) gets the suffix HISTORY_SUFFIX."""
    n_max = time.size
    nh = len(flats)
    lay = setup.layout
    fields = {"deflection": "signal", "force": "force", "gap": "gap", "gap_rate": "gap_rate"}
    if z_reference is not None:
        fields["topography"] = "z"
    arrays = {k: np.full((nh, n_max), np.nan) for k in fields}
    modes = np.full((nh, setup.n_modes, n_max), np.nan)
    for j, flat in enumerate(flats):
        for k, col in fields.items():
            arrays[k][j, :flat.shape[0]] = lay.get("history", flat, col)
        modes[j, :, :flat.shape[0]] = lay.get("history", flat, "q").T
    if z_reference is not None:
        arrays["topography"] -= z_reference
    arrays["mode_displacement"] = modes
    data = {}
    for k, v in arrays.items():
        dims = ("history", "mode", "time") if k == "mode_displacement" else ("history", "time")
        if k in taken:
            long_name = ("topography signal in time: the Z the controller set, from the Z of the engage"
                         if k == "topography" else VARIABLES[k][1] + " (time history)")
            data[k + HISTORY_SUFFIX] = variable(k, dims, v, long_name=long_name)
        else:
            data[k] = variable(k, dims, v)
    return data


def history_dataset(histories: list, setup, drive_frequency: float, samples_per_period: int) -> xr.Dataset:
    """Time histories (a list of History) on dimensions ``history`` and ``time``; a history
    shorter than the longest is padded with NaN (``history_cycles`` says how many it has)."""
    n_max = max(h.samples.shape[0] * h.samples.shape[1] for h in histories)
    time = np.arange(n_max) / (samples_per_period * drive_frequency)
    data = _history_samples([h.samples.reshape(-1, h.samples.shape[-1]) for h in histories], setup, time)
    coords = {
        "time": variable("time", "time", time),
        "history_amplitude_ratio": xr.Variable("history", [h.ratio for h in histories], {
            "units": "1", "long_name": "A/A0 of the recorded cycles (first-harmonic Fourier "
                                       "amplitude over the history's cycles / A0)"}),
        "history_requested_ratio": xr.Variable("history", [h.requested for h in histories], {
            "units": "1", "long_name": "A/A0 requested in output.time_histories (NaN: none)"}),
        "history_z": xr.Variable("history", [h.z for h in histories],
                                 {"units": "m", "long_name": "Z at the start of the history"}),
        "history_cycles": xr.Variable("history", [h.samples.shape[0] for h in histories],
                                      {"units": "1", "long_name": "drive cycles recorded in the history"}),
    }
    return xr.Dataset(data, coords=coords)


@dataclass(frozen=True)
class ScanHistory:
    """One time history of a scan line (tools.histories.ScanHistories).

    ``requested_x`` the x asked for in ``output.time_histories`` [m], ``x`` where the
    history starts [m], ``y`` the line's y [m] (an image; NaN: a single line), ``label``
    the A/A0 of its own cycles (AM) or its mean deflection [m] (contact), ``cycles`` the
    cycles it spans (contact: periods of f_1), ``samples`` (n, width) engine history rows.
    """

    requested_x: float
    x: float
    y: float
    label: float
    cycles: float
    samples: np.ndarray


def scan_history_dataset(histories: list, setup, sample_interval: float, *, label: str,
                         z_reference: float, taken=(), image: bool = False) -> xr.Dataset:
    """Time histories of a scan (a list of ScanHistory) on ``history`` and ``time`` [s from
    each history's start, `sample_interval` apart], labelled with their x (requested and
    actual), the line's y (an image) and `label`: "amplitude_ratio" (AM: A/A0 of the
    history's cycles) or "deflection" (contact: its mean deflection); the topography signal
    is Z - `z_reference` [m]; names in `taken` get the suffix HISTORY_SUFFIX."""
    n_max = max(h.samples.shape[0] for h in histories)
    time = np.arange(n_max) * sample_interval
    data = _history_samples([h.samples for h in histories], setup, time, taken, z_reference)
    coords = {
        "time": variable("time", "time", time),
        "history_x": xr.Variable("history", [h.x for h in histories], {
            "units": "m", "long_name": "x at the start of the history"}),
        "history_requested_x": xr.Variable("history", [h.requested_x for h in histories], {
            "units": "m", "long_name": "x requested in output.time_histories"}),
    }
    if image:
        coords["history_y"] = xr.Variable("history", [h.y for h in histories], {
            "units": "m", "long_name": "y of the history's line"})
    if label == "amplitude_ratio":
        coords["history_amplitude_ratio"] = xr.Variable("history", [h.label for h in histories], {
            "units": "1", "long_name": "A/A0 of the recorded cycles (first-harmonic Fourier "
                                       "amplitude over the history's cycles / A0, without the "
                                       "measurement noise)"})
    elif label == "peak_force":
        coords["history_peak_force"] = xr.Variable("history", [h.label for h in histories], {
            "units": "N", "long_name": "largest tip-sample force over the history's Z cycles"})
    else:
        coords["history_deflection"] = xr.Variable("history", [h.label for h in histories], {
            "units": "m", "long_name": "mean observed deflection over the history"})
    unit = {"amplitude_ratio": "drive cycles", "peak_force": "Z cycles"}.get(label, "periods of f_1")
    coords["history_cycles"] = xr.Variable("history", [h.cycles for h in histories], {
        "units": "1", "long_name": f"{unit} recorded in the history"})
    return xr.Dataset(data, coords=coords)


def poincare_dataset(mon: np.ndarray, setup, cycle_start_tau: np.ndarray, cycle_z: np.ndarray,
                     period: float) -> xr.Dataset:
    """Stroboscopic and impact Poincare sections, one entry per drive cycle (dim `cycle`)."""
    def m(name):
        return setup.layout.get("monitor", mon, name)
    phase = (m("impact_time") - cycle_start_tau) * (360.0 / period)
    data = {
        "strobe_gap": variable("strobe_gap", "cycle", m("strobe_gap")),
        "strobe_gap_rate": variable("strobe_gap_rate", "cycle", m("strobe_gap_rate")),
        "strobe_mode_displacement": variable("strobe_mode_displacement", ("cycle", "mode"), m("strobe_q")),
        "strobe_mode_velocity": variable("strobe_mode_velocity", ("cycle", "mode"), m("strobe_v")),
        "impact_phase": variable("impact_phase", "cycle", phase),
        "impact_velocity": variable("impact_velocity", "cycle", m("impact_rate")),
    }
    coords = {"cycle": xr.Variable("cycle", np.arange(mon.shape[0]), {"units": "1", "long_name": "drive cycle"}),
              "cycle_z": variable("cycle_z", "cycle", cycle_z)}
    return xr.Dataset(data, coords=coords)
