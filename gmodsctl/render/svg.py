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

from dataclasses import field
from html import escape
from math import floor
from typing import TYPE_CHECKING

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model

if TYPE_CHECKING:
    from gmodsctl.runtime.engine import Engine
    from gmodsctl.runtime.instance import Instance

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
    cls: str = "goal"
    data: str = ""
    """Extra attributes of the box's ``<g>`` (``data-state``, ``data-spec``)."""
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


def _band(b: Box, bands: dict[int, float] | None = None) -> float:
    """The width of ``b``'s band. ``bands``: each subtree's band once computed (laying
    out a chain of 256 goals would otherwise compute every band once per ancestor)."""
    if bands is not None:
        got = bands.get(id(b))
        if got is not None:
            return got
    kids = sum(_band(c, bands) for c in b.children) + H_GAP * max(len(b.children) - 1, 0)
    band = max(b.w, kids)
    if bands is not None:
        bands[id(b)] = band
    return band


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
    bands: dict[int, float] = {}

    def place(b: Box, left: float, d: int) -> None:
        band = _band(b, bands)
        b.x, b.y = left + (band - b.w) / 2, ys[d]
        out.append(b)
        kids = sum(_band(c, bands) for c in b.children) + \
            H_GAP * max(len(b.children) - 1, 0)
        cx = left + (band - kids) / 2
        for c in b.children:
            place(c, cx, d + 1)
            cx += _band(c, bands) + H_GAP
    place(root, x, 0)
    return out


class _Taken:
    """The rectangles placed so far, bucketed in a grid of ``CELL``-pixel cells: whether
    a label overlaps one looks only at the cells its rectangle touches. The answer is
    the test against every rectangle (two rectangles that overlap share a point, whose
    cell both are listed in); the cost is no longer labels x rectangles (at 2,000 goals
    that was 13 million tests, 30 s)."""

    CELL = 64.0

    def __init__(self, rects: list[tuple[float, float, float, float]]) -> None:
        self.rects = rects
        self.grid: dict[tuple[int, int], list[tuple[float, float, float, float]]] = {}
        for r in rects:
            self._file(r)

    def _cells(self, r: tuple[float, float, float, float]) -> list[tuple[int, int]]:
        c = self.CELL
        return [(i, j) for i in range(floor(r[0] / c), floor(r[2] / c) + 1)
                for j in range(floor(r[1] / c), floor(r[3] / c) + 1)]

    def _file(self, r: tuple[float, float, float, float]) -> None:
        grid = self.grid
        for cell in self._cells(r):
            got = grid.get(cell)
            if got is None:
                grid[cell] = [r]
            else:
                got.append(r)

    def add(self, r: tuple[float, float, float, float]) -> None:
        self.rects.append(r)
        self._file(r)

    def hits(self, r: tuple[float, float, float, float]) -> bool:
        grid = self.grid
        return any(overlaps(r, s) for cell in self._cells(r) for s in grid.get(cell, ()))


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
    taken = _Taken([b.rect() for b in boxes])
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
        while taken.hits(lab.rect()):
            lab.y -= 8
        taken.add(lab.rect())
        labels.append(lab)
    return boxes, labels, taken.rects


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
        parts.extend(_box_svg(b, b.cls, b.data))
    return _frame(title, parts, taken, legend)


def _frame(title: str, parts: list[str], taken: list[tuple[float, float, float, float]],
           legend: list[tuple[str, str, str]]) -> str:
    """Title, the drawing, and a legend below it, in one ``<svg>``."""
    min_y = min(r[1] for r in taken)
    right = max(r[2] for r in taken)
    bottom = max(r[3] for r in taken)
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
    width = max(right, 360, 40 + len(title) * CHAR_W * 1.3) + 20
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


def _box_svg(b: Box, cls: str, extra: str = "", rx: int = 6) -> list[str]:
    out = [f'<g class="{cls}" data-key="{escape(b.key)}"{extra}><rect x="{_f(b.x)}" '
           f'y="{_f(b.y)}" width="{_f(b.w)}" height="{_f(b.h)}" rx="{rx}" '
           f'fill="{b.fill}" stroke="#222222"/>']
    for j, line in enumerate(b.lines):
        bold = "bold" if j == (1 if b.lines[0].startswith("«") else 0) else "normal"
        out.append(_text(b.x + b.w / 2, b.y + PAD / 2 + LINE_H * (j + 0.8), line,
                         12 if bold == "bold" else 11, weight=bold))
    out.append("</g>")
    return out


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
    """An instance tree: states as colours, each instance's keys and values, and who is
    assigned to it."""
    def box(i: Instance) -> Box:
        items = sorted(i.values.items())
        vals = [f"{k} = {v}"[:32] for k, v in items[:4]]
        if len(items) > 4:
            vals.append(f"... {len(items) - 4} more")
        who = [f"→ {a.agent} ({a.role})"[:32] for a in e.assigned_to(i.id)]
        state = str(i.state)
        return Box(i.id, [i.id, state, *vals, *who], STATE_FILL.get(state, "#ffffff"),
                   [box(c) for c in i.children], cls="instance",
                   data=f' data-state="{escape(state)}" data-spec="{escape(i.spec)}"')
    if e.root is None:
        raise ValueError("nothing is instantiated yet")
    legend = [(f"{s}", STATE_FILL[s], "fill") for s in STATE_FILL]
    return draw(f"{title} - instance tree", box(e.root), [], legend)


ACHIEVES, REQUIRES, NEEDS, POSSESSES = "#4060a0", "#8a5a00", "#6a3d9a", "#2f7f7f"
ROLE_LEGEND = [("role achieves goal", ACHIEVES, "0"), ("role requires capability",
                                                        REQUIRES, "6,3"),
               ("role needs attribute", NEEDS, "2,3"),
               ("agent possesses capability", POSSESSES, "4,2")]


def _row(boxes: list[Box], y: float, width: float) -> None:
    """Places a row of boxes left to right, centred in ``width``."""
    total = sum(b.w for b in boxes) + H_GAP * max(len(boxes) - 1, 0)
    x = 20 + (width - total) / 2
    for b in boxes:
        b.x, b.y = x, y
        x += b.w + H_GAP


def _order(boxes: list[Box], links: dict[str, list[str]], above: list[Box]) -> list[Box]:
    """Barycentre ordering (Sugiyama's crossing heuristic, one sweep): each box goes
    under the mean position of what it links to in the row above; ties keep the order
    the model declares them in."""
    pos = {b.key: k for k, b in enumerate(above)}

    def centre(item: tuple[int, Box]) -> tuple[float, int]:
        k, b = item
        xs = [pos[t] for t in links.get(b.key, []) if t in pos]
        return (sum(xs) / len(xs) if xs else float(len(above)), k)
    return [b for _, b in sorted(enumerate(boxes), key=centre)]


def role_svg(m: Model) -> str:
    """The role model (Figs. 4.3 and 5.8): the leaf goals roles achieve, the roles, the
    capabilities and attributes they require and need, and the agents with what they
    possess, in four rows ordered to keep lines from crossing."""
    if not m.roles:
        raise ValueError("the model has no roles")
    achieved = m.achieved
    leaves = [g.name for g in m.goals if g.name in achieved]
    goals = [Box(f"goal:{n}", [dict(m.goal_index[n].meta).get("label", n)], "#ffffff",
                 cls="goal", data=f' data-goal="{escape(n)}"') for n in leaves]
    roles = [Box(f"role:{r.name}", [r.name] + (["goodness: own"] if r.goodness else []),
                 "#eef3ff", cls="role") for r in m.roles]
    roles = _order(roles, {f"role:{r.name}": [f"goal:{g}" for g in r.achieves]
                           for r in m.roles}, goals)
    wanted = [f"cap:{c}" for r in m.roles for c in r.requires] + \
        [f"attr:{a}" for r in m.roles for a in r.needs]
    things = [Box(k, [k.split(":", 1)[1], "capability" if k.startswith("cap:") else
                      "attribute"], "#fff8e6" if k.startswith("cap:") else "#f3ecfb",
                  cls="capability" if k.startswith("cap:") else "attribute")
              for k in dict.fromkeys(wanted)]
    links: dict[str, list[str]] = {}
    for r in m.roles:
        for k in [f"cap:{c}" for c in r.requires] + [f"attr:{a}" for a in r.needs]:
            links.setdefault(k, []).append(f"role:{r.name}")
    things = _order(things, links, roles)
    agents = [Box(f"agent:{a.name}", [a.name] + ([a.type] if a.type else []), "#e9f6f4",
                  cls="agent") for a in m.agents]
    agents = _order(agents, {f"agent:{a.name}": [f"cap:{c}" for c in m.agent_possesses(a)]
                             for a in m.agents}, things)
    rows = [row for row in (goals, roles, things, agents) if row]
    width = max(sum(b.w for b in row) + H_GAP * (len(row) - 1) for row in rows)
    y = 60.0
    for row in rows:
        _row(row, y, width)
        y += max(b.h for b in row) + V_GAP * 1.6
    at = {b.key: b for row in rows for b in row}
    parts: list[str] = []

    def line(a: str, b: str, colour: str, dash: str) -> None:
        s, t = at.get(a), at.get(b)
        if s is None or t is None:
            return
        parts.append(f'<line x1="{_f(s.x + s.w / 2)}" y1="{_f(s.y + s.h)}" '
                     f'x2="{_f(t.x + t.w / 2)}" y2="{_f(t.y)}" stroke="{colour}" '
                     f'stroke-dasharray="{dash}"/>')
    for r in m.roles:
        for g in r.achieves:
            line(f"goal:{g}", f"role:{r.name}", ACHIEVES, "0")
        for c in r.requires:
            line(f"role:{r.name}", f"cap:{c}", REQUIRES, "6,3")
        for a in r.needs:
            line(f"role:{r.name}", f"attr:{a}", NEEDS, "2,3")
    for ag in m.agents:
        for c in m.agent_possesses(ag):
            line(f"cap:{c}", f"agent:{ag.name}", POSSESSES, "4,2")
    for row in rows:
        for b in row:
            parts.extend(_box_svg(b, b.cls, b.data, rx=14 if b.cls == "role" else 6))
    legend = [x for x in ROLE_LEGEND if m.agents or x[1] != POSSESSES]
    return _frame(f"{m.title or m.name} - role model", parts,
                  [b.rect() for row in rows for b in row], legend)


__all__ = ["Box", "Label", "geometry", "instances_svg", "layout", "model_parts", "model_svg",
           "overlaps", "role_svg"]
