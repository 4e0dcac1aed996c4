"""Incremental goodness: an agent's relevant assignments and the running values of every
cacheable `sum(a in assignments: ...)` node, so a goodness evaluation costs the size of
the expression, not the number of assignments (appendix D: O(g·a·r·(c+n)))."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.czm.goodness import Score, goodness
from gmodsctl.czm.scalar import AssignmentView, Env, EvalError, GoalView, evaluate
from gmodsctl.model import Model, Role
from gmodsctl.model import expr as E


def cacheable_sums(e: E.Expr) -> Iterator[E.Sum]:
    """Sum nodes whose body reads only the bound assignment, the agent, the role and
    tables - not the goal being scored nor enclosing `let` names (memoised per expression:
    the AST is immutable, and allocation asks on every call)."""
    got = _CACHEABLE.get(id(e))
    if got is None or got[0] is not e:
        got = _CACHEABLE[id(e)] = (e, tuple(node for node in E.walk(e)
                                            if isinstance(node, E.Sum) and _closed(node)))
    yield from got[1]


_CACHEABLE: dict[int, tuple[E.Expr, tuple[E.Sum, ...]]] = {}
"""id -> (the expression, kept alive so the id is not reused; its cacheable sums)."""


def _closed(s: E.Sum) -> bool:
    for node in E.walk(s.body):
        if isinstance(node, E.Ref):
            head = node.path[0]
            if len(node.path) == 1 or head == "goal":
                return False
            if head not in (s.var, "agent", "role"):
                return False
        if isinstance(node, E.Sum):
            return False
    return True


class ReadsAssignments(Exception):
    """An evaluation reached `sum(a in assignments: ...)` or `count(assignments)`."""


class _Untouchable(Sequence[AssignmentView]):
    """Assignments that may not be looked at: proves a score does not depend on them."""

    def __len__(self) -> int:
        raise ReadsAssignments

    def __getitem__(self, i: object) -> AssignmentView:  # type: ignore[override]
        raise ReadsAssignments

    def __iter__(self) -> Iterator[AssignmentView]:
        raise ReadsAssignments


UNTOUCHABLE = _Untouchable()


@dataclass
class AgentLedger:
    possesses: dict[str, float]
    has: dict[str, float]
    assignments: list[AssignmentView] = field(default_factory=list)
    sums: dict[tuple[int, str], tuple[int, float]] = field(default_factory=dict)


class Scorer:
    def __init__(self, model: Model) -> None:
        self.m = model
        self.ledgers: dict[str, AgentLedger] = {}
        self._nodes: dict[str, list[E.Sum]] = {}
        self.evaluations = 0

    def agent(self, name: str, possesses: dict[str, float], has: dict[str, float]) -> None:
        self.ledgers[name] = AgentLedger(dict(possesses), dict(has))

    def nodes(self, role: Role) -> list[E.Sum]:
        if role.name not in self._nodes:
            exprs = [role.goodness] if role.goodness is not None else []
            todo = list(role.uses)
            seen: set[str] = set()
            while todo:
                p = todo.pop()
                if p in seen or p not in self.m.pmf_index:
                    continue
                seen.add(p)
                exprs.append(self.m.pmf_index[p].body)
                todo.extend(self.m.pmf_index[p].utilizes)
            self._nodes[role.name] = [n for e in exprs for n in cacheable_sums(e)]
        return self._nodes[role.name]

    def sums(self, ledger: AgentLedger, role: Role, extra: list[AssignmentView]
             ) -> dict[int, float]:
        """Running sums over the ledger's assignments (+ ``extra``), brought up to date
        incrementally: each assignment's body is evaluated once per (node, role)."""
        out: dict[int, float] = {}
        agent = {**ledger.possesses, **ledger.has}
        for node in self.nodes(role):
            key = (id(node), role.name)
            count, total = ledger.sums.get(key, (0, 0.0))
            for a in ledger.assignments[count:]:
                total += self.body(node, agent, role, a)
            ledger.sums[key] = (len(ledger.assignments), total)
            for a in extra:
                total += self.body(node, agent, role, a)
            out[id(node)] = total
        return out

    def body(self, node: E.Sum, agent: dict[str, float], role: Role,
             a: AssignmentView) -> float:
        """One assignment's term of a `sum` node (what it adds to the PMF's sum)."""
        env = Env(self.m, agent, a.goal, dict(role.contains), [], bound={node.var: a})
        v = evaluate(node.body, env)
        return float(v) if not isinstance(v, str | bool) else 0.0

    def score(self, agent: str, role: str, goal: GoalView,
              extra: list[AssignmentView] | None = None,
              exclude: GoalView | None = None) -> Score:
        """goodness(role, agent, goal, the agent's assignments + extra)."""
        ledger = self.ledgers[agent]
        r = self.m.role_index[role]
        extra = extra or []
        assignments = [a for a in ledger.assignments if a.goal is not exclude] + extra
        self.evaluations += 1
        sums = None if exclude is not None else self.sums(ledger, r, extra)
        return goodness(self.m, r, ledger.possesses, ledger.has, goal, assignments, sums)

    def add(self, agent: str, role: str, goal: GoalView) -> None:
        self.ledgers[agent].assignments.append(AssignmentView(role, goal))

    def constant_score(self, agent: str, role: str, goal: GoalView) -> float | None:
        """The score of (agent, role, goal) when no set of assignments can change it, else
        None. The interpreter is pure, so an evaluation that never reads the assignments
        takes the same path, to the same value, for every set (a robot whose PMFs are 0
        by `if agent.human == 0`)."""
        ledger = self.ledgers[agent]
        try:
            return goodness(self.m, self.m.role_index[role], ledger.possesses, ledger.has,
                            goal, UNTOUCHABLE, None).value
        except ReadsAssignments:
            return None
        except EvalError:
            return 0.0
