"""The rules of ``gmodsctl check``, registered per concern, run over one model."""

from __future__ import annotations

import gc
from collections.abc import Callable, Iterable

from gmodsctl.check import czm, exprs, names, ranges, spec
from gmodsctl.check.czm import check_coverage, check_czm
from gmodsctl.check.exprs import check_exprs
from gmodsctl.check.incremental import Part, PartCache
from gmodsctl.check.names import check_names
from gmodsctl.check.props import check_properties
from gmodsctl.check.ranges import check_ranges
from gmodsctl.check.rules import RULES, Rule
from gmodsctl.check.spec import check_params, check_precedes, check_reachability, check_triggers
from gmodsctl.model import Model
from gmodsctl.model.lines import line_map
from gmodsctl.report.diagnostics import Diagnostic

Checker = Callable[[Model], Iterable[Diagnostic]]

CHECKERS: tuple[Checker, ...] = (
    check_names,
    check_params,
    check_triggers,
    check_precedes,
    check_reachability,
    check_czm,
    check_exprs,
    check_coverage,
    check_properties,
    check_ranges,
)


_ORG = ("capabilities", "attributes", "characteristics", "tables", "pmfs", "roles",
        "agent_types", "agents")
DEPENDS: dict[str, tuple[str, ...]] = {
    "check_names": ("goals", "triggers", "precedes", *_ORG),
    "check_params": ("goals", "triggers"),
    "check_triggers": ("goals", "triggers"),
    "check_precedes": ("goals", "precedes"),
    "check_reachability": ("goals", "triggers"),
    "check_czm": ("goals", "pmfs", "roles"),
    "check_exprs": ("goals", "attributes", "capabilities", "characteristics", "tables",
                    "pmfs", "roles"),
    "check_coverage": ("goals", "capabilities", "attributes", "characteristics", "roles",
                       "agent_types", "agents"),
    "check_properties": ("goals", "triggers", "precedes", "properties"),
    "check_ranges": ("goals", "attributes", "capabilities", "characteristics", "tables",
                     "pmfs", "roles", "agents", "agent_types"),
}
"""The model's fields each checker reads (its diagnostics are a function of them alone).
``tests/check/test_rule_cache.py`` records every field read while each checker runs over
every shipped and test model and fails if one is missing here."""


PARTS: dict[str, tuple[Part, ...]] = {
    "check_names": names.PARTS,
    "check_params": spec.PARAMS,
    "check_triggers": spec.TRIGGERS,
    "check_reachability": spec.REACHABILITY,
    "check_czm": czm.CZM,
    "check_exprs": exprs.EXPRS,
    "check_coverage": czm.COVERAGE,
    "check_ranges": ranges.RANGES,
}
"""The checkers written as parts (gmodsctl/check/incremental.py): the language server
re-checks only the declarations an edit can affect."""


def check_model(m: Model, cache: RuleCache | None = None) -> list[Diagnostic]:
    """Every rule over one parsed model, in a stable order. With ``cache`` (the language
    server keeps one per document), a checker whose fields hold the very objects of the
    previous version is not run again, and a checker written as parts runs them on the
    delta from the previous version: the diagnostics are the ones a fresh check gives.

    The collector is paused meanwhile: the checks allocate many small acyclic objects
    (and the parts' state), and every collection would walk the whole model."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        found = _check_model(m, cache)
        lm = line_map(m)    # the language server's parser reads at read lines: the
        if lm is not None:  # diagnostics say the text's (gmodsctl/model/lines.py)
            found = [d.relocated(lm) for d in found]
        return found
    finally:
        if was_enabled:
            gc.enable()


def _check_model(m: Model, cache: RuleCache | None) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    if cache is None:
        for checker in CHECKERS:
            out.extend(checker(m))
        return out
    cache.parts.begin(m)
    for checker in CHECKERS:
        parts = PARTS.get(checker.__name__)
        out.extend(cache.run(checker, m) if parts is None else
                   cache.parts.run(checker.__name__, parts, m))
    cache.parts.end()
    return out


class RuleCache:
    """The last version's inputs and diagnostics per checker. The incremental parser keeps
    the objects of every declaration whose text and line did not change, so the same
    objects mean the same declarations at the same places: the same diagnostics, spans
    included (docs/editors.md)."""

    def __init__(self) -> None:
        self._last: dict[str, tuple[tuple[tuple[object, ...], ...], list[Diagnostic]]] = {}
        self.reused = 0
        self.parts = PartCache()

    def run(self, checker: Checker, m: Model) -> list[Diagnostic]:
        deps = DEPENDS.get(checker.__name__)
        if deps is None:
            return list(checker(m))
        key = tuple(getattr(m, f) for f in deps)
        old = self._last.get(checker.__name__)
        if old is not None and all(len(a) == len(b) and
                                   all(x is y for x, y in zip(a, b, strict=True))
                                   for a, b in zip(old[0], key, strict=True)):
            self.reused += 1
            return list(old[1])
        found = list(checker(m))
        self._last[checker.__name__] = (key, found)
        return list(found)


__all__ = ["CHECKERS", "DEPENDS", "PARTS", "RULES", "Rule", "RuleCache", "check_model"]
