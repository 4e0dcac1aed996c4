"""What linting one file gives, and the rule selection: light data the command line
reads without loading the parser (``check`` on unchanged files, :mod:`.cache`)."""

from __future__ import annotations

from dataclasses import field
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

from gmodsctl._dataclass import dataclass
from gmodsctl.check.config_error import ConfigError
from gmodsctl.check.rules import RULES
from gmodsctl.report.diagnostics import Diagnostic, Severity

__all__ = ["Config", "ConfigError", "LintResult", "config_for"]

if TYPE_CHECKING:
    from gmodsctl.model.spec import Model


@dataclass
class LintResult:
    """What `check` found in one file, after suppressions and the configuration."""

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


CONFIG_KEYS = ("disable", "enable")


@cache
def config_for(folder: Path) -> Config:
    """``[tool.gmodsctl]`` from the nearest pyproject.toml at or above ``folder``; a
    pyproject.toml that does not parse, or a table of the wrong shape, is a
    :class:`ConfigError` (as a bad ``--disable`` is on the command line)."""
    for d in (folder, *folder.parents):
        py = d / "pyproject.toml"
        if py.is_file():
            import tomllib  # here: only a folder with a pyproject.toml pays for it

            try:
                text = py.read_text(encoding="utf-8")
                data = tomllib.loads(text)
            except OSError as err:
                raise ConfigError(f"{py}: cannot read it: {err.strerror or err}") from None
            except UnicodeDecodeError:
                raise ConfigError(f"{py}: not UTF-8 text") from None
            except tomllib.TOMLDecodeError as err:
                raise ConfigError(f"{py}: not valid TOML: {err}") from None
            tool = data.get("tool", {})
            if not isinstance(tool, dict) or "gmodsctl" not in tool:
                return Config()
            return _config(py, text, tool["gmodsctl"])
    return Config()


def _config(py: Path, text: str, table: object) -> Config:
    def where(key: str) -> str:
        """The line of ``key`` in the [tool.gmodsctl] table (best effort)."""
        lines = text.splitlines()
        inside = False
        for n, line in enumerate(lines, start=1):
            s = line.strip()
            if s.startswith("["):
                inside = s.replace(" ", "") in ("[tool.gmodsctl]",)
            elif inside and (s.startswith(key + " ") or s.startswith(key + "=")):
                return f"{py}:{n}"
        return str(py)

    if not isinstance(table, dict):
        raise ConfigError(f"{where('gmodsctl')}: [tool.gmodsctl] must be a table with "
                          f"{' and '.join(CONFIG_KEYS)}")
    unknown = [k for k in table if k not in CONFIG_KEYS]
    if unknown:
        raise ConfigError(f"{where(unknown[0])}: unknown setting '{unknown[0]}' in "
                          f"[tool.gmodsctl] (the settings: {', '.join(CONFIG_KEYS)})")
    out: dict[str, frozenset[str]] = {}
    for key in CONFIG_KEYS:
        value = table.get(key, [])
        if not isinstance(value, list) or not all(isinstance(c, str) for c in value):
            raise ConfigError(f"{where(key)}: {key} must be a list of rule codes, e.g. "
                              f'{key} = ["no-role"], not {value!r}')
        bad = [c for c in value if c not in RULES and c != "all"]
        if bad:
            from gmodsctl.model.suggest import did_you_mean
            raise ConfigError(f"{where(key)}: unknown rule code '{bad[0]}' in {key}"
                              f"{did_you_mean(bad[0], RULES)} (docs/rules.md)")
        out[key] = frozenset(value)
    return Config(out["disable"], out["enable"])
