"""Hypothesis strategies for whole models and expressions (shared by several tests)."""

from __future__ import annotations

from hypothesis import strategies as st

from gmodsctl.model import expr as E
from gmodsctl.model.org import Agent, AgentType, Attribute, Gain, Named, Pmf, Role, Table
from gmodsctl.model.prop import Property
from gmodsctl.model.spec import Model, Param, Precedes, SpecGoal, Trigger

KEYWORDS = set("""model title goal trigger capability attribute characteristic table pmf
role agenttype agent agents and or in precedes moderates utilizes achieves requires needs
uses contains goodness gains when possesses has if then else let not sum count quality
quantity unbounded higher lower property always never possible forall exists is robust
against loss of""".split())

names = st.from_regex(r"[a-z][a-z0-9_]{0,5}", fullmatch=True).filter(lambda s: s not in KEYWORDS)
upper_names = st.from_regex(r"[A-Z][A-Za-z0-9]{0,5}", fullmatch=True)
numbers = st.one_of(st.integers(0, 1000).map(float),
                    st.floats(0, 1e6, allow_nan=False, allow_infinity=False))
signed = st.one_of(st.integers(-1000, 1000).map(float),
                   st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False))
texts = st.text(st.characters(blacklist_categories=["Cs"]), max_size=12)


def exprs(max_leaves: int = 12) -> st.SearchStrategy[E.Expr]:
    heads = st.sampled_from(["agent", "goal", "role"])
    refs = st.one_of(
        names.map(lambda n: E.Ref((n,))),
        st.tuples(heads, names).map(lambda t: E.Ref(t)),
        st.tuples(names, st.just("goal"), names).map(lambda t: E.Ref(t)),
    )
    leaves = st.one_of(numbers.map(E.Num), texts.map(E.Str), refs, st.just(E.Count("assignments")))

    def extend(inner: st.SearchStrategy[E.Expr]) -> st.SearchStrategy[E.Expr]:
        return st.one_of(
            st.tuples(st.sampled_from(E.BINARY_OPS), inner, inner).map(
                lambda t: E.Binary(*t)),
            inner.map(E.Neg),
            inner.map(E.Not),
            st.tuples(inner, inner).map(lambda t: E.Default(*t)),
            st.tuples(names, inner).map(lambda t: E.Index(*t)),
            st.tuples(names, st.lists(inner, max_size=3).map(tuple)).map(lambda t: E.Call(*t)),
            st.tuples(inner, inner, inner).map(lambda t: E.If(*t)),
            st.tuples(st.lists(st.tuples(names, inner), min_size=1, max_size=2).map(tuple),
                      inner).map(lambda t: E.Let(*t)),
            st.tuples(names, inner).map(lambda t: E.Sum(t[0], "assignments", t[1])),
            st.tuples(inner, st.sampled_from(E.STATES)).map(lambda t: E.Is(*t)),
            inner.filter(lambda x: not (isinstance(x, E.Ref) and len(x.path) == 1)).map(
                E.CountOf),
            st.tuples(st.sampled_from(["forall", "exists"]),
                      st.lists(names, min_size=1, max_size=2).map(tuple), upper_names,
                      inner).map(lambda t: E.Quant(*t)),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


metas = st.lists(st.tuples(st.sampled_from(["label", "number", "description", "type"]), texts),
                 max_size=2).map(tuple)


@st.composite
def models(draw: st.DrawFn) -> Model:
    goal_names = draw(st.lists(upper_names, min_size=1, max_size=8, unique=True))
    keys = draw(st.lists(names, min_size=0, max_size=4, unique=True))
    goals: list[SpecGoal] = []
    parents: dict[str, str | None] = {goal_names[0]: None}
    for i, g in enumerate(goal_names[1:], start=1):
        parents[g] = goal_names[draw(st.integers(0, i - 1))]
    children = {g: [c for c in goal_names if parents[c] == g] for g in goal_names}
    order: list[str] = []
    stack = [goal_names[0]]
    while stack:
        g = stack.pop()
        order.append(g)
        stack.extend(reversed(children[g]))
    for g in order:
        params = tuple(Param(k, draw(st.none() | st.lists(texts, min_size=1, max_size=3)
                                     .map(tuple)), meta=draw(metas))
                       for k in draw(st.lists(st.sampled_from(keys), unique=True))
                       ) if keys else ()
        decomp = draw(st.sampled_from([None, "and", "or"]))
        goals.append(SpecGoal(g, params, decomp, parents[g], tuple(children[g]),  # type: ignore[arg-type]
                              meta=draw(metas)))
    goal_st = st.sampled_from(goal_names)
    triggers = draw(st.lists(st.builds(
        Trigger, names, st.lists(names, max_size=3, unique=True).map(tuple), goal_st, goal_st,
        st.booleans(), meta=metas), max_size=4))
    precedes = draw(st.lists(st.builds(Precedes, goal_st, goal_st), max_size=3))
    caps = draw(st.lists(names, max_size=4, unique=True))
    attr_names = draw(st.lists(names, max_size=4, unique=True))
    attributes = [Attribute(a, draw(st.sampled_from(["quality", "quantity", "unbounded"])),
                            draw(st.sampled_from(["higher", "lower"]))) for a in attr_names]
    chars = draw(st.lists(names, max_size=2, unique=True))
    tables = draw(st.lists(st.builds(Table, names, st.lists(st.tuples(
        st.one_of(texts, signed), st.one_of(texts, signed)), max_size=3).map(tuple)),
        max_size=2))
    pmfs = draw(st.lists(st.builds(Pmf, names, names, st.lists(names, max_size=2).map(tuple),
                                   exprs(6)), max_size=2))
    pairs = st.lists(st.tuples(names, signed), max_size=3).map(tuple)
    name_list = st.lists(names, max_size=3).map(tuple)
    roles = draw(st.lists(st.builds(
        Role, upper_names, st.lists(goal_st, max_size=2).map(tuple), name_list, name_list,
        name_list, pairs, st.none() | exprs(8),
        st.lists(st.builds(Gain, names, signed, st.none() | exprs(4)), max_size=2).map(tuple),
        meta=metas), max_size=3))
    types = draw(st.lists(st.builds(AgentType, upper_names, pairs, pairs), max_size=2))
    agents = draw(st.lists(st.builds(Agent, names, st.none() | upper_names, pairs, pairs),
                           max_size=3))
    props = draw(st.lists(st.one_of(
        st.builds(Property, upper_names, st.sampled_from(["always", "never", "possible"]),
                  exprs(6), meta=metas),
        st.builds(Property, upper_names, st.just("robust"),
                  lose_agents=st.integers(0, 60)),
        st.builds(Property, upper_names, st.just("robust"), lose_capability=names)),
        max_size=3))
    return Model(
        properties=tuple(props),
        name=draw(names), title=draw(st.none() | texts), goals=tuple(goals),
        triggers=tuple(triggers), precedes=tuple(precedes),
        capabilities=tuple(Named(c, meta=draw(metas)) for c in caps),
        attributes=tuple(attributes), meta=draw(metas),
        characteristics=tuple(Named(c) for c in chars), tables=tuple(tables),
        pmfs=tuple(pmfs), roles=tuple(roles), agent_types=tuple(types), agents=tuple(agents))
