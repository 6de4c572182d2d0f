"""Validated configuration of every tool: pydantic models, TOML load and dump."""
