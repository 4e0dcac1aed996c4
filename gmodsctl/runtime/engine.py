"""The instance-model interpreter: goal operations (§3.2.2, §5.1, §5.3.2).

Every operation validates completely before it changes anything, so a refused operation
leaves the state exactly as it was (:class:`Refused` carries the reason). Parameter values
are computed by :mod:`gmodsctl.semantics.rules`, the definition the verifier also uses.
"""

from __future__ import annotations

import gc
from collections.abc import Iterable, Mapping
from typing import Any

from gmodsctl.model import Model, Trigger
from gmodsctl.runtime.instance import Instance, State
from gmodsctl.runtime.organization import Org, OrgMixin
from gmodsctl.runtime.results import Refused as Refused
from gmodsctl.runtime.results import StepResult as StepResult
from gmodsctl.runtime.static import facts_of, read_model
from gmodsctl.runtime.values import CONCRETE, ValueDomain
from gmodsctl.semantics import rules
from gmodsctl.semantics.algebra import PY, Algebra
from gmodsctl.semantics.readings import CORRECTED, Semantics


class GoalEngine:
    """Goal-side state and operations. :class:`Engine` adds the organization."""

    def __init__(self, model: Model, semantics: Semantics = CORRECTED,
                 lenient: bool = False) -> None:
        if model.root is None:
            raise Refused("the model has no goals")
        model = read_model(model, semantics)      # D10, under gmods-2.1.02 only
        self.model = model
        self.sem = semantics
        self.lenient = lenient
        self.facts = facts_of(model)
        self.instances: dict[str, Instance] = {}
        self.by_spec: dict[str, list[Instance]] = {}
        self.counters: dict[str, int] = {}
        self.root: Instance | None = None
        self.live_count: dict[tuple[int, str], int] = {}
        self.triggered: dict[str, Instance] = {}
        self.unblock = False
        """Something a waiting instance may wait for has ended since the last activation
        (a counted spec's instance became final): only then are waiting instances
        re-evaluated (issue 24: each operation rescanned every waiting instance)."""
        self.live_by_spec: dict[str, dict[int, Instance]] = {}
        """Live instances per spec, in creation order: negative triggers look only at
        these (issue 24: they scanned every instance their target ever had)."""
        self.removal_keys: dict[str, str] = {
            t.target: t.keys[0] for t in model.triggers if not t.positive and t.keys}
        """Per spec a negative trigger removes from, the key its live instances are indexed
        by (the first key of one such trigger)."""
        self.by_value: dict[tuple[str, str], dict[int, Instance]] = {}
        """(spec, value of its removal key) -> candidate instances: every live instance
        with that value is there (entries whose value has changed since, or that ended,
        are dropped when met). Concrete values only (the BMC does not remove)."""
        self.and_waiting: dict[str, dict[int, Instance]] = {}
        """D6 (gmods-2.1.02): AND instances whose own children are final, waiting for
        other instances of their child specs."""
        self.fresh_counter = 0
        self.symbolic_fresh = 0
        self._result = StepResult()
        self.alg: Algebra[Any, Any] = PY
        """PY here; the BMC runs this same engine with verifier.z3api.Z3Algebra."""
        self.values: ValueDomain = CONCRETE
        """How values are made and checked (runtime/values.py): concrete strings here; the
        verifier's bounded model checker plugs in z3 terms, and the same rules run."""

    # ---- helpers ------------------------------------------------------------------------
    def fork(self) -> Any:
        """An independent copy of the goal state (the bounded model checker extends each
        prefix of its search once instead of replaying it). Parameter values are shared:
        strings or immutable z3 terms. The organization is not copied (a fresh one)."""
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        twin: dict[int, Instance] = {}
        new.instances = {}
        for i in self.instances.values():          # parents come before their children
            c = i.twin(twin[id(i.parent)] if i.parent is not None else None)
            twin[id(i)] = c
            new.instances[c.id] = c
        for i in self.instances.values():
            twin[id(i)].children = [twin[id(x)] for x in i.children]
        new.by_spec = {k: [twin[id(x)] for x in v] for k, v in self.by_spec.items()}
        new.counters = dict(self.counters)
        new.root = twin[id(self.root)] if self.root is not None else None
        new.live_count = {(id(twin[k[0]]) if k[0] in twin else k[0], k[1]): v
                          for k, v in self.live_count.items()}
        new.triggered = {k: twin[id(x)] for k, x in self.triggered.items()}
        new.live_by_spec = {k: {q: twin[id(x)] for q, x in v.items()}
                            for k, v in self.live_by_spec.items()}
        new.by_value = {k: {q: twin[id(x)] for q, x in v.items() if id(x) in twin}
                        for k, v in self.by_value.items()}
        new.and_waiting = {k: {q: twin[id(x)] for q, x in v.items()}
                           for k, v in self.and_waiting.items()}
        new._result = StepResult()
        if "org" in self.__dict__:
            new.org = Org()  # type: ignore[attr-defined]
        return new

    def get(self, ref: str) -> Instance:
        inst = self.instances.get(ref)
        if inst is None:
            raise Refused(f"no instance {ref}")
        return inst

    def _fresh(self) -> str:
        if self.sem.null_missing:
            return "null"           # the GMoDS 2.1.02 runtime's value of a missing key
        self.fresh_counter += 1
        return f"?fresh{self.fresh_counter}"

    def _check_domains(self, spec: str, values: Mapping[str, str]) -> None:
        why = self.values.check(self.model, spec, values)
        if why is not None:
            raise Refused(why)

    def _check_created(self, spec: str, above: Mapping[str, str], trig: Mapping[str, str]
                       ) -> None:
        """The values an instance of ``spec`` and its untriggered descendants would get
        (Function 5.11, through the reading's own rule) satisfy their keys' domains and
        types: an untyped parent key feeding a typed child key is checked here, at the
        trigger that creates the child (issue 26), before anything changes."""
        stack: list[tuple[str, Mapping[str, str], Mapping[str, str]]] = [
            (spec, above, trig)]
        while stack:
            name, above, given = stack.pop()
            if name not in self.model.checked_subtrees:
                continue
            values: dict[str, str] = {}
            for k in self.model.goal(name).keys:
                pv = above.get(k)
                v = rules.created_value(self.alg, self.sem, trig_has=k in given,
                                        trig=given.get(k), parent_has=pv is not None,
                                        parent=pv, fresh=None)
                if v is not None:
                    values[k] = v
            self._check_domains(name, values)
            stack.extend((c, values, {}) for c in self.facts.untriggered_children[name])

    def _index_value(self, inst: Instance) -> None:
        key = self.removal_keys.get(inst.spec)
        if key is None or self.values.symbolic or key not in inst.values:
            return
        self.by_value.setdefault((inst.spec, inst.values[key]), {})[inst.seq] = inst

    def _count(self, inst: Instance, delta: int) -> None:
        if inst.spec not in self.facts.counted_specs:
            return
        if delta < 0:
            self.unblock = True
        node: Instance | None = inst
        while node is not None:
            key = (id(node), inst.spec)
            self.live_count[key] = self.live_count.get(key, 0) + delta
            node = node.parent

    # ---- instantiation ----------------------------------------------------------------------
    def _new(self, spec: str, parent: Instance | None, trig: dict[str, str],
             trigger: str) -> Instance:
        """Create an instance and, recursively, its untriggered children (§3.2.2), then
        hold back every instance of the new block that a `precedes` source created later
        in the same block blocks (the block appears at once: declaration order must not
        decide whether `A precedes B` holds)."""
        block: list[Instance] = []
        inst = self._new_one(spec, parent, trig, trigger, block)
        for node in block if self.facts.blockers and len(block) > 1 else ():
            if node.state is State.ACTIVE and self._blocked(node):
                node.state = State.TRIGGERED
                self.triggered[node.id] = node
                self._result.states[node.id] = node.state
        return inst

    def _new_one(self, spec: str, parent: Instance | None, trig: dict[str, str],
                 trigger: str, block: list[Instance]) -> Instance:
        g = self.model.goal(spec)
        values: dict[str, str] = {}
        for k in g.keys:
            parent_value = parent.values.get(k) if parent is not None else None
            fresh = None
            if self.values.symbolic:  # named by its place on the path: equal paths, equal terms
                self.symbolic_fresh += 1
                fresh = self.values.fresh(spec, k, self.symbolic_fresh)
            v = rules.created_value(self.alg, self.sem, trig_has=k in trig, trig=trig.get(k),
                                    parent_has=parent_value is not None, parent=parent_value,
                                    fresh=fresh)
            values[k] = v if v is not None else self._fresh()
        n = self.counters.get(spec, 0) + 1
        self.counters[spec] = n
        if parent is not None and not parent.live:
            state = State.OBVIATED
        elif parent is not None and parent.state is State.TRIGGERED:
            state = State.TRIGGERED
        else:
            state = State.ACTIVE
        inst = Instance(f"{spec}[{n}]", spec, parent, state, values, dict(values), dict(trig),
                        trigger, seq=len(self.instances))
        self.instances[inst.id] = inst
        block.append(inst)
        self.by_spec.setdefault(spec, []).append(inst)
        if inst.live:
            self.live_by_spec.setdefault(spec, {})[inst.seq] = inst
            self._index_value(inst)
        if parent is not None:
            parent.children.append(inst)
            if inst.live:
                parent.live_kids += 1
        else:
            self.root = inst
        if inst.live:
            self._count(inst, +1)
            if state is State.ACTIVE and self.sem.preceded_start_triggered and \
                    spec in self.facts.blockers:
                inst.state = State.TRIGGERED     # D5: held until the next re-evaluation
                self.unblock = True
            elif state is State.ACTIVE and self._blocked(inst):
                inst.state = State.TRIGGERED
            if inst.state is State.TRIGGERED:
                self.triggered[inst.id] = inst
        self._result.created.append(inst.id)
        self._result.states[inst.id] = inst.state
        for child in self.facts.untriggered_children[spec]:
            self._new_one(child, inst, {}, "parent", block)
        return inst

    def _blocked(self, inst: Instance) -> bool:
        """Waiting on a waiting parent, or on `precedes` (§3.2: A precedes B)."""
        if inst.parent is not None and inst.parent.state is State.TRIGGERED:
            return True
        for _, cca, specs in self.facts.blockers.get(inst.spec, ()):
            scope = next((a for a in inst.ancestors_or_self() if a.spec == cca), None)
            if scope is None:
                continue
            if any(self.live_count.get((id(scope), s), 0) > 0 for s in specs):
                return True
        return False

    def _activate(self) -> None:
        """Re-evaluate waiting instances after a state change, to a fixpoint. A waiting
        instance waits for its parent (which leaves TRIGGERED only here) or for the live
        instances of `precedes` sources in its scope to end (:meth:`_count` notes it):
        with neither, nothing can have changed."""
        if not self.unblock:
            return
        self.unblock = False
        changed = True
        while changed and self.triggered:
            changed = False
            for inst in list(self.triggered.values()):
                if inst.state is State.TRIGGERED and not self._blocked(inst):
                    inst.state = State.ACTIVE
                    del self.triggered[inst.id]
                    self._result.states[inst.id] = State.ACTIVE
                    changed = True

    # ---- completion -------------------------------------------------------------------------
    def _finish(self, inst: Instance, state: State, only_self: bool = False) -> None:
        """Make ``inst`` final; its live subtree becomes obviated (removed, for a removal;
        ``only_self``: left live, the GMoDS 2.1.02 runtime's D1); then evaluate its
        parent (AND/OR) upwards."""
        below = State.REMOVED if state is State.REMOVED else State.OBVIATED
        for node in [inst] if only_self else inst.subtree():
            if not node.live:
                continue
            node.state = state if node is inst else below
            up = node.parent
            if up is not None:
                up.live_kids -= 1
                if node.state is State.FAILED:
                    up.failed_kids += 1
                elif node.state is State.ACHIEVED:
                    up.achieved_kids += 1
            self._result.states[node.id] = node.state
            self.triggered.pop(node.id, None)
            self.live_by_spec[node.spec].pop(node.seq, None)  # live: registered at birth
            self._count(node, -1)
            self._on_final(node)
        parent = inst.parent
        if parent is not None and parent.live:
            verdict = self._verdict(parent)
            if verdict is not None:
                self._finish(parent, verdict)
        if self.sem.and_waits_all and parent is not None and \
                self.and_waiting.get(parent.spec):
            self._release_waiting(parent.spec)

    def _release_waiting(self, spec: str) -> None:
        """D6: AND instances of ``spec`` whose own children are all final wait for every
        instance of the child specs (``and_waiting``); when one ends, they are evaluated
        again."""
        waiting = self.and_waiting.get(spec, {})
        for seq, g in sorted(waiting.items()):          # in creation order
            if not g.live or g.live_kids:
                waiting.pop(seq, None)
                continue
            verdict = self._verdict(g)
            if verdict is not None:
                waiting.pop(seq, None)
                self._finish(g, verdict)

    def _on_final(self, inst: Instance) -> None:
        """Hook for the organization: assignments of a final goal end."""

    def _verdict(self, g: Instance) -> State | None:
        """AND: achieved when no child is live and none failed; failed as soon as one fails.
        OR: achieved as soon as one child is achieved; failed when none is live or
        achieved. (Live descendants that could still trigger children are live children's
        subtrees: the trigger-scope rule keeps sources inside the parent.)"""
        decomposition = self.model.goal(g.spec).decomposition or "and"
        if decomposition == "and":
            if g.failed_kids:
                return State.FAILED
            if g.live_kids:
                return None
            if self.sem.and_waits_all and any(
                    self.live_by_spec.get(c) for c in self.model.goal(g.spec).children):
                # D6: another instance's subtree is live; evaluated again when one ends
                self.and_waiting.setdefault(g.spec, {})[g.seq] = g
                return None
            return State.ACHIEVED
        if g.achieved_kids:
            return State.ACHIEVED
        if not g.live_kids:
            return State.FAILED
        return None

    def _begin(self) -> StepResult:
        self._result = StepResult()
        return self._result

    # ---- operations -------------------------------------------------------------------------
    def start(self, values: Mapping[str, str]) -> StepResult:
        """Instantiate the root with values for its parameters."""
        if self.root is not None:
            raise Refused("the model is already started")
        root = self.model.root
        assert root is not None
        values = dict(values)
        extra = [k for k in values if k not in root.keys]
        if extra and not self.lenient:
            raise Refused(f"{root.name} has no key {extra[0]!r} (its keys: "
                          f"{', '.join(root.keys) or 'none'})")
        missing = [k for k in root.keys if k not in values]
        if missing:
            raise Refused(f"start needs a value for {root.name}.{missing[0]}")
        values = {k: v for k, v in values.items() if k in root.keys}
        self._check_domains(root.name, values)
        if self.model.checked_subtrees and not self.values.symbolic:
            for child in self.facts.untriggered_children[root.name]:
                self._check_created(child, values, {})
        res = self._begin()
        self._new(root.name, None, values, "start")
        if extra:
            res.messages.append(f"ignored keys not in {root.name}: {', '.join(extra)}")
        return res

    def _started(self) -> Instance:
        if self.root is None:
            raise Refused("the model is not started (use `start`)")
        return self.root

    def event(self, name: str, values: Mapping[str, str], by: str) -> StepResult:
        """An event raised by an active instance fires every trigger of that name whose
        source is spec(by) (Def. 3.2): every check runs before anything changes."""
        self._started()
        raiser = src = self.get(by)
        if src.state is not State.ACTIVE:
            raise Refused(f"{by} is {src.state}, not active: only active goals raise events")
        if self.sem.descendant_raises and not self.facts.triggers_for(name, src.spec):
            # D8: the nearest ancestor that is a source of the event raises it
            src = next((a for a in src.ancestors_or_self()
                        if self.facts.triggers_for(name, a.spec)), src)
        triggers = self._event_triggers(name, src)
        vals = self._event_values(name, src, values)
        taken = {id(t): self.model.taken_keys(t) for t in triggers}
        for t in triggers:
            if t.positive:
                self._check_domains(t.target, {k: vals[k] for k in taken[id(t)]})
        plans = [self._plan_creation(t, src, by, {k: vals[k] for k in taken[id(t)]})
                 for t in triggers if t.positive]
        if self.model.checked_subtrees and not self.values.symbolic:
            for target, parent, tvals in plans:
                self._check_created(target, parent.values, tvals)
        removals = [inst for t in triggers if not t.positive and not self.values.symbolic
                    for inst in self._plan_removals(t, src, vals)]
        res = self._begin()
        for target, parent, tvals in plans:
            self._new(target, parent, tvals, name)
        for inst in removals:
            if inst.live:
                self._finish(inst, State.REMOVED)
        if not plans and not removals:
            res.messages.append(f"event '{name}' removed nothing")
        if raiser is not src:
            res.messages.append(f"raised for {src.id}, the nearest source of '{name}' "
                                f"above {raiser.id} (D8)")
        if self.sem.crash_notes and src.parent is None:
            res.messages.append("the GMoDS 2.1.02 runtime throws on an event raised by the "
                                "root (D9); gmodsctl runs it as the corrected reading does")
        self._settled_only_activate()
        return res

    def _settled_only_activate(self) -> None:
        """After an operation that is not an achieve or fail: waiting instances are
        re-evaluated, except under D4 (the runtime waits for the next achieve/fail)."""
        if not self.sem.precedes_on_settle:
            self._activate()

    def _event_triggers(self, name: str, src: Instance) -> list[Trigger]:
        triggers = self.facts.triggers_for(name, src.spec)
        if not triggers:
            declared = sorted({t.event for t in self.model.triggers_from.get(src.spec, ())})
            raise Refused(f"no trigger of event '{name}' from {src.spec} (its events: "
                          f"{', '.join(declared) or 'none'})")
        return list(triggers)

    def _event_values(self, name: str, src: Instance, values: Mapping[str, str]
                      ) -> dict[str, str]:
        """The event's values: every key of the event present; no other (unless lenient)."""
        out = dict(values)
        keys = self.model.event_keys(name, src.spec)
        missing = [k for k in keys if k not in out]
        if missing and self.sem.partial_event_keys:
            out.update((k, "null") for k in missing)    # D11: the runtime's null
        elif missing:
            raise Refused(f"event '{name}' needs a value for '{missing[0]}' "
                          f"(keys: {', '.join(keys)})")
        extra = [k for k in out if k not in keys]
        if extra and not self.lenient:
            raise Refused(f"event '{name}' has no key '{extra[0]}' "
                          f"(keys: {', '.join(keys) or 'none'})")
        return out

    def _plan_creation(self, t: Trigger, src: Instance, by: str, tvals: dict[str, str]
                       ) -> tuple[str, Instance, dict[str, str]]:
        """A positive trigger creates its target under the nearest ancestor of the source
        whose spec is the target's parent (Def. 3.2's scope)."""
        parent_spec = self.model.parent(t.target)
        parent = next((a for a in src.ancestors_or_self() if a.spec == parent_spec), None)
        if parent is None:
            raise Refused(f"trigger '{t.event}': no ancestor of {by} is a {parent_spec} "
                          "(the model breaks the trigger-scope rule)")
        return t.target, parent, tvals

    def _plan_removals(self, t: Trigger, src: Instance, vals: dict[str, str]
                       ) -> list[Instance]:
        """A negative trigger removes the live target instances under the source's and
        target's common ancestor whose values match the event's (Def. 3.2). Candidates
        come from the value index when the trigger carries the indexed key, else from the
        live instances of the target; either way in creation order."""
        tvals = {k: vals[k] for k in t.keys}
        cca = self.model.common_ancestor(t.source, t.target)
        scope = next((a for a in src.ancestors_or_self() if a.spec == cca), None)
        if scope is None:
            return []
        key = self.removal_keys.get(t.target)
        if key is not None and key in tvals and not self.values.symbolic:
            bucket = self.by_value.get((t.target, tvals[key]), {})
            for seq in [q for q, i in bucket.items()
                        if not i.live or i.values.get(key) != tvals[key]]:
                del bucket[seq]      # ended, or its value changed (indexed anew then)
            candidates: Iterable[Instance] = [bucket[q] for q in sorted(bucket)]
        else:
            candidates = self.live_by_spec.get(t.target, {}).values()
        if self.sem.global_removal:      # D7: anywhere, not only in the source's scope
            scope = self._started()
        if self.sem.whole_set_removal:   # D3/D12: the instance's whole parameter set
            return [inst for inst in candidates
                    if inst.live and inst.is_under(scope) and inst.values == vals]
        return [inst for inst in candidates
                if inst.live and inst.is_under(scope)
                and all(inst.values.get(k) == v for k, v in tvals.items())]

    def achieve(self, ref: str) -> StepResult:
        return self._settle(ref, State.ACHIEVED)

    def fail(self, ref: str) -> StepResult:
        return self._settle(ref, State.FAILED)

    def _settle(self, ref: str, state: State) -> StepResult:
        inst = self.get(ref)
        if inst.state is not State.ACTIVE:
            raise Refused(f"{ref} is {inst.state}, not active")
        self._before_settle(inst, state)
        res = self._begin()
        self._finish(inst, state, only_self=self.sem.keep_subtree_live)
        self._activate()
        return res

    def _before_settle(self, inst: Instance, state: State) -> None:
        """Hook for the organization (gains on achievement)."""

    def create(self, spec: str, values: Mapping[str, str], under: str) -> StepResult:
        """Supervisor `create` (§5.1): an instance of a child spec of spec(under). Its
        explicit values play the creating trigger's part; other keys are inherited."""
        self._started()
        parent = self.get(under)
        if spec not in self.model.goal_index:
            raise Refused(f"no spec goal {spec}")
        if self.model.parent(spec) != parent.spec:
            raise Refused(f"{spec} is not a subgoal of {parent.spec} (its parent is "
                          f"{self.model.parent(spec) or 'none'})")
        if not parent.live:
            raise Refused(f"{under} is {parent.state}")
        g = self.model.goal(spec)
        values = dict(values)
        extra = [k for k in values if k not in g.keys]
        if extra and not self.lenient:
            raise Refused(f"{spec} has no key '{extra[0]}' (its keys: "
                          f"{', '.join(g.keys) or 'none'})")
        values = {k: v for k, v in values.items() if k in g.keys}
        for k in g.keys:
            if k not in values and k not in parent.values:
                raise Refused(f"create {spec} needs a value for '{k}' ({under} has none to "
                              "inherit)")
        self._check_domains(spec, values)
        if self.model.checked_subtrees and not self.values.symbolic:
            self._check_created(spec, parent.values, values)   # what it inherits, too
        res = self._begin()
        self._new(spec, parent, values, "create")
        self._settled_only_activate()
        return res

    def remove(self, ref: str) -> StepResult:
        inst = self.get(ref)
        if not inst.live:
            raise Refused(f"{ref} is already {inst.state}")
        if inst.parent is None:
            raise Refused(f"{ref} is the root; achieve or fail it instead")
        res = self._begin()
        self._finish(inst, State.REMOVED)
        self._settled_only_activate()
        return res

    def modify(self, ref: str, values: Mapping[str, str]) -> StepResult:
        """Goal modification (Def. 5.8, Eqs. 5.6 and 5.7). Changes no state and causes no
        reassignment; reports the changed instances and the affected active leaves."""
        inst = self.get(ref)
        if not inst.live and not self.sem.modify_final:     # D2 allows it
            raise Refused(f"{ref} is {inst.state}: a final goal cannot be modified")
        values = dict(values)
        unknown = [k for k in values if k not in inst.values]
        if unknown and not (self.lenient or self.sem.modify_adds_keys):
            raise Refused(f"{ref} has no key '{unknown[0]}' (its keys: "
                          f"{', '.join(inst.values) or 'none'}; Def. 5.8)")
        self._check_domains(inst.spec, {k: v for k, v in values.items() if k in inst.values})
        res = self._begin()
        if unknown and self.lenient and not self.sem.modify_adds_keys:
            res.messages.append(f"ignored keys {ref} does not have: {', '.join(unknown)} "
                                "(Fig. 5.24, --lenient)")
        undo = self._checkpoint(inst) if inst.spec in self.model.checked_subtrees and \
            not self.values.symbolic else None
        was_enabled = gc.isenabled()
        gc.disable()  # propagation allocates only acyclic dicts; a collection would scan
        try:          # the whole state and make a modify cost more than its subtree
            self._apply_modification(inst, values, res)
        finally:
            if was_enabled:
                gc.enable()
        if undo is not None:
            self._check_propagated(res, undo)
        if self.removal_keys and not self.values.symbolic:
            instances, keys = self.instances, self.removal_keys
            for iid, changed in res.changed.items():
                node = instances[iid]
                if keys.get(node.spec) in changed:
                    self._index_value(node)
        return res

    def _checkpoint(self, inst: Instance) -> list[tuple[Instance, dict[str, str],
                                                       dict[str, str], dict[str, str]]]:
        """The subtree's value slots, to put back if a propagated value is refused."""
        out = []
        stack = [inst]
        while stack:
            node = stack.pop()
            out.append((node, dict(node.values), dict(node.mod), node.init))
            stack.extend(node.children)
        return out

    def _check_propagated(self, res: StepResult, undo: list[tuple[
            Instance, dict[str, str], dict[str, str], dict[str, str]]]) -> None:
        """Eq. 5.7 copies a modified value down to descendants whose keys may be typed:
        each copy must be a value of the receiving key (issue 26); else nothing changed."""
        for iid, changed in res.changed.items():
            spec = self.instances[iid].spec
            why = self.values.check(self.model, spec, changed)
            if why is not None:
                for node, values, mod, init in undo:
                    node.values.clear()
                    node.values.update(values)
                    node.mod.clear()
                    node.mod.update(mod)
                    node.init = init
                raise Refused(f"{why} (copied to {iid} by Eq. 5.7)")

    def _apply_modification(self, g1: Instance, p: dict[str, str], res: StepResult) -> None:
        alg, sem = self.alg, self.sem
        grand = g1.parent
        waves: dict[str, rules.Wave[str | None, bool]] = {}
        changed_here: dict[str, str] = {}
        for k in sorted(set(p) | set(g1.values)):
            has = k in g1.values
            applies = rules.modify_applies(alg, sem, has=has, in_p=k in p)
            m = rules.modify_self(alg, sem, applies=applies, new=p.get(k), has=has,
                                  value=g1.values.get(k), mod_has=k in g1.mod,
                                  mod=g1.mod.get(k), init=g1.init.get(k))
            if applies:
                assert m.value is not None
                g1.values[k] = m.value
                if m.mod_has and m.mod is not None:
                    g1.mod[k] = m.mod
                if m.init is not None:
                    g1.init = {**g1.init, k: m.init}   # forks share init (copy on write)
                changed_here[k] = m.value
            grand_value = grand.values.get(k) if grand is not None else None
            waves[k] = rules.origin_wave(alg, applies=applies, new=p.get(k), has=m.has,
                                         value=g1.values.get(k),
                                         grand_has=grand_value is not None,
                                         grand_value=grand_value)
        if changed_here:
            res.changed[g1.id] = changed_here
            res.explicit.update((g1.id, k) for k in changed_here)
        if changed_here and not g1.children and g1.state is State.ACTIVE:
            res.affected.append(g1.id)
        if sem.propagation == "recursive" and sem.require_parent_key and \
                sem.respect_trigger_keys and not sem.mod_on_propagation and self.fast_path:
            self._propagate_corrected(g1, {k: g1.values[k] for k in changed_here}, res)
        else:
            self._propagate_generic(g1, waves, res)
            instances, active = self.instances, State.ACTIVE
            res.affected.extend(iid for iid in res.changed if iid != g1.id and
                                not instances[iid].children and instances[iid].state is active)


    fast_path = True
    """Use the specialised corrected-reading propagation (bound to the generic rules by
    tests/runtime/test_differential.py, and run by the bounded model checker on symbolic
    values, so `verify` checks the code `run` executes); False forces the generic rule
    functions."""

    def _propagate_generic(self, g1: Instance,
                           waves: dict[str, rules.Wave[str | None, bool]],
                           res: StepResult) -> None:
        """Eq. 5.7 through :func:`rules.propagate`, edge by edge (every reading)."""
        alg, sem = self.alg, self.sem
        prune = sem.propagation in ("recursive", "children") and sem.require_parent_key
        stack = [(c, waves) for c in reversed(g1.children)]
        while stack:
            node, incoming = stack.pop()
            out: dict[str, rules.Wave[str | None, bool]] = {}
            keys_changed: dict[str, str] = {}
            for k, wave in incoming.items():
                has = k in node.values
                changed, value, nxt = rules.propagate(alg, sem, wave, has=has,
                                                      trig_has=k in node.trig,
                                                      value=node.values.get(k))
                if changed and value is not None:
                    node.values[k] = value
                    keys_changed[k] = value
                    if k in node.trig or k in node.mod:
                        res.explicit.add((node.id, k))
                    if sem.mod_on_propagation:
                        mh, mv = rules.propagated_mod(alg, sem, changed=changed, value=value,
                                                      mod_has=k in node.mod,
                                                      mod=node.mod.get(k))
                        if mh and mv is not None:
                            node.mod[k] = mv
                if not prune or changed:
                    out[k] = nxt
            if keys_changed:
                res.changed[node.id] = keys_changed
            if out:
                stack.extend((c, out) for c in reversed(node.children))

    def _propagate_corrected(self, g1: Instance, changed: dict[str, str],
                             res: StepResult) -> None:
        """Eq. 5.7, corrected reading, specialised for speed: a child takes the new value
        of a key it has and its creating trigger did not supply, and the recursion goes on
        only below children that changed. Equal to :func:`rules.propagate` under
        ``corrected`` (differential property test)."""
        if not changed:
            return
        out_changed = res.changed
        explicit = res.explicit
        affected, active = res.affected, State.ACTIVE
        stack = [(c, changed) for c in reversed(g1.children)]
        pop, push = stack.pop, stack.extend
        while stack:
            node, incoming = pop()
            values, trig = node.values, node.trig
            if len(incoming) == 1:
                (k, v), = incoming.items()
                if k not in values or k in trig:
                    continue
                values[k] = v
                out = incoming
            else:
                out = {k: v for k, v in incoming.items() if k in values and k not in trig}
                if not out:
                    continue
                values.update(out)
            out_changed[node.id] = out
            if node.mod:
                explicit.update((node.id, k) for k in out if k in node.mod)
            if node.children:
                push((c, out) for c in reversed(node.children))
            elif node.state is active:
                affected.append(node.id)

class Engine(OrgMixin, GoalEngine):
    """The whole runtime: goals and organization. One instance per run or session."""

    def __init__(self, model: Model, semantics: Semantics = CORRECTED, lenient: bool = False,
                 reorganize: str | None = "greedy", seed: int = 0, agents: bool = True
                 ) -> None:
        """``agents=False``: without the model's agents (the bounded model checker's
        operations never assign)."""
        GoalEngine.__init__(self, model, semantics, lenient)
        self.org = Org()
        self.reorganize = reorganize
        self.seed = seed
        if agents:
            self.load_agents()

    def modify(self, ref: str, values: Mapping[str, str]) -> StepResult:
        """Eqs. 5.6/5.7, then the agents assigned to the affected leaves are notified
        (Figs. 5.27, 5.30)."""
        res = GoalEngine.modify(self, ref, values)
        by_goal = self.org.by_goal
        for leaf in res.affected:
            for a in by_goal.get(leaf, ()):
                res.notified.append((a.agent, leaf))
        return res

    def snapshot(self) -> tuple[object, ...]:
        """A comparable picture of the whole state (tests: refused ops change nothing)."""
        insts = tuple((i.id, i.spec, i.state.value, tuple(sorted(i.values.items())),
                       tuple(sorted(i.init.items())), tuple(sorted(i.trig.items())),
                       tuple(sorted(i.mod.items())), i.parent.id if i.parent else None,
                       tuple(c.id for c in i.children)) for i in self.instances.values())
        agents = tuple((a.name, a.type, tuple(sorted(a.possesses.items())),
                        tuple(sorted(a.has.items()))) for a in self.org.agents.values())
        return (insts, tuple(sorted(self.counters.items())), agents,
                tuple(self.org.assignments), tuple(sorted(self.triggered)),
                tuple(sorted((k[1], v) for k, v in self.live_count.items())),
                self.reorganize, self.fresh_counter)

