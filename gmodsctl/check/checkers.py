"""The rules of ``gmodsctl check``, registered per concern, run over one model."""

from __future__ import annotations

from collections.abc import Callable, Iterable

from gmodsctl.check.czm import check_coverage, check_czm
from gmodsctl.check.exprs import check_exprs
from gmodsctl.check.names import check_names
from gmodsctl.check.props import check_properties
from gmodsctl.check.ranges import check_ranges
from gmodsctl.check.rules import RULES, Rule
from gmodsctl.check.spec import check_params, check_precedes, check_reachability, check_triggers
from gmodsctl.model import Model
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


def check_model(m: Model) -> list[Diagnostic]:
    """Every rule over one parsed model, in a stable order."""
    out: list[Diagnostic] = []
    for checker in CHECKERS:
        out.extend(checker(m))
    return out


__all__ = ["CHECKERS", "RULES", "Rule", "check_model"]
