"""The view pages as a person uses them (issue 27, item 3): a headless Chromium (the
distribution's package) loads each shipped spec's page and the appendix E trace page; the
tests read the DOM after the page's script ran - every goal label present, the slider
moved to step N shows the instance tree ``run --until N --state`` prints, a click shows
the details - and take a screenshot. Skipped, with the reason, where no Chromium is
installed (Debian/Ubuntu: ``apt-get install chromium``; or set GMODSCTL_CHROMIUM)."""

from __future__ import annotations

import os
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import quote

import pytest

from gmodsctl.parse import parse_model_file
from gmodsctl.render.page import page_html, trace_view
from gmodsctl.report.runlog import state_json
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import resolve_model_path, run_trace
from tests.conftest import ROOT


def _chromium() -> str | None:
    named = os.environ.get("GMODSCTL_CHROMIUM")
    if named:
        return named
    for exe in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(exe)
        if found:
            return found
    return None


CHROMIUM = _chromium()
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="no Chromium: install the distribution's package (apt-get "
    "install chromium) or set GMODSCTL_CHROMIUM to a Chromium/Chrome executable")


def _run(args: list[str], tmp: Path) -> subprocess.CompletedProcess[str]:
    assert CHROMIUM is not None
    return subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp / 'profile'}", *args],
        capture_output=True, text=True, timeout=120, check=False)


def browse(page: Path, fragment: str, tmp: Path) -> Node:
    """The DOM after the page's script ran, as Chromium serialises it."""
    done = _run(["--dump-dom", f"file://{page}#{fragment}"], tmp)
    assert done.returncode == 0, done.stderr[-2000:]
    root = Node("#document", {}, None)
    Builder(root).feed(done.stdout)
    return root


class Node:
    def __init__(self, tag: str, attrs: dict[str, str | None], parent: Node | None) -> None:
        self.tag, self.attrs, self.parent = tag, attrs, parent
        self.kids: list[Node] = []
        self.text = ""

    def all(self) -> list[Node]:
        out, stack = [], [self]
        while stack:
            n = stack.pop()
            out.append(n)
            stack.extend(reversed(n.kids))
        return out

    def find(self, **attrs: str) -> list[Node]:
        return [n for n in self.all() if all(n.attrs.get(k.replace("_", "-")) == v
                                             for k, v in attrs.items())]

    def classes(self) -> list[str]:
        return (self.attrs.get("class") or "").split()

    def content(self) -> str:
        return " ".join(n.text for n in self.all() if n.text)


VOID = {"meta", "input", "br", "img", "link", "hr"}


class Builder(HTMLParser):
    def __init__(self, root: Node) -> None:
        super().__init__()
        self.cur = root

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        n = Node(tag, dict(attrs), self.cur)
        self.cur.kids.append(n)
        if tag not in VOID:
            self.cur = n

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.cur.kids.append(Node(tag, dict(attrs), self.cur))

    def handle_endtag(self, tag: str) -> None:
        n: Node | None = self.cur
        while n is not None and n.tag != tag:
            n = n.parent
        if n is not None and n.parent is not None:
            self.cur = n.parent

    def handle_data(self, data: str) -> None:
        if data.strip():
            self.cur.text += data.strip()


@pytest.mark.parametrize("spec", sorted(p.stem for p in (ROOT / "specs").glob("*.gmods")))
def test_spec_page_shows_every_goal_label(spec: str, tmp_path: Path) -> None:
    model = parse_model_file(ROOT / f"specs/{spec}.gmods")
    page = tmp_path / f"{spec}.html"
    page.write_text(page_html(model, []), encoding="utf-8")
    doc = browse(page, "", tmp_path)
    assert doc.find(data_ready="1"), "the page's script ran to its end"
    goal_model = doc.find(id="goal-model")[0].content()
    for g in model.goals:
        assert dict(g.meta).get("label", g.name) in goal_model, g.name
    if model.roles:
        role_model = doc.find(id="role-model")[0].content()
        assert all(r.name in role_model for r in model.roles)


APPENDIX_E = ROOT / "examples/recon/appendix-e.trace"


@pytest.fixture(scope="module")
def appendix_e(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object, object]:
    trace = parse_trace(APPENDIX_E.read_text(encoding="utf-8"), str(APPENDIX_E))
    model = parse_model_file(resolve_model_path(trace))
    page = tmp_path_factory.mktemp("view") / "appendix-e.html"
    page.write_text(page_html(model, [trace_view("appendix-e", trace, model)]),
                    encoding="utf-8")
    return page, trace, model


@pytest.mark.parametrize("step", [1, 12, 60, -1])
def test_slider_at_step_n_shows_the_tree_run_prints(
        step: int, appendix_e: tuple[Path, object, object], tmp_path: Path) -> None:
    page, trace, model = appendix_e
    total = len(run_trace(trace, model, keep_going=True).steps)  # type: ignore[arg-type]
    n = total if step == -1 else step
    doc = browse(page, f"step={n}", tmp_path)
    section = doc.find(id="trace-0")[0]
    assert section.attrs.get("data-current") == str(n)
    slider = [x for x in section.all() if "slider" in x.classes()][0]
    assert slider.attrs.get("value") == str(n) and slider.attrs.get("max") == str(total)
    shown = [f for f in section.all() if "frame" in f.classes() and "hidden" not in f.attrs]
    assert [f.attrs.get("data-step") for f in shown] == [str(n)]
    drawn = {(g.attrs["data-key"], g.attrs["data-state"]) for g in shown[0].all()
             if "instance" in g.classes()}
    at = run_trace(trace, model, keep_going=True, until=n)  # type: ignore[arg-type]
    expected = {(i["id"], i["state"]) for i in state_json(at.engine)["instances"]}
    assert drawn == expected
    current = [li for li in section.all() if li.tag == "li" and "current" in li.classes()]
    assert [li.attrs.get("data-step") for li in current] == [str(n)]


def test_clicking_an_instance_and_a_goal_shows_their_details(
        appendix_e: tuple[Path, object, object], tmp_path: Path) -> None:
    page, _, model = appendix_e
    doc = browse(page, "step=12&click=" + quote("LeadForm[1]"), tmp_path)
    details = doc.find(id="details-body")[0]
    assert details.attrs.get("data-selected") == "instance:LeadForm[1]"
    text = details.content()
    assert "active" in text and "red as Leader" in text and "formation = WEDGE" in text
    doc = browse(page, "click=Form", tmp_path)
    details = doc.find(id="details-body")[0]
    assert details.attrs.get("data-selected") == "goal:Form"
    for p in parse_model_file(ROOT / "examples/recon/appendix-e.gmods").goal("Form").params:
        assert p.name in details.content()


def test_screenshot(appendix_e: tuple[Path, object, object], tmp_path: Path) -> None:
    import numpy as np
    from matplotlib.image import imread

    page, _, _ = appendix_e
    shot = tmp_path / "appendix-e.png"
    done = _run([f"--screenshot={shot}", "--window-size=1400,1000",
                 f"file://{page}#step=12"], tmp_path)
    assert done.returncode == 0 and shot.exists(), done.stderr[-2000:]
    pixels = imread(str(shot))
    assert pixels.shape[0] == 1000 and pixels.shape[1] == 1400
    assert float(np.std(pixels)) > 0.05, "the screenshot is not blank"
