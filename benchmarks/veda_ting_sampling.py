"""VEDA's sampled Ting integral against the converged one, on a prescribed tap.

VEDA integrates the force of a relaxing Hertz sample (Maxwell, three-element, generalised
Maxwell; manual IV B 4-6, eq. 32-34) from a stack of its samples (module
Viscoelasticity_ting of its source, read for the method: the trapezoid of
psi(t - s) d'(s) sqrt(-d(s)) over the stored samples while the contact grows; while it
shrinks, t1 found by a search of the stored samples for the sign change of
int_t1^t psi(t - s) d'(s) ds with linear interpolation, the force the integral up to t1,
t1 at the last growing sample if the search ends there; no force once it ends at the
first sample, until d > 0 clears the stack; the stack also holds the
state at the integrator's root return where the tip meets the surface, d = 0). This
script re-does that
along a prescribed sinusoidal orbit d(t) = d_min + A (1 - cos w t) of am-scan-basic/2
(the three-element samples of VEDA's example file, its 367 samples per cycle, the
minimum gaps VEDA's run reached) and on finer samplings, where it converges to vedapy's
method-of-dimensionality-reduction force (printed beside it). The differences at 367
samples per cycle are the size of VEDA's discretisation error in that example
(docs/veda-algorithms.md 4.4).

    python benchmarks/veda_ting_sampling.py
"""
from __future__ import annotations

import math

import numpy as np

EV = 1.602176634e-19
R, NU, E1, E2 = 10e-9, 0.3, 0.1e9, 0.1e9          # am-scan-basic/2: tip, sample moduli
F_DRIVE, AMP = 30e3, 27e-9                         # drive, tapping amplitude (0.9 A0)
CASES = {"substrate": (100.0, -1.37e-9), "feature": (10.0, -1.63e-9)}   # eta [Pa s], d_min


def sampled_ting(eta: float, d_min: float, samples_per_cycle: int, offset: float = 0.0):
    """(dissipated energy [eV], peak force [nN], time with d < 0 [us], time with F > 0 [us])
    of one tap, VEDA's way at `samples_per_cycle`, the samples shifted by `offset` of
    their interval from the orbit's minimum."""
    g1, g2 = E1 / (2 * (1 + NU)), E2 / (2 * (1 + NU))
    tau = eta / (g1 + g2)
    e_inf = E1 * E2 / (E1 + E2) / (1 - NU**2)       # rigid tip, as VEDA
    vec_f = 2 * math.sqrt(R) * e_inf

    def psi(t):
        return 1 + (E1 / E2) * np.exp(-t / tau)
    w = 2 * math.pi * F_DRIVE
    dt = 1 / F_DRIVE / samples_per_cycle
    t = (np.arange(-(samples_per_cycle // 2), samples_per_cycle // 2 + 1) + offset) * dt
    d = d_min + AMP * (1 - np.cos(w * t))
    dp = AMP * w * np.sin(w * t)
    force = np.zeros_like(t)
    ts, dps, dfs, lost, n_max = [], [], [], False, None
    for k in range(len(t)):
        if d[k] >= 0:                                 # out of contact: history cleared
            ts, dps, dfs, lost, n_max = [], [], [], False, None
            continue
        if not ts:                                    # VEDA's root return at d = 0 is stored too
            t_c = -math.acos(1 + d_min / AMP) / w
            ts.append(t_c); dps.append(AMP * w * math.sin(w * t_c)); dfs.append(0.0)
        ts.append(t[k]); dps.append(dp[k]); dfs.append(dp[k] * math.sqrt(-d[k]))
        if lost:
            continue
        s, ds, df = np.array(ts), np.array(dps), np.array(dfs)
        if dp[k] <= 0:                                # contact growing
            force[k] = vec_f * np.trapezoid(-psi(t[k] - s) * df, s) if len(s) > 1 else 0.0
            continue
        if n_max is None:
            n_max = len(s) - 1                        # t1 lies in the growing history
        g = psi(t[k] - s) * ds
        residual = np.append(np.cumsum((0.5 * (g[1:] + g[:-1]) * np.diff(s))[::-1])[::-1], 0.0)[:n_max]
        change = np.where(np.sign(residual[:-1]) != np.sign(residual[1:]))[0]
        if len(change):
            j = change[-1]
            t1 = s[j] + (0 - residual[j]) * (s[j + 1] - s[j]) / (residual[j + 1] - residual[j])
        elif abs(residual[-1]) < abs(residual[0]):
            j = n_max - 1                             # t1 at the last growing sample
            t1 = s[j]
        else:
            lost = True                               # t1 before the first sample: released
            continue
        df1 = np.interp(t1, s[j:j + 2], df[j:j + 2])
        force[k] = vec_f * np.trapezoid(np.append(-psi(t[k] - s[:j + 1]) * df[:j + 1],
                                                  -psi(t[k] - t1) * df1), np.append(s[:j + 1], t1))
        if force[k] <= 0:
            force[k], lost = 0.0, True
    energy = -np.trapezoid(force * dp, t) / EV
    return energy, force.max() * 1e9, (d < 0).sum() * dt * 1e6, (force > 0).sum() * dt * 1e6


def mdr(eta: float, d_min: float):
    """The same tap with vedapy's relaxing-sample kernel (256 elements)."""
    from vedapy.config.sample import build_sample
    from vedapy.interactions.prescribed import integrate_prescribed
    comp = build_sample({"model": "hertz", "tip_radius": "10 nm", "youngs_modulus": "0.1 GPa",
                         "poisson": NU, "viscoelastic": {"model": "three-element", "modulus_2": "0.1 GPa",
                                                         "viscosity": f"{eta} Pa s", "elements": 256}}
                        ).components()[0]
    w, period = 2 * math.pi * F_DRIVE, 1 / F_DRIVE
    t = np.linspace(-period / 2, period / 2, 20001)
    path = integrate_prescribed(comp, lambda s: d_min + AMP * (1 - math.cos(w * s)),
                                lambda s: AMP * w * math.sin(w * s), t, rtol=1e-10,
                                max_step=period / 4000, weights=(lambda s, d, r: r,))
    dt = t[1] - t[0]
    return (-path.integrals[0] / EV, path.force.max() * 1e9, (path.gap < 0).sum() * dt * 1e6,
            (path.force > 0).sum() * dt * 1e6)


def main() -> int:
    print(f"{'':10s} {'samples/cycle':>13s} {'E_ts eV':>9s} {'F_max nN':>9s} {'t(d<0) us':>10s} {'t(F>0) us':>10s}")
    for name, (eta, d_min) in CASES.items():
        for n in (367, 1468, 5872):      # averaged over where the samples fall on the orbit
            v = np.mean([sampled_ting(eta, d_min, n, off) for off in np.arange(16) / 16], axis=0)
            print(f"{name:10s} {n:13d} " + " ".join(f"{x:9.4f} " for x in v))
        print(f"{name:10s} {'vedapy (MDR)':>13s} " + " ".join(f"{v:9.4f} " for v in mdr(eta, d_min)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
