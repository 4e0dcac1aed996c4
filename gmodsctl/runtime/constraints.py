"""The runtime constraint checker: Constraints 5.2-5.5 on the concrete state, evaluated
with the shared rules (:mod:`gmodsctl.semantics.rules`) on Python values."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model
from gmodsctl.runtime.instance import Instance
from gmodsctl.semantics import rules
from gmodsctl.semantics.algebra import PY, Algebra


@dataclass(frozen=True)
class Violation:
    """A Constraint 5.1-5.5 that an instance model breaks, and where."""

    constraint: str
    instance: str
    key: str
    message: str

    def __str__(self) -> str:
        return f"{self.constraint} violated at {self.instance}.{self.key}: {self.message}"


def constraint_terms(m: Model, g: Instance, alg: Algebra[Any, Any]
                     ) -> list[tuple[str, str, Any]]:
    """(constraint, key, holds) for every key of g: Python booleans with the Python
    algebra, z3 terms with the verifier's (bounded model checking)."""
    out: list[tuple[str, str, Any]] = []
    spec_keys = m.goal(g.spec).keys
    parent = g.parent
    for k in sorted(set(g.values) | set(spec_keys) | set(g.trig)):
        has, value = k in g.values, g.values.get(k)
        p_has = parent is not None and k in parent.values
        p_val = parent.values.get(k) if parent is not None else None
        t_has, t_val = k in g.trig, g.trig.get(k)
        m_has, m_val = k in g.mod, g.mod.get(k)
        out.append(("C5.2", k, rules.c52(alg, has=has, in_spec=k in spec_keys)))
        out.append(("C5.3", k, rules.c53(alg, has=has, value=value, parent_has=p_has,
                                         parent=p_val, trig_has=t_has, trig=t_val,
                                         mod_has=m_has, mod=m_val)))
        out.append(("C5.4", k, rules.c54(alg, has=has, value=value, trig_has=t_has,
                                         trig=t_val, mod_has=m_has)))
        out.append(("C5.5", k, rules.c55(alg, has=has, value=value, init=g.init.get(k),
                                         parent_has=p_has, parent=p_val, trig_has=t_has,
                                         mod_has=m_has, mod=m_val)))
    return out


_VERDICTS: dict[tuple[bool, ...], tuple[bool, bool, bool, bool]] = {}
"""C5.2-C5.5 per key on Python values, by the key's *equality signature*. On Python
values the shared rules read a value only through ``alg.eq``, so their result is a
function of which slots are present and which are equal: computed by the rules once per
signature (at most 2^9), then looked up. Same verdicts, a fraction of the cost (the
runtime checker runs after every step)."""


def _key_verdicts(g: Instance, k: str, spec_keys: tuple[str, ...]) -> tuple[bool, ...]:
    values, parent = g.values, g.parent
    has, value = k in values, values.get(k)
    p_val = parent.values.get(k) if parent is not None else None
    t_val, m_val, init = g.trig.get(k), g.mod.get(k), g.init.get(k)
    eq = PY.eq
    sig = (has, k in spec_keys, p_val is not None, k in g.trig, k in g.mod,
           eq(value, p_val), eq(value, t_val), eq(value, m_val), eq(value, init))
    got = _VERDICTS.get(sig)
    if got is None:
        p_has, t_has, m_has = sig[2], sig[3], sig[4]
        got = (rules.c52(PY, has=has, in_spec=sig[1]),
               rules.c53(PY, has=has, value=value, parent_has=p_has, parent=p_val,
                         trig_has=t_has, trig=t_val, mod_has=m_has, mod=m_val),
               rules.c54(PY, has=has, value=value, trig_has=t_has, trig=t_val,
                         mod_has=m_has),
               rules.c55(PY, has=has, value=value, init=init, parent_has=p_has,
                         parent=p_val, trig_has=t_has, mod_has=m_has, mod=m_val))
        _VERDICTS[sig] = got
    return got


def check_instance(m: Model, g: Instance) -> list[Violation]:
    """C5.2-5.5 for every key of g, its spec, its creating trigger and mod(g)."""
    out: list[Violation] = []
    parent = g.parent
    spec_keys = m.goal(g.spec).keys
    keys = g.values.keys() | set(spec_keys) | g.trig.keys()
    failing: list[tuple[str, str]] = []
    for k in keys:
        v = _key_verdicts(g, k, spec_keys)
        if not (v[0] and v[1] and v[2] and v[3]):
            failing.extend((c, k) for c, ok in zip(rules.CONSTRAINTS, v, strict=True)
                           if not ok)
    for c, k in sorted(failing, key=lambda x: (x[1], x[0])):
        value, t_val, m_val = g.values.get(k), g.trig.get(k), g.mod.get(k)
        p_val = parent.values.get(k) if parent is not None else None
        if c == "C5.2":
            what = "the instance has a key its spec goal lacks" if k in g.values else \
                "the instance lacks a key of its spec goal"
        elif c == "C5.3":
            what = (f"value {value!r} comes from neither the parent ({_v(p_val)}), the "
                    f"trigger ({_v(t_val)}) nor mod(g) ({_v(m_val)})")
        elif c == "C5.4":
            what = (f"the trigger carried {_v(t_val)} and no modification of {g.id} set it, "
                    f"but the value is {value!r}")
        else:
            what = (f"value {value!r} changed since init ({_v(g.init.get(k))}) but not by "
                    f"mod(g) ({_v(m_val)})" + ("" if k in g.trig else
                                             f" nor from the parent ({_v(p_val)})"))
        out.append(Violation(c, g.id, k, what))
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
    return sorted(seen.values(), key=lambda g: g.seq)


def _v(value: object) -> str:
    """A value for a message: quoted, or 'no value' (never Python's ``None``)."""
    return "no value" if value is None else repr(value)
