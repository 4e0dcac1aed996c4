"""The simulator's journal: every operation of a session, one line each, fsynced, so a
killed session loses nothing (issue 28: resuming must never lose work).

- One writer: a session holds an exclusive lock (``JOURNAL.lock``, with its pid) for its
  whole life; a second session on the same journal gets the next free name and is told.
- Reading: a regular file only (not a folder, a device or a FIFO), at most 64 MiB,
  strictly UTF-8; a last line without its newline was torn mid-write and is reported, not
  run (its prefix may spell another operation).
- Replaying: lines are trace operations only - a REPL command found in a journal
  (``save``, ``undo``, ...) is reported, never run - and the replay stops at the first line
  that does not parse or is refused. A journal that did not replay cleanly is never
  rewritten: the user chooses (``--resume --upto N`` keeps the clean prefix, after the
  original is copied aside).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import IO, TYPE_CHECKING

from gmodsctl._dataclass import dataclass

if TYPE_CHECKING:
    from gmodsctl.sim.session import Session

MAX_JOURNAL_BYTES = 64 * 1024 * 1024


class JournalError(Exception):
    """The journal cannot be used as given (the CLI's usage error)."""


class ReplayError(JournalError):
    """The journal's content did not replay cleanly (exit 1: the data, not the usage)."""


@dataclass
class Lines:
    lines: list[str]
    problem: tuple[int, str] | None = None
    """(line number, why) of the first line that cannot be read."""


def check_path(path: Path) -> None:
    """A journal path names a regular file or nothing yet."""
    try:
        st = path.stat()
    except FileNotFoundError:
        return
    except OSError as err:
        raise JournalError(f"journal {path}: {err.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise JournalError(f"journal {path} is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise JournalError(f"journal {path} is not a regular file")


def read(path: Path) -> Lines:
    check_path(path)
    try:
        size = path.stat().st_size
        if size > MAX_JOURNAL_BYTES:
            raise JournalError(f"journal {path} is larger than "
                               f"{MAX_JOURNAL_BYTES // 2**20} MiB")
        with open(path, "rb") as f:
            data = f.read(MAX_JOURNAL_BYTES + 1)
    except OSError as err:
        raise JournalError(f"journal {path}: {err.strerror}") from None
    out: list[str] = []
    raw = data.split(b"\n")
    torn = raw[-1] != b""
    for i, line in enumerate(raw[:-1] if not torn else raw, start=1):
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError as err:
            return Lines(out, (i, f"not UTF-8 at byte {err.start + 1} of the line (torn "
                                  "inside a character, or not a journal)"))
        if torn and i == len(raw):
            return Lines(out, (i, "the last line has no newline: it was torn mid-write "
                                  f"(`{text[:60]}`), so it is not run"))
        out.append(text.rstrip("\r"))
    return Lines(out)


def replay(session: Session, lines: list[str]) -> tuple[int, tuple[int, str] | None]:
    """Runs the operations of ``lines`` on ``session`` up to the first bad one: (how many
    lines replayed cleanly, (line, why) of the first that did not)."""
    done = 0
    for i, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("//"):
            done = i
            continue
        word = text.split(None, 1)[0]
        if session.is_command(word):
            return done, (i, f"`{text[:60]}` is a simulator command, not an operation: a "
                             "journal holds operations only, so it is not run")
        reply = session.operation(text)
        if not reply.ok:
            why = reply.text.splitlines()[0] if reply.text else "refused"
            return done, (i, f"`{text[:60]}`: {why}")
        done = i
    return done, None


class Lock:
    """An exclusive lock on a journal for the life of a session (POSIX ``flock``; where
    there is none, no lock)."""

    def __init__(self, journal: Path) -> None:
        self.path = journal.with_name(journal.name + ".lock")
        self.file: IO[str] | None = None

    def acquire(self) -> int | None:
        """None when locked by us; else the pid written by the holder (0 if unknown)."""
        try:
            import fcntl
        except ImportError:   # not POSIX: no lock
            return None
        f = open(self.path, "a+", encoding="utf-8")
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.seek(0)
            text = f.read().strip()
            f.close()
            return int(text) if text.isdigit() else 0
        f.seek(0)
        f.truncate()
        f.write(str(os.getpid()))
        f.flush()
        self.file = f
        return None

    def release(self) -> None:
        """Unlocks (the lock file stays: removing it would race with a session opening
        it)."""
        if self.file is not None:
            self.file.close()
            self.file = None


def aside(path: Path) -> Path:
    """The first free ``NAME.1``, ``NAME.2``, ... beside ``path``."""
    n = 1
    while path.with_name(f"{path.name}.{n}").exists():
        n += 1
    return path.with_name(f"{path.name}.{n}")


def claim(path: Path) -> tuple[Path, Lock, str | None]:
    """Lock ``path`` or, when another session holds it, the first free sibling name:
    (the journal this session writes, its lock, a note for the user)."""
    lock = Lock(path)
    holder = lock.acquire()
    if holder is None:
        return path, lock, None
    n = 2
    while True:
        other = path.with_name(f"{path.stem}-{n}{path.suffix}")
        if not other.exists():
            lk = Lock(other)
            if lk.acquire() is None:
                who = f" (pid {holder})" if holder else ""
                return other, lk, (f"journal {path} is in use by another session{who}; "
                                   f"this session's journal is {other}")
        n += 1
