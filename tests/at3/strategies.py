"""Models agentTool III can hold, in the order an aT3 file gives them (writer.canonical)."""

from __future__ import annotations

from hypothesis import assume
from hypothesis import strategies as st

from gmodsctl.at3.names import identifier
from gmodsctl.model import Model, Param, Precedes, SpecGoal, Trigger
from gmodsctl.model.org import Named, Role

idents = st.from_regex(r"[A-Za-z][a-z0-9]{0,4}([A-Z][a-z0-9]{0,3}){0,2}", fullmatch=True) \
    .filter(lambda s: identifier(s) == s)
texts = st.text(st.characters(blacklist_categories=("Cs", "Cc")), min_size=1, max_size=10)


def spaced(name: str) -> str | None:
    """A free-text label that becomes ``name`` again ("BeHolon" -> "Be Holon")."""
    out = "".join(" " + c if c.isupper() and i else c for i, c in enumerate(name))
    return out if out != name and identifier(out) == name else None


@st.composite
def _meta(draw: st.DrawFn, name: str, fields: list[tuple[str, st.SearchStrategy[str]]]
          ) -> tuple[tuple[str, str], ...]:
    out: list[tuple[str, str]] = []
    for key, values in fields:
        if key == "label":
            label = spaced(name)
            if label is not None and draw(st.booleans()):
                out.append(("label", label))
        elif draw(st.booleans()):
            out.append((key, draw(values)))
    return tuple(out)


GOAL_META = [("id", st.uuids().map(str)), ("label", st.just("")), ("number", texts),
             ("preference", st.sampled_from(["0.5", "2.0"])), ("definition", texts),
             ("description", texts), ("layout", st.just("1 2 3 4")),
             ("color", st.sampled_from(["Yellow", "Red"]))]
PARAM_META = [("label", st.just("")), ("type", idents), ("collection", st.just("Collection"))]


@st.composite
def at3_models(draw: st.DrawFn) -> Model:
    names = draw(st.lists(idents, min_size=1, max_size=7, unique=True))
    keys = draw(st.lists(idents, max_size=4, unique=True))
    parents: dict[str, str | None] = {names[0]: None}
    for i, g in enumerate(names[1:], start=1):
        parents[g] = names[draw(st.integers(0, i - 1))]
    children = {g: [c for c in names if parents[c] == g] for g in names}
    order: list[str] = []
    stack = [names[0]]
    while stack:
        g = stack.pop()
        order.append(g)
        stack.extend(reversed(children[g]))
    # one text per key: aT3 matches keys by their text, so two texts of one identifier
    # are two keys there, and the importer refuses them (at3-name)
    labelled = {k: spaced(k) is not None and draw(st.booleans()) for k in keys}
    goals = []
    for g in order:
        gks: list[str] = draw(st.lists(st.sampled_from(keys), unique=True)) if keys else []
        params = tuple(Param(k, None, meta=(("label", spaced(k) or k),) * labelled[k] +
                             draw(_meta(k, PARAM_META[1:]))) for k in gks)
        decomp = draw(st.sampled_from(["and", "or"])) if children[g] else None
        goals.append(SpecGoal(g, params, decomp, parents[g], tuple(children[g]),  # type: ignore[arg-type]
                              meta=draw(_meta(g, GOAL_META))))
    triggers = []
    for src in order:
        for _ in range(draw(st.integers(0, 2))):
            ev = draw(idents)
            ks = tuple(draw(st.lists(st.sampled_from(keys), unique=True))) if keys else ()
            meta: list[tuple[str, str]] = []
            if draw(st.booleans()):
                meta.append(("min", "1"))
            if draw(st.booleans()):
                meta.append(("bendpoints", "1,2;3,4"))
            for k in ks:
                if labelled[k]:
                    meta.append((f"label_{k}", spaced(k) or k))
                if draw(st.booleans()):
                    meta.append((f"type_{k}", draw(idents)))
            triggers.append(Trigger(ev, tuple(ks), src, draw(st.sampled_from(names)),
                                    draw(st.booleans()), meta=tuple(meta)))
    precedes = []
    for before in order:
        for after in draw(st.lists(st.sampled_from(names), max_size=1)):
            precedes.append(Precedes(before, after))
    caps = draw(st.lists(idents, max_size=3, unique=True))
    role_names = draw(st.lists(idents, max_size=3, unique=True))
    roles = []
    for r in role_names:
        ach = tuple(draw(st.lists(st.sampled_from(names), max_size=2, unique=True)))
        req = tuple(draw(st.lists(st.sampled_from(caps), max_size=2, unique=True))) if caps \
            else ()
        rmeta = tuple((f"score_{g}", "0.5") for g in ach if draw(st.booleans()))
        roles.append(Role(r, ach, req, meta=rmeta))
    title = draw(st.none() | texts)
    assume(title != "M")
    return Model("M", title, tuple(goals), tuple(triggers), tuple(precedes),
                 capabilities=tuple(Named(c) for c in caps), roles=tuple(roles))
