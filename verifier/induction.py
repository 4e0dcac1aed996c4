"""The inductive proof of C5.2-C5.5 on a symbolic window (docs/verifier.md).

The constraints read one instance g, its parent P, g's creating trigger, mod(g) and
init(g). Every operation changes the values of g and P only as the shared rules say,
given at most a *wave* arriving at P from above (left symbolic: any chain of ancestors).
So "the constraints hold at every instance after every operation, if they held before"
is decided per spec edge (parent spec, spec), per operation, per key - for trees of any
size and depth. Obligations with the same key signature are the same formula up to
renaming, so each signature is solved once.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from gmodsctl.model import Model
from gmodsctl.semantics import rules
from gmodsctl.semantics.readings import Semantics
from verifier.z3api import Outcome, Prover, Verdict, Z3Algebra

OPERATIONS = ("create", "modify-self", "modify-parent", "modify-ancestor")
CHECKS = ("C5.2", "C5.3", "C5.4", "C5.5", "init", "source")
"""Two auxiliary lemmas make the invariant inductive (docs/verifier.md): ``init`` -
init(g) never changes, and a key the creating trigger carried has init = the trigger's
value; ``source`` - a key of g that its trigger did not carry is a key of its parent."""

EXTRA_KEY = "·other"  # stands for every key the goals of the window do not have


@dataclass(frozen=True)
class Creator:
    """How an instance of a spec goal comes to be: its trigger-key pattern."""

    name: str               # "trigger e", "parent", "start", "create"
    keys: frozenset[str] | None  # None: supervisor create (any subset of the spec's keys)


def creators(m: Model, spec: str) -> list[Creator]:
    g = m.goal(spec)
    out: list[Creator] = []
    if g.parent is None:
        out.append(Creator("start", frozenset(g.keys)))
        return out
    for t in m.triggers_to.get(spec, ()):
        out.append(Creator(f"trigger {t.event}", frozenset(m.taken_keys(t))))
    if not m.is_triggered(spec):
        out.append(Creator("parent", frozenset()))
    out.append(Creator("create", None))
    return out


@dataclass
class KeyResult:
    key: str
    outcome: Outcome
    failing: tuple[str, ...] = ()       # which checks fail (when violated)
    witness: dict[str, str] = field(default_factory=dict)


@dataclass(slots=True)
class Obligation:
    """edge x operation x check, with the keys it was decided on."""

    parent: str | None
    spec: str
    operation: str
    check: str
    verdict: Verdict = Verdict.PROVED
    key: str | None = None
    detail: str = ""
    assumed: str = ""

    @property
    def edge(self) -> str:
        return f"{self.parent or '(none)'} -> {self.spec}"


Row = tuple[str, str, Verdict, str | None, str, str]
"""(operation, check, verdict, key, detail, assumed) of one obligation of an edge."""


@dataclass
class InductionReport:
    """Per spec edge, its obligations' rows. Edges with the same rows share one tuple, so
    a model of 100k goals holds a few row tuples, not millions of obligation objects
    (``obligations`` builds them on demand)."""

    edges: list[tuple[str | None, str, tuple[Row, ...]]]
    queries: int
    seconds: float
    signatures: int
    demoted: str = ""
    """Set when the engine disagrees with the proved rules: every proved obligation is
    then reported unknown, with this reason (verifier.run.summarise)."""

    @property
    def obligations(self) -> list[Obligation]:
        out = []
        for parent, spec, rows in self.edges:
            for op, check, verdict, key, detail, assumed in rows:
                if self.demoted and verdict is Verdict.PROVED:
                    verdict, detail = Verdict.UNKNOWN, self.demoted
                out.append(Obligation(parent, spec, op, check, verdict, key, detail,
                                      assumed))
        return out

    @property
    def count(self) -> int:
        return sum(len(rows) for _, _, rows in self.edges)


class _Window:
    """Symbolic slots for one key of g and its parent P."""

    def __init__(self, alg: Z3Algebra, k: str) -> None:
        a = alg
        self.has, self.val, self.init = a.boolean(f"g.has.{k}"), a.value(f"g.{k}"), \
            a.value(f"init(g).{k}")
        self.trig_has, self.trig = a.boolean(f"trig(g).has.{k}"), a.value(f"trig(g).{k}")
        self.mod_has, self.mod = a.boolean(f"mod(g).has.{k}"), a.value(f"mod(g).{k}")
        self.p_has, self.p_val = a.boolean(f"P.has.{k}"), a.value(f"P.{k}")
        self.p_trig_has = a.boolean(f"trig(P).has.{k}")
        self.p_mod_has, self.p_mod, self.p_init = a.boolean(f"mod(P).has.{k}"), \
            a.value(f"mod(P).{k}"), a.value(f"init(P).{k}")


def _creator_constraint(alg: Z3Algebra, flag: Any, cs: list[Creator], k: str,
                        in_spec: bool) -> Any:
    options = []
    for c in cs:
        if c.keys is None:
            options.append(alg.implies(flag, in_spec))
        else:
            options.append(alg.iff(flag, k in c.keys))
    return alg.or_(*options) if options else alg.not_(flag)


def _invariant(alg: Z3Algebra, *, in_spec: bool, has: Any, val: Any, init: Any, trig_has: Any,
               trig: Any, mod_has: Any, mod: Any, p_has: Any, p_val: Any
               ) -> dict[str, Any]:
    return {
        "C5.2": rules.c52(alg, has=has, in_spec=in_spec),
        "C5.3": rules.c53(alg, has=has, value=val, parent_has=p_has, parent=p_val,
                          trig_has=trig_has, trig=trig, mod_has=mod_has, mod=mod),
        "C5.4": rules.c54(alg, has=has, value=val, trig_has=trig_has, trig=trig,
                          mod_has=mod_has),
        "C5.5": rules.c55(alg, has=has, value=val, init=init, parent_has=p_has, parent=p_val,
                          trig_has=trig_has, mod_has=mod_has, mod=mod),
        "init": alg.implies(alg.and_(trig_has, has), alg.eq(init, trig)),
        "source": alg.implies(alg.and_(has, alg.not_(trig_has)), p_has),
    }


def _obligation(alg: Z3Algebra, sem: Semantics, op: str, k: str, *, in_g: bool, in_p: bool,
                root: bool, g_creators: list[Creator], p_creators: list[Creator],
                creator: Creator | None, in_pp: bool = False, in_above: bool = False
                ) -> tuple[list[Any], dict[str, Any], _Window]:
    """``in_pp``: the parent of P's spec has k; ``in_above``: some proper ancestor of P's
    spec has k (where a modification reaching P from above can start)."""
    """Hypotheses and the per-check goals of one (operation, key) window."""
    w = _Window(alg, k)
    hyps: list[Any] = []
    p_has = False if root else w.p_has
    if not root:
        hyps.append(alg.iff(w.p_has, in_p))
        hyps.append(_creator_constraint(alg, w.p_trig_has, p_creators, k, in_p))
    if op == "create":
        assert creator is not None
        if creator.keys is None:
            trig_has: Any = w.trig_has
            hyps.append(alg.implies(trig_has, in_g))
            # a supervisor create refuses a key with no value given and none to inherit
            hyps.append(alg.implies(alg.and_(in_g, alg.not_(trig_has)), p_has))
        else:
            trig_has = k in creator.keys
        fresh = alg.value(f"fresh.{k}")
        val = rules.created_value(alg, sem, trig_has=trig_has, trig=w.trig, parent_has=p_has,
                                  parent=w.p_val, fresh=fresh)
        goals = _invariant(alg, in_spec=in_g, has=in_g, val=val, init=val, trig_has=trig_has,
                           trig=w.trig, mod_has=False, mod=w.mod, p_has=p_has, p_val=w.p_val)
        return hyps, goals, w
    before = _invariant(alg, in_spec=in_g, has=w.has, val=w.val, init=w.init,
                        trig_has=w.trig_has, trig=w.trig, mod_has=w.mod_has, mod=w.mod,
                        p_has=p_has, p_val=w.p_val)
    hyps.extend(before.values())
    hyps.append(_creator_constraint(alg, w.trig_has, g_creators, k, in_g))
    in_mod = alg.boolean(f"k.in.p.{k}")
    new = alg.value(f"p.{k}")
    has, val, init, mod_has, mod = w.has, w.val, w.init, w.mod_has, w.mod
    p_after_has, p_after = p_has, w.p_val
    if op == "modify-self":
        applies = rules.modify_applies(alg, sem, has=w.has, in_p=in_mod)
        m = rules.modify_self(alg, sem, applies=applies, new=new, has=w.has, value=w.val,
                              mod_has=w.mod_has, mod=w.mod, init=w.init)
        has, val, init, mod_has, mod = m.has, m.value, m.init, m.mod_has, m.mod
        goals = _invariant(alg, in_spec=in_g, has=has, val=val, init=init, trig_has=w.trig_has,
                           trig=w.trig, mod_has=mod_has, mod=mod, p_has=p_has, p_val=w.p_val)
        goals["init"] = alg.and_(goals["init"], alg.eq(init, w.init))
        return hyps, goals, w
    grand_has, grand = alg.boolean(f"grand.has.{k}"), alg.value(f"grand.{k}")
    if op == "modify-parent":
        applies = rules.modify_applies(alg, sem, has=w.p_has, in_p=in_mod)
        mp = rules.modify_self(alg, sem, applies=applies, new=new, has=w.p_has, value=w.p_val,
                               mod_has=w.p_mod_has, mod=w.p_mod, init=w.p_init)
        p_after_has, p_after = mp.has, mp.value
        wave = rules.origin_wave(alg, applies=applies, new=new, has=mp.has, value=mp.value,
                                 grand_has=grand_has, grand_value=grand)
        changed, val, _ = rules.propagate(alg, sem, wave, has=w.has, trig_has=w.trig_has,
                                          value=w.val)
        mod_has, mod = rules.propagated_mod(alg, sem, changed=changed, value=val,
                                            mod_has=mod_has, mod=mod)
        goals = _invariant(alg, in_spec=in_g, has=has, val=val, init=init, trig_has=w.trig_has,
                           trig=w.trig, mod_has=mod_has, mod=mod, p_has=p_after_has,
                           p_val=p_after)
        return hyps, goals, w
    # modify-ancestor: a wave of any shape reaches P - from g1 itself (P is a child of
    # g1), or from deeper (P is further down). A wave carries no depth (Wave.first only
    # tells the edge leaving g1 from every other), so these two cases are every depth.
    combined: dict[str, Any] = {}
    origin_changed = alg.boolean(f"origin.changed.{k}")
    hyps.append(alg.implies(origin_changed, in_above))  # g1 has k
    for first in (True, False):
        changed_in = origin_changed if first else alg.boolean(f"wave.changed.{k}.deeper")
        wave_in = rules.Wave(
            changed=changed_in, value=new if first else alg.value(f"wave.{k}"),
            has=in_pp, carry=alg.boolean(f"wave.carry.{k}"),
            origin_changed=origin_changed, origin_value=new,
            grand_has=grand_has, grand_value=grand, first=first)
        _, p_val2, wave_g = rules.propagate(alg, sem, wave_in, has=w.p_has,
                                            trig_has=w.p_trig_has, value=w.p_val)
        changed2, val2, _ = rules.propagate(alg, sem, wave_g, has=w.has, trig_has=w.trig_has,
                                            value=w.val)
        mod_has2, mod2 = rules.propagated_mod(alg, sem, changed=changed2, value=val2,
                                              mod_has=mod_has, mod=mod)
        goals = _invariant(alg, in_spec=in_g, has=has, val=val2, init=init,
                           trig_has=w.trig_has, trig=w.trig, mod_has=mod_has2, mod=mod2,
                           p_has=p_has, p_val=p_val2)
        for c, f in goals.items():
            combined[c] = alg.and_(combined.get(c, True), f)
    return hyps, combined, w


class Induction:
    """Discharges every window obligation of a model under a reading."""

    def __init__(self, model: Model, sem: Semantics, prover: Prover) -> None:
        self.m = model
        self.sem = sem
        self.prover = prover
        self.alg = Z3Algebra()
        self.memo: dict[tuple[Any, ...], KeyResult] = {}
        self._above: dict[str, frozenset[str]] = {}

    def above(self, spec: str) -> frozenset[str]:
        """Keys of the proper ancestors of ``spec`` (memoised along the tree)."""
        if spec not in self._above:
            parent = self.m.parent(spec)
            self._above[spec] = frozenset() if parent is None else \
                self.above(parent) | frozenset(self.m.params(parent))
        return self._above[spec]

    def edges(self) -> Iterator[tuple[str | None, str]]:
        for g in self.m.goals:
            if g.name in self.m.goal_index and self.m.goal_index[g.name] is g:
                yield g.parent, g.name

    def run(self) -> InductionReport:
        t0 = time.perf_counter()
        shared: dict[tuple[Row, ...], tuple[Row, ...]] = {}
        out: list[tuple[str | None, str, tuple[Row, ...]]] = []
        for parent, spec in self.edges():
            rows = tuple((o.operation, o.check, o.verdict, o.key, o.detail, o.assumed)
                         for o in self.edge(parent, spec))
            out.append((parent, spec, shared.setdefault(rows, rows)))
        return InductionReport(out, self.prover.queries, time.perf_counter() - t0,
                               len(self.memo))

    def edge(self, parent: str | None, spec: str) -> list[Obligation]:
        m = self.m
        g_keys = set(m.params(spec))
        p_keys = set(m.params(parent)) if parent else set()
        g_cs = creators(m, spec)
        p_cs = creators(m, parent) if parent else []
        trig_keys = {k for c in g_cs if c.keys for k in c.keys}
        keys = sorted(g_keys | p_keys | trig_keys) + [EXTRA_KEY]
        out: list[Obligation] = []
        ops: list[tuple[str, Creator | None]] = [("create", c) for c in g_cs]
        ops += [("modify-self", None)]
        if parent is not None:
            ops += [("modify-parent", None)]
            if m.parent(parent) is not None:
                ops += [("modify-ancestor", None)]
        pp = m.parent(parent) if parent else None
        pp_keys = set(m.params(pp)) if pp else set()
        above = self.above(parent) if parent else frozenset()
        for op, creator in ops:
            label = op if creator is None else f"create by {creator.name}"
            results = [self.key(op, k, spec, parent, g_cs, p_cs, creator, g_keys, p_keys,
                                k in pp_keys, k in above) for k in keys]
            for check in CHECKS:
                ob = Obligation(parent, spec, label, check,
                                assumed=_assumed(op, check))
                for r in results:
                    if r.outcome.verdict is Verdict.VACUOUS:
                        ob.verdict, ob.key, ob.detail = Verdict.VACUOUS, r.key, \
                            r.outcome.reason
                        break
                    if r.outcome.verdict is Verdict.UNKNOWN and ob.verdict is Verdict.PROVED:
                        ob.verdict, ob.key, ob.detail = Verdict.UNKNOWN, r.key, \
                            r.outcome.reason or "unknown"
                    if r.outcome.verdict is Verdict.VIOLATED and check in r.failing:
                        ob.verdict, ob.key = Verdict.VIOLATED, r.key
                        ob.detail = ", ".join(f"{n} = {v}" for n, v in r.witness.items())
                        break
                out.append(ob)
        return out

    def key(self, op: str, k: str, spec: str, parent: str | None, g_cs: list[Creator],
            p_cs: list[Creator], creator: Creator | None, g_keys: set[str],
            p_keys: set[str], in_pp: bool = False, in_above: bool = False) -> KeyResult:
        def pattern(cs: list[Creator]) -> tuple[Any, ...]:
            return tuple(sorted((c.keys is None, c.keys is not None and k in c.keys)
                                for c in cs))

        sig = (op, k in g_keys, k in p_keys, parent is None, pattern(g_cs), pattern(p_cs),
               in_pp, in_above,
               None if creator is None else (creator.keys is None,
                                             creator.keys is not None and k in creator.keys))
        if sig in self.memo:
            r = self.memo[sig]
            return KeyResult(k, r.outcome, r.failing, r.witness)
        hyps, goals, w = _obligation(self.alg, self.sem, op, k, in_g=k in g_keys,
                                     in_p=k in p_keys, root=parent is None, g_creators=g_cs,
                                     p_creators=p_cs, creator=creator, in_pp=in_pp,
                                     in_above=in_above)
        outcome = self.prover.prove(hyps, self.alg.and_(*goals.values()))
        failing: tuple[str, ...] = ()
        witness: dict[str, str] = {}
        if outcome.verdict is Verdict.VIOLATED:
            failing = tuple(c for c, f in goals.items()
                            if self.prover.prove(hyps, f, check_vacuity=False).verdict
                            is Verdict.VIOLATED)
            witness = _witness(outcome.model, w)
        result = KeyResult(k, outcome, failing, witness)
        self.memo[sig] = result
        return result


def _witness(model: Any, w: _Window) -> dict[str, str]:
    from verifier.z3api import model_bool, value_names

    terms = [w.val, w.init, w.trig, w.mod, w.p_val]
    names = value_names(model, terms)
    out = {"g has k": str(model_bool(model, w.has)),
           "trigger carried k": str(model_bool(model, w.trig_has)),
           "k in mod(g)": str(model_bool(model, w.mod_has))}
    for i, label in enumerate(["value(g)", "init(g)", "trig(g)", "mod(g)", "value(P)"]):
        out[label] = names.get(i, "-")
    return out


_ASSUMED_CREATE = "C5.2(P); the creator patterns of g and P; nothing about g (it is new)"
_ASSUMED_OTHER = ("C5.2(P); the creator patterns of g and P; C5.2-C5.5 and the init lemma "
                  "at g before the operation")


def _assumed(op: str, check: str) -> str:
    """One shared string per case (a model of 100k goals has millions of obligations)."""
    return _ASSUMED_CREATE if op == "create" else _ASSUMED_OTHER


__all__ = ["CHECKS", "OPERATIONS", "Induction", "InductionReport", "Obligation"]
