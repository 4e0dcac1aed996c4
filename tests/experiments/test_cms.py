"""Small CMS runs: the qualitative shape of §4.4.3, determinism across workers (local and
Dask), resumption, and the model-driven path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gmodsctl.experiments.cms import Setup, run_chunk
from gmodsctl.experiments.cms_run import experiment


def mean(res: dict[str, tuple[int, float, float]], metric: str) -> float:
    n, s, _ = res[metric]
    return s / n


@pytest.fixture(scope="module")
def setup443() -> Setup:
    return Setup.load("4.4.3")


def test_all_algorithms_perfect_at_40_papers(setup443: Setup) -> None:
    for a in ("random", "round-robin", "attributes-greedy", "attributes-enhanced"):
        res = run_chunk("4.4.3", 40, a, 60, 11, setup443)
        assert mean(res, "set_commonality") == 100.0
        assert mean(res, "score_difference") == pytest.approx(0.0, abs=1e-9)


def test_shape_at_70_papers(setup443: Setup) -> None:
    res = {a: run_chunk("4.4.3", 70, a, 80, 5, setup443)
           for a in ("random", "round-robin", "attributes-greedy", "attributes-enhanced")}
    sc = {a: mean(r, "set_commonality") for a, r in res.items()}
    rq = {a: mean(r, "review_quality") for a, r in res.items()}
    assert sc["attributes-enhanced"] >= sc["round-robin"]
    assert sc["attributes-greedy"] >= sc["round-robin"]
    assert min(rq, key=lambda a: rq[a]) == "random"
    assert min(sc, key=lambda a: sc[a]) == "random"


def test_the_model_drives_it(tmp_path: Path) -> None:
    """Editing the model's table changes the outcome: nothing is hand-coded."""
    from gmodsctl.experiments.cms import model_path

    text = model_path().read_text(encoding="utf-8").replace('"full": 40', '"full": 400')
    edited = tmp_path / "cms.gmods"
    edited.write_text(text, encoding="utf-8")
    heavy = run_chunk("4.4.3", 60, "attributes-greedy", 40, 3, Setup.load("4.4.3", edited))
    normal = run_chunk("4.4.3", 60, "attributes-greedy", 40, 3, Setup.load("4.4.3"))
    assert mean(heavy, "review_quality") < mean(normal, "review_quality")


def csv_body(path: Path) -> str:
    return "".join(line for line in path.read_text().splitlines(keepends=True)
                   if not line.startswith("# command"))


def test_same_seed_same_bytes_across_workers_and_dask(tmp_path: Path) -> None:
    args = dict(section="4.4.4", papers=(60, 61), runs=30, seed=9, resume=False, chunk=10,
                command="test", echo=lambda _: None, plots=False)
    one = experiment(out=tmp_path / "one", workers=1, scheduler=None, **args)  # type: ignore[arg-type]
    two = experiment(out=tmp_path / "two", workers=2, scheduler=None, **args)  # type: ignore[arg-type]
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,  # type: ignore[no-untyped-call]
                      dashboard_address=None) as cluster:
        dask = experiment(out=tmp_path / "dask", workers=None, scheduler=cluster, **args)  # type: ignore[arg-type]
    assert one.rows == two.rows == dask.rows
    assert csv_body(tmp_path / "one/cms.csv") == csv_body(tmp_path / "two/cms.csv") == \
        csv_body(tmp_path / "dask/cms.csv")
    text = (tmp_path / "one/cms.csv").read_text()
    assert "# seed: 9" in text and "# model sha256:" in text and "# gmodsctl:" in text
    assert "papers,algorithm,metric,mean,ci_low,ci_high,runs" in text


def test_resume_keeps_finished_paper_counts(tmp_path: Path) -> None:
    seen: list[str] = []
    args = dict(section="4.4.3", runs=20, seed=1, out=tmp_path, workers=1, scheduler=None,
                chunk=10, command="test", plots=False)
    first = experiment(papers=(40, 41), resume=False, echo=seen.append, **args)  # type: ignore[arg-type]
    partial = sorted(p.name for p in (tmp_path / "partial").iterdir())
    assert partial == ["cms-4.4.3-40.json", "cms-4.4.3-41.json"]
    seen.clear()
    again = experiment(papers=(40, 42), resume=True, echo=seen.append, **args)  # type: ignore[arg-type]
    assert any("2 paper counts already done" in s for s in seen)
    assert again.rows[: len(first.rows)] == first.rows


def test_vector_path_agrees_with_scalar_goodness_on_the_same_runs() -> None:
    """The experiment's final review qualities (vectorised, from the model) equal the
    scalar goodness of each reviewer's papers, recomputed from the same assignments."""
    from gmodsctl.czm.goodness import goodness
    from gmodsctl.czm.scalar import AssignmentView, GoalView

    setup = Setup.load("4.4.4")
    detail: dict[str, object] = {}
    run_chunk("4.4.4", 55, "attributes-enhanced", 3, 2, setup, detail)
    m = setup.model
    role = m.role_index["Reviewer"]
    kinds, reviewers, quality = detail["kinds"], detail["reviewers"], detail["quality"]
    agents = {a.name: a for a in m.agents}
    checked = 0
    for r in range(3):
        held: dict[int, list[str]] = {}
        for i in range(55):
            for j in range(3):
                held.setdefault(int(reviewers[r, i, j]), []).append(str(kinds[r, i]))  # type: ignore[index]
        for idx, papers in held.items():
            a = agents[setup.names[idx]]
            goals = [GoalView("ReviewPaper", {"paper": f"p{n}", "type": k})
                     for n, k in enumerate(papers)]
            others = [AssignmentView("Reviewer", g) for g in goals[:-1]]
            q = goodness(m, role, m.agent_possesses(a), m.agent_has(a), goals[-1], others)
            assert abs(100 * q.value - float(quality[r, idx])) < 1e-9  # type: ignore[index]
            checked += 1
    assert checked > 100


def test_paper_mix_option() -> None:
    """--paper-mix (issue 17): weights of poster/short/full; 1:1:1 is the uniform draw
    the committed results use, byte for byte."""
    from gmodsctl.experiments.cms import parse_mix, run_chunk

    assert parse_mix("1:1:1") is None and parse_mix("2:2:2") is None
    assert parse_mix("0:1:0") == (0.0, 1.0, 0.0)
    for bad in ("1:1", "a:b:c", "0:0:0", "-1:1:1"):
        with pytest.raises(ValueError):
            parse_mix(bad)
    detail: dict[str, object] = {}
    run_chunk("4.4.3", 50, "round-robin", 4, 7, detail=detail, mix=(0.0, 1.0, 0.0))
    kinds = np.asarray(detail["kinds"])
    assert {str(k) for k in kinds.ravel()} == {"short"}
    a = run_chunk("4.4.3", 60, "round-robin", 6, 7)
    b = run_chunk("4.4.3", 60, "round-robin", 6, 7, mix=None)
    c = run_chunk("4.4.3", 60, "round-robin", 6, 7, mix=(0.0, 0.0, 1.0))
    assert a == b and a != c
