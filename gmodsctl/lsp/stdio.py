"""The language server's stdin, read ahead by a thread (issue 24, target 1).

pygls reads a message only once the one before it has been handled. A client that sends
while the server is busy (the first edit right after didOpen, while the server builds the
symbol index; keystrokes during a long analysis) then blocks in its write after the
pipe's 64 KiB: at 10,000 goals an editor with full-text sync sends 1 MB a change, and
that megabyte crossed the pipe only after the busy handler returned, 50-160 ms in 64 KiB
round trips before the edit could even be parsed. :class:`ReadAhead` drains the pipe as
the client writes, into memory, and gives pygls's reader the same ``readline`` and
``read`` it calls on ``sys.stdin.buffer``: the bytes and their order are unchanged, only
when they leave the pipe is. At most :data:`AHEAD` bytes are held unread (then the
thread waits, and the client blocks as before).
"""

from __future__ import annotations

import threading
from typing import BinaryIO

AHEAD = 64 * 1024 * 1024
"""Bytes read ahead at most (a 10,000-goal document is about 1 MB a message)."""

CHUNK = 1024 * 1024


class ReadAhead:
    """``readline`` and ``read(n)`` of a binary stream, served from what a daemon thread
    has already read from it (blocking until enough has arrived, or end of file)."""

    def __init__(self, raw: BinaryIO, ahead: int = AHEAD, compact_after: int = CHUNK,
                 chunk: int = CHUNK) -> None:
        self._raw = raw
        self._ahead = ahead
        self._compact_after = compact_after
        """What was read is dropped from the buffer once it is more than this (and more
        than what is left)."""
        self._chunk_size = chunk
        self._buf = bytearray()
        self._pos = 0
        self._eof = False
        self._wanted = False
        """A reader waits for more than is held: the pump reads past ``ahead`` for it."""
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._pump, name="gmodsctl-stdin",
                                        daemon=True)
        self._thread.start()

    def _chunk(self) -> bytes:
        """What the stream has now, in one read. A buffered file is read below its buffer
        (its raw file: the server's stdin, which nothing read before): a daemon thread
        blocked inside a BufferedReader holds its lock, and the interpreter aborts at
        exit on it ("could not acquire lock ... at interpreter shutdown")."""
        raw = getattr(self._raw, "raw", None)
        if raw is not None:
            return raw.read(self._chunk_size) or b""
        read1 = getattr(self._raw, "read1", None)
        return read1(self._chunk_size) if read1 is not None else \
            self._raw.read(self._chunk_size)

    def _pump(self) -> None:
        while True:
            with self._cond:
                while len(self._buf) - self._pos >= self._ahead and not self._wanted:
                    self._cond.wait()
            try:
                data = self._chunk()
            except OSError:
                data = b""
            with self._cond:
                if not data:
                    self._eof = True
                else:
                    if self._pos > self._compact_after and self._pos * 2 > len(self._buf):
                        del self._buf[:self._pos]      # what was read: dropped
                        self._pos = 0
                    self._buf += data
                self._cond.notify_all()
            if not data:
                return

    def pending(self) -> bool:
        """Bytes have arrived that nobody has read yet (a message is waiting)."""
        return len(self._buf) > self._pos

    def readline(self) -> bytes:
        """Up to and including the next newline (all that is left at end of file)."""
        with self._cond:
            seen = 0        # bytes past the read position searched already (relative: the
            while True:     # pump may drop what was read, and move the rest, meanwhile)
                at = self._buf.find(b"\n", self._pos + seen)
                if at >= 0:
                    return self._take(at + 1 - self._pos)
                if self._eof:
                    return self._take(len(self._buf) - self._pos)
                seen = len(self._buf) - self._pos
                self._wait()

    def read(self, n: int = -1) -> bytes:
        """``n`` bytes (fewer only at end of file); all until end of file when ``n`` < 0."""
        with self._cond:
            while not self._eof and (n < 0 or len(self._buf) - self._pos < n):
                self._wait()
            left = len(self._buf) - self._pos
            return self._take(left if n < 0 else min(n, left))

    def _wait(self) -> None:
        self._wanted = True
        self._cond.notify_all()
        self._cond.wait()
        self._wanted = False

    def _take(self, k: int) -> bytes:
        with memoryview(self._buf) as view:     # (released before the pump resizes it)
            out = bytes(view[self._pos:self._pos + k])
        self._pos += k
        self._cond.notify_all()     # room for the pump again
        return out
