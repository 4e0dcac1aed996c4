"""Cheap range checks of goodness and PMFs (issue 15): an interval analysis
(:mod:`gmodsctl.czm.interval`) says where a goodness may leave [0, 1] (Def. 4.12), a PMF
may leave its attribute's range (Def. 4.1) or a divisor may be 0; a small grid of
concrete agents, evaluated by the runtime's own evaluator, then looks for an example. A
warning is given only with an example, so it is never a false alarm; no warning is not
a proof (that is ``verify``'s CzM check, over every agent in the declared ranges).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator

from gmodsctl._dataclass import dataclass
from gmodsctl.check.incremental import Budget, Each, Key, Part, Whole, run_parts
from gmodsctl.check.rules import diag
from gmodsctl.czm.goodness import goodness, pmf_value
from gmodsctl.czm.interval import Interval, IntervalEnv, bound, hull
from gmodsctl.czm.scalar import AssignmentView, EvalError, GoalView, NonFinite
from gmodsctl.model import expr as E
from gmodsctl.model.org import Role
from gmodsctl.model.span import Span
from gmodsctl.model.spec import Model, Param
from gmodsctl.model.types import fmt_bound
from gmodsctl.report.diagnostics import Diagnostic

MAX_CASES = 3000
"""Concrete cases tried per role or PMF at most (the grid is cut deterministically)."""
MAX_TOTAL = 20_000
"""Concrete cases tried per model at most, so that a model of many roles cannot make
`check` slow: past it, the remaining searches are skipped (no warning, never a false
one; docs/verifier.md)."""


def _reads(e: E.Expr | None) -> Iterator[tuple[str, ...]]:
    if e is None:
        return
    stack: list[object] = [e]
    while stack:
        x = stack.pop()
        if isinstance(x, E.Ref):
            yield x.path
        if hasattr(x, "__slots__"):
            for name in x.__slots__:
                v = getattr(x, name, None)
                if isinstance(v, tuple):
                    for item in v:
                        stack.extend(item if isinstance(item, tuple) else (item,))
                elif v is not None and not isinstance(v, str | float | int | Span):
                    stack.append(v)


def _interval(m: Model, name: str) -> Interval:
    """The declared range of agent.X (what verify's CzM check assumes)."""
    if name in m.capability_names:
        return Interval(0.0, 1.0)
    a = m.attribute_index.get(name)
    if a is not None and a.kind == "quality":
        return Interval(0.0, 1.0)
    if a is not None and a.kind == "quantity":
        return Interval(0.0, math.inf)
    return Interval(-math.inf, math.inf)


def _candidates(m: Model, name: str, required: bool) -> list[float]:
    if name in m.capability_names:
        return [1.0, 0.5, 0.01] if required else [1.0, 0.0, 0.5]
    a = m.attribute_index.get(name)
    if a is not None and a.kind == "quality":
        return [0.0, 1.0, 0.5]
    if a is not None and a.kind == "quantity":
        return [0.0, 1.0, 10.0]
    return [0.0, 1.0, -10.0, 10.0]


def key_interval(p: Param) -> Interval | None:
    """The numbers a key can denote: a typed key's range (issue 26), the numeric values
    of a finite domain; None when unbounded."""
    if p.numeric:
        return Interval(*p.range) if p.range is not None else None
    return _numbers(p.domain) if p.domain else None


def example_values(p: Param) -> list[str]:
    """Values of a key the concrete search tries: its domain's first four, a typed key's
    bounds and midpoint (or 0, 1, 10 unbounded), both truth values."""
    if p.domain:
        return list(p.domain[:4])
    if p.type == "bool":
        return ["true", "false"]
    if p.numeric and p.range is not None:
        lo, hi = p.range
        mid = (lo + hi) / 2 if p.type == "number" else float(int((lo + hi) // 2))
        return list(dict.fromkeys(fmt_bound(x) for x in (lo, mid, hi)))
    return ["0", "1", "10"]


def _numbers(values: tuple[str, ...] | tuple[float | str, ...]) -> Interval | None:
    try:
        xs = [float(v) for v in values]
    except ValueError:
        return None
    xs = [x for x in xs if math.isfinite(x)]
    return Interval(min(xs), max(xs)) if xs else None


@dataclass
class _Scope:
    """The role, goals and PMFs one goodness expression is checked over."""

    role: Role
    goals: list[str]
    pmfs: list[str]


def _pmf_order(m: Model, names: tuple[str, ...]) -> list[str] | None:
    """The PMFs ``names`` and all they utilize (Def. 4.8), utilized ones first; None on a
    utilizes cycle (C4.9 reports it; evaluating would not end)."""
    out: list[str] = []
    state: dict[str, int] = {}
    return out if all(_visit(m, n, state, out) for n in names) else None


def _visit(m: Model, n: str, state: dict[str, int], out: list[str]) -> bool:
    """:func:`_pmf_order`'s depth-first walk. A module function, not a closure: a
    recursive closure is a reference cycle (function -> cell -> function), and the
    language server keeps the collector off through an analysis (docs/editors.md)."""
    if state.get(n) == 2 or n not in m.pmf_index:
        return True
    if state.get(n) == 1:
        return False
    state[n] = 1
    if not all(_visit(m, u, state, out) for u in m.pmf_index[n].utilizes):
        return False
    state[n] = 2
    out.append(n)
    return True


def _env(m: Model, s: _Scope) -> IntervalEnv:
    agent = {n: _interval(m, n)
             for n in [*m.capability_names, *m.attribute_index]}
    keys: dict[str, Interval] = {}
    unknown: set[str] = set()
    for g in s.goals:
        for p in m.goal(g).params:
            got = key_interval(p)
            if got is None:
                unknown.add(p.name)
            else:
                keys[p.name] = hull(keys[p.name], got) if p.name in keys else got
    for k in unknown:      # some goal in scope leaves the key unbounded
        keys.pop(k, None)
    tables = {t.name: got for t in m.tables
              if (got := _numbers(tuple(v for _, v in t.entries))) is not None}
    env = IntervalEnv(agent, keys, tables)
    pmfs: dict[str, Interval] = {}
    for name in s.pmfs:  # utilized PMFs come first
        pmf = m.pmf_index[name]
        inner = IntervalEnv(agent, keys, tables, {u: pmfs[u] for u in pmf.utilizes
                                                  if u in pmfs})
        pmfs[name] = bound(pmf.body, inner)
        env.divisors += inner.divisors
    for name in s.pmfs:
        if name in s.role.uses:
            agent[m.pmf_index[name].moderates] = pmfs[name]
    env.pmfs = pmfs
    return env


def _cases(m: Model, s: _Scope, exprs: list[E.Expr], budget: Budget) -> Iterator[tuple[
        dict[str, float], dict[str, float], GoalView, list[AssignmentView], str]]:
    """Concrete agents, goals and assignment lists: every combination of a few values of
    what the expressions read, at most MAX_CASES."""
    read_agent: list[str] = []
    read_keys: list[str] = []
    for e in exprs:
        for path in _reads(e):
            if path[0] == "agent" and len(path) == 2 and path[1] not in read_agent:
                read_agent.append(path[1])
            if len(path) >= 2 and path[-2] == "goal" and path[-1] != "spec" and \
                    path[-1] not in read_keys:
                read_keys.append(path[-1])
    for x in s.role.requires + s.role.needs:
        if x not in read_agent:
            read_agent.append(x)
    moderated = {m.pmf_index[p].moderates for p in s.role.uses if p in m.pmf_index}
    axes = [_candidates(m, n, n in s.role.requires) for n in read_agent]
    n = 0
    for g in s.goals:
        spec = m.goal(g)
        key_axes = []
        for k in spec.keys:
            p = spec.param(k)
            dom = example_values(p) if p is not None else ["0", "1", "10"]
            key_axes.append(dom if k in read_keys else dom[:1])
        for values in itertools.product(*key_axes):
            goal = GoalView(g, dict(zip(spec.keys, values, strict=True)))
            for agent_values in itertools.product(*axes):
                for busy in (False, True):
                    n += 1
                    budget.left -= 1
                    if n > MAX_CASES or budget.left < 0:
                        return
                    agent = dict(zip(read_agent, agent_values, strict=True))
                    possesses = {k: v for k, v in agent.items() if k in m.capability_names}
                    has = {k: v for k, v in agent.items() if k not in m.capability_names
                           and k not in moderated}
                    for x in s.role.needs:  # moderated attributes still need a value
                        has.setdefault(x, 0.0)
                    assignments = [AssignmentView(s.role.name, goal)] if busy else []
                    shown = ", ".join(f"agent.{k} = {v:g}" for k, v in agent.items()
                                      if k not in moderated)
                    if len(s.goals) > 1 or spec.keys:
                        args = ", ".join(f"{k}={v!r}" for k, v in goal.values.items())
                        shown += f", goal {g}" + (f"({args})" if args else "")
                    if busy:
                        shown += ", one more assignment like it"
                    yield possesses, has, goal, assignments, shown


def _role_ranges(m: Model, r: Role, budget: Budget) -> Iterator[Diagnostic]:
    """One role's searches; ``budget`` is shared by the roles in order."""
    if r.goodness is None:
        return
    goals = [g for g in r.achieves if g in m.goal_index]
    if not goals:
        return
    order = _pmf_order(m, r.uses)
    if order is None:
        return
    s = _Scope(r, goals, order)
    env = _env(m, s)
    g = bound(r.goodness, env)
    worth_range = not g.within(0.0, 1.0)
    divisors = list(env.divisors)
    if not worth_range and not divisors:
        return
    exprs = [r.goodness, *(m.pmf_index[p].body for p in s.pmfs)]
    want_div = bool(divisors)
    for possesses, has, goal, assignments, shown in _cases(m, s, exprs, budget):
        if not (worth_range or want_div):
            break  # one example of each kind is enough
        try:
            score = goodness(m, r, possesses, has, goal, assignments)
        except NonFinite as err:
            yield diag("non-finite", f"role '{r.name}': {err}, for {shown}",
                       r.goodness.span, "the runtime refuses a score that is not a "
                       "finite number; keep every intermediate value finite")
            break
        except EvalError as err:
            if want_div and "division by zero" in str(err):
                yield diag("div-zero", f"role '{r.name}': goodness divides by zero "
                           f"for {shown}", divisors[0].node.span,
                           f"the divisor can be 0 (it lies in {divisors[0].divisor}); "
                           "guard it with `if` or add a constant")
                want_div = False
            continue
        if worth_range and not 0.0 <= score.value <= 1.0:
            yield diag("goodness-range", f"goodness of role '{r.name}' is "
                       f"{score.value:g}, outside [0, 1] (Def. 4.12), for {shown}",
                       r.goodness.span, f"it can be anything in {g} by interval "
                       "analysis; bound it (min/max) or fix the ranges it reads; "
                       "`gmodsctl verify` proves a bound")
            worth_range = False


def _pmfs(m: Model) -> Iterator[Diagnostic]:
    budget = Budget(MAX_TOTAL)
    for p in m.pmfs:
        attr = m.attribute_index.get(p.moderates)
        users = [r for r in m.roles if p.name in r.uses]
        role = users[0] if users else Role(f"<{p.name}>", uses=(p.name,))
        goals = [g for r in users for g in r.achieves if g in m.goal_index] or \
            [g.name for g in m.goals[:1]]
        if not goals:
            continue
        order = _pmf_order(m, (p.name,))
        if order is None:
            continue
        s = _Scope(role, goals, order)
        env = _env(m, s)
        got = env.pmfs.get(p.name)
        lo, hi = (0.0, 1.0) if attr is not None and attr.kind == "quality" else \
            (0.0, math.inf) if attr is not None and attr.kind == "quantity" else \
            (-math.inf, math.inf)
        worth_range = got is not None and not got.within(lo, hi)
        divisors = list(env.divisors)
        if not worth_range and not divisors:
            continue
        exprs = [m.pmf_index[x].body for x in s.pmfs]
        want_div = bool(divisors)
        for possesses, has, goal, assignments, shown in _cases(m, s, exprs, budget):
            if not (worth_range or want_div):
                break
            try:
                value = pmf_value(m, p.name, role, possesses, has, goal, assignments, {})
            except NonFinite as err:
                yield diag("non-finite", f"{err}, for {shown}", p.body.span,
                           "the runtime refuses a PMF value that is not a finite number; "
                           "keep every intermediate value finite")
                break
            except EvalError as err:
                if want_div and "division by zero" in str(err):
                    yield diag("div-zero", f"pmf '{p.name}' divides by zero for {shown}",
                               divisors[0].node.span,
                               f"the divisor can be 0 (it lies in {divisors[0].divisor}); "
                               "guard it with `if` or add a constant")
                    want_div = False
                continue
            if worth_range and not lo <= value <= hi:
                kind = attr.kind if attr is not None else "unbounded"
                yield diag("pmf-range", f"pmf '{p.name}' gives {p.moderates} = {value:g}, "
                           f"outside the range of a {kind} attribute, for {shown}",
                           p.body.span, f"it can be anything in {got} by interval analysis; "
                           "bound it or declare the attribute's kind to match")
                worth_range = False


def check_ranges(m: Model) -> Iterator[Diagnostic]:
    """``goodness-range``, ``pmf-range``, ``div-zero`` (warnings), ``non-finite`` (an
    error), each with an example."""
    yield from run_parts(RANGES, m)


def _role_reads(m: Model, r: Role) -> Iterator[Key]:
    yield from (("goal", g) for g in r.achieves)
    yield from (("pool", n) for n in _POOLS)


_POOLS = ("capabilities", "attributes", "characteristics", "tables", "pmfs", "agents",
          "agent-types")

RANGES: tuple[Part, ...] = (
    Each("roles", _role_ranges, _role_reads, _POOLS, budget=MAX_TOTAL),
    Whole(("goals", "roles", "pmfs", "attributes", "capabilities", "characteristics",
           "tables", "agents", "agent_types"), _pmfs),
)
"""Roles share one budget of concrete cases (in order); the PMFs have their own."""
