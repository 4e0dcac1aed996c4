"""SVG without Graphviz (issue 27, item 1): deterministic, every goal label present, and
readable at 200 goals - no two goal boxes overlap, no label overlaps a box or another
label (checked on the laid-out geometry)."""

from __future__ import annotations

import random
import re
from pathlib import Path

from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.cli import cli
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.render import svg as S
from tests.conftest import ROOT


def big_model(n: int = 200, seed: int = 0) -> str:
    rng = random.Random(seed)
    parents: list[int | None] = [None] + [rng.randrange(0, i) for i in range(1, n)]
    kids: dict[int, list[int]] = {i: [] for i in range(n)}
    for i, p in enumerate(parents):
        if p is not None:
            kids[p].append(i)
    lines: list[str] = ["model big"]

    def goal(i: int, ind: str) -> None:
        head = f'{ind}@label("Goal number {i}") goal G{i}(k)'
        if kids[i]:
            lines.append(head + " and {")
            for c in kids[i]:
                goal(c, ind + "  ")
            lines.append(ind + "}")
        else:
            lines.append(head)
    goal(0, "")
    for t in range(40):
        a = rng.randrange(1, n)
        p = parents[a]
        lines.append(f"trigger ev{t}(k) : G{p} -> G{a}" if p is not None
                     else f"// no trigger {t}")
    return "\n".join(lines) + "\n"


def test_two_hundred_goals_overlap_nothing() -> None:
    m = parse_model(big_model())
    assert len(m.goals) == 200 and len(m.triggers) > 10
    boxes, labels = S.geometry(*S.model_parts(m))
    rects = [b.rect() for b in boxes]
    for i, a in enumerate(rects):
        for b in rects[i + 1:]:
            assert not S.overlaps(a, b), (a, b)
    for i, lab in enumerate(labels):
        r = lab.rect()
        assert not any(S.overlaps(r, b) for b in rects), lab
        assert not any(S.overlaps(r, o.rect()) for o in labels[i + 1:]), lab
    text = S.model_svg(m)
    assert all(f"Goal number {i}" in text for i in range(200))


def test_every_shipped_spec_renders_deterministically(tmp_path: Path) -> None:
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model_file(path)
        a, b = S.model_svg(m), S.model_svg(parse_model_file(path))
        assert a == b and a.startswith("<svg") and a.rstrip().endswith("</svg>")
        labels = [dict(g.meta).get("label", g.name) for g in m.goals]
        assert all(re.sub("&", "&amp;", x) in a for x in labels), path
        assert "Legend" in a and ("negative trigger" in a)


def test_the_cli_draws_svg_without_graphviz(tmp_path: Path, monkeypatch: object) -> None:
    import shutil
    monkeypatch.setattr(shutil, "which", lambda _: None)  # type: ignore[attr-defined]
    out = tmp_path / "m.svg"
    r = CliRunner().invoke(cli, ["render", "--format", "svg", "-o", str(out),
                                 str(ROOT / "specs/ied.gmods")])
    assert r.exit_code == 0, r.output
    assert out.read_text().startswith("<svg")
    t = tmp_path / "t.svg"
    r = CliRunner().invoke(cli, ["render", "--format", "svg", "-o", str(t), "--trace",
                                 str(ROOT / "examples/recon/appendix-e.trace")])
    assert r.exit_code == 0, r.output
    assert "achieved" in t.read_text() or "active" in t.read_text()


def _rects(svg: str, cls: str) -> list[tuple[float, float, float, float]]:
    out = []
    for m in re.finditer(rf'<g class="{cls}" data-key="[^"]*"[^>]*><rect x="([\d.]+)" '
                         r'y="([\d.]+)" width="([\d.]+)" height="([\d.]+)"', svg):
        x, y, w, h = map(float, m.groups())
        out.append((x, y, x + w, y + h))
    return out


def test_role_model_svg_draws_every_relation_without_overlap(tmp_path: Path) -> None:
    for spec in ("cms", "ied", "retrieval"):
        m = parse_model_file(ROOT / f"specs/{spec}.gmods")
        svg = S.role_svg(m)
        assert svg == S.role_svg(m)
        boxes = [r for cls in ("goal", "role", "capability", "attribute", "agent")
                 for r in _rects(svg, cls)]
        assert len(boxes) == (len({g for r in m.roles for g in r.achieves}) + len(m.roles)
                              + len({c for r in m.roles for c in r.requires})
                              + len({a for r in m.roles for a in r.needs}) + len(m.agents))
        for i, a in enumerate(boxes):
            assert not any(S.overlaps(a, b) for b in boxes[i + 1:]), spec
        required = {c for r in m.roles for c in r.requires}
        relations = (sum(len(r.achieves) + len(r.requires) + len(r.needs) for r in m.roles)
                     + sum(len(set(m.agent_possesses(a)) & required) for a in m.agents))
        assert svg.count("<line ") - 4 == relations, spec     # 4 legend lines
    out = tmp_path / "roles.svg"
    r = CliRunner().invoke(cli, ["render", str(ROOT / "specs/ied.gmods"), "--roles",
                                 "--format", "svg", "-o", str(out)])
    assert r.exit_code == 0 and 'class="role"' in out.read_text(encoding="utf-8")


RECT = st.tuples(st.integers(-300, 300), st.integers(-300, 300), st.integers(0, 200),
                 st.integers(0, 200)).map(lambda t: (t[0] / 2, t[1] / 2, t[0] / 2 + t[2] / 2,
                                                     t[1] / 2 + t[3] / 2))


@settings(max_examples=300, deadline=None)
@given(st.lists(RECT, max_size=40), st.lists(RECT, min_size=1, max_size=10))
def test_the_grid_of_placed_rectangles_answers_as_testing_every_one(
        placed: list[tuple[float, float, float, float]],
        asked: list[tuple[float, float, float, float]]) -> None:
    """Label placement asks whether a rectangle overlaps any placed one: the grid's
    answer is the scan's, for rectangles on cell edges, of zero width, and negative."""
    taken = S._Taken(list(placed))
    every = list(placed)
    for r in asked:
        assert taken.hits(r) == any(S.overlaps(r, s) for s in every), r
        taken.add(r)
        every.append(r)
    assert taken.rects == every


def test_a_chain_of_goals_is_laid_out_in_bands() -> None:
    """Bands are computed once per subtree (memoised): the same places as without."""
    text = "model chain\n" + "".join("  " * i + f"goal C{i} and {{\n" for i in range(60)) + \
        "  " * 60 + "goal Leaf\n" + "".join("  " * i + "}\n" for i in reversed(range(60)))
    boxes, _ = S.geometry(*S.model_parts(parse_model(text)))
    assert len(boxes) == 61
    assert len({b.x + b.w / 2 for b in boxes}) == 1     # every centre on one vertical
    assert [b.y for b in boxes] == sorted(b.y for b in boxes)
