"""A small TextMate grammar interpreter (match, begin/end, captures, includes): enough
to test the VS Code extension's grammars on the shipped files without Node. Python's
``re`` stands in for Oniguruma, so the grammars keep to the syntax both accept."""

from __future__ import annotations

import re
from typing import Any

Rule = dict[str, Any]


def _expand(grammar: Rule, patterns: list[Rule]) -> list[Rule]:
    out: list[Rule] = []
    for p in patterns:
        if "include" in p:
            ref = p["include"]
            assert ref.startswith("#"), ref
            target = grammar["repository"][ref[1:]]
            out += _expand(grammar, target["patterns"]) if "patterns" in target and \
                "match" not in target and "begin" not in target else [target]
        else:
            out.append(p)
    return out


def scopes(grammar: Rule, text: str) -> list[list[list[str]]]:
    """For every line, for every character, the scope names over it (outermost first)."""
    stack: list[tuple[re.Pattern[str], list[Rule], str | None]] = []
    top = _expand(grammar, grammar["patterns"])
    out: list[list[list[str]]] = []
    for line in text.split("\n"):
        chars: list[list[str]] = [[] for _ in line]
        pos = 0
        while pos <= len(line):
            patterns = _expand(grammar, stack[-1][1]) if stack else top
            outer = [s for _, _, s in stack if s]
            best: tuple[int, int, Rule | None, re.Match[str]] | None = None
            if stack:
                m = stack[-1][0].search(line, pos)
                if m is not None:
                    best = (m.start(), 0, None, m)
            for i, p in enumerate(patterns):
                m = re.compile(p.get("match") or p["begin"]).search(line, pos)
                if m is not None and (best is None or m.start() < best[0]):
                    best = (m.start(), i + 1, p, m)
            if best is None:
                for c in range(pos, len(line)):
                    chars[c] = outer[:]
                break
            start, _, rule, m = best
            for c in range(pos, start):
                chars[c] = outer[:]
            end = max(m.end(), start)
            if rule is None:  # the end of the open begin/end region
                for c in range(start, end):
                    chars[c] = outer[:]
                stack.pop()
            else:
                name = rule.get("name")
                here = outer + ([name] if name else [])
                for c in range(start, end):
                    chars[c] = here[:]
                for g, cap in rule.get("captures", {}).items():
                    if m.group(int(g)) is not None:
                        for c in range(m.start(int(g)), m.end(int(g))):
                            chars[c] = here + [cap["name"]]
                if "begin" in rule:
                    stack.append((re.compile(rule["end"]), rule.get("patterns", []), name))
            if end == pos and rule is not None and "begin" not in rule:
                end += 1  # an empty match: step over a character
            pos = end if end > pos else pos + 1
            if pos > len(line):
                break
        out.append(chars)
    return out
