"""One depth of the property search spread over a ``dask.distributed`` cluster
(``verify --scheduler``, issue 23).

The driver keeps what decides the answer - the set of visited signatures, the state count,
the order of the frontier - and the workers do the work: each gets a contiguous chunk of
the frontier as operation paths, replays every path on a fresh engine (the engine is
deterministic), and expands it with the same menu, clone, apply, signature and property
check as :meth:`PropertySearch._search`. The driver then merges the chunks *in frontier
order*, exactly as the one-process loop visits them, so a complete search gives the same
verdict, state count, depth and counterexample as one process (a test compares them). Only
where a time budget stops a search can the two stop at different places.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.runtime.props import Vacuity, state_holds
from gmodsctl.semantics.readings import semantics
from gmodsctl.trace import ops as T
from gmodsctl.trace.run import apply
from verifier.props import (
    Explored,
    PropertySearch,
    canonical_signature,
    probe_args,
    probe_of,
    signature,
    unwind,
)


@dataclass(frozen=True)
class Child:
    """One successor a worker found: the operation, its state's signature, whether the
    property's state condition holds there, which implications' antecedents held (their
    positions in the property's walk order) and whether the CTI probe saw its window."""

    op: T.Op
    sig: tuple[object, ...]
    holds: bool
    fired: tuple[int, ...]
    probe: bool


@dataclass(frozen=True)
class Job:
    """What a worker needs to rebuild the search (sent once per depth; small)."""

    model: Model
    sem: str
    prop: Property
    symmetry: bool
    probe: tuple[str, Any, dict[str, str]] | None


_SEARCHES: dict[tuple[int, str, str, bool], Any] = {}


def _search_for(job: Job) -> Any:
    key = (id(job.model), job.sem, job.prop.name, job.symmetry)
    got = _SEARCHES.get(key)
    if got is None or got[0] is not job.model:
        s = PropertySearch(job.model, semantics(job.sem), job.prop, windows=False)
        s.symmetry = job.symmetry
        s.prime()
        if len(_SEARCHES) > 8:
            _SEARCHES.clear()
        got = _SEARCHES[key] = (job.model, s)
    return got[1]


def implications(prop: Property) -> list[int]:
    """The ids of the property's implications in walk order (positions are what travel)."""
    if prop.body is None:
        return []
    return [id(n) for n in E.walk(prop.body) if isinstance(n, E.Binary) and n.op == "=>"]


def expand(job: Job, paths: list[list[T.Op]]) -> list[list[Child]]:
    """Every successor of every path's state, in menu order (the worker's task)."""
    search = _search_for(job)
    fixed = frozenset(search.fixed)
    memo = search.__dict__.setdefault("_canon_memo", {})

    def sig_of(e: Any, fixed: frozenset[str]) -> tuple[object, ...]:
        return canonical_signature(e, fixed, memo) if job.symmetry else signature(e, fixed)
    probe = probe_of(*job.probe) if job.probe is not None else None
    where = {k: n for n, k in enumerate(implications(search.prop))}
    out: list[list[Child]] = []
    for path in paths:
        e = search.initial()
        for op in path:
            apply(e, op)
        kids: list[Child] = []
        for op, e2 in search.successors(e):
            vac = Vacuity.of(search.prop.body) if search.prop.body is not None else Vacuity()
            holds = state_holds(search.prop, e2, vac)
            kids.append(Child(op, sig_of(e2, fixed), holds,
                              tuple(sorted(where[k] for k in vac.fired if k in where)),
                              bool(probe(e2)) if probe is not None else False))
        out.append(kids)
    return out


def chunks(n: int, parts: int) -> list[range]:
    """``n`` frontier entries cut into at most ``parts`` contiguous runs, in order."""
    parts = max(1, min(parts, n))
    size, extra = divmod(n, parts)
    out, start = [], 0
    for i in range(parts):
        stop = start + size + (1 if i < extra else 0)
        out.append(range(start, stop))
        start = stop
    return out


class SchedulerUnavailable(Exception):
    """The Dask scheduler could not be reached (the message says why)."""


class ClusterExplorer:
    """:attr:`PropertySearch.explorer` on a dask scheduler (an address or a cluster): one
    connection for every search it runs, made by :meth:`connect` (``verify`` connects
    before any work, so an unreachable scheduler is a usage error, not a late failure)."""

    def __init__(self, scheduler: Any) -> None:
        self.scheduler = scheduler
        self.cluster: Cluster | None = None

    def connect(self) -> Cluster:
        if self.cluster is None:
            try:
                self.cluster = Cluster(self.scheduler)
            except (OSError, TimeoutError, ValueError, TypeError) as err:
                raise SchedulerUnavailable(
                    f"cannot reach the Dask scheduler {self.scheduler}: {err}") from None
        return self.cluster

    def close(self) -> None:
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None

    def explore(self, search: PropertySearch, t0: float, deadline: float) -> Explored:
        """Breadth first with each depth's frontier expanded on the cluster and merged
        here in frontier order: the same visits, in the same order, as
        :meth:`PropertySearch._explore`."""
        prop = search.prop
        vac = Vacuity.of(prop.body) if prop.body is not None else Vacuity()
        ids = implications(prop)
        search.prime()
        fixed = frozenset(search.fixed)
        start = search.initial()
        seen = {canonical_signature(start, fixed) if search.symmetry else
                signature(start, fixed)}
        probe = probe_args(search._sp) if search._cti_probe is not None else None
        job = Job(search.m, search.sem.name, prop, search.symmetry, probe)
        frontier: list[tuple[object, ...] | None] = [None]
        states = complete = 0
        exhausted = stopped = False
        cluster = self.connect()
        for d in range(1, search.depth + 1):
            if time.perf_counter() > deadline:
                stopped = True
                break
            kids = cluster.map_chunks(job, [unwind(p) for p in frontier])
            nxt: list[tuple[object, ...] | None] = []
            for path, children in zip(frontier, kids, strict=True):
                for ch in children:
                    if states >= search.max_states:
                        stopped = True
                        break
                    if ch.sig in seen:
                        continue
                    seen.add(ch.sig)
                    states += 1
                    here = (ch.op, path)
                    vac.fired.update(ids[n] for n in ch.fired)
                    if ch.holds if prop.kind == "possible" else not ch.holds:
                        return (search._found(d, states, here, t0), states, complete,
                                exhausted, stopped, vac)
                    nxt.append(here)
                    if ch.probe and not search._cti_seen:
                        search._cti_seen = True
                        search._cti_path = here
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



class Cluster:
    """A connection to a scheduler address or a ``LocalCluster`` object; closed with the
    search."""

    def __init__(self, scheduler: Any) -> None:
        from dask.distributed import Client

        self.client = Client(scheduler, timeout="10s")  # type: ignore[no-untyped-call]
        info = self.client.scheduler_info()
        self.workers = max(1, len(info.get("workers", {})))

    def map_chunks(self, job: Job, paths: list[list[T.Op]]) -> list[list[Child]]:
        """Expand every path, spread over the workers; results in the order of ``paths``."""
        if not paths:
            return []
        ranges = chunks(len(paths), 4 * self.workers)
        futures = [self.client.submit(expand, job, [paths[i] for i in r], pure=False)
                   for r in ranges]
        out: list[list[Child]] = []
        for part in self.client.gather(futures):  # type: ignore[no-untyped-call]
            out.extend(part)
        return out

    def close(self) -> None:
        self.client.close()  # type: ignore[no-untyped-call]


__all__ = ["Child", "Cluster", "ClusterExplorer", "Job", "SchedulerUnavailable", "chunks",
           "expand", "implications"]
