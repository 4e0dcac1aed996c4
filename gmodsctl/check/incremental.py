"""Checking what an edit can change (the language server, docs/editors.md).

A checker is written as a sequence of *parts*, and ``check`` runs them in order over the
whole model (:func:`run_parts`): there is one definition of every rule. The language
server's :class:`PartCache` runs the same parts on the *delta* between two versions:

- an :class:`Each` part checks one declaration at a time. Beside the declaration it
  reads only what its ``reads`` names: keys such as ``("goal", "Team3")`` (the goals of
  that name), ``("to", "Task0_1")`` (the positive triggers to it) or ``("pool",
  "goal-names")`` (a model-wide value, :data:`POOLS`). A declaration is checked again
  when it is new or when a key it read was touched by the edit;
- a :class:`Whole` part is run again when one of its fields changed, unless every
  declaration the edit removed or added has the same *view* (what the part reads of it,
  spans included) on both sides.

The incremental parser keeps the very objects of every declaration whose text did not
change, wherever lines moved it (read lines, gmodsctl/model/lines.py), so "changed" is
object identity. Incremental and whole runs give the
same diagnostics in the same order: ``tests/check/test_incremental.py`` compares them
over random edit sequences, and seeded gaps in ``reads`` are caught there.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Iterator
from dataclasses import field
from typing import Any

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model
from gmodsctl.report.diagnostics import Diagnostic

Key = tuple[str, str]


@dataclass(frozen=True)
class Each:
    """``check(m, x)`` for every item ``x`` of the model's ``field``, in order."""

    field: str
    check: Callable[..., Iterable[Diagnostic]]
    reads: Callable[[Model, Any], Iterable[Key]]
    pools: tuple[str, ...] = ()
    """The pools some item may read (``("pool", name)`` in its reads)."""
    dependents: Callable[[Model, Key], Iterable[Any]] | None = None
    """Instead of ``reads``, for fields of thousands: the items that read a key, looked
    up in the new model (nothing per item is kept). Must name every item whose ``reads``
    would hold the key."""
    budget: int | None = None
    """Work the items share, in order (``check(m, x, budget)``): an item's result depends
    on what the items before it left only when the total runs out, so the incremental
    run re-checks everything whenever the total exceeds it."""


class Budget:
    """What an Each part's items may still spend (``left`` goes below 0: stop)."""

    __slots__ = ("left",)

    def __init__(self, left: int) -> None:
        self.left = left


@dataclass(frozen=True)
class Whole:
    """``run(m)``: a rule over the whole of ``fields`` (and ``pools``)."""

    fields: tuple[str, ...]
    run: Callable[[Model], Iterable[Diagnostic]]
    views: dict[str, Callable[[Any], Hashable]] = field(default_factory=dict)
    """Per field, what the part reads of one item; a field without a view counts any
    change."""
    pools: tuple[str, ...] = ()


Part = Each | Whole


def run_parts(parts: tuple[Part, ...], m: Model) -> Iterator[Diagnostic]:
    """The whole check: every part over the whole model, in order."""
    for p in parts:
        if isinstance(p, Each):
            check = p.check
            if p.budget is not None:
                budget = Budget(p.budget)
                for x in getattr(m, p.field):
                    yield from check(m, x, budget)
                continue
            for x in getattr(m, p.field):
                yield from check(m, x)
        else:
            yield from p.run(m)


def _names(items: Iterable[Any]) -> tuple[str, ...]:
    return tuple(dict.fromkeys(x.name for x in items))


POOLS: dict[str, Callable[[Model], Any]] = {
    "goal-names": lambda m: tuple(m.goal_index),
    "capability-names": lambda m: tuple(sorted(m.capability_names)),
    "attribute-names": lambda m: tuple(m.attribute_index),
    "characteristic-names": lambda m: tuple(sorted(m.characteristic_names)),
    "pmf-names": lambda m: tuple(m.pmf_index),
    "type-names": lambda m: tuple(m.agent_type_index),
    "role-names": lambda m: _names(m.roles),
    "has-roles": lambda m: bool(m.roles),
    "attributes": lambda m: m.attributes,
    "capabilities": lambda m: m.capabilities,
    "characteristics": lambda m: m.characteristics,
    "tables": lambda m: m.tables,
    "pmfs": lambda m: m.pmfs,
    "agents": lambda m: m.agents,
    "agent-types": lambda m: m.agent_types,
    "assignment-goals": lambda m: m.assignable,
    "playing": lambda m: tuple((r.requires, r.needs, r.gains) for r in m.roles),
}
"""Model-wide values parts read. A pool changed when its value differs: names and flags
by ``==``; declarations element by element by identity (their ``==`` ignores spans)."""

_BY_VALUE = frozenset(("goal-names", "capability-names", "attribute-names",
                       "characteristic-names", "pmf-names", "type-names", "role-names",
                       "has-roles"))


def _same(name: str, a: Any, b: Any) -> bool:
    if a is b or (name in _BY_VALUE and a == b):
        return True
    if name in _BY_VALUE or len(a) != len(b):
        return False
    if name == "playing":        # (requires, needs, gains): names, and gains by identity
        return all(x[0] == y[0] and x[1] == y[1] and _unchanged(x[2], y[2])
                   for x, y in zip(a, b, strict=True))
    return _unchanged(a, b)


PROVIDES: dict[str, Callable[[Any], Iterable[Key]]] = {
    "goals": lambda g: (("goal", g.name),),
    "triggers": lambda t: (("to", t.target), ("from", t.source)),
    "precedes": lambda p: (("precedes", p.before), ("precedes", p.after)),
    "roles": lambda r: (("role", r.name), *(("achieved", g) for g in r.achieves)),
    "pmfs": lambda p: (("pmf", p.name),),
    "capabilities": lambda c: (("capability", c.name),),
    "attributes": lambda a: (("attribute", a.name),),
    "characteristics": lambda c: (("characteristic", c.name),),
    "tables": lambda t: (("table", t.name),),
    "agent_types": lambda t: (("agenttype", t.name),),
    "agents": lambda a: (("agent", a.name),),
    "properties": lambda p: (("property", p.name),),
}
"""The keys one declaration of each field touches when an edit adds or removes it."""

FIELDS = tuple(PROVIDES)


def _unchanged(a: tuple[Any, ...], b: tuple[Any, ...]) -> bool:
    return a is b or (len(a) == len(b) and all(x is y for x, y in zip(a, b, strict=True)))


class Delta:
    """What changed from one version of a model to the next: per field the
    declarations removed and added (by identity), the keys they touch, the pools whose
    value changed."""

    def __init__(self, old: Model, new: Model, old_pools: dict[str, Any]) -> None:
        self.new = new
        self.removed: dict[str, list[Any]] = {}
        self.added: dict[str, list[Any]] = {}
        self.keys: set[Key] = set()
        for f in FIELDS:
            a, b = getattr(old, f), getattr(new, f)
            if _unchanged(a, b):
                continue
            ids_a, ids_b = set(map(id, a)), set(map(id, b))
            gone = [x for x in a if id(x) not in ids_b]
            came = [x for x in b if id(x) not in ids_a]
            self.removed[f], self.added[f] = gone, came
            provides = PROVIDES[f]
            for x in gone + came:
                self.keys.update(provides(x))
        self._old_pools = old_pools
        self.pools: dict[str, Any] = {}
        self._changed: dict[str, bool] = {}
        self._positions: dict[str, dict[int, int]] = {}

    def pool_changed(self, name: str) -> bool:
        got = self._changed.get(name)
        if got is None:
            value = self.pools[name] = POOLS[name](self.new)
            got = self._changed[name] = name not in self._old_pools or \
                not _same(name, self._old_pools[name], value)
        return got

    def position(self, f: str) -> dict[int, int]:
        got = self._positions.get(f)
        if got is None:
            got = self._positions[f] = {id(x): i for i, x in enumerate(getattr(self.new, f))}
        return got


class _EachState:
    """An Each part's last version: per item (by id) that read keys or has diagnostics,
    the item, the keys it read and its diagnostics; the reverse of the keys; the output;
    the budget spent (plain slots: a dataclass costs a millisecond of start-up)."""

    __slots__ = ("exhausted", "nonempty", "out", "results", "rev", "total", "used")

    def __init__(self, results: dict[int, tuple[Any, tuple[Key, ...], list[Diagnostic]]],
                 rev: dict[Key, set[int]], out: list[Diagnostic], nonempty: set[int],
                 used: dict[int, int] | None = None, total: int = 0,
                 exhausted: bool = False) -> None:
        self.results, self.rev, self.out, self.nonempty = results, rev, out, nonempty
        self.used = used if used is not None else {}
        self.total, self.exhausted = total, exhausted


class _WholeState:
    __slots__ = ("out",)

    def __init__(self, out: list[Diagnostic]) -> None:
        self.out = out


class PartCache:
    """One document's parts across versions: each part's state and the pools of the
    version it reflects."""

    def __init__(self) -> None:
        self._model: Model | None = None
        self._delta: Delta | None = None
        self._pools: dict[str, Any] = {}
        self._state: dict[tuple[str, int], _EachState | _WholeState] = {}
        self.rechecked = 0
        """Declarations checked again by Each parts over the last version (a figure for
        the tests and the benchmark)."""
        self.kept = 0
        """Parts whose last diagnostics stood for the last version."""

    @property
    def model(self) -> Model | None:
        """The version the parts' state reflects."""
        return self._model

    def begin(self, m: Model) -> None:
        """A new version: the delta from the last one (every part then runs on it)."""
        if self._model is m:
            return
        self._delta = Delta(self._model, m, self._pools) if self._model is not None else None
        self._model = m
        self.rechecked = self.kept = 0

    def end(self) -> None:
        """Every part ran on this version: its pools become the reference."""
        if self._delta is not None:
            self._pools.update(self._delta.pools)

    def run(self, name: str, parts: tuple[Part, ...], m: Model) -> list[Diagnostic]:
        out: list[Diagnostic] = []
        for i, p in enumerate(parts):
            key = (name, i)
            state = self._state.get(key)
            got: _EachState | _WholeState
            if isinstance(p, Each):
                got = self._each(p, m, state if isinstance(state, _EachState) else None)
            else:
                got = self._whole(p, m, state if isinstance(state, _WholeState) else None)
            self._state[key] = got
            out.extend(got.out)
        return out

    # ---- parts --------------------------------------------------------------------------
    def _fresh_pools(self, pools: tuple[str, ...]) -> None:
        d = self._delta
        for name in pools:
            if d is not None:
                d.pool_changed(name)
            else:
                self._pools[name] = POOLS[name](self._model)  # type: ignore[arg-type]

    def _read_pools(self, p: Each, rev: dict[Key, set[int]]) -> None:
        """This version's value of every pool some item now reads (the next version
        compares with it); a pool nobody reads is not computed."""
        d = self._delta
        for name in p.pools:
            if p.dependents is not None or rev.get(("pool", name)):
                if d is not None:
                    d.pool_changed(name)
                else:
                    self._pools[name] = POOLS[name](self._model)  # type: ignore[arg-type]

    def _whole(self, p: Whole, m: Model, state: _WholeState | None) -> _WholeState:
        d = self._delta
        self._fresh_pools(p.pools)
        if state is not None and d is not None and \
                not any(d.pool_changed(n) for n in p.pools) and \
                all(_same_views(p.views.get(f), d.removed.get(f, ()), d.added.get(f, ()))
                    for f in p.fields if f in d.removed):
            self.kept += 1
            return state
        return _WholeState(list(p.run(m)))

    def _each(self, p: Each, m: Model, state: _EachState | None) -> _EachState:
        d = self._delta
        if state is None or d is None or state.exhausted or self._most(p, m, d):
            whole = self._each_whole(p, m)
            self._read_pools(p, whole.rev)
            return whole
        rev = state.rev
        if p.dependents is not None:
            changed_pools = {("pool", n) for n in p.pools if d.pool_changed(n)}
        else:
            changed_pools = {("pool", n) for n in p.pools
                             if rev.get(("pool", n)) and d.pool_changed(n)}
        dirty: dict[int, Any] = {}
        results, rev = state.results, state.rev
        for x in d.removed.get(p.field, ()):
            got = results.pop(id(x), None)
            state.nonempty.discard(id(x))
            state.total -= state.used.pop(id(x), 0)
            if got is not None:
                for k in got[1]:
                    ids = rev.get(k)
                    if ids is not None:
                        ids.discard(id(x))
        for x in d.added.get(p.field, ()):
            dirty[id(x)] = x
        touched = (d.keys | changed_pools) if changed_pools else d.keys
        if p.dependents is not None:
            for k in touched:
                for x in p.dependents(m, k):
                    dirty[id(x)] = x
        else:
            for k in touched:
                for i in rev.get(k, ()):
                    if i not in dirty:
                        dirty[i] = results[i][0]
        if not dirty and not d.removed.get(p.field):
            self.kept += 1
            return state
        check, reads = p.check, p.reads
        for i, x in dirty.items():
            old = results.get(i)
            if old is not None:
                for k in old[1]:
                    ids = rev.get(k)
                    if ids is not None:
                        ids.discard(i)
            keys = tuple(reads(m, x)) if p.dependents is None else ()
            if p.budget is None:
                found = list(check(m, x))
            else:
                spend = Budget(p.budget)
                found = list(check(m, x, spend))
                state.total += p.budget - spend.left - state.used.get(i, 0)
                state.used[i] = p.budget - spend.left
            if found or keys:
                results[i] = (x, keys, found)
            else:                   # nothing to keep of an item without either
                results.pop(i, None)
            if found:
                state.nonempty.add(i)
            else:
                state.nonempty.discard(i)
            for k in keys:
                rev.setdefault(k, set()).add(i)
        self.rechecked += len(dirty)
        self._read_pools(p, rev)
        if p.budget is not None and state.total > p.budget:
            whole = self._each_whole(p, m)   # the shared budget would have run out
            self._read_pools(p, whole.rev)
            return whole
        pos = d.position(p.field)
        ordered = sorted(state.nonempty, key=pos.__getitem__)
        out = [x for i in ordered for x in results[i][2]]
        return _EachState(results, rev, out, state.nonempty, state.used, state.total)

    @staticmethod
    def _most(p: Each, m: Model, d: Delta) -> bool:
        """The edit touched most of the model (lines added above most declarations move
        them all): checking everything again is cheaper than sorting out what changed.
        The answer is the same either way."""
        n = len(getattr(m, p.field))
        return 4 * len(d.added.get(p.field, ())) > n or len(d.keys) > 2 * n + 64

    def _each_whole(self, p: Each, m: Model) -> _EachState:
        """Every item, keeping what the next version's delta needs (its reads, by key)."""
        results: dict[int, tuple[Any, tuple[Key, ...], list[Diagnostic]]] = {}
        rev: dict[Key, set[int]] = {}
        out: list[Diagnostic] = []
        nonempty: set[int] = set()
        used: dict[int, int] = {}
        check, reads = p.check, p.reads
        budget = Budget(p.budget) if p.budget is not None else None
        get = rev.get
        for x in getattr(m, p.field):
            i = id(x)
            if budget is None:
                found = list(check(m, x))
            else:
                before = budget.left
                found = list(check(m, x, budget))
                used[i] = before - budget.left
            keys = reads(m, x) if p.dependents is None else ()
            if type(keys) is not tuple:
                keys = tuple(keys)
            if found or keys:
                results[i] = (x, keys, found)
            for k in keys:
                ids = get(k)
                if ids is None:
                    rev[k] = {i}
                else:
                    ids.add(i)
            if found:
                out.extend(found)
                nonempty.add(i)
        if budget is None:
            return _EachState(results, rev, out, nonempty)
        return _EachState(results, rev, out, nonempty, used, sum(used.values()),
                          budget.left < 0)


def _same_views(view: Callable[[Any], Hashable] | None, removed: Iterable[Any],
                added: Iterable[Any]) -> bool:
    if view is None:
        return False
    return [view(x) for x in removed] == [view(x) for x in added]


__all__ = ["POOLS", "Budget", "Delta", "Each", "Part", "PartCache", "Whole", "run_parts"]
