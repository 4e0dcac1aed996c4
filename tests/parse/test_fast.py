"""The fast reader (gmodsctl/parse/fast.py) gives exactly what lark gives - every object
and every span - or gives up; a text with an error gets lark's error either way."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.parse import ParseFailure, fast, parse_model
from gmodsctl.parse.gmods import IncrementalParser, _parse_whole, split_chunks, text_lines
from gmodsctl.parse.symbols import IncrementalIndex, build_index

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))


def deep(a: Any, b: Any, where: str = "model") -> None:
    """Equal, spans and every other field included (== skips spans); private fields
    are caches filled on demand (the index's line table), not part of the value."""
    assert type(a) is type(b), (where, a, b)
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        for f in dataclasses.fields(a):
            if f.name.startswith("_"):
                continue
            deep(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), (where, a, b)
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            deep(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            deep(a[k], b[k], f"{where}[{k!r}]")
    else:
        assert a == b, (where, a, b)


def outcome(parse: Any, text: str) -> Any:
    try:
        return parse(text)
    except ParseFailure as f:
        return ("error", f.message, f.span, f.hint)


def same(text: str) -> None:
    lark, ours = outcome(_parse_whole, text), outcome(parse_model, text)
    deep(lark, ours)
    parser = IncrementalParser()
    deep(lark, outcome(lambda t: text_lines(parser.parse(t)), text))
    # the symbol index: the fast reader's symbols are the walk of lark's trees, taken
    # from the parser's reading (at its read lines) or read by the index
    whole = build_index(text)
    deep(whole, IncrementalIndex().build(text, parser._lines))
    deep(whole, IncrementalIndex().build(text))


MODELS = sorted([*ROOT.glob("specs/*.gmods"), *ROOT.glob("examples/**/*.gmods"),
                 *ROOT.glob("tests/models/**/*.gmods")])


def test_every_shipped_model() -> None:
    assert len(MODELS) >= 40
    for p in MODELS:
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue                    # the invalid-encoding fixtures: no text to parse
        same(text)


def test_generated_models_and_the_reader_is_used() -> None:
    from lint_scale import generate as lint_model  # type: ignore[import-not-found]
    from verify_scale import generate as verify_model  # type: ignore[import-not-found]

    for text in (lint_model(300), verify_model(300)):
        same(text)
        chunks = split_chunks(text)
        assert chunks is not None
        read = [fast.read(c, line, i == 0) is not None for i, (line, c) in enumerate(chunks)]
        goal_tree = next(i for i, (_, c) in enumerate(chunks) if c.startswith("goal"))
        assert read[goal_tree], "the goal tree went to lark"
        line, tree = chunks[goal_tree]
        assert fast.read_symbols(tree, line, False) is not None, "the index went to lark"


def test_it_gives_up_outside_its_subset() -> None:
    for chunk in ['goal A(k in {"x"})\n', "goal A(k : number in [0, 1])\n",
                  '@label("a")\ngoal A\n', "goal A /* c */\n", "goal and\n",
                  "goal A(k : colour)\n", "trigger t : A => B\n", "goal A {\n",
                  "goal A\u00e9\n", "goal A\vB\n"]:
        assert fast.read(chunk, 1, False) is None, chunk


NAMES = st.sampled_from(["A", "B", "Cx", "d_1", "goal", "and", "or", "in", "model",
                         "precedes", "trigger", "Ünï"])
SEP = st.sampled_from([" ", "  ", "\t", "\n", "\r\n", " // note\n", "\n\n", "\f"])
PARAM = st.one_of(NAMES, st.tuples(NAMES, st.sampled_from(["number", "int", "bool",
                                                             "string", "colour"])
                                   ).map(lambda t: f"{t[0]} : {t[1]}"))


@st.composite
def goal_tree(draw: Any, depth: int = 0) -> str:
    s = draw(SEP)
    out = f"goal{s}{draw(NAMES)}"
    if draw(st.booleans()):
        out += "(" + ", ".join(draw(st.lists(PARAM, min_size=1, max_size=3))) + ")"
    if draw(st.booleans()):
        out += f"{draw(SEP)}{draw(st.sampled_from(['and', 'or']))}"
    if depth < 3 and draw(st.booleans()):
        kids = draw(st.lists(goal_tree(depth + 1), max_size=3))
        out += " {" + draw(SEP) + draw(SEP).join(kids) + draw(SEP) + "}"
    return out + "\n"


@st.composite
def model_text(draw: Any) -> str:
    parts = [f"model {draw(NAMES)}\n", draw(goal_tree())]
    for _ in range(draw(st.integers(0, 3))):
        keys = draw(st.lists(NAMES, max_size=2))
        arrow = draw(st.sampled_from(["->", "-x", "=>"]))
        parts.append(f"trigger {draw(NAMES)}({', '.join(keys)}) : {draw(NAMES)} {arrow} "
                     f"{draw(NAMES)}\n")
    if draw(st.booleans()):
        parts.append(f"{draw(NAMES)} precedes {draw(NAMES)}, {draw(NAMES)}\n")
    if draw(st.booleans()):
        parts.append(draw(st.sampled_from(["capability c\n", "role R { achieves A }\n",
                                           "goal\n", "}\n", "trigger\n"])))
    return "".join(parts)


@settings(max_examples=300, deadline=None)
@given(model_text())
def test_random_models_read_as_lark_reads_them(text: str) -> None:
    same(text)


# ---- the organization and the expression language (gmodsctl/parse/fast_org.py) -------------
ONAMES = st.sampled_from(["c", "x", "R", "T", "w", "goal", "agent", "role", "if", "not", "in",
                          "sum", "count", "quality", "has", "model", "Ünï", "a_1"])
OSEP = st.sampled_from([" ", "\n", " // c\n", "\t", "  "])
ATOMS = st.sampled_from([
    "0", "1", "0.5", "2e3", "1e999", "-1", '"a"', '"x y"', '"a\\"b"', "agent.x", "goal.type",
    "a.goal.type", "role.c", "x", "goal", "agent", "if", "not", "T[goal.type]", "T[x]",
    "min(1, 2)", "max()", "abs(agent.x)", "sum(a in assignments: T[a.goal.type] ? 0)",
    "count(assignments)", "count(x)", "agent.goal", ".5", "1.", "x.", "p is active",
    "forall p in P: p", "-x", "a->b"])
OPS = st.sampled_from(["+", "-", "*", "/", "==", "!=", "<", "<=", ">", ">=", "and", "or",
                       "?", "=>", "is", ""])


@st.composite
def expression(draw: Any, depth: int = 0) -> str:
    if depth >= 3 or draw(st.integers(0, 2)) == 0:
        return str(draw(ATOMS))
    form = draw(st.integers(0, 5))
    a, b = draw(expression(depth + 1)), draw(expression(depth + 1))
    s = draw(OSEP)
    if form == 0:
        return f"if {a} then {b}{s}else {draw(expression(depth + 1))}"
    if form == 1:
        return f"let {draw(ONAMES)} = {a}, v = {b} in v"
    if form == 2:
        return f"({a})"
    if form == 3:
        return f"{draw(st.sampled_from(['-', 'not ', '- -']))}{a}"
    return f"{a}{s}{draw(OPS)} {b}"


@st.composite
def org_decl(draw: Any) -> str:
    n, s = draw(ONAMES), draw(OSEP)
    e = draw(expression())
    form = draw(st.integers(0, 8))
    if form == 0:
        clauses = draw(st.lists(st.sampled_from([
            f"achieves {n}, B", "requires c", f"needs x,{s}y", "uses p",
            "contains c = 1, d = -0.5", f"goodness ={s}{e}", f"gains g = 2 when {e}",
            "gains g = 1", "achieves", "goodness"]), max_size=4))
        return f"role {n} {{{s}{s.join(clauses)}{s}}}\n"
    if form == 1:
        return f"pmf {n} moderates x{draw(st.sampled_from(['', ' utilizes q, r']))} = {e}\n"
    if form == 2:
        return str(draw(st.sampled_from(['table T = { "a": 1, "b": -2 }\n', "table T = {}\n",
                                     'table U = { 1: "a", -2.5: 3 }\n', 'table T = { "a": }\n',
                                     'table T = { "a": 1, }\n'])))
    if form == 3:
        kind = draw(st.sampled_from(["quality lower", "quantity", "unbounded higher", "colour"]))
        return f"attribute {n}, y : {kind}\n"
    if form == 4:
        body = draw(st.sampled_from(["", " { possesses c = 1 has x = 0.5 }", " {}",
                                     " { c = 1 }"]))
        return f"agent {n}, b{draw(st.sampled_from(['', ' : T']))}{body}\n"
    if form == 5:
        span = draw(st.sampled_from(["1..3", "0..0", "2..1", "1.5..3", "1..200001"]))
        return (f"agents {n}[{span}]"
                f"{draw(st.sampled_from(['', ' : T', ' { has x = 1 }']))}\n")
    if form == 6:
        return f"agenttype {n} {{ possesses c = 1,{s}d = 2 has x = -1 }}\n"
    if form == 7:
        return str(draw(st.sampled_from(['title "t"\n', 'title "a\\u00e9"\n', "title t\n"])))
    return f"{draw(st.sampled_from(['capability', 'characteristic']))} {n},{s}c2\n"


@settings(max_examples=400, deadline=None)
@given(st.lists(org_decl(), min_size=1, max_size=4))
def test_random_organizations_read_as_lark_reads_them(decls: list[str]) -> None:
    same("model m\ngoal G(type)\n" + "".join(decls))


EDGES = [
    "a and b < c < d", "a is S + 1", "a < b is S", "a + b < c * d - e", "not a < b and c",
    "not not a or b", "a and not b < c or d", "a < b and c is not S", "- - a ? b * c",
    "a - b - c / d / e", "a or b and c or d", "(a or b) and c", "a => b => c", "a < b => c",
    "not a + b", "a + not b", "a and b is S", "a * - b ? c", "a ? b ? c + d", "a is not S < b",
    "not a is S", "a == b == c", "a or b < c + d * e and not f >= g", "a + b is S",
]
"""Expressions at the edges of the precedence levels (the reader climbs them; lark does not)."""


def test_expressions_at_the_precedence_edges_read_as_lark_reads_them() -> None:
    for e in EDGES:
        names = "capability c\nattribute a, b, d, e, f, g : quantity\n"
        same(f"model m\ngoal G(type)\n{names}role R {{ goodness = {e} }}\n")
        pmf = f"model m\ngoal G(type)\n{names}pmf p moderates a = {e}\n"
        same(pmf)
        if not isinstance(outcome(_parse_whole, pmf), tuple):   # lark reads it: so do we
            chunks = split_chunks(pmf)
            assert chunks is not None
            assert fast.read(chunks[-1][1], chunks[-1][0], False) is not None, e


def test_the_organization_reader_is_used() -> None:
    text = ("model m\ngoal G(type)\ncapability c, d\nattribute x : quality lower\n"
            'table T = { "a": 1, "b": -2 }\n'
            "pmf p moderates x = sum(a in assignments: T[a.goal.type] ? 0) + T[goal.type]\n"
            "role R { achieves G requires c needs x uses p\n"
            "  goodness = let t = agent.x - 1 in if t < 0 then 1 else 1 / (t + 1) }\n"
            "agenttype K { possesses c = 1 }\nagents w[1..3] : K { has x = 0.5 }\n")
    same(text)
    chunks = split_chunks(text)
    assert chunks is not None
    assert all(fast.read(c, line, i == 0) is not None for i, (line, c) in enumerate(chunks))
