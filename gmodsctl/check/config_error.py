"""The error of a ``[tool.gmodsctl]`` that cannot be used: its own module, so the CLI can
name it without loading the rules (startup time)."""

from __future__ import annotations


class ConfigError(Exception):
    """A ``[tool.gmodsctl]`` that cannot be used: where and what was expected (issue 28:
    a malformed table, ``disable = "C5.1"`` or an unknown code was ignored silently)."""
