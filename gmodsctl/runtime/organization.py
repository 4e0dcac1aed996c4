"""The organization at run time: agents, assignments, validity (§5.3.1) and
reorganization (§5.2.2), layered over the goal engine."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import field
from typing import TYPE_CHECKING

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model, Role
from gmodsctl.model.span import meta_get
from gmodsctl.runtime.instance import Instance, State
from gmodsctl.runtime.results import Refused, StepResult

if TYPE_CHECKING:   # (the CzM evaluators are imported where goodness is computed:
    # a run that assigns nothing - a start-only trace - does not load them)
    from gmodsctl.allocate import Problem
    from gmodsctl.czm.goodness import Score
    from gmodsctl.czm.scalar import GoalView


@dataclass
class AgentState:
    """A live agent: its type and current capability scores and attribute values."""

    name: str
    type: str | None
    possesses: dict[str, float]
    has: dict[str, float]


@dataclass(frozen=True)
class Assignment:
    """(agent, role, goal instance) (§3.1; CzM: agent x task)."""

    agent: str
    role: str
    goal: str


@dataclass
class Org:
    """Agents and the assignment set, indexed by goal and by agent (lookups are O(1),
    not a scan of every assignment)."""

    agents: dict[str, AgentState] = field(default_factory=dict)
    _all: dict[Assignment, None] = field(default_factory=dict)
    by_goal: dict[str, list[Assignment]] = field(default_factory=dict)
    by_agent: dict[str, list[Assignment]] = field(default_factory=dict)

    @property
    def assignments(self) -> list[Assignment]:
        """In the order they were made."""
        return list(self._all)

    def add(self, a: Assignment) -> None:
        self._all[a] = None
        self.by_goal.setdefault(a.goal, []).append(a)
        self.by_agent.setdefault(a.agent, []).append(a)

    def discard(self, a: Assignment) -> None:
        if a in self._all:
            del self._all[a]
            self.by_goal[a.goal].remove(a)
            self.by_agent[a.agent].remove(a)


class OrgMixin:
    """Agent and assignment operations; mixed into :class:`Engine`."""

    model: Model
    instances: dict[str, Instance]
    org: Org
    reorganize: str | None
    seed: int
    _result: StepResult

    if TYPE_CHECKING:  # provided by the engine this is mixed into
        def get(self, ref: str) -> Instance: ...

        def _begin(self) -> StepResult: ...

    # ---- lookups ----------------------------------------------------------------------------
    def agent(self, name: str) -> AgentState:
        a = self.org.agents.get(name)
        if a is None:
            raise Refused(f"no agent {name}")
        return a

    def assignments_of(self, agent: str) -> list[Assignment]:
        return list(self.org.by_agent.get(agent, ()))

    def assigned_to(self, goal: str) -> list[Assignment]:
        return list(self.org.by_goal.get(goal, ()))

    def view(self, inst: Instance) -> GoalView:
        from gmodsctl.czm.scalar import GoalView

        return GoalView(inst.spec, inst.values)

    def score(self, agent: str, role: str, goal: str,
              extra: Sequence[tuple[str, str]] = ()) -> Score:
        """goodness of (agent, role, goal) given the agent's other current assignments."""
        from gmodsctl.czm.goodness import goodness
        from gmodsctl.czm.scalar import AssignmentView, NonFinite

        a = self.org.agents[agent]
        inst = self.instances[goal]
        others = [AssignmentView(x.role, self.view(self.instances[x.goal]))
                  for x in self.assignments_of(agent) if x.goal != goal]
        others += [AssignmentView(r, self.view(self.instances[g])) for r, g in extra]
        try:
            return goodness(self.model, self.model.role_index[role], a.possesses, a.has,
                            self.view(inst), others)
        except NonFinite as err:
            raise Refused(f"agent {agent} as {role} on {goal}: {err}") from None

    # ---- operations --------------------------------------------------------------------------
    def add_agent(self, name: str, type_name: str | None, possesses: Mapping[str, float],
                  has: Mapping[str, float]) -> StepResult:
        if name in self.org.agents:
            raise Refused(f"agent {name} already exists")
        base = None
        if type_name is not None:
            base = self.model.agent_type_index.get(type_name)
            if base is None:
                raise Refused(f"no agent type {type_name}")
        for c, v in possesses.items():
            self._check_value("possesses", c, v)
        for x, v in has.items():
            self._check_value("has", x, v)
        res = self._begin()
        pos = dict(base.possesses) if base else {}
        pos.update(possesses)
        hs = dict(base.has) if base else {}
        hs.update(has)
        self.org.agents[name] = AgentState(name, type_name, pos, hs)
        res.messages.append(f"agent {name} joined")
        return res

    def load_agents(self) -> None:
        for ag in self.model.agents:
            self.org.agents[ag.name] = AgentState(ag.name, ag.type,
                                                  self.model.agent_possesses(ag),
                                                  self.model.agent_has(ag))

    def remove_agent(self, name: str) -> StepResult:
        self.agent(name)
        res = self._begin()
        orphans = [a.goal for a in self.assignments_of(name)]
        for a in self.assignments_of(name):
            self.org.discard(a)
        del self.org.agents[name]
        res.messages.append(f"agent {name} left" + (f"; unassigned: {', '.join(orphans)}"
                                                    if orphans else ""))
        self._reorganize(orphans, res)
        return res

    def pick_role(self, agent: str, goal: str, role: str | None) -> tuple[str, Score]:
        inst = self.instances[goal]
        roles = [r.name for r in self.model.roles_achieving(inst.spec)]
        if role is not None:
            if role not in self.model.role_index:
                raise Refused(f"no role {role}")
            if role not in roles:
                raise Refused(f"role {role} does not achieve {inst.spec}")
            roles = [role]
        if not roles:
            raise Refused(f"no role achieves {inst.spec}")
        from gmodsctl.czm.scalar import EvalError

        best: tuple[str, Score] | None = None
        reasons = []
        for r in roles:
            try:
                s = self.score(agent, r, goal)
            except EvalError as err:
                reasons.append(f"{r}: {err}")
                continue
            reasons.append(f"{r}: {s.reason}")
            if s.value > 0 and (best is None or s.value > best[1].value):
                best = (r, s)
        if best is None:
            raise Refused(f"invalid assignment of {agent} to {goal}: goodness is 0 "
                          f"({'; '.join(reasons)})")
        return best

    def assign(self, agent: str, goal: str, role: str | None = None) -> StepResult:
        self.agent(agent)
        inst = self.get(goal)
        if inst.state is not State.ACTIVE:
            raise Refused(f"{goal} is {inst.state}, not active")
        if inst.children:
            raise Refused(f"{goal} is not a leaf goal; assign its leaves")
        if any(a.agent == agent for a in self.assigned_to(goal)):
            raise Refused(f"{agent} is already assigned to {goal}")
        r, s = self.pick_role(agent, goal, role)
        res = self._begin()
        self.org.add(Assignment(agent, r, goal))
        res.notified.append((agent, goal))
        res.messages.append(f"{agent} assigned to {goal} as {r} (goodness {s.value:.4g})")
        return res

    def unassign(self, agent: str, goal: str) -> StepResult:
        found = [a for a in self.assigned_to(goal) if a.agent == agent]
        if not found:
            raise Refused(f"{agent} is not assigned to {goal}")
        res = self._begin()
        self.org.discard(found[0])
        res.notified.append((agent, goal))
        left = self.assigned_to(goal)
        res.messages.append(f"{agent} unassigned from {goal}" +
                            ("" if left else f"; {goal} is now unassigned"))
        return res

    def _check_value(self, kind: str, key: str, value: float) -> None:
        """A possesses score in [0, 1], an attribute value in its kind's range; both finite
        (``set`` and ``add agent`` alike)."""
        if kind == "possesses":
            if key not in self.model.capability_names:
                raise Refused(f"no capability {key}")
            if not 0.0 <= value <= 1.0:
                raise Refused(f"a possesses score must lie in [0, 1], not {value:g}")
        else:
            attr = self.model.attribute_index.get(key)
            if attr is None:
                raise Refused(f"no attribute {key}")
            if not attr.in_range(value):
                raise Refused(f"{value:g} is outside the range of {attr.kind} attribute {key}"
                              + ("" if math.isfinite(value) else " (not a finite number)"))

    def set_value(self, agent: str, kind: str, key: str, value: float) -> StepResult:
        a = self.agent(agent)
        self._check_value(kind, key, value)
        target = a.possesses if kind == "possesses" else a.has
        res = self._begin()
        target[key] = value
        res.messages.append(f"{agent} {kind} {key} = {value:g}")
        from gmodsctl.czm.scalar import EvalError

        invalid = []
        for x in self.assignments_of(agent):
            try:
                ok = self.score(agent, x.role, x.goal).value > 0
            except EvalError:
                ok = False
            if not ok:
                invalid.append(x)
        for x in invalid:
            self.org.discard(x)
            res.notified.append((agent, x.goal))
            res.messages.append(f"{agent} can no longer play {x.role} for {x.goal} "
                                "(goodness 0): unassigned")
        self._reorganize([x.goal for x in invalid], res)
        return res

    def allocate(self, algorithm: str, seed: int | None = None,
                 goals: list[str] | None = None) -> StepResult:
        from gmodsctl.allocate import ALGORITHMS  # startup: numpy only when allocating

        if algorithm not in ALGORITHMS:
            raise Refused(f"unknown algorithm '{algorithm}' (choose from "
                          f"{', '.join(ALGORITHMS)})")
        res = self._begin()
        self._allocate_into(algorithm, seed if seed is not None else self.seed, goals, res)
        return res

    def unassigned_leaves(self) -> list[str]:
        assigned = {g for g, xs in self.org.by_goal.items() if xs}
        return [i.id for i in self.instances.values()
                if i.state is State.ACTIVE and not i.children and i.id not in assigned
                and self.model.roles_achieving(i.spec)]

    def problem(self, goals: list[str] | None = None, policy: str | None = None) -> Problem:
        """The allocation problem of the current state (scorer loaded with the current
        assignments): the unassigned active leaves, or ``goals``."""
        from gmodsctl.allocate import policy as named_policy
        from gmodsctl.czm.scoring import Scorer

        todo = [g for g in (goals if goals is not None else self.unassigned_leaves())
                if g in self.instances and self.instances[g].state is State.ACTIVE]
        scorer = Scorer(self.model)
        for a in self.org.agents.values():
            scorer.agent(a.name, a.possesses, a.has)
        for x in self.org.assignments:
            if x.agent in scorer.ledgers:
                scorer.add(x.agent, x.role, self.view(self.instances[x.goal]))
        # Eq. 4.29's relay tasks: the spec goal the model marks @omacs("relay") (model
        # data, not a name the runtime knows; docs/allocation.md)
        secondary = next((g.name for g in self.model.goals
                          if meta_get(g.meta, "omacs") == "relay"), None)
        from gmodsctl.allocate import Problem

        return Problem(
            goals=todo, views={g: self.view(self.instances[g]) for g in todo},
            agents=list(self.org.agents),
            roles_for=lambda g: [r.name for r in self.model.roles_achieving(
                self.instances[g].spec)],
            scorer=scorer, policy=named_policy(policy) if policy else None,
            secondary_spec=secondary)

    def _allocate_into(self, algorithm: str, seed: int, goals: list[str] | None,
                       res: StepResult) -> None:
        problem = self.problem(goals)
        try:
            from gmodsctl.allocate import allocate

            proposals = allocate(algorithm, problem, seed)
        except ValueError as err:
            raise Refused(str(err)) from None
        for p in proposals:
            self.org.add(Assignment(p.agent, p.role, p.goal))
            res.notified.append((p.agent, p.goal))
            res.messages.append(
                f"{p.agent} assigned to {p.goal} as {p.role} (goodness {p.goodness:.4g}, "
                f"{algorithm})")
        res.messages.extend(problem.notes)
        left = [g for g in problem.goals if not self.assigned_to(g)]
        if left:
            res.messages.append(f"no valid assignment for: {', '.join(left)}")

    def _reorganize(self, goals: list[str], res: StepResult) -> None:
        """§5.2.2: goals whose agent left or can no longer play its role are reassigned
        by the configured algorithm (``reorganize with ALG``; off with ``reorganize off``)."""
        goals = [g for g in goals if not self.assigned_to(g)]
        if goals and self.reorganize:
            self._allocate_into(self.reorganize, self.seed, goals, res)

    # ---- hooks from the goal engine -------------------------------------------------------
    def _on_final(self, inst: Instance) -> None:
        ended = self.assigned_to(inst.id)
        if not ended:
            return
        for a in ended:
            self.org.discard(a)
        for a in ended:
            self._result.notified.append((a.agent, inst.id))

    def _before_settle(self, inst: Instance, state: State) -> None:
        """Table 2.2 *Gains*: achieving a goal in a role with ``gains`` updates the agent."""
        if state is not State.ACHIEVED:
            return
        for a in self.assigned_to(inst.id):
            role: Role = self.model.role_index[a.role]
            agent = self.org.agents.get(a.agent)
            if agent is None:
                continue
            for gain in role.gains:
                if gain.when is not None:
                    from gmodsctl.czm.scalar import Env, EvalError, evaluate

                    env = Env(self.model, {**agent.possesses, **agent.has}, self.view(inst),
                              dict(role.contains), [])
                    try:
                        if evaluate(gain.when, env) is not True:
                            continue
                    except EvalError:
                        continue
                target = agent.possesses if gain.name in self.model.capability_names \
                    else agent.has
                target[gain.name] = gain.value
