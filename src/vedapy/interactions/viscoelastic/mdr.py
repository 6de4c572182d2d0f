"""Viscoelastic contact for any contact history: the method of dimensionality reduction.

The sample is a generalised Maxwell solid (manual IV B 4-6): relaxation modulus

    E(t) = E_inf + sum_k E_k exp(-t / tau_k)          (eq. 52; Maxwell and the
                                                       three-element model are one term)

and the tip an axisymmetric rigid profile (VEDA's assumption for viscoelasticity; with a
constant Poisson ratio the contact modulus is E*(t) = E(t) / (1 - nu^2)). Popov's method
of dimensionality reduction (MDR) maps the axisymmetric contact exactly onto a row of
independent 1D elements at radius x >= 0 pressed by the rigid 1D profile

    g(x) = x^2 / R                         sphere (paraboloid) of radius R
    g(x) = (pi / 2) x cot(theta)           cone of half-angle theta

each element a 1D generalised Maxwell unit of stiffness E* dx per length: a spring
E*_inf in parallel with arms (spring E*_k in series with a dashpot of time tau_k). The
contact force is F = 2 int q(x) dx over the elements in contact, q the element's line
force. An element in contact has the surface displacement w = delta - g(x) (delta the
indentation); its arm k obeys tau_k v_k' = w - v_k (v_k the dashpot displacement) and

    q = E*_inf w + sum_k E*_k (w - v_k).

An element out of contact carries no force (q = 0: its surface w = sum E*_k v_k / E*_0,
E*_0 = E*_inf + sum E*_k, relaxes behind the tip). It enters contact when the tip meets
its surface (delta - g = w) and leaves when its force falls to zero: the sample relaxes
behind a retracting tip and no element ever pulls. Because every element keeps its own
history, the force is exact for ANY history of the contact radius, including the
non-monotonic ones of bimodal tapping where VEDA's Lee-Radok/Ting route does not apply
(manual IV B 8, first bullet); it reduces to Lee-Radok's solution while the contact
grows and to Ting's for one load-unload cycle (Popov, Heß & Willert, "Handbook of
Contact Mechanics", ch. 6; tests/physics/test_viscoelastic_mdr.py checks both).

Discretisation and states
-------------------------
``elements`` elements cover 0 <= x <= X, X the contact radius at ``max_indentation``,
with boundaries X sinh(3 i / M) / sinh(3): uniform near the axis, then a constant ratio,
so that small and large contacts are resolved alike (the force of elastic Hertz contact
is within 0.11 % at 64 elements for any indentation above 1 % of the maximum; the
discrete model converges to the continuum as 1 / M^2). Linear contact (manual IV B 1)
is the same model with one element of zero profile and stiffnesses for moduli.

The integrated internal states are few and smooth: A_k, the indentation low-passed with
tau_k (tau_k A_k' = delta - A_k), and a clock t [s]. Between events every element's arm
displacements are closed-form: in contact v_k = A_k - g + c_k exp(-(t - t_e)/tau_k);
out of contact v = V exp(-Lambda (t - t_e)) z, with Lambda, V the eigen-decomposition of
the free relaxation (real: the dashpot-weighted system is symmetric). So the force is

    F = E*_inf (W delta - G) + sum_k E*_k [W (delta - A_k) - exp(-(t - t_e)/tau_k) S_k],

W = sum dx_i, G = sum dx_i g_i, S_k = sum dx_i c_ik over the elements in contact, all
kept in the model's memory. Every entry and exit of an element is an event (the
switching function is the smallest of the elements' distances to their boundary, in
metres); at each event all elements are re-referenced to the event time t_e and the
one that crossed changes side. The branch is the number of elements in contact.
The switching function evaluates only the WINDOW elements on either side of the contact
edge exactly; every other element enters through a lower bound of its distance that
costs O(K) (its distance at t_e plus the change common to all elements, less the largest
relaxation term), so the function is exact wherever a crossing is near and never above
the true smallest distance (a bound that reaches zero first gives an event that changes
nothing and renews the bounds).

With DMT attraction (``dmt`` with a viscoelastic option) the saturated van der Waals
force -H R / (6 max(d, a0)^2) of manual IV B 2 is added and the indentation is
delta = a0 - d; its kink at d = a0 is a further boundary of the switching function.

Contact history (``per_contact``)
---------------------------------
By default (``per_contact`` true, VEDA's model: its Lee-Radok/Ting solution is found per
tap) each contact starts from an undeformed surface: when the tip rises above the
undeformed surface (d > a0, a further boundary of the switching function) with no
element in contact, every element forgets its relaxation (the surface has recovered
between taps). With ``per_contact`` false the sample keeps its whole history: a dent
left by one tap relaxes only at the sample's own rates, and a Maxwell fluid (no
equilibrium modulus) never recovers, so repeated taps dig deeper and deeper.

Memory layout (the run's own copy of the packed parameters; see ``pack_mdr``)
"""
from __future__ import annotations

import math

import numpy as np

from ...numerics.jit import kernel
from ..base import aux_dispatch, entry_dispatch
from ..laws import vdw_continued

__all__ = ["pack_mdr", "mdr_mesh", "sphere_profile", "cone_profile", "free_relaxation_modes",
           "mdr_force", "mdr_switch", "mdr_next_branch", "mdr_initial_branch", "mdr_aux_rhs",
           "MESH_GRADING"]

MESH_GRADING = 3.0      # beta of the mesh X sinh(beta i / M) / sinh(beta)
# elements this close to their boundary at an event change side too: 1e-9 of the
# indentation (at least of 1 nm), about the resolution of the gap itself at the engine's
# tolerances (a fluid-like sample lets go of, or meets, many elements at once)
FLIP_REL, FLIP_MIN = 1e-9, 1e-9
EARLY_REL = 1e-7        # at most this early (of the indentation) beside a touching element

# header slots: sizes and constants, then memory (t_e .. OUT), then the screening of the
# switching function (see _refresh_bounds): delta at t_e, the exactly scanned window of
# elements [LO, HI), the smallest distances at t_e of the others in and out of contact,
# the window's half-width (WINDOW)
(H_K, H_M, H_EINF, H_E0, H_A0, H_HR6, H_TE, H_NC, H_NT, H_W, H_G, H_OUT,
 H_DE, H_LO, H_HI, H_DC, H_DF, H_WIN, H_PER) = range(19)
HEADER = 19
# elements on either side of the contact edge whose distances the switching function
# evaluates exactly; the others enter through a lower bound (_scan)
WINDOW = 6


@kernel(inline=True)
def _offsets(k, m):
    """Offsets of the arrays in p: arm moduli, times, free-relaxation rates, their weights
    in the surface displacement, eigenvectors V and V^-1 (row-major), S_k (memory), scratch
    (exp factors of the arms and of the modes, a vector), then per element: profile g,
    width, in-contact flag, and K data (c_k in contact, z_j out of contact)."""
    ek = HEADER
    tau = ek + k
    lam = tau + k
    u = lam + k
    v = u + k
    vinv = v + k * k
    s = vinv + k * k
    ee = s + k
    ez = ee + k
    vt = ez + k
    g = vt + k
    dx = g + m
    flag = dx + m
    data = flag + m
    return ek, tau, lam, u, v, vinv, s, ee, ez, vt, g, dx, flag, data


@kernel(inline=True)
def _bound_offsets(k, m):
    """Offsets of the screening data behind the per-element data: A_k at t_e, the
    smallest c_k of the elements in contact outside the window, the largest u_j z_j of
    the free ones outside it."""
    ae = _offsets(k, m)[-1] + m * k
    return ae, ae + k, ae + 2 * k


def layout_size(k: int, m: int) -> int:
    return _bound_offsets(k, m)[-1] + k


# ---- packing (Python) --------------------------------------------------------------

def sphere_profile(radius: float):
    """MDR profile g(x) = x^2 / R of a paraboloid, and x(delta) = sqrt(R delta)."""
    return (lambda x: x * x / radius), (lambda delta: math.sqrt(radius * delta))


def cone_profile(half_angle: float):
    """MDR profile g(x) = pi/2 x cot(theta) of a cone, and x(delta) = 2 delta tan(theta) / pi."""
    c = 0.5 * math.pi / math.tan(half_angle)
    return (lambda x: c * x), (lambda delta: delta / c)


def mdr_mesh(radius: float, elements: int):
    """Element midpoints x_i and widths 2 dx_i [m] on 0 <= x <= radius (see module doc)."""
    u = np.arange(elements + 1) / elements
    b = radius * np.sinh(MESH_GRADING * u) / math.sinh(MESH_GRADING)
    return 0.5 * (b[1:] + b[:-1]), 2.0 * np.diff(b)


def free_relaxation_modes(e_inf: float, moduli, times):
    """Rates lambda_j >= 0, eigenvectors V (columns) and V^-1 of the free relaxation of an
    element out of contact: tau_k v_k' = w - v_k, w = sum E_k v_k / E_0 (q = 0). With
    eta_k = E_k tau_k the matrix is eta^-1 (e e^T / E_0 - diag E), symmetric after the
    scaling eta^(1/2): real rates, orthogonal modes."""
    e = np.asarray(moduli, float)
    tau = np.asarray(times, float)
    e0 = e_inf + e.sum()
    eta = e * tau
    sym = np.outer(e, e) / e0 - np.diag(e)
    scaled = sym / np.sqrt(np.outer(eta, eta))
    mu, q = np.linalg.eigh(scaled)
    v = q / np.sqrt(eta)[:, None]
    vinv = q.T * np.sqrt(eta)[None, :]
    return np.maximum(-mu, 0.0), v, vinv


def pack_mdr(e_inf: float, moduli, times, profile_g=None, mesh_radius: float = 0.0,
             elements: int = 1, a0: float = 0.0, hr6: float = 0.0,
             per_contact: bool = False) -> np.ndarray:
    """Packed parameters (with the memory of a fresh, untouched sample).

    Parameters
    ----------
    e_inf, moduli, times
        E*_inf and E*_k [Pa] (contact moduli, E / (1 - nu^2)) and tau_k [s]; for linear
        contact (``profile_g`` None) stiffnesses k_inf, k_k [N/m].
    profile_g, mesh_radius, elements
        The MDR profile g(x) [m], the mesh radius X [m] and the number of elements;
        ``profile_g`` None: one element of zero profile and unit width (linear contact).
    a0, hr6
        Contact gap [m] and the van der Waals constant H R / 6 [N m] of the DMT-like
        attraction (0: none).
    per_contact
        Each contact starts from an undeformed surface (VEDA's model; module doc).
    """
    e = np.asarray(moduli, float)
    tau = np.asarray(times, float)
    k = e.size
    if profile_g is None:
        g, dx = np.zeros(1), np.ones(1)
    else:
        x, dx = mdr_mesh(mesh_radius, elements)
        g = np.array([profile_g(xi) for xi in x])
    m = g.size
    lam, v, vinv = free_relaxation_modes(e_inf, e, tau)
    e0 = e_inf + e.sum()
    p = np.zeros(layout_size(k, m))
    p[H_K], p[H_M], p[H_EINF], p[H_E0], p[H_A0], p[H_HR6] = k, m, e_inf, e0, a0, hr6
    p[H_OUT] = 1.0
    p[H_HI], p[H_DC], p[H_DF] = m, 1e300, 1e300    # (an exact scan until the first event)
    p[H_WIN] = WINDOW
    p[H_PER] = 1.0 if per_contact else 0.0
    ek, to, lo, uo, vo, io, _, _, _, _, go, do, _, _ = _offsets(k, m)
    p[ek:ek + k] = e
    p[to:to + k] = tau
    p[lo:lo + k] = lam
    p[uo:uo + k] = e @ v / e0           # w = sum_j u_j z_j (mode amplitudes z)
    p[vo:vo + k * k] = v.ravel()
    p[io:io + k * k] = vinv.ravel()
    p[go:go + m] = g
    p[do:do + m] = dx
    return p


# ---- kernels -----------------------------------------------------------------------

@kernel(inline=True)
def _vdw(gap, p):
    """The DMT-like attraction: -HR/6d^2 outside a0 (continued inside it while the branch
    is still outside), saturated -HR/6a0^2 inside."""
    hr6 = p[H_HR6]
    if hr6 == 0.0:
        return 0.0
    a0 = p[H_A0]
    if p[H_OUT] == 1.0:
        return vdw_continued(hr6, gap, a0)
    return -hr6 / (a0 * a0)


@kernel(inline=True)
def mdr_force(branch, gap, rate, aux, p):
    k = int(p[H_K])
    f = _vdw(gap, p)
    if p[H_NC] == 0.0:
        return f
    ek, tau, _, _, _, _, so, _, _, _, _, _, _, _ = _offsets(k, int(p[H_M]))
    delta = p[H_A0] - gap
    s = aux[k] - p[H_TE]
    w = p[H_W]
    f += p[H_EINF] * (w * delta - p[H_G])
    for j in range(k):
        f += p[ek + j] * (w * (delta - aux[j]) - math.exp(-s / p[tau + j]) * p[so + j])
    return f


@kernel(inline=True)
def _exps(aux, p):
    """exp(-s/tau_k) and exp(-lambda_j s) since the last event, into the scratch slots."""
    k = int(p[H_K])
    _, tau, lam, _, _, _, _, ee, ez, _, _, _, _, _ = _offsets(k, int(p[H_M]))
    s = aux[k] - p[H_TE]
    for j in range(k):
        p[ee + j] = math.exp(-s / p[tau + j])
        p[ez + j] = math.exp(-p[lam + j] * s)


@kernel(inline=True)
def _distance(i, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do):
    """Distance [m] of element i to its boundary (>= 0 on its side), with the scratch
    exponentials current: in contact its force per unit width over E*_0; free, its
    relaxing surface above the tip; the first untouched one, g - delta."""
    gi = p[go + i]
    base = do + i * k
    if p[fo + i] == 1.0:
        q = p[H_EINF] * (delta - gi)
        for j in range(k):
            q += p[ek + j] * (delta - aux[j] - p[ee + j] * p[base + j])
        return q / p[H_E0]
    if i < nt:
        w = 0.0
        for j in range(k):
            w += p[uo + j] * p[ez + j] * p[base + j]
        return w - (delta - gi)
    return gi - delta


@kernel(inline=True)
def _distance_rate(i, delta, ddelta, aux, p, k, nt, ek, tau, lam, uo, ee, ez, go, fo, do):
    """Time derivative [m/s] of _distance (ddelta = d delta / dt): its sign tells at an
    event whether the element really crosses (< 0) or only touches its boundary."""
    base = do + i * k
    if p[fo + i] == 1.0:
        dq = p[H_EINF] * ddelta
        for j in range(k):
            t = p[tau + j]
            dq += p[ek + j] * (ddelta - (delta - aux[j]) / t + p[ee + j] * p[base + j] / t)
        return dq / p[H_E0]
    if i < nt:
        dw = 0.0
        for j in range(k):
            dw -= p[uo + j] * p[lam + j] * p[ez + j] * p[base + j]
        return dw - ddelta
    return -ddelta


@kernel(inline=True)
def _scan_range(lo, hi, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do, best, who):
    for i in range(lo, hi):
        val = _distance(i, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do)
        if val < best:
            best = val
            who = i
    return best, who


@kernel(inline=True)
def _scan(gap, aux, p):
    """(smallest distance to a boundary [m], whose: element index, -1 for the van der
    Waals kink, -3 for the bound of the elements outside the window), with the scratch
    exponentials current.

    Only the elements of the window around the contact edge (and the first untouched
    one) are evaluated; the others enter through lower bounds of their distances that
    cost O(K) (_refresh_bounds). The result is the exact smallest distance wherever it
    is below every bound, in particular near each true crossing; where a bound is the
    smallest and reaches zero first, the event finds no element crossing, changes
    nothing and refreshes the bounds (mdr_next_branch)."""
    k = int(p[H_K])
    m = int(p[H_M])
    ek, tau, _, uo, _, _, _, ee, ez, _, go, _, fo, do = _offsets(k, m)
    delta = p[H_A0] - gap
    best = 1e300
    who = -2
    if p[H_HR6] != 0.0 or p[H_PER] != 0.0:    # the kink, or where the surface recovers
        x = gap - p[H_A0]
        best = x if p[H_OUT] == 1.0 else -x
        who = -1
    nt = int(p[H_NT])
    n_scan = min(nt + 1, m)
    if aux[k] < p[H_TE]:        # (before the last event: the bounds do not hold)
        return _scan_range(0, n_scan, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do, best, who)
    lo = int(p[H_LO])
    hi = min(int(p[H_HI]), n_scan)
    best, who = _scan_range(lo, hi, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do, best, who)
    if hi <= nt < m:            # the first untouched element, g - delta
        best, who = _scan_range(nt, nt + 1, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do, best, who)
    if p[H_DC] < 1e299 or p[H_DF] < 1e299:
        ae, cmin, uzmax = _bound_offsets(k, m)
        dd = delta - p[H_DE]
        e0 = p[H_E0]
        if p[H_DC] < 1e299:
            # in contact: d - d_e = dd - sum E_k dA_k / E0 + sum (E_k / E0)(1 - e_k) c_k
            b = p[H_DC] + dd
            for j in range(k):
                b += p[ek + j] * ((1.0 - p[ee + j]) * p[cmin + j] - (aux[j] - p[ae + j])) / e0
            if b < best:
                best = b
                who = -3
        if p[H_DF] < 1e299:
            # free: d - d_e = -dd - sum_j (1 - exp(-lambda_j s)) u_j z_j
            b = p[H_DF] - dd
            for j in range(k):
                b -= (1.0 - p[ez + j]) * p[uzmax + j]
            if b < best:
                best = b
                who = -3
    return best, who


@kernel(inline=True)
def _refresh_bounds(gap, aux, p):
    """At an event (t = t_e, every exponential 1): the window of elements scanned
    exactly, H_WIN (WINDOW) on either side of the contact edge (the first elements outside
    contact), and for the elements outside it the smallest distance in contact and out
    of it, the smallest c_k and the largest u_j z_j. Between events each distance is at
    least its value at t_e plus a change common to all elements and a term bounded by
    these extremes (_scan), since 0 <= 1 - exp(-s / tau) <= 1 for s >= 0."""
    k = int(p[H_K])
    m = int(p[H_M])
    ek, tau, _, uo, _, _, _, ee, ez, _, go, _, fo, do = _offsets(k, m)
    ae, cmin, uzmax = _bound_offsets(k, m)
    delta = p[H_A0] - gap
    nt = int(p[H_NT])
    n_scan = min(nt + 1, m)
    edge = 0
    while edge < n_scan and p[fo + edge] == 1.0:
        edge += 1
    lo = max(edge - int(p[H_WIN]), 0)
    hi = min(edge + int(p[H_WIN]), n_scan)
    p[H_DE] = delta
    p[H_LO] = lo
    p[H_HI] = hi
    for j in range(k):
        p[ee + j] = 1.0
        p[ez + j] = 1.0
        p[ae + j] = aux[j]
        p[cmin + j] = 1e300
        p[uzmax + j] = -1e300
    dc = 1e300
    df = 1e300
    for i in range(min(nt, m)):
        if lo <= i < hi:
            continue
        dist = _distance(i, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do)
        base = do + i * k
        if p[fo + i] == 1.0:
            dc = min(dc, dist)
            for j in range(k):
                p[cmin + j] = min(p[cmin + j], p[base + j])
        else:
            df = min(df, dist)
            for j in range(k):
                p[uzmax + j] = max(p[uzmax + j], p[uo + j] * p[base + j])
    p[H_DC] = dc
    p[H_DF] = df


@kernel(inline=True)
def mdr_switch(branch, gap, rate, aux, p):
    _exps(aux, p)
    return _scan(gap, aux, p)[0]


@kernel(inline=True)
def _rebase(aux, p):
    """Refer every element's closed form to the current time (t_e = now)."""
    k = int(p[H_K])
    m = int(p[H_M])
    _, _, _, _, _, _, so, ee, ez, _, _, _, fo, do = _offsets(k, m)
    for i in range(int(p[H_NT])):
        base = do + i * k
        fac = ee if p[fo + i] == 1.0 else ez
        for j in range(k):
            p[base + j] *= p[fac + j]
    for j in range(k):
        p[so + j] *= p[ee + j]
    p[H_TE] = aux[k]


@kernel(inline=True)
def _matvec(p, mo, xo, yo, k):
    """p[yo:yo+k] = M x, M the k x k matrix at p[mo:] (row-major), x at p[xo:]."""
    for r in range(k):
        acc = 0.0
        for j in range(k):
            acc += p[mo + r * k + j] * p[xo + j]
        p[yo + r] = acc


@kernel(inline=True)
def _attach(i, aux, p):
    """Element i meets the tip (at t_e): its arms keep their displacements v = V z."""
    k = int(p[H_K])
    m = int(p[H_M])
    _, _, _, _, vo, _, so, _, _, vt, go, dxo, fo, do = _offsets(k, m)
    base = do + i * k
    _matvec(p, vo, base, vt, k)
    gi = p[go + i]
    dxi = p[dxo + i]
    for r in range(k):
        c = p[vt + r] - aux[r] + gi
        p[base + r] = c
        p[so + r] += dxi * c
    p[fo + i] = 1.0
    p[H_W] += dxi
    p[H_G] += dxi * gi
    p[H_NC] += 1.0
    if i + 1 > p[H_NT]:
        p[H_NT] = i + 1.0


@kernel(inline=True)
def _detach(i, aux, p):
    """Element i leaves the tip (its force is zero): its arms go on relaxing freely."""
    k = int(p[H_K])
    m = int(p[H_M])
    _, _, _, _, _, io, so, _, _, vt, go, dxo, fo, do = _offsets(k, m)
    base = do + i * k
    gi = p[go + i]
    dxi = p[dxo + i]
    for r in range(k):
        c = p[base + r]
        p[vt + r] = aux[r] - gi + c
        p[so + r] -= dxi * c
    _matvec(p, io, vt, base, k)
    p[fo + i] = 0.0
    p[H_NC] -= 1.0
    if p[H_NC] == 0.0:      # (no drift of the sums over many contacts)
        p[H_W] = 0.0
        p[H_G] = 0.0
        for r in range(k):
            p[so + r] = 0.0
    else:
        p[H_W] -= dxi
        p[H_G] -= dxi * gi


@kernel(inline=True)
def _emergence(n_scan, delta, ddelta, aux, p, k, nt, ek, tau, lam, uo, ee, ez, go, fo, do):
    """The time after t_e (the clock's unit) by which every element on the wrong side of
    its boundary and moving back (a touch at a turning point, or one just changed over)
    is on its side."""
    t_emerge = 0.0
    for i in range(n_scan):
        dist = _distance(i, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do)
        speed = _distance_rate(i, delta, ddelta, aux, p, k, nt, ek, tau, lam, uo, ee, ez, go, fo, do)
        if dist < 0.0 and speed > 0.0:
            t_emerge = max(t_emerge, -dist / speed)
    return t_emerge


@kernel(inline=True)
def _early(dist, speed, t_emerge, tol, scale):
    """An element approaching its boundary that reaches it (to within tol) before the
    others emerge, and is within EARLY_REL of it: it changes side now."""
    return speed < 0.0 and dist <= EARLY_REL * scale and dist + speed * t_emerge <= tol


@kernel(inline=True)
def mdr_next_branch(branch, gap, rate, aux, p):
    # the event point lies just past the nearest boundary. Every element on the wrong
    # side of its boundary (or within the tolerance of it: see FLIP_REL) that is moving
    # across it changes side; one that only touches
    # its boundary (moving back: a tangential touch at a turning point) does not, which
    # would otherwise chatter between contact and release
    _exps(aux, p)
    who = _scan(gap, aux, p)[1]
    if who == -1:
        _rebase(aux, p)
        p[H_OUT] = 1.0 - p[H_OUT]
        if p[H_PER] != 0.0 and p[H_OUT] == 1.0 and p[H_NC] == 0.0:
            _recover(p)
        _refresh_bounds(gap, aux, p)
        return int(p[H_NC])
    _rebase(aux, p)
    k = int(p[H_K])
    m = int(p[H_M])
    ek, tau, lam, uo, _, _, _, ee, ez, _, go, _, fo, do = _offsets(k, m)
    for j in range(k):           # (now t = t_e)
        p[ee + j] = 1.0
        p[ez + j] = 1.0
    delta = p[H_A0] - gap
    nt = int(p[H_NT])
    scale = max(abs(delta), FLIP_MIN)
    tol = FLIP_REL * scale
    n_scan = min(nt + 1, m)
    # elements only touching their boundary (outside, moving back) emerge by t_emerge;
    # one that crosses before that (to within tol) would leave the engine no point to
    # restart inside, so it changes side now too (if within EARLY_REL of its boundary).
    # The elements changed over emerge in turn (an element's distance only changes sign
    # across its boundary: q / E*_0 in contact is minus the free surface's height above
    # the tip), so the rule is applied until no further element changes side: on a
    # Maxwell fluid (no E*_inf) a retracting tip lets go of every element at one instant,
    # those just freed emerging exactly as fast as the others reach zero force, and an
    # element left in contact a rounding error beyond tol crossed within 1e-20 s of the
    # emergence: no instant was inside and the run chattered
    t_emerge = _emergence(n_scan, delta, -rate, aux, p, k, nt, ek, tau, lam, uo, ee, ez, go, fo, do)
    flipped = 0
    soonest = -1
    t_soonest = 1e300
    for i in range(n_scan):
        dist = _distance(i, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do)
        speed = _distance_rate(i, delta, -rate, aux, p, k, nt, ek, tau, lam, uo, ee, ez, go, fo, do)
        if speed < 0.0 and dist <= EARLY_REL * scale and max(dist, 0.0) < -speed * t_soonest:
            t_soonest = max(dist, 0.0) / -speed
            soonest = i
        crossing = dist <= tol and speed <= 0.0
        if crossing or _early(dist, speed, t_emerge, tol, scale):
            _flip(i, aux, p, fo)
            flipped += 1
    if flipped > 0:
        for _ in range(m):
            nt = int(p[H_NT])        # (an element attached first makes the next one the edge)
            n_scan = min(nt + 1, m)
            t_next = _emergence(n_scan, delta, -rate, aux, p, k, nt, ek, tau, lam, uo, ee, ez, go, fo, do)
            if not t_next > t_emerge:
                break
            t_emerge = t_next
            more = 0
            for i in range(n_scan):
                dist = _distance(i, delta, aux, p, k, nt, ek, uo, ee, ez, go, fo, do)
                if dist <= tol:
                    continue        # (one just changed over is within tol or beyond: not again)
                speed = _distance_rate(i, delta, -rate, aux, p, k, nt, ek, tau, lam, uo, ee, ez, go, fo, do)
                if _early(dist, speed, t_emerge, tol, scale):
                    _flip(i, aux, p, fo)
                    more += 1
            flipped += more
            if more == 0:
                break
    # nothing crossing here (the engine found no way to restart inside: a touch next to
    # a crossing within rounding): the element near its boundary about to cross first
    # changes side
    # (unless a bound of the elements outside the window reached zero first: then
    # nothing crosses and the bounds are refreshed)
    if flipped == 0 and soonest >= 0 and who != -3:
        _flip(soonest, aux, p, fo)
    _refresh_bounds(gap, aux, p)
    return int(p[H_NC])


@kernel(inline=True)
def _recover(p):
    """The tip has left the undeformed surface with no element in contact: every element
    forgets its relaxation (per-contact history: the next tap meets an undeformed sample)."""
    k = int(p[H_K])
    do = _offsets(k, int(p[H_M]))[-1]
    for i in range(int(p[H_NT])):
        for j in range(k):
            p[do + i * k + j] = 0.0
    p[H_NT] = 0.0


@kernel(inline=True)
def _flip(i, aux, p, fo):
    if p[fo + i] == 1.0:
        _detach(i, aux, p)
    else:
        _attach(i, aux, p)


@kernel(inline=True)
def mdr_initial_branch(gap, rate, aux, p):
    # a fresh sample: no element touched; those the tip already indents are pressed now
    k = int(p[H_K])
    m = int(p[H_M])
    _, _, _, _, _, _, so, _, _, _, go, _, fo, do = _offsets(k, m)
    p[H_TE] = aux[k]
    p[H_NC] = 0.0
    p[H_NT] = 0.0
    p[H_W] = 0.0
    p[H_G] = 0.0
    p[H_OUT] = 1.0 if gap > p[H_A0] else 0.0
    for j in range(k):
        p[so + j] = 0.0
    for i in range(m):
        p[fo + i] = 0.0
        for j in range(k):
            p[do + i * k + j] = 0.0
    delta = p[H_A0] - gap
    for i in range(m):
        if delta > p[go + i]:
            _attach(i, aux, p)
    _refresh_bounds(gap, aux, p)
    return int(p[H_NC])


@kernel(inline=True)
def mdr_aux_rhs(branch, gap, rate, aux, p, daux):
    k = int(p[H_K])
    tau = _offsets(k, int(p[H_M]))[1]
    delta = p[H_A0] - gap
    for j in range(k):
        daux[j] = (delta - aux[j]) / p[tau + j]
    daux[k] = 1.0


def mdr_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(mdr_force, mdr_switch, mdr_next_branch, mdr_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)


def mdr_aux_entry(branch, gap, rate, aux, n_aux, p, n_p, out):
    """The compiled derivative entry of the model's internal states (base.py)."""
    return aux_dispatch(mdr_aux_rhs, branch, gap, rate, aux, n_aux, p, n_p, out)
