""""Did you mean" for misspelt names (keys, goals, events, ...)."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate most like ``name``, when one is close enough to be a misspelling."""
    pool = sorted(set(candidates) - {name})
    found = difflib.get_close_matches(name, pool, n=1, cutoff=0.75)
    if found:
        return found[0]
    folded = {c.lower(): c for c in pool}
    return folded.get(name.lower())


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` or the empty string."""
    best = closest(name, candidates)
    return f" (did you mean '{best}'?)" if best is not None else ""
