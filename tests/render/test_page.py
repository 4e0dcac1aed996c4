"""``gmodsctl view`` and ``verify --html`` (issue 27, item 2), read as HTML without a
browser: self-contained, deterministic, safe on hostile text, one frame per step that
matches the interpreter, failed expect lines marked. tests/render/test_page_browser.py
loads the same pages in Chromium."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
from click.testing import CliRunner

from gmodsctl.cli import cli
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.render.page import page_html, trace_view
from gmodsctl.report.runlog import state_json
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import resolve_model_path, run_trace
from tests.conftest import ROOT

APPENDIX_E = ROOT / "examples/recon/appendix-e.trace"


class Dom(HTMLParser):
    """The elements a test needs: every tag with its attributes, and the script bodies."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.scripts: list[tuple[dict[str, str | None], str]] = []
        self._in: dict[str, str | None] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._in = dict(attrs)
            self.scripts.append((self._in, ""))

    def handle_endtag(self, tag: str) -> None:
        if tag == "script":
            self._in = None

    def handle_data(self, data: str) -> None:
        if self._in is not None:
            attrs, text = self.scripts[-1]
            self.scripts[-1] = (attrs, text + data)


def dom(text: str) -> Dom:
    d = Dom()
    d.feed(text)
    return d


def load(path: Path) -> tuple[object, object]:
    trace = parse_trace(path.read_text(encoding="utf-8"), str(path))
    return trace, parse_model_file(resolve_model_path(trace))


def test_page_is_self_contained_and_deterministic() -> None:
    trace, model = load(APPENDIX_E)
    a = page_html(model, [trace_view("appendix-e", trace, model)])  # type: ignore[arg-type]
    b = page_html(model, [trace_view("appendix-e", trace, model)])  # type: ignore[arg-type]
    assert a == b
    d = dom(a)
    # nothing is fetched: no src/href to another document, no url() in styles
    for tag, attrs in d.tags:
        assert "src" not in attrs, tag
        href = attrs.get("href")
        assert href is None or href.startswith("#"), href
    assert not re.search(r"url\((?!#)", a) and "@import" not in a
    assert not re.search(r"https?://(?!www\.w3\.org/2000/svg)", a)


def test_one_frame_per_step_matching_the_interpreter() -> None:
    trace, model = load(APPENDIX_E)
    view = trace_view("appendix-e", trace, model)  # type: ignore[arg-type]
    report = run_trace(trace, model, keep_going=True)  # type: ignore[arg-type]
    assert len(view.steps) == len(report.steps) + 1
    for n in (1, 7, len(report.steps)):
        at = run_trace(trace, model, keep_going=True, until=n)  # type: ignore[arg-type]
        assert view.steps[n].state == state_json(at.engine)
    text = page_html(model, [view])  # type: ignore[arg-type]
    d = dom(text)
    frames = [a for t, a in d.tags if t == "div" and "frame" in (a.get("class") or "").split()]
    assert [int(a["data-step"] or -1) for a in frames] == list(range(len(report.steps) + 1))
    data = json.loads(next(s for a, s in d.scripts if a.get("id") == "gmods-data"))
    assert data["traces"][0][3] == view.steps[3].state


def test_every_goal_role_and_agent_is_drawn_and_described() -> None:
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        model = parse_model_file(path)
        text = page_html(model, [])
        d = dom(text)
        keys = {a.get("data-key") for t, a in d.tags if t == "g"}
        assert {g.name for g in model.goals} <= keys, path
        assert {f"role:{r.name}" for r in model.roles} <= keys, path
        assert {f"agent:{a.name}" for a in model.agents} <= keys, path
        data = json.loads(next(s for a, s in d.scripts if a.get("id") == "gmods-data"))
        assert set(data["model"]["goals"]) == {g.name for g in model.goals}


def test_hostile_text_stays_text() -> None:
    evil = '</script><script>alert(1)</script><img src=x onerror=alert(2)>'
    src = (f'model m\n@label("{evil}") goal Root(k) and {{\n  goal A(k)\n}}\n'
           'role R { achieves A }\n')
    model = parse_model(src)
    text = page_html(model, [], subtitle=evil)
    d = dom(text)
    assert [t for t, _ in d.tags].count("script") == 2      # ours: the data and the code
    assert not any("onerror" in a for _, a in d.tags)
    assert not any(t == "img" for t, _ in d.tags)
    data = json.loads(next(s for a, s in d.scripts if a.get("id") == "gmods-data"))
    assert data["model"]["goals"]["Root"]["label"] == evil


def test_failed_expect_lines_are_marked(tmp_path: Path) -> None:
    model = ROOT / "examples/or-goals/or.gmods"
    t = tmp_path / "t.trace"
    t.write_text(f'model "{model}"\nstart\nexpect Mission[1] is achieved\n'
                 'expect Mission[1] is active\n', encoding="utf-8")
    out = tmp_path / "p.html"
    r = CliRunner().invoke(cli, ["view", "--trace", str(t), "-o", str(out)])
    assert r.exit_code == 0, r.output
    d = dom(out.read_text(encoding="utf-8"))
    marks = {int(a["data-step"] or 0): a.get("class") for tag, a in d.tags
             if tag == "li" and a.get("data-step")}
    assert marks[1] == "ok" and marks[2] == "expect-failed" and marks[3] == "ok"


def test_view_cli_errors_are_usage_errors(tmp_path: Path) -> None:
    runner = CliRunner()
    r = runner.invoke(cli, ["view"])
    assert r.exit_code == 2 and "needs a MODEL" in r.output
    r = runner.invoke(cli, ["view", str(ROOT / "specs/ied.gmods"), "-o", str(tmp_path)])
    assert r.exit_code == 2 and "is a folder" in r.output
    r = runner.invoke(cli, ["view", "--trace", str(APPENDIX_E), "--max-steps", "5", "-o",
                            str(tmp_path / "x.html")])
    assert r.exit_code == 2 and "at most 5" in r.output
    assert not (tmp_path / "x.html").exists()


def test_view_writes_a_readable_file(tmp_path: Path) -> None:
    out = tmp_path / "ied.html"
    r = CliRunner().invoke(cli, ["view", str(ROOT / "specs/ied.gmods"), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert out.stat().st_mode & 0o044, "the page is readable by others, as a plain open makes it"


def test_verify_html_steps_through_the_counterexample(tmp_path: Path) -> None:
    out = tmp_path / "cx.html"
    r = CliRunner().invoke(cli, ["verify", str(ROOT / "examples/errata/fig525.gmods"),
                                 "--semantics", "literal", "--html", str(out)])
    assert r.exit_code == 1, r.output
    text = out.read_text(encoding="utf-8")
    d = dom(text)
    sections = [a for t, a in d.tags if t == "section" and a.get("class") == "trace"]
    assert len(sections) == 1
    assert "C5.3 violated" in text
    failed = [a for t, a in d.tags if t == "li" and a.get("class") == "failed"]
    assert failed, "the violating step is marked"


@pytest.mark.parametrize("spec", ["emergency"])
def test_verify_html_holds_every_property_trace(spec: str, tmp_path: Path) -> None:
    out = tmp_path / "p.html"
    r = CliRunner().invoke(cli, ["verify", str(ROOT / f"specs/{spec}.gmods"), "--html",
                                 str(out)])
    assert r.exit_code == 0, r.output
    d = dom(out.read_text(encoding="utf-8"))
    names = [a.get("id") for t, a in d.tags if t == "section" and a.get("class") == "trace"]
    model = parse_model_file(ROOT / f"specs/{spec}.gmods")
    with_traces = [p for p in model.properties if p.kind in ("possible", "robust")]
    assert len(names) >= len(with_traces) >= 1


@pytest.mark.parametrize("path", sorted((ROOT / "examples").rglob("*.trace")),
                         ids=lambda p: str(p.relative_to(ROOT / "examples")))
def test_every_example_trace_renders_a_page(path: Path) -> None:
    from gmodsctl.semantics.readings import semantics

    trace, model = load(path)
    sem = semantics(trace.semantics or "corrected")  # type: ignore[attr-defined]
    view = trace_view(path.name, trace, model, sem)  # type: ignore[arg-type]
    assert all(s.ok for s in view.steps), [s.error for s in view.steps if not s.ok]
    text = page_html(model, [view])  # type: ignore[arg-type]
    d = dom(text)
    frames = [a for t, a in d.tags if t == "div" and "frame" in (a.get("class") or "").split()]
    assert len(frames) == len(view.steps)
