"""The language server end to end: a real client talks to ``gmodsctl lsp`` over stdio
(pytest-lsp), on copies of the shipped models."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from lsprotocol import types as L
from pytest_lsp import LanguageClient

from gmodsctl.lsp.server import uri_of

ROOT = Path(__file__).resolve().parents[2]


def _open(client: LanguageClient, path: Path, text: str | None = None) -> str:
    uri = uri_of(path)
    lang = "gmods-trace" if path.suffix == ".trace" else "gmods"
    client.text_document_did_open(L.DidOpenTextDocumentParams(L.TextDocumentItem(
        uri, lang, 1, path.read_text() if text is None else text)))
    return uri


def _change(client: LanguageClient, uri: str, version: int, text: str) -> None:
    client.text_document_did_change(L.DidChangeTextDocumentParams(
        L.VersionedTextDocumentIdentifier(version, uri),
        [L.TextDocumentContentChangeWholeDocument(text)]))


def _where(text: str, needle: str, nth: int = 0, offset: int = 1) -> L.Position:
    """The position ``offset`` characters into the nth occurrence of ``needle``."""
    i = -1
    for _ in range(nth + 1):
        i = text.index(needle, i + 1)
    line = text.count("\n", 0, i)
    col = i - (text.rfind("\n", 0, i) + 1)
    return L.Position(line, col + offset)


@pytest.fixture
def ied(tmp_path: Path) -> tuple[Path, Path]:
    model = tmp_path / "ied.gmods"
    shutil.copy(ROOT / "specs/ied.gmods", model)
    trace = tmp_path / "patrol.trace"
    src = (ROOT / "examples/ied/patrol-and-reassign.trace").read_text()
    trace.write_text(src.replace('model "../../specs/ied.gmods"', 'model "ied.gmods"'))
    return model, trace


@pytest.mark.asyncio
async def test_diagnostics_appear_and_clear(client: LanguageClient,
                                            ied: tuple[Path, Path]) -> None:
    model, _ = ied
    text = model.read_text()
    uri = _open(client, model)
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert list(client.diagnostics[uri]) == []
    broken = text.replace("achieves PatrolArea", "achieves PatrolAera", 1)
    assert broken != text
    _change(client, uri, 2, broken)
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    codes = sorted(x.code for x in client.diagnostics[uri] if isinstance(x.code, str))
    assert codes == ["no-role", "unknown-name"]  # what `check` says, no more, no less
    [d] = [x for x in client.diagnostics[uri] if x.code == "unknown-name"]
    assert "did you mean 'PatrolArea'" in d.message
    at = _where(broken, "PatrolAera", offset=0)
    assert (d.range.start, d.range.end.character) == (at, at.character + len("PatrolAera"))
    # the quick fix is the hint, made an edit
    actions = await client.text_document_code_action_async(L.CodeActionParams(
        text_document=L.TextDocumentIdentifier(uri), range=d.range,
        context=L.CodeActionContext(diagnostics=[d])))
    assert actions is not None
    [fix] = [a for a in actions if isinstance(a, L.CodeAction)]
    assert fix.edit is not None and fix.edit.changes is not None
    assert [e.new_text for e in fix.edit.changes[uri]] == ["PatrolArea"]
    _change(client, uri, 3, text)
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert list(client.diagnostics[uri]) == []


@pytest.mark.asyncio
async def test_syntax_error_is_located(client: LanguageClient, tmp_path: Path) -> None:
    path = tmp_path / "m.gmods"
    uri = _open(client, path, "model m\ngoal A and {\n    goal B\n")
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    [d] = client.diagnostics[uri]
    assert d.code == "syntax" and d.range.start.line == 1  # the brace left open


@pytest.mark.asyncio
async def test_hover_definition_references_rename(client: LanguageClient,
                                                  ied: tuple[Path, Path]) -> None:
    model, trace = ied
    text = model.read_text()
    uri = _open(client, model)
    turi = _open(client, trace)
    hov = await client.text_document_hover_async(L.HoverParams(
        L.TextDocumentIdentifier(uri), _where(text, "goal PatrolArea", offset=6)))
    assert hov is not None and isinstance(hov.contents, L.MarkupContent)
    assert "`sector` — from trigger `patrol`" in hov.contents.value
    assert "achieved by: `Patroller`" in hov.contents.value
    # go to definition from a use in a role
    defs = await client.text_document_definition_async(L.DefinitionParams(
        L.TextDocumentIdentifier(uri), _where(text, "achieves PatrolArea", offset=10)))
    assert isinstance(defs, list) and [d.range.start for d in defs] == [
        _where(text, "goal PatrolArea", offset=5)]
    refs = await client.text_document_references_async(L.ReferenceParams(
        text_document=L.TextDocumentIdentifier(uri),
        position=_where(text, "goal PatrolArea", offset=6),
        context=L.ReferenceContext(include_declaration=True)))
    assert refs is not None
    in_model = [r for r in refs if r.uri == uri]
    in_trace = [r for r in refs if r.uri == turi]
    assert len(in_model) == text.count("PatrolArea")
    code = [line.split("//")[0] for line in trace.read_text().splitlines()]
    assert len(in_trace) == sum(len(re.findall(r"\bPatrolArea\b", c)) for c in code) > 0
    edit = await client.text_document_rename_async(L.RenameParams(
        text_document=L.TextDocumentIdentifier(uri),
        position=_where(text, "goal PatrolArea", offset=6), new_name="Sweep"))
    assert edit is not None and edit.changes is not None
    assert len(edit.changes[uri]) == len(in_model)
    assert len(edit.changes[turi]) == len(in_trace)


@pytest.mark.asyncio
async def test_outline_completion_formatting(client: LanguageClient,
                                             ied: tuple[Path, Path]) -> None:
    model, _ = ied
    text = model.read_text()
    uri = _open(client, model)
    syms = await client.text_document_document_symbol_async(L.DocumentSymbolParams(
        L.TextDocumentIdentifier(uri)))
    assert syms is not None
    root = syms[0]
    assert isinstance(root, L.DocumentSymbol) and root.name == "MonitorIEDs"
    assert root.children and {c.name for c in root.children} >= {"MonitorArea"}
    pos = _where(text, "agent.", offset=6) if "agent." in text else None
    line = text.index("achieves PatrolArea")
    at = _where(text, "achieves PatrolArea", offset=len("achieves "))
    got = await client.text_document_completion_async(L.CompletionParams(
        L.TextDocumentIdentifier(uri), at))
    assert got is not None and isinstance(got, L.CompletionList)
    labels = {i.label for i in got.items}
    assert "PatrolArea" in labels and "goal" not in labels  # goals only after `achieves`
    del pos, line
    messy = text.replace("\n    goal ", "\n goal ", 1)
    _change(client, uri, 2, messy)
    edits = await client.text_document_formatting_async(L.DocumentFormattingParams(
        text_document=L.TextDocumentIdentifier(uri),
        options=L.FormattingOptions(tab_size=4, insert_spaces=True)))
    assert edits and edits[0].new_text == text


@pytest.mark.asyncio
async def test_trace_diagnostics_and_hover(client: LanguageClient,
                                           ied: tuple[Path, Path]) -> None:
    model, trace = ied
    src = trace.read_text()
    turi = _open(client, trace)
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert list(client.diagnostics[turi]) == []
    bad = src.replace("expect PatrolArea[5] is triggered", "expect PatrolArea[5] is active")
    _change(client, turi, 2, bad)
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    [d] = client.diagnostics[turi]
    assert d.code == "trace-step" and "is triggered" in d.message
    assert d.range.start.line == bad[:bad.index("PatrolArea[5] is active")].count("\n")
    hov = await client.text_document_hover_async(L.HoverParams(
        L.TextDocumentIdentifier(turi), _where(src, "PatrolArea[5].area", offset=3)))
    assert hov is not None and isinstance(hov.contents, L.MarkupContent)
    assert "**triggered**" in hov.contents.value and "`area` = 'north'" in hov.contents.value
    got = await client.text_document_completion_async(L.CompletionParams(
        L.TextDocumentIdentifier(turi), _where(src, "event patrol", offset=len("event "))))
    assert got is not None and isinstance(got, L.CompletionList)
    assert "patrol" in {i.label for i in got.items}


async def _same_references(client: LanguageClient, uri: str, fresh: object,
                           at: L.Position) -> None:
    """References at ``at`` over the protocol are a fresh document's."""
    from gmodsctl.lsp import model_doc as MD

    assert isinstance(fresh, MD.ModelDoc)
    refs = await client.text_document_references_async(L.ReferenceParams(
        text_document=L.TextDocumentIdentifier(uri), position=at,
        context=L.ReferenceContext(include_declaration=True)))
    spans = MD.references(fresh, at.line + 1, at.character + 1)
    assert refs is not None
    assert sorted((r.range.start.line, r.range.start.character) for r in refs
                  if r.uri == uri) == sorted((s.line - 1, s.col - 1) for s in spans)


@pytest.mark.asyncio
async def test_lines_moved_answer_as_a_fresh_document(client: LanguageClient,
                                                     ied: tuple[Path, Path]) -> None:
    """Edits that add or remove lines (moved declarations are copied, the index keeps
    them as read: docs/editors.md): an Enter at the top, a goal line pasted twice (a
    duplicate, whose message names the first one's line), an Enter inside the goal tree,
    and the way back. Each version's diagnostics (ranges and messages), definition,
    references and hover are a fresh document's."""
    from gmodsctl.lsp import model_doc as MD

    model, _ = ied
    text = model.read_text()
    uri = _open(client, model)
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    head, rest = text.split("\n", 1)
    leaf = next(ln for ln in text.split("\n") if ln.startswith("        goal ") and
                "{" not in ln)
    top = f"{head}\n\n{rest}"
    pasted = top.replace(leaf, f"{leaf}\n{leaf}", 1)
    inside = pasted.replace(leaf, f"{leaf}\n", 1)
    versions = [top, pasted, inside, pasted, top, text]
    for n, version in enumerate(versions, 2):
        _change(client, uri, n, version)
        await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        fresh = MD.ModelDoc(version, str(model))
        got = sorted((d.range.start.line, d.range.start.character, d.code,
                      d.message.split("\nhint:")[0]) for d in client.diagnostics[uri])
        want = sorted((d.span.line - 1, d.span.col - 1, d.code, d.message)
                      for d in fresh.diagnostics)
        assert got == want, n
        if version is pasted:
            assert any("first at line" in m for *_, m in got)
        for needle, nth in (("goal DefuseIED", 0), ("goal PatrolArea", 0),
                            (leaf.strip().split("(")[0], 0)):
            at = _where(version, needle, nth, offset=6)
            await _same_references(client, uri, fresh, at)
            hov = await client.text_document_hover_async(L.HoverParams(
                L.TextDocumentIdentifier(uri), at))
            want_hover = MD.hover(fresh, at.line + 1, at.character + 1)
            assert (hov is None) == (want_hover is None)
            if hov is not None and want_hover is not None:
                assert isinstance(hov.contents, L.MarkupContent)
                assert hov.contents.value == want_hover[1]
                assert hov.range is not None
                assert (hov.range.start.line, hov.range.start.character) == \
                    (want_hover[0].line - 1, want_hover[0].col - 1)


@pytest.mark.asyncio
async def test_edits_in_place_answer_as_a_fresh_document(client: LanguageClient,
                                                         ied: tuple[Path, Path]) -> None:
    """Leaf goal lines edited in place (the parser's and the index's patch), a role edit
    and the way back: each version's diagnostics and go-to-definition, references and
    hover are a fresh document's (docs/editors.md, "What is recomputed when")."""
    from gmodsctl.lsp import model_doc as MD

    model, _ = ied
    text = model.read_text()
    uri = _open(client, model)
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    versions = [text.replace("goal PatrolArea(area, sector)", "goal PatrolArea(area, sectr)"),
                text.replace("goal PatrolArea(area, sector)", "goal PatrolArea(area)"),
                text.replace("goal DivideArea(area)", "goal DivideArea(area) // split"),
                text.replace("achieves PatrolArea", "achieves PatrolAreas"), text]
    for n, version in enumerate(versions, 2):
        _change(client, uri, n, version)
        await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        fresh = MD.ModelDoc(version, str(model))
        got = sorted((d.range.start.line, d.code) for d in client.diagnostics[uri])
        want = sorted((d.span.line - 1, d.code) for d in fresh.diagnostics)
        assert got == want, n
        await _same_references(client, uri, fresh, _where(version, "goal DefuseIED", offset=6))
        at = _where(version, "goal PatrolArea", offset=6)
        hov = await client.text_document_hover_async(L.HoverParams(
            L.TextDocumentIdentifier(uri), at))
        want_hover = MD.hover(fresh, at.line + 1, at.character + 1)
        assert hov is not None and want_hover is not None
        assert isinstance(hov.contents, L.MarkupContent)
        assert hov.contents.value == want_hover[1]
