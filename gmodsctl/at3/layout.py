"""Default diagram positions for goals without a ``@layout``: a plain tree layout, so an
exported model opens readably in agentTool III. Import omits a ``@layout`` equal to this
default, which keeps import ∘ export the identity."""

from __future__ import annotations

from gmodsctl.model import Model

WIDTH, HEIGHT = 180, 140


def auto_layout(m: Model) -> dict[str, str]:
    """Goal name -> ``"x y width height"``: depth down, pre-order index across."""
    out: dict[str, str] = {}
    root = m.root
    if root is None:
        return out
    column = 0
    stack = [(root.name, 0)]
    seen: set[str] = set()
    while stack:
        name, depth = stack.pop()
        if name in seen or name not in m.goal_index:
            continue
        seen.add(name)
        out[name] = f"{10 + column * WIDTH} {10 + depth * HEIGHT} -1 -1"
        column += 1
        stack.extend((c, depth + 1) for c in reversed(m.goal_index[name].children))
    return out
