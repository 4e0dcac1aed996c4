"""What the runtime derives once from the specification model."""

from __future__ import annotations

from dataclasses import field, replace
from functools import cached_property

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model, Trigger
from gmodsctl.semantics.readings import Semantics

_SHARED: dict[int, tuple[Model, SpecFacts]] = {}
_READ: dict[int, tuple[Model, Model]] = {}


def read_model(model: Model, sem: Semantics) -> Model:
    """The model as the reading's parser reads it. Only D10 changes anything: the GMoDS
    2.1.02 runtime reads a negative trigger whose event and source also have a positive
    trigger as a positive one (a duplicate of an existing trigger is dropped). The
    interpreter and the verifier both start from this model, so they agree on it."""
    if not sem.negative_as_positive:
        return model
    got = _READ.get(id(model))
    if got is not None and got[0] is model:
        return got[1]
    positive = {(t.event, t.source) for t in model.triggers if t.positive}
    if not any(not t.positive and (t.event, t.source) in positive for t in model.triggers):
        out = model
    else:
        triggers: list[Trigger] = []
        seen: set[tuple[str, str, str, tuple[str, ...]]] = set()
        for t in model.triggers:
            if not t.positive and (t.event, t.source) in positive:
                t = replace(t, positive=True)
            ident = (t.event, t.source, t.target, t.keys) if t.positive else None
            if ident is not None:
                if ident in seen:
                    continue
                seen.add(ident)
            triggers.append(t)
        out = replace(model, triggers=tuple(triggers))
    if len(_READ) >= 8:
        _READ.pop(next(iter(_READ)))
    _READ[id(model)] = (model, out)
    _READ[id(out)] = (out, out)
    return out


def facts_of(model: Model) -> SpecFacts:
    """One SpecFacts per model object (engines of one model share what it derives: a
    verifier makes thousands of engines of a 10k-goal model). Keyed by identity; the
    entry holds the model, so an id is never reused while it is cached; at most a few
    models are kept."""
    got = _SHARED.get(id(model))
    if got is not None and got[0] is model:
        return got[1]
    if len(_SHARED) >= 8:
        _SHARED.pop(next(iter(_SHARED)))
    facts = SpecFacts(model)
    _SHARED[id(model)] = (model, facts)
    return facts


@dataclass
class SpecFacts:
    """What the specification model says once for every run (computed lazily, kept)."""

    model: Model
    _producers: dict[str, frozenset[str]] = field(default_factory=dict)

    def producers(self, spec: str) -> frozenset[str]:
        """Spec goals whose live instances could (transitively) cause a new ``spec``
        instance: sources of its positive triggers and their producers; for an
        untriggered goal, the producers of its parent."""
        if spec in self._producers:
            return self._producers[spec]
        out: set[str] = set()
        todo = [spec]
        seen = set()
        while todo:
            g = todo.pop()
            if g in seen or g not in self.model.goal_index:
                continue
            seen.add(g)
            if self.model.is_triggered(g):
                for t in self.model.triggers_to[g]:
                    out.add(t.source)
                    todo.append(t.source)
            else:
                parent = self.model.parent(g)
                if parent is not None:
                    todo.append(parent)
        self._producers[spec] = frozenset(out)
        return self._producers[spec]

    @cached_property
    def blockers(self) -> dict[str, list[tuple[str, str, frozenset[str]]]]:
        """For each spec B: (A, cca(A, B), {A} ∪ producers(A)) for every A precedes B."""
        out: dict[str, list[tuple[str, str, frozenset[str]]]] = {}
        goals = self.model.goal_index
        for p in self.model.precedes:
            if p.before not in goals or p.after not in goals:
                continue
            cca = self.model.common_ancestor(p.before, p.after)
            if cca is None:
                continue
            out.setdefault(p.after, []).append(
                (p.before, cca, frozenset({p.before}) | self.producers(p.before)))
        return out

    @cached_property
    def counted_specs(self) -> frozenset[str]:
        """Specs whose live instances `precedes` needs counted per ancestor."""
        return frozenset(s for lst in self.blockers.values() for _, _, ss in lst for s in ss)

    @cached_property
    def untriggered_children(self) -> dict[str, tuple[str, ...]]:
        m = self.model
        return {g.name: tuple(c for c in g.children if not m.is_triggered(c)) for g in m.goals}

    def triggers_for(self, event: str, source: str) -> list[Trigger]:
        return [t for t in self.model.triggers_from.get(source, ()) if t.event == event]
