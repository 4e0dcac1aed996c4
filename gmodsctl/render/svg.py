"""SVG drawings with no system dependency (issue 27): a tidy top-down tree layout of the
goal model (or an instance tree) in plain Python, the thesis's notation, labels as the
user wrote them (``@label``), a legend and a title. Deterministic: the same model gives
byte-identical SVG.

Layout: every subtree owns a contiguous horizontal band (its width is the larger of its
root's box and its children's bands side by side), so no two goal boxes overlap by
construction. Triggers and ``precedes`` are arcs between boxes; each label is placed at its
arc's apex and moved up, in steps, until it overlaps no box and no other label (greedy,
deterministic). ``tests/render/test_svg.py`` checks the geometry at 200 goals.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from html import escape
from typing import TYPE_CHECKING

from gmodsctl.model import Model

if TYPE_CHECKING:
    from gmodsctl.runtime.engine import Engine

CHAR_W, LINE_H, PAD, H_GAP, V_GAP = 7.0, 15.0, 8.0, 16.0, 46.0
STATE_FILL = {"triggered": "#fff2b3", "active": "#b9e6b3", "achieved": "#9ec5fe",
              "failed": "#f5a3a3", "obviated": "#dddddd", "removed": "#eeeeee"}
POSITIVE, NEGATIVE, PRECEDES = "#1f6f2f", "#b22222", "#555555"


@dataclass
class Box:
    """A node: its text lines, where it is (top-left), how big."""

    key: str
    lines: list[str]
    fill: str = "#ffffff"
    children: list[Box] = field(default_factory=list)
    x: float = 0.0
    y: float = 0.0

    @property
    def w(self) -> float:
        return max(len(s) for s in self.lines) * CHAR_W + 2 * PAD

    @property
    def h(self) -> float:
        return len(self.lines) * LINE_H + PAD

    def rect(self) -> tuple[float, float, float, float]:
        return (self.x, self.y, self.x + self.w, self.y + self.h)


@dataclass
class Label:
    text: str
    x: float
    y: float

    def rect(self) -> tuple[float, float, float, float]:
        w = len(self.text) * CHAR_W * 0.85 + 6
        return (self.x - w / 2, self.y - 11, self.x + w / 2, self.y + 3)


def overlaps(a: tuple[float, float, float, float], b: tuple[float, float, float, float]
             ) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _band(b: Box) -> float:
    kids = sum(_band(c) for c in b.children) + H_GAP * max(len(b.children) - 1, 0)
    return max(b.w, kids)


def layout(root: Box, x: float = 20.0, top: float = 60.0) -> list[Box]:
    """Positions every box of the tree (a band per subtree); the boxes in pre-order."""
    heights: dict[int, float] = {}

    def depth_heights(b: Box, d: int) -> None:
        heights[d] = max(heights.get(d, 0.0), b.h)
        for c in b.children:
            depth_heights(c, d + 1)
    depth_heights(root, 0)
    ys = [top]
    for d in range(1, len(heights)):
        ys.append(ys[-1] + heights[d - 1] + V_GAP)
    out: list[Box] = []

    def place(b: Box, left: float, d: int) -> None:
        band = _band(b)
        b.x, b.y = left + (band - b.w) / 2, ys[d]
        out.append(b)
        kids = sum(_band(c) for c in b.children) + H_GAP * max(len(b.children) - 1, 0)
        cx = left + (band - kids) / 2
        for c in b.children:
            place(c, cx, d + 1)
            cx += _band(c) + H_GAP
    place(root, x, 0)
    return out


def _f(v: float) -> str:
    return f"{round(v, 1):g}"


def _text(x: float, y: float, s: str, size: int = 12, anchor: str = "middle",
          weight: str = "normal", fill: str = "#111111") -> str:
    return (f'<text x="{_f(x)}" y="{_f(y)}" font-size="{size}" text-anchor="{anchor}" '
            f'font-weight="{weight}" fill="{fill}">{escape(s)}</text>')


@dataclass
class Arc:
    source: str
    target: str
    label: str
    colour: str
    dash: str
    bar: bool = False


def geometry(root: Box, arcs: list[Arc]) -> tuple[list[Box], list[Label]]:
    """Where everything goes: the boxes, and each arc's label (what the picture draws)."""
    parts: list[str] = []
    return _geometry(root, arcs, parts)[:2]


def _geometry(root: Box, arcs: list[Arc], parts: list[str]
              ) -> tuple[list[Box], list[Label], list[tuple[float, float, float, float]]]:
    boxes = layout(root)
    by_key = {b.key: b for b in boxes}
    taken = [b.rect() for b in boxes]
    for b in boxes:
        for c in b.children:
            parts.append(f'<line x1="{_f(b.x + b.w / 2)}" y1="{_f(b.y + b.h)}" '
                         f'x2="{_f(c.x + c.w / 2)}" y2="{_f(c.y)}" stroke="#333333"/>')
    labels: list[Label] = []
    for i, a in enumerate(arcs):
        s, t = by_key.get(a.source), by_key.get(a.target)
        if s is None or t is None:
            continue
        x1, y1 = s.x + s.w / 2 + 6, s.y
        x2, y2 = t.x + t.w / 2 - 6, t.y
        lift = 30 + 8 * (i % 4)
        cx, cy = (x1 + x2) / 2, min(y1, y2) - lift
        mark = f' marker-end="url(#{"bar" if a.bar else "arrow"}-{a.colour[1:]})"'
        parts.append(f'<path d="M{_f(x1)},{_f(y1)} Q{_f(cx)},{_f(cy)} {_f(x2)},{_f(y2)}" '
                     f'fill="none" stroke="{a.colour}" stroke-dasharray="{a.dash}"{mark}/>')
        lab = Label(a.label, cx, (y1 + y2) / 4 + cy / 2)
        while any(overlaps(lab.rect(), r) for r in taken):
            lab.y -= 8
        taken.append(lab.rect())
        labels.append(lab)
    return boxes, labels, taken


def draw(title: str, root: Box, arcs: list[Arc], legend: list[tuple[str, str, str]]) -> str:
    """The whole picture: boxes, tree lines, arcs with placed labels, legend, title."""
    parts: list[str] = []
    boxes, labels, taken = _geometry(root, arcs, parts)
    for lab in labels:
        r = lab.rect()
        parts.append(f'<rect x="{_f(r[0])}" y="{_f(r[1])}" width="{_f(r[2] - r[0])}" '
                     f'height="{_f(r[3] - r[1])}" fill="#ffffff" fill-opacity="0.85"/>')
        parts.append(_text(lab.x, lab.y, lab.text, 10))
    for b in boxes:
        parts.append(f'<g class="goal" data-key="{escape(b.key)}"><rect x="{_f(b.x)}" '
                     f'y="{_f(b.y)}" width="{_f(b.w)}" height="{_f(b.h)}" rx="6" '
                     f'fill="{b.fill}" stroke="#222222"/>')
        for j, line in enumerate(b.lines):
            bold = "bold" if j == (1 if b.lines[0].startswith("«") else 0) else "normal"
            parts.append(_text(b.x + b.w / 2, b.y + PAD / 2 + LINE_H * (j + 0.8), line,
                               12 if bold == "bold" else 11, weight=bold))
        parts.append("</g>")
    all_rects = taken
    min_y = min(r[1] for r in all_rects)
    right = max(r[2] for r in all_rects)
    bottom = max(r[3] for r in all_rects)
    shift = max(0.0, 50 - min_y)
    ly = bottom + 30
    leg = [_text(20, ly, "Legend", 12, "start", "bold")]
    for k, (what, colour, dash) in enumerate(legend):
        yy = ly + 18 * (k + 1)
        if dash == "fill":      # a state colour: a swatch
            leg.append(f'<rect x="20" y="{_f(yy - 10)}" width="40" height="12" rx="3" '
                       f'fill="{colour}" stroke="#222222"/>')
        else:
            leg.append(f'<line x1="20" y1="{_f(yy - 4)}" x2="60" y2="{_f(yy - 4)}" '
                       f'stroke="{colour}" stroke-dasharray="{dash}"/>')
        leg.append(_text(68, yy, what, 11, "start"))
    width = max(right, 360) + 20
    height = ly + 18 * (len(legend) + 1) + 10 + shift
    defs = "".join(
        f'<marker id="arrow-{c[1:]}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" '
        f'markerHeight="7" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="{c}"/></marker>'
        f'<marker id="bar-{c[1:]}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="8" '
        f'markerHeight="8" orient="auto"><path d="M9,0 L9,10" stroke="{c}" '
        'stroke-width="2"/></marker>'
        for c in (POSITIVE, NEGATIVE, PRECEDES))
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{_f(width)}" '
            f'height="{_f(height)}" viewBox="0 0 {_f(width)} {_f(height)}" '
            'font-family="Helvetica, Arial, sans-serif">\n'
            f"<defs>{defs}</defs>\n"
            f'<rect width="100%" height="100%" fill="#ffffff"/>\n'
            + _text(20, 30, title, 16, "start", "bold") + "\n"
            f'<g transform="translate(0,{_f(shift)})">\n'
            + "\n".join(parts) + "\n" + "\n".join(leg) + "\n</g>\n</svg>\n")


def _goal_box(m: Model, name: str) -> Box:
    g = m.goal(name)
    label = dict(g.meta).get("label", name)
    lines = ([f"«{g.decomposition}»"] if g.decomposition else []) + [label]
    if label != name:
        lines.append(f"[{name}]")
    if g.params:
        lines.append("(" + ", ".join(p.name for p in g.params) + ")")
    return Box(name, lines, children=[_goal_box(m, c) for c in g.children])


LEGEND = [("positive trigger: event(keys)", POSITIVE, "6,3"),
          ("negative trigger: removes matching goals", NEGATIVE, "6,3"),
          ("A precedes B", PRECEDES, "2,3"), ("decomposition (AND/OR above the goal)",
                                              "#333333", "0")]


def model_parts(m: Model) -> tuple[Box, list[Arc]]:
    root = m.root
    if root is None:
        raise ValueError("the model has no goals")
    arcs = [Arc(t.source, t.target, t.event + (f"({', '.join(t.keys)})" if t.keys else ""),
                POSITIVE if t.positive else NEGATIVE, "6,3", bar=not t.positive)
            for t in m.triggers]
    arcs += [Arc(p.before, p.after, "precedes", PRECEDES, "2,3") for p in m.precedes]
    return _goal_box(m, root.name), arcs


def model_svg(m: Model) -> str:
    """The goal model as the thesis draws it (Fig. 5.7's notation)."""
    root, arcs = model_parts(m)
    return draw(f"{m.title or m.name} - goal model", root, arcs, LEGEND)


def instances_svg(e: Engine, title: str = "instances") -> str:
    """An instance tree: states as colours, each instance's keys and values."""
    def box(inst: object) -> Box:
        i = inst  # an Instance
        items = sorted(i.values.items())  # type: ignore[attr-defined]
        vals = [f"{k} = {v}"[:32] for k, v in items[:4]]
        if len(items) > 4:
            vals.append(f"... {len(items) - 4} more")
        lines = [i.id, str(i.state), *vals]  # type: ignore[attr-defined]
        return Box(i.id, lines, STATE_FILL.get(str(i.state), "#ffffff"),  # type: ignore[attr-defined]
                   [box(c) for c in i.children])  # type: ignore[attr-defined]
    if e.root is None:
        raise ValueError("nothing is instantiated yet")
    legend = [(f"{s}", STATE_FILL[s], "fill") for s in STATE_FILL]
    return draw(f"{title} - instance tree", box(e.root), [], legend)


__all__ = ["Box", "Label", "geometry", "instances_svg", "layout", "model_parts", "model_svg",
           "overlaps"]
