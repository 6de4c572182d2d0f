"""The engine's layout names every position its compiled system writes, and the names
agree with the system's own arrays (sizes) for every combination of blocks."""
import numpy as np
import pytest

from vedapy.engine import system as S
from vedapy.engine.layout import Layout


@pytest.mark.parametrize("n_modes,n_drives,aux,n_lockin,order,n_harm,drive_q", [
    (1, 1, [], 0, 2, 1, False), (3, 2, [4, 0, 2], 2, 4, 5, True), (2, 1, [0], 1, 1, 3, False),
    (1, 1, [], 1, 2, 2, True)])
def test_layout_covers_the_system_arrays(n_modes, n_drives, aux, n_lockin, order, n_harm, drive_q):
    lay = S.system_layout(n_modes, n_drives, aux, n_lockin, order, n_harm, drive_q)
    assert lay.size("monitor") == S.n_monitors(n_modes, n_lockin)
    assert lay.size("history") == S.history_width(n_modes)
    nq = S.n_quadratures(n_modes, n_harm, n_drives if drive_q else 0)
    assert lay.size("quad") == nq
    assert ("drive_phase" in lay.names("quad")) == drive_q
    n_state = 2 * n_modes + 2 * n_drives + sum(aux) + 2 * order * n_lockin + nq
    assert lay.size("state") == n_state
    # every position of the quadratures, monitors and history rows has exactly one name
    for array in ("quad", "monitor", "history"):
        used = np.concatenate([lay.slot(array, name).index for name in lay.names(array)])
        assert np.array_equal(np.sort(used), np.arange(lay.size(array))), array
    # the components' internal states partition the models' block
    parts = [lay.index("state", "aux.contact" if c == 0 else f"aux.{c}") for c in range(len(aux))]
    joined = np.concatenate(parts) if parts else np.array([], dtype=int)
    assert np.array_equal(joined, lay.index("state", "aux"))


def test_get_reads_scalar_and_vector_slots():
    lay = Layout()
    lay.add("quad", "a")
    lay.add("quad", "b", 3)
    lay.add("quad", "c", at=[5, 7])
    data = np.arange(16.0).reshape(2, 8)
    assert np.array_equal(lay.get("quad", data, "a"), [0.0, 8.0])
    assert np.array_equal(lay.get("quad", data, "b"), [[1, 2, 3], [9, 10, 11]])
    assert np.array_equal(lay.get("quad", data, "c"), [[5, 7], [13, 15]])
    assert lay.size("quad") == 8
    with pytest.raises(KeyError, match="no quad slot 'd'; it has a, b, c"):
        lay.get("quad", data, "d")
    with pytest.raises(ValueError, match="declared twice"):
        lay.add("quad", "a")
