"""Where the engine keeps each named quantity: the layout of its arrays.

The compiled system writes its state vector, per-period quadratures and monitors and
time-history rows at fixed positions. Everything outside the engine (observables,
results, tools) reads them by name through a :class:`Layout`, never by position, so
that a block can add or move a quantity without any reader changing.

Four arrays are laid out:

``state``    the ODE state vector (modes, drive phases, models' internal states, lock-in
             filters, then the quadratures)
``quad``     the per-period quadratures (``PeriodRecord.quad``, columns)
``monitor``  the per-period monitors (``PeriodRecord.mon``, columns)
``history``  a time-history row (``PeriodRecord.history``, last axis)

A slot is one index, a contiguous range or an index array (per-mode quantities that are
interleaved with others); :meth:`Layout.get` returns the data at it, with the slot's
entries on the last axis (a scalar slot drops that axis).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Slot", "Layout", "ARRAYS"]

ARRAYS = ("state", "quad", "monitor", "history")


@dataclass(frozen=True)
class Slot:
    """One named quantity: its positions in an array, its SI unit and its meaning."""

    index: np.ndarray        # positions (1-D int array)
    scalar: bool             # one value (get() drops the last axis)
    units: str
    doc: str


class Layout:
    """Named slots of the engine's arrays (see the module docstring)."""

    def __init__(self):
        self._slots: dict[str, dict[str, Slot]] = {a: {} for a in ARRAYS}
        self._size = dict.fromkeys(ARRAYS, 0)

    def add(self, array: str, name: str, size: int | None = None, *, at=None, units: str = "",
            doc: str = "") -> Slot:
        """Declare `name` in `array`: the next `size` positions (None: one scalar), or the
        positions `at` (an int or a sequence) where the compiled code keeps it."""
        if name in self._slots[array]:
            raise ValueError(f"{array} slot {name!r} declared twice")
        if at is None:
            n = 1 if size is None else int(size)
            index = np.arange(self._size[array], self._size[array] + n)
            scalar = size is None
        else:
            index = np.atleast_1d(np.asarray(at, dtype=np.int64))
            scalar = np.ndim(at) == 0
        slot = Slot(index, scalar, units, doc)
        self._slots[array][name] = slot
        if index.size:
            self._size[array] = max(self._size[array], int(index.max()) + 1)
        return slot

    def slot(self, array: str, name: str) -> Slot:
        try:
            return self._slots[array][name]
        except KeyError:
            raise KeyError(f"the engine has no {array} slot {name!r}; it has "
                           f"{', '.join(self._slots[array]) or 'none'}") from None

    def index(self, array: str, name: str):
        """The position (scalar slot) or the positions (an index array) of `name`."""
        s = self.slot(array, name)
        return int(s.index[0]) if s.scalar else s.index

    def get(self, array: str, data, name: str):
        """The values of `name` in `data` (the array's positions on the last axis)."""
        return np.asarray(data)[..., self.index(array, name)]

    def size(self, array: str) -> int:
        """Length of the array (one past the highest declared position)."""
        return self._size[array]

    def names(self, array: str) -> list[str]:
        return list(self._slots[array])

    def describe(self) -> str:
        """A table of every slot (for docs and debugging)."""
        lines = []
        for a in ARRAYS:
            for name, s in self._slots[a].items():
                pos = str(int(s.index[0])) if s.scalar else f"{s.index.tolist()}"
                lines.append(f"{a:8s} {name:22s} {pos:14s} [{s.units}] {s.doc}")
        return "\n".join(lines)
