"""Constraint 5.1 on the specification model, one obligation per goal and trigger.

Decided by set computation (it is a statement about finite key sets). The ``formula``
reading is Eq. 5.1 read for soundness - every key of g has a source: params(g) ⊆
params(parent(g)) ∪ params(t) for each positive trigger t (the equality as printed is the
off-by-default check rule ``C5.1-literal``); the ``prose`` reading is Fig. 5.21's text,
where a key may come from the parent or from *any* trigger (docs/errata.md)."""

from __future__ import annotations

from dataclasses import dataclass

from gmodsctl.model import Model
from verifier.z3api import Verdict


@dataclass
class SpecObligation:
    subject: str
    verdict: Verdict
    detail: str = ""
    line: int = 0


def c51_obligations(m: Model, reading: str = "formula") -> list[SpecObligation]:
    out: list[SpecObligation] = []
    goals = m.goal_index
    for g in m.goals:
        if g.parent is None or goals.get(g.name) is not g:
            continue
        parent_keys = set(goals[g.parent].keys) if g.parent in goals else set()
        trig = m.triggers_to.get(g.name, ())
        if reading == "prose":
            sources = parent_keys | {k for t in trig for k in t.keys}
            missing = [k for k in g.keys if k not in sources]
            out.append(SpecObligation(
                f"goal {g.name}: every key from its parent or some trigger",
                Verdict.VIOLATED if missing else Verdict.PROVED,
                f"no source for {', '.join(missing)}" if missing else "", g.span.line))
            continue
        if not trig:
            missing = [k for k in g.keys if k not in parent_keys]
            out.append(SpecObligation(
                f"goal {g.name}: params(g) ⊆ params({g.parent})",
                Verdict.VIOLATED if missing else Verdict.PROVED,
                f"not in the parent: {', '.join(missing)}" if missing else "", g.span.line))
    for t in m.triggers:
        if t.target not in goals:
            continue
        target = goals[t.target]
        if not t.positive:
            extra = [k for k in t.keys if k not in target.keys]
            out.append(SpecObligation(
                f"trigger {t.event} ({t.source} -x {t.target}): params(t) ⊆ params(g)",
                Verdict.VIOLATED if extra else Verdict.PROVED,
                f"not keys of {t.target}: {', '.join(extra)}" if extra else "", t.span.line))
            continue
        parent_keys = set(goals[target.parent].keys) if target.parent in goals else set()
        if reading == "prose":
            extra = sorted(set(t.keys) - set(target.keys))
            ok = not extra
            detail = f"carries keys {t.target} lacks: {', '.join(extra)}" if extra else ""
            subject = f"trigger {t.event} ({t.source} -> {t.target}): params(t) ⊆ params(g)"
        else:
            sources = parent_keys | set(t.keys)
            missing = [k for k in target.keys if k not in sources]
            ok = not missing
            detail = f"no source for {', '.join(missing)}" if missing else ""
            subject = (f"trigger {t.event} ({t.source} -> {t.target}): params(g) ⊆ "
                       f"params(parent(g)) ∪ params(t)")
        out.append(SpecObligation(subject, Verdict.PROVED if ok else Verdict.VIOLATED,
                                  detail, t.span.line))
    return out
