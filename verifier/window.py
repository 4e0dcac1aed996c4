"""State windows: an abstraction of the instance model's goal *states* for unbounded proofs
of the modeller's ``always``/``never`` properties (issue 23; docs/properties.md).

A property ``always forall x in S: Q`` reads the states of x, of x's ancestors and of
instances that are unique relative to them. The *window* of x is that set of instances,
one slot per spec goal: the chain from the root to x, and *companions* - an instance of T
that is the only T below a chain slot c because every spec goal from c down to T is
untriggered (created with c and never again; the property search's menu has no
supervisor ``create``). Everything else in the instance tree is *outside*: any number of
instances, in any state, doing anything the rules allow.

:func:`step` is the relation between a window's states before and after one operation of
the menu (event, achieve, fail, modify, assign): what the engine's rules - settle,
negative triggers, AND/OR verdicts, obviation below a final goal, activation after
`precedes` - allow a slot to do, given only the slots of the window and with outside
instances free. :func:`created` is the window of an x just created (with its block of
untriggered descendants) from the window of the active instance whose event created it
(Def. 3.2's scope: that instance's window contains every slot that already existed).
Both are written once over a small boolean algebra: Python values for the abstract
reachability search and the differential test against the engine
(tests/verifier/test_window.py), z3 terms for the inductive checks (verifier/stateproof.py).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar

from gmodsctl.model import Model
from gmodsctl.runtime.static import SpecFacts

STATES = ("triggered", "active", "achieved", "failed", "obviated", "removed")
LIVE = frozenset({"triggered", "active"})
FINAL = frozenset(STATES) - LIVE

MAX_SLOTS = 64
"""A window larger than this is not attempted (the search is exponential in it)."""

V = TypeVar("V", contravariant=True)
B = TypeVar("B")


class StateAlgebra(Protocol[V, B]):
    def lit(self, b: bool) -> B: ...
    def and_(self, *xs: B) -> B: ...
    def or_(self, *xs: B) -> B: ...
    def not_(self, x: B) -> B: ...
    def implies(self, a: B, b: B) -> B: ...
    def in_(self, v: V, states: frozenset[str]) -> B: ...
    def same(self, a: V, b: V) -> B: ...


class PyStates:
    """Evaluates on state names (the search, the differential test)."""

    def lit(self, b: bool) -> bool:
        return b

    def and_(self, *xs: bool) -> bool:
        return all(xs)

    def or_(self, *xs: bool) -> bool:
        return any(xs)

    def not_(self, x: bool) -> bool:
        return not x

    def implies(self, a: bool, b: bool) -> bool:
        return (not a) or b

    def in_(self, v: str, states: frozenset[str]) -> bool:
        return v in states

    def same(self, a: str, b: str) -> bool:
        return a == b


PYS = PyStates()


class Unsupported(Exception):
    """The model or property is outside what a window can express (said why)."""


@dataclass
class Window:
    """The slots of the window of an instance of ``anchor``: spec -> parent slot (None for
    the root), top-down. ``new``: the slots created in the operation that creates the
    anchor (its block: from ``origin``, the nearest triggered spec goal on the chain, or
    the root, down); the others existed before."""

    anchor: str
    parent: dict[str, str | None]
    chain: tuple[str, ...]
    origin: str
    new: frozenset[str]
    kids: dict[str, tuple[str, ...]] = field(default_factory=dict)
    outside_kids: dict[str, bool] = field(default_factory=dict)
    settle: dict[str, bool] = field(default_factory=dict)
    removable: dict[str, bool] = field(default_factory=dict)
    decomposition: dict[str, str] = field(default_factory=dict)
    blocked_by: dict[str, tuple[str, ...]] = field(default_factory=dict)
    blocked_outside: dict[str, bool] = field(default_factory=dict)

    @property
    def slots(self) -> tuple[str, ...]:
        return tuple(self.parent)

    @property
    def pre(self) -> tuple[str, ...]:
        return tuple(s for s in self.parent if s not in self.new)

    def depth(self, slot: str) -> int:
        return self.chain.index(slot) if slot in self.chain else -1


def chain(m: Model, spec: str) -> tuple[str, ...]:
    return (*reversed(list(m.ancestors(spec))), spec)


def unique_below(m: Model, top: str, spec: str) -> bool:
    """Exactly one instance of ``spec`` lies below an instance of ``top``: every spec goal
    strictly below ``top`` down to ``spec`` is untriggered (made with its parent, once)."""
    node: str | None = spec
    while node is not None and node != top:
        if m.is_triggered(node):
            return False
        node = m.parent(node)
    return node == top and spec != top


def home(m: Model, chain_specs: tuple[str, ...], spec: str) -> str | None:
    """The chain slot a companion ``spec`` hangs from, or None when it has none."""
    if spec in chain_specs:
        return spec
    for a in m.ancestors(spec):
        if a in chain_specs:
            return a if unique_below(m, a, spec) else None
    return None


def build(m: Model, anchor: str, extra: frozenset[str] = frozenset(),
          facts: SpecFacts | None = None) -> Window:
    """The window of ``anchor`` with the companions ``extra`` and those its `precedes`
    blockers need (closed under parents)."""
    facts = facts or SpecFacts(m)
    ch = chain(m, anchor)
    slots: dict[str, str | None] = {}

    def add(spec: str) -> None:
        if spec in slots:
            return
        if home(m, ch, spec) is None:
            raise Unsupported(f"{spec} is not unique relative to the chain of {anchor}")
        p = m.parent(spec)
        if p is not None:
            add(p)
        slots[spec] = p

    for s in ch:
        add(s)
    for s in sorted(extra):
        add(s)
    changed = True
    while changed:
        changed = False
        for s in list(slots):
            for _, cca, specs in facts.blockers.get(s, ()):
                for b in sorted(specs):
                    if b not in slots and b != cca and unique_below(m, cca, b) and \
                            home(m, ch, b) is not None:
                        add(b)
                        changed = True
        if len(slots) > MAX_SLOTS:
            raise Unsupported(f"the window of {anchor} has more than {MAX_SLOTS} slots")
    order = [s for s in _topdown(m) if s in slots]
    parent = {s: slots[s] for s in order}
    origin = next((s for s in reversed(ch) if m.is_triggered(s)), ch[0])
    new = frozenset(s for s in parent if s == origin or origin in m.ancestors(s))
    w = Window(anchor, parent, ch, origin, new)
    negative = {t.target for t in m.triggers if not t.positive}
    for s in parent:
        g = m.goal(s)
        w.kids[s] = tuple(c for c in parent if parent[c] == s)
        w.outside_kids[s] = any(c not in parent or m.is_triggered(c) for c in g.children)
        w.settle[s] = not w.kids[s] and not facts.untriggered_children[s]
        w.removable[s] = s in negative
        w.decomposition[s] = g.decomposition or "and"
        inside: list[str] = []
        outside = False
        for _, cca, specs in facts.blockers.get(s, ()):
            for b in sorted(specs):
                # the engine counts the live b instances at or below the scope (the
                # nearest cca ancestor-or-self): a b elsewhere never blocks
                if b == cca:
                    inside.append(cca)
                elif cca not in m.ancestors(b):
                    continue
                elif b in parent and unique_below(m, cca, b):
                    inside.append(b)
                else:
                    outside = True
                    if b in parent:
                        inside.append(b)     # this one blocks; others may, too
        w.blocked_by[s] = tuple(dict.fromkeys(inside))
        w.blocked_outside[s] = outside
    return w


def _topdown(m: Model) -> list[str]:
    out: list[str] = []
    root = m.root
    if root is None:
        return out
    stack = [root.name]
    while stack:
        g = stack.pop()
        out.append(g)
        stack.extend(reversed(m.children(g)))
    return out


# ---- the relations ------------------------------------------------------------------------
Constraint = tuple[tuple[str, ...], Callable[[Any, Mapping[str, Any], Mapping[str, Any]], Any]]
"""(the post-state slots it reads, the formula over (algebra, pre, post))."""


def step(w: Window) -> list[Constraint]:
    """One operation of the property menu, on the window's slots (docs/properties.md,
    "Unbounded proofs"): each slot's post-state given its pre-state and its neighbours'.
    Engine rules (gmodsctl/runtime/engine.py) each constraint stands for: ``_finish``
    (final is forever; the live subtree of a goal that becomes final becomes obviated, or
    removed under a removal), ``_settle`` (achieve/fail only an active instance with no
    children), negative triggers (only targets), ``_verdict`` (AND/OR, with children the
    window does not see free), ``_activate``/``_blocked`` (never back to triggered;
    active only under an active parent with no live `precedes` blocker in the window)."""
    out: list[Constraint] = []
    for s in w.slots:
        out.extend(_slot_step(w, s))
    return out


def _newly_final(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any], s: str) -> Any:
    return a.and_(a.in_(pre[s], LIVE), a.in_(post[s], FINAL))


def _slot_step(w: Window, s: str) -> Iterator[Constraint]:
    p = w.parent[s]
    kids = w.kids[s]
    dec = w.decomposition[s]
    outside = w.outside_kids[s]

    def stays_final(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        return a.implies(a.in_(pre[s], FINAL), a.same(post[s], pre[s]))
    yield (s,), stays_final

    def never_waits_again(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        return a.implies(a.in_(pre[s], frozenset({"active"})),
                         a.not_(a.in_(post[s], frozenset({"triggered"}))))
    yield (s,), never_waits_again

    blockers = w.blocked_by[s]
    act_vars = (s, *((p,) if p else ()), *blockers)

    def activation(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        became = a.and_(a.in_(pre[s], frozenset({"triggered"})),
                        a.in_(post[s], frozenset({"active"})))
        ok = [a.not_(a.in_(post[b], LIVE)) for b in blockers if b != s]
        if p is not None:
            ok.append(a.in_(post[p], frozenset({"active"})))
        return a.implies(became, a.and_(*ok))
    yield act_vars, activation

    pvars = (s, p) if p else (s,)

    def obviated(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        became = a.and_(a.in_(pre[s], LIVE), a.in_(post[s], frozenset({"obviated"})))
        if p is None:
            return a.not_(became)
        return a.implies(became, a.and_(_newly_final(a, pre, post, p),
                                        a.in_(post[p], frozenset({"achieved", "failed",
                                                                   "obviated"}))))
    yield pvars, obviated

    def removed(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        became = a.and_(a.in_(pre[s], LIVE), a.in_(post[s], frozenset({"removed"})))
        why = [a.lit(w.removable[s])]
        if p is not None:
            why.append(a.and_(_newly_final(a, pre, post, p),
                              a.in_(post[p], frozenset({"removed"}))))
        return a.implies(became, a.or_(*why))
    yield pvars, removed

    def cascade(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        if p is None:
            return a.lit(True)
        return a.implies(a.and_(_newly_final(a, pre, post, p), a.in_(pre[s], LIVE)),
                         a.in_(post[s], FINAL))
    yield pvars, cascade

    kvars = (s, *kids)
    ach_fail = frozenset({"achieved", "failed"})

    def settled(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        """Achieved or failed: by the operation itself, or by its children's verdict."""
        became = a.and_(a.in_(pre[s], LIVE), a.in_(post[s], ach_fail))
        direct = a.and_(a.lit(w.settle[s]), a.in_(pre[s], frozenset({"active"})))
        some_new = a.or_(a.lit(outside), *(_newly_final(a, pre, post, k) for k in kids))
        all_final = a.and_(*(a.in_(post[k], FINAL) for k in kids))
        failed = frozenset({"failed"})
        achieved = frozenset({"achieved"})
        if dec == "and":
            v_ach = a.and_(all_final, some_new,
                           *(a.not_(a.in_(post[k], failed)) for k in kids))
            v_fail = a.or_(a.lit(outside), *(a.and_(_newly_final(a, pre, post, k),
                                                    a.in_(post[k], failed)) for k in kids))
        else:
            v_ach = a.or_(a.lit(outside), *(a.and_(_newly_final(a, pre, post, k),
                                                   a.in_(post[k], achieved)) for k in kids))
            v_fail = a.and_(all_final, some_new,
                            *(a.not_(a.in_(post[k], achieved)) for k in kids))
        verdict_ach = a.and_(a.lit(bool(kids) or outside), v_ach)
        verdict_fail = a.and_(a.lit(bool(kids) or outside), v_fail)
        return a.and_(
            a.implies(a.and_(became, a.in_(post[s], achieved)),
                      a.or_(direct, verdict_ach)),
            a.implies(a.and_(became, a.in_(post[s], failed)),
                      a.or_(direct, verdict_fail)))
    yield kvars, settled

    def must_decide(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any]) -> Any:
        """A verdict the window's children force (the engine decides it at once)."""
        if not kids:
            return a.lit(True)
        live = a.in_(pre[s], LIVE)
        failed, achieved = frozenset({"failed"}), frozenset({"achieved"})
        win = achieved if dec == "or" else failed
        forced = [a.or_(*(a.and_(_newly_final(a, pre, post, k), a.in_(post[k], win))
                          for k in kids))]
        if not outside:
            lose = achieved if dec == "or" else failed
            forced.append(a.and_(*(a.in_(post[k], FINAL) for k in kids),
                                 *(a.not_(a.in_(post[k], lose)) for k in kids),
                                 a.or_(*(_newly_final(a, pre, post, k) for k in kids))))
        return a.implies(a.and_(live, a.or_(*forced)), a.in_(post[s], FINAL))
    yield kvars, must_decide


def created(w: Window) -> list[Constraint]:
    """The anchor's block appears (Def. 3.2, §3.2.2): every new slot is triggered under a
    triggered parent, obviated under a final one, else active or - held back by a live
    `precedes` blocker of the window, or by one outside it - triggered. The slots that
    existed keep their states (the same operation's other effects are a :func:`step`
    after it)."""
    out: list[Constraint] = []
    for s in w.slots:
        if s not in w.new:
            continue
        p = w.parent[s]
        blockers = w.blocked_by[s]

        def rule(a: Any, pre: Mapping[str, Any], post: Mapping[str, Any], s: str = s,
                 p: str | None = p, blockers: tuple[str, ...] = blockers) -> Any:
            ob = frozenset({"obviated"})
            if p is None:
                up_final, up_wait = a.lit(False), a.lit(False)
            else:
                up_final = a.in_(post[p], FINAL)
                up_wait = a.in_(post[p], frozenset({"triggered"}))
            free = a.and_(*(a.not_(a.in_(post[b], LIVE)) for b in blockers if b != s))
            return a.and_(
                a.implies(up_final, a.in_(post[s], ob)),
                a.implies(a.and_(a.not_(up_final), up_wait),
                          a.in_(post[s], frozenset({"triggered"}))),
                a.implies(a.not_(up_final),
                          a.in_(post[s], LIVE)),
                a.implies(a.in_(post[s], frozenset({"active"})), free))
        out.append(((s, *((p,) if p else ()), *blockers), rule))
    return out


def instances(w: Window, x: Any) -> dict[str, Any] | None:
    """The instances of x's window in an engine state (slot -> Instance), or None when a
    companion is missing (it is made with its chain slot, so only mid-operation)."""
    out: dict[str, Any] = {}
    node = x
    for spec in reversed(w.chain):
        if node is None or node.spec != spec:
            return None
        out[spec] = node
        node = node.parent
    for s in w.slots:
        if s in out:
            continue
        p = w.parent[s]
        up = out.get(p) if p is not None else None
        kids = [c for c in up.children if c.spec == s] if up is not None else []
        if len(kids) != 1:
            return None
        out[s] = kids[0]
    return out


def allowed(cs: list[Constraint], pre: Mapping[str, str], post: Mapping[str, str]) -> bool:
    return all(f(PYS, pre, post) for _, f in cs)


def successors(w: Window, cs: list[Constraint], pre: Mapping[str, str],
               slots: tuple[str, ...] | None = None) -> Iterator[dict[str, str]]:
    """Every post-state the constraints allow (a small CSP, slots assigned top-down, each
    constraint checked once its slots are assigned)."""
    order = list(slots if slots is not None else w.slots)
    pos = {s: i for i, s in enumerate(order)}
    fixed = {s: pre[s] for s in w.slots if s not in pos}
    due: dict[int, list[Callable[[Any, Mapping[str, Any], Mapping[str, Any]], Any]]] = {}
    for vs, f in cs:
        last = max((pos[v] for v in vs if v in pos), default=0)
        due.setdefault(last, []).append(f)
    post: dict[str, str] = dict(fixed)

    awake = tuple(x for x in STATES if x != "triggered")

    def options(s: str) -> tuple[str, ...]:
        if s in pre and pre[s] in FINAL:
            return (pre[s],)             # final is forever (step's first rule)
        if s in pre and pre[s] == "active":
            return awake                 # never waits again (step's second rule)
        return STATES

    def go(i: int) -> Iterator[dict[str, str]]:
        if i == len(order):
            yield dict(post)
            return
        s = order[i]
        for v in options(s):
            post[s] = v
            if all(f(PYS, pre, post) for f in due.get(i, ())):
                yield from go(i + 1)
        del post[s]
    yield from go(0)


__all__ = ["FINAL", "LIVE", "PYS", "STATES", "Unsupported", "Window", "allowed", "build",
           "created", "instances", "step", "successors"]
