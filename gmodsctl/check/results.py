"""What linting one file gives, and the rule selection: light data the command line
reads without loading the parser (``check`` on unchanged files, :mod:`.cache`)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

from gmodsctl.check.rules import RULES
from gmodsctl.report.diagnostics import Diagnostic, Severity

if TYPE_CHECKING:
    from gmodsctl.model.spec import Model


@dataclass
class LintResult:
    path: str
    diagnostics: list[Diagnostic]
    model: Model | None = None
    text: str = ""
    suppressed: int = 0

    @property
    def errors(self) -> int:
        return sum(d.severity is Severity.ERROR for d in self.diagnostics)

    @property
    def warnings(self) -> int:
        return sum(d.severity is Severity.WARNING for d in self.diagnostics)


@dataclass(frozen=True)
class Config:
    """Rule selection: ``disable`` switches rules off, ``enable`` switches on the rules
    that are off by default (docs/rules.md)."""

    disable: frozenset[str] = field(default_factory=frozenset)
    enable: frozenset[str] = field(default_factory=frozenset)

    def active(self, code: str) -> bool:
        rule = RULES.get(code)
        on = rule is None or rule.default or code in self.enable or "all" in self.enable
        return on and code not in self.disable

    def merged(self, enable: frozenset[str], disable: frozenset[str]) -> Config:
        """Command-line selection over the file's: the command line wins."""
        return Config((self.disable - enable) | disable, (self.enable - disable) | enable)


@cache
def config_for(folder: Path) -> Config:
    """``[tool.gmodsctl]`` from the nearest pyproject.toml at or above ``folder``."""
    for d in (folder, *folder.parents):
        py = d / "pyproject.toml"
        if py.is_file():
            try:
                data = tomllib.loads(py.read_text(encoding="utf-8"))
            except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError):
                return Config()
            tool = data.get("tool", {}).get("gmodsctl")
            if isinstance(tool, dict):
                disable, enable = tool.get("disable", []), tool.get("enable", [])
                return Config(frozenset(str(c) for c in disable)
                              if isinstance(disable, list) else frozenset(),
                              frozenset(str(c) for c in enable)
                              if isinstance(enable, list) else frozenset())
    return Config()
