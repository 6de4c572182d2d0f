"""Dense LU with partial pivoting on flat arrays, in place (for the stiff method).

The compiled loop runs without numba's reference counting, so it cannot call
numpy.linalg (which allocates); these work on caller-owned memory: a matrix is
``a[off + i * n + j]``, pivots are stored as floats in ``piv``.
"""
from __future__ import annotations

from .jit import kernel

__all__ = ["lu_factor", "lu_solve"]


@kernel
def lu_factor(a, off, n, piv, poff):
    """Factor the n x n matrix at a[off:] in place (Doolittle, row pivoting).
    Returns False if it is singular to working precision."""
    for k in range(n):
        p = k
        big = abs(a[off + k * n + k])
        for i in range(k + 1, n):
            v = abs(a[off + i * n + k])
            if v > big:
                big = v
                p = i
        piv[poff + k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                tmp = a[off + k * n + j]
                a[off + k * n + j] = a[off + p * n + j]
                a[off + p * n + j] = tmp
        inv = 1.0 / a[off + k * n + k]
        for i in range(k + 1, n):
            m = a[off + i * n + k] * inv
            a[off + i * n + k] = m
            if m != 0.0:
                for j in range(k + 1, n):
                    a[off + i * n + j] -= m * a[off + k * n + j]
    return True


@kernel
def lu_solve(a, off, n, piv, poff, b, boff):
    """Solve A x = b in place (b[boff:boff+n] becomes x) with the factors of lu_factor."""
    for k in range(n):
        p = int(piv[poff + k])
        if p != k:
            tmp = b[boff + k]
            b[boff + k] = b[boff + p]
            b[boff + p] = tmp
    for i in range(n):
        acc = b[boff + i]
        for j in range(i):
            acc -= a[off + i * n + j] * b[boff + j]
        b[boff + i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[boff + i]
        for j in range(i + 1, n):
            acc -= a[off + i * n + j] * b[boff + j]
        b[boff + i] = acc / a[off + i * n + i]
