"""Private, authenticated cache files (issue 28: a planted cache file must neither run code
nor make a failing check pass). docs/cli.md, "Caches and their threat model".

- Folders are made 0700 and used only when they are real directories owned by this user
  and not group- or world-writable; otherwise nothing is read or written (a miss).
- Every file is sealed: ``MAGIC || HMAC-SHA256(key, purpose || payload) || payload``. The
  key is 32 random bytes in ``$XDG_STATE_HOME/gmodsctl/cache-key`` (else
  ``~/.local/state/gmodsctl/cache-key``), created 0600 - *outside* the cache folder, so a
  cache folder shared between users or restored by CI from another machine or job carries
  no key that makes its entries valid here: they are all misses.
- A file is unsealed (and, for the grammar tables, unpickled) only after its tag checks.
"""

from __future__ import annotations

import os
import stat
from functools import cache
from pathlib import Path

from gmodsctl._digest import equal, hmac_sha256

MAGIC = b"gmodsctl-sealed-1\n"
_TAG = 32


def _private_dir(path: Path) -> bool:
    """Whether ``path`` is a directory only this user can write (made 0700 if missing)."""
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = os.lstat(path)
    except OSError:
        return False
    if not stat.S_ISDIR(st.st_mode):
        return False
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return False
    return not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def cache_dir(*sub: str) -> Path | None:
    """``$XDG_CACHE_HOME/gmodsctl[/sub]`` (else ``~/.cache/...``) when private, else None.
    ``GMODSCTL_NO_CACHE=1`` turns every cache off."""
    if os.environ.get("GMODSCTL_NO_CACHE"):
        return None
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gmodsctl"
    path = base.joinpath(*sub)
    for p in (base, path):
        if not _private_dir(p):
            return None
    return path


def key_path() -> Path:
    base = Path(os.environ.get("XDG_STATE_HOME") or Path.home() / ".local" / "state")
    return base / "gmodsctl" / "cache-key"


@cache
def _key(where: str) -> bytes | None:
    path = Path(where)
    if not _private_dir(path.parent):
        return None
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0)
    for _ in range(2):
        try:
            fd = os.open(path, flags)
        except FileNotFoundError:
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL |
                             getattr(os, "O_NOFOLLOW", 0), 0o600)
            except FileExistsError:
                continue      # another process made it first: read theirs
            except OSError:
                return None
            try:
                os.write(fd, os.urandom(32))
            finally:
                os.close(fd)
            continue
        except OSError:
            return None
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode) or st.st_mode & 0o077 or \
                    (hasattr(os, "getuid") and st.st_uid != os.getuid()):
                return None
            data = os.read(fd, 64)
        finally:
            os.close(fd)
        return data if len(data) == 32 else None
    return None


def secret() -> bytes | None:
    """The key that seals cache files, or None (then no cache is used)."""
    return _key(str(key_path()))


def _tag(key: bytes, purpose: str, payload: bytes) -> bytes:
    return hmac_sha256(key, purpose.encode() + b"\0" + payload)


def seal(purpose: str, payload: bytes) -> bytes | None:
    key = secret()
    if key is None:
        return None
    return MAGIC + _tag(key, purpose, payload) + payload


def unseal(purpose: str, blob: bytes) -> bytes | None:
    """The payload when ``blob`` was sealed here for ``purpose``; None otherwise."""
    key = secret()
    if key is None or not blob.startswith(MAGIC) or len(blob) < len(MAGIC) + _TAG:
        return None
    tag, payload = blob[len(MAGIC):len(MAGIC) + _TAG], blob[len(MAGIC) + _TAG:]
    return payload if equal(tag, _tag(key, purpose, payload)) else None


def read_sealed(path: Path, purpose: str, limit: int = 64 << 20) -> bytes | None:
    """A sealed regular file's payload (no symlinks followed), or None."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_size > limit:
            return None
        chunks, left = [], st.st_size + 1
        while left > 0:
            b = os.read(fd, min(left, 1 << 20))
            if not b:
                break
            chunks.append(b)
            left -= len(b)
    except OSError:
        return None
    finally:
        os.close(fd)
    return unseal(purpose, b"".join(chunks))


def write_sealed(path: Path, purpose: str, payload: bytes) -> bool:
    """Atomically write a sealed file (0600); False when it could not be written."""
    blob = seal(purpose, payload)
    if blob is None:
        return False
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC |
                     getattr(os, "O_NOFOLLOW", 0), 0o600)
        try:
            view = memoryview(blob)
            while view:
                view = view[os.write(fd, view):]
        finally:
            os.close(fd)
        os.replace(tmp, path)
        return True
    except OSError:
        try:
            tmp.unlink()
        except OSError:
            pass
        return False
