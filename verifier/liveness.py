"""Liveness: ``eventually P`` and ``forall r in D: P leads to Q`` under a stated fairness
assumption (issue 23; docs/properties.md, "Liveness").

Bounded: the property search's state graph (the same menu, values and signatures) is
explored to the depth with its edges; a *fair lasso* - a path to a state where P holds and
Q does not, then on through states where Q does not, into a loop the fairness assumption
allows (or into a state where nothing can happen) - is a counterexample, replayed on the
interpreter before it is reported. None within the explored graph is ``HOLDS`` (bounded),
unless the graph closed (``PROVED``) or the ranking argument below applies.

Fairness (a loop is fair when): ``leaf`` - no instance is an active leaf in every state of
the loop (an active leaf is eventually achieved, failed or removed); ``event`` - every
event some active instance could raise in every state of the loop is raised by it in the
loop; ``no`` - always. Within a strongly connected component of the graph no goal state
changes (final is forever, active never waits again, instances never disappear), so the
components decide fairness: a component is fair when a walk through all its states and
the edges fairness asks for is.

Ranking (``PROVED`` for any number of instances and trace length, leaf fairness):
``forall r in D: r is active leads to r is final`` (and ``eventually Root is final``)
when no goal below D is triggered (r's subtree is made with r and only shrinks) and the
*needs* graph over D's subtree is acyclic - activation of s needs its parent active and its
`precedes` blockers in scope final; a leaf's completion needs its activation; a non-leaf's
completion needs its children's - with every blocker's scope inside D's subtree. Then the
live instances below r are a rank that never grows, and while r is live some leaf below it
is active (the least unmet need is a leaf's completion whose activation is met), which leaf
fairness ends: the rank falls until r is final.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.runtime.engine import Engine, Refused
from gmodsctl.runtime.instance import Instance
from gmodsctl.runtime.props import Evaluator
from gmodsctl.runtime.static import SpecFacts
from gmodsctl.trace import ops as T
from gmodsctl.trace.run import apply

Binding = tuple[str, ...]


@dataclass
class Node:
    depth: int
    parent: int | None
    via: T.Op | None
    engine: Engine | None
    facts: dict[Binding, tuple[bool, bool]] = field(default_factory=dict)
    leaves: frozenset[str] = frozenset()
    enabled: frozenset[tuple[str, str]] = frozenset()
    edges: list[tuple[T.Op, int]] = field(default_factory=list)
    expanded: bool = False


def split(prop: Property) -> tuple[tuple[str, ...], str | None, E.Expr, E.Expr]:
    """(variables, domain, P, Q): ``eventually P`` is ``true leads to P`` from the start."""
    body = prop.body
    assert body is not None
    if prop.kind == "eventually":
        return (), None, E.Num(1.0), body
    if isinstance(body, E.Quant):
        inner = body.body
        assert isinstance(inner, E.Binary)
        return body.vars, body.domain, inner.left, inner.right
    assert isinstance(body, E.Binary)
    return (), None, body.left, body.right


def facts_of(e: Engine, prop: Property) -> dict[Binding, tuple[bool, bool]]:
    names, domain, p, q = split(prop)
    ev = Evaluator(e)
    if e.root is None:
        return {(): (True, False)} if prop.kind == "eventually" else {}
    if not names:
        return {(): (bool(ev.value(p, {})), bool(ev.value(q, {})))}
    insts: list[Instance] = list(e.by_spec.get(domain or "", ()))
    out: dict[Binding, tuple[bool, bool]] = {}

    def go(i: int, env: dict[str, Instance | None]) -> None:
        if i == len(names):
            key = tuple(x.id for x in env.values() if x is not None)
            out[key] = (bool(ev.value(p, env)), bool(ev.value(q, env)))
            return
        for inst in insts:
            go(i + 1, {**env, names[i]: inst})
    go(0, {})
    return out


def fairness_facts(e: Engine) -> tuple[frozenset[str], frozenset[tuple[str, str]]]:
    leaves = frozenset(i.id for i in e.instances.values()
                       if i.state.value == "active" and not i.children)
    enabled = frozenset((ev, i.id) for i in e.instances.values() if i.state.value == "active"
                        for ev in e.model.events_from(i.spec))
    return leaves, enabled


def label(op: T.Op) -> tuple[str, str] | None:
    return (op.name, op.by) if isinstance(op, T.Event) else None


class Lasso:
    """A counterexample: ops (prefix, then the loop from ``loop_start``; None: it ends in a
    state where nothing can happen), the binding and what it shows."""

    def __init__(self, ops: list[T.Op], loop_start: int | None, binding: Binding) -> None:
        self.ops, self.loop_start, self.binding = ops, loop_start, binding


def explore(search: Any) -> tuple[list[Node], bool, bool]:
    """The state graph to the search's depth and state budget: (nodes, closed, stopped).
    ``search`` is a PropertySearch: its menu, initial state, clone and signature."""
    prop = search.prop
    search.prime()                      # every never-renamed value known before a signature
    start = search.initial()
    nodes = [Node(0, None, None, start, facts_of(start, prop), *fairness_facts(start))]
    index = {search.signature(start): 0}
    frontier = [0]
    deadline = time.perf_counter() + search.budget_s
    stopped = False
    for d in range(1, search.depth + 1):
        nxt: list[int] = []
        for i in frontier:
            e = nodes[i].engine
            assert e is not None
            for op in search.menu(e):
                if len(nodes) >= search.max_states or time.perf_counter() > deadline:
                    stopped = True
                    break
                e2 = search.clone(e)
                try:
                    apply(e2, op)
                except Refused:
                    continue
                sig = search.signature(e2)
                j = index.get(sig)
                if j is None:
                    j = len(nodes)
                    index[sig] = j
                    nodes.append(Node(d, i, op, e2, facts_of(e2, prop), *fairness_facts(e2)))
                    nxt.append(j)
                nodes[i].edges.append((op, j))
            if stopped:
                break
            nodes[i].expanded = True
            if d > 1:
                nodes[i].engine = None       # expanded: only the frontier keeps engines
        if stopped:
            break
        frontier = nxt
        if not frontier:
            break
    closed = not stopped and all(n.expanded for n in nodes)
    return nodes, closed, stopped


def find_lasso(nodes: list[Node], fairness: str) -> Lasso | None:
    import networkx as nx

    bindings = sorted({b for n in nodes for b, (p, q) in n.facts.items() if p and not q},
                      key=lambda b: (len(b), b))
    best: tuple[int, Lasso] | None = None
    for b in bindings:
        inside = [i for i, n in enumerate(nodes) if b in n.facts and not n.facts[b][1]]
        g = nx.DiGraph()
        g.add_nodes_from(inside)
        members = set(inside)
        for i in inside:
            for _, j in nodes[i].edges:
                if j in members:
                    g.add_edge(i, j)
        fair_nodes: set[int] = set()
        fair_scc: dict[int, list[int]] = {}
        for i in inside:                  # the organization may stop here (once started)
            if i != 0 and idle_fair(nodes[i], fairness):
                fair_nodes.add(i)
                fair_scc[i] = [i]
        for comp in nx.strongly_connected_components(g):
            states = sorted(comp)
            cyclic = len(states) > 1 or g.has_edge(states[0], states[0])
            if cyclic and all(nodes[s].expanded for s in states) and \
                    _fair(nodes, g, states, fairness):
                fair_nodes |= comp
                for s in states:
                    fair_scc.setdefault(s, states)
        if not fair_nodes:
            continue
        can = set(fair_nodes)
        todo = deque(fair_nodes)
        rev = g.reverse(copy=False)
        while todo:
            x = todo.popleft()
            for y in rev.successors(x):
                if y not in can:
                    can.add(y)
                    todo.append(y)
        starts = [i for i in inside if nodes[i].facts[b][0] and i in can]
        if not starts:
            continue
        u = min(starts, key=lambda i: (nodes[i].depth, i))
        path = _path(g, u, fair_nodes)
        v = path[-1]
        idle = fair_scc[v] == [v] and idle_fair(nodes[v], fairness)
        loop = [v] if idle else _loop(nodes, g, fair_scc[v], v, fairness)
        ops = _prefix(nodes, u) + _ops(nodes, path) + _ops(nodes, loop)
        loop_start = None if idle else len(_prefix(nodes, u)) + len(path) - 1
        size = len(ops)
        if best is None or size < best[0]:
            best = (size, Lasso(ops, loop_start, b))
    return None if best is None else best[1]


def idle_fair(n: Node, fairness: str) -> bool:
    """May the organization do nothing more from this state? Always without fairness;
    under leaf fairness only with no active leaf; under event fairness only with no event
    an active instance could raise (then nothing can happen but settling)."""
    if fairness == "no":
        return True
    if fairness == "leaf":
        return not n.leaves
    return not n.enabled and not n.leaves if not n.edges else not n.enabled


def _fair(nodes: list[Node], g: Any, states: list[int], fairness: str) -> bool:
    if fairness == "no":
        return True
    if fairness == "leaf":
        always = frozenset.intersection(*(nodes[s].leaves for s in states))
        return not always
    always_on = frozenset.intersection(*(nodes[s].enabled for s in states))
    inside = set(states)
    taken = {label(op) for s in states for op, j in nodes[s].edges if j in inside}
    return always_on <= taken


def _path(g: Any, u: int, targets: set[int]) -> list[int]:
    prev: dict[int, int | None] = {u: None}
    todo = deque([u])
    while todo:
        x = todo.popleft()
        if x in targets:
            out = [x]
            while prev[out[-1]] is not None:
                out.append(prev[out[-1]])  # type: ignore[arg-type]
            return out[::-1]
        for y in sorted(g.successors(x)):
            if y not in prev:
                prev[y] = x
                todo.append(y)
    raise AssertionError("no path to a fair component")


def _loop(nodes: list[Node], g: Any, comp: list[int], v: int, fairness: str) -> list[int]:
    """A closed walk from v inside its component: the shortest cycle when fairness allows
    it, else one through every state and every edge fairness asks for."""
    if not nodes[v].edges:
        return [v]                    # nothing can happen: the execution ends here
    sub = g.subgraph(comp)
    shortest = _cycle(sub, v, v)
    if _fair(nodes, sub, sorted(set(shortest)), fairness) and \
            _walk_fair(nodes, shortest, fairness):
        return shortest
    walk = [v]
    for s in comp:
        walk += _cycle(sub, walk[-1], s)[1:]
    want = frozenset.intersection(*(nodes[s].enabled for s in comp)) \
        if fairness == "event" else frozenset()
    for lab in sorted(want):
        for s in comp:
            hit = next((j for op, j in nodes[s].edges if label(op) == lab and j in comp), None)
            if hit is not None:
                walk += _cycle(sub, walk[-1], s)[1:]
                walk.append(hit)
                break
    walk += _cycle(sub, walk[-1], v)[1:]
    return walk


def _walk_fair(nodes: list[Node], walk: list[int], fairness: str) -> bool:
    states = walk[:-1] or walk
    if fairness == "no":
        return True
    if fairness == "leaf":
        return not frozenset.intersection(*(nodes[s].leaves for s in states))
    on = frozenset.intersection(*(nodes[s].enabled for s in states))
    taken = {lab for a, b in zip(walk, walk[1:], strict=False)
             for op, j in nodes[a].edges if j == b for lab in [label(op)]}
    return on <= taken


def _cycle(g: Any, a: int, b: int) -> list[int]:
    """Shortest walk a -> b of at least one edge (a == b: a cycle)."""
    prev: dict[int, int] = {}
    todo: deque[int] = deque()
    for y in sorted(g.successors(a)):
        if y not in prev:
            prev[y] = a
            todo.append(y)
    seen = set(prev)
    while todo:
        x = todo.popleft()
        if x == b:
            out = [x]
            while out[-1] != a or len(out) == 1:
                out.append(prev[out[-1]])
                if out[-1] == a:
                    break
            return out[::-1]
        for y in sorted(g.successors(x)):
            if y not in seen:
                seen.add(y)
                prev[y] = x
                todo.append(y)
    if a == b:
        return [a]
    raise AssertionError("not strongly connected")


def _prefix(nodes: list[Node], u: int) -> list[T.Op]:
    out: list[T.Op] = []
    i: int | None = u
    while i is not None and nodes[i].via is not None:
        out.append(nodes[i].via)  # type: ignore[arg-type]
        i = nodes[i].parent
    return out[::-1]


def _ops(nodes: list[Node], walk: list[int]) -> list[T.Op]:
    out: list[T.Op] = []
    for a, b in zip(walk, walk[1:], strict=False):
        out.append(next(op for op, j in nodes[a].edges if j == b))
    return out


def replay(search: Any, lasso: Lasso) -> str | None:
    """Re-run the lasso on a fresh engine: None when it is what it claims (P then never Q,
    the loop returns to its first state and is fair), else what differs."""
    prop = search.prop
    e = search.initial()
    seen_p = False
    sigs: list[Any] = [search.signature(e)]
    facts = [facts_of(e, prop)]
    fair = [fairness_facts(e)]
    for op in lasso.ops:
        try:
            apply(e, op)
        except Refused as why:
            return f"the interpreter refused `{op}`: {why}"
        sigs.append(search.signature(e))
        facts.append(facts_of(e, prop))
        fair.append(fairness_facts(e))
    b = lasso.binding
    first = next((k for k, f in enumerate(facts) if b in f and f[b][0] and not f[b][1]), None)
    if first is None:
        return "P never held without Q"
    seen_p = True
    if any(b in f and f[b][1] for f in facts[first:]):
        return "Q held after P"
    if lasso.loop_start is not None:
        k = lasso.loop_start
        if sigs[k] != sigs[-1]:
            return "the loop does not return to its first state"
        states = range(k, len(sigs) - 1)
        if prop.fair == "leaf" and frozenset.intersection(*(fair[s][0] for s in states)):
            return "the loop keeps an active leaf active (unfair)"
        if prop.fair == "event":
            on = frozenset.intersection(*(fair[s][1] for s in states))
            taken = {label(op) for op in lasso.ops[k:]}
            if not on <= taken:
                return "the loop never raises an event it could always raise (unfair)"
    else:
        leaves, enabled = fair[-1]
        if prop.fair == "leaf" and leaves:
            return "an active leaf is left active forever (unfair)"
        if prop.fair == "event" and enabled:
            return "an event that could be raised is never raised (unfair)"
    return None if seen_p else "P never held"


# ---- the ranking argument -----------------------------------------------------------------
def ranking(m: Model, prop: Property) -> str | None:
    """Why the property holds by the ranking argument, or None when it does not apply."""
    if prop.fair != "leaf":
        return None
    names, domain, p, q = split(prop)
    if prop.kind == "eventually":
        root = m.root
        if root is None or not (isinstance(q, E.Is) and isinstance(q.subject, E.Ref) and
                                q.subject.path == (root.name,) and q.state == "final"):
            return None
        domain = root.name
    else:
        if len(names) != 1 or domain not in m.goal_index:
            return None
        v = names[0]
        if not (isinstance(p, E.Is) and isinstance(p.subject, E.Ref) and p.subject.path == (v,)
                and p.state == "active" and isinstance(q, E.Is) and
                isinstance(q.subject, E.Ref) and q.subject.path == (v,) and q.state == "final"):
            return None
    assert domain is not None
    below = m.descendants(domain)
    if any(m.is_triggered(s) for s in below):
        return None
    subtree = {domain, *below}
    facts = SpecFacts(m)
    needs: dict[str, set[str]] = {}
    for s in subtree:
        g = m.goal(s)
        act, fin = f"act:{s}", f"fin:{s}"
        needs.setdefault(act, set())
        needs.setdefault(fin, set())
        if g.children:
            needs[fin] |= {f"fin:{c}" for c in g.children}
        else:
            needs[fin].add(act)
        if s == domain:
            continue
        parent = m.parent(s)
        if parent is not None:
            needs[act].add(f"act:{parent}")
        for _, cca, specs in facts.blockers.get(s, ()):
            if cca not in subtree:
                return None             # blocked by instances outside r's subtree
            for b in specs:
                if b in subtree and (b == cca or cca in m.ancestors(b)):
                    needs[act].add(f"fin:{b}")
    if _cyclic(needs):
        return None
    what = "the root" if prop.kind == "eventually" else f"every active {domain}"
    return (f"by ranking, under leaf fairness: nothing below {domain} is triggered, so the "
            f"live instances of {what}'s subtree are a rank that never grows; the needs "
            f"of its goals (activation after parent and `precedes` blockers, completion "
            f"after children) are acyclic, so some leaf below it is active until it is "
            "final, and leaf fairness ends that leaf - for any number of instances and "
            "any trace length")


def _cyclic(needs: dict[str, set[str]]) -> bool:
    state: dict[str, int] = {}
    for start in sorted(needs):
        if start in state:
            continue
        stack = [(start, iter(sorted(needs[start])))]
        state[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                continue
            s = state.get(nxt, 0)
            if s == 1:
                return True
            if s == 0:
                state[nxt] = 1
                stack.append((nxt, iter(sorted(needs.get(nxt, ())))))
    return False


__all__ = ["Lasso", "explore", "find_lasso", "ranking", "replay", "split"]
