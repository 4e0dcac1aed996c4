"""aT3 names are free text ("Be Super Holon"); the language needs identifiers.

``identifier`` is deterministic and the identity on identifiers that are not keywords, so
a model exported and imported again keeps its names; the original text is kept as a
``@label`` annotation wherever it differs."""

from __future__ import annotations

import unicodedata

from gmodsctl import _regex

KEYWORDS = frozenset("""model title goal trigger capability attribute characteristic table pmf
role agenttype agent agents and or in precedes moderates utilizes achieves requires needs uses
contains goodness gains when possesses has quality quantity unbounded higher lower if then else
let not sum count""".split())

_IDENT = _regex.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_WORD = _regex.compile(r"[A-Za-z0-9_]+")


def identifier(text: str) -> str:
    """Words joined, each after the first with a capital initial; accents folded to ASCII;
    a leading digit or a keyword gets an underscore."""
    if _IDENT.match(text) and text not in KEYWORDS:
        return text
    ascii_text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode()
    words = _WORD.findall(ascii_text)
    if not words:
        return "_" + "".join(f"{ord(c):x}" for c in text)[:24] if text else "_"
    out = words[0] + "".join(w[:1].upper() + w[1:] for w in words[1:])
    if out[0].isdigit():
        out = "_" + out
    if out in KEYWORDS:
        out += "_"
    return str(out)
