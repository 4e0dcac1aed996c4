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


BASE = {"_dataclass", "_regex", "_digest"}
"""Below the model: `gmodsctl._dataclass` and `gmodsctl._regex` (dataclass methods and
regular expressions compiled ahead), which import nothing of the package but their
generated code, and `gmodsctl._digest` (SHA-256 without OpenSSL), which imports nothing
of it."""


def test_the_model_and_the_parser_are_the_bottom_and_nothing_imports_the_cli() -> None:
    edges = graph()
    assert edges.get("model", set()) <= BASE
    assert edges.get("parse", set()) <= {"model"} | BASE
    assert edges.get("_dataclass", set()) <= {"_dataclass_code", "_dataclass_texts"}
    assert edges.get("_dataclass_texts", set()) <= {"_dataclass_code"}
    assert edges.get("_regex", set()) <= {"_regex_code"}
    assert edges.get("_dataclass_code", set()) == edges.get("_regex_code", set()) == set()
    assert edges.get("_digest", set()) == set()
    assert not [p for p, targets in edges.items() if "cli" in targets]
    assert not {"verifier", "cli", "sim", "experiments"} & edges.get("runtime", set())


def test_graph_is_not_empty() -> None:
    """The scan sees the real imports (a broken scan would pass the tests above)."""
    edges = graph()
    assert "model" in edges["parse"] and "runtime" in edges["verifier"]
    assert Path(ROOT / "gmodsctl" / "cli" / "__init__.py").is_file()


def module_graph() -> dict[str, set[str]]:
    """Module -> modules it imports, at module level and inside functions alike (a
    function-level import that dodges a cycle is still a cycle); imports under
    ``if TYPE_CHECKING:`` are left out (they never run)."""
    import ast as _ast

    mods: dict[str, Path] = {}
    for f in [*ROOT.joinpath("gmodsctl").rglob("*.py"), *ROOT.joinpath("verifier").rglob("*.py")]:
        parts = f.relative_to(ROOT).with_suffix("").parts
        mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f

    def resolve(n: str) -> str:
        while n and n not in mods:
            n = n.rsplit(".", 1)[0] if "." in n else ""
        return n

    edges: dict[str, set[str]] = defaultdict(set)
    for name, f in mods.items():
        tree = _ast.parse(f.read_text(encoding="utf-8"))
        skip: set[int] = set()
        for node in _ast.walk(tree):
            if isinstance(node, _ast.If) and isinstance(node.test, _ast.Name) and \
                    node.test.id == "TYPE_CHECKING":
                skip |= {id(x) for x in _ast.walk(node)}
        for node in _ast.walk(tree):
            if id(node) in skip:
                continue
            targets: list[str] = []
            if isinstance(node, _ast.ImportFrom) and node.module and not node.level:
                for a in node.names:
                    full = f"{node.module}.{a.name}"
                    targets.append(full if full in mods else resolve(node.module))
            elif isinstance(node, _ast.Import):
                targets = [resolve(a.name) for a in node.names]
            edges[name] |= {t for t in targets if t and t != name and t in mods}
    return edges


def test_no_cycle_between_modules() -> None:
    import networkx as nx

    g = nx.DiGraph([(a, b) for a, bs in module_graph().items() for b in bs])
    cycles = sorted((c for c in nx.simple_cycles(g)), key=len)
    assert not cycles, [" -> ".join([*c, c[0]]) for c in cycles[:5]]


def test_the_module_scan_sees_function_level_imports() -> None:
    """A broken scan would pass the test above: the graph has the edges it must have,
    including imports inside functions."""
    edges = module_graph()
    assert "gmodsctl.runtime.results" in edges["gmodsctl.runtime.organization"]
    assert "gmodsctl.allocate.exact_search" in edges["gmodsctl.allocate.exact_columns"]
    # trace/run.py imports the runtime's property evaluator inside a function
    assert "gmodsctl.runtime.props" in edges["gmodsctl.trace.run"]
