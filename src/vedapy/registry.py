"""A small name -> object registry with a decorator, used for models and tools.

A name can also be declared with the module that registers it (``declare``): the module
is imported on the first ``get`` of that name, so that a run imports the models and tools
it uses, not all of them, while ``names()`` and ``in`` know every name from the start.
"""
from __future__ import annotations

import difflib
import importlib
from typing import Callable, Generic, Iterator, TypeVar

T = TypeVar("T")

__all__ = ["Registry", "did_you_mean"]


def did_you_mean(name: str, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest choice, or an empty string."""
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


class Registry(Generic[T]):
    """Objects registered by name, e.g. ``@MODELS.register("dmt")``."""

    def __init__(self, kind: str):
        self.kind = kind
        self._items: dict[str, T] = {}
        self._declared: dict[str, str] = {}      # name -> module that registers it (not loaded yet)

    def register(self, name: str) -> Callable[[T], T]:
        def deco(obj: T) -> T:
            if name in self._items:
                raise ValueError(f"{self.kind} {name!r} is registered twice")
            self._items[name] = obj
            return obj
        return deco

    def add(self, name: str, obj: T) -> T:
        return self.register(name)(obj)

    def declare(self, module: str, *names: str) -> None:
        """Names that module ``module`` (absolute, dotted) registers when imported."""
        for name in names:
            if name in self._declared or name in self._items:
                raise ValueError(f"{self.kind} {name!r} is declared twice")
            self._declared[name] = module

    def get(self, name: str) -> T:
        try:
            return self._items[name]
        except KeyError:
            pass
        module = self._declared.get(name)
        if module is None:
            raise ValueError(
                f"unknown {self.kind} {name!r}{did_you_mean(name, self.names())}; "
                f"known: {', '.join(self.names())}")
        importlib.import_module(module)
        if name not in self._items:
            raise RuntimeError(f"module {module} was declared to register {self.kind} {name!r} "
                               "but does not")
        return self._items[name]

    def names(self) -> list[str]:
        return sorted(set(self._items) | set(self._declared))

    def __contains__(self, name: str) -> bool:
        return name in self._items or name in self._declared

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())
