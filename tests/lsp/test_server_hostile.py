"""The server under hostile requests (issue 28): it reads only regular files within the
limits, never blocks on a FIFO or a device, degrades on huge documents, answers bad
positions with an error, ignores changes to documents never opened, and refuses in words
(no traceback in the response). Each case then checks the server still answers."""

from __future__ import annotations

import asyncio
import os
import sys
from pathlib import Path

import pytest
from lsprotocol import types as L
from pygls.exceptions import JsonRpcException
from pytest_lsp import LanguageClient

from gmodsctl.lsp.server import uri_of
from tests.lsp.test_server import _change, _open

ROOT = Path(__file__).resolve().parents[2]


async def _alive(client: LanguageClient, tmp: Path) -> None:
    """The server still answers a plain request, quickly."""
    ok = tmp / "alive.gmods"
    ok.write_text("model m\ngoal A\n")
    uri = _open(client, ok)
    got = await asyncio.wait_for(client.text_document_document_symbol_async(
        L.DocumentSymbolParams(L.TextDocumentIdentifier(uri))), 20)
    assert got and got[0].name in ("m", "A")


async def _hover(client: LanguageClient, uri: str, line: int = 0, col: int = 0) -> object:
    return await asyncio.wait_for(client.text_document_hover_async(L.HoverParams(
        L.TextDocumentIdentifier(uri), L.Position(line, col))), 20)


@pytest.mark.asyncio
async def test_unopened_devices_and_fifos_are_refused(client: LanguageClient,
                                                      tmp_path: Path) -> None:
    fifo = tmp_path / "x.gmods"
    os.mkfifo(fifo)
    for uri in ("file:///dev/zero", uri_of(fifo), "file:///dev/stdin"):
        with pytest.raises(JsonRpcException) as err:
            await _hover(client, uri)
        assert "not a regular file" in str(err.value) or "cannot be read" in str(err.value)
        assert "Traceback" not in str(err.value.data or "")
    await _alive(client, tmp_path)


@pytest.mark.asyncio
async def test_a_trace_whose_model_line_names_a_device_or_fifo(client: LanguageClient,
                                                               tmp_path: Path) -> None:
    fifo = tmp_path / "m.gmods"
    os.mkfifo(fifo)
    for i, target in enumerate(("/dev/zero", "/dev/stdin", str(fifo))):
        uri = _open(client, tmp_path / f"t{i}.trace", f'model "{target}"\nstart\n')
        for _ in range(200):
            if client.diagnostics.get(uri):
                break
            await asyncio.sleep(0.1)
        msgs = " ".join(d.message for d in client.diagnostics.get(uri, []))
        assert "regular file" in msgs, msgs
    await _alive(client, tmp_path)


@pytest.mark.asyncio
async def test_workspace_symbols_skip_fifos(tmp_path: Path) -> None:
    """A FIFO named like a model inside the workspace folder does not block the scan."""
    from gmodsctl.lsp.server import _disk_doc

    fifo = tmp_path / "x.gmods"
    os.mkfifo(fifo)
    assert _disk_doc(uri_of(fifo)) is None      # immediate, not a blocked read


@pytest.mark.asyncio
async def test_a_huge_document_degrades(client: LanguageClient, tmp_path: Path) -> None:
    model = tmp_path / "huge.gmods"
    uri = _open(client, model, "model m\ngoal A\n")
    await client.wait_for_notification(L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    big = "model m\n" + "goal A\n" * (3 * 2 ** 20)     # 21 MB
    t0 = asyncio.get_running_loop().time()
    _change(client, uri, 2, big)
    await asyncio.wait_for(client.wait_for_notification(
        L.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS), 60)
    [d] = client.diagnostics[uri]
    assert "too large for live analysis" in d.message
    with pytest.raises(JsonRpcException, match="too large"):
        await _hover(client, uri, 1, 1)
    assert asyncio.get_running_loop().time() - t0 < 60
    await _alive(client, tmp_path)


class RawClient:
    """The server over raw JSON-RPC: what a broken client can send (a typed client
    refuses to build such positions)."""

    def __init__(self) -> None:
        import subprocess
        self.p = subprocess.Popen([sys.executable, "-m", "gmodsctl.cli", "lsp"],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL)
        self.buf = b""

    def send(self, obj: dict[str, object]) -> None:
        import json
        body = json.dumps(obj).encode()
        assert self.p.stdin is not None
        self.p.stdin.write(f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
        self.p.stdin.flush()

    def recv(self, timeout: float = 20) -> dict[str, object] | None:
        import json
        import select
        import time
        assert self.p.stdout is not None
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            head, sep, rest = self.buf.partition(b"\r\n\r\n")
            if sep:
                n = int(head.split(b"\r\n")[0].split(b":")[1])
                if len(rest) >= n:
                    self.buf = rest[n:]
                    got: dict[str, object] = json.loads(rest[:n])
                    return got
            ready, _, _ = select.select([self.p.stdout], [], [], 0.2)
            if ready:
                self.buf += os.read(self.p.stdout.fileno(), 65536)
        return None

    def answer(self, msg_id: int) -> dict[str, object] | None:
        while True:
            got = self.recv()
            if got is None or got.get("id") == msg_id:
                return got


def test_bad_positions_get_an_error_response() -> None:
    c = RawClient()
    try:
        c.send({"jsonrpc": "2.0", "id": 1, "method": "initialize",
                "params": {"capabilities": {}, "rootUri": None, "processId": None}})
        assert c.answer(1) is not None
        c.send({"jsonrpc": "2.0", "method": "initialized", "params": {}})
        uri = "file:///tmp/gmodsctl-positions.gmods"
        c.send({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {
            "textDocument": {"uri": uri, "languageId": "gmods", "version": 1,
                             "text": "model m\ngoal A\n"}}})
        for i, (line, col) in enumerate(((-1, 0), (0, -5), (2 ** 31, 0), (0, 2 ** 40)),
                                        start=2):
            c.send({"jsonrpc": "2.0", "id": i, "method": "textDocument/hover", "params": {
                "textDocument": {"uri": uri}, "position": {"line": line, "character": col}}})
            got = c.answer(i)
            assert got is not None, "no answer: silence"
            err = got.get("error")
            assert isinstance(err, dict) and err["code"] == -32602, got
            assert "Position" in str(err["message"]) and not err.get("data")
        c.send({"jsonrpc": "2.0", "id": 99, "method": "textDocument/hover", "params": {
            "textDocument": {"uri": uri}, "position": {"line": 1, "character": 5}}})
        got = c.answer(99)
        assert got is not None and "result" in got      # still serving
    finally:
        c.p.kill()
        c.p.wait()


@pytest.mark.asyncio
async def test_a_change_to_an_unopened_document_is_ignored(client: LanguageClient,
                                                           tmp_path: Path) -> None:
    ghost = uri_of(tmp_path / "never-opened.gmods")
    _change(client, ghost, 2, "model m\n")
    await asyncio.sleep(0.5)
    assert not client.messages or all("KeyError" not in m.message for m in client.messages)
    await _alive(client, tmp_path)


@pytest.mark.asyncio
async def test_a_refused_rename_carries_no_traceback(client: LanguageClient,
                                                     tmp_path: Path) -> None:
    model = tmp_path / "m.gmods"
    uri = _open(client, model, "model m\ngoal A\ngoal B\n")
    with pytest.raises(JsonRpcException) as err:
        await asyncio.wait_for(client.text_document_rename_async(L.RenameParams(
            L.TextDocumentIdentifier(uri), L.Position(1, 5), "B")), 20)
    assert not err.value.data, err.value.data
    assert "Traceback" not in err.value.message
