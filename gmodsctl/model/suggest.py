""""Did you mean" for misspelt names (keys, goals, events, ...)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable

CUTOFF = 0.75
INDEX_FROM = 256
"""Pools of at least this many names are looked up through a :class:`_Pool` index."""
_POOLS: dict[frozenset[str], _Pool] = {}
"""The indexes of the last few pools asked more than once (the language server asks the
same pool of goal names on every keystroke; a pool changes only when a declaration
does). A pool asked once (``check`` of a file with one misspelling) is not indexed: its
characters are counted for that name alone, which costs a quarter of an index."""
_ASKED: dict[frozenset[str], None] = {}
"""The last few large pools asked once."""
_KEEP = 4
_LAST: list[tuple[str, frozenset[str], str | None]] = []
"""The last large pool's last answer: a diagnostic asks for its name twice (the message's
"did you mean" and the quick fix), and the same name again is no sign of a pool asked
for many names - it is answered, not indexed (the language server's first typo in a
10,000-goal model built the index inside the edit: 25-30 ms)."""


class _Pool:
    """A pool of names indexed by character counts: ``postings[(ch, k)]`` lists the
    names with more than ``k`` of ``ch``. Summing a name's postings gives, for every
    candidate at once, the size of the multiset intersection of their characters:
    difflib's ``quick_ratio`` numerator, an upper bound of its ``ratio``'s."""

    def __init__(self, pool: frozenset[str]) -> None:
        self.names = sorted(pool)
        self.postings: dict[tuple[str, int], list[int]] = {}
        postings = self.postings
        for i, c in enumerate(self.names):
            seen: dict[str, int] = {}
            for ch in c:
                k = seen.get(ch, 0)
                seen[ch] = k + 1
                got = postings.get((ch, k))
                if got is None:
                    postings[(ch, k)] = [i]
                else:
                    got.append(i)
        self.lower: dict[str, str] = {}
        for c in self.names:          # sorted: the last of a case-only class wins (max)
            self.lower[c.lower()] = c

    def plausible(self, name: str) -> list[tuple[float, str]]:
        """The names whose ``quick_ratio`` against ``name`` reaches ``CUTOFF`` (the same
        float expression as difflib's: the only ones ``get_close_matches`` can keep),
        with it, best first (then the greatest name)."""
        shared: Counter[int] = Counter()
        for ch, k in Counter(name).items():
            for j in range(k):
                got = self.postings.get((ch, j))
                if got is None:
                    break
                shared.update(got)
        la = len(name)
        names = self.names
        out = [(q, names[i]) for i, m in shared.items()
               if (q := 2.0 * m / (la + len(names[i]))) >= CUTOFF]
        out.sort(reverse=True)
        return out



def _counted(name: str, names: list[str]) -> list[tuple[float, str]]:
    """:meth:`_Pool.plausible` without an index: each of ``name``'s characters counted
    in every name (``str.count``), the intersection summed from them."""
    la = len(name)
    shared = [0] * len(names)
    for ch, k in Counter(name).items():
        shared = [m + (n if n < k else k) for m, n in zip(shared, [c.count(ch) for c in names],
                                                           strict=True)]
    out = [(q, c) for c, m in zip(names, shared, strict=True)
           if m and (q := 2.0 * m / (la + len(c))) >= CUTOFF]
    out.sort(reverse=True)
    return out


def _best(name: str, plausible: list[tuple[float, str]]) -> str | None:
    """``get_close_matches(name, names, n=1, cutoff=CUTOFF)`` from its plausible names
    (by falling ``quick_ratio``): the greatest (ratio, name) at ``CUTOFF`` or above.
    ``quick_ratio`` is an upper bound of ``ratio`` (the same expression over at least as
    many matches), so the search stops once it is below the best ratio found: no later
    candidate can reach it."""
    import difflib  # here: only a misspelt name pays for it (start-up, issue 24)

    s = difflib.SequenceMatcher()
    s.set_seq2(name)
    found: tuple[float, str] | None = None
    for bound, c in plausible:
        if found is not None and bound < found[0]:
            break
        if c == name:
            continue
        s.set_seq1(c)
        r = s.ratio()
        if r >= CUTOFF and (found is None or (r, c) > found):
            found = (r, c)
    return found[1] if found is not None else None


def _indexed(pool: frozenset[str]) -> _Pool:
    _ASKED.pop(pool, None)
    got = _POOLS.get(pool)
    if got is None:
        if len(_POOLS) >= _KEEP:
            _POOLS.pop(next(iter(_POOLS)))
        got = _POOLS[pool] = _Pool(pool)
    return got


def closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate most like ``name``, when one is close enough to be a misspelling:
    difflib's best match at ``CUTOFF`` (the highest ratio, then the greatest name), else
    one that differs only in case.

    Candidates that cannot reach ``CUTOFF`` are dropped before difflib sees them, so the
    answer is the one difflib gives over all of them: in a small pool those its length
    rules out (``real_quick_ratio``, the same float expression); in a large one those
    whose characters do (``quick_ratio``: counted for the name alone the first time a
    pool is asked, through an index of the pool kept across calls after that). A pool
    of 10,000 goal names then costs what its near names cost (the language server
    suggests on every keystroke)."""
    frozen = frozenset(candidates)
    if len(frozen) >= INDEX_FROM:
        last = _LAST[0] if _LAST else None
        if last is not None and last[0] == name and (last[1] is frozen or last[1] == frozen):
            return last[2]
        answer = _closest_in_large(name, frozen)
        _LAST[:] = [(name, frozen, answer)]
        return answer
    return _closest_in_small(name, frozen)


def _closest_in_large(name: str, frozen: frozenset[str]) -> str | None:
    """:func:`closest` in a pool of ``INDEX_FROM`` names or more."""
    index = _POOLS.get(frozen)
    if index is None and frozen in _ASKED:
        index = _indexed(frozen)
    if index is None:               # asked once: counted, not indexed
        if len(_ASKED) >= _KEEP:
            _ASKED.pop(next(iter(_ASKED)))
        _ASKED[frozen] = None
        names = sorted(frozen)
        hit = _best(name, _counted(name, names))
        if hit is not None:
            return hit
        low = name.lower()
        return max((c for c in names if c != name and c.lower() == low), default=None)
    hit = _best(name, index.plausible(name))
    if hit is not None:
        return hit
    best = index.lower.get(name.lower())
    if best == name:         # the name itself: the greatest other of its class
        best = max((c for c in index.names if c != name and c.lower() == best.lower()),
                   default=None)
    return best


def _closest_in_small(name: str, frozen: frozenset[str]) -> str | None:
    """:func:`closest` in a pool of fewer than ``INDEX_FROM`` names: difflib's, after
    dropping the lengths that cannot reach ``CUTOFF``."""
    import difflib  # here: only a misspelt name pays for it (start-up, issue 24)

    pool = set(frozen)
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
