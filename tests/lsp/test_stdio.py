"""The server's read-ahead stdin gives pygls's reader exactly the stream's bytes, in order,
and drains the pipe while nobody reads (a client's write does not wait for the server)."""

from __future__ import annotations

import io
import os
import random
import threading
import time

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.lsp.stdio import ReadAhead


@settings(max_examples=60, deadline=None)
@given(st.binary(max_size=3000), st.lists(st.integers(-1, 700), max_size=30),
       st.integers(0, 2**32 - 1))
def test_the_reads_are_the_streams(data: bytes, asks: list[int], seed: int) -> None:
    """readline and read(n) in any mix return what BytesIO's do, up to end of file."""
    rng = random.Random(seed)
    ahead = ReadAhead(io.BytesIO(data), ahead=rng.choice([1, 7, 64, 1 << 20]),
                      compact_after=rng.choice([0, 1, 5, 100, 1 << 20]),
                      chunk=rng.choice([1, 3, 17, 4096]))   # dropping what was read, often
    plain = io.BytesIO(data)
    for n in asks:
        if n % 3 == 0:
            assert ahead.readline() == plain.readline()
        else:
            assert ahead.read(n) == plain.read(n)
    assert ahead.read() == plain.read()
    assert ahead.read(5) == b"" and ahead.readline() == b""


def test_a_pipe_is_drained_while_nobody_reads() -> None:
    r, w = os.pipe()
    reader = ReadAhead(os.fdopen(r, "rb"))
    body = b"x" * (3 * 1024 * 1024)          # far beyond the pipe's 64 KiB
    message = b"Content-Length: %d\r\n\r\n" % len(body) + body
    done = threading.Event()

    def client() -> None:
        with os.fdopen(w, "wb") as out:
            out.write(message)
            out.flush()
        done.set()

    threading.Thread(target=client, daemon=True).start()
    # the server is "busy": it reads nothing, yet the client's write completes
    assert done.wait(10), "the client's write waited for the server"
    assert reader.pending()                  # a message is waiting
    assert reader.readline() == b"Content-Length: %d\r\n" % len(body)
    assert reader.readline() == b"\r\n"
    assert reader.read(len(body)) == body
    assert not reader.pending()
    assert reader.readline() == b""          # end of file


def test_a_line_split_across_a_compaction() -> None:
    """A reader waiting for a newline while the pump drops what was read before it and
    moves the rest (a 21 MB message, then the next header: the server hung here)."""
    r, w = os.pipe()
    reader = ReadAhead(os.fdopen(r, "rb"), compact_after=1024, chunk=4096)
    body = b"y" * 50_000
    os.write(w, body + b"abc")
    assert reader.read(len(body)) == body
    got: list[bytes] = []
    t = threading.Thread(target=lambda: got.append(reader.readline()))
    t.start()
    time.sleep(0.05)
    os.write(w, b"d" * 5000 + b"ef\n")      # appended after the drop
    t.join(5)
    assert got == [b"abc" + b"d" * 5000 + b"ef\n"]
    os.close(w)


def test_a_reader_waits_for_what_has_not_arrived() -> None:
    r, w = os.pipe()
    reader = ReadAhead(os.fdopen(r, "rb"))
    got: list[bytes] = []
    t = threading.Thread(target=lambda: got.append(reader.read(6)))
    t.start()
    os.write(w, b"abc")
    time.sleep(0.05)
    assert got == []                          # three bytes are not six
    os.write(w, b"def\n")
    t.join(5)
    assert got == [b"abcdef"] and reader.readline() == b"\n"
    os.close(w)
    assert reader.read() == b""


def test_the_server_exits_cleanly_with_its_reader_thread() -> None:
    """initialize, shutdown, exit: return code 0, and no abort at interpreter shutdown
    (a daemon thread blocked inside a BufferedReader made CPython abort there)."""
    import json
    import subprocess
    import sys

    def frame(msg: dict[str, object]) -> bytes:
        body = json.dumps(msg).encode()
        return b"Content-Length: %d\r\n\r\n" % len(body) + body

    msgs: list[dict[str, object]] = [{"jsonrpc": "2.0", "id": 1, "method": "initialize",
             "params": {"processId": None, "rootUri": None, "capabilities": {}}},
            {"jsonrpc": "2.0", "method": "initialized", "params": {}},
            {"jsonrpc": "2.0", "id": 2, "method": "shutdown", "params": None},
            {"jsonrpc": "2.0", "method": "exit", "params": None}]
    proc = subprocess.Popen([sys.executable, "-m", "gmodsctl.cli", "lsp"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    assert proc.stdin is not None
    proc.stdin.write(b"".join(frame(m) for m in msgs))
    proc.stdin.flush()
    proc.wait(timeout=60)            # stdin still open, as editors and pytest-lsp keep it
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err.decode()
    assert b"Fatal" not in err and b'"id": 2' in out.replace(b'"id":2', b'"id": 2')
