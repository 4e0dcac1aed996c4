"""The run log (appendix E's spirit), JSONL steps, and the instance tree."""

from __future__ import annotations

import json
from typing import Any

from gmodsctl.runtime.engine import Engine
from gmodsctl.runtime.instance import Instance
from gmodsctl.trace.run import RunReport, StepLog


def inherited(inst: Instance, key: str) -> bool:
    """Marked ``*`` as in appendix E: the value comes from the parent (the key is in the
    parent, not supplied by the creating trigger, not set by a modification of inst)."""
    return inst.parent is not None and key in inst.parent.values and key not in inst.trig \
        and key not in inst.mod


def values_text(inst: Instance) -> str:
    return ", ".join(f"{k}={'*' if inherited(inst, k) else ''}{v}"
                     for k, v in inst.values.items())


def step_lines(engine: Engine, s: StepLog) -> list[str]:
    head = f"{s.step:4}  line {s.line:<4} {s.op}"
    out = [head + ("" if s.ok or s.kind != "expect" else "   FAILED")]
    r = s.result
    pad = " " * 17
    if r is not None:
        if r.created:
            out.append(pad + "created  " + ", ".join(f"{i} ({r.states[i]})" for i in r.created))
        moved = [(i, st) for i, st in r.states.items() if i not in r.created]
        if moved:
            out.append(pad + "states   " + ", ".join(f"{i} {st}" for i, st in moved))
        if r.changed:
            out.append(pad + "changed  " + "; ".join(
                f"{i} " + ", ".join(f"{k}={'*' if r.inherited(i, k) else ''}{v}"
                                    for k, v in kv.items())
                for i, kv in r.changed.items()))
        if r.affected:
            out.append(pad + "affected " + ", ".join(r.affected))
        if r.notified:
            out.append(pad + "notified " + ", ".join(f"{a} of {g}" for a, g in r.notified))
        for msg in r.messages:
            out.append(pad + msg)
    if s.error:
        out.append(pad + ("error    " if s.kind != "expect" else "actual   ") + s.error)
    return out


def render_log(report: RunReport) -> str:
    lines: list[str] = []
    for s in report.steps:
        lines.extend(step_lines(report.engine, s))
    return "\n".join(lines)


def _created(i: Instance, state: str) -> dict[str, Any]:
    """A created instance as the step left it: its values at creation are init(g)
    (Function 5.11; the log is rendered after the run, when values may have changed)."""
    return {"id": i.id, "spec": i.spec, "parent": i.parent.id if i.parent else None,
            "state": state, "values": dict(i.init)}


def step_json(engine: Engine, s: StepLog) -> dict[str, Any]:
    r = s.result
    insts = engine.instances
    return {
        "record": "step",
        "step": s.step, "line": s.line, "op": s.op, "kind": s.kind, "ok": s.ok,
        "error": s.error,
        "created": r.created if r else [],
        "instances": [_created(insts[i], r.states.get(i, insts[i].state).value)
                      for i in r.created if i in insts] if r else [],
        "assigned": [{"agent": a, "role": ro, "goal": g} for a, ro, g in s.assigned],
        "unassigned": [{"agent": a, "role": ro, "goal": g} for a, ro, g in s.unassigned],
        "notifications": [{"agent": a, "goal": g} for a, g in r.notified] if r else [],
        "changed": r.changed if r else {},
        "affected": r.affected if r else [],
        "notified": [list(x) for x in r.notified] if r else [],
        "states": {i: st.value for i, st in r.states.items()} if r else {},
        "messages": r.messages if r else [],
        "violations": [{"constraint": v.constraint, "instance": v.instance, "key": v.key,
                        "message": v.message} for v in s.violations],
    }


def summary_json(report: RunReport, semantics: str) -> dict[str, Any]:
    fails = report.failures
    first = fails[0] if fails else None
    return {"record": "summary", "trace": report.trace.path, "semantics": semantics,
            "steps": len(report.steps), "passed": len(report.steps) - len(fails),
            "failed": len(fails),
            "first_failure": None if first is None else {
                "step": first.step, "line": first.line, "op": first.op,
                "error": first.error}}


def render_jsonl(report: RunReport, semantics: str = "corrected") -> str:
    """One record per step, then a summary record (docs/schemas/run-log.schema.json)."""
    lines = [json.dumps(step_json(report.engine, s), ensure_ascii=False)
             for s in report.steps]
    lines.append(json.dumps(summary_json(report, semantics), ensure_ascii=False))
    return "\n".join(lines)


def state_tree(engine: Engine) -> str:
    if engine.root is None:
        return "(not started)"
    out: list[str] = []
    stack: list[tuple[Instance, int]] = [(engine.root, 0)]
    while stack:
        inst, depth = stack.pop()
        who = ", ".join(f"{a.agent} as {a.role}" for a in engine.assigned_to(inst.id))
        line = f"{'  ' * depth}{inst.id}  {inst.state}"
        if inst.values:
            line += f"  ({values_text(inst)})"
        if who:
            line += f"  [{who}]"
        out.append(line)
        stack.extend((c, depth + 1) for c in reversed(inst.children))
    return "\n".join(out)


def state_json(engine: Engine) -> dict[str, Any]:
    return {
        "instances": [{"id": i.id, "spec": i.spec, "state": i.state.value,
                       "parent": i.parent.id if i.parent else None,
                       "values": i.values, "inherited": [k for k in i.values
                                                         if inherited(i, k)],
                       "init": i.init, "trigger": i.trigger, "trigger_values": i.trig,
                       "mod": i.mod} for i in engine.instances.values()],
        "agents": {a.name: {"type": a.type, "possesses": a.possesses, "has": a.has}
                   for a in engine.org.agents.values()},
        "assignments": [{"agent": a.agent, "role": a.role, "goal": a.goal}
                        for a in engine.org.assignments],
    }
