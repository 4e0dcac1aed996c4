"""The runtime constraint checker: Constraints 5.2-5.5 on the concrete state, evaluated
with the shared rules (:mod:`gmodsctl.semantics.rules`) on Python values."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from gmodsctl.model import Model
from gmodsctl.runtime.instance import Instance
from gmodsctl.semantics import rules
from gmodsctl.semantics.algebra import PY


@dataclass(frozen=True)
class Violation:
    constraint: str
    instance: str
    key: str
    message: str

    def __str__(self) -> str:
        return f"{self.constraint} violated at {self.instance}.{self.key}: {self.message}"


def check_instance(m: Model, g: Instance) -> list[Violation]:
    """C5.2-5.5 for every key of g, its spec, its creating trigger and mod(g)."""
    out: list[Violation] = []
    spec_keys = m.goal(g.spec).keys
    parent = g.parent
    for k in sorted(set(g.values) | set(spec_keys) | set(g.trig)):
        has, value = k in g.values, g.values.get(k)
        p_has = parent is not None and k in parent.values
        p_val = parent.values.get(k) if parent is not None else None
        t_has, t_val = k in g.trig, g.trig.get(k)
        m_has, m_val = k in g.mod, g.mod.get(k)
        if not rules.c52(PY, has=has, in_spec=k in spec_keys):
            what = "the instance has a key its spec goal lacks" if has else \
                "the instance lacks a key of its spec goal"
            out.append(Violation("C5.2", g.id, k, what))
        if not rules.c53(PY, has=has, value=value, parent_has=p_has, parent=p_val,
                         trig_has=t_has, trig=t_val, mod_has=m_has, mod=m_val):
            out.append(Violation("C5.3", g.id, k, f"value {value!r} comes from neither the "
                                 f"parent ({p_val!r}), the trigger ({t_val!r}) nor mod(g) "
                                 f"({m_val!r})"))
        if not rules.c54(PY, has=has, value=value, trig_has=t_has, trig=t_val, mod_has=m_has):
            out.append(Violation("C5.4", g.id, k, f"the trigger carried {t_val!r} and no "
                                 f"modification of {g.id} set it, but the value is {value!r}"))
        if not rules.c55(PY, has=has, value=value, init=g.init.get(k), parent_has=p_has,
                         parent=p_val, trig_has=t_has, mod_has=m_has, mod=m_val):
            out.append(Violation("C5.5", g.id, k, f"value {value!r} changed since init "
                                 f"({g.init.get(k)!r}) but not by mod(g) ({m_val!r})" +
                                 ("" if t_has else f" nor from the parent ({p_val!r})")))
    return out


def check_instances(m: Model, instances: Iterable[Instance]) -> list[Violation]:
    out: list[Violation] = []
    for g in instances:
        out.extend(check_instance(m, g))
    return out


def neighbourhood(instances: dict[str, Instance], ids: Iterable[str]) -> list[Instance]:
    """The instances whose constraints a step can have changed: those it touched and their
    children (C5.3/C5.5 read the parent). Sorted by creation for stable reports."""
    seen: dict[str, Instance] = {}
    for i in ids:
        g = instances.get(i)
        if g is None:
            continue
        seen[g.id] = g
        for c in g.children:
            seen[c.id] = c
    order = {iid: n for n, iid in enumerate(instances)}
    return sorted(seen.values(), key=lambda g: order[g.id])
