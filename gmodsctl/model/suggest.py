""""Did you mean" for misspelt names (keys, goals, events, ...)."""

from __future__ import annotations

from collections.abc import Iterable

CUTOFF = 0.75


def closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate most like ``name``, when one is close enough to be a misspelling:
    difflib's best match at ``CUTOFF`` (the highest ratio, then the greatest name), else
    one that differs only in case.

    Candidates whose length alone rules them out (difflib's ``real_quick_ratio``, the
    same float expression) are dropped before difflib sees them: the answer is the one
    difflib gives over all of them, and a pool of 10,000 goal names costs what its
    plausible lengths cost (the language server suggests on every keystroke)."""
    import difflib  # here: only a misspelt name pays for it (start-up, issue 24)

    pool = set(candidates)
    pool.discard(name)
    la = len(name)
    ok = {lb for lb in {len(c) for c in pool}
          if la + lb and 2.0 * min(la, lb) / (la + lb) >= CUTOFF}
    near = [c for c in pool if len(c) in ok]
    found = difflib.get_close_matches(name, near, n=1, cutoff=CUTOFF) if near else []
    if found:
        return found[0]
    low = name.lower()
    return max((c for c in pool if c.lower() == low), default=None)


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` or the empty string."""
    best = closest(name, candidates)
    return f" (did you mean '{best}'?)" if best is not None else ""
