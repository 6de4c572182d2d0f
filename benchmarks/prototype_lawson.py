"""Prototype: an integrating-factor (Lawson) DOP853 for am-approach-basic/1 (N modes: --two-mode).

Research script (issue 18), not part of the engine. The physics is vedapy's for
am-approach-basic/1 (taken from benchmarks/scipy_reference.problem_from_example, so the
calibration is vedapy's): nondimensional tau = Omega t, lengths / Lambda = A0,

    q'' + c q' + w^2 q = g [F_ts(d) + F cos(tau + phi)] + drag vz,
    d = Lambda (Z(tau) + q + y_b cos tau),  u = chi q,

DMT with its two branches held between located events (d = a0), exactly as the engine.

Method. Write y = (q, q') = y_lin(tau) + E(tau - t_n) v, where y_lin is the driven linear
steady state (closed form) and E(s) the free propagator of the damped oscillator (2x2,
closed form). Each step re-bases at its start (v(t_n) = y_n - y_lin(t_n)), so

    v' = E(-s) (0, g F_ts(d(y)))^T,   s = tau - t_n,

is driven only by the tip-sample force: DOP853 (same tableau, same error norm, the error
mapped back to y by E(h)) takes steps set by how F_ts varies along the orbit. Events are
located on y(x) = y_lin + E(x h) v_dense(x). The force quadratures (int F, int F cos,
int F sin, int F d') ride along as non-controlled components; the Fourier integrals of q
over a window of whole cycles then follow exactly from the linear ODE by parts:

    [[w^2 - 1, c], [-c, w^2 - 1]] (int q cos, int q sin) = (int f cos - B_c, int f sin - B_s)

with f the whole right-hand side, B_c = [q' + c q], B_s = -[q] over the window's ends.

Step control: Hairer's DOP853 controller (safety 0.9, factors 0.2..10, step memory per
branch after an event), steps at most hmax (2 rad: a step then holds at most one extremum
of the gap, so a touch inside a step is seen), and an a-priori limit while the tip
approaches in the non-contact branch, h <= kappa * gap / |gap'| (kappa 0.5), which saves
the cascade of rejections the controller otherwise takes every cycle when a long free
step runs into the van der Waals wall.

Result (benchmarks/README.md, "Lawson / integrating-factor prototype"): it does not pay
for am-approach-basic/1. About 2/3 of the right-hand-side evaluations are spent in
contact and within 2 nm of the surface, where the force, not the oscillation, sets the
step; the integrating factor removes only the free-flight third.

Usage:
    python benchmarks/prototype_lawson.py               # accuracy + RHS table + timing vs yardstick
    python benchmarks/prototype_lawson.py --quick       # fewer cycles
    python benchmarks/prototype_lawson.py --rtols 1e-8 --timing   # and the warm time / yardstick
    python benchmarks/prototype_lawson.py --vedapy-ref ref.npz    # also against a vedapy run
                                                                  # (npz with amp [m], phase [deg])
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np
from numba import njit
import scipy.integrate._ivp.dop853_coefficients as DC

A_ = np.ascontiguousarray(DC.A, dtype=np.float64)
B_ = np.ascontiguousarray(DC.B, dtype=np.float64)
C_ = np.ascontiguousarray(DC.C, dtype=np.float64)
E3_ = np.ascontiguousarray(DC.E3, dtype=np.float64)
E5_ = np.ascontiguousarray(DC.E5, dtype=np.float64)
D_ = np.ascontiguousarray(DC.D, dtype=np.float64)
NS = 12
TWO_PI = 2.0 * math.pi
PEN_EPS = 1e-14  # nondim: ignore grazing penetrations shallower than this
NQ = 4           # quadratures carried: int F, int F cos, int F sin, int F d'

# global parameter vector P and per-mode table M (one row per mode)
(I_YB, I_LAM, I_A0, I_HR6, I_KH, I_ZS, I_VZ, I_TR, I_KAPPA) = range(9)
(M_W2, M_C, M_G, M_CHI, M_FD, M_PHI, M_DRAG, M_ALPHA, M_WD, M_XR, M_XI) = range(11)


def make_params(pb, z_start_nm, tau_ramp, kappa=0.0):
    """(P, M) from a Problem (Z held until tau_ramp, then ramps); pb.modes: per-mode dicts."""
    P = np.zeros(9)
    P[I_YB], P[I_LAM], P[I_A0], P[I_HR6], P[I_KH] = pb.y_base, pb.lam, pb.a0, pb.hr6, pb.k_hertz
    P[I_ZS], P[I_VZ], P[I_TR], P[I_KAPPA] = z_start_nm * 1e-9 / pb.lam, pb.vz, tau_ramp, kappa
    M = np.zeros((len(pb.modes), 11))
    for i, m in enumerate(pb.modes):
        w2 = m["om"] ** 2
        c = m["damp"]
        alpha = 0.5 * c
        M[i, M_W2], M[i, M_C], M[i, M_G], M[i, M_CHI] = w2, c, m["gain"], m["chi"]
        M[i, M_FD], M[i, M_PHI], M[i, M_DRAG] = m["f_drive"], m["phi_drive"], m["drag"]
        M[i, M_ALPHA], M[i, M_WD] = alpha, math.sqrt(w2 - alpha * alpha)
        # linear steady state X e^{i tau}: X = g F e^{i phi} / (w^2 - 1 + i c)
        X = m["gain"] * m["f_drive"] * complex(math.cos(m["phi_drive"]), math.sin(m["phi_drive"])) / complex(w2 - 1.0, c)
        M[i, M_XR], M[i, M_XI] = X.real, X.imag
    return P, M


@njit(cache=True)
def z_rate(t, P):
    """dZ/dtau of a step that starts at t: 0 while Z is held (t < P[I_TR]), then P[I_VZ]."""
    return 0.0 if t < P[I_TR] * (1.0 - 1e-15) else P[I_VZ]


@njit(cache=True)
def ylin(t, vz, M, i):
    """Mode i's driven linear steady state (q, q') at t (constant z-drag offset included)."""
    ct = math.cos(t)
    st = math.sin(t)
    q = M[i, M_XR] * ct - M[i, M_XI] * st + M[i, M_DRAG] * vz / M[i, M_W2]
    p = -M[i, M_XR] * st - M[i, M_XI] * ct
    return q, p


@njit(cache=True)
def prop(s, v1, v2, M, i):
    """E_i(s) (v1, v2): mode i's free damped oscillator propagated by s."""
    al = M[i, M_ALPHA]
    wd = M[i, M_WD]
    ex = math.exp(-al * s)
    cw = math.cos(wd * s)
    sw = math.sin(wd * s)
    r = al / wd
    q = ex * ((cw + r * sw) * v1 + sw / wd * v2)
    p = ex * (-(M[i, M_W2] / wd) * sw * v1 + (cw - r * sw) * v2)
    return q, p


@njit(cache=True)
def force(d, branch, P):
    a0 = P[I_A0]
    if branch == 0:
        dd = d if d > 0.5 * a0 else 0.5 * a0
        return -P[I_HR6] / (dd * dd)
    de = a0 - d
    f = -P[I_HR6] / (a0 * a0)
    if de > 0.0:
        f += P[I_KH] * de * math.sqrt(de)
    return f


@njit(cache=True)
def rhs(tn, s, V, branch, vzs, P, M, K, st_, E):
    """Lawson right-hand side at tau = tn + s for stage state V (the 2N v's)."""
    n = M.shape[0]
    t = tn + s
    ct = math.cos(t)
    stt = math.sin(t)
    z = P[I_ZS] + vzs * (t - P[I_TR])
    dsum = z + P[I_YB] * ct
    ddsum = vzs - P[I_YB] * stt
    for i in range(n):
        al = M[i, M_ALPHA]
        wd = M[i, M_WD]
        ex = math.exp(-al * s)
        cw = math.cos(wd * s)
        sw = math.sin(wd * s)
        r = al / wd
        E[i, 0] = ex
        E[i, 1] = cw
        E[i, 2] = sw
        v1 = V[2 * i]
        v2 = V[2 * i + 1]
        dsum += M[i, M_XR] * ct - M[i, M_XI] * stt + M[i, M_DRAG] * vzs / M[i, M_W2] \
            + ex * ((cw + r * sw) * v1 + sw / wd * v2)
        ddsum += -M[i, M_XR] * stt - M[i, M_XI] * ct + ex * (-(M[i, M_W2] / wd) * sw * v1 + (cw - r * sw) * v2)
    lam = P[I_LAM]
    d = lam * dsum
    ddot = lam * ddsum
    F = force(d, branch, P)
    for i in range(n):
        g = M[i, M_G] * F / E[i, 0]
        wd = M[i, M_WD]
        K[st_, 2 * i] = -g * E[i, 2] / wd
        K[st_, 2 * i + 1] = g * (E[i, 1] + M[i, M_ALPHA] / wd * E[i, 2])
    o = 2 * n
    K[st_, o] = F
    K[st_, o + 1] = F * ct
    K[st_, o + 2] = F * stt
    K[st_, o + 3] = F * ddot


@njit(cache=True)
def step(tn, h, branch, vzs, P, M, K, w0, wnew, V, E):
    """Stages 1..11 and the FSAL stage 12 from v(tn) = w0 (quadratures from 0)."""
    nv = 2 * M.shape[0]
    nw = nv + NQ
    for s in range(1, NS):
        for i in range(nv):
            acc = 0.0
            for j in range(s):
                acc += A_[s, j] * K[j, i]
            V[i] = w0[i] + h * acc
        rhs(tn, C_[s] * h, V, branch, vzs, P, M, K, s, E)
    for i in range(nw):
        acc = 0.0
        for j in range(NS):
            acc += B_[j] * K[j, i]
        wnew[i] = (w0[i] if i < nv else 0.0) + h * acc
    for i in range(nv):
        V[i] = wnew[i]
    rhs(tn, h, V, branch, vzs, P, M, K, NS, E)


@njit(cache=True)
def dense_prep(tn, h, w0, wnew, branch, vzs, P, M, K, Fd, V, E):
    nv = 2 * M.shape[0]
    nw = nv + NQ
    for s in range(13, 16):
        for i in range(nv):
            acc = 0.0
            for j in range(s):
                acc += A_[s, j] * K[j, i]
            V[i] = w0[i] + h * acc
        rhs(tn, C_[s] * h, V, branch, vzs, P, M, K, s, E)
    for i in range(nw):
        dy = wnew[i] - w0[i]
        Fd[0, i] = dy
        Fd[1, i] = h * K[0, i] - dy
        Fd[2, i] = 2.0 * dy - h * (K[12, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for j in range(16):
                acc += D_[r, j] * K[j, i]
            Fd[3 + r, i] = h * acc


@njit(cache=True)
def dense_eval(x, w0, Fd, i):
    r = 0.0
    for m in range(6, -1, -1):
        r += Fd[m, i]
        if (6 - m) % 2 == 0:
            r *= x
        else:
            r *= 1.0 - x
    return w0[i] + r


@njit(cache=True)
def state_at(x, tn, h, w0, Fd, vzs, P, M, Y):
    """Y = (q_i, q_i') at fraction x of the step (dense output); returns (gap - a0, gap')."""
    n = M.shape[0]
    s = x * h
    t = tn + s
    z = P[I_ZS] + vzs * (t - P[I_TR])
    g = z + P[I_YB] * math.cos(t)
    gd = vzs - P[I_YB] * math.sin(t)
    for i in range(n):
        ql, pl = ylin(t, vzs, M, i)
        dq, dp = prop(s, dense_eval(x, w0, Fd, 2 * i), dense_eval(x, w0, Fd, 2 * i + 1), M, i)
        Y[i] = ql + dq
        Y[n + i] = pl + dp
        g += Y[i]
        gd += Y[n + i]
    lam = P[I_LAM]
    return lam * g - P[I_A0], lam * gd


@njit(cache=True)
def gaps(t, y, vzs, P, M):
    """(gap - a0, gap') [m, m/tau] of the full state y = (q, q') at t."""
    n = M.shape[0]
    g = P[I_ZS] + vzs * (t - P[I_TR]) + P[I_YB] * math.cos(t)
    gd = vzs - P[I_YB] * math.sin(t)
    for i in range(n):
        g += y[i]
        gd += y[n + i]
    return P[I_LAM] * g - P[I_A0], P[I_LAM] * gd


@njit(cache=True)
def root(kind, xa, xb, ga, gb, tn, h, w0, Fd, vzs, P, M, Y):
    """Illinois regula falsi on the dense output: kind 0 gap = a0, kind 1 gap' = 0."""
    if ga == 0.0:
        return xa
    if gb == 0.0:
        return xb
    side = 0
    xc = xb
    for it in range(200):
        if abs(xb - xa) < 1e-15:
            break
        xc = (xa * gb - xb * ga) / (gb - ga)
        r = state_at(xc, tn, h, w0, Fd, vzs, P, M, Y)
        gc = r[0] if kind == 0 else r[1]
        if gc == 0.0:
            return xc
        if gc * gb > 0.0:
            xb = xc
            gb = gc
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            xa = xc
            ga = gc
            if side == 1:
                gb *= 0.5
            side = 1
    # the far end of the bracket: a located event leaves the state on the new branch's side
    return xb if kind == 0 else xc


@njit(cache=True)
def err_norm(K, h, y, ynew, rtol, atol, M):
    """Hairer's DOP853 error norm over the 2N (q, q'), the v-error mapped to y by E(h)."""
    n = M.shape[0]
    s5 = 0.0
    s3 = 0.0
    for i in range(n):
        e5a = 0.0
        e5b = 0.0
        e3a = 0.0
        e3b = 0.0
        for j in range(13):
            e5a += E5_[j] * K[j, 2 * i]
            e5b += E5_[j] * K[j, 2 * i + 1]
            e3a += E3_[j] * K[j, 2 * i]
            e3b += E3_[j] * K[j, 2 * i + 1]
        q5, p5 = prop(h, e5a, e5b, M, i)
        q3, p3 = prop(h, e3a, e3b, M, i)
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        s5 += (q5 / sc) ** 2
        s3 += (q3 / sc) ** 2
        sc = atol + rtol * max(abs(y[n + i]), abs(ynew[n + i]))
        s5 += (p5 / sc) ** 2
        s3 += (p3 / sc) ** 2
    if s5 == 0.0 and s3 == 0.0:
        return 0.0
    return abs(h) * s5 / math.sqrt((s5 + 0.01 * s3) * 2.0 * n)


@njit(cache=True)
def to_v(t, y, vzs, M, w0):
    """Re-base: w0[0:2N] = y - y_lin(t) (mode by mode, interleaved q, q')."""
    n = M.shape[0]
    for i in range(n):
        ql, pl = ylin(t, vzs, M, i)
        w0[2 * i] = y[i] - ql
        w0[2 * i + 1] = y[n + i] - pl


@njit(cache=True)
def from_v(t, s, w, vzs, M, y):
    """y = y_lin(t + s) + E(s) w."""
    n = M.shape[0]
    for i in range(n):
        ql, pl = ylin(t + s, vzs, M, i)
        dq, dp = prop(s, w[2 * i], w[2 * i + 1], M, i)
        y[i] = ql + dq
        y[n + i] = pl + dp


@njit(cache=True)
def integrate(P, M, n_trans, n_win, per_win, rtol, atol, hmax, h0, out, stats, log):
    """Integrate n_trans + n_win*per_win cycles from the linear steady state.

    out[w] = (amplitude [m], phase [deg], min gap [m], mean force [N], contact fraction,
    RHS per cycle); stats = (force evaluations, accepted steps, rejected steps, events,
    dense outputs, step RHS in contact, within 2 nm, farther)."""
    SAFETY = 0.9
    EXPO = -1.0 / 8.0
    n = M.shape[0]
    nv = 2 * n
    nw = nv + NQ
    K = np.zeros((16, nw))
    Fd = np.zeros((7, nw))
    E = np.zeros((n, 3))
    w0 = np.zeros(nw)
    wn = np.zeros(nw)
    V = np.zeros(nv)
    y = np.zeros(nv)
    yn = np.zeros(nv)
    Y = np.zeros(nv)
    ywin = np.zeros(nv)
    quad = np.zeros(NQ + 1)          # window sums: int F, int F cos, int F sin, int F d', contact
    a0 = P[I_A0]
    lam = P[I_LAM]
    vzs = z_rate(0.0, P)
    for i in range(n):
        y[i], y[n + i] = ylin(0.0, vzs, M, i)
    branch = 0 if gaps(0.0, y, vzs, P, M)[0] > 0.0 else 1
    nfev = 0
    nstep = 0
    nrej = 0
    nev = 0
    nden = 0
    nzero = 0
    hmem = np.zeros(2)
    first = -1
    h = h0
    t = 0.0
    n_total = n_trans + n_win * per_win
    to_v(t, y, vzs, M, w0)
    rhs(t, 0.0, w0, branch, vzs, P, M, K, 0, E)
    nfev += 1
    win = -1
    dmin = 1e300
    nfev_w = 0
    for cyc in range(n_total):
        t_end = TWO_PI * (cyc + 1)
        if cyc >= n_trans and (cyc - n_trans) % per_win == 0:
            win = (cyc - n_trans) // per_win
            for i in range(NQ + 1):
                quad[i] = 0.0
            nfev_w = nfev
            for i in range(nv):
                ywin[i] = y[i]
            dmin = 1e300
        while t < t_end:
            if nstep > 2000 * n_total:
                stats[0] = -1
                return
            clipped = False
            hprop = h
            vnew = z_rate(t, P)
            if vnew != vzs:
                vzs = vnew
                to_v(t, y, vzs, M, w0)
                rhs(t, 0.0, w0, branch, vzs, P, M, K, 0, E)
                nfev += 1
            if h > hmax:
                h = hmax
            g0, gd0 = gaps(t, y, vzs, P, M)
            if P[I_KAPPA] > 0.0 and branch == 0:
                # a priori limit while approaching: the force's time scale is gap / |gap'|
                if gd0 < 0.0 and h * -gd0 > P[I_KAPPA] * (g0 + a0):
                    h = P[I_KAPPA] * (g0 + a0) / -gd0
            if t + h >= t_end * (1.0 - 1e-15):
                h = t_end - t
                clipped = True
            to_v(t, y, vzs, M, w0)
            # row 0 is the FSAL force at t with s = 0 (transform = identity)
            F0 = K[0, nv]
            for i in range(n):
                K[0, 2 * i] = 0.0
                K[0, 2 * i + 1] = M[i, M_G] * F0
            rejected = False
            while True:
                step(t, h, branch, vzs, P, M, K, w0, wn, V, E)
                nfev += 11
                if branch == 1:
                    stats[5] += 11
                elif g0 + a0 < 2e-9:
                    stats[6] += 11
                else:
                    stats[7] += 11
                from_v(t, h, wn, vzs, M, yn)
                en = err_norm(K, h, y, yn, rtol, atol, M)
                if en < 1.0:
                    fac = 10.0 if en == 0.0 else min(10.0, SAFETY * en ** EXPO)
                    if rejected:
                        fac = min(1.0, fac)
                    break
                if nrej < log.shape[0]:
                    log[nrej, 0] = t
                    log[nrej, 1] = h
                    log[nrej, 2] = en
                    log[nrej, 3] = branch
                    log[nrej, 4] = g0
                    log[nrej, 5] = nev
                nrej += 1
                h *= max(0.2, SAFETY * en ** EXPO)
                rejected = True
                clipped = False
            nstep += 1
            hnext = h * fac
            if first >= 0:
                hmem[first] = h * min(fac, 1.5)
                first = -1
            if clipped and not rejected and hnext < hprop:
                hnext = hprop
            # ---- events: gap = a0 at the end, or an extremum of the gap that crosses it ----
            g1, gd1 = gaps(t + h, yn, vzs, P, M)
            out_end = (g1 <= 0.0) if branch == 0 else (g1 > 0.0)
            ext_min = gd0 < 0.0 and gd1 >= 0.0
            ext_max = gd0 > 0.0 and gd1 <= 0.0
            xe = 2.0
            xmin = 2.0
            gmin = 0.0
            if out_end or ext_min or (ext_max and branch == 1):
                dense_prep(t, h, w0, wn, branch, vzs, P, M, K, Fd, V, E)
                nfev += 3
                nden += 1
                xo = -1.0
                if ext_min or ext_max:
                    xx = root(1, 0.0, 1.0, gd0, gd1, t, h, w0, Fd, vzs, P, M, Y)
                    gx = state_at(xx, t, h, w0, Fd, vzs, P, M, Y)[0]
                    if ext_min:
                        xmin = xx
                        gmin = gx
                    if branch == 0 and ext_min and gx < -PEN_EPS:
                        xo = xx
                    elif branch == 1 and ext_max and gx > PEN_EPS:
                        xo = xx
                if xo < 0.0 and out_end:
                    xo = 1.0
                if xo > 0.0 and nzero < 4:
                    go = state_at(xo, t, h, w0, Fd, vzs, P, M, Y)[0]
                    inside0 = (g0 > 0.0) if branch == 0 else (g0 <= 0.0)
                    if inside0:
                        xe = root(0, 0.0, xo, g0, go, t, h, w0, Fd, vzs, P, M, Y)
                    else:
                        xe = 0.0
            if xmin <= xe and xmin < 2.0:
                if gmin + a0 < dmin:
                    dmin = gmin + a0
            if xe < 2.0:
                # event: cut the step at xe, switch branch, restart there
                state_at(xe, t, h, w0, Fd, vzs, P, M, Y)
                for i in range(NQ):
                    quad[i] += dense_eval(xe, w0, Fd, nv + i)
                if branch == 1:
                    quad[NQ] += xe * h
                t = t + xe * h
                for i in range(nv):
                    y[i] = Y[i]
                branch = 1 - branch
                nev += 1
                nzero = nzero + 1 if xe == 0.0 else 0
                to_v(t, y, vzs, M, w0)
                rhs(t, 0.0, w0, branch, vzs, P, M, K, 0, E)
                nfev += 1
                h = hnext
                if hmem[branch] > 0.0 and hmem[branch] < h:
                    h = hmem[branch]
                first = branch
                continue
            nzero = 0
            for i in range(NQ):
                quad[i] += wn[nv + i]
            if branch == 1:
                quad[NQ] += h
            t = t_end if clipped else t + h
            for i in range(nv):
                y[i] = yn[i]
            for i in range(nv, nw):
                K[0, i] = K[NS, i]
            if g1 + a0 < dmin:
                dmin = g1 + a0
            h = hnext
        if win >= 0 and (cyc - n_trans) % per_win == per_win - 1:
            # Fourier integrals of each q_i over the window from its linear ODE (by parts)
            N = per_win
            a = 0.0
            b = 0.0
            for i in range(n):
                c = M[i, M_C]
                w2m1 = M[i, M_W2] - 1.0
                G = M[i, M_G]
                fc = G * quad[1] + G * M[i, M_FD] * math.pi * N * math.cos(M[i, M_PHI])
                fs = G * quad[2] - G * M[i, M_FD] * math.pi * N * math.sin(M[i, M_PHI])
                bc = (y[n + i] + c * y[i]) - (ywin[n + i] + c * ywin[i])
                bs = -(y[i] - ywin[i])
                rc = fc - bc
                rs = fs - bs
                det = w2m1 * w2m1 + c * c
                a += M[i, M_CHI] * (w2m1 * rc - c * rs) / det
                b += M[i, M_CHI] * (c * rc + w2m1 * rs) / det
            dur = TWO_PI * N
            out[win, 0] = 2.0 * math.sqrt(a * a + b * b) / dur * lam
            out[win, 1] = math.degrees(math.atan2(b, a))
            out[win, 2] = dmin
            out[win, 3] = quad[0] / dur
            out[win, 4] = quad[NQ] / dur
            out[win, 5] = (nfev - nfev_w) / N
    stats[0] = nfev
    stats[1] = nstep
    stats[2] = nrej
    stats[3] = nev
    stats[4] = nden


def problem(cfg=None):
    """The Problem of a config dict (default am-approach-basic/1): vedapy's calibration
    (modal_properties, modal_forcing) and DMT constants, one entry per mode."""
    from types import SimpleNamespace
    import vedapy
    from vedapy.api import parse
    from vedapy.cantilever import modal_forcing, modal_properties
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, here)
    from scipy_reference import _dmt_inputs
    if cfg is None:
        cfg = vedapy.examples.load("am-approach-basic/1")
    c = parse(cfg)
    cant, exc, smp = c.cantilever, c.excitation, c.sample
    if len(exc.frequency) != 1 or smp.model != "dmt" or smp.additive:
        raise ValueError("the prototype handles one drive and the plain DMT model only")
    modes = modal_properties(cant.modes, list(cant.k), list(cant.f), list(cant.Q), cant.tip_mass_ratio,
                             None if cant.chi is None else list(cant.chi))
    forcing = modal_forcing(exc.source, modes, list(exc.frequency), list(exc.free_amplitude), cant.observed)
    fd = float(exc.frequency[0])
    lam = float(exc.free_amplitude[0])
    omega = 2.0 * math.pi * fd
    per_mode = []
    for i in range(cant.modes):
        om = float(modes.angular_frequency[i]) / omega
        gain = om ** 2 / (float(modes.stiffness[i]) * lam)
        per_mode.append(dict(om=om, damp=om / float(modes.quality_factor[i]), gain=gain,
                             chi=float(modes.chi[i]) if cant.observed == "photodiode" else 1.0,
                             f_drive=float(forcing.amplitude[i, 0]), phi_drive=float(forcing.phase[i, 0]),
                             drag=gain * float(modes.beta[i]) * float(cant.z_drag) * lam * omega))
    p = _dmt_inputs(smp)
    e_star = 1.0 / ((1 - p["poisson"] ** 2) / p["youngs_modulus"]
                    + (1 - p["tip_poisson"] ** 2) / p["tip_youngs_modulus"])
    return SimpleNamespace(lam=lam, y_base=float(forcing.drive_amplitude[0]) / lam, a0=p["a0"],
                           hr6=p["hamaker"] * p["tip_radius"] / 6.0,
                           k_hertz=4.0 / 3.0 * e_star * math.sqrt(p["tip_radius"]),
                           vz=-float(c.approach.velocity) / (lam * omega), modes=per_mode)


def two_mode_config():
    """am-approach-basic/1's physics with its second flexural mode (f2 = 6.267 f1,
    k2 = 6.267^2 k1, Q2 = 6.267 Q1) through the am-approach-advanced tool."""
    import vedapy
    cfg = vedapy.examples.load("am-approach-basic/1")
    cfg["tool"] = "am-approach-advanced"
    cfg["cantilever"] = {"modes": 2, "k": ["40 N/m", "1571 N/m"], "Q": [400, 2507],
                         "f": ["350 kHz", "2193.4 kHz"]}
    cfg["output"] = {"x_axis": "z"}
    cfg["simulation"] = {"points": 500}
    return cfg


def run(pb, rtol=1e-9, atol=None, hmax=2.0, n_trans=1200, n_win=497, per_win=123, z_start_nm=35.0,
        h0=0.05, kappa=0.5):
    if atol is None:
        atol = rtol * 1e-3
    P, M = make_params(pb, z_start_nm, TWO_PI * n_trans, kappa)
    out = np.zeros((n_win, 6))
    stats = np.zeros(8, dtype=np.int64)
    log = np.zeros((20000, 6))
    integrate(P, M, n_trans, n_win, per_win, rtol, atol, hmax, h0, out, stats, log)
    run.log = log
    z = z_start_nm * 1e-9 + pb.vz * pb.lam * TWO_PI * per_win * (np.arange(n_win) + 0.5)
    return z, out, stats


def compare(a, b):
    """max |dA| [nm], max |dphase| [deg] between two (n, >=2) outputs, all points."""
    n = min(len(a), len(b))
    da = np.abs(a[:n, 0] - b[:n, 0]) * 1e9
    dp = np.abs(a[:n, 1] - b[:n, 1])
    return float(da.max()), float(dp.max()), int(np.argmax(da)), int(np.argmax(dp))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--hmax", type=float, default=2.0)
    ap.add_argument("--kappa", type=float, default=0.5)
    ap.add_argument("--rtols", default="1e-6,1e-7,1e-8,1e-9")
    ap.add_argument("--ref-rtol", type=float, default=1e-12)
    ap.add_argument("--vedapy-ref", default="")
    ap.add_argument("--timing", action="store_true")
    ap.add_argument("--two-mode", action="store_true", help="two_mode_config() instead of am-approach-basic/1")
    args = ap.parse_args()
    pb = problem(two_mode_config() if args.two_mode else None)
    n_win = 40 if args.quick else 497
    n_trans = 1201 if args.two_mode else 1200     # vedapy's transient_cycles for each
    run(pb, n_trans=2, n_win=1, per_win=2)       # compile
    ncyc = n_trans + n_win * 123
    t = time.perf_counter()
    _, ref, st = run(pb, rtol=args.ref_rtol, hmax=args.hmax, n_win=n_win, kappa=args.kappa, n_trans=n_trans)
    print(f"reference rtol {args.ref_rtol:g}: {st[0] / ncyc:.1f} RHS/cycle ({time.perf_counter() - t:.1f} s)")
    vref = None
    if args.vedapy_ref:
        d = np.load(args.vedapy_ref)
        vref = np.stack([d["amp"], d["phase"]], axis=1)[:n_win]
        da, dp, ia, ip = compare(ref, vref)
        print(f"prototype ref vs vedapy ref: max|dA| {da:.2e} nm (pt {ia}), max|dphi| {dp:.2e} deg (pt {ip})")
    for r in [float(x) for x in args.rtols.split(",")]:
        _, o, st = run(pb, rtol=r, hmax=args.hmax, n_win=n_win, kappa=args.kappa, n_trans=n_trans)
        da, dp, ia, ip = compare(o, ref)
        line = (f"rtol {r:g} hmax {args.hmax:g}: RHS/cycle {st[0] / ncyc:6.1f} steps/cycle {st[1] / ncyc:5.2f} "
                f"rej/cycle {st[2] / ncyc:5.3f} events/cycle {st[3] / ncyc:5.3f} dense/cycle {st[4] / ncyc:5.2f} "
                f"(step RHS/cycle: contact {st[5] / ncyc:.0f}, gap<2nm {st[6] / ncyc:.0f}, farther {st[7] / ncyc:.0f}) | "
                f"vs own ref max|dA| {da:.2e} nm (pt {ia}) max|dphi| {dp:.2e} deg (pt {ip})")
        if vref is not None:
            da2, dp2, _, _ = compare(o, vref)
            line += f" | vs vedapy ref {da2:.2e} nm {dp2:.2e} deg"
        print(line, flush=True)
    if args.timing:
        sys.path.insert(0, "/work/shared/benchmarks")
        from yardstick import warm_seconds
        r = float(args.rtols.split(",")[0])
        for rep in range(3):
            ys = warm_seconds(repeats=2)
            best = 1e9
            for _ in range(2):
                t = time.perf_counter()
                run(pb, rtol=r, hmax=args.hmax, n_win=n_win, kappa=args.kappa, n_trans=n_trans)
                best = min(best, time.perf_counter() - t)
            print(f"timing rtol {r:g}: lawson {best:.3f} s, yardstick {ys:.3f} s, ratio {best / ys:.3f}", flush=True)


if __name__ == "__main__":
    main()
