"""Checking the modeller's properties (docs/properties.md).

``always``/``never``/``possible``: a breadth-first search over every trace of up to
``depth`` operations, run by *the interpreter itself* (the engine ``run`` uses, fast paths
included) on concrete values. Values are compared only by equality, so a value that no
expression of the model or the property names matters only by which other values it
equals: each input is chosen from the constants the model and the property name, the
values already in the state, and one new value. States equal up to a renaming of the
other values have the same futures and are visited once. Breadth first, the first
violation (or witness) has the fewest operations. When the search runs out of new states
before the bound, every reachable state has been seen: the verdict is a proof, not a
bound.

``robust``: exact. Losing a set S of agents breaks a leaf spec goal exactly when S holds
every agent that could achieve it, so the smallest breaking set is the smallest set of
agents able to achieve some leaf (or of agents relying on the lost capability).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Protocol

from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.printer import expr_text
from gmodsctl.model.prop import Property
from gmodsctl.model.types import fmt_bound, problem
from gmodsctl.runtime.engine import Engine, Refused
from gmodsctl.runtime.organization import AgentState, Org
from gmodsctl.runtime.props import Vacuity, mentions_organization, state_holds
from gmodsctl.runtime.results import StepResult
from gmodsctl.semantics.readings import Semantics
from gmodsctl.trace import ops as T
from gmodsctl.trace.printer import op_text
from gmodsctl.trace.run import apply


class PropVerdict(StrEnum):
    PROVED = "proved"            # every reachable state seen: holds (or robust: exact)
    BOUNDED = "holds to depth"   # no violation within the bound: never called proved
    VIOLATED = "violated"        # a counterexample trace (or breaking set of agents)
    VACUOUS = "vacuous"          # no violation, but no implication's antecedent ever held
    WITNESSED = "possible"       # a witness trace reaches the state
    IMPOSSIBLE = "impossible"    # every reachable state seen: none satisfies it
    NOT_FOUND = "not found"      # no witness within the bound
    UNKNOWN = "unknown"          # the budget ran out before depth 1 was complete


EXIT = {PropVerdict.PROVED: 0, PropVerdict.BOUNDED: 0, PropVerdict.WITNESSED: 0,
        PropVerdict.VIOLATED: 1, PropVerdict.IMPOSSIBLE: 1, PropVerdict.VACUOUS: 3,
        PropVerdict.NOT_FOUND: 3, PropVerdict.UNKNOWN: 3}
"""verify's exit code per verdict (0 holds, 1 fails, 3 inconclusive)."""


@dataclass
class PropResult:
    prop: Property
    verdict: PropVerdict
    depth: int                  # the bound asked for
    complete_depth: int         # every trace this long was explored
    states: int
    seconds: float
    ops: list[T.Op] | None = None            # counterexample / witness
    breaking: list[str] | None = None        # robust: the smallest breaking set
    lost_goals: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    replay: str | None = None
    proof: str | None = None
    """How a PROVED that is not a closed state space was proved (verifier/declared.py,
    verifier/stateproof.py)."""
    certificate: list[str] = field(default_factory=list)
    """The lemmas (``always ...`` text) that make a window proof inductive."""
    cti: dict[str, Any] | None = None
    """A counterexample to induction: {anchor, operation, before, after, reached}."""
    loop_start: int | None = None
    """Liveness: the lasso's loop starts after this many operations of ``ops``."""
    lasso_for: str = ""
    """Liveness: the instances the lasso is about (``r = Review[1]``)."""

    @property
    def exit_code(self) -> int:
        """verify's exit code for this property. ``@expect("violated")``: a violation is
        the expected outcome (0); a proof that it holds refutes the expectation (1);
        anything else is inconclusive (3)."""
        if self.prop.expected == "violated":
            if EXIT[self.verdict] == 1:
                return 0
            return 1 if self.verdict is PropVerdict.PROVED else 3
        return EXIT[self.verdict]

    @property
    def operations(self) -> int:
        """Operations of the counterexample/witness (setup and the expect not counted)."""
        return sum(not isinstance(o, T.Expect | T.Reorganize) for o in self.ops or ())

    def allocate_command(self, model_path: str) -> str | None:
        """The ``allocate`` command that shows a robust property's breaking set."""
        if self.breaking:
            return f"gmodsctl allocate {model_path} --without {','.join(self.breaking)} " \
                   "--explain"
        return None

    def summary(self) -> str:
        v = self.verdict
        if v is PropVerdict.BOUNDED and self.cti is not None:
            return (f"not inductive (a counterexample to induction below); holds to depth "
                    f"{self.complete_depth} (bounded: not a proof)")
        if v is PropVerdict.BOUNDED:
            return f"holds to depth {self.complete_depth} (bounded: not a proof)"
        if v is PropVerdict.NOT_FOUND:
            return f"not possible within depth {self.complete_depth}"
        if v is PropVerdict.PROVED and self.proof is not None:
            return f"proved, {self.proof}"
        if v is PropVerdict.IMPOSSIBLE and self.proof is not None:
            return f"impossible, {self.proof}"
        if v is PropVerdict.PROVED and self.prop.kind != "robust":
            return f"proved (all {self.states} reachable states, up to renaming of values)"
        if v is PropVerdict.VIOLATED and self.breaking is not None:
            if self.prop.lose_capability is not None:
                return (f"violated: without capability {self.prop.lose_capability} no agent "
                        f"could achieve {', '.join(self.lost_goals)}")
            who = ", ".join(self.breaking) or "no agent at all"
            return f"violated: losing {who} leaves {', '.join(self.lost_goals)} unachievable"
        if v is PropVerdict.VIOLATED and self.prop.live and self.ops is not None:
            n = len(self.ops)
            who = f" for {self.lasso_for}" if self.lasso_for else ""
            if self.loop_start is None:
                return (f"violated{who}: after {n} operations the organization may do "
                        f"nothing more ({self.prop.fair} fairness allows it there), and "
                        "what it waits for never held")
            return (f"violated{who}: a fair lasso ({self.prop.fair} fairness) of {n} "
                    f"operations, the last {n - self.loop_start} repeating forever, where "
                    "what it waits for never holds")
        if v is PropVerdict.VIOLATED and self.ops is not None:
            n = self.operations
            return f"violated after {n} operation{'' if n == 1 else 's'}"
        if v is PropVerdict.WITNESSED and self.ops is not None:
            n = self.operations
            return f"possible: witnessed after {n} operation{'' if n == 1 else 's'}"
        if v is PropVerdict.VACUOUS:
            return (f"vacuous: an antecedent of '=>' held in none of {self.states} states "
                    f"(depth {self.complete_depth})")
        return v.value

    def trace_text(self, model_path: str, semantics: str) -> str | None:
        if self.ops is None:
            return None
        what = "counterexample" if self.verdict is PropVerdict.VIOLATED else "witness"
        head = (f"// lasso counterexample for liveness property {self.prop.name} "
                f"({self.prop.fair} fairness), found by gmodsctl verify ({len(self.ops)} "
                f"operations; {self.lasso_for or 'it'} waits forever)" if self.prop.live
                else f"// {what} for property {self.prop.name}, found by gmodsctl verify "
                f"({self.operations} operations; the last line "
                f"{'fails' if what == 'counterexample' else 'holds'})")
        lines = [head,
                 f'model "{model_path}"',
                 f"semantics {semantics}"]
        for i, op in enumerate(self.ops):
            if self.prop.live and i == self.loop_start:
                lines.append("// the loop: the operations below repeat forever (they return "
                             "to the state they start from, up to a renaming of values "
                             "nothing names)")
            lines.append(op_text(op))
        if self.prop.live and self.loop_start is None:
            lines.append(f"// the organization does nothing more ({self.prop.fair} fairness "
                         "allows it here): what the property waits for never happens")
        return "\n".join(lines) + "\n"


def _expect(prop: Property) -> T.Expect:
    return T.Expect("property", prop.name)


# ---- values ---------------------------------------------------------------------------------
def constants(m: Model, prop: Property) -> frozenset[str]:
    """Every string a model expression or the property names, and the table keys: the
    values whose identity matters (any other value matters only by what it equals)."""
    out: set[str] = set()
    exprs: list[E.Expr] = [p.body for p in m.pmfs]
    for r in m.roles:
        if r.goodness is not None:
            exprs.append(r.goodness)
        exprs += [g.when for g in r.gains if g.when is not None]
    if prop.body is not None:
        exprs.append(prop.body)
    for x in exprs:
        out.update(n.value for n in E.walk(x) if isinstance(n, E.Str))
    for t in m.tables:
        out.update(k for k, _ in t.entries if isinstance(k, str))
    return frozenset(out)


def numeric_constants(m: Model, prop: Property) -> frozenset[float]:
    """Every number the property names, and - when it reads assignments or capability,
    which goodness decides - every number of the goodness and PMF expressions: the points
    where a comparison with a numeric key can change what the search observes."""
    exprs: list[E.Expr] = []
    if mentions_organization(prop):
        exprs += [p.body for p in m.pmfs]
        exprs += [r.goodness for r in m.roles if r.goodness is not None]
    if prop.body is not None:
        exprs.append(prop.body)
    return frozenset(n.value for x in exprs for n in E.walk(x) if isinstance(n, E.Num)
                     and math.isfinite(n.value))


def state_values(e: Engine) -> list[str]:
    """The values in the state, in a deterministic order."""
    seen: dict[str, None] = {}
    for i in e.instances.values():
        for d in (i.values, i.trig, i.mod, i.init):
            for k in sorted(d):
                seen.setdefault(d[k], None)
    return list(seen)


class Values:
    def __init__(self, m: Model, consts: frozenset[str]) -> None:
        self.m = m
        self.consts = sorted(consts)

    def choices(self, observed: bool, domain: tuple[str, ...] | None, present: list[str]
                ) -> list[str]:
        """The values to try: one, for a key nothing observes."""
        if not observed:
            return list(domain[:1]) if domain else ["v1"]
        if domain is not None:
            return list(domain)
        out = list(dict.fromkeys([*self.consts, *present]))
        n = 1
        while f"v{n}" in out:
            n += 1
        out.append(f"v{n}")
        return out

    def assignments(self, keys: tuple[str, ...], domains: dict[str, tuple[str, ...] | None],
                    present: list[str], observed: set[str]
                    ) -> Iterator[tuple[tuple[str, str], ...]]:
        """Every choice of values for the keys, up to renaming of new values."""
        if not keys:
            yield ()
            return
        k, rest = keys[0], keys[1:]
        for v in self.choices(k in observed, domains.get(k), present):
            more = present if v in present else [*present, v]
            for tail in self.assignments(rest, domains, more, observed):
                yield ((k, v), *tail)


def representatives(e: Engine) -> list[str]:
    """The first agent (by name) of each kind: equal scores, values and assignments."""
    seen: set[tuple[object, ...]] = set()
    out = []
    for name in sorted(e.org.agents):
        a = e.org.agents[name]
        kind = (tuple(sorted(a.possesses.items())), tuple(sorted(a.has.items())),
                tuple(sorted((x.role, x.goal) for x in e.assignments_of(name))))
        if kind not in seen:
            seen.add(kind)
            out.append(name)
    return out


def observed_keys(m: Model, prop: Property) -> frozenset[tuple[str, str]]:
    """The (spec goal, key) pairs whose values can change what the search observes: the
    keys the property reads (VAR.KEY, on VAR's spec goal), the keys a negative trigger
    matches on (the one rule where a value decides which instances exist) and - when the
    property asks about assignments or capability - the keys a goodness or PMF reads
    (goal.KEY); then every ancestor's same key, since a parent's value reaches its
    children (Eqs. 5.6, 5.7). The rules treat each key on its own and an event's values
    are chosen afresh, so no other value can matter: one value stands for all of them,
    and their modifications are left out (docs/properties.md)."""
    out: set[tuple[str, str]] = {(t.target, k) for t in m.triggers if not t.positive
                                 for k in t.keys}
    body = prop.body
    if body is not None:
        out |= _read_keys(m, body, {})
        if mentions_organization(prop):
            exprs: list[E.Expr] = [p.body for p in m.pmfs]
            for r in m.roles:
                if r.goodness is not None:
                    exprs.append(r.goodness)
                exprs += [g.when for g in r.gains if g.when is not None]
            read = {n.path[-1] for x in exprs for n in E.walk(x)
                    if isinstance(n, E.Ref) and "goal" in n.path[:-1]}
            out |= {(g.name, k) for g in m.goals for k in g.keys if k in read}
    for spec, k in list(out):
        if spec in m.goal_index:
            out |= {(a, k) for a in m.ancestors(spec) if k in m.goal(a).keys}
    return frozenset(out)


def _read_keys(m: Model, x: E.Expr, env: dict[str, str]) -> set[tuple[str, str]]:
    """(spec, key) for every VAR.KEY, VAR bound by the quantifiers around it."""
    out: set[tuple[str, str]] = set()
    stack: list[tuple[E.Expr, dict[str, str]]] = [(x, env)]
    while stack:
        node, scope = stack.pop()
        if isinstance(node, E.Quant):
            scope = {**scope, **{v: node.domain for v in node.vars}}
        if isinstance(node, E.Ref) and len(node.path) == 2:
            d = scope.get(node.path[0], "goals")
            specs = [d] if d in m.goal_index else [
                g.name for g in m.goals if d == "goals" or m.is_leaf(g.name)]
            out |= {(sp, node.path[1]) for sp in specs}
        stack.extend((c, scope) for c in E.children(node))
    return out


# ---- the state space ------------------------------------------------------------------------
def clone(e: Engine) -> Engine:
    """An independent copy: goal state (``fork``) and the organization."""
    n: Engine = e.fork()
    org = Org()
    for name, a in e.org.agents.items():
        org.agents[name] = AgentState(a.name, a.type, dict(a.possesses), dict(a.has))
    for asg in e.org.assignments:
        org.add(asg)
    n.org = org
    return n


def signature(e: Engine, consts: frozenset[str]) -> tuple[object, ...]:
    """The state up to a renaming of the values no expression names."""
    names: dict[str, str] = {}

    def c(v: str) -> str:
        if v in consts:
            return v
        got = names.get(v)
        if got is None:                 # named in order of first appearance
            got = names[v] = f"#{len(names)}"
        return got

    def part(d: dict[str, str]) -> tuple[tuple[str, str], ...]:
        if len(d) < 2:                  # most parts: nothing to sort (the hot path)
            return tuple((k, c(v)) for k, v in d.items())
        return tuple((k, c(d[k])) for k in sorted(d))

    insts = tuple((i.id, i.spec, i.parent.id if i.parent else "", i.state.value, part(i.values),
                   part(i.trig), part(i.mod), part(i.init)) for i in e.instances.values())
    return (insts, _org_part(e), tuple(sorted(e.counters.items())))


def canonical_signature(e: Engine, consts: frozenset[str],
                        memo: dict[int, tuple[object, tuple[str, ...]]] | None = None
                        ) -> tuple[object, ...]:
    """The state up to a renaming of the values no expression names *and* a permutation of
    instance numbers within a spec (symmetry reduction, docs/verifier.md). Siblings are
    ordered by their value-blind shape (spec, state, the named values, their subtrees'
    shapes; creation order among equal shapes), instances are numbered per spec in that
    order and values renamed in it. The result lists every instance's whole data under
    those numbers, so two states with the same canonical signature are isomorphic: one
    maps onto the other by renumbering instances and renaming values. Neither changes what
    happens next (an operation names instances only to pick them, and counters, which give
    the next numbers, are kept) nor what a property says (it quantifies over instances
    and never names one): visiting one state of each class visits every behaviour.
    Any sibling order would be sound; this one makes isomorphic states meet.
    ``memo``: a search's cache of the shapes of trigger and initial values, which forks
    share and never change (keyed by the dict's identity; the entry keeps it alive)."""
    root = e.root
    if root is None:
        return signature(e, consts)

    def blind(d: dict[str, str]) -> tuple[str, ...]:
        if len(d) < 2:
            return tuple(v if v in consts else "" for v in d.values())
        return tuple(d[k] if d[k] in consts else "" for k in sorted(d))

    if memo is None:
        memo = {}

    def shared(d: dict[str, str]) -> tuple[str, ...]:
        got = memo.get(id(d))
        if got is None or got[0] is not d:
            got = memo[id(d)] = (d, blind(d))
        return got[1]

    shape: dict[int, tuple[object, ...]] = {}
    for i in reversed(e.instances.values()):       # children before their parents
        kids = tuple(sorted([shape[id(c)] for c in i.children])) if i.children else ()
        shape[id(i)] = (i.spec, i.state._value_, blind(i.values),
                        shared(i.trig) if i.trig else (), blind(i.mod) if i.mod else (),
                        shared(i.init), kids)
    names: dict[str, str] = {}
    get = names.get

    def part(d: dict[str, str]) -> tuple[tuple[str, str], ...]:
        out = []
        for k in (d if len(d) < 2 else sorted(d)):
            v = d[k]
            if v not in consts:
                got = get(v)
                if got is None:
                    got = names[v] = f"#{len(names)}"
                v = got
            out.append((k, v))
        return tuple(out)

    number: dict[str, int] = {}
    canon: dict[int, str] = {}
    rows: list[tuple[object, ...]] = []
    stack = [root]
    while stack:
        i = stack.pop()
        n = number[i.spec] = number.get(i.spec, 0) + 1
        cid = canon[id(i)] = f"{i.spec}#{n}"
        rows.append((cid, canon[id(i.parent)] if i.parent is not None else "",
                     i.state._value_, part(i.values) if i.values else (),
                     part(i.trig) if i.trig else (), part(i.mod) if i.mod else (),
                     part(i.init) if i.init else ()))
        if i.children:
            kids_ = i.children
            if len(kids_) > 1:
                kids_ = sorted(kids_, key=lambda x: shape[id(x)])   # stable: ties by age
            stack.extend(reversed(kids_))
    org = (tuple(sorted(e.org.agents)),
           tuple(sorted((a.agent, a.role, canon.get(id(e.instances[a.goal]), a.goal)
                         if a.goal in e.instances else a.goal)
                        for a in e.org.assignments)))
    return (tuple(rows), org, tuple(sorted(e.counters.items())))


def _org_part(e: Engine) -> tuple[object, ...]:
    return (tuple(sorted(e.org.agents)),
            tuple(sorted((a.agent, a.role, a.goal) for a in e.org.assignments)))


SETTLES = (T.Achieve, T.Fail)
"""Operations that change goal states only: no value, no instance, no counter."""


def settled_signature(before: tuple[object, ...], e: Engine, res: StepResult
                      ) -> tuple[object, ...]:
    """:func:`signature` after an achieve or fail, from the signature before it: only the
    states in ``res.states`` changed (values, instances and counters did not, so the
    renaming of values is the same). Equal to ``signature(e, ...)`` (a test walks the
    menu and compares); the search's hot path, since most of its steps settle leaves."""
    insts, _org, counters = before
    row = list(insts)                           # type: ignore[call-overload]
    instances = e.instances
    for iid, st in res.states.items():
        i = instances[iid]
        old = row[i.seq]
        row[i.seq] = (*old[:3], st.value, *old[4:])
    return (tuple(row), _org_part(e), counters)


Explored = tuple["PropResult | None", int, int, bool, bool, Vacuity]
"""What a breadth-first exploration gives the verdict: a counterexample or witness found,
states, complete depth, exhausted, stopped, and which antecedents held."""

class Explorer(Protocol):
    """A breadth-first exploration with :meth:`PropertySearch._explore`'s answers."""

    def explore(self, search: PropertySearch, t0: float, deadline: float) -> Explored: ...


PROVED_SEARCH_BUDGET_S = 1.0
"""Seconds the bounded search gets after a window proof (it only cross-checks it)."""


class PropertySearch:
    def __init__(self, m: Model, sem: Semantics, prop: Property, depth: int = 6,
                 max_states: int = 200_000, budget_s: float = 30.0, windows: bool = True,
                 templates: bool = True) -> None:
        self.windows = windows
        """Try the unbounded window proof when the search finds nothing."""
        self.explorer: Explorer | None = None
        """Another breadth-first exploration with :meth:`_explore`'s answers (an object
        with ``explore(search, t0, deadline)``: verifier/distributed.py's, on a dask
        cluster); None: :meth:`_explore`, in this process."""
        self.symmetry = True
        """Visit one state per class of states equal up to instance numbering
        (:func:`canonical_signature`)."""
        self.templates = templates
        """The window proof may search its template lemmas (off: the model's own lemmas
        only - how a certificate is re-checked)."""
        from gmodsctl.runtime.static import read_model

        m = read_model(m, sem)                  # D10 under gmods-2.1.02: as the engine
        self.m = m
        self.sem = sem
        self.prop = prop
        self.depth = depth
        self.max_states = max_states
        self.budget_s = budget_s
        self.consts = constants(m, prop)
        self.org_ops = mentions_organization(prop)
        self.observed = observed_keys(m, prop)
        self.values = Values(m, self.consts)
        self.numbers = numeric_constants(m, prop)
        self.fixed: set[str] = set(self.consts) | {
            v for g in m.goals for p in g.params for v in (p.domain or ())}
        """Values the state signature never renames: the constants, every domain value (a
        copy into another key's domain is checked, so they matter by more than what they
        equal) and every value the search gives a typed key."""
        self.sampled = sorted({k for sp, k in self.observed
                               if (sp, k) in m.typed_params and m.typed_params[(sp, k)].numeric})
        """Observed numeric keys: explored at representative values only, so a closed
        state space is not a proof over every number (docs/properties.md)."""

    def _typed(self, specs: list[str], k: str, seen: bool) -> tuple[str, ...] | None:
        """Representative values of a typed key (issue 26): both truth values; for a
        number, its range's bounds and midpoint (0 and 1 unbounded) and every numeric
        constant of the model and property within it; each valid for every target."""
        params = [p for sp in specs if sp in self.m.goal_index
                  for p in [self.m.goal(sp).param(k)] if p is not None]
        typed = [p for p in params if p.type != "string"]
        if not typed and any(p.domain is None for p in params):
            # an untyped key whose value Function 5.11 or Eq. 5.7 may copy into a typed
            # key of the same name: values that key accepts (and its observers' say)
            below = {d for sp in specs if sp in self.m.goal_index
                     for d in self.m.descendants(sp)}
            typed = [p for (sp, key), p in self.m.typed_params.items()
                     if key == k and sp in below]
            seen = seen or any((sp, k) in self.observed for (sp, key) in
                               self.m.typed_params if key == k and sp in below)
            if typed and len({p.type == "bool" for p in typed}) > 1:
                return None
        if not typed and params and all(p.type == "string" and p.domain is None
                                        for p in params):
            # an untyped key copied into a key with a finite domain elsewhere: values
            # that domain accepts (every domain's, when they share some)
            below = {d for sp in specs if sp in self.m.goal_index
                     for d in self.m.descendants(sp)}
            doms = [(sp, p.domain) for sp in sorted(below)
                    for p in [self.m.goal(sp).param(k)] if p is not None and p.domain]
            if doms:
                common = [v for v in doms[0][1] if all(v in d for _, d in doms[1:])]
                values = tuple(dict.fromkeys(common or [v for _, d in doms for v in d]))
                seen = seen or any((sp, k) in self.observed for sp, _ in doms)
                # and one value outside every domain: the key itself accepts it, and the
                # copy that refuses it is behaviour too
                outside = next(f"v{n}" for n in range(1, len(values) + 2)
                               if f"v{n}" not in values)
                if seen:
                    return tuple(dict.fromkeys([*values, *self.consts, outside]))
                return values[:1] + (outside,)
        if not typed:
            return None
        if typed[0].type == "bool":
            reps = ["true", "false"]
        else:
            xs: set[float] = set(self.numbers)
            for p in typed:
                if p.range is not None:
                    lo, hi = p.range
                    xs |= {lo, hi, (lo + hi) / 2, float(int((lo + hi) // 2))}
                else:
                    xs |= {0.0, 1.0}
            reps = [fmt_bound(x) for x in sorted(xs)]
        ok = tuple(v for v in dict.fromkeys(reps)
                   if all(problem(p, v) is None for p in params))
        self.fixed.update(ok)   # a number matters by more than what it equals: no renaming
        return ok if seen else ok[:1]

    def _domains(self, specs: list[str], keys: tuple[str, ...]
                 ) -> dict[str, tuple[str, ...] | None]:
        """Per key, the values every spec goal with a domain for it accepts (a value
        outside any of them is refused); for a key nothing observes, one of them.
        Memoised: it reads only the model and the property (a 10k-goal menu asks it
        for every instance and event)."""
        memo = self.__dict__.setdefault("_domain_memo", {})
        key = (tuple(specs), keys)
        got = memo.get(key)
        if got is None:
            got = memo[key] = self._domains_of(specs, keys)
        return dict(got)

    def _domains_of(self, specs: list[str], keys: tuple[str, ...]
                    ) -> dict[str, tuple[str, ...] | None]:
        out: dict[str, tuple[str, ...] | None] = {}
        for k in keys:
            typed = self._typed(specs, k, any((sp, k) in self.observed for sp in specs))
            if typed is not None:
                out[k] = typed
                continue
            doms = [p.domain for s in specs if s in self.m.goal_index
                    for p in [self.m.goal(s).param(k)] if p is not None and p.domain]
            if doms:
                both = tuple(v for v in doms[0] if all(v in d for d in doms[1:])) or doms[0]
                seen = any((sp, k) in self.observed for sp in specs)
                out[k] = both if seen else both[:1]
        return out

    def _seen(self, specs: list[str], keys: tuple[str, ...]) -> set[str]:
        """Keys whose value the property reads, here or (an untyped key) through a typed
        key of the same name it may be copied into (memoised like :meth:`_domains`)."""
        memo = self.__dict__.setdefault("_seen_memo", {})
        key = (tuple(specs), keys)
        if key not in memo:
            memo[key] = self._seen_of(specs, keys)
        return set(memo[key])

    def _seen_of(self, specs: list[str], keys: tuple[str, ...]) -> set[str]:
        out = {k for k in keys if any((sp, k) in self.observed for sp in specs)}
        for k in keys:
            own = [p for sp in specs if sp in self.m.goal_index
                   for p in [self.m.goal(sp).param(k)] if p is not None]
            if own and all(p.type == "string" and p.domain is None for p in own) and any(
                    (sp, k) in self.observed for (sp, key) in self.m.typed_params if key == k):
                out.add(k)
        return out

    def prime(self) -> None:
        """Ask every domain the menu can ask, before the search: :meth:`_typed` adds the
        numbers it gives to the values the signature never renames, so all of them are
        known before the first signature (a value renamed in one state and kept in the
        next would let states that differ in a number meet), and the same in every
        process of a distributed search."""
        m = self.m
        root = m.root
        if root is None or not m.typed_params:
            return          # only typed keys' representatives join the values kept
        self._domains([root.name], root.keys)
        for g in m.goals:
            for ev in m.events_from(g.name):
                keys = m.event_keys(ev, g.name)
                targets = [t.target for t in m.event_triggers(ev, g.name)]
                self._domains(targets, keys)
        for sp, k in sorted(self.observed):
            if sp in m.goal_index:
                self._domains([sp], (k,))

    def menu(self, e: Engine) -> Iterator[T.Op]:
        """Every operation of the environment in this state: events, achieve, fail,
        modify, and (when the property reads assignments or capability) assign,
        unassign and agent loss. Supervisor create/remove are not in the menu. Agents
        that are alike (same scores, values and assignments) are interchangeable, since
        a property never names an agent: one of each kind is tried."""
        m = self.m
        present = state_values(e) if self.observed else []
        if e.root is None:
            root = m.root
            assert root is not None
            for kv in self.values.assignments(root.keys, self._domains([root.name], root.keys),
                                              present, self._seen([root.name], root.keys)):
                yield T.Start(kv)
            return
        live = [i for i in e.instances.values() if i.live]
        for inst in live:
            if inst.state.value != "active":
                continue
            for ev in m.events_from(inst.spec):
                keys = m.event_keys(ev, inst.spec)
                targets = [t.target for t in m.event_triggers(ev, inst.spec)]
                for kv in self.values.assignments(keys, self._domains(targets, keys), present,
                                                  self._seen(targets, keys)):
                    yield T.Event(ev, kv, inst.id)
        for inst in live:
            if inst.state.value == "active" and not inst.children:
                yield T.Achieve(inst.id)
                yield T.Fail(inst.id)
        for inst in live:
            for k in sorted(inst.values):
                if (inst.spec, k) not in self.observed:
                    continue
                dom = self._domains([inst.spec], (k,))
                for v in self.values.choices(True, dom.get(k), present):
                    if v != inst.values[k]:
                        yield T.Modify(inst.id, ((k, v),))
        if self.org_ops:
            kinds = representatives(e)
            leaves = [i for i in live if i.state.value == "active" and not i.children]
            for agent in kinds:
                for inst in leaves:
                    if not any(a.agent == agent for a in e.assigned_to(inst.id)):
                        yield T.Assign(agent, inst.id)
            for a in e.org.assignments:
                yield T.Unassign(a.agent, a.goal)
            for agent in kinds:
                yield T.RemoveAgent(agent)

    def initial(self) -> Engine:
        return Engine(self.m, self.sem, reorganize=None, seed=0)

    def successors(self, e: Engine) -> Iterator[tuple[T.Op, Engine]]:
        """Each menu operation the engine carries out, with the state after it."""
        for op in self.menu(e):
            e2 = clone(e)
            try:
                apply(e2, op)
            except Refused:
                continue
            yield op, e2

    def signature(self, e: Engine) -> tuple[object, ...]:
        """The state up to renaming of the values nothing names (what the search visits
        once)."""
        return signature(e, frozenset(self.fixed))

    @staticmethod
    def clone(e: Engine) -> Engine:
        return clone(e)

    def run(self) -> PropResult:
        if self.prop.kind == "robust":
            return robust(self.m, self.prop)
        if self.prop.live:
            return self._liveness()
        from verifier.declared import proof

        self._declared = proof(self.m, self.prop, self.sem)
        if self._declared is not None:      # proved already: the search cross-checks it
            self.budget_s = min(self.budget_s, PROVED_SEARCH_BUDGET_S)
        self._sp: Any = None
        if self.windows and self._declared is None and not self.org_ops and \
                self.prop.kind in ("always", "never"):
            self._sp = self._attempt_windows() if self.sem.standard_states else (
                f"the window relations are the corrected reading's goal-state rules; "
                f"{self.sem.name} changes them (docs/compatibility.md)")
            if not isinstance(self._sp, str) and self._sp.proved:
                # the proof stands on its own; the search is the engine's cross-check
                self.budget_s = min(self.budget_s, PROVED_SEARCH_BUDGET_S)
        self._cti_probe = None
        self._cti_seen = False
        self._cti_path: tuple[object, ...] | None = None
        if self._sp is not None and not isinstance(self._sp, str) and \
                self._sp.cti is not None and self._sp.cti.pre:
            self._cti_probe = _probe(self._sp)
        r = self._search()
        sp = self._sp
        if sp is None or isinstance(sp, str) or not sp.proved:
            return r
        if r.verdict is PropVerdict.VIOLATED:
            r.notes.append("internal error: the window proof said proved, but the search "
                           "found this counterexample; please report this verifier bug")
            return r
        if r.verdict in (PropVerdict.VACUOUS, PropVerdict.UNKNOWN):
            # the proof covers what the short search did not reach (a vacuous antecedent
            # within the bound, or not even depth 1 of a large model): it is kept, noted
            return self._window_proof(PropVerdict.BOUNDED, r.complete_depth, r.states,
                                      r.seconds, r.notes)
        return r

    def _attempt_windows(self) -> Any:
        """The window proof (a StateProof), or why it was not attempted; a proof is kept
        only when the engine that runs conforms to the relations it used."""
        from verifier.conformance import check
        from verifier.stateproof import Unsupported, prove

        prop = self.prop
        lemmas = [p for p in self.m.properties if p.lemma and p.name != prop.name and
                  (not prop.assuming or p.name in prop.assuming)]
        try:
            sp = prove(self.m, prop, lemmas, use_templates=self.templates)
        except Unsupported as unsupported:
            return str(unsupported)
        if sp.proved:
            n, bad = check(self.m, sp.used, self)     # this property's own menu
            sp.conformance = n
            if bad is not None:
                sp.proved = False
                sp.note = (f"the engine does not move windows as the proof assumes ({bad}); "
                           "the proof is not used - please report this bug")
        return sp

    def _found(self, d: int, states: int, here: tuple[object, ...], t0: float
               ) -> PropResult:
        """The counterexample or witness the search met at depth ``d``, as a trace. The
        search lets agents go without reorganization: so does the replay."""
        prop = self.prop
        verdict = PropVerdict.WITNESSED if prop.kind == "possible" else PropVerdict.VIOLATED
        pre: list[T.Op] = [T.Reorganize(None)] if self.org_ops else []
        return PropResult(prop, verdict, self.depth, d - 1, states, time.perf_counter() - t0,
                          [*pre, *unwind(here), _expect(prop)])

    def _explore(self, t0: float, deadline: float) -> Explored:
        """Breadth first in this process (the loop the distributed search mirrors)."""
        prop = self.prop
        vac = Vacuity.of(prop.body) if prop.body is not None else Vacuity()
        start = self.initial()
        self.prime()
        fixed = frozenset(self.fixed)
        symmetric = self.symmetry
        memo: dict[int, tuple[object, tuple[str, ...]]] = {}

        def canon(e: Engine, fixed: frozenset[str]) -> tuple[object, ...]:
            return canonical_signature(e, fixed, memo)
        sig0 = canon(start, fixed) if symmetric else signature(start, fixed)
        seen = {sig0}
        # a frontier entry: (engine, path as a linked list of operations, signature)
        frontier: list[tuple[Engine, tuple[object, ...] | None, tuple[object, ...]]] = [
            (start, None, sig0)]
        states = 0
        complete = 0
        exhausted = False
        stopped = False
        for d in range(1, self.depth + 1):
            nxt: list[tuple[Engine, tuple[object, ...] | None, tuple[object, ...]]] = []
            for e, path, sig1 in frontier:
                for op in self.menu(e):
                    if states >= self.max_states or time.perf_counter() > deadline:
                        stopped = True
                        break
                    e2 = clone(e)
                    try:
                        res = apply(e2, op)
                    except Refused:
                        continue
                    sig = canon(e2, fixed) if symmetric else \
                        settled_signature(sig1, e2, res) \
                        if isinstance(op, SETTLES) and res is not None \
                        else signature(e2, fixed)
                    if sig in seen:
                        continue
                    seen.add(sig)
                    states += 1
                    here = (op, path)
                    holds = state_holds(prop, e2, vac)
                    if holds if prop.kind == "possible" else not holds:
                        return (self._found(d, states, here, t0), states, complete,
                                exhausted, stopped, vac)
                    nxt.append((e2, here, sig))
                    if self._cti_probe is not None and not self._cti_seen:
                        self._cti_seen = self._cti_probe(e2)
                        if self._cti_seen:
                            self._cti_path = here
                if stopped:
                    break
            if stopped:
                break
            complete = d
            frontier = nxt
            if not frontier:
                exhausted = True
                break
        return None, states, complete, exhausted, stopped, vac

    def _search(self) -> PropResult:
        t0 = time.perf_counter()
        deadline = t0 + self.budget_s
        prop = self.prop
        if self.explorer is not None:
            found, states, complete, exhausted, stopped, vac = self.explorer.explore(
                self, t0, deadline)
        else:
            found, states, complete, exhausted, stopped, vac = self._explore(t0, deadline)
        if found is not None:
            return found
        secs = time.perf_counter() - t0
        notes = [] if not stopped else [
            f"stopped at {states} states (--max-states {self.max_states}, budget "
            f"{self.budget_s:g} s) inside depth {complete + 1}"]
        if exhausted and self.sem.partial_event_keys:
            exhausted = False
            notes.append("events with only some of their keys (D11, this reading) were "
                         "not explored: not a proof")
        if exhausted and self.sampled:
            exhausted = False
            notes.append(f"numeric keys {', '.join(self.sampled)} were explored at "
                         "representative values (bounds, midpoint, the model's constants): "
                         "not a proof over every number")
        if prop.kind == "possible":
            v = PropVerdict.IMPOSSIBLE if exhausted else PropVerdict.NOT_FOUND
        elif complete == 0 and not exhausted:
            v = PropVerdict.UNKNOWN
        elif vac.vacuous:
            v = PropVerdict.VACUOUS
            notes += [f"never held: {expr_text(n.left)}" for n in vac.idle()]
        else:
            v = PropVerdict.PROVED if exhausted else PropVerdict.BOUNDED
        if v in (PropVerdict.BOUNDED, PropVerdict.VACUOUS, PropVerdict.NOT_FOUND,
                 PropVerdict.UNKNOWN):
            why = self._declared
            if why is not None:        # the search to this depth agrees (it found nothing)
                v = PropVerdict.IMPOSSIBLE if prop.kind == "possible" else PropVerdict.PROVED
                notes = [f"the bounded search agrees: no violation to depth {complete}"]
                return PropResult(prop, v, self.depth, complete, states, secs, notes=notes,
                                  proof=why)
        if v is PropVerdict.BOUNDED and self.windows and \
                not self.org_ops:
            return self._window_proof(v, complete, states, secs, notes)
        return PropResult(prop, v, self.depth, complete, states, secs, notes=notes)

    def _liveness(self) -> PropResult:
        """Lasso search over the explored state graph; the ranking argument beside it
        (verifier/liveness.py)."""
        from verifier.liveness import explore, find_lasso, ranking, replay

        t0 = time.perf_counter()
        prop = self.prop
        nodes, closed, stopped = explore(self)
        complete = max((n.depth for n in nodes if n.expanded), default=-1) + 1
        if stopped:
            complete = max(0, complete - 1)
        lasso = find_lasso(nodes, prop.fair)
        secs = time.perf_counter() - t0
        notes = [f"fairness: {prop.fair}"]
        if stopped:
            notes.append(f"stopped at {len(nodes)} states (--max-states {self.max_states}, "
                         f"budget {self.budget_s:g} s)")
        if lasso is not None:
            problem = replay(self, lasso)
            if problem is not None:
                notes.append(f"internal error: the interpreter did not reproduce the lasso "
                             f"({problem}); please report this verifier bug")
                return PropResult(prop, PropVerdict.UNKNOWN, self.depth, complete,
                                  len(nodes), secs, notes=notes)
            names = split_vars(prop)
            who = ", ".join(f"{v} = {i}" for v, i in zip(names, lasso.binding, strict=False))
            return PropResult(prop, PropVerdict.VIOLATED, self.depth, complete, len(nodes),
                              secs, ops=lasso.ops, notes=notes, loop_start=lasso.loop_start,
                              lasso_for=who, replay=(
                                  "replayed: fairness lets the organization stop in the last "
                                  "state, and what it waits for never held"
                                  if lasso.loop_start is None else
                                  "replayed: the loop returns to its first state (up to a "
                                  "renaming of values nothing names) and is fair"))
        if closed and self.sem.partial_event_keys:
            closed = False
            notes.append("events with only some of their keys (D11, this reading) were "
                         "not explored: not a proof")
        if closed:
            return PropResult(prop, PropVerdict.PROVED, self.depth, complete, len(nodes),
                              secs, notes=notes, proof=f"the state graph closed ({len(nodes)} "
                              "states, up to renaming of values) with no fair lasso")
        why = ranking(self.m, prop) if self.sem.standard_states else None
        if why is not None:
            return PropResult(prop, PropVerdict.PROVED, self.depth, complete, len(nodes),
                              secs, notes=[*notes, f"the bounded lasso search agrees to "
                                           f"depth {complete}"], proof=why)
        if complete == 0:
            return PropResult(prop, PropVerdict.UNKNOWN, self.depth, 0, len(nodes), secs,
                              notes=notes)
        return PropResult(prop, PropVerdict.BOUNDED, self.depth, complete, len(nodes), secs,
                          notes=[*notes, "no fair lasso in the explored graph"])

    def _beyond(self, path: tuple[object, ...]) -> list[T.Op] | None:
        """From the state the search reached by ``path``, the first menu operation after
        which the property fails, as a whole trace (None: none does)."""
        e = self.initial()
        ops = unwind(path)
        for op in ops:
            apply(e, op)
        for op, e2 in self.successors(e):
            if not state_holds(self.prop, e2):
                pre: list[T.Op] = [T.Reorganize(None)] if self.org_ops else []
                return [*pre, *ops, op, _expect(self.prop)]
        return None

    def _window_proof(self, v: PropVerdict, complete: int, states: int, secs: float,
                      notes: list[str]) -> PropResult:
        """The unbounded proof over state windows (verifier/stateproof.py), beside the
        bounded search that found nothing: PROVED with its certificate, or the bounded
        verdict with the counterexample to induction."""
        prop = self.prop
        sp = self._sp
        if isinstance(sp, str):
            notes = [*notes, f"no unbounded proof attempted: {sp}"]
            return PropResult(prop, v, self.depth, complete, states, secs, notes=notes)
        assert sp is not None
        secs += sp.seconds
        if sp.proved:
            n = len(sp.certificate)
            abstract = f"{sp.windows} abstract windows, " if sp.windows else ""
            lemmas = f"certificate: {n} lemma{'s' if n != 1 else ''}" if n else \
                "inductive by itself"
            why = (f"inductive over state windows, for any number of instances and any "
                   f"trace length ({abstract}{sp.obligations} solver queries; {lemmas})")
            extra = [f"the bounded search agrees: no violation to depth {complete}",
                     f"the engine conforms to the window relations on {sp.conformance} "
                     "checked transitions (seeded walks of the menu)"]
            if sp.note:
                extra.append(sp.note)
            return PropResult(prop, PropVerdict.PROVED, self.depth, complete, states, secs,
                              notes=extra + [n_ for n_ in notes if n_.startswith("never")],
                              proof=why, certificate=[c.text for c in sp.certificate])
        cti = None
        if sp.cti is not None:
            cti = {"anchor": sp.cti.anchor, "operation": sp.cti.operation,
                   "before": sp.cti.pre, "after": sp.cti.post, "reached": sp.cti.reached,
                   "search_reached": self._cti_seen,
                   "trace": [op_text(o) for o in unwind(self._cti_path)]
                   if self._cti_path is not None else None}
            notes = [*notes, cti_text(cti)]
            beyond = self._beyond(self._cti_path) if self._cti_path is not None else None
            if beyond is not None:
                # the CTI's state before is reachable and one operation from it breaks
                # the property: a real counterexample, one operation past the bound
                return PropResult(prop, PropVerdict.VIOLATED, self.depth, complete,
                                  states, secs, beyond, notes=[
                                      *notes, f"found from the counterexample to induction: "
                                      f"one operation beyond the bound ({len(beyond) - 1} "
                                      "operations)"], cti=cti)
        elif sp.note:
            notes = [*notes, f"no unbounded proof: {sp.note}"]
        else:
            notes = [*notes, "no unbounded proof: a solver answer was unknown (a timeout)"]
        return PropResult(prop, v, self.depth, complete, states, secs, notes=notes, cti=cti)


def split_vars(prop: Property) -> tuple[str, ...]:
    body = prop.body
    return body.vars if prop.kind == "leadsto" and isinstance(body, E.Quant) else ()


def cti_text(cti: Mapping[str, Any]) -> str:
    """A counterexample to induction as one note: the window before and after."""
    def states(d: Mapping[str, str]) -> str:
        return ", ".join(f"{s} {v}" for s, v in d.items()) or "(nothing yet)"
    where = ("an abstract window the search reached" if cti["reached"] else
             "a window that satisfies the property and every surviving lemma, which the "
             "abstract search did not reach")
    seen = ("; the bounded search reached a state with an instance whose window is the one "
            "before" if cti.get("search_reached") else
            "; the bounded search reached no state with that window")
    if cti.get("trace"):
        seen += f", by the trace: {'; '.join(cti['trace'])}"
    return (f"counterexample to induction at an instance of {cti['anchor']} ({where}): "
            f"before [{states(cti['before'])}], {cti['operation']}, after "
            f"[{states(cti['after'])}] - the property fails after{seen}")


def probe_args(sp: Any) -> tuple[str, Any, dict[str, str]] | None:
    """What :func:`probe_of` needs, picklable (a distributed search sends it)."""
    cti = sp.cti
    w = next((x for x in sp.used if x.anchor == cti.anchor), None)
    if w is None:
        return None
    return cti.anchor, w, {s: v for s, v in cti.pre.items() if s in w.slots}


def probe_of(anchor: str, w: Any, want: dict[str, str]) -> Any:
    """Does an engine state hold an instance of ``anchor`` whose window is ``want``?"""
    from verifier import window as W

    def seen(e: Engine) -> bool:
        for inst in e.by_spec.get(anchor, ()):
            insts = W.instances(w, inst)
            if insts is not None and {s: i.state.value for s, i in insts.items()} == want:
                return True
        return False
    return seen


def _probe(sp: Any) -> Any:
    """Does an engine state hold an instance whose window is the CTI's state before?"""
    args = probe_args(sp)
    return probe_of(*args) if args is not None else None


def unwind(path: tuple[object, ...] | None) -> list[T.Op]:
    out: list[T.Op] = []
    while path is not None:
        op, path = path  # type: ignore[assignment]
        out.append(op)  # type: ignore[arg-type]
    return out[::-1]


# ---- robust ---------------------------------------------------------------------------------
def robust(m: Model, prop: Property) -> PropResult:
    """Exact: a leaf is lost when every agent that could achieve it is lost."""
    from gmodsctl.czm.goodness import zero_case

    t0 = time.perf_counter()
    agents = [(a.name, m.agent_possesses(a), m.agent_has(a)) for a in m.agents]
    able: dict[str, list[str]] = {}
    for g in m.goals:
        if m.is_leaf(g.name):
            able[g.name] = [name for name, pos, has in agents
                            if any(zero_case(m, r, g.name, pos, has) is None
                                   for r in m.roles_achieving(g.name))]
    if prop.lose_capability is not None:
        c = prop.lose_capability
        lost = [g for g, who in able.items()
                if not any(zero_case(m, r, g, {k: v for k, v in pos.items() if k != c}, has)
                           is None for name, pos, has in agents
                           for r in m.roles_achieving(g))]
        secs = time.perf_counter() - t0
        if lost:
            ops: list[T.Op] = [T.SetValue(name, "possesses", c, 0.0)
                               for name, pos, _ in agents if pos.get(c, 0.0) > 0]
            return PropResult(prop, PropVerdict.VIOLATED, 0, 0, len(agents), secs,
                              ops=[*ops, _expect(prop)], breaking=[], lost_goals=lost,
                              notes=[f"without capability {c}"])
        return PropResult(prop, PropVerdict.PROVED, 0, 0, len(agents), secs)
    n = prop.lose_agents or 0
    worst = min(able.items(), key=lambda kv: (len(kv[1]), kv[0]), default=None)
    secs = time.perf_counter() - t0
    if worst is not None and len(worst[1]) <= n:
        breaking = worst[1]
        lost = sorted(g for g, who in able.items() if set(who) <= set(breaking))
        return PropResult(prop, PropVerdict.VIOLATED, 0, 0, len(agents), secs,
                          ops=[*(T.RemoveAgent(a) for a in breaking), _expect(prop)],
                          breaking=breaking, lost_goals=lost)
    return PropResult(prop, PropVerdict.PROVED, 0, 0, len(agents), secs)


def confirm(m: Model, sem: Semantics, r: PropResult) -> None:
    """Replay a counterexample or witness on the interpreter, as ``gmodsctl run`` would:
    every operation must be accepted and the final ``expect property`` must fail (a
    counterexample) or hold (a witness). A trace that does not replay is a verifier bug:
    the verdict becomes unknown and says so - never a silent success."""
    from gmodsctl.trace.run import run_trace

    if r.ops is None or r.prop.live:      # a lasso is replayed where it is found
        return
    trace = T.Trace("<property trace>", tuple(r.ops))
    report = run_trace(trace, m, sem, keep_going=True, check_constraints=False)
    fails = [s for s in report.steps if not s.ok]
    last = report.steps[-1] if report.steps else None
    want_fail = r.verdict is PropVerdict.VIOLATED
    if last is None or [s.step for s in fails] != ([last.step] if want_fail else []):
        where = ", ".join(f"step {s.step}: {s.error}" for s in fails) or "the expect held"
        r.notes.append(f"internal error: the interpreter did not reproduce the "
                       f"{'counterexample' if want_fail else 'witness'} ({where}); "
                       "please report this verifier bug")
        r.verdict = PropVerdict.UNKNOWN
        return
    r.replay = (f"replayed: step {last.step} `{op_text(r.ops[-1])}` fails: {last.error}"
                if want_fail else f"replayed: step {last.step} `{op_text(r.ops[-1])}` holds")


def check_property(m: Model, sem: Semantics, prop: Property, depth: int = 6,
                   max_states: int = 200_000, budget_s: float = 30.0,
                   templates: bool = True, explorer: Explorer | None = None
                   ) -> PropResult:
    """``explorer``: see :attr:`PropertySearch.explorer`."""
    search = PropertySearch(m, sem, prop, depth, max_states, budget_s, templates=templates)
    search.explorer = explorer
    return search.run()


__all__ = ["PropResult", "PropVerdict", "PropertySearch", "check_property", "confirm",
           "robust"]
