"""The name tables after didOpen are built a step at a time between messages: an edit sent
right after didOpen's diagnostics is handled before them, not after (issue 24, target 1)."""

from __future__ import annotations

import asyncio
from typing import Any

from lsprotocol import types as L

from gmodsctl.lsp.server import GmodsServer, uri_of
from gmodsctl.parse.symbols import SymbolIndex
from tests.conftest import ROOT


def _wide(n: int) -> str:
    """A model of ``n`` leaves, each the target of a trigger (a piece per trigger)."""
    leaves = "\n".join(f"    goal L{i}(k)" for i in range(n))
    triggers = "\n".join(f"trigger e{i}(k) : L0 -> L{i}" for i in range(1, n))
    return (f"model wide\ngoal Root and {{\n{leaves}\n}}\n{triggers}\n"
            "role R { achieves " + ", ".join(f"L{i}" for i in range(n)) + " }\n")


def _server(text: str) -> tuple[GmodsServer, str, list[Any]]:
    from pygls.workspace import Workspace

    ls = GmodsServer()
    ls.protocol._workspace = Workspace(None, L.TextDocumentSyncKind.Full)  # (initialize's)
    sent: list[Any] = []
    ls.text_document_publish_diagnostics = sent.append  # type: ignore[method-assign,assignment]
    uri = uri_of(ROOT / "tests" / "wide.gmods")
    ls.workspace.put_text_document(L.TextDocumentItem(uri, "gmods", 1, text))
    return ls, uri, sent


def _warmed(index: SymbolIndex) -> int:
    return sum(p.by_name is not None for p in index._pieces)


def test_an_edit_after_did_open_goes_before_the_name_tables() -> None:
    ls, uri, sent = _server(_wide(3000))
    seen: list[tuple[int, int]] = []

    async def session() -> None:
        ls.publish(uri)                     # didOpen: diagnostics out, index built
        index = ls.models[uri].index
        assert index is not None and len(index._pieces) > 2000
        loop = asyncio.get_running_loop()
        # a message that arrived meanwhile: handled after at most one step
        loop.call_soon(lambda: seen.append((_warmed(index), len(index._pieces))))
        for _ in range(200):
            await asyncio.sleep(0)
        seen.append((_warmed(index), len(index._pieces)))

    asyncio.run(session())
    assert len(sent) == 1
    (early, total), (late, total2) = seen
    assert early <= 1000 < total        # the edit did not wait for every table
    assert late == total == total2      # and, once idle, every table was built


def test_the_steps_build_what_warm_builds() -> None:
    from gmodsctl.check.checkers import RuleCache
    from gmodsctl.lsp.model_doc import ModelDoc
    from gmodsctl.parse.gmods import IncrementalParser
    from gmodsctl.parse.symbols import IncrementalIndex

    text = _wide(2500)
    tables = []
    for steps in (None, 700, 5000):
        doc = ModelDoc(text, "wide.gmods", None, IncrementalParser(), IncrementalIndex(),
                       RuleCache())
        index = doc.index
        assert index is not None
        if steps is None:
            index.warm()
        else:
            n = sum(1 for _ in index.warm_steps(steps))
            assert n == -(-len(index._pieces) // steps)
        assert _warmed(index) == len(index._pieces)
        tables.append([p.by_name for p in index._pieces])
    assert tables[0] == tables[1] == tables[2]


def test_a_step_waits_while_a_message_is_being_read(monkeypatch: Any) -> None:
    """No name-table step runs while stdin holds unread bytes (the message is read and
    handled first); the steps go on once it has been read."""
    from gmodsctl.lsp import server as S

    class Stdin:
        def __init__(self) -> None:
            self.waiting = 3

        def pending(self) -> bool:
            self.waiting -= 1
            return self.waiting >= 0

    ls, uri, _ = _server(_wide(2500))
    stdin = Stdin()
    monkeypatch.setattr(S, "STDIN", [stdin])
    monkeypatch.setattr(S, "WARM_WAIT", 0.001)
    seen: list[int] = []

    async def session() -> None:
        ls.publish(uri)
        index = ls.models[uri].index
        assert index is not None
        loop = asyncio.get_running_loop()
        await asyncio.sleep(0)
        seen.append(_warmed(index))        # the message is still being read: no step
        for _ in range(100):
            await asyncio.sleep(0.002)
            if _warmed(index) == len(index._pieces):
                break
        seen.append(_warmed(index) - len(index._pieces))
        assert loop.is_running()

    asyncio.run(session())
    assert seen == [0, 0] and stdin.waiting < 0
