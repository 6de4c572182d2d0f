"""Attard's surface-discretisation model of a viscoelastic sample (manual IV B 8).

The axisymmetric sample surface is a radial mesh r_i (``points`` points out to
``radial_extent`` tip radii; radial_mesh) with surface displacement u_i (positive towards
the tip). The paraboloidal tip at gap d (apex to the undeformed surface) and the surface
are separated locally by h_i = d + r_i^2 / (2R) - u_i, and the surface pressure follows a
plate-plate law, by default the Lennard-Jones-like (VEDA's)

    p(h) = A / (6 pi h^3) [(r0 / h)^6 - 1]          (positive = repulsive)

(``adhesion = false`` keeps the repulsive term only; below h = r0/2, where the pressure
is 500 times A/(6 pi r0^3) and no solution goes, the law is continued linearly so that
trial states of the integrator stay finite). The force on the tip is
F = 2 pi int p(h(r)) r dr (trapezoid). The sample is a three-element solid with creep
compliance 1/E(t) = 1/E_inf + (1/E0 - 1/E_inf) exp(-t/tau_c), E0, E_inf contact moduli
(E / (1 - nu^2), rigid tip), tau_c = T_sigma E0 / E_inf the creep (retardation) time; with
the correspondence principle the surface obeys (manual eq. 63)

    u' = -(u - u_inf) / tau_c - (1/E0) W P'(d' - u'),     u_inf = -(1/E_inf) W p

W the discrete kernel of eq. 64 (kernel_matrix), P' = diag p'(h). Written as a linear
system for u' (eq. 66-67), (I - W P'/E0) u' = -(d'/E0) W p' - (u - u_inf)/tau_c, and
reduced to ``fourier_terms`` cosine modes u = C a, C_ik = cos(pi k r_i / r_N),
k = 0..M-1 (VEDA's basis): C^T (I - W P'/E0) C a' = C^T rhs (eq. 68-69), an M x M solve per
evaluation (products with the precomputed G = C^T W: O(N M^2)). ``fourier_terms = 0``
solves the full N x N system for the u_i (eq. 67). The internal states (a or u) are
integrated with the cantilever. Solving for u' removes the stiffness of VEDA's
differential-algebraic form: on force-distance/3 DOP853 needs 5,519 steps and Radau
63,778 for the same result, so Radau (simulation.method = "radau") pays off only for
creep times far shorter than the tip's motion.

Far from the sample (VEDA's cutoff) the coupled solve is skipped: branch 0 ("far") is
entered when the tip recedes (d' > 0) with the gap to the deformed surface d - u(0)
above ``stop_distance``, and left when the tip approaches (d' < 0) below
``start_distance`` of the undeformed surface. There the surface relaxes freely,
u' = -u / tau_c (where VEDA resets it to flat), and the force is still the pressure
integral on the current surface, so it is continuous at the switches. Neither branch
counts as contact (the engine's branch >= 1): the pressure acts at every gap, so the
contact-based outputs (contact time, indentation, snap-in and pull-off Z) are not
defined for this model; the force and the surface displacement are. The elastic sample
(no ``viscoelastic``) has E_inf = E0 and no relaxation.

References
----------
Manual IV B 8, eq. 56-69; Attard, Langmuir 17, 4322 (2001); VEDA's implementation as
documented in docs/veda-algorithms.md (mesh, pressure law, Fourier basis, cutoff).
"""
from __future__ import annotations

import math

import numpy as np
from typing import Any

from numba import cfunc, njit
from pydantic import Field, field_validator, model_validator

from ...config.fields import Quantity, quantity
from ...numerics.fnptr import AUX_SIGNATURE, ENTRY_SIGNATURE
from ...numerics.jit import generic, kernel
from ...numerics.linalg import lu_factor, lu_solve
from ..base import MODELS, InteractionModel, aux_dispatch, entry_dispatch
from ..common import SphericalTip
from ..custom import load_force_function
from ..viscoelastic.options import ViscoelasticOption, check_viscoelastic, relaxation_spectrum
from .kernel_matrix import kernel_matrix, radial_mesh

__all__ = ["AttardParams", "attard_force", "attard_switch", "attard_next_branch",
           "attard_initial_branch", "attard_aux_rhs"]

H_N, H_M, H_R, H_J0, H_JINF, H_INVTAU, H_A6, H_R06, H_ADH, H_START, H_STOP, H_TS, H_HMIN = range(13)
HEADER = 13
CONTINUE_BELOW = 0.5    # x r0: the pressure law is continued linearly below this separation
FAR, NEAR = 0, -1        # no branch counts as contact (>= 1): the pressure acts at any gap
RATE_SCALE = 1e-9      # [s] 1 m/s of gap rate weighs as 1 nm in the switching functions


class AttardParams(SphericalTip):
    """Parameters of Attard's model (manual IV B 8)."""

    youngs_modulus: Quantity("GPa", gt=0) = quantity(
        "1.3 GPa", "instantaneous Young's modulus E0 of the sample")
    poisson: Quantity("", gt=-1, lt=0.5) = quantity(0.3, "Poisson's ratio of the sample")
    viscoelastic: ViscoelasticOption = quantity(
        None, "three-element creep (manual eq. 43, 49): { model = \"three-element\", "
              "relaxed_modulus = \"0.26 GPa\", relaxation_time = \"1 ms\" } or modulus_2 + "
              "viscosity; none: elastic")
    hamaker: Quantity("J", gt=0) = quantity("3.4e-20 J", "Hamaker constant A of the pressure law")
    equilibrium_distance: Quantity("nm", gt=0) = quantity(
        "0.3 nm", "separation r0 where the pressure law changes sign (VEDA's LJ_r0)")
    adhesion: bool = Field(True, description="keep the attractive -A/(6 pi h^3) term of the "
                           "pressure law (false: the repulsive term only)")
    pressure: Any = Field(None, description="another pressure law p(h) [Pa] of the separation "
                          "h [m] (positive = repulsive): 'file.py:function' or "
                          "'module:function' (or, from Python, the function), compiled with "
                          "numba; replaces the default law, hamaker and adhesion")
    points: int = Field(200, ge=19, le=1000, description="radial mesh points N")
    fourier_terms: int = Field(10, ge=0, le=200, description="cosine modes M of the reduced "
                               "solve (manual eq. 68-69); 0: the full N x N solve (eq. 67)")
    radial_extent: Quantity("", gt=0.5, le=10) = quantity(
        2.0, "radius of the computational domain, in tip radii")
    start_distance: Quantity("nm", gt=0) = quantity(
        "4 nm", "the surface is solved once the approaching tip is this close to the "
                "undeformed surface")
    stop_distance: Quantity("nm", gt=0) = quantity(
        "4 nm", "... until the receding tip is this far from the deformed surface")

    @field_validator("pressure", mode="before")
    @classmethod
    def _load(cls, v):
        if v is None:
            return v
        custom_pressure_entries(load_force_function(v, "pressure"))   # compile, probe: errors now
        return v if isinstance(v, str) else load_force_function(v, "pressure")

    @model_validator(mode="after")
    def _check(self):
        ve = self.viscoelastic
        if ve is not None and ve.model != "three-element":
            raise ValueError(f"attard: viscoelastic {ve.model!r} is not available; the model "
                             "takes a three-element creep compliance (or none: elastic)")
        check_viscoelastic(ve, "attard", "viscosity", kelvin_voigt=False)
        if self.fourier_terms > self.points:
            raise ValueError(f"attard: fourier_terms = {self.fourier_terms} exceeds points = "
                             f"{self.points}")
        self.moduli()
        return self

    def moduli(self):
        """(E0*, E_inf*, tau_c): contact moduli [Pa] and creep time [s] (inf: elastic)."""
        c = 1.0 / (1.0 - self.poisson**2)
        if self.viscoelastic is None:
            return self.youngs_modulus * c, self.youngs_modulus * c, math.inf
        e_inf, arms, times = relaxation_spectrum(self.viscoelastic, self.youngs_modulus, self.poisson)
        e0 = e_inf + arms[0]
        return e0 * c, e_inf * c, times[0] * e0 / e_inf

    def contact_gap(self) -> float:
        return 0.0

    def has_contact(self) -> bool:
        """No branch counts as contact (the pressure acts at every gap): the contact-based
        outputs are undefined and stored as NaN (SampleSpec.has_contact)."""
        return False

    def kernel_id(self) -> int:
        from ..kernel_table import KERNEL_IDS, register_aux_entry, register_entry
        if self.pressure is None:
            return KERNEL_IDS["attard"]
        entry, aux_entry = custom_pressure_entries(load_force_function(self.pressure, "pressure"))
        kid = register_entry(entry)
        register_aux_entry(kid, aux_entry)
        return kid

    def n_modes(self) -> int:
        return self.fourier_terms or self.points

    def basis(self):
        """C (N x M): the cosine modes, or the identity for the full solve."""
        r, _ = radial_mesh(self.radial_extent * self.tip_radius, self.points)
        if not self.fourier_terms:
            return np.eye(self.points)
        return np.cos(np.pi * np.outer(r, np.arange(self.fourier_terms)) / r[-1])

    def pack(self):
        n, m = self.points, self.n_modes()
        R = self.tip_radius
        r, w = radial_mesh(self.radial_extent * R, n)
        W = kernel_matrix(self.radial_extent * R, n)
        C = self.basis()
        e0, einf, tau_c = self.moduli()
        p = np.zeros(layout_size(n, m))
        p[H_N], p[H_M], p[H_R] = n, m, R
        p[H_J0], p[H_JINF] = 1.0 / e0, 1.0 / einf
        p[H_INVTAU] = 0.0 if math.isinf(tau_c) else 1.0 / tau_c
        p[H_A6] = self.hamaker / (6.0 * math.pi)
        p[H_R06] = self.equilibrium_distance**6
        p[H_ADH] = 1.0 if self.adhesion else 0.0
        p[H_START], p[H_STOP], p[H_TS] = self.start_distance, self.stop_distance, RATE_SCALE
        p[H_HMIN] = CONTINUE_BELOW * self.equilibrium_distance
        ro, fo, go, co, cto, gmo = _offsets(n, m)[:6]
        p[ro:ro + n] = r
        p[fo:fo + n] = 2.0 * math.pi * r * w
        p[go:go + n] = r * r / (2.0 * R)
        p[co:co + n * m] = C.ravel()
        p[cto:cto + m * m] = (C.T @ C).ravel()
        p[gmo:gmo + m * n] = (C.T @ W).ravel()
        return p

    # internal states: the mode amplitudes a_k (or the u_i) [m], flat at the start
    def n_aux(self) -> int:
        return self.n_modes()

    def aux_initial(self):
        return [0.0] * self.n_aux()

    def aux_scales(self):
        return [1e-10] * self.n_aux()

    def surface_profile(self, aux) -> tuple[np.ndarray, np.ndarray]:
        """(r [m], u(r) [m], positive towards the tip) of the sample surface for internal
        states aux, (n_samples, n_aux) or (n_aux,)."""
        r, _ = radial_mesh(self.radial_extent * self.tip_radius, self.points)
        return r, np.asarray(aux) @ self.basis().T


MODELS.add("attard", InteractionModel(
    "attard", AttardParams, "Attard's model: viscoelastic surface mesh with a pressure law "
    "(three-element creep, attraction included)", "manual IV B 8, eq. 56-69"))


@kernel(inline=True)
def _offsets(n, m):
    """r, force weights 2 pi r w, r^2/2R, C (N x M), C^T C, G = C^T W (M x N), then scratch:
    u, p, p', the M x M system, pivots, right-hand side."""
    ro = HEADER
    fo = ro + n
    go = fo + n
    co = go + n
    cto = co + n * m
    gmo = cto + m * m
    uo = gmo + m * n
    po = uo + n
    ppo = po + n
    ao = ppo + n
    pivo = ao + m * m
    bo = pivo + m
    return ro, fo, go, co, cto, gmo, uo, po, ppo, ao, pivo, bo


def layout_size(n: int, m: int) -> int:
    return _offsets(n, m)[-1] + m


@kernel(inline=True)
def lj_pressure(h, p):
    """The default law p(h) = A/(6 pi h^3) [(r0/h)^6 - adh] and its slope [Pa, Pa/m]."""
    a6, adh = p[H_A6], p[H_ADH]
    h3 = h * h * h
    rep = p[H_R06] / (h3 * h3)
    return a6 / h3 * (rep - adh), a6 / (h3 * h) * (3.0 * adh - 9.0 * rep)


@generic(inline=True)
def surface_force(pressure, gap, aux, p, with_slope):
    """u = C a, the pressures p(h) and (with_slope) p'(h) into the scratch; returns the
    force 2 pi int p r dr [N]. ``pressure(h, p) -> (p, p')`` is the law."""
    n = int(p[H_N])
    m = int(p[H_M])
    ro, fo, go, co, _, _, uo, po, ppo, _, _, _ = _offsets(n, m)
    hc = p[H_HMIN]
    f = 0.0
    for i in range(n):
        u = 0.0
        for k in range(m):
            u += p[co + i * m + k] * aux[k]
        p[uo + i] = u
        h = gap + p[go + i] - u
        pr, slope = pressure(h if h > hc else hc, p)
        if h < hc:                      # (the law at h_c, continued linearly below it)
            pr += slope * (h - hc)
        p[po + i] = pr
        f += p[fo + i] * pr
        if with_slope:
            p[ppo + i] = slope
    return f


@kernel(inline=True)
def attard_force(branch, gap, rate, aux, p):
    return surface_force(lj_pressure, gap, aux, p, False)


@kernel(inline=True)
def _centre(aux, p):
    """u at the first mesh point (VEDA's u(0))."""
    m = int(p[H_M])
    co = _offsets(int(p[H_N]), m)[3]
    u = 0.0
    for k in range(m):
        u += p[co + k] * aux[k]
    return u


@kernel(inline=True)
def attard_switch(branch, gap, rate, aux, p):
    ts = p[H_TS]
    if branch == FAR:       # until the approaching tip is within start_distance
        return max(gap - p[H_START], ts * rate)
    return max(p[H_STOP] - (gap - _centre(aux, p)), -ts * rate)


@kernel(inline=True)
def attard_next_branch(branch, gap, rate, aux, p):
    return NEAR if branch == FAR else FAR


@kernel(inline=True)
def attard_initial_branch(gap, rate, aux, p):
    return FAR if gap > p[H_START] else NEAR


@generic(inline=True)
def surface_rhs(pressure, branch, gap, rate, aux, p, daux):
    """The rates of the mode amplitudes (module docstring) with the pressure law."""
    n = int(p[H_N])
    m = int(p[H_M])
    inv_tau = p[H_INVTAU]
    if branch == FAR:           # free relaxation of the surface (C a' = -C a / tau_c)
        for k in range(m):
            daux[k] = -inv_tau * aux[k]
        return
    surface_force(pressure, gap, aux, p, True)
    _, _, _, co, cto, gmo, uo, po, ppo, ao, pivo, bo = _offsets(n, m)
    j0, jinf = p[H_J0], p[H_JINF]
    # A = C^T C - (1/E0) G P' C ;  b = -(d'/E0) G p' - (C^T C a + (1/E_inf) G p) / tau_c
    # row k of G P' C: b_i = G_ki p'_i (into the u scratch, no longer needed), then
    # sum_i b_i C_il with four independent partial sums (a single running sum is a chain
    # of dependent additions, several times slower)
    for k in range(m):
        gp = 0.0
        gpp = 0.0
        for i in range(n):
            g = p[gmo + k * n + i]
            gp += g * p[po + i]
            b = g * p[ppo + i]
            gpp += b
            p[uo + i] = b
        cta = 0.0
        for l in range(m):
            cta += p[cto + k * m + l] * aux[l]
            s0 = s1 = s2 = s3 = 0.0
            i = 0
            while i + 3 < n:
                c0 = co + i * m + l
                s0 += p[uo + i] * p[c0]
                s1 += p[uo + i + 1] * p[c0 + m]
                s2 += p[uo + i + 2] * p[c0 + 2 * m]
                s3 += p[uo + i + 3] * p[c0 + 3 * m]
                i += 4
            while i < n:
                s0 += p[uo + i] * p[co + i * m + l]
                i += 1
            p[ao + k * m + l] = p[cto + k * m + l] - j0 * ((s0 + s1) + (s2 + s3))
        p[bo + k] = -j0 * rate * gpp - inv_tau * (cta + jinf * gp)
    if not lu_factor(p, ao, m, p, pivo):
        for k in range(m):
            daux[k] = math.nan
        return
    lu_solve(p, ao, m, p, pivo, p, bo)
    for k in range(m):
        daux[k] = p[bo + k]


@kernel(inline=True)
def attard_aux_rhs(branch, gap, rate, aux, p, daux):
    surface_rhs(lj_pressure, branch, gap, rate, aux, p, daux)


def attard_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(attard_force, attard_switch, attard_next_branch, attard_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)


def attard_aux_entry(branch, gap, rate, aux, n_aux, p, n_p, out):
    """The compiled derivative entry of the model's internal states (base.py)."""
    return aux_dispatch(attard_aux_rhs, branch, gap, rate, aux, n_aux, p, n_p, out)


# ---- a user's pressure law --------------------------------------------------------

PROBE_SEPARATIONS = np.geomspace(0.1e-9, 20e-9, 120)   # [m] where a law must be finite
SLOPE_STEP = 1e-6      # central-difference step of p'(h), relative to h
_PRESSURE_ENTRIES: dict = {}


def custom_pressure_entries(fn):
    """The model's two entries with the pressure law ``fn(h) -> p`` [Pa] (compiled with
    numba, probed for finite values; p' by a central difference), once per function."""
    key = id(fn)
    if key in _PRESSURE_ENTRIES:
        return _PRESSURE_ENTRIES[key][1]
    name = getattr(fn, "__name__", fn)
    try:
        law = fn if hasattr(fn, "py_func") else njit(error_model="numpy")(fn)
        law(1e-9)
    except Exception as exc:
        raise ValueError(f"attard pressure {name!r} cannot be compiled by numba as "
                         f"p(h) -> float: {exc}".splitlines()[0]) from None
    for h in PROBE_SEPARATIONS:
        v = float(law(h))
        if not math.isfinite(v):
            raise ValueError(f"attard pressure {name!r} returns {v} at h = {h * 1e9:.4g} nm; the "
                             "law must be finite at every separation from 0.1 to 20 nm")

    @njit(inline="always", error_model="numpy")
    def pressure(h, p):
        dh = SLOPE_STEP * h
        return law(h), (law(h + dh) - law(h - dh)) / (2.0 * dh)

    @njit(inline="always", error_model="numpy")
    def force(branch, gap, rate, aux, p):
        return surface_force(pressure, gap, aux, p, False)

    @njit(inline="always", error_model="numpy")
    def aux_rhs(branch, gap, rate, aux, p, daux):
        surface_rhs(pressure, branch, gap, rate, aux, p, daux)

    def entry(op, branch, gap, rate, aux, n_aux, p, n_p):
        return entry_dispatch(force, attard_switch, attard_next_branch, attard_initial_branch,
                              op, branch, gap, rate, aux, n_aux, p, n_p)

    def aux_entry(branch, gap, rate, aux, n_aux, p, n_p, out):
        return aux_dispatch(aux_rhs, branch, gap, rate, aux, n_aux, p, n_p, out)

    compiled = (cfunc(ENTRY_SIGNATURE, error_model="numpy")(entry),
                cfunc(AUX_SIGNATURE, error_model="numpy")(aux_entry))
    _PRESSURE_ENTRIES[key] = (fn, compiled)      # keep fn alive: the key is its id
    return compiled
