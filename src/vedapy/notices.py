"""Warnings about a run: what it did not do as asked, said on the console and in the result.

Every warning vedapy gives is a :class:`VedapyWarning` (Python's ``warnings``), so that
callers can filter, record or raise them; the CLI prints each as one line
``vedapy: warning: ...``.
"""
from __future__ import annotations

import warnings

__all__ = ["VedapyWarning", "UnusedSettingWarning", "ResultWarning", "warn"]


class VedapyWarning(UserWarning):
    """Base of vedapy's warnings."""


class UnusedSettingWarning(VedapyWarning):
    """A config key that was set but has no effect with the other settings of the run
    (a key that a tool never uses is an error instead)."""


class ResultWarning(VedapyWarning):
    """A requested output that the run could not produce as asked (the result's
    attributes say the same)."""


def warn(message: str, category: type[VedapyWarning] = ResultWarning) -> None:
    """Issue a vedapy warning (shown once per distinct message, Python's default)."""
    warnings.warn(message, category, stacklevel=3)
