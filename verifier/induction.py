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
from collections import Counter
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
    coverage: str = ""
    """Set when the discharged obligations differ from :func:`expected_obligations`: the
    missing ones are rows of verdict unknown, so nothing is reported proved."""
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


@dataclass(frozen=True)
class Shape:
    """What one window knows statically about key k: whether the instance's spec G and
    its parent's spec P declare it, whether G is the root, the triggers that create G and
    P, the creator of a ``create`` window, whether P's parent declares k (``in_pp``), and
    whether some proper ancestor of P does (``in_above``: where a modification reaching P
    from above can start)."""

    in_g: bool
    in_p: bool
    root: bool
    g_creators: list[Creator]
    p_creators: list[Creator]
    creator: Creator | None = None
    in_pp: bool = False
    in_above: bool = False


Goals = dict[str, Any]


def _obligation(alg: Z3Algebra, sem: Semantics, op: str, k: str, shape: Shape
                ) -> tuple[list[Any], Goals, _Window]:
    """Hypotheses and the per-check goals of one (operation, key) window."""
    return _Obligation(alg, sem, k, shape).build(op)


class _Obligation:
    """One window's obligation, built in named steps: the hypotheses every operation shares
    (P's keys and creators), then the operation's effect through the shared rules, then
    the invariant (C5.1-C5.5) after it."""

    def __init__(self, alg: Z3Algebra, sem: Semantics, k: str, shape: Shape) -> None:
        self.alg, self.sem, self.k, self.shape = alg, sem, k, shape
        self.w = _Window(alg, k)
        self.hyps: list[Any] = []
        self.p_has: Any = False if shape.root else self.w.p_has
        if not shape.root:
            self.hyps.append(alg.iff(self.w.p_has, shape.in_p))
            self.hyps.append(_creator_constraint(alg, self.w.p_trig_has, shape.p_creators,
                                                 k, shape.in_p))

    def build(self, op: str) -> tuple[list[Any], Goals, _Window]:
        if op == "create":
            goals = self.create()
        else:
            self.assume_invariant_before()
            if op == "modify-self":
                goals = self.modify_self()
            elif op == "modify-parent":
                goals = self.modify_parent()
            else:
                goals = self.modify_ancestor()
        return self.hyps, goals, self.w

    def after(self, *, has: Any = None, val: Any, init: Any = None, mod_has: Any = None,
              mod: Any = None, p_has: Any = None, p_val: Any = None) -> Goals:
        """The invariant after the operation (unchanged parts default to the window's)."""
        w = self.w
        return _invariant(self.alg, in_spec=self.shape.in_g,
                          has=w.has if has is None else has, val=val,
                          init=w.init if init is None else init, trig_has=w.trig_has,
                          trig=w.trig, mod_has=w.mod_has if mod_has is None else mod_has,
                          mod=w.mod if mod is None else mod,
                          p_has=self.p_has if p_has is None else p_has,
                          p_val=w.p_val if p_val is None else p_val)

    def create(self) -> Goals:
        """A new instance takes the trigger's value, else inherits (Eqs. 5.6, 5.7)."""
        alg, w, shape, k = self.alg, self.w, self.shape, self.k
        creator = shape.creator
        assert creator is not None
        if creator.keys is None:
            trig_has: Any = w.trig_has
            self.hyps.append(alg.implies(trig_has, shape.in_g))
            # a supervisor create refuses a key with no value given and none to inherit
            self.hyps.append(alg.implies(alg.and_(shape.in_g, alg.not_(trig_has)),
                                         self.p_has))
        else:
            trig_has = k in creator.keys
        fresh = alg.value(f"fresh.{k}")
        val = rules.created_value(alg, self.sem, trig_has=trig_has, trig=w.trig,
                                  parent_has=self.p_has, parent=w.p_val, fresh=fresh)
        return _invariant(alg, in_spec=shape.in_g, has=shape.in_g, val=val, init=val,
                          trig_has=trig_has, trig=w.trig, mod_has=False, mod=w.mod,
                          p_has=self.p_has, p_val=w.p_val)

    def assume_invariant_before(self) -> None:
        """The induction hypothesis: the invariant held before the modification."""
        w = self.w
        self.hyps.extend(self.after(val=w.val).values())
        self.hyps.append(_creator_constraint(self.alg, w.trig_has, self.shape.g_creators,
                                             self.k, self.shape.in_g))
        self.in_mod = self.alg.boolean(f"k.in.p.{self.k}")
        self.new = self.alg.value(f"p.{self.k}")
        self.grand_has = self.alg.boolean(f"grand.has.{self.k}")
        self.grand = self.alg.value(f"grand.{self.k}")

    def modify_self(self) -> Goals:
        """The instance itself is modified (Def. 5.8, Eq. 5.6); its init never changes."""
        alg, w = self.alg, self.w
        applies = rules.modify_applies(alg, self.sem, has=w.has, in_p=self.in_mod)
        m = rules.modify_self(alg, self.sem, applies=applies, new=self.new, has=w.has,
                              value=w.val, mod_has=w.mod_has, mod=w.mod, init=w.init)
        goals = self.after(has=m.has, val=m.value, init=m.init, mod_has=m.mod_has, mod=m.mod)
        goals["init"] = alg.and_(goals["init"], alg.eq(m.init, w.init))
        return goals

    def modify_parent(self) -> Goals:
        """The parent is modified and the wave it starts reaches the instance (Eq. 5.7)."""
        alg, w = self.alg, self.w
        applies = rules.modify_applies(alg, self.sem, has=w.p_has, in_p=self.in_mod)
        mp = rules.modify_self(alg, self.sem, applies=applies, new=self.new, has=w.p_has,
                               value=w.p_val, mod_has=w.p_mod_has, mod=w.p_mod,
                               init=w.p_init)
        wave = rules.origin_wave(alg, applies=applies, new=self.new, has=mp.has,
                                 value=mp.value, grand_has=self.grand_has,
                                 grand_value=self.grand)
        changed, val, _ = rules.propagate(alg, self.sem, wave, has=w.has,
                                          trig_has=w.trig_has, value=w.val)
        mod_has, mod = rules.propagated_mod(alg, self.sem, changed=changed, value=val,
                                            mod_has=w.mod_has, mod=w.mod)
        return self.after(val=val, mod_has=mod_has, mod=mod, p_has=mp.has, p_val=mp.value)

    def modify_ancestor(self) -> Goals:
        """A wave of any shape reaches P - from g1 itself (P is a child of g1), or from
        deeper (P is further down). A wave carries no depth (Wave.first only tells the
        edge leaving g1 from every other), so these two cases are every depth."""
        alg, w, k = self.alg, self.w, self.k
        combined: Goals = {}
        origin_changed = alg.boolean(f"origin.changed.{k}")
        self.hyps.append(alg.implies(origin_changed, self.shape.in_above))  # g1 has k
        for first in (True, False):
            changed_in = origin_changed if first else alg.boolean(f"wave.changed.{k}.deeper")
            wave_in = rules.Wave(
                changed=changed_in, value=self.new if first else alg.value(f"wave.{k}"),
                has=self.shape.in_pp, carry=alg.boolean(f"wave.carry.{k}"),
                origin_changed=origin_changed, origin_value=self.new,
                grand_has=self.grand_has, grand_value=self.grand, first=first)
            _, p_val2, wave_g = rules.propagate(alg, self.sem, wave_in, has=w.p_has,
                                                trig_has=w.p_trig_has, value=w.p_val)
            changed2, val2, _ = rules.propagate(alg, self.sem, wave_g, has=w.has,
                                                trig_has=w.trig_has, value=w.val)
            mod_has2, mod2 = rules.propagated_mod(alg, self.sem, changed=changed2, value=val2,
                                                  mod_has=w.mod_has, mod=w.mod)
            goals = self.after(val=val2, mod_has=mod_has2, mod=mod2, p_val=p_val2)
            for c, f in goals.items():
                combined[c] = alg.and_(combined.get(c, True), f)
        return combined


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
        coverage = _compare(expected_obligations(self.m), out)
        if coverage:
            missing = expected_obligations(self.m)
            done = Counter((p, s, r[0], r[1]) for p, s, rows in out for r in rows)
            lost = missing - done
            for (p, s_, op, check), n in sorted(lost.items(), key=str):
                out.append((p, s_, ((op, check, Verdict.UNKNOWN, "", _NOT_DISCHARGED,
                                     _ASSUMED_OTHER),) * n))
        return InductionReport(out, self.prover.queries, time.perf_counter() - t0,
                               len(self.memo), coverage=coverage)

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
        shape = Shape(in_g=k in g_keys, in_p=k in p_keys, root=parent is None,
                      g_creators=g_cs, p_creators=p_cs, creator=creator, in_pp=in_pp,
                      in_above=in_above)
        hyps, goals, w = _obligation(self.alg, self.sem, op, k, shape)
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


_NOT_DISCHARGED = ("not discharged: the induction generated no such obligation (a gmodsctl "
                   "bug; please report it)")

ObligationId = tuple[str | None, str, str, str]


def expected_obligations(m: Model) -> Counter[ObligationId]:
    """What the induction must discharge, derived from the spec tree and the documented
    operations alone (docs/verifier.md), not from :meth:`Induction.edge`: per spec goal g
    with parent P, every way g is created (``start`` for the root; each positive trigger
    to g; with its parent when no positive trigger targets g; the supervisor's
    ``create``), g modified, P modified (when g has a parent), an ancestor above P
    modified (when P has a parent) - each times every check (issue 28: an induction that
    left an operation out reported PROVED with smaller counts)."""
    out: Counter[ObligationId] = Counter()
    positive: dict[str, list[str]] = {}
    for t in m.triggers:
        if t.positive:
            positive.setdefault(t.target, []).append(t.event)
    for name, g in m.goal_index.items():
        ops: list[str] = []
        if g.parent is None:
            ops.append("create by start")
        else:
            into = positive.get(name, [])
            ops += [f"create by trigger {e}" for e in into]
            if not into:
                ops.append("create by parent")
            ops.append("create by create")
        ops.append("modify-self")
        if g.parent is not None:
            ops.append("modify-parent")
            if m.goal_index[g.parent].parent is not None:
                ops.append("modify-ancestor")
        for op in ops:
            for check in CHECKS:
                out[(g.parent, name, op, check)] += 1
    return out


def _compare(expected: Counter[ObligationId],
             edges: list[tuple[str | None, str, tuple[Row, ...]]]) -> str:
    """'' when the discharged obligations are exactly the expected ones, else what
    differs (the first few of each)."""
    done: Counter[ObligationId] = Counter((p, s, r[0], r[1]) for p, s, rows in edges
                                          for r in rows)
    if done == expected:
        return ""
    missing, extra = expected - done, done - expected

    def few(c: Counter[ObligationId]) -> str:
        items = sorted(c, key=str)[:3]
        more = f" and {sum(c.values()) - len(items)} more" if sum(c.values()) > 3 else ""
        return "; ".join(f"{op} on {p or '-'} -> {s} ({check})" for p, s, op, check in items) \
            + more
    parts = []
    if missing:
        parts.append(f"{sum(missing.values())} expected obligations were not discharged "
                     f"({few(missing)})")
    if extra:
        parts.append(f"{sum(extra.values())} discharged obligations were not expected "
                     f"({few(extra)})")
    return "internal error: " + "; ".join(parts) + " - nothing is reported proved"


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


__all__ = ["CHECKS", "OPERATIONS", "Induction", "InductionReport", "Obligation",
           "expected_obligations"]
