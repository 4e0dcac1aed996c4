"""What the language server reads from disk, and how much it analyses live (issue 28:
hover on ``file:///dev/zero`` grew until MemoryError; a FIFO named ``x.gmods`` blocked the
server forever). The CLI's rules apply: regular files only, a size limit, strict UTF-8,
and a read that can never block."""

from __future__ import annotations

import os
import stat
from pathlib import Path

LIVE_LIMIT = 4 * 1024 * 1024
"""The largest document analysed as it is typed (a 10,000-goal model is about 1 MB);
larger ones get one diagnostic saying so, and `gmodsctl check` checks them."""


class Unreadable(Exception):
    """A file the server will not read: why, in words."""


def read_text(path: Path, limit: int = LIVE_LIMIT) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes (BOM removed)."""
    try:
        st = os.stat(path)
    except OSError as err:
        raise Unreadable(f"{path}: {err.strerror or err}") from None
    if not stat.S_ISREG(st.st_mode):
        raise Unreadable(f"{path} is not a regular file")
    if st.st_size > limit:
        raise Unreadable(f"{path} is larger than {limit // 2**20} MiB")
    try:
        # O_NONBLOCK: should it have become a FIFO since the stat, opening does not wait
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as err:
        raise Unreadable(f"{path}: {err.strerror or err}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise Unreadable(f"{path} is not a regular file")
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(limit + 1)
    finally:
        os.close(fd)
    if len(data) > limit:
        raise Unreadable(f"{path} is larger than {limit // 2**20} MiB")
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError:
        raise Unreadable(f"{path} is not UTF-8 text") from None
