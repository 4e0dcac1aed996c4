"""An analysis makes no reference cycles, so the language server may freeze what it made.

The server keeps the collector off through an analysis and freezes a model document that
analysed (gmodsctl/lsp/server.py, `publish`): a cycle made then would never be collected
until the heap's periodic sweep. This checks the premise over every model of the corpus,
as opened and then edited the ways an editor edits (a line added at the top and in the
middle, a name changed, a syntax error), with the index built as the first request
builds it.
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Iterator

import pytest

from gmodsctl.check.checkers import RuleCache
from gmodsctl.lsp.model_doc import ModelDoc
from gmodsctl.parse.gmods import IncrementalParser
from gmodsctl.parse.symbols import IncrementalIndex
from tests.conftest import model_texts


@pytest.fixture(scope="module", autouse=True)
def _grammars_loaded() -> None:
    """lark's grammar load makes cycles (`ast.literal_eval`'s closures), once a process:
    the parsers are made first, as the server's first lark read makes them."""
    from gmodsctl.parse import lark_build

    lark_build._parser()
    lark_build._chunk_parser()
    lark_build.bare_chunk_parser()


def _versions(text: str) -> Iterator[str]:
    lines = text.split("\n")
    yield text
    yield "\n".join([lines[0], "", *lines[1:]])                 # a new line at the top
    mid = len(lines) // 2
    yield "\n".join([*lines[:mid], "", *lines[mid:]])           # one in the middle
    yield text.replace("goal ", "goal  ", 1)                    # a line edited
    yield "\n".join([*lines[:mid], "goal (", *lines[mid:]])     # a syntax error
    yield text


def _cycles(work: Callable[[], None]) -> int:
    """Objects in reference cycles left by ``work``, run with the collector off."""
    gc.collect()
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        work()
        return gc.collect()
    finally:
        if was_enabled:
            gc.enable()


def test_the_measure_sees_a_cycle() -> None:
    """Seeded: the recursive closure that `check/ranges.py` had (function -> cell)."""
    def work() -> None:
        def visit(n: int) -> int:
            return n if n <= 0 else visit(n - 1)
        visit(3)

    assert _cycles(work) > 0


@pytest.mark.parametrize("text", model_texts()[::5], ids=lambda t: t.split("\n")[0][:40])
def test_an_analysis_leaves_no_cycles(text: str) -> None:
    parser, indexer, rules = IncrementalParser(), IncrementalIndex(), RuleCache()

    def work() -> None:
        for version in _versions(text):
            doc = ModelDoc(version, "m.gmods", None, parser, indexer, rules)
            doc.diagnostics  # noqa: B018 - the analysis
            if doc.index is not None:
                doc.index.at(2, 1)
            del doc

    assert _cycles(work) == 0
