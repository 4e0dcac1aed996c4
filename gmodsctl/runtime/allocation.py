"""Setting up an allocation from a model (its *task space*) or from a trace's final state,
running it, and explaining it."""

from __future__ import annotations

import itertools
import random
from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.allocate import ALGORITHMS, allocate
from gmodsctl.allocate.base import Problem, Proposal
from gmodsctl.allocate.lookahead import Planner
from gmodsctl.model import Model
from gmodsctl.runtime.engine import Engine, Refused

MAX_TASKS_PER_TRIGGER = 64


def task_space(model: Model, seed: int = 0) -> Engine:
    """Without a trace: start the model (a root without parameters) and fire every
    positive trigger whose keys all have finite domains on its target once per
    combination of domain values, from every active source - the tasks a supervisor
    faces (Table 2.2 for the emergency model)."""
    e = Engine(model, seed=seed, reorganize=None)
    root = model.root
    assert root is not None
    if root.keys:
        raise Refused(f"{root.name} has parameters ({', '.join(root.keys)}): give a --trace "
                      "that starts the model")
    e.start({})
    fired: set[tuple[str, str]] = set()
    for _ in range(len(model.goals)):
        progress = False
        for t in model.triggers:
            if not t.positive:
                continue
            target = model.goal(t.target)
            params = [target.param(k) for k in t.keys]
            domains = [x.domain if x is not None else None for x in params]
            if any(d is None for d in domains):
                continue
            for src in list(e.by_spec.get(t.source, ())):
                if (t.event, src.id) in fired or src.state.value != "active":
                    continue
                fired.add((t.event, src.id))
                combos = itertools.islice(itertools.product(*domains),  # type: ignore[arg-type]
                                          MAX_TASKS_PER_TRIGGER)
                for combo in combos:
                    e.event(t.event, dict(zip(t.keys, combo, strict=True)), src.id)
                    progress = True
        if not progress:
            break
    return e


@dataclass
class Candidate:
    agent: str
    role: str
    goodness: float
    reason: str


@dataclass
class Outcome:
    algorithm: str
    proposals: list[Proposal]
    candidates: dict[str, list[Candidate]]
    notes: list[str]
    objective: float
    left: list[str]
    reasoning: list[str] = field(default_factory=list)
    search: dict[str, object] | None = None   # `exact`: nodes, gap, proved, pool agents
    plan: list[dict[str, object]] = field(default_factory=list)


def candidates_of(e: Engine, goals: list[str]) -> dict[str, list[Candidate]]:
    from gmodsctl.czm.scalar import EvalError

    out: dict[str, list[Candidate]] = {}
    for g in goals:
        rows = []
        for a in e.org.agents:
            for r in e.model.roles_achieving(e.instances[g].spec):
                try:
                    s = e.score(a, r.name, g)
                    rows.append(Candidate(a, r.name, s.value, s.reason))
                except EvalError as err:
                    rows.append(Candidate(a, r.name, 0.0, str(err)))
        out[g] = rows
    return out


def run_allocation(e: Engine, algorithm: str, seed: int, policy: str | None = None
                   ) -> Outcome:
    """An allocation round; a NaN or infinite goodness or PMF refuses the round (issue 28:
    it used to leave the goal unassigned with exit 0)."""
    from gmodsctl.czm.scalar import NonFinite

    try:
        return _run_allocation(e, algorithm, seed, policy)
    except NonFinite as err:
        raise Refused(f"allocation refused: {err}") from None


def _run_allocation(e: Engine, algorithm: str, seed: int, policy: str | None = None
                    ) -> Outcome:
    if algorithm not in ALGORITHMS:
        raise Refused(f"unknown algorithm '{algorithm}' (choose from {', '.join(ALGORITHMS)})")
    problem = e.problem(policy=policy)
    cands = candidates_of(e, problem.goals)
    reasoning = explain_gains(problem, seed) if algorithm == "lookahead" else []
    try:
        proposals = allocate(algorithm, problem, seed)
    except ValueError as err:
        raise Refused(str(err)) from None
    objective = _objective(problem, proposals)
    chosen = {p.goal for p in proposals}
    left = [g for g in problem.goals if g not in chosen]
    stats = getattr(problem, "exact_stats", None)
    search: dict[str, object] | None = None
    if stats is not None:
        search = {"nodes": stats.nodes, "proved_optimal": stats.proved,
                  "gap": stats.gap if stats.gap != float("inf") else None,
                  "finished": stats.finished, "monotone": stats.monotone,
                  "pool_agents": stats.pool}
    return Outcome(algorithm, proposals, cands, problem.notes, objective, left, reasoning,
                   search, problem.plan)


def _objective(p: Problem, proposals: list[Proposal]) -> float:
    """Eq. 4.32 over the new assignments (each with the agent's whole final set)."""
    from gmodsctl.allocate.brute import czm_objective

    goals = [x.goal for x in proposals]
    combo = [(x.agent, x.role) for x in proposals]
    fresh = p.scorer
    for x in proposals:  # score with the assignments made this round removed from ledgers
        led = fresh.ledgers[x.agent]
        led.assignments = [a for a in led.assignments if a.goal is not p.views[x.goal]]
        led.sums.clear()
    value, _ = czm_objective(p, combo, goals)
    return value


def explain_gains(p: Problem, seed: int) -> list[str]:
    """§2.2's reasoning: who can do what now; which goals nobody can do; which choices make
    them possible later and which make them impossible for good."""
    planner = Planner(p, random.Random(seed))
    agents = planner.start()
    lines = ["possible assignments now (goodness > 0):"]
    for a in p.agents:
        can = [g for g in p.goals if any(x[0] == a for x in planner.valid(g, agents))]
        if can:
            lines.append(f"  {a:<12} " + ", ".join(_label(p, g) for g in can))
    impossible = [g for g in p.goals if not planner.valid(g, agents)]
    for g in impossible:
        lines.append(f"nobody can achieve {_label(p, g)} at first:")
        m = p.scorer.m
        for a, r, _, why in planner.options(g, agents):
            role = m.role_index[r]
            if why.startswith("lacks required capability") and not any(
                    agents[a].possesses.get(c, 0) > 0 for c in role.requires):
                continue  # not even close: an agent of another kind
            lines.append(f"    {a} as {r}: {why}")
        enabling = []
        for y in p.goals:
            if y == g:
                continue
            for a, r, _ in planner.valid(y, agents):
                new, got = planner.apply(agents, a, r, y)
                if not got:
                    continue
                who = [x[0] for x in planner.valid(g, new)]
                feasible = planner.plan(p.goals, agents, [(y, a, r)]) is not None
                gains = ", ".join(f"{n} = {v:g}" for n, v in got)
                if who:
                    enabling.append(f"  giving {_label(p, y)} to {a} ({a} gains {gains}) makes "
                                    f"{_label(p, g)} possible afterwards for {', '.join(who)}"
                                    + ("" if feasible else ", but no plan then covers every goal"))
                else:
                    enabling.append(f"  giving {_label(p, y)} to {a} ({a} gains {gains}) leaves "
                                    f"{_label(p, g)} impossible for good")
        lines.extend(enabling or [f"  no gain makes {_label(p, g)} possible"])
    plan = planner.plan(p.goals, agents)
    if plan is None:
        blocked = planner.blockers(p.goals, agents)
        lines.append("no sequence of assignments covers every goal; blocked: " +
                     (", ".join(_label(p, g) for g in blocked) or "(an ordering conflict)"))
    else:
        lines.append("a plan that covers every goal:")
        for i, (g, a, r, gd) in enumerate(plan.steps, start=1):
            gained = [f"{n} = {v:g}" for who, after, n, v in plan.gained
                      if who == a and after == g]
            lines.append(f"  {i:>2}. {_label(p, g):<28} -> {a} as {r} (goodness {gd:.3g})" +
                         (f"; then {a} has {', '.join(gained)}" if gained else ""))
    return lines


def _label(p: Problem, g: str) -> str:
    vals = p.views[g].values
    return f"{g}" + (f" ({', '.join(f'{k}={v}' for k, v in vals.items())})" if vals else "")
