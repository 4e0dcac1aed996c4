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

__all__ = ["Config", "ConfigError", "LintResult", "Selection", "config_for", "selection_for"]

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


@dataclass(frozen=True)
class Selection:
    """Where a file's rule selection comes from: the nearest pyproject.toml (its path and
    bytes, or none) and the command line's ``--enable``/``--disable``. The result cache
    keys on this rather than on the parsed :class:`Config`, so a hit reads no TOML
    (``tomllib`` is 3-6 ms of a ``check`` or ``run`` start; issue 24, target 2). The key is
    finer than the configuration it gives, so a hit is never wrong: an entry is stored only
    after :meth:`config` parsed these very bytes."""

    source: Path | None = None
    data: bytes = b""
    enable: frozenset[str] = field(default_factory=frozenset)
    disable: frozenset[str] = field(default_factory=frozenset)

    def config(self) -> Config:
        """The selection in effect: the file's, with the command line's over it; a
        pyproject.toml that does not parse, or a table of the wrong shape, is a
        :class:`ConfigError` (as a bad ``--disable`` is on the command line)."""
        base = _parsed(self.source, self.data)
        if not self.enable and not self.disable:
            return base
        return base.merged(self.enable, self.disable)

    def merged(self, enable: frozenset[str], disable: frozenset[str]) -> Selection:
        return Selection(self.source, self.data, self.enable | enable, self.disable | disable)


@cache
def selection_for(folder: Path) -> Selection:
    """The nearest pyproject.toml at or above ``folder``, read (not parsed)."""
    for d in (folder, *folder.parents):
        py = d / "pyproject.toml"
        if py.is_file():
            try:
                return Selection(py, py.read_bytes())
            except OSError as err:
                raise ConfigError(f"{py}: cannot read it: {err.strerror or err}") from None
    return Selection()


def config_for(folder: Path) -> Config:
    """``[tool.gmodsctl]`` from the nearest pyproject.toml at or above ``folder``
    (:meth:`Selection.config`)."""
    return selection_for(folder).config()


@cache
def _parsed(py: Path | None, data: bytes) -> Config:
    if py is None:
        return Config()
    import tomllib  # here: only a folder with a pyproject.toml pays for it, on a miss

    try:
        # as read_text would give it: universal newlines
        text = data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")
        table = tomllib.loads(text)
    except UnicodeDecodeError:
        raise ConfigError(f"{py}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{py}: not valid TOML: {err}") from None
    tool = table.get("tool", {})
    if not isinstance(tool, dict) or "gmodsctl" not in tool:
        return Config()
    return _config(py, text, tool["gmodsctl"])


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
