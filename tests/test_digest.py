"""The built-in SHA-256 and HMAC are the standard library's (the cache's seals and keys
must not change with where the digest comes from)."""

from __future__ import annotations

import hashlib
import hmac

from hypothesis import given
from hypothesis import strategies as st

from gmodsctl import _digest


@given(st.binary(max_size=300), st.binary(max_size=2000))
def test_hmac_is_rfc_2104(key: bytes, msg: bytes) -> None:
    assert _digest.hmac_sha256(key, msg) == hmac.new(key, msg, hashlib.sha256).digest()


@given(st.binary(max_size=2000), st.binary(max_size=200))
def test_sha256_is_hashlibs(a: bytes, b: bytes) -> None:
    h = _digest.sha256(a)
    h.update(b)
    assert h.hexdigest() == hashlib.sha256(a + b).hexdigest()


def test_key_lengths_at_the_block_edge() -> None:
    for n in (0, 63, 64, 65, 128):
        key = bytes(range(n % 256)) if n < 256 else b"k" * n
        key = (key * 2)[:n]
        assert _digest.hmac_sha256(key, b"m") == hmac.new(key, b"m", hashlib.sha256).digest()


def test_equal() -> None:
    assert _digest.equal(b"abc", b"abc") and not _digest.equal(b"abc", b"abd")
    assert not _digest.equal(b"abc", b"ab")
