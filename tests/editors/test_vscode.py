"""The VS Code extension (editors/vscode): its manifest points at files that exist and
starts `gmodsctl lsp`; its TextMate grammars colour the shipped specs and traces as the
parser reads them (keywords, names, comments, strings)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from gmodsctl.lsp.model_doc import KEYWORDS
from gmodsctl.lsp.trace_doc import OPERATIONS
from gmodsctl.parse.lexical import segments
from gmodsctl.parse.symbols import build_index
from tests.editors.textmate import scopes

ROOT = Path(__file__).resolve().parents[2]
EXT = ROOT / "editors/vscode"
GMODS = json.loads((EXT / "syntaxes/gmods.tmLanguage.json").read_text())
TRACE = json.loads((EXT / "syntaxes/trace.tmLanguage.json").read_text())
SPECS = sorted(ROOT.glob("specs/*.gmods"))


def test_manifest_is_whole() -> None:
    pkg = json.loads((EXT / "package.json").read_text())
    langs = {lang["id"]: lang for lang in pkg["contributes"]["languages"]}
    assert langs["gmods"]["extensions"] == [".gmods"]
    assert langs["gmods-trace"]["extensions"] == [".trace"]
    for g in pkg["contributes"]["grammars"]:
        grammar = json.loads((EXT / g["path"]).read_text())
        assert grammar["scopeName"] == g["scopeName"] and g["language"] in langs
    for lang in langs.values():
        json.loads((EXT / lang["configuration"]).read_text())
    assert (EXT / pkg["main"]).is_file()
    js = (EXT / pkg["main"]).read_text()
    assert 'args: ["lsp"]' in js and "vscode-languageclient/node" in js
    assert "vscode-languageclient" in pkg["dependencies"]
    # the command the client starts exists
    done = subprocess.run([sys.executable, "-m", "gmodsctl.cli", "lsp", "--help"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "language server" in done.stdout


def _grammar_words(grammar: dict[str, object]) -> set[str]:
    text = json.dumps(grammar)
    return {w for alt in re.findall(r"\(([a-z|?]+)\)", text) for w in alt.split("|")}


def test_grammar_knows_every_keyword() -> None:
    words = {w.rstrip("?") for w in _grammar_words(GMODS)} | {"agents"}
    assert set(KEYWORDS) <= words, set(KEYWORDS) - words
    assert set(OPERATIONS) <= _grammar_words(TRACE)


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_specs_are_coloured_as_parsed(path: Path) -> None:
    text = path.read_text()
    lines = text.split("\n")
    got = scopes(GMODS, text)
    ix = build_index(text)
    assert ix is not None
    names = {(o.span.line, o.span.col) for o in ix.occurrences}
    in_block = False
    checked = 0
    for n, line in enumerate(lines, start=1):
        pieces, in_block_after = segments(line, in_block)
        col = 0
        for kind, piece in pieces:
            where = got[n - 1][col:col + len(piece)]
            if kind == "comment":
                assert all(any(s.startswith("comment") for s in sc) for sc in where), (n, piece)
            elif kind == "string":
                assert all(any(s.startswith("string") for s in sc) for sc in where), (n, piece)
            else:
                for w in re.finditer(r"[A-Za-z_]\w*", piece):
                    c = col + w.start()
                    sc = got[n - 1][c]
                    if w.group(0) in KEYWORDS and (n, c + 1) not in names:
                        assert any(s.startswith(("keyword", "support")) for s in sc), \
                            (n, w.group(0), sc)
                        checked += 1
                    elif (n, c + 1) in names and w.group(0) not in KEYWORDS:
                        assert not any(s.startswith("keyword") for s in sc), (n, w.group(0))
            col += len(piece)
        in_block = in_block_after
    assert checked > 20


@pytest.mark.parametrize("path", sorted(ROOT.glob("examples/*/*.trace")), ids=lambda p: p.stem)
def test_traces_are_coloured(path: Path) -> None:
    text = path.read_text()
    got = scopes(TRACE, text)
    for n, line in enumerate(text.split("\n")):
        code = line.split("//")[0] if '"' not in line else line
        first = re.match(r"\s*([a-z]+)", code)
        if first and first.group(1) in OPERATIONS:
            assert "keyword.control.operation.gmods-trace" in got[n][first.start(1)]
        for m in re.finditer(r"\b\w+\[\d+\]", code):
            assert "entity.name.type.instance.gmods-trace" in got[n][m.start()]
        if line.lstrip().startswith("//"):
            assert all(any(s.startswith("comment") for s in sc) for sc in
                       got[n][len(line) - len(line.lstrip()):])
