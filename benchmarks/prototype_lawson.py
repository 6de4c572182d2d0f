"""Prototype: an integrating-factor (Lawson) DOP853 for am-approach-basic/1.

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
NW = 6          # v1, v2 (controlled), int F, int F cos, int F sin, int F d' (quadratures)
TWO_PI = 2.0 * math.pi
PEN_EPS = 1e-14  # nondim: ignore grazing penetrations shallower than this

# parameter vector indices
(I_W2, I_C, I_G, I_CHI, I_FD, I_PHI, I_YB, I_DRAG, I_LAM, I_A0, I_HR6, I_KH,
 I_ZS, I_VZ, I_TR, I_ALPHA, I_WD, I_XR, I_XI, I_QC, I_KAPPA) = range(21)


def make_params(pb, z_start_nm, tau_ramp, kappa=0.0):
    """Parameter vector from a scipy_reference.Problem (Z held until tau_ramp, then ramps)."""
    w2 = pb.om1 ** 2
    c = pb.damp
    alpha = 0.5 * c
    wd = math.sqrt(w2 - alpha * alpha)
    P = np.zeros(21)
    P[I_W2], P[I_C], P[I_G], P[I_CHI] = w2, c, pb.gain, pb.chi
    P[I_FD], P[I_PHI], P[I_YB], P[I_DRAG] = pb.f_drive, pb.phi_drive, pb.y_base, pb.drag
    P[I_LAM], P[I_A0], P[I_HR6], P[I_KH] = pb.lam, pb.a0, pb.hr6, pb.k_hertz
    P[I_ZS], P[I_VZ], P[I_TR] = z_start_nm * 1e-9 / pb.lam, pb.vz, tau_ramp
    P[I_ALPHA], P[I_WD] = alpha, wd
    P[I_KAPPA] = kappa
    # linear steady state X e^{i tau}: X = g F e^{i phi} / (w^2 - 1 + i c)
    X = pb.gain * pb.f_drive * complex(math.cos(pb.phi_drive), math.sin(pb.phi_drive)) / complex(w2 - 1.0, c)
    P[I_XR], P[I_XI] = X.real, X.imag
    return P


@njit(cache=True)
def z_rate(t, P):
    """dZ/dtau of a step that starts at t: 0 while Z is held (t < P[I_TR]), then P[I_VZ]."""
    return 0.0 if t < P[I_TR] * (1.0 - 1e-15) else P[I_VZ]


@njit(cache=True)
def z_of(t, vz, P):
    """Z (nondim) at t in a step whose Z rate is vz (the ramp starts at P[I_TR])."""
    return P[I_ZS] + vz * (t - P[I_TR]), vz


@njit(cache=True)
def ylin(t, vzeff, P):
    """Driven linear steady state (q, q') at t (constant z-drag offset included)."""
    ct = math.cos(t)
    st = math.sin(t)
    q = P[I_XR] * ct - P[I_XI] * st + P[I_DRAG] * vzeff / P[I_W2]
    p = -P[I_XR] * st - P[I_XI] * ct
    return q, p


@njit(cache=True)
def prop(s, v1, v2, P):
    """E(s) (v1, v2): free damped oscillator propagated by s."""
    al = P[I_ALPHA]
    wd = P[I_WD]
    ex = math.exp(-al * s)
    cw = math.cos(wd * s)
    sw = math.sin(wd * s)
    r = al / wd
    q = ex * ((cw + r * sw) * v1 + sw / wd * v2)
    p = ex * (-(P[I_W2] / wd) * sw * v1 + (cw - r * sw) * v2)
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
def rhs(tn, s, V, branch, vzs, P, K, st_):
    """Lawson right-hand side at tau = tn + s for stage state V (v1, v2 only)."""
    al = P[I_ALPHA]
    wd = P[I_WD]
    ex = math.exp(-al * s)
    cw = math.cos(wd * s)
    sw = math.sin(wd * s)
    r = al / wd
    v1 = V[0]
    v2 = V[1]
    dq = ex * ((cw + r * sw) * v1 + sw / wd * v2)
    dp = ex * (-(P[I_W2] / wd) * sw * v1 + (cw - r * sw) * v2)
    t = tn + s
    ct = math.cos(t)
    stt = math.sin(t)
    z, vz = z_of(t, vzs, P)
    q = P[I_XR] * ct - P[I_XI] * stt + P[I_DRAG] * vz / P[I_W2] + dq
    p = -P[I_XR] * stt - P[I_XI] * ct + dp
    lam = P[I_LAM]
    d = lam * (z + q + P[I_YB] * ct)
    ddot = lam * (vz + p - P[I_YB] * stt)
    F = force(d, branch, P)
    g = P[I_G] * F / ex
    K[st_, 0] = -g * sw / wd
    K[st_, 1] = g * (cw + r * sw)
    K[st_, 2] = F
    K[st_, 3] = F * ct
    K[st_, 4] = F * stt
    K[st_, 5] = F * ddot


@njit(cache=True)
def step(tn, h, branch, vzs, P, K, wnew, V):
    """Stages 1..11 and the FSAL stage 12 from v = 0-based quadratures, v(tn) in wnew in."""
    v1 = wnew[0]
    v2 = wnew[1]
    for s in range(1, NS):
        a1 = 0.0
        a2 = 0.0
        for j in range(s):
            a = A_[s, j]
            a1 += a * K[j, 0]
            a2 += a * K[j, 1]
        V[0] = v1 + h * a1
        V[1] = v2 + h * a2
        rhs(tn, C_[s] * h, V, branch, vzs, P, K, s)
    for i in range(NW):
        acc = 0.0
        for j in range(NS):
            acc += B_[j] * K[j, i]
        wnew[i] = (v1 if i == 0 else (v2 if i == 1 else 0.0)) + h * acc
    V[0] = wnew[0]
    V[1] = wnew[1]
    rhs(tn, h, V, branch, vzs, P, K, NS)


@njit(cache=True)
def dense_prep(tn, h, w0, wnew, branch, vzs, P, K, Fd, V):
    for s in range(13, 16):
        a1 = 0.0
        a2 = 0.0
        for j in range(s):
            a = A_[s, j]
            a1 += a * K[j, 0]
            a2 += a * K[j, 1]
        V[0] = w0[0] + h * a1
        V[1] = w0[1] + h * a2
        rhs(tn, C_[s] * h, V, branch, vzs, P, K, s)
    for i in range(NW):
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
def state_at(x, tn, h, w0, Fd, vzs, P):
    """(q, q', gap - a0, gap') at fraction x of the step from the dense output."""
    s = x * h
    t = tn + s
    z, vz = z_of(t, vzs, P)
    ql, pl = ylin(t, vz, P)
    dq, dp = prop(s, dense_eval(x, w0, Fd, 0), dense_eval(x, w0, Fd, 1), P)
    q = ql + dq
    p = pl + dp
    lam = P[I_LAM]
    g = lam * (z + q + P[I_YB] * math.cos(t)) - P[I_A0]
    gd = lam * (vz + p - P[I_YB] * math.sin(t))
    return q, p, g, gd


@njit(cache=True)
def root(kind, xa, xb, ga, gb, tn, h, w0, Fd, vzs, P):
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
        r = state_at(xc, tn, h, w0, Fd, vzs, P)
        gc = r[2] if kind == 0 else r[3]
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
def err_norm(K, h, y, ynew, rtol, atol, P):
    """Hairer's DOP853 error norm, the v-error mapped to y by E(h)."""
    e5 = np.zeros(2)
    e3 = np.zeros(2)
    for i in range(2):
        a5 = 0.0
        a3 = 0.0
        for j in range(13):
            a5 += E5_[j] * K[j, i]
            a3 += E3_[j] * K[j, i]
        e5[i] = a5
        e3[i] = a3
    q5, p5 = prop(h, e5[0], e5[1], P)
    q3, p3 = prop(h, e3[0], e3[1], P)
    s5 = 0.0
    s3 = 0.0
    sc = atol + rtol * max(abs(y[0]), abs(ynew[0]))
    s5 += (q5 / sc) ** 2
    s3 += (q3 / sc) ** 2
    sc = atol + rtol * max(abs(y[1]), abs(ynew[1]))
    s5 += (p5 / sc) ** 2
    s3 += (p3 / sc) ** 2
    if s5 == 0.0 and s3 == 0.0:
        return 0.0
    return abs(h) * s5 / math.sqrt((s5 + 0.01 * s3) * 2.0)


@njit(cache=True)
def integrate(P, n_trans, n_win, per_win, rtol, atol, hmax, h0, out, stats, log):
    """Integrate n_trans + n_win*per_win cycles from the linear steady state.

    out[w] = (amplitude [m], phase [deg], min gap [m], mean force [N], cycles fraction in contact)
    stats = (force evaluations, accepted steps, rejected steps, events, dense outputs)."""
    SAFETY = 0.9
    EXPO = -1.0 / 8.0
    K = np.zeros((16, NW))
    Fd = np.zeros((7, NW))
    w0 = np.zeros(NW)
    wn = np.zeros(NW)
    V = np.zeros(2)
    y = np.zeros(2)
    yn = np.zeros(2)
    quad = np.zeros(5)          # window sums: int F, int F cos, int F sin, int F d', contact
    a0 = P[I_A0]
    lam = P[I_LAM]
    vzs = z_rate(0.0, P)
    z, vz = z_of(0.0, vzs, P)
    y[0], y[1] = ylin(0.0, vz, P)
    branch = 0 if lam * (z + y[0] + P[I_YB]) > a0 else 1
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
    # FSAL: the force and its products at t (K row 0 up to the v-transform, which is 1 at s=0)
    V[0] = 0.0
    V[1] = 0.0
    w0[0] = y[0] - ylin(t, vz, P)[0]
    w0[1] = y[1] - ylin(t, vz, P)[1]
    V[0] = w0[0]
    V[1] = w0[1]
    rhs(t, 0.0, V, branch, vzs, P, K, 0)
    nfev += 1
    win = -1
    yq0 = 0.0
    yp0 = 0.0
    dmin = 1e300
    nfev_w = 0
    for n in range(n_total):
        t_end = TWO_PI * (n + 1)
        if n >= n_trans and (n - n_trans) % per_win == 0:
            win = (n - n_trans) // per_win
            for i in range(5):
                quad[i] = 0.0
            nfev_w = nfev
            yq0 = y[0]
            yp0 = y[1]
            dmin = 1e300
        while t < t_end:
            if nstep > 2000 * n_total:
                stats[0] = -1
                stats[1] = int(t * 1e6)
                stats[2] = int(h * 1e15)
                stats[3] = branch
                stats[4] = nev
                return
            clipped = False
            hprop = h
            if h > hmax:
                h = hmax
            if t + h >= t_end * (1.0 - 1e-15):
                h = t_end - t
                clipped = True
            vnew = z_rate(t, P)
            if vnew != vzs:
                vzs = vnew
                z, vz = z_of(t, vzs, P)
                ql, pl = ylin(t, vz, P)
                V[0] = y[0] - ql
                V[1] = y[1] - pl
                rhs(t, 0.0, V, branch, vzs, P, K, 0)
                nfev += 1
            z, vz = z_of(t, vzs, P)
            ql, pl = ylin(t, vz, P)
            if P[I_KAPPA] > 0.0 and branch == 0:
                # a priori limit while approaching: the force's time scale is gap / |gap'|
                gg = lam * (z + y[0] + P[I_YB] * math.cos(t))
                gdd = lam * (vz + y[1] - P[I_YB] * math.sin(t))
                if gdd < 0.0 and h * -gdd > P[I_KAPPA] * gg:
                    h = P[I_KAPPA] * gg / -gdd
                    clipped = False
            w0[0] = y[0] - ql
            w0[1] = y[1] - pl
            # row 0 is the FSAL force at t with s = 0 (transform = identity)
            gF = P[I_G] * K[0, 2]
            K[0, 0] = 0.0
            K[0, 1] = gF
            rejected = False
            while True:
                wn[0] = w0[0]
                wn[1] = w0[1]
                step(t, h, branch, vzs, P, K, wn, V)
                nfev += 11
                if branch == 1:
                    stats[5] += 11
                elif lam * (z + y[0] + P[I_YB] * math.cos(t)) < 2e-9:
                    stats[6] += 11
                else:
                    stats[7] += 11
                zz, vz1 = z_of(t + h, vzs, P)
                ql1, pl1 = ylin(t + h, vz1, P)
                dq, dp = prop(h, wn[0], wn[1], P)
                yn[0] = ql1 + dq
                yn[1] = pl1 + dp
                en = err_norm(K, h, y, yn, rtol, atol, P)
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
                    log[nrej, 4] = lam * (z + y[0] + P[I_YB] * math.cos(t)) - a0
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
            g0 = lam * (z + y[0] + P[I_YB] * math.cos(t)) - a0
            gd0 = lam * (vz + y[1] - P[I_YB] * math.sin(t))
            g1 = lam * (zz + yn[0] + P[I_YB] * math.cos(t + h)) - a0
            gd1 = lam * (vz1 + yn[1] - P[I_YB] * math.sin(t + h))
            out_end = (g1 <= 0.0) if branch == 0 else (g1 > 0.0)
            ext_min = gd0 < 0.0 and gd1 >= 0.0
            ext_max = gd0 > 0.0 and gd1 <= 0.0
            xe = 2.0
            xmin = 2.0
            gmin = 0.0
            if out_end or ext_min or (ext_max and branch == 1):
                dense_prep(t, h, w0, wn, branch, vzs, P, K, Fd, V)
                nfev += 3
                nden += 1
                xo = -1.0
                if ext_min or ext_max:
                    xx = root(1, 0.0, 1.0, gd0, gd1, t, h, w0, Fd, vzs, P)
                    gx = state_at(xx, t, h, w0, Fd, vzs, P)[2]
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
                    go = state_at(xo, t, h, w0, Fd, vzs, P)[2]
                    inside0 = (g0 > 0.0) if branch == 0 else (g0 <= 0.0)
                    if inside0:
                        xe = root(0, 0.0, xo, g0, go, t, h, w0, Fd, vzs, P)
                    else:
                        xe = 0.0
            if xmin <= xe and xmin < 2.0:
                if gmin + a0 < dmin:
                    dmin = gmin + a0
            if xe < 2.0:
                # event: cut the step at xe, switch branch, restart there
                r = state_at(xe, t, h, w0, Fd, vzs, P)
                for i in range(4):
                    quad[i] += dense_eval(xe, w0, Fd, 2 + i)
                if branch == 1:
                    quad[4] += xe * h
                t = t + xe * h
                y[0] = r[0]
                y[1] = r[1]
                branch = 1 - branch
                nev += 1
                nzero = nzero + 1 if xe == 0.0 else 0
                V[0] = 0.0
                V[1] = 0.0
                # force at the event in the new branch (v = 0 there by re-basing)
                zt, vzt = z_of(t, vzs, P)
                qlt, plt = ylin(t, vzt, P)
                V[0] = y[0] - qlt
                V[1] = y[1] - plt
                rhs(t, 0.0, V, branch, vzs, P, K, 0)
                nfev += 1
                h = hnext
                if hmem[branch] > 0.0 and hmem[branch] < h:
                    h = hmem[branch]
                first = branch
                continue
            nzero = 0
            for i in range(4):
                quad[i] += wn[2 + i]
            if branch == 1:
                quad[4] += h
            t = t_end if clipped else t + h
            y[0] = yn[0]
            y[1] = yn[1]
            for i in range(2, NW):
                K[0, i] = K[NS, i]
            gend = g1 + a0
            if gend < dmin:
                dmin = gend
            h = hnext
        if win >= 0 and (n - n_trans) % per_win == per_win - 1:
            # Fourier integrals of q over the window from the linear ODE (by parts)
            N = per_win
            c = P[I_C]
            w2m1 = P[I_W2] - 1.0
            G = P[I_G]
            fc = G * quad[1] + G * P[I_FD] * math.pi * N * math.cos(P[I_PHI])
            fs = G * quad[2] - G * P[I_FD] * math.pi * N * math.sin(P[I_PHI])
            bc = (y[1] + c * y[0]) - (yp0 + c * yq0)
            bs = -(y[0] - yq0)
            rc = fc - bc
            rs = fs - bs
            det = w2m1 * w2m1 + c * c
            Cq = (w2m1 * rc - c * rs) / det
            Sq = (c * rc + w2m1 * rs) / det
            a = P[I_CHI] * Cq
            b = P[I_CHI] * Sq
            dur = TWO_PI * N
            out[win, 0] = 2.0 * math.sqrt(a * a + b * b) / dur * lam
            out[win, 1] = math.degrees(math.atan2(b, a))
            out[win, 2] = dmin
            out[win, 3] = quad[0] / dur
            out[win, 4] = quad[4] / dur
            out[win, 5] = (nfev - nfev_w) / N
    stats[0] = nfev
    stats[1] = nstep
    stats[2] = nrej
    stats[3] = nev
    stats[4] = nden


def problem():
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, here)
    from scipy_reference import problem_from_example
    return problem_from_example("am-approach-basic/1")


def run(pb, rtol=1e-9, atol=None, hmax=1.0, n_trans=1200, n_win=497, per_win=123, z_start_nm=35.0,
        h0=0.05, kappa=0.0):
    if atol is None:
        atol = rtol * 1e-3
    P = make_params(pb, z_start_nm, TWO_PI * n_trans, kappa)
    out = np.zeros((n_win, 6))
    stats = np.zeros(8, dtype=np.int64)
    log = np.zeros((20000, 6))
    integrate(P, n_trans, n_win, per_win, rtol, atol, hmax, h0, out, stats, log)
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
    args = ap.parse_args()
    pb = problem()
    n_win = 40 if args.quick else 497
    run(pb, n_trans=2, n_win=1, per_win=2)       # compile
    ncyc = 1200 + n_win * 123
    t = time.perf_counter()
    _, ref, st = run(pb, rtol=args.ref_rtol, hmax=args.hmax, n_win=n_win, kappa=args.kappa)
    print(f"reference rtol {args.ref_rtol:g}: {st[0] / ncyc:.1f} RHS/cycle ({time.perf_counter() - t:.1f} s)")
    vref = None
    if args.vedapy_ref:
        d = np.load(args.vedapy_ref)
        vref = np.stack([d["amp"], d["phase"]], axis=1)[:n_win]
        da, dp, ia, ip = compare(ref, vref)
        print(f"prototype ref vs vedapy ref: max|dA| {da:.2e} nm (pt {ia}), max|dphi| {dp:.2e} deg (pt {ip})")
    for r in [float(x) for x in args.rtols.split(",")]:
        _, o, st = run(pb, rtol=r, hmax=args.hmax, n_win=n_win, kappa=args.kappa)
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
                run(pb, rtol=r, hmax=args.hmax, n_win=n_win, kappa=args.kappa)
                best = min(best, time.perf_counter() - t)
            print(f"timing rtol {r:g}: lawson {best:.3f} s, yardstick {ys:.3f} s, ratio {best / ys:.3f}", flush=True)


if __name__ == "__main__":
    main()
