"""The allocation registry (issue 11): one descriptor per algorithm, from which the
name table, `allocate --explain` and the experiments' choices all derive."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from gmodsctl.allocate import ALGORITHMS, INFO, REGISTRY
from gmodsctl.cli import cli
from gmodsctl.experiments.cms import SECTIONS
from tests.conftest import ROOT


def test_one_list() -> None:
    names = [a.name for a in REGISTRY]
    assert len(names) == len(set(names))
    assert list(ALGORITHMS) == names and list(INFO) == names
    assert all(a.why and a.source for a in REGISTRY)


def test_experiments_choose_registered_algorithms() -> None:
    for algorithms in SECTIONS.values():
        for name in algorithms:
            assert INFO[name].experiments, name
    assert "exact" in INFO and "brute-force-omacs" in INFO  # the retrieval experiment's


@pytest.mark.parametrize("name", [a.name for a in REGISTRY])
def test_explain_works_for_every_algorithm(name: str) -> None:
    r = CliRunner().invoke(cli, ["allocate", str(ROOT / "specs/search.gmods"),
                                 "--algorithm", name, "--explain"])
    assert r.exit_code == 0, r.output
    assert f"chosen by {name}: " in r.output and INFO[name].why.split(",")[0] in r.output
