"""`gmodsctl fmt` keeps every comment and the order, changes only line-edge whitespace:
idempotent and meaning-preserving (hypothesis, over generated models with comments and
scrambled indentation); the shipped files are kept formatted."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gmodsctl.cli import cli
from gmodsctl.format import format_model, format_trace
from gmodsctl.model.printer import model_text
from gmodsctl.parse import parse_model
from gmodsctl.parse.errors import ParseFailure
from gmodsctl.trace.parse import parse_trace
from tests.conftest import ROOT
from tests.model.strategies import models

COMMENTS = st.sampled_from(["", "  // note", " // { not a brace }", " /* block */",
                            ' // "quoted"'])
INDENTS = st.sampled_from(["", " ", "\t", "        ", "   "])


@st.composite
def scrambled(draw: st.DrawFn) -> str:
    text = model_text(draw(models()))
    lines = []
    for line in text.splitlines():
        lines.append(draw(INDENTS) + line.strip() + draw(COMMENTS) + draw(st.sampled_from(
            ["", " ", "\t"])))
        if draw(st.integers(0, 5)) == 0:
            lines.append(draw(st.sampled_from(["", "", "// a comment line", "   "])))
    return "\n".join(lines) + draw(st.sampled_from(["", "\n", "\n\n"]))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scrambled())
def test_idempotent_and_meaning_preserving(text: str) -> None:
    try:
        before = parse_model(text)
    except ParseFailure:
        return  # a comment inside a generated string literal: not this property's subject
    once = format_model(text)
    assert format_model(once) == once
    assert parse_model(once) == before
    # every comment survives, in order
    assert [c for c in _comments(text)] == [c for c in _comments(once)]


def _comments(text: str) -> list[str]:
    from gmodsctl.parse.lexical import segments as _segments

    out, block = [], False
    for line in text.split("\n"):
        segs, block = _segments(line, block)
        out += [t.strip() for k, t in segs if k == "comment"]
    return out


def test_shipped_files_are_formatted() -> None:
    files = [*ROOT.glob("specs/*.gmods"), *ROOT.glob("examples/**/*.gmods"),
             *ROOT.glob("examples/**/*.trace"), *ROOT.glob("tests/models/**/*.gmods")]
    assert len(files) > 40
    for f in files:
        try:
            text = f.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        fmt = format_trace if f.suffix == ".trace" else format_model
        try:
            (parse_trace(text, str(f)) if f.suffix == ".trace" else parse_model(text))
        except ParseFailure:
            continue
        assert fmt(text) == text, f


def test_traces_keep_their_operations() -> None:
    for f in ROOT.glob("examples/**/*.trace"):
        text = f.read_text(encoding="utf-8")
        messy = "\n\n\n".join("   " + line + "  " for line in text.splitlines())
        tidy = format_trace(messy)
        assert [o for o in parse_trace(tidy, "t").ops] == [o for o in parse_trace(text, "t").ops]


def test_cli_check_diff_and_write(tmp_path: Path) -> None:
    f = tmp_path / "m.gmods"
    f.write_text("model m\ngoal Root and {\ngoal A   // kept\n}\n\n\n")
    r = CliRunner().invoke(cli, ["fmt", "--check", str(f)])
    assert r.exit_code == 1 and f.read_text().startswith("model m\ngoal Root and {\ngoal A")
    r = CliRunner().invoke(cli, ["fmt", "--diff", str(f)])
    assert r.exit_code == 0 and "+    goal A   // kept" in r.output
    r = CliRunner().invoke(cli, ["fmt", str(f)])
    assert r.exit_code == 0
    assert f.read_text() == "model m\ngoal Root and {\n    goal A   // kept\n}\n"
    assert CliRunner().invoke(cli, ["fmt", "--check", str(f)]).exit_code == 0
    bad = tmp_path / "bad.gmods"
    bad.write_text("model b\ngoal {\n")
    r = CliRunner().invoke(cli, ["fmt", str(bad)])
    assert r.exit_code == 2 and "does not parse" in r.stderr
    assert bad.read_text() == "model b\ngoal {\n"
