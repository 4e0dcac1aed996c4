"""The index of a document's first version is built after its diagnostics, and not
before a message the editor sent meanwhile: the first edit after opening is analysed
first, and its own version is warmed right after its diagnostics are out (so the
requests after it find the index ready)."""

from __future__ import annotations

import asyncio

from lsprotocol import types as L
from pygls.workspace import Workspace

from gmodsctl.lsp import server as S
from tests.conftest import ROOT

URI = "file:///tmp/warm-test.gmods"


def _server() -> tuple[S.GmodsServer, list[tuple[int, bool]]]:
    ls = S.GmodsServer()
    ls.protocol._workspace = Workspace(None)
    published: list[tuple[int, bool]] = []

    def publish(p: L.PublishDiagnosticsParams) -> None:
        ix = ls.indexers.get(p.uri)
        published.append((len(p.diagnostics), ix is not None and ix.ready))

    ls.text_document_publish_diagnostics = publish  # type: ignore[method-assign, assignment]
    return ls, published


def _open(ls: S.GmodsServer, text: str, version: int = 1) -> None:
    ls.workspace.put_text_document(L.TextDocumentItem(URI, "gmods", version, text))


TEXT = (ROOT / "specs/ied.gmods").read_text(encoding="utf-8")


def test_the_first_edit_is_analysed_before_the_first_index() -> None:
    async def main() -> None:
        ls, published = _server()
        _open(ls, TEXT)
        ls.publish(URI)                          # didOpen
        assert published == [(0, False)]
        assert not ls.indexers[URI].ready        # put off
        _open(ls, TEXT.replace("\n", "\n\n", 1), 2)
        ls.publish(URI)                          # an edit before the timer fires
        assert published == [(0, False), (0, False)]   # its diagnostics came first,
        assert ls.indexers[URI].ready                  # then its index
        index = ls.models[URI].index
        await asyncio.sleep(S.WARM_AFTER * 3)    # the timer finds it ready: no rebuild
        assert ls.models[URI].index is index
    asyncio.run(main())


def test_without_an_edit_the_first_version_is_warmed_soon() -> None:
    async def main() -> None:
        ls, published = _server()
        _open(ls, TEXT)
        ls.publish(URI)
        assert not ls.indexers[URI].ready
        await asyncio.sleep(S.WARM_AFTER * 3)
        assert ls.indexers[URI].ready
        assert ls.models[URI].__dict__.get("index") is not None
    asyncio.run(main())


def test_a_document_closed_before_the_timer_is_not_warmed() -> None:
    async def main() -> None:
        ls, _ = _server()
        _open(ls, TEXT)
        ls.publish(URI)
        ls.workspace.remove_text_document(URI)
        await asyncio.sleep(S.WARM_AFTER * 3)
        assert not ls.indexers[URI].ready
    asyncio.run(main())


def test_without_an_event_loop_the_first_version_is_warmed_at_once() -> None:
    ls, published = _server()
    _open(ls, TEXT)
    ls.publish(URI)
    assert ls.indexers[URI].ready
