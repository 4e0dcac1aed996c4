"""Locating the shipped ``.lark`` files: ``gmodsctl/grammar`` in a wheel, ``grammar/``
at the top of a source checkout (editable installs)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

_HERE = Path(__file__).resolve().parent.parent


@cache
def grammar_text(name: str) -> str:
    for folder in (_HERE / "grammar", _HERE.parent / "grammar"):
        path = folder / name
        if path.is_file():
            return path.read_text(encoding="utf-8")
    raise FileNotFoundError(f"grammar {name} is not installed next to gmodsctl")


def cache_file(name: str, text: str) -> str | bool:
    """Where lark may keep the analysed grammar (built once: 0.15 s a start otherwise):
    ``$XDG_CACHE_HOME/gmodsctl`` or ``~/.cache/gmodsctl``, one file per grammar text and
    lark version. False (no cache) when that folder cannot be written - a read-only home
    still works, only slower. ``GMODSCTL_NO_CACHE=1`` turns it off."""
    import hashlib
    import os

    if os.environ.get("GMODSCTL_NO_CACHE"):
        return False
    try:
        import lark

        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gmodsctl"
        base.mkdir(parents=True, exist_ok=True)
        probe = base / ".writable"
        probe.touch()
        digest = hashlib.sha256(f"{lark.__version__}\0{name}\0{text}".encode()).hexdigest()
        return str(base / f"{name}-{digest[:16]}.lark-cache")
    except OSError:
        return False
