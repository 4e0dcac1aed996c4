"""Moving what a piece was read into to other lines: a piece lark reads at a read line
(gmodsctl/model/lines.py, billions) is read at line 1 and moved there, instead of being
padded with that many newlines; and read lines are made text lines again (:func:`real`).

Reading a piece of text at line ``L + d`` gives what reading it at ``L`` gave with every
span ``d`` lines further down (the readers take the first line as a parameter and count
from it; tested). So a piece is copied with its spans moved (:class:`Shift`), which
costs a fraction of a read. The copies are new objects (the model stays immutable);
``Shift.moved`` maps each old object's id to its copy, so that shared sub-objects stay
shared.
"""

from __future__ import annotations

import re
from dataclasses import fields, is_dataclass
from typing import Any

from gmodsctl import _regex
from gmodsctl.model.lines import LineMap
from gmodsctl.model.span import Span
from gmodsctl.model.spec import Param, SpecGoal, Trigger
from gmodsctl.parse.nodes import GoalNode

_ATOMS = frozenset((str, int, float, bool, type(None), bytes))
_new_tuple = tuple.__new__

_PLANS: dict[type, tuple[tuple[str, ...], tuple[str, ...], bool]] = {}


_KEEP_WORDS = frozenset(("str", "int", "float", "bool", "None", "bytes", "tuple", "list",
                         "dict", "frozenset", "set", "Literal", "Meta", "Decomposition",
                         "ParamType", "Severity"))
"""Annotation words of fields that hold no span (names, numbers, annotations)."""

_WORD = _regex.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _plan(t: type) -> tuple[tuple[str, ...], tuple[str, ...], bool]:
    """The fields that may hold a span (copied through the shift), the ones that cannot
    (by their annotations: kept as they are), and whether the class has slots."""
    got = _PLANS.get(t)
    if got is None:
        deep: list[str] = []
        keep: list[str] = []
        if is_dataclass(t):
            for f in fields(t):
                words = set(_WORD.findall(re.sub(r"\"[^\"]*\"|'[^']*'", "", str(f.type))))
                (keep if words and words <= _KEEP_WORDS else deep).append(f.name)
        else:
            deep = list(getattr(t, "__slots__", ()))
        got = _PLANS[t] = (tuple(deep), tuple(keep),
                           not hasattr(t, "__dict__") or "__slots__" in t.__dict__)
    return got


_set = object.__setattr__
_make = object.__new__


class Shift:
    """Copies of objects with every span ``lines`` lines further (a span at line 0, no
    place, stays). Shared sub-objects stay shared (``moved``, by the old object's id: the
    old objects must stay alive while it is used)."""

    __slots__ = ("lines", "moved")

    def __init__(self, lines: int) -> None:
        self.lines = lines
        self.moved: dict[int, Any] = {}

    def span(self, s: Span) -> Span:
        if not s[0]:
            return s
        d = self.lines
        return _new_tuple(Span, (s[0] + d, s[1], s[2] + d, s[3]))

    def __call__(self, v: Any) -> Any:
        t = type(v)
        if t in _ATOMS:
            return v
        if t is Span:
            if not v[0]:
                return v
            d = self.lines
            return _new_tuple(Span, (v[0] + d, v[1], v[2] + d, v[3]))
        moved = self.moved
        got = moved.get(id(v))
        if got is not None:
            return got
        new: Any
        fast = _FAST.get(t)
        if fast is not None:
            new = fast(self, v)
        elif t is tuple:
            n = len(v)
            if n and type(v[-1]) is Span and (n == 2 and type(v[0]) is str or n == 3 and
                                             type(v[0]) is str and type(v[1]) is str):
                return (*v[:-1], self.span(v[-1]))   # a role's (clause, name, span)
            items = [self(x) for x in v]
            new = v if all(a is b for a, b in zip(items, v, strict=True)) else tuple(items)
        else:
            new = _copy(self, v, t)
        moved[id(v)] = new
        return new


def _copy(sh: Any, v: Any, t: type) -> Any:
    """A list, dict, tuple, NamedTuple or dataclass copied through ``sh`` (a Shift or a
    Relocate: each element, each field that may hold a span)."""
    if t is list:
        return [sh(x) for x in v]
    if t is dict:
        return {k: sh(x) for k, x in v.items()}
    if t is tuple:
        return tuple(sh(x) for x in v)
    if issubclass(t, tuple):                 # a NamedTuple
        return _new_tuple(t, tuple(sh(x) for x in v))
    deep, keep, slotted = _plan(t)
    new = _make(t)
    if slotted:
        for name in deep:
            _set(new, name, sh(getattr(v, name)))
        for name in keep:
            _set(new, name, getattr(v, name))
    else:
        d = v.__dict__
        new.__dict__.update((name, sh(d[name])) for name in deep if name in d)
        new.__dict__.update((name, d[name]) for name in keep if name in d)
    return new


# ---- the commonest objects of a large model, copied field by field ----------------
def _param(sh: Shift, p: Param) -> Param:
    new = _make(Param)
    _set(new, "name", p.name)
    _set(new, "domain", p.domain)
    s = p.span
    d = sh.lines
    _set(new, "span", _new_tuple(Span, (s[0] + d, s[1], s[2] + d, s[3])) if s[0] else s)
    _set(new, "meta", p.meta)
    _set(new, "type", p.type)
    _set(new, "range", p.range)
    return new


def _params(sh: Shift, ps: tuple[Param, ...]) -> tuple[Param, ...]:
    if not ps:
        return ps
    moved = sh.moved
    got = moved.get(id(ps))
    if got is None:
        got = moved[id(ps)] = tuple([_param(sh, p) for p in ps])
    return got


def _spec_goal(sh: Shift, g: SpecGoal) -> SpecGoal:
    new = _make(SpecGoal)
    _set(new, "name", g.name)
    _set(new, "params", _params(sh, g.params))
    _set(new, "decomposition", g.decomposition)
    _set(new, "parent", g.parent)
    _set(new, "children", g.children)
    s = g.span
    d = sh.lines
    _set(new, "span", _new_tuple(Span, (s[0] + d, s[1], s[2] + d, s[3])) if s[0] else s)
    _set(new, "meta", g.meta)
    _set(new, "keys", g.keys)
    return new


def _trigger(sh: Shift, t: Trigger) -> Trigger:
    new = _make(Trigger)
    d = sh.lines
    _set(new, "event", t.event)
    _set(new, "keys", t.keys)
    _set(new, "source", t.source)
    _set(new, "target", t.target)
    _set(new, "positive", t.positive)
    for name in ("span", "source_span", "target_span", "event_span"):
        s = getattr(t, name)
        _set(new, name, _new_tuple(Span, (s[0] + d, s[1], s[2] + d, s[3])) if s[0] else s)
    _set(new, "meta", t.meta)
    _set(new, "key_spans", tuple([_new_tuple(Span, (s[0] + d, s[1], s[2] + d, s[3]))
                                  if s[0] else s for s in t.key_spans]))
    return new


def _goal_node(sh: Shift, n: GoalNode) -> GoalNode:
    return GoalNode(n.name, _params(sh, n.params), n.decomposition, [sh(c) for c in n.body],
                    sh.span(n.span), sh.span(n.body_span), n.meta)


_FAST: dict[type, Any] = {Param: _param, SpecGoal: _spec_goal, Trigger: _trigger,
                          GoalNode: _goal_node}


class Relocate:
    """Copies with every read line a text line again (gmodsctl/model/lines.py): the
    generic walk of :class:`Shift`, each span through the version's LineMap. Not on any
    hot path: the tests compare the language server's models with ``parse_model``'s
    through it, spans included."""

    def __init__(self, lm: LineMap) -> None:
        self.map = lm
        self.moved: dict[int, Any] = {}

    def __call__(self, v: Any) -> Any:
        t = type(v)
        if t in _ATOMS:
            return v
        if t is Span:
            return self.map.span(v)
        got = self.moved.get(id(v))
        if got is not None:
            return got
        new = self.moved[id(v)] = _copy(self, v, t)
        return new


def real(x: Any, lm: LineMap | None) -> Any:
    """``x`` (a model, a declaration, any value made of them) with every span a text
    span again: a copy (``x`` itself when ``lm`` is None: its spans are text spans)."""
    if lm is None:
        return x
    return Relocate(lm)(x)
