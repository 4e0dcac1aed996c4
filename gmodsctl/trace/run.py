"""Running a trace on the interpreter: operations, ``expect`` checks, the runtime
constraint checker, and the numbered log."""

from __future__ import annotations

import operator
from collections.abc import Callable
from dataclasses import field
from pathlib import Path
from typing import Any, cast

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.runtime.constraints import Violation, check_instances, neighbourhood
from gmodsctl.runtime.engine import Engine, Refused, StepResult
from gmodsctl.runtime.instance import State
from gmodsctl.semantics.readings import CORRECTED, Semantics
from gmodsctl.trace import ops as T

_CMP: dict[str, Callable[[Any, Any], bool]] = {
    "==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
    ">": operator.gt, ">=": operator.ge}


@dataclass
class StepLog:
    """One operation of a trace as it ran: whether it passed and what it did."""

    step: int
    line: int
    op: str
    kind: str
    ok: bool = True
    error: str | None = None
    result: StepResult | None = None
    violations: list[Violation] = field(default_factory=list)
    assigned: list[tuple[str, str, str]] = field(default_factory=list)
    unassigned: list[tuple[str, str, str]] = field(default_factory=list)
    """(agent, role, goal) assignments the step made or ended."""


@dataclass
class RunReport:
    """A whole trace's run: its steps and the engine they left."""

    trace: T.Trace
    engine: Engine
    steps: list[StepLog] = field(default_factory=list)

    @property
    def failures(self) -> list[StepLog]:
        return [s for s in self.steps if not s.ok]

    @property
    def first_violation(self) -> tuple[StepLog, Violation] | None:
        for s in self.steps:
            if s.violations:
                return s, s.violations[0]
        return None


class TraceError(Exception):
    """The trace cannot be run at all (its model is missing or broken)."""


def resolve_model_path(trace: T.Trace, override: str | None = None) -> Path:
    raw = override or trace.model_path
    if raw is None:
        raise TraceError(f"{trace.path}: the trace names no model (add `model \"FILE\"` or "
                         "pass --model)")
    p = Path(raw)
    if override is None and not p.is_absolute():
        p = Path(trace.path).parent / p
    return p


LONG_RUN_GC = (50_000, 20, 100)
"""Collector thresholds for a batch run (issue 24): an instance model keeps every
instance for the whole run, so young-generation collections find almost nothing and
their cost grows with the state; fewer of them keep the time per operation flat
(run_linear: 100k operations at 0.93-0.99x the time per operation of 10k, against
1.05-1.07x with the defaults)."""


def for_long_runs() -> None:
    """Set :data:`LONG_RUN_GC` (``gmodsctl run`` does, once per process; a library user
    running long traces may)."""
    import gc

    gc.set_threshold(*LONG_RUN_GC)


def run_trace(trace: T.Trace, model: Model, semantics: Semantics = CORRECTED, *,
              keep_going: bool = False, until: int | None = None,
              check_constraints: bool = True, lenient: bool = False,
              seed: int = 0, observe: Callable[[StepLog, Engine], None] | None = None
              ) -> RunReport:
    """Runs the trace; ``observe`` sees every step's log and the engine right after it
    (``gmodsctl view`` draws each step from it, without re-running the prefix)."""
    engine = Engine(model, semantics, lenient=lenient, seed=seed)
    report = RunReport(trace, engine)
    last: StepResult | None = None
    step = 0
    for op in trace.ops:
        if isinstance(op, T.ModelRef | T.SemanticsOp):
            continue
        step += 1
        if until is not None and step > until:
            break
        log = StepLog(step, op.line, T.source_text(op) or type(op).__name__, _kind(op))
        report.steps.append(log)
        if isinstance(op, T.Expect):
            err = check_expect(engine, op, last)
            if err is not None:
                log.ok, log.error = False, err
        elif isinstance(op, T.ExpectRefused):
            try:
                apply(engine, op.op)
                log.ok, log.error = False, "the operation was carried out, not refused"
            except Refused as refused:
                log.result = StepResult(messages=[f"refused as expected: {refused.reason}"])
        else:
            before = dict(engine.org._all) if isinstance(op, T.Step) and op.ASSIGNS else None
            try:
                log.result = apply(engine, op)
                last = log.result
                if before is not None:
                    after = engine.org._all
                    log.assigned = [(a.agent, a.role, a.goal) for a in after if a not in before]
                    log.unassigned = [(a.agent, a.role, a.goal) for a in before
                                      if a not in after]
            except Refused as refused:
                log.ok, log.error = False, f"refused: {refused.reason}"
                last = None
            if log.ok and check_constraints and log.result is not None:
                log.violations = check_instances(model, neighbourhood(
                    engine.instances, log.result.value_touched()))
                if log.violations:
                    log.ok = False
                    log.error = str(log.violations[0])
        if observe is not None:
            observe(log, engine)
        if not log.ok and not keep_going:
            break
    return report


_OPERATION_TYPES = frozenset(T.OPERATIONS)
"""The exact classes (a set lookup on every step; subclasses go through isinstance)."""


def _kind(op: T.Op) -> str:
    if isinstance(op, T.Step):
        return op.KIND
    return "expect" if isinstance(op, T.Expect | T.ExpectRefused) else type(op).__name__.lower()


def apply(engine: Engine, op: T.Op) -> StepResult:
    """One trace operation on the engine (the library API the REPL also uses)."""
    if type(op) not in _OPERATION_TYPES and not isinstance(op, T.Step):
        raise Refused(f"'{T.source_text(op) or type(op).__name__}' is not an operation")
    return cast(T.Step, op).apply(engine)


def _expect_property(engine: Engine, name: str) -> str | None:
    """``expect property NAME``: the property's state condition holds now
    (:func:`gmodsctl.runtime.props.state_holds`)."""
    from gmodsctl.runtime.props import state_holds, uncovered

    prop = next((p for p in engine.model.properties if p.name == name), None)
    if prop is None:
        names = ", ".join(p.name for p in engine.model.properties) or "none"
        return f"no property {name} (the model's properties: {names})"
    if prop.live:
        return (f"property {name} is a liveness property ({prop.kind}): it is about whole "
                "executions, not one state, so `expect property` cannot check it (verify "
                "does, with a lasso)")
    if state_holds(prop, engine):
        return None
    if prop.kind == "robust":
        agents = [(a.possesses, a.has) for a in engine.org.agents.values()]
        lost = uncovered(engine.model, agents, prop.lose_capability)
        return f"property {name} fails: no agent could achieve {', '.join(lost)}"
    from gmodsctl.runtime.props import Evaluator

    what = {"never": "the state it rules out holds", "always": "its invariant is false",
            "possible": "its target state does not hold"}[prop.kind]
    assert prop.body is not None
    who = Evaluator(engine).culprit(prop.body, True) if prop.kind == "always" else None
    if prop.kind == "never" and isinstance(prop.body, E.Quant) and prop.body.kind == "exists":
        who = Evaluator(engine).culprit(
            E.Quant("forall", prop.body.vars, prop.body.domain, E.Not(prop.body.body)), True)
    return f"property {name} fails here: {what}" + (f" for {who}" if who else "")


def check_expect(engine: Engine, op: T.Expect, last: StepResult | None) -> str | None:
    """None when the expectation holds, else what was actually found."""
    if op.kind == "constraints":
        found = check_instances(engine.model, engine.instances.values())
        return None if not found else f"{len(found)} violation(s); first: {found[0]}"
    if op.kind == "property":
        return _expect_property(engine, op.subject)
    if op.kind == "count":
        if op.subject not in engine.model.goal_index:
            return f"no spec goal {op.subject}"
        n = sum(1 for i in engine.by_spec.get(op.subject, ()) if i.live)
        return None if _CMP[op.cmp](n, int(op.value)) else \
            f"count {op.subject} is {n}, expected {op.cmp} {op.value}"
    if op.kind in ("notified", "not-notified"):
        got = (op.subject, op.value) in (last.notified if last else [])
        if got == (op.kind == "notified"):
            return None
        who = ", ".join(f"{a} of {g}" for a, g in (last.notified if last else [])) or "nobody"
        return f"the last operation notified {who}"
    inst = engine.instances.get(op.subject)
    if inst is None:
        return f"no instance {op.subject}"
    if op.kind == "value":
        if op.key not in inst.values:
            return f"{op.subject} has no key '{op.key}'"
        actual = inst.values[op.key]
        return None if _CMP[op.cmp](actual, op.value) else \
            f"{op.subject}.{op.key} is {actual!r}"
    if op.kind == "state":
        try:
            want = State(op.value)
        except ValueError:
            return f"unknown state '{op.value}' (states: {', '.join(s.value for s in State)})"
        return None if inst.state is want else f"{op.subject} is {inst.state}"
    agents = [a.agent for a in engine.assigned_to(op.subject)]
    if op.kind == "assigned":
        return None if op.value in agents else \
            f"{op.subject} is assigned to {', '.join(agents) or 'nobody'}"
    if op.kind == "unassigned":
        return None if not agents else f"{op.subject} is assigned to {', '.join(agents)}"
    return f"unknown expectation {op.kind}"
