"""fmt preserves meaning on texts with CR, CRLF, BOM, tabs and comments everywhere
(issue 28: a lone CR, which ends no `//` comment for the parser, was read as a line break
and `goal A // note<CR>goal Hidden` gained a goal). Compared as `show --format json`
compares: the parsed model, before and after, through the CLI's own reading."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gmodsctl.cli import cli

PIECES = ["model m", "goal R(k) and {", "goal A(k)", "goal B(k) or {", "goal C(k)",
          "goal D(k)", "}", "}", 'trigger go(k) : A -> B', "capability c",
          "role X { achieves C requires c }"]
SEPS = ["\n", "\r\n", "\r", " \t", "\t\n", "\n\n\n"]
COMMENTS = ["", "// note", "// a\rgoal Hidden", "/* block */", "/* two\nlines */",
            "/* cr\rinside */", "// tab\there", '// "quote']


@st.composite
def texts(draw: st.DrawFn) -> bytes:
    out = []
    for piece in PIECES:
        out.append(draw(st.sampled_from(["", "\t", "  "])) + piece + " " +
                   draw(st.sampled_from(COMMENTS)))
        out.append(draw(st.sampled_from(SEPS)))
    text = "".join(out)
    bom = draw(st.booleans())
    return (b"\xef\xbb\xbf" if bom else b"") + text.encode()


def shown(path: Path) -> object:
    r = CliRunner().invoke(cli, ["show", "--format", "json", str(path)])
    if r.exit_code != 0:
        return ("error", r.exit_code)
    doc = json.loads(r.output)
    # the source line numbers move with the layout; the model itself must not
    return json.loads(json.dumps(doc), object_hook=lambda d: {k: v for k, v in d.items()
                                                               if k not in ("line", "col")})


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(texts())
def test_fmt_preserves_meaning(tmp_path: Path, data: bytes) -> None:
    f = tmp_path / "m.gmods"
    f.write_bytes(data)
    before = shown(f)
    r = CliRunner().invoke(cli, ["fmt", str(f)])
    assert "Traceback" not in r.output and "internal error" not in r.output, r.output
    if before == ("error", 1) or before == ("error", 2):
        assert f.read_bytes() == data      # a file that does not parse is left as it was
        return
    assert r.exit_code == 0, r.output
    assert shown(f) == before
    again = f.read_bytes()
    CliRunner().invoke(cli, ["fmt", str(f)])
    assert f.read_bytes() == again         # a fixpoint


def test_the_issue_case(tmp_path: Path) -> None:
    f = tmp_path / "m.gmods"
    f.write_bytes(b"model m\ngoal R and {\n  goal A // note\rgoal Hidden\n}\n")
    CliRunner().invoke(cli, ["fmt", str(f)])
    doc = shown(f)
    assert isinstance(doc, dict) and [g["name"] for g in doc["goals"]] == ["R", "A"]


def test_fmt_accepts_a_bom_as_check_does(tmp_path: Path) -> None:
    f = tmp_path / "m.gmods"
    f.write_bytes(b"\xef\xbb\xbfmodel m\r\ngoal   A\r\n")
    r = CliRunner().invoke(cli, ["fmt", str(f)])
    assert r.exit_code == 0, r.output
    assert f.read_bytes() == b"\xef\xbb\xbfmodel m\ngoal   A\n"
