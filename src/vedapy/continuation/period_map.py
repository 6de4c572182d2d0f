"""The period map P(x; p): one drive period (or k: period-k orbits) of the engine from a
given state, at a fixed parameter p (the Z position, or the drive frequency).

A periodic orbit of the driven cantilever is a fixed point of P (shooting). P is the
engine itself: the same compiled DOP853 (or Radau) loop with event location that every
tool runs, started at tau = 0 (drive phase 0) from the state x, with Z held (a one-
segment Z program), step memory off and the same first step every call, so that P is
a deterministic function of (x, p) alone.

The shooting state x is what carries the motion from one period to the next: the modal
coordinates q_i and velocities q_i' (nondim, engine.system), and the force models'
internal states, if any. The drive's cos/sin states are fixed by the phase (0 at the
start of every period); the quadratures restart at zero; the models' branches are
those of the start state (the model's own initial-branch rule: exact for every model
whose branch is a function of the state, e.g. DMT, Hertz, linear; a hysteretic model's
branch is the one its initial rule picks at the period's start).
"""
from __future__ import annotations

import math

import numpy as np

from ..engine import system as S
from ..engine.build import EngineSetup, initial_branches
from ..engine.drive import pack_drive
from ..engine.run import Integrator
from ..engine.zstage import SEG_POLY, pack_program

__all__ = ["PeriodMap", "Orbit"]


class Orbit:
    """The map's periods from a start state: the end state and the engine's per-period
    record (rows: the drive periods; observables.window_observables takes them as they are)."""

    def __init__(self, x_end: np.ndarray, quad: np.ndarray, mon: np.ndarray):
        self.x_end = x_end
        self.quad = quad        # (periods, n_quadratures): each period's exact integrals
        self.mon = mon          # (periods, n_monitors): its extrema (min gap, peak force ...)


class PeriodMap:
    """P(x; p) for one engine setup (built without lock-in: its filters are not part of
    the orbit).

    Parameters
    ----------
    setup : EngineSetup
        The engine (any Z program: it is replaced by a hold at the parameter's Z).
    parameter : str
        "z" (p = Z / Lambda) or "frequency" (p = drive angular frequency / Omega).
    z, omega : float
        The fixed values of the other parameter (nondim): Z / Lambda and omega_d / Omega.
    periods : int
        Drive periods per map (k > 1: the fixed points include the period-k orbits).
    rtol, atol, method, max_steps
        The integrator's settings (a tight rtol: Newton and the finite-difference
        monodromy matrix need P far more accurate than a time-integrated curve).
    """

    def __init__(self, setup: EngineSetup, parameter: str, *, z: float, omega: float,
                 periods: int = 1, rtol: float = 1e-11, atol: float | None = None, method: str = "dop853",
                 max_steps: int = 10**7):
        if int(setup.ip[S.IP_NLOCKIN]) != 0:
            raise ValueError("the period map needs an engine built without a lock-in")
        if parameter not in ("z", "frequency"):
            raise ValueError(f"parameter = {parameter!r}: allowed 'z' or 'frequency'")
        if int(periods) < 1:
            raise ValueError(f"periods = {periods}: allowed 1 or more drive periods")
        self.setup = setup
        self.parameter = parameter
        self.periods = int(periods)
        n = setup.n_modes
        lay = setup.layout
        self.index = np.concatenate([np.arange(2 * n), np.asarray(lay.index("state", "aux"), dtype=np.int64)])
        self.trig = np.asarray(lay.index("state", "drive_trig"), dtype=np.int64)
        self.z = float(z)
        self.omega = float(omega)
        self.fp_template = setup.fp.copy()
        self._write_parameters()
        self.integ = Integrator(setup, self.period, rtol=rtol, atol=atol, max_steps=max_steps,
                                method=method, repeating=False)
        self.work0 = self.integ.work.copy()
        self.evaluations = 0       # periods integrated

    @property
    def dim(self) -> int:
        return int(self.index.size)

    @property
    def period(self) -> float:
        """One drive period (nondim)."""
        return 2.0 * math.pi / self.omega

    @property
    def p(self) -> float:
        """The continuation parameter's value (nondim)."""
        return self.z if self.parameter == "z" else self.omega

    def set_p(self, value: float) -> None:
        if self.parameter == "z":
            self.z = float(value)
        else:
            self.omega = float(value)
        self._write_parameters()

    def _write_parameters(self) -> None:
        """Z held at self.z (one hold segment: no knot), the drive at self.omega."""
        fp = self.fp_template
        pack_program(fp, [(0.0, SEG_POLY, self.z, 0.0, 0.0)])
        pack_drive(fp, 0, self.omega)

    def start_state(self) -> np.ndarray:
        """The setup's initial state (the linear steady state) as a shooting state."""
        return self.setup.y0[self.index].copy()

    def orbit(self, x: np.ndarray) -> Orbit:
        """Integrate the map's periods from the shooting state x (at tau = 0, drive phase 0)."""
        s, integ = self.setup, self.integ
        s.fp[:] = self.fp_template
        y = s.y0.copy()
        y[s.quad_start:] = 0.0
        y[self.index] = x
        y[self.trig[0::2]] = 1.0           # cos, sin of the drive phase 0
        y[self.trig[1::2]] = 0.0
        integ.y = y
        integ.t = 0.0
        integ.h = self.period / 50.0
        integ.period = self.period
        integ.work[:] = self.work0
        integ.mon[:] = 0.0
        s.branches[:] = initial_branches(s, 0.0, y)
        rec = integ.advance(self.periods)
        self.evaluations += self.periods
        return Orbit(integ.y[self.index].copy(), rec.quad.copy(), rec.mon.copy())

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.orbit(x).x_end
