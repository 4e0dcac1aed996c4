"""One-way imports (issue 11): the pipeline the folders show - parse -> model -> (check |
verify | run | allocate) -> report -> cli - holds between packages: the package import
graph has no cycle, the model imports nothing downstream, and nothing imports the CLI."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

from tests.conftest import ROOT


def package(module: str) -> str:
    parts = module.split(".")
    return "verifier" if parts[0] == "verifier" else (parts[1] if len(parts) > 1 else "")


def graph() -> dict[str, set[str]]:
    edges: dict[str, set[str]] = defaultdict(set)
    for f in [*ROOT.joinpath("gmodsctl").rglob("*.py"), *ROOT.joinpath("verifier").rglob("*.py")]:
        src = package(".".join(f.relative_to(ROOT).with_suffix("").parts))
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            names = [node.module] if isinstance(node, ast.ImportFrom) and node.module else \
                [a.name for a in node.names] if isinstance(node, ast.Import) else []
            for n in names:
                if n.startswith(("gmodsctl.", "verifier")) and package(n) not in ("", src):
                    edges[src].add(package(n))
    return edges


def test_no_cycle_between_packages() -> None:
    edges = graph()
    state: dict[str, int] = {}

    def visit(n: str, path: list[str]) -> None:
        state[n] = 1
        for m in sorted(edges.get(n, ())):
            assert state.get(m) != 1, " -> ".join([*path, n, m])
            if m not in state:
                visit(m, [*path, n])
        state[n] = 2

    for n in sorted(edges):
        if n not in state:
            visit(n, [])


def test_the_model_and_the_parser_are_the_bottom_and_nothing_imports_the_cli() -> None:
    edges = graph()
    assert edges.get("model", set()) == set()
    assert edges.get("parse", set()) <= {"model"}
    assert not [p for p, targets in edges.items() if "cli" in targets]
    assert not {"verifier", "cli", "sim", "experiments"} & edges.get("runtime", set())


def test_graph_is_not_empty() -> None:
    """The scan sees the real imports (a broken scan would pass the tests above)."""
    edges = graph()
    assert "model" in edges["parse"] and "runtime" in edges["verifier"]
    assert Path(ROOT / "gmodsctl" / "cli" / "__init__.py").is_file()
