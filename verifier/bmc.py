"""Bounded model checking: every trace of up to ``depth`` operations over at most
``instances`` instances per spec goal, run by *the interpreter itself* with symbolic
values (the engine evaluates the shared rules on z3 terms), searched for a state where
z3 can choose values that violate C5.2-C5.5.

Operation shapes are concrete (which operation, on which instance, which keys); values
are symbolic, so one shape stands for every choice of values. Iterative deepening finds
a counterexample with the fewest operations; within that depth, shapes that create fewer
instances come first.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gmodsctl.model import Model
from gmodsctl.runtime.constraints import constraint_terms, neighbourhood
from gmodsctl.runtime.engine import Engine, Refused
from gmodsctl.semantics.readings import Semantics
from gmodsctl.trace import ops as T
from gmodsctl.trace.printer import op_text
from gmodsctl.trace.run import apply
from verifier.z3api import Prover, Verdict, Z3Algebra, canonical_names


@dataclass
class Step:
    """One operation of a shape; ``values`` maps keys to symbolic inputs."""

    kind: str
    target: str = ""
    spec: str = ""
    event: str = ""
    keys: tuple[str, ...] = ()
    creates: int = 0


@dataclass
class Counterexample:
    steps: list[Step]
    inputs: list[tuple[int, str, Any]]        # (step index, key, symbolic input)
    names: dict[int, str]                     # input position -> v1, v2, ...
    constraint: str
    instance: str
    key: str
    semantics: str
    focus: str | None = None
    """The focus key of the pass that found it."""

    def ops(self) -> list[T.Op]:
        vals: dict[tuple[int, str], str] = {}
        for pos, (i, k, _) in enumerate(self.inputs):
            vals[(i, k)] = self.names.get(pos, "v0")
        out: list[T.Op] = []
        for i, s in enumerate(self.steps):
            kv = tuple((k, vals[(i, k)]) for k in s.keys)
            out.append(_op(s, kv))
        return out

    def trace_text(self, model_path: str, depth: int) -> str:
        lines = [f"// counterexample found by gmodsctl verify (bounded model checking, "
                 f"{len(self.steps)} operations, depth bound {depth})",
                 f"// violates {self.constraint} at {self.instance}.{self.key} under "
                 f"semantics {self.semantics}",
                 f'model "{model_path}"', f"semantics {self.semantics}"]
        lines += [op_text(op) for op in self.ops()]
        lines.append("expect constraints hold")
        return "\n".join(lines) + "\n"


def _op(s: Step, kv: tuple[tuple[str, str], ...]) -> T.Op:
    if s.kind == "start":
        return T.Start(kv)
    if s.kind == "event":
        return T.Event(s.event, kv, s.target)
    if s.kind == "create":
        return T.Create(s.spec, kv, s.target)
    if s.kind == "modify":
        return T.Modify(s.target, kv)
    return T.Achieve(s.target)


class Symbolic:
    """The engine's values as z3 terms (gmodsctl/runtime/values.py's extension point):
    a fresh value is named by its place on the path; domains are facts of the inputs
    (State.facts), not refusals."""

    symbolic = True

    def __init__(self, alg: Z3Algebra) -> None:
        self.alg = alg

    def fresh(self, spec: str, key: str, n: int) -> Any:
        return self.alg.const(f"fresh.{spec}.{key}#{n}")

    def check(self, model: Model, spec: str, values: Mapping[str, Any]) -> str | None:
        return None


@dataclass
class State:
    """The symbolic state after a prefix: the engine, its algebra, the inputs so far, the
    instances the last step touched and the domain facts of the inputs."""

    engine: Engine
    alg: Z3Algebra
    inputs: list[tuple[int, str, Any]]
    touched: set[str]
    facts: list[Any]
    activated: bool = False
    """The step made some instance active (an achievement that does not is useless)."""


@dataclass
class BmcReport:
    counterexample: Counterexample | None
    shapes: int
    complete_depth: int
    depth: int
    seconds: float
    timed_out: bool
    unknown: int = 0
    notes: list[str] = field(default_factory=list)
    max_traces: int | None = None
    engine_check: bool = False
    """Run after a successful induction, to check the engine against the rules."""


PARALLEL_FROM = 5_000
"""Traces of one depth after which the next depth's passes run on several processes
(below it, starting processes costs more than it saves)."""


@dataclass
class PassResult:
    found: Counterexample | None
    shapes: int
    out: bool
    unknown: int


_WORKER: dict[str, Bmc] = {}


def _start_pool(b: Bmc, n: int) -> Any:
    """Worker processes, each with a copy of the checker's settings (spawned: z3's state
    is never forked)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    args = (b.m, b.sem, b.prover_timeout_ms, b.depth, b.bound, b.budget, b.max_traces,
            b.label is not None)
    return ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_init_worker, initargs=args)


def _init_worker(m: Model, sem: Semantics, timeout_ms: int, depth: int, bound: int,
                 budget: float, max_traces: int | None, symmetry: bool) -> None:
    _WORKER["bmc"] = Bmc(m, sem, Prover(timeout_ms), depth, bound, budget, max_traces,
                         symmetry)


def _pass_in_worker(task: tuple[str | None, int, int | None, float]) -> PassResult:
    r = _WORKER["bmc"].one_pass(*task)
    if r.found is not None:   # z3 terms do not cross processes; ops() needs none
        r.found.inputs = [(i, k, None) for i, k, _ in r.found.inputs]
    return r


class Bmc:
    def __init__(self, model: Model, sem: Semantics, prover: Prover, depth: int = 6,
                 instances: int = 2, budget_s: float = 30.0,
                 max_traces: int | None = None, symmetry: bool = True,
                 workers: int = 1, whole_modifies: bool = False) -> None:
        self.m = model
        self.whole_modifies = whole_modifies
        """Also modify every key of an instance in one operation (the engine's several-key
        branch)."""
        self.workers = workers
        self.pass_limit: int | None = None
        self.prover_timeout_ms = prover.timeout_ms
        self.sem = sem
        self.prover = prover
        self.depth = depth
        self.bound = instances
        self.budget = budget_s
        self.max_traces = max_traces
        """The budget that does not depend on machine load (``--bmc-traces``); the
        seconds are only an outer safety limit."""
        self.shapes = 0
        self.unknown = 0
        self.seen: dict[str, int] = {}
        self.held: set[tuple[object, ...]] = set()   # local states where everything held
        self.alive: list[Any] = []
        self.term_ids: dict[int, int] = {}
        self.texts: dict[int, tuple[Any, tuple[str, ...]]] = {}
        self.domain_consts: dict[str, Any] = {}
        keys = {k for g in model.goals for k in g.keys}
        self.extra_key = next(f"extra{i}" for i in range(len(keys) + 1)
                              if f"extra{i}" not in keys)
        self.focus: str | None = None
        """The one key this pass modifies and checks (None: all). The rules treat each
        key on its own and no operation of the search lets a value decide which instances
        exist or what state they are in (negative triggers are not generated, domains
        are not modelled), so a violation at key k is reachable by a trace whose
        modifications are all of k: one pass per key covers every trace, with a far
        smaller branching (docs/verifier.md)."""
        self.focus_keys: list[str | None] = [*sorted(keys)] if keys else [None]
        self.label = interchangeable(model) if symmetry else None
        self.same_as: dict[str, str] = {}
        """Focus keys not searched because they are interchangeable with an earlier one."""
        if symmetry and keys:
            classes = key_classes(model)
            self.same_as = {k: c for k, c in classes.items() if k != c}
            self.focus_keys = [k for k in self.focus_keys if k not in self.same_as]
        if sem.modify_adds_keys:
            self.focus_keys.append(self.extra_key)

    # ---- executing a shape ------------------------------------------------------------
    def execute(self, steps: list[Step]) -> State | None:
        """Run a whole shape from the start (counterexample replay, tests)."""
        state: State | None = self.initial()
        for i, s in enumerate(steps):
            if state is None:
                return None
            state = self.extend(state, s, i)
        return state

    def initial(self) -> State:
        alg = Z3Algebra()
        e = Engine(self.m, self.sem, reorganize=None, agents=False)
        e.alg, e.values = alg, Symbolic(alg)
        return State(e, alg, [], set(), [])

    def extend(self, state: State, s: Step, i: int) -> State | None:
        """The state after one more step (a fork: ``state`` is left as it was), or None
        when the engine refuses the step."""
        e, alg = state.engine.fork(), state.alg
        inputs, facts = list(state.inputs), list(state.facts)
        vals = {}
        spec = self._spec_of(s, e)
        for k in s.keys:
            # unique on the path, equal across shapes; the spec in the name fixes the
            # domain fact, so equal names always come with equal facts
            v = alg.const(f"s{i}.{spec or ''}.{k}#0")
            vals[k] = v
            inputs.append((i, k, v))
            dom = self._domain(spec, k)
            if dom:
                facts.append(alg.or_(*[v == self.dom_const(alg, d) for d in dom]))
        try:
            res = apply(e, _op(s, tuple(vals.items())))
        except Refused:
            return None
        st = State(e, alg, inputs, res.touched(), facts)
        st.activated = any(v.value == "active" for v in res.states.values())
        return st

    def _spec_of(self, s: Step, e: Engine) -> str | None:
        if s.kind == "start":
            return self.m.root.name if self.m.root else None
        if s.kind == "create":
            return s.spec
        if s.kind == "event":
            ts = [t for t in self.m.triggers_from.get(e.instances[s.target].spec, ())
                  if t.event == s.event and t.positive]
            return ts[0].target if ts else None
        inst = e.instances.get(s.target)
        return inst.spec if inst else None

    def _domain(self, spec: str | None, key: str) -> tuple[str, ...] | None:
        if spec is None or spec not in self.m.goal_index:
            return None
        p = self.m.goal(spec).param(key)
        return p.domain if p is not None else None

    def dom_const(self, alg: Z3Algebra, d: str) -> Any:
        """One distinct constant of the value sort per domain string."""
        if d not in self.domain_consts:
            self.domain_consts[d] = alg.const(f"dom:{d}")
        return self.domain_consts[d]

    def menu(self, e: Engine) -> Iterator[Step]:
        m = self.m
        if e.root is None:
            root = m.root
            assert root is not None
            yield Step("start", keys=root.keys, creates=1)
            return
        live = [i for i in e.instances.values() if i.live]
        focus = self.focus
        for inst in live:
            for k in inst.values:
                if focus is None or k == focus:
                    yield Step("modify", inst.id, keys=(k,))
        if self.whole_modifies:
            # one modification of every key at once: the engine has its own branch for
            # several keys (issue 28); the rules treat keys one by one, so this adds
            # traces of the engine's code, not of the rules'
            for inst in live:
                if len(inst.values) > 1 and (focus is None or focus in inst.values):
                    yield Step("modify", inst.id, keys=tuple(sorted(inst.values)))
        if self.sem.modify_adds_keys and focus in (None, self.extra_key):
            for inst in live:
                if self.extra_key not in inst.values:
                    yield Step("modify", inst.id, keys=(self.extra_key,))
        for inst in live:
            if inst.state.value != "active":
                continue
            for ev in m.events_from(inst.spec):  # one occurrence fires all its triggers
                fired = m.event_triggers(ev, inst.spec)
                if any(t.positive and len(e.by_spec.get(t.target, ())) < self.bound
                       for t in fired):
                    yield Step("event", inst.id, event=ev, keys=m.event_keys(ev, inst.spec),
                               creates=2 * sum(t.positive for t in fired))
        for inst in live:
            for c in m.children(inst.spec):
                if len(e.by_spec.get(c, ())) < self.bound:
                    yield Step("create", inst.id, spec=c, keys=m.params(c), creates=2)
                    missing = [k for k in m.params(c) if k not in inst.values]
                    if not missing and m.params(c):
                        yield Step("create", inst.id, spec=c, keys=(), creates=2)
        for inst in live:
            if inst.state.value == "active" and not inst.children:
                yield Step("achieve", inst.id)

    def _distinct(self, alg: Z3Algebra) -> list[Any]:
        consts = list(self.domain_consts.values())
        return [alg.distinct(*consts)] if len(consts) > 1 else []

    def violation(self, state: State) -> tuple[list[Any] | None, str, str, str] | None:
        """A satisfiable query in which some constraint fails at a touched instance (None
        for the query when the constraint is false outright)."""
        e = state.engine
        for g in neighbourhood(e.instances, state.touched):
            key = self._local(g)
            if key in self.held:
                continue
            settled = True
            for c, k, holds in constraint_terms(self.m, g, e.alg):
                if holds is True or (self.focus is not None and k != self.focus):
                    continue
                if holds is False:
                    return None, c, g.id, k
                query = [e.alg.not_(holds), *state.facts, *self._distinct(state.alg)]
                out = self.prover.satisfiable(*query)
                if out.verdict is Verdict.VIOLATED:
                    return query, c, g.id, k
                if out.verdict is Verdict.UNKNOWN:
                    self.unknown += 1
                    settled = False
            if settled:
                self.held.add(key)
        return None

    def _twin_key(self, e: Engine, step: Step) -> tuple[object, ...] | None:
        """Steps on twin leaves are one step: two childless instances under one parent,
        of one spec or of interchangeable specs (:func:`interchangeable`), in one state,
        with the same value, trigger-value, mod and init terms (by z3 identity) are
        swapped by an isomorphism of the state that fixes everything else (relabelling
        their specs, when they differ, leaves every per-spec count as it was), so the
        same operation on either leads to isomorphic states: only the first is explored.
        None: the step has no twin to share with (creates, starts, inner instances)."""
        if self.label is None or step.kind not in ("modify", "achieve", "event"):
            return None
        inst = e.instances.get(step.target)
        if inst is None or inst.children or inst.parent is None:
            return None
        part = self._part
        return (step.kind, step.event, step.keys, id(inst.parent),
                self.label.get(inst.spec, inst.spec), inst.state, part(inst.values),
                part(inst.trig), part(inst.mod), part(inst.init))

    def _part(self, d: dict[str, Any]) -> tuple[tuple[str, object], ...]:
        """A value dict by z3 term identity (terms kept alive: an id is never reused)."""
        ids = self.term_ids
        out: list[tuple[str, object]] = []
        for k in sorted(d):
            v = d[k]
            if isinstance(v, str):
                out.append((k, v))
            else:
                got = ids.get(id(v))
                if got is None:
                    self.alive.append(v)
                    got = ids[id(v)] = v.get_id()
                out.append((k, got))
        return tuple(out)

    def _local(self, g: Any) -> tuple[object, ...]:
        """What C5.2-C5.5 at ``g`` read - its spec, values, trigger values, mod, init and its
        parent's values - each term by its z3 identity. Inputs are named by their place
        on the path and z3 shares equal terms, so equal paths give equal identities: an
        instance seen like this before held every constraint, and the query would be the
        same (the domain facts of its inputs come with the inputs). Terms are kept alive,
        so no identity is ever reused."""
        part = self._part
        parent = part(g.parent.values) if g.parent is not None else None
        return (self.focus, g.spec, part(g.values), part(g.trig), part(g.mod), part(g.init),
                parent)

    # ---- the search ---------------------------------------------------------------------
    def run(self) -> BmcReport:
        """Depth by depth, every focus key's pass at depth d before any at d + 1 (so the
        first counterexample is a shortest one; ties go to the first key). A depth starts
        only while the traces so far are under ``max_traces``, and each key's pass at it
        may use what remains; a pass that runs out leaves the depth incomplete. The
        passes of one depth are independent, so from the depth after one that took
        ``PARALLEL_FROM`` traces they run on ``workers`` processes - with the same
        results, counts and counterexample as one process."""
        t0 = time.monotonic()
        self.texts.clear()
        deadline = t0 + self.budget
        complete, timed_out, last = 0, False, 0
        pool: Any = None
        try:
            for d in range(1, self.depth + 1):
                cap = None if self.max_traces is None else self.max_traces - self.shapes
                if (cap is not None and cap <= 0) or time.monotonic() > deadline:
                    timed_out = True
                    break
                tasks = [(focus, d, cap, deadline) for focus in self.focus_keys]
                if pool is None and self.workers > 1 and len(tasks) > 1 and \
                        last >= PARALLEL_FROM:
                    pool = _start_pool(self, min(self.workers, len(tasks)))
                # a list, not the pool's iterator: the counts and the "did any pass run
                # out" test below both read every pass (issue 28: an exhausted iterator
                # made a budget-stopped depth look complete on 2+ workers)
                results: list[PassResult] = list(pool.map(_pass_in_worker, tasks)) \
                    if pool is not None else [self.one_pass(*t) for t in tasks]
                before = self.shapes
                found = None
                for r in results:
                    self.shapes += r.shapes
                    self.unknown += r.unknown
                    if found is None and r.found is not None:
                        found = r.found
                last = self.shapes - before
                if found is not None:
                    return BmcReport(self.named(found), self.shapes, d - 1, self.depth,
                                     time.monotonic() - t0, False, self.unknown)
                if any(r.out for r in results):
                    timed_out = True
                    break
                complete = d
        finally:
            if pool is not None:
                pool.shutdown()
        return BmcReport(None, self.shapes, complete, self.depth, time.monotonic() - t0,
                         timed_out, self.unknown, max_traces=self.max_traces)

    def named(self, found: Counterexample) -> Counterexample:
        """The counterexample with values named the same in any process: its steps are
        replayed here with an empty cache, and each input in turn takes the first name
        the violation query allows - an earlier input's value (v1, v2, ... in order),
        then a domain string, else a new value - asked of a fresh solver, so the names
        depend on satisfiability alone, never on a solver's history."""
        saved = self.prover, self.held, self.focus
        self.prover, self.held, self.focus = Prover(self.prover_timeout_ms), set(), found.focus
        try:
            state = self.execute(found.steps)
            v = self.violation(state) if state is not None else None
            if state is None or v is None:
                return found    # (a pass found it; replaying it here always finds it too)
            query, c, inst, k = v
            terms = [t for _, _, t in state.inputs]
            names = canonical_names(self.prover, query, terms, self.domain_consts) \
                if query is not None else {i: f"v{i + 1}" for i in range(len(terms))}
        finally:
            self.prover, self.held, self.focus = saved
        return Counterexample(found.steps, state.inputs, names, c, inst, k, self.sem.name,
                              found.focus)

    def one_pass(self, focus: str | None, d: int, cap: int | None, deadline: float
                 ) -> PassResult:
        """Every trace of exactly ``d`` steps whose modifications are all of ``focus``
        (shorter ones were the leaves of earlier depths), at most ``cap`` of them."""
        self.focus = focus
        self.seen = {}
        start, unknown = self.shapes, self.unknown
        self.pass_limit = None if cap is None else start + cap
        found, out = self._search([], self.initial(), d, deadline)
        if found is not None:
            found.focus = focus
        n, u = self.shapes - start, self.unknown - unknown
        self.shapes, self.unknown = start, unknown  # the caller adds every pass's counts
        return PassResult(found, n, out, u)

    def _search(self, prefix: list[Step], state: State, d: int, deadline: float
                ) -> tuple[Counterexample | None, bool]:
        if (self.pass_limit is not None and self.shapes >= self.pass_limit) or \
                (self.shapes & 255 == 0 and time.monotonic() > deadline):
            return None, True
        if len(prefix) == d:
            self.shapes += 1
            v = self.violation(state) if prefix else None
            if v is None:
                return None, False
            _, c, inst, k = v
            return Counterexample(list(prefix), state.inputs, {}, c, inst, k,
                                  self.sem.name), False
        # (prefixes were leaves of the shallower searches and showed no violation)
        sig = signature(state.engine, self.label, self.texts)
        remaining = d - len(prefix)
        if self.seen.get(sig, -1) >= remaining:
            return None, False
        self.seen[sig] = remaining
        twins: set[tuple[object, ...]] = set()
        for step in sorted(self.menu(state.engine), key=lambda s: s.creates):
            twin = self._twin_key(state.engine, step)
            if twin is not None:
                if twin in twins:
                    continue
                twins.add(twin)
            nxt = self.extend(state, step, len(prefix))
            if nxt is None:
                continue
            if step.kind == "achieve" and not nxt.activated:
                # An achievement changes no value; it only ends instances (which removes
                # operations: none of a later step's values depends on it) unless it
                # activates one. Without it every later step is still enabled and sets the
                # same values, so a trace with it violates only if one without it does.
                continue
            found, out = self._search(prefix + [step], nxt, d, deadline)
            if found is not None or out:
                return found, out
        return None, False


_NAME_SPLIT = re.compile(r"([A-Za-z0-9_.·]+#\d+)")


def interchangeable(m: Model) -> dict[str, str]:
    """Spec -> the name of its class of interchangeable specs (symmetry reduction): leaf
    siblings with equal parameters (names and domains, in order) that no trigger and no
    precedes names. Swapping two of them is an automorphism of everything the search and
    Constraints 5.1-5.5 read - the engine treats goals by their structure, the menu and
    the instance bound count per spec, and no rule reads a spec's name - so a state and
    its image under the swap have the same futures up to the swap, and one of them is
    enough (docs/verifier.md). Specs in no class map to themselves."""
    named = {t.source for t in m.triggers} | {t.target for t in m.triggers} | \
        {x for pr in m.precedes for x in (pr.before, pr.after)}
    groups: dict[tuple[object, ...], list[str]] = {}
    for g in m.goals:
        if g.children or g.name in named or g.parent is None:
            continue
        key = (g.parent, tuple((q.name, q.domain) for q in g.params))
        groups.setdefault(key, []).append(g.name)
    out = {g.name: g.name for g in m.goals}
    for names in groups.values():
        for n in names:
            out[n] = min(names)
    return out


def key_classes(m: Model) -> dict[str, str]:
    """Key -> the first key (in sorted order) it is interchangeable with: keys that every
    spec declares together, with equal domains, and that every trigger carries together.
    Swapping two such keys is an automorphism of the model, so the focus pass of one is
    the image of the other's (same traces, same verdicts): only the first runs."""
    keys = sorted({k for g in m.goals for k in g.keys})

    def profile(k: str) -> tuple[object, ...]:
        specs = tuple((g.name, p.domain) for g in m.goals for p in g.params if p.name == k)
        trigs = tuple(i for i, t in enumerate(m.triggers) if k in t.keys)
        return specs, trigs

    first: dict[tuple[object, ...], str] = {}
    return {k: first.setdefault(profile(k), k) for k in keys}


def signature(e: Engine, label: Mapping[str, str] | None = None,
              texts: dict[int, tuple[Any, tuple[str, ...]]] | None = None) -> str:
    """The symbolic state up to renaming of its symbolic values, of instance numbers and
    of the order of siblings: equal signatures are isomorphic states, with the same
    futures up to that renaming (the engine treats siblings alike and numbers instances
    per spec), so the search visits each once per remaining depth. Siblings are put in a
    renaming-invariant order (their subtree's shape with symbolic values blanked) before
    the values are renamed in visiting order; siblings of equal shape keep their creation
    order, which can only miss a merge, never make one. ``label`` maps each spec to its
    class of interchangeable specs (:func:`interchangeable`): states equal up to swapping
    such specs then share a signature. ``texts`` caches each term's text by ``id``, with
    the term (kept alive, its id is never reused; z3 terms are immutable)."""
    names: dict[str, str] = {}
    m = e.model
    lab = label if label is not None else {}

    def canon(name: str) -> str:
        """x0, x1, ... in visiting order; an input of a key with a domain keeps that
        domain (its domain fact comes with it: states that differ there are not merged)."""
        got = names.get(name)
        if got is None:
            got = f"x{len(names)}"
            parts = name.split("#")[0].split(".")
            if len(parts) >= 3 and parts[1] in m.goal_index:
                p = m.goal(parts[1]).param(parts[2])
                if p is not None and p.domain:
                    got += f"@{lab.get(parts[1], parts[1])}.{parts[2]}"
            names[name] = got
        return got

    if texts is None:
        texts = {}
    pieces = texts

    def split(v: Any) -> tuple[str, ...]:
        """A value's text (z3's s-expression: its C printer; str() pretty-prints in
        Python, 30x slower) split around its symbolic names: literal, name, literal, ...
        computed once per term."""
        got = pieces.get(id(v))
        if got is None:
            t = v if isinstance(v, str) else v.sexpr() if hasattr(v, "sexpr") else str(v)
            got = pieces[id(v)] = (v, tuple(_NAME_SPLIT.split(t)))
        return got[1]

    def blank(v: Any) -> str:
        return "#".join(split(v)[0::2])

    def renamed(v: Any) -> str:
        sp = split(v)
        return "".join(x if j % 2 == 0 else canon(x) for j, x in enumerate(sp))

    def fields(i: Any, sub: Any) -> str:
        return "|".join(";".join(f"{k}={sub(v)}" for k, v in sorted(d.items()))
                        for d in (i.values, i.trig, i.mod, i.init))

    shapes: dict[int, str] = {}

    def shape(i: Any) -> str:
        got = shapes.get(id(i))
        if got is None:
            kids = sorted(shape(c) for c in i.children)
            got = f"{lab.get(i.spec, i.spec)}|{i.state.value}|" \
                  f"{fields(i, blank)}" \
                  f"({','.join(kids)})"
            shapes[id(i)] = got
        return got

    parts: list[str] = []
    seen: set[int] = set()

    def emit(i: Any, depth: int) -> None:
        seen.add(id(i))
        parts.append(f"{depth}:{lab.get(i.spec, i.spec)}|{i.state.value}|"
                     f"{fields(i, renamed)}")
        for c in sorted(i.children, key=shape):  # stable: equal shapes keep their order
            emit(c, depth + 1)

    if e.root is not None:
        emit(e.root, 0)
    for i in e.instances.values():  # anything not under the root (none expected)
        if id(i) not in seen:
            emit(i, -1)
    return "\n".join(parts)


def relative_model_path(model: Path, cx_file: Path) -> str:
    """The `model` line of a counterexample trace, resolving from where it is written."""
    import os

    return Path(os.path.relpath(model.resolve(), cx_file.resolve().parent)).as_posix()
