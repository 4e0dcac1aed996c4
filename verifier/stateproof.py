"""Unbounded proofs of ``always``/``never`` state properties over windows (issue 23;
docs/properties.md, "Unbounded proofs").

1. The property is normalised to ``always forall x in S: Q`` with Q over the states of
   slots of x's window (verifier/window.py); anything else is not attempted.
2. The abstract reachable windows are computed for S and for every spec goal whose active
   instances create the blocks S's windows come from (explicit search over the window
   relations, evaluated on Python values).
3. Candidate lemmas from a finite template space (below) that hold in every abstract
   window seed a Houdini fixpoint in z3 over the same relations as z3 terms: a candidate
   not preserved by :func:`verifier.window.step` or not established by
   :func:`verifier.window.created` is dropped until the rest is inductive. The user's own
   ``lemma`` declarations join the candidates; one that is dropped is reported.
4. PROVED when Q survives: the certificate is the unsat-core closure of the lemmas Q's
   obligations use, printed as ``lemma`` declarations (re-checking them alone proves Q).
   Otherwise the counterexample to induction: a window satisfying Q and every surviving
   lemma, and the window after one operation, violating Q.

Template space, per window (the slots of the anchor's window; docs/properties.md):
``s is not STATE`` for a slot s, and ``a is X => b is Y`` for two slots a, b, X a state
or ``live``/``final``, Y a set of states. Two pools are tried in order, each filtered by
the abstract windows: the *strongest* facts (each slot's set of states; for each state X
of a, the set of b's states when a is X), which give short certificates; then the fixed
family X in {triggered, active, live, achieved, failed, obviated, removed, final}, Y in
{triggered, active, live, final, achieved, not failed, not triggered, not active}.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import z3

from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.runtime.static import SpecFacts
from verifier.window import (
    FINAL,
    LIVE,
    PYS,
    STATES,
    Unsupported,
    Window,
    build,
    created,
    step,
    successors,
)

# ---- formulas over slots ------------------------------------------------------------------
Formula = tuple[Any, ...]
"""("in", slot, states) | ("not", f) | ("and", f, g) | ("or", f, g) | ("=>", f, g) |
("const", bool)."""

STATE_SETS: dict[str, frozenset[str]] = {
    **{s: frozenset({s}) for s in STATES}, "live": LIVE, "final": FINAL}


def ev(a: Any, f: Formula, vals: Mapping[str, Any]) -> Any:
    tag = f[0]
    if tag == "in":
        return a.in_(vals[f[1]], f[2])
    if tag == "not":
        return a.not_(ev(a, f[1], vals))
    if tag == "and":
        return a.and_(ev(a, f[1], vals), ev(a, f[2], vals))
    if tag == "or":
        return a.or_(ev(a, f[1], vals), ev(a, f[2], vals))
    if tag == "=>":
        return a.implies(ev(a, f[1], vals), ev(a, f[2], vals))
    return a.lit(bool(f[1]))


def slots_of(f: Formula) -> set[str]:
    if f[0] == "in":
        return {f[1]}
    if f[0] == "const":
        return set()
    return set().union(*(slots_of(g) for g in f[1:]))


@dataclass(frozen=True)
class Normal:
    """``always forall x in anchor: formula`` (the formula over slots of x's window)."""

    anchor: str
    formula: Formula


def normalise(m: Model, prop: Property) -> Normal:
    """The property as a window formula, or Unsupported (why)."""
    body = prop.body
    if prop.kind not in ("always", "never") or body is None:
        raise Unsupported("only always/never properties")
    negate = prop.kind == "never"
    if isinstance(body, E.Quant) and body.kind == ("exists" if negate else "forall") and \
            len(body.vars) == 1 and body.domain in m.goal_index:
        rewritten = _nested_parent(m, body)
        if rewritten is not None:
            anchor, env, q = rewritten
        else:
            anchor, env, q = body.domain, {body.vars[0]: body.domain}, body.body
        f = _formula(m, q, env, anchor)
        return Normal(anchor, ("not", f) if negate else f)
    if not negate and isinstance(body, E.Binary) and body.op == "=>" and \
            isinstance(body.left, E.Is) and isinstance(body.left.subject, E.Ref) and \
            len(body.left.subject.path) == 1 and body.left.subject.path[0] in m.goal_index:
        # (Spec is ST) => Q  ==  forall y in Spec: y is ST => Q
        spec = body.left.subject.path[0]
        left = ("in", spec, _states(body.left.state))
        return Normal(spec, ("=>", left, _formula(m, body.right, {}, spec)))
    root = m.root
    assert root is not None
    f = _formula(m, body, {}, root.name)
    return Normal(root.name, ("not", f) if negate else f)


def _nested_parent(m: Model, q: E.Quant) -> tuple[str, dict[str, str], E.Expr] | None:
    """``forall m in A: phi(m) => forall p in B: parent(p) == m => psi(p)`` with A the
    parent of B is ``forall p in B: phi(parent(p)) => psi(p)``."""
    b = q.body
    if not (isinstance(b, E.Binary) and b.op == "=>" and isinstance(b.right, E.Quant)):
        return None
    inner = b.right
    if inner.kind != "forall" or len(inner.vars) != 1 or inner.domain not in m.goal_index:
        return None
    if m.parent(inner.domain) != q.domain:
        return None
    guard = inner.body
    if not (isinstance(guard, E.Binary) and guard.op == "=>" and
            isinstance(guard.left, E.Binary) and guard.left.op == "=="):
        return None
    sides = {_text(guard.left.left), _text(guard.left.right)}
    if sides != {f"parent({inner.vars[0]})", q.vars[0]}:
        return None
    ch = _chain_names(m, inner.domain)
    env = {inner.vars[0]: inner.domain, q.vars[0]: ch[-2]}
    return inner.domain, env, E.Binary("=>", b.left, guard.right)


def _text(e: E.Expr) -> str:
    match e:
        case E.Ref(path=p):
            return ".".join(p)
        case E.Call(fn=fn, args=args):
            return f"{fn}({', '.join(_text(x) for x in args)})"
    return "?"


def _chain_names(m: Model, spec: str) -> list[str]:
    return [*reversed(list(m.ancestors(spec))), spec]


def _states(name: str) -> frozenset[str]:
    return STATE_SETS[name]


def _slot(m: Model, e: E.Expr, env: Mapping[str, str], anchor: str) -> str:
    match e:
        case E.Ref(path=(name,)) if name in env:
            return env[name]
        case E.Ref(path=(name,)) if name in m.goal_index:
            root = m.root
            assert root is not None
            if name != root.name and not _unique_global(m, name):
                raise Unsupported(f"'{name} is ...' over a spec goal with many instances")
            return name
        case E.Call(fn="parent", args=(a,)):
            s = _slot(m, a, env, anchor)
            p = m.parent(s)
            if p is None:
                raise Unsupported("parent of the root")
            return p
    raise Unsupported(f"not a slot: {_text(e)}")


def _unique_global(m: Model, spec: str) -> bool:
    return all(not m.is_triggered(s) for s in _chain_names(m, spec)[1:])


def _formula(m: Model, e: E.Expr, env: Mapping[str, str], anchor: str) -> Formula:
    match e:
        case E.Is(subject=s, state=st):
            return ("in", _slot(m, s, env, anchor), _states(st))
        case E.Not(operand=o):
            return ("not", _formula(m, o, env, anchor))
        case E.Binary(op=op, left=a, right=b) if op in ("and", "or", "=>"):
            return (op, _formula(m, a, env, anchor), _formula(m, b, env, anchor))
        case E.Quant(kind="forall", vars=(y,), domain=d, body=E.Binary(
                op="=>", left=E.Binary(op="==", left=left, right=right), right=phi)) \
                if d in m.goal_index:
            # forall y in T: anc(y) == anc(x) => phi(y), T unique below anc(x): phi(T)
            ya, xa = (left, right) if _mentions(left, y) else (right, left)
            depth, base = _ancestor_depth(ya, y)
            top = _slot(m, xa, env, anchor)
            t_chain = _chain_names(m, d)
            if base is None or depth >= len(t_chain) or t_chain[-1 - depth] != top:
                raise Unsupported("a nested quantifier not over a unique instance")
            if any(m.is_triggered(s) for s in t_chain[len(t_chain) - depth:]):
                raise Unsupported(f"{d} is not unique below {top}")
            return _formula(m, phi, {**env, y: d}, anchor)
    raise Unsupported(f"not a state formula: {type(e).__name__}")


def _mentions(e: E.Expr, var: str) -> bool:
    return any(isinstance(n, E.Ref) and n.path == (var,) for n in E.walk(e))


def _ancestor_depth(e: E.Expr, var: str) -> tuple[int, str | None]:
    depth = 0
    while isinstance(e, E.Call) and e.fn == "parent" and len(e.args) == 1:
        depth += 1
        e = e.args[0]
    if isinstance(e, E.Ref) and e.path == (var,):
        return depth, var
    return depth, None


# ---- lemma text ---------------------------------------------------------------------------
def slot_text(m: Model, w: Window, slot: str, var: str = "x") -> str:
    if slot in w.chain:
        up = len(w.chain) - 1 - w.chain.index(slot)
        return "parent(" * up + var + ")" * up
    return slot      # a companion: global singletons are named by their spec (see below)


_SET_NAMES = {frozenset({s}): s for s in STATES} | {LIVE: "live", FINAL: "final"}


def atom_text(m: Model, w: Window, slot: str, states: frozenset[str], var: str = "x"
              ) -> str:
    name = _SET_NAMES.get(states)
    neg = _SET_NAMES.get(frozenset(STATES) - states)
    subject = slot_text(m, w, slot, var)
    if slot not in w.chain and not _unique_global(m, slot):
        top = next(a for a in m.ancestors(slot) if a in w.chain)
        depth = _chain_names(m, slot)[::-1].index(top)
        y = "y"
        left = "parent(" * depth + y + ")" * depth
        inner = f"{y} is {name}" if name else f"{y} is not {neg}" if neg else \
            "(" + " or ".join(f"{y} is {st}" for st in STATES if st in states) + ")"
        return f"(forall {y} in {slot}: {left} == {slot_text(m, w, top, var)} => {inner})"
    if name is not None:
        return f"{subject} is {name}"
    if neg is not None:
        return f"{subject} is not {neg}"
    return "(" + " or ".join(f"{subject} is {st}" for st in STATES if st in states) + ")"


def formula_text(m: Model, w: Window, f: Formula, var: str = "x") -> str:
    tag = f[0]
    if tag == "in":
        return atom_text(m, w, f[1], f[2], var)
    if tag == "not" and f[1][0] == "in":
        return atom_text(m, w, f[1][1], frozenset(STATES) - f[1][2], var)
    if tag == "not":
        return f"not ({formula_text(m, w, f[1], var)})"
    if tag in ("and", "or", "=>"):
        return f"({formula_text(m, w, f[1], var)} {tag} {formula_text(m, w, f[2], var)})"
    return "true" if f[1] else "false"


# ---- templates ----------------------------------------------------------------------------
_X = ("triggered", "active", "live", "achieved", "failed", "obviated", "removed", "final")
_Y: tuple[frozenset[str], ...] = (
    frozenset({"triggered"}), frozenset({"active"}), LIVE, FINAL, frozenset({"achieved"}),
    frozenset(STATES) - {"failed"}, frozenset(STATES) - {"triggered"},
    frozenset(STATES) - {"active"})


def templates(w: Window) -> list[Formula]:
    out: list[Formula] = []
    for s in w.slots:
        for st in STATES:
            out.append(("in", s, frozenset(STATES) - {st}))
    for a, b in itertools.permutations(w.slots, 2):
        for x in _X:
            for y in _Y:
                out.append(("=>", ("in", a, STATE_SETS[x]), ("in", b, y)))
    return out


def strongest(ab: Abstract) -> list[Lemma]:
    """Per anchor, the strongest template facts of its abstract windows: each slot's
    states (``s is not ...``), and for two slots a, b and a state X of a, the states b
    has whenever a is X - when that says more than b's own states do."""
    out: list[Lemma] = []
    for a, w in ab.windows.items():
        states = ab.states(a)
        own = {s: frozenset(d[s] for d in states) for s in w.slots}
        for s in w.slots:
            if own[s] != frozenset(STATES):
                out.append(Lemma(a, ("in", s, own[s])))
        for x, y in itertools.permutations(w.slots, 2):
            for st in sorted(own[x]):
                ys = frozenset(d[y] for d in states if d[x] == st)
                if ys != own[y]:
                    out.append(Lemma(a, ("=>", ("in", x, frozenset({st})), ("in", y, ys))))
    return out


def filtered(ab: Abstract) -> list[Lemma]:
    """Every template that holds in the abstract windows and says something the slot's
    own states do not (the antecedent occurs, the consequent is not always true)."""
    out: list[Lemma] = []
    for a, w in ab.windows.items():
        states = ab.states(a)
        own = {s: frozenset(d[s] for d in states) for s in w.slots}
        for f in templates(w):
            if f[0] == "=>" and (not (f[1][2] & own[f[1][1]]) or own[f[2][1]] <= f[2][2]):
                continue
            if all(ev(PYS, f, d) for d in states):
                out.append(Lemma(a, f))
    return out


# ---- abstract reachability ----------------------------------------------------------------
@dataclass
class Abstract:
    """The windows of every anchor involved, and their abstract reachable sets."""

    m: Model
    windows: dict[str, Window]
    sources: dict[str, tuple[str, ...]]      # anchor -> spec goals whose events create it
    reach: dict[str, set[tuple[str, ...]]] = field(default_factory=dict)

    def states(self, anchor: str) -> list[dict[str, str]]:
        slots = self.windows[anchor].slots
        return [dict(zip(slots, t, strict=True)) for t in sorted(self.reach[anchor])]


MAX_WINDOWS = 200_000


def abstraction(m: Model, anchor: str, extra: Mapping[str, frozenset[str]] | None = None,
                close: bool = True) -> Abstract:
    facts = SpecFacts(m)
    want: dict[str, set[str]] = {a: set(s) for a, s in (extra or {}).items()}
    want.setdefault(anchor, set())
    windows: dict[str, Window] = {}
    sources: dict[str, tuple[str, ...]] = {}
    changed = True
    while changed:
        changed = False
        for a in list(want):
            w = build(m, a, frozenset(want[a]), facts)
            if a not in windows or windows[a].slots != w.slots:
                windows[a] = w
                changed = True
            if w.origin == (m.root.name if m.root else None):
                sources[a] = ()
                continue
            srcs = tuple(sorted({t.source for t in m.triggers_to.get(w.origin, ())}))
            sources[a] = srcs
            for s in srcs:
                need = set(w.pre) - {x for x in _chain_names(m, s)}
                if s not in want or not need <= want[s]:
                    want.setdefault(s, set()).update(need)
                    changed = True
    ab = Abstract(m, windows, sources, {a: set() for a in windows})
    if close:
        _close(ab)
    return ab


def _close(ab: Abstract) -> None:
    """Every anchor's windows: created from the current windows of its sources, closed
    under the step; repeated until no anchor gains one (sources may be mutual)."""
    steps = {a: step(w) for a, w in ab.windows.items()}
    makes = {a: created(w) for a, w in ab.windows.items()}
    total = 0
    while True:
        before = sum(len(r) for r in ab.reach.values())
        for a, w in ab.windows.items():
            seen = ab.reach[a]
            todo: list[dict[str, str]] = []
            new_slots = tuple(s for s in w.slots if s in w.new)
            for pre in list(_creation_pres(ab, a)):
                for mid in successors(w, makes[a], pre, new_slots):
                    t = tuple(mid[s] for s in w.slots)
                    if t not in seen:
                        seen.add(t)
                        todo.append(mid)
            while todo:
                cur = todo.pop()
                for nxt in successors(w, steps[a], cur):
                    t = tuple(nxt[s] for s in w.slots)
                    if t not in seen:
                        seen.add(t)
                        todo.append(nxt)
                        total += 1
                        if total > MAX_WINDOWS:
                            raise Unsupported("too many abstract windows")
        if sum(len(r) for r in ab.reach.values()) == before:
            return


def _creation_pres(ab: Abstract, a: str) -> Iterable[dict[str, str]]:
    w = ab.windows[a]
    if not ab.sources[a]:
        yield {}
        return
    done: set[tuple[str, ...]] = set()
    for src in ab.sources[a]:
        ws = ab.windows[src]
        for t in list(ab.reach[src]):
            d = dict(zip(ws.slots, t, strict=True))
            if d[src] != "active":
                continue
            pre = {s: d[s] for s in w.pre}
            key = tuple(pre[s] for s in w.pre)
            if key not in done:
                done.add(key)
                yield pre


# ---- z3 ---------------------------------------------------------------------------------
class Z3States:
    """Terms in a z3 context of their own: the solver's answers (models, unsat cores, so
    the certificate) then do not depend on what else the process asked z3 before."""

    def __init__(self) -> None:
        self.ctx = z3.Context()
        self.sort, consts = z3.EnumSort("GoalState", STATES, ctx=self.ctx)
        self.const = dict(zip(STATES, consts, strict=True))

    def var(self, name: str) -> Any:
        return z3.Const(name, self.sort)

    def boolean(self, name: str) -> Any:
        return z3.Bool(name, self.ctx)

    def solver(self) -> Any:
        return z3.Solver(ctx=self.ctx)

    def lit(self, b: bool) -> Any:
        return z3.BoolVal(b, self.ctx)

    def and_(self, *xs: Any) -> Any:
        return z3.And(*xs) if xs else z3.BoolVal(True, self.ctx)

    def or_(self, *xs: Any) -> Any:
        return z3.Or(*xs) if xs else z3.BoolVal(False, self.ctx)

    def not_(self, x: Any) -> Any:
        return z3.Not(x)

    def implies(self, a: Any, b: Any) -> Any:
        return z3.Implies(a, b)

    def in_(self, v: Any, states: frozenset[str]) -> Any:
        if len(states) == len(STATES):
            return z3.BoolVal(True, self.ctx)
        return z3.Or(*[v == self.const[s] for s in sorted(states)]) if states \
            else z3.BoolVal(False, self.ctx)

    def same(self, a: Any, b: Any) -> Any:
        return a == b


@dataclass
class Lemma:
    anchor: str
    formula: Formula
    name: str = ""          # a user lemma's name; '' for a template
    text: str = ""


@dataclass
class Cti:
    """A counterexample to induction: window states before and after one operation (or
    the creation of the anchor's block from a source's window)."""

    anchor: str
    operation: str
    pre: dict[str, str]
    post: dict[str, str]
    reached: bool          # the abstract reachability search reached the pre-state


@dataclass
class StateProof:
    proved: bool
    anchor: str
    certificate: list[Lemma]
    dropped_user: list[str]
    cti: Cti | None
    windows: int
    obligations: int
    seconds: float
    note: str = ""
    used: list[Window] = field(default_factory=list)
    """The windows the proof reasoned with (the conformance check walks them)."""
    conformance: int = 0
    """Transitions the conformance check saw the engine make (verifier/conformance.py)."""


class Houdini:
    """One solver per obligation (the step of an anchor; its creation by start or by each
    source), with every candidate as a tracked hypothesis over the obligation's pre-state;
    a candidate is checked by asserting its negation over the post-state."""

    def __init__(self, ab: Abstract, lemmas: list[Lemma]) -> None:
        self.ab = ab
        self.alg = Z3States()
        self.lemmas = lemmas
        self.queries = 0
        self.obls: dict[str, list[tuple[str, Any, dict[str, Any], dict[str, Any],
                                        list[tuple[Any, int]]]]] = {}
        for a in ab.windows:
            self.obls[a] = [self._solver(a, *o) for o in self._obligations(a)]

    def vars(self, a: str, tag: str) -> dict[str, Any]:
        return {s: self.alg.var(f"{tag}.{a}.{s}") for s in self.ab.windows[a].slots}

    def _obligations(self, a: str) -> list[tuple[str, list[Any], dict[str, Any],
                                               dict[str, Any], str | None]]:
        w = self.ab.windows[a]
        al = self.alg
        pre, post = self.vars(a, "pre"), self.vars(a, "post")
        out: list[tuple[str, list[Any], dict[str, Any], dict[str, Any], str | None]] = [
            ("operation", [f(al, pre, post) for _, f in step(w)], pre, post, a)]
        for src in self.ab.sources[a] or (None,):
            mid = self.vars(a, f"new{src}")
            rel = [f(al, {}, mid) for _, f in created(w)]
            if src is None:
                out.append(("start", rel, {}, mid, None))
                continue
            sv = self.vars(src, f"src{a}")
            rel += [mid[s] == sv[s] for s in w.pre]
            rel.append(sv[src] == al.const["active"])
            out.append((f"created by an event of {src}", rel, sv, mid, src))
        return out

    def _solver(self, a: str, label: str, rel: list[Any], pre: dict[str, Any],
                post: dict[str, Any], hyp: str | None
                ) -> tuple[str, Any, dict[str, Any], dict[str, Any], list[tuple[Any, int]]]:
        s = self.alg.solver()
        s.set("timeout", 10_000)
        s.set("core.minimize", True)
        s.add(*rel)
        marks: list[tuple[Any, int]] = []
        for i, lem in enumerate(self.lemmas):
            if hyp is not None and lem.anchor == hyp:
                mark = self.alg.boolean(f"lemma{i}")
                s.add(z3.Implies(mark, ev(self.alg, lem.formula, pre)))
                marks.append((mark, i))
        return label, s, pre, post, marks

    def begin(self, live: set[int]) -> None:
        """Assume the live lemmas in every obligation until :meth:`end` (a Houdini round)."""
        for obls in self.obls.values():
            for _, s, _, _, marks in obls:
                s.push()
                s.add(*[mk for mk, i in marks if i in live])

    def end(self) -> None:
        for obls in self.obls.values():
            for _, s, _, _, _ in obls:
                s.pop()

    def check(self, c: int, live: set[int] | None = None
              ) -> tuple[bool, Cti | None, set[int]]:
        """Is lemma c preserved by every obligation of its anchor, assuming the round's
        lemmas before (``live`` given: assuming those, with the unsat core - the lemmas
        the proof used)? (ok, a CTI when not, the lemmas used)."""
        lem = self.lemmas[c]
        used: set[int] = set()
        for label, s, pre, post, marks in self.obls[lem.anchor]:
            s.push()
            s.add(z3.Not(ev(self.alg, lem.formula, post)))
            self.queries += 1
            r = s.check(*[mk for mk, i in marks if i in live]) if live is not None \
                else s.check()
            if r == z3.sat:
                model = s.model()
                cti = Cti(lem.anchor, label, _read(model, pre), _read(model, post), False)
                s.pop()
                return False, cti, used
            if r != z3.unsat:
                s.pop()
                return False, None, used
            if live is not None:
                core = {str(x) for x in s.unsat_core()}     # a few names: cheap to print
                used |= {int(name[5:]) for name in core if name.startswith("lemma")}
            s.pop()
        return True, None, used

    def run(self, goal: int, cands: set[int]) -> tuple[list[int] | None, Cti | None]:
        """Drop candidates until the rest is inductive, then the goal under them: (the
        certificate - the unsat-core closure of what the goal uses - or the CTI)."""
        live = set(cands)
        while True:
            bad: set[int] = set()
            self.begin(live | {goal})
            for c in sorted(live):
                if c in bad:
                    continue
                ok, cti, _ = self.check(c)
                if ok:
                    continue
                bad.add(c)
                if cti is not None:   # the same post-state refutes every lemma false in it
                    anchor = self.lemmas[c].anchor
                    bad |= {i for i in live if self.lemmas[i].anchor == anchor and
                            not ev(PYS, self.lemmas[i].formula, cti.post)}
            self.end()
            if not bad:
                break
            live -= bad
        hyps = live | {goal}
        ok, cti, used = self.check(goal, hyps)
        if not ok:              # a counterexample, or unknown (a timeout): never proved
            return None, cti
        need = set(used) - {goal}
        todo = list(need)
        while todo:
            _, _, more = self.check(todo.pop(), hyps)
            for i in more - need - {goal}:
                need.add(i)
                todo.append(i)
        return sorted(need), None


def _read(model: Any, vs: Mapping[str, Any]) -> dict[str, str]:
    return {s: str(model.eval(v, model_completion=True)) for s, v in vs.items()}


def prove(m: Model, prop: Property, user: Iterable[Property] = (),
          use_templates: bool = True) -> StateProof:
    """Try the window proof of one property (Unsupported when it does not apply)."""
    t0 = time.perf_counter()
    norm = normalise(m, prop)
    extra: dict[str, set[str]] = {norm.anchor: slots_of(norm.formula) - set(
        _chain_names(m, norm.anchor))}
    user_norm: list[tuple[Property, Normal]] = []
    for lp in user:
        try:
            un = normalise(m, lp)
        except Unsupported:
            continue
        user_norm.append((lp, un))
        extra.setdefault(un.anchor, set()).update(
            slots_of(un.formula) - set(_chain_names(m, un.anchor)))
    ab = abstraction(m, norm.anchor, {a: frozenset(s) for a, s in extra.items()},
                     close=False)
    goal = Lemma(norm.anchor, norm.formula, prop.name)
    cands: list[Lemma] = []
    for lp, un in user_norm:
        if un.anchor in ab.windows and slots_of(un.formula) <= set(ab.windows[un.anchor].slots):
            cands.append(Lemma(un.anchor, un.formula, lp.name))
    queries = 0
    cert: list[Lemma] = []
    cti: Cti | None = None
    proved = False
    windows = 0

    def attempt(pool: list[Lemma]) -> bool:
        nonlocal queries, cert, cti
        lemmas = [goal, *pool]
        h = Houdini(ab, lemmas)
        cert_ids, cti = h.run(0, set(range(1, len(lemmas))))
        queries += h.queries
        if cert_ids is None:
            return False
        cert = [lemmas[i] for i in cert_ids]
        return True

    # the goal with the user's lemmas first: no abstract windows are needed for it
    proved = attempt(cands)
    if not proved and use_templates:
        _close(ab)            # the abstract reachable windows: a CTI, or candidate lemmas
        windows = sum(len(r) for r in ab.reach.values())
        for d in ab.states(norm.anchor):
            if not ev(PYS, norm.formula, d):
                return StateProof(False, norm.anchor, [], [], _abstract_cti(ab, norm),
                                  windows, queries, time.perf_counter() - t0,
                                  "an abstract window violates it (the abstraction may be "
                                  "too coarse, or the property false)",
                                  used=list(ab.windows.values()))
        proved = attempt(cands + strongest(ab)) or attempt(cands + filtered(ab))
    for c in cert:
        w = ab.windows[c.anchor]
        c.text = f"always forall x in {c.anchor}: {formula_text(m, w, c.formula)}"
    user_names = [c.name for c in cands if c.name]
    if cti is not None:
        pre_t = tuple(cti.pre.get(s, "") for s in ab.windows[cti.anchor].slots)
        cti.reached = pre_t in ab.reach.get(cti.anchor, set())
        if cti.operation != "operation":
            cti.reached = False
    return StateProof(proved, norm.anchor, cert, [], cti, windows, queries,
                      time.perf_counter() - t0, "" if not user_names else
                      "user lemmas: " + ", ".join(user_names),
                      used=list(ab.windows.values()))


def _abstract_cti(ab: Abstract, norm: Normal) -> Cti | None:
    w = ab.windows[norm.anchor]
    cs = step(w)
    for d in ab.states(norm.anchor):
        if not ev(PYS, norm.formula, d):
            continue
        for nxt in successors(w, cs, d):
            if not ev(PYS, norm.formula, nxt):
                return Cti(norm.anchor, "operation", d, nxt, True)
    bad = next(d for d in ab.states(norm.anchor) if not ev(PYS, norm.formula, d))
    return Cti(norm.anchor, "creation", {}, bad, True)


__all__ = ["Cti", "Lemma", "StateProof", "Unsupported", "abstraction", "normalise", "prove"]
