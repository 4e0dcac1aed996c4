"""Lookahead for capabilities gained (chapter 2, Table 2.2's *Gains*): plan a sequence of
assignments that covers every goal, where achieving a goal in a role with `gains` gives
the agent what it gains - the commander's reasoning of §2.2.

A plan assigns every goal to an agent, in order; each assignment must be valid when it is
made (goodness > 0 with what the agent has by then). The search is depth-first, goals with
the fewest candidates first, agents in the seeded order. When no plan exists, the goals
that no ordering can cover are named.
"""

from __future__ import annotations

import random
from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.allocate.base import Problem, Proposal, agent_order
from gmodsctl.czm.goodness import goodness
from gmodsctl.czm.scalar import Env, EvalError, GoalView, evaluate
from gmodsctl.model import Model, Role

MAX_NODES = 200_000


@dataclass
class AgentView:
    possesses: dict[str, float]
    has: dict[str, float]


@dataclass
class Plan:
    steps: list[tuple[str, str, str, float]]  # (goal, agent, role, goodness), in order
    gained: list[tuple[str, str, str, float]] = field(default_factory=list)
    """(agent, after which goal, gained name, value)"""


def gains_after(m: Model, role: Role, agent: AgentView, goal: GoalView) -> list[tuple[str, float]]:
    out = []
    for g in role.gains:
        if g.when is not None:
            env = Env(m, {**agent.possesses, **agent.has}, goal, dict(role.contains), [])
            try:
                if evaluate(g.when, env) is not True:
                    continue
            except EvalError:
                continue
        out.append((g.name, g.value))
    return out


class Planner:
    def __init__(self, p: Problem, rng: random.Random) -> None:
        self.p = p
        self.m = p.scorer.m
        self.order = agent_order(p, rng)
        self.nodes = 0

    def start(self) -> dict[str, AgentView]:
        return {a: AgentView(dict(self.p.scorer.ledgers[a].possesses),
                             dict(self.p.scorer.ledgers[a].has)) for a in self.order}

    def options(self, goal: str, agents: dict[str, AgentView]) -> list[tuple[str, str, float, str]]:
        """(agent, role, goodness, reason) for every agent and role; goodness 0 if invalid."""
        out = []
        view = self.p.views[goal]
        for a in self.order:
            for r in self.p.roles_for(goal):
                role = self.m.role_index[r]
                try:
                    s = goodness(self.m, role, agents[a].possesses, agents[a].has, view, [])
                    out.append((a, r, s.value, s.reason))
                except EvalError as err:
                    out.append((a, r, 0.0, str(err)))
        return out

    def valid(self, goal: str, agents: dict[str, AgentView]) -> list[tuple[str, str, float]]:
        best: dict[str, tuple[str, str, float]] = {}
        for a, r, g, _ in self.options(goal, agents):
            if g > 0 and (a not in best or g > best[a][2]):
                best[a] = (a, r, g)
        return [best[a] for a in self.order if a in best]

    def apply(self, agents: dict[str, AgentView], a: str, r: str, goal: str
              ) -> tuple[dict[str, AgentView], list[tuple[str, float]]]:
        new = {k: AgentView(dict(v.possesses), dict(v.has)) for k, v in agents.items()}
        got = gains_after(self.m, self.m.role_index[r], new[a], self.p.views[goal])
        for name, value in got:
            (new[a].possesses if name in self.m.capability_names else new[a].has)[name] = value
        return new, got

    def plan(self, goals: list[str], agents: dict[str, AgentView],
             fixed: list[tuple[str, str, str]] | None = None) -> Plan | None:
        """A covering plan, starting with the ``fixed`` (goal, agent, role) steps."""
        steps: list[tuple[str, str, str, float]] = []
        gained: list[tuple[str, str, str, float]] = []
        for goal, a, r in fixed or []:
            g = next((x[2] for x in self.valid(goal, agents) if x[0] == a and x[1] == r), 0.0)
            if g <= 0:
                return None
            steps.append((goal, a, r, g))
            agents, got = self.apply(agents, a, r, goal)
            gained += [(a, goal, n, v) for n, v in got]
        rest = [g for g in goals if g not in {s[0] for s in steps}]
        self.nodes = 0
        found = self._dfs(rest, agents, steps, gained)
        return found

    def _dfs(self, rest: list[str], agents: dict[str, AgentView],
             steps: list[tuple[str, str, str, float]],
             gained: list[tuple[str, str, str, float]]) -> Plan | None:
        self.nodes += 1
        if not rest:
            return Plan(list(steps), list(gained))
        if self.nodes > MAX_NODES:
            return None
        options = [(g, self.valid(g, agents)) for g in rest]
        possible = [(g, cs) for g, cs in options if cs]
        if not possible:
            return None
        goal, cands = min(possible, key=lambda x: (len(x[1]), rest.index(x[0])))
        load = {a: sum(1 for s in steps if s[1] == a) for a, _, _ in cands}
        for a, r, gd in sorted(cands, key=lambda c: load[c[0]]):
            new, got = self.apply(agents, a, r, goal)
            steps.append((goal, a, r, gd))
            gained.extend((a, goal, n, v) for n, v in got)
            found = self._dfs([g for g in rest if g != goal], new, steps, gained)
            if found is not None:
                return found
            steps.pop()
            for _ in got:
                gained.pop()
        return None

    def blockers(self, goals: list[str], agents: dict[str, AgentView]) -> list[str]:
        """Goals no agent can do even after every gain any agent could obtain."""
        cur = agents
        for _ in range(len(goals) + 1):
            changed = False
            for g in goals:
                for a, r, _ in self.valid(g, cur):
                    new, got = self.apply(cur, a, r, g)
                    if got and any(new[a].possesses != cur[a].possesses or
                                   new[a].has != cur[a].has for a in new):
                        cur, changed = new, True
            if not changed:
                break
        return [g for g in goals if not self.valid(g, cur)]


def lookahead(p: Problem, rng: random.Random) -> list[Proposal]:
    """Assign each agent the first goal of its part of a covering plan; the rest of the
    plan is reported in the problem's notes (it needs the gains of the first steps)."""
    planner = Planner(p, rng)
    agents = planner.start()
    plan = planner.plan(p.goals, agents)
    if plan is None:
        blocked = planner.blockers(p.goals, agents)
        p.notes.append("no sequence of assignments covers every goal" +
                       (f"; blocked for good: {', '.join(blocked)}" if blocked else ""))
        return []
    out: list[Proposal] = []
    busy: set[str] = set()
    later = []
    for goal, a, r, g in plan.steps:
        p.plan.append({"goal": goal, "agent": a, "role": r, "goodness": g,
                       "now": a not in busy})
        if a in busy:
            later.append(f"{goal} -> {a}")
            continue
        busy.add(a)
        out.append(Proposal(a, r, goal, g))
        p.scorer.add(a, r, p.views[goal])
    if later:
        p.notes.append("afterwards (needs what earlier steps give): " + ", ".join(later))
    return out
