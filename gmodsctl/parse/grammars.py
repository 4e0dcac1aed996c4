"""Locating the shipped ``.lark`` files: ``gmodsctl/grammar`` in a wheel, ``grammar/``
at the top of a source checkout (editable installs)."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lark import Lark

_HERE = Path(__file__).resolve().parent.parent


@cache
def grammar_text(name: str) -> str:
    for folder in (_HERE / "grammar", _HERE.parent / "grammar"):
        path = folder / name
        if path.is_file():
            return path.read_text(encoding="utf-8")
    raise FileNotFoundError(f"grammar {name} is not installed next to gmodsctl")


def lark_parser(name: str, text: str, **options: Any) -> Lark:
    """The LALR parser of a grammar, its analysed tables kept between runs (built once:
    0.15 s a start otherwise) in a sealed file of the private cache folder
    (:mod:`gmodsctl.parse.store`): a file that is not sealed with this user's key - planted,
    restored from elsewhere, truncated - is ignored and rebuilt, never unpickled.
    ``GMODSCTL_NO_CACHE=1`` turns it off."""
    import hashlib
    import io

    import lark
    from lark.lark import _LOAD_ALLOWED_OPTIONS

    from gmodsctl.parse import store

    at_load = {k: v for k, v in options.items() if k in _LOAD_ALLOWED_OPTIONS}
    where = store.cache_dir()
    path = None
    if where is not None:
        fixed = sorted((k, repr(v)) for k, v in options.items() if k not in at_load)
        digest = hashlib.sha256(f"{lark.__version__}\0{name}\0{fixed}\0{text}".encode())
        path = where / f"{name}-{digest.hexdigest()[:16]}.sealed"
        payload = store.read_sealed(path, f"grammar {name}")
        if payload is not None:
            try:
                inst = lark.Lark.__new__(lark.Lark)
                return inst._load(io.BytesIO(payload), **at_load)
            except Exception:   # a sealed file of another lark version's layout: rebuild
                pass
    parser = lark.Lark(text, **options)
    if path is not None:
        buf = io.BytesIO()
        parser.save(buf, _LOAD_ALLOWED_OPTIONS)
        store.write_sealed(path, f"grammar {name}", buf.getvalue())
    return parser
