"""The second drive frequency of a bimodal steady state, rounded to a short common period.

With f_2 / f_1 = p / q in lowest terms the tip motion repeats after q cycles of drive 1
(and p of drive 2): q is the winding number (manual III E), and the cycle integrals run
over those q cycles. The ratio is rounded first so that q stays small: to 1, 2 or 3
decimals (ordinary rounding, round half up), or to the closest fraction with q at most a
limit (the best rational approximation, Python's Fraction.limit_denominator).
"""
from __future__ import annotations

import math
from fractions import Fraction

__all__ = ["rounded_ratio"]


def rounded_ratio(ratio: float, decimals: int = 1, max_denominator: int | None = None) -> tuple[int, int]:
    """(p, q) in lowest terms with p / q the rounded ``ratio`` (f_2 / f_1).

    ``max_denominator``: the fraction closest to ``ratio`` with q <= the limit; otherwise
    ``ratio`` rounded half up to ``decimals`` decimals. 6.5 -> (13, 2); 6.249999 -> (25, 4)
    with a limit of 10; 6.24 -> (31, 5) with 1 decimal.
    """
    if max_denominator is not None:
        if max_denominator < 1:
            raise ValueError(f"ratio_max_denominator = {max_denominator}: allowed >= 1")
        f = Fraction(ratio).limit_denominator(max_denominator)
        return f.numerator, f.denominator
    if decimals not in (1, 2, 3):
        raise ValueError(f"ratio_decimals = {decimals}: allowed 1, 2 or 3")
    scale = 10 ** decimals
    num = int(math.floor(ratio * scale + 0.5))
    g = math.gcd(num, scale)
    return num // g, scale // g
