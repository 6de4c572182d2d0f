"""Calls through an entry's address pass every argument through unchanged."""
from __future__ import annotations

import numba as nb
import numpy as np
from numba import carray, cfunc

from vedapy.interactions.kernels import KERNEL_IDS, entry_address, kernel_force
from vedapy.interactions.dmt import dmt_force
from vedapy.numerics.fnptr import ENTRY_SIGNATURE, call_entry


def _probe(op, branch, x, y, aux, n_aux, p, n_p):
    a = carray(aux, n_aux)
    q = carray(p, n_p)
    return op * 1e6 + branch * 1e4 + x * 100.0 + y + a.sum() * 1e-2 + q[n_p - 1] * 1e-4 + n_p


PROBE = cfunc(ENTRY_SIGNATURE)(_probe)


@nb.njit
def _call(address, op, branch, x, y, aux, p):
    return call_entry(address, op, branch, x, y, aux, p)


def test_arguments_arrive_unchanged():
    aux = np.array([1.0, 2.0])
    p = np.array([5.0, 7.0, 9.0])
    got = _call(PROBE.address, 3, 2, 0.5, 0.25, aux, p)
    want = 3e6 + 2e4 + 50.0 + 0.25 + 3.0e-2 + 9.0e-4 + 3
    assert got == want
    # slices (views into a larger array) pass their own start and length
    big = np.arange(10.0)
    got = _call(PROBE.address, 0, 0, 0.0, 0.0, big[2:4], big[5:8])
    assert got == (2.0 + 3.0) * 1e-2 + 7.0e-4 + 3


def test_model_entry_equals_its_kernel():
    """The compiled entry of DMT gives exactly the force of dmt_force, in both branches."""
    from vedapy.interactions.dmt import DMTParams
    p = DMTParams().pack()
    aux = np.zeros(0)
    kid = KERNEL_IDS["dmt"]
    assert entry_address(kid) == entry_address(kid)      # compiled once per process
    for branch, gap in [(0, 1e-9), (0, 0.3e-9), (1, 0.1e-9), (1, -0.5e-9)]:
        assert kernel_force(kid, branch, gap, 0.0, aux, p) == dmt_force(branch, gap, 0.0, aux, p)
