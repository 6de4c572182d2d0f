"""Fit dynamic-mechanical (DMA) data to a Prony series (``vedapy fit-prony``).

The generalised Maxwell solid has the relaxation modulus (manual eq. 52)

    psi(t) = G_inf + sum_j G_j exp(-t / tau_j)

and, for harmonic loading at angular frequency omega = 2 pi f (eq. 54-55),

    G'(omega)  = G_inf + sum_j G_j (omega tau_j)^2 / (1 + (omega tau_j)^2)
    G''(omega) = sum_j G_j omega tau_j / (1 + (omega tau_j)^2)

As in the manual (III H 2) the relaxation times are chosen a priori, log-spaced between
``tau_min`` and ``tau_max``; the moduli G_inf, G_j >= 0 then enter linearly and are found
by bounded linear least squares (scipy.optimize.lsq_linear) on the relative residuals
of both moduli (DMA data span decades, so each point weighs by its own size).
``nonlinear=True`` then also adjusts the relaxation times (log tau, within the given
range) with scipy.optimize.least_squares, starting from the linear fit.

The moduli are whatever the data are (shear G or Young's E from a tensile DMA); the
result is written as a ``viscoelastic = { model = "prony", ... }`` line for a config's
``[sample]`` table. Arms that fit to zero are dropped (a config takes positive moduli
only), and at most MAX_PRONY_TERMS arms are fitted: the most a config takes.
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .config.errors import ConfigError
from .interactions.viscoelastic.options import MAX_PRONY_TERMS
from .units import from_si, to_si

__all__ = ["PronySeries", "DMAData", "read_dma_csv", "fit_prony", "prony_moduli", "MAX_PRONY_TERMS"]

# An arm below this fraction of the instantaneous modulus changes no modulus of the fit
# by more than that fraction: it "fits to zero" and is dropped.
NEGLIGIBLE_ARM = 1e-9

_HEADER = re.compile(r"^\s*([A-Za-z_ ]+?)\s*(?:\[(.*)\])?\s*$")
_COLUMNS = {"frequency": "Hz", "storage": "Pa", "loss": "Pa"}


@dataclass(frozen=True)
class DMAData:
    """Storage and loss moduli [Pa] versus frequency [Hz], sorted by frequency."""

    frequency: np.ndarray
    storage: np.ndarray
    loss: np.ndarray
    source: str = ""


@dataclass(frozen=True)
class PronySeries:
    """A generalised Maxwell solid: G_inf [Pa], G_j [Pa], tau_j [s]."""

    modulus_relaxed: float
    moduli: np.ndarray
    relaxation_times: np.ndarray

    def storage(self, frequency):
        """Storage modulus [Pa] at frequency [Hz] (manual eq. 54)."""
        wt = 2.0 * math.pi * np.asarray(frequency, float)[:, None] * self.relaxation_times
        return self.modulus_relaxed + (self.moduli * wt**2 / (1.0 + wt**2)).sum(axis=1)

    def loss(self, frequency):
        """Loss modulus [Pa] at frequency [Hz] (manual eq. 55)."""
        wt = 2.0 * math.pi * np.asarray(frequency, float)[:, None] * self.relaxation_times
        return (self.moduli * wt / (1.0 + wt**2)).sum(axis=1)

    def relaxation(self, t):
        """Relaxation modulus psi(t) [Pa] (manual eq. 52)."""
        t = np.asarray(t, float)[..., None]
        return self.modulus_relaxed + (self.moduli * np.exp(-t / self.relaxation_times)).sum(axis=-1)

    def to_toml(self, comment: str = "") -> str:
        """The series as the ``viscoelastic`` line of a config's ``[sample]`` table, ready to
        paste in place of the line there; E_inf is its ``modulus_relaxed``, so the sample's
        ``youngs_modulus`` is left out (a config that gives both is an error). Moduli are
        written in the one of GPa, MPa, kPa, Pa that suits the instantaneous modulus."""
        top = self.modulus_relaxed + float(self.moduli.sum())
        unit = next(u for u, size in (("GPa", 1e8), ("MPa", 1e5), ("kPa", 1e2), ("Pa", 0.0))
                    if top >= size)

        def array(values, unit):
            # an inline table is one line but for newlines inside its arrays (TOML 1.0)
            items = [f'"{v:.6g} {unit}"' for v in values]
            return "[\n    " + ",\n    ".join(", ".join(items[i:i + 5])
                                              for i in range(0, len(items), 5)) + "]"
        moduli = [from_si(v, unit) for v in self.moduli]
        lines = [f"# {line}" for line in comment.splitlines()] if comment else []
        lines.append('viscoelastic = { model = "prony", '
                     f'modulus_relaxed = "{from_si(self.modulus_relaxed, unit):.6g} {unit}", '
                     f"moduli = {array(moduli, unit)}, "
                     f"relaxation_times = {array(self.relaxation_times, 's')} }}")
        return "\n".join(lines) + "\n"


def prony_moduli(series: PronySeries, frequency) -> tuple[np.ndarray, np.ndarray]:
    """(storage, loss) moduli [Pa] of `series` at `frequency` [Hz]."""
    return series.storage(frequency), series.loss(frequency)


def _column(name: str) -> tuple[str, str] | None:
    m = _HEADER.match(name)
    if not m:
        return None
    key = m.group(1).strip().lower().split()[0]
    for canonical in _COLUMNS:
        if key.startswith(canonical[:4]):
            return canonical, (m.group(2) or _COLUMNS[canonical]).strip()
    return None


def read_dma_csv(path: str | Path) -> DMAData:
    """Read DMA data: a CSV with a header naming the columns frequency, storage and
    loss, each optionally with a unit in brackets (``frequency [Hz], storage [MPa],
    loss [MPa]``; default Hz and Pa). Rows may come in any order.

    Raises ConfigError (naming the file, row and column) for a missing column, a
    non-numeric or non-positive value, or fewer than two distinct frequencies.
    """
    path = Path(path)
    try:
        with path.open(newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except OSError as exc:
        raise ConfigError(f"fit-prony: cannot read {path}: {exc.strerror}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ConfigError(f"fit-prony: {path} is not a CSV text file ({exc})") from None
    if not rows:
        raise ConfigError(f"fit-prony: {path} is empty; expected a header "
                          "'frequency [Hz], storage [Pa], loss [Pa]' and data rows")
    header = [_column(h) for h in rows[0]]
    where = {c[0]: (i, c[1]) for i, c in enumerate(header) if c}
    missing = [c for c in _COLUMNS if c not in where]
    if missing:
        raise ConfigError(f"fit-prony: {path}: header {rows[0]!r} lacks the column(s) "
                          f"{', '.join(missing)} (expected 'frequency [Hz], storage [Pa], loss [Pa]')")
    cols = {c: [] for c in _COLUMNS}
    scale = {}
    for c, (i, unit) in where.items():
        try:
            scale[c] = to_si(f"1 {unit}", _COLUMNS[c], name=f"the unit of column {c}")
        except ValueError as exc:
            raise ConfigError(f"fit-prony: {path}: header {rows[0][i].strip()!r}: {exc}") from None
    for k, row in enumerate(rows[1:], start=2):
        for c, (i, unit) in where.items():
            try:
                cols[c].append(float(row[i]) * scale[c])
            except (ValueError, IndexError):
                raise ConfigError(f"fit-prony: {path}, row {k}: {c} = "
                                  f"{row[i] if i < len(row) else '(missing)'!r} is not a number "
                                  f"(unit {unit})") from None
    f = np.asarray(cols["frequency"])
    e1 = np.asarray(cols["storage"])
    e2 = np.asarray(cols["loss"])
    for name, v, unit in (("frequency", f, "Hz"), ("storage", e1, "Pa"), ("loss", e2, "Pa")):
        bad = np.flatnonzero(~(np.isfinite(v) & (v > 0)))
        if bad.size:
            raise ConfigError(f"fit-prony: {path}, row {bad[0] + 2}: {name} = {v[bad[0]]:g} {unit}; "
                              "must be > 0")
    if np.unique(f).size < 2:
        raise ConfigError(f"fit-prony: {path} has {np.unique(f).size} distinct frequencies; "
                          "at least 2 are needed")
    order = np.argsort(f)
    return DMAData(f[order], e1[order], e2[order], str(path))


def _design(frequency, taus):
    """Rows of the linear model for (G_inf, G_1..G_n): storage block then loss block."""
    wt = 2.0 * math.pi * frequency[:, None] * taus[None, :]
    store = np.hstack([np.ones((frequency.size, 1)), wt**2 / (1.0 + wt**2)])
    loss = np.hstack([np.zeros((frequency.size, 1)), wt / (1.0 + wt**2)])
    return store, loss


def _linear_fit(data: DMAData, taus: np.ndarray) -> np.ndarray:
    from scipy.optimize import lsq_linear
    store, loss = _design(data.frequency, taus)
    a = np.vstack([store / data.storage[:, None], loss / data.loss[:, None]])
    b = np.ones(a.shape[0])
    # scale the unknowns to the data's size for a well-conditioned solve
    scale = float(np.median(np.concatenate([data.storage, data.loss])))
    res = lsq_linear(a * scale, b, bounds=(0.0, np.inf), method="bvls")
    # bvls leaves the moduli it holds at the bound a rounding error below it (-1e-8 Pa)
    return np.maximum(res.x, 0.0) * scale


def fit_prony(data: DMAData, terms: int, tau_min: float, tau_max: float, *,
              nonlinear: bool = False) -> PronySeries:
    """Fit `terms` Maxwell elements with relaxation times log-spaced in [tau_min, tau_max].

    Arms that fit to zero (below NEGLIGIBLE_ARM of the instantaneous modulus) are dropped:
    the series returned has only positive moduli, and may have fewer than `terms` arms.

    Raises ConfigError for terms outside 1..MAX_PRONY_TERMS (the most arms a config
    takes) or a tau range that is not 0 < tau_min < tau_max (tau_min = tau_max is
    allowed for one term).
    """
    if isinstance(terms, bool) or not (isinstance(terms, int) and 1 <= terms <= MAX_PRONY_TERMS):
        raise ConfigError(f"fit-prony: --terms = {terms!r}; allowed 1 to {MAX_PRONY_TERMS} "
                          f"(the most Maxwell arms a config's Prony series takes)")
    if not (tau_min > 0 and tau_max > 0):
        raise ConfigError(f"fit-prony: --tau-min = {tau_min:g} s, --tau-max = {tau_max:g} s; "
                          "relaxation times must be > 0 s")
    if not (tau_min < tau_max or (terms == 1 and tau_min == tau_max)):
        raise ConfigError(f"fit-prony: --tau-min = {tau_min:g} s must be below "
                          f"--tau-max = {tau_max:g} s")
    taus = np.geomspace(tau_min, tau_max, terms)[::-1] if terms > 1 else np.array([tau_min])
    x = _linear_fit(data, taus)
    if nonlinear and terms >= 1:
        from scipy.optimize import least_squares
        lo, hi = math.log(tau_min), math.log(tau_max) if tau_max > tau_min else math.log(tau_min) + 1e-9

        def residual(p):
            g, lt = p[:terms + 1], p[terms + 1:]
            store, loss = _design(data.frequency, np.exp(lt))
            return np.concatenate([store @ g / data.storage - 1.0, loss @ g / data.loss - 1.0])

        p0 = np.concatenate([x, np.clip(np.log(taus), lo, hi)])
        lower = np.concatenate([np.zeros(terms + 1), np.full(terms, lo)])
        upper = np.concatenate([np.full(terms + 1, np.inf), np.full(terms, hi)])
        res = least_squares(residual, p0, bounds=(lower, upper), x_scale="jac")
        x, taus = res.x[:terms + 1], np.exp(res.x[terms + 1:])
        order = np.argsort(taus)[::-1]
        x = np.concatenate([x[:1], x[1:][order]])
        taus = taus[order]
    e_inf, arms, taus = float(x[0]), np.asarray(x[1:], float), np.asarray(taus, float)
    kept = arms > NEGLIGIBLE_ARM * (e_inf + arms.sum())
    if not kept.any():
        raise ConfigError(f"fit-prony: every one of the {terms} Maxwell arms fits to zero: the "
                          f"data show no relaxation between --tau-min = {tau_min:g} s and "
                          f"--tau-max = {tau_max:g} s")
    return PronySeries(e_inf, arms[kept], taus[kept])


def fit_quality(data: DMAData, series: PronySeries) -> dict:
    """RMS and maximum relative deviation of the fitted storage and loss moduli."""
    rs = series.storage(data.frequency) / data.storage - 1.0
    rl = series.loss(data.frequency) / data.loss - 1.0
    return {"storage_rms": float(np.sqrt(np.mean(rs**2))), "storage_max": float(np.abs(rs).max()),
            "loss_rms": float(np.sqrt(np.mean(rl**2))), "loss_max": float(np.abs(rl).max())}


def plot_fit(data: DMAData, series: PronySeries, path: str | Path) -> None:
    """Data (markers) against the fitted storage and loss moduli (lines), log-log."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    f = np.geomspace(data.frequency.min() / 3, data.frequency.max() * 3, 300)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.loglog(data.frequency, data.storage, "o", ms=4, color="C0", label="storage (data)")
    ax.loglog(data.frequency, data.loss, "s", ms=4, color="C1", label="loss (data)")
    ax.loglog(f, series.storage(f), "-", color="C0", label="storage (Prony fit)")
    ax.loglog(f, series.loss(f), "-", color="C1", label="loss (Prony fit)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("modulus [Pa]")
    ax.set_title(f"{series.moduli.size}-term Prony series fit")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
