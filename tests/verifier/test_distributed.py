"""`verify --scheduler` (issue 23): each depth's frontier expanded on a dask cluster and
merged in order gives exactly the one-process search's answers."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from gmodsctl.parse import parse_model_file
from gmodsctl.semantics.readings import CORRECTED
from tests.conftest import ROOT
from verifier.distributed import ClusterExplorer, chunks
from verifier.props import PropertySearch


def test_chunks_cover_the_frontier_in_order() -> None:
    for n in (0, 1, 5, 17):
        for parts in (1, 3, 8):
            got = [i for r in chunks(n, parts) for i in r]
            assert got == list(range(n))
            assert len(chunks(n, parts)) <= max(1, parts)


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,  # type: ignore[no-untyped-call]
                      dashboard_address=":0") as c:
        yield c


def answer(path: str, name: str, scheduler: Any, depth: int) -> tuple[object, ...]:
    m = parse_model_file(ROOT / path)
    prop = next(p for p in m.properties if p.name == name)
    s = PropertySearch(m, CORRECTED, prop, depth=depth, budget_s=300, windows=False)
    s.explorer = explorer = ClusterExplorer(scheduler) if scheduler is not None else None
    r = s.run()
    if explorer is not None:
        explorer.close()
    return (r.verdict, r.states, r.complete_depth, [str(o) for o in r.ops or ()], r.notes)


@pytest.mark.parametrize("path,name,depth", [
    ("specs/ied.gmods", "PatrolInArea", 5),          # holds to the bound
    ("specs/cms.gmods", "OneReviewerEach", 6),       # violated at depth 5
    ("specs/search.gmods", "RoomsOnlyWhileSearching", 6),
    ("specs/retrieval.gmods", "RetrieveReachable", 4),   # a witness
])
def test_same_answer_as_one_process(cluster: Any, path: str, name: str, depth: int) -> None:
    one = answer(path, name, None, depth)
    assert answer(path, name, cluster, depth) == one
    assert isinstance(one[1], int) and one[1] > 0


def test_the_cti_probe_runs_on_the_workers(cluster: Any) -> None:
    from gmodsctl.parse import parse_model
    from tests.verifier.test_stateproof import SHORT

    m = parse_model(SHORT)
    runs = []
    for scheduler in (None, cluster):
        s = PropertySearch(m, CORRECTED, m.properties[0], depth=2, budget_s=60)
        s.explorer = explorer = ClusterExplorer(scheduler) if scheduler is not None else None
        r = s.run()
        if explorer is not None:
            explorer.close()
        runs.append((r.verdict, r.cti, [str(o) for o in r.ops or ()]))
    assert runs[0] == runs[1]
    assert runs[0][1] is not None and runs[0][1]["trace"] == ["start", "event go by A[1]"]
