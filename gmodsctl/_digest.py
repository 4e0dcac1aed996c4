"""SHA-256 and HMAC-SHA256 without loading OpenSSL, for start-up time (issue 24, target 2).

`import hashlib` (and `hmac`, which imports it) loads OpenSSL's `_hashlib`: 3-5 ms of a
`check` or `run` start, for the few digests the result cache and its seals take. CPython
ships its own SHA-256 as the built-in module `_sha256` (what `hashlib` falls back to);
this module uses it where it exists and `hashlib` otherwise. The HMAC is RFC 2104's,
exactly as `hmac.new(key, msg, hashlib.sha256)` computes it (`tests/test_digest.py`
compares the two), so seals made before and after this module are the same bytes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, cast


class Hash(Protocol):
    """What the cache uses of a ``hashlib`` object."""

    def update(self, data: bytes, /) -> None: ...
    def digest(self) -> bytes: ...
    def hexdigest(self) -> str: ...


_BLOCK = 64
"""SHA-256's block size in bytes (RFC 2104's B)."""


def _constructor() -> Callable[..., Hash]:
    try:
        from _sha256 import sha256 as built_in  # type: ignore[import-not-found]
    except ImportError:      # an interpreter built without it (or 3.12+, where it is _sha2)
        try:
            from _sha2 import sha256 as built_in  # type: ignore[import-not-found]
        except ImportError:
            from hashlib import sha256 as built_in
    return cast("Callable[..., Hash]", built_in)


sha256: Callable[..., Hash] = _constructor()
"""`hashlib.sha256`'s interface: sha256(data=b"") with update, digest and hexdigest."""

_IPAD = bytes(x ^ 0x36 for x in range(256))
_OPAD = bytes(x ^ 0x5C for x in range(256))
"""Tables for `bytes.translate`: each byte XOR ipad / opad (as `hmac` builds them)."""


def hmac_sha256(key: bytes, msg: bytes) -> bytes:
    """HMAC-SHA256 of ``msg`` under ``key`` (RFC 2104)."""
    if len(key) > _BLOCK:
        key = sha256(key).digest()
    key = key.ljust(_BLOCK, b"\0")
    inner = sha256(key.translate(_IPAD))
    inner.update(msg)
    outer = sha256(key.translate(_OPAD))
    outer.update(inner.digest())
    return outer.digest()


def equal(a: bytes, b: bytes) -> bool:
    """Constant-time comparison (`hmac.compare_digest`, which is this same function)."""
    from _operator import _compare_digest

    return bool(_compare_digest(a, b))
