"""Phase 3c: the GMoDS instance model (§3.2.2) with goal modification (§5.3.2) and the
organization-control interactions of §5.1 (docs/semantics.md)."""

from gmodsctl.runtime.engine import Engine, Refused, StepResult
from gmodsctl.runtime.instance import FINAL, Instance, State

__all__ = ["FINAL", "Engine", "Instance", "Refused", "State", "StepResult"]
