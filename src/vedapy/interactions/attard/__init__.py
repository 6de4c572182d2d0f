"""Attard's surface-discretisation model of a viscoelastic sample (manual IV B 8)."""
from .model import AttardParams  # noqa: F401  (registers "attard")
