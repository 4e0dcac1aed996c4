"""Instantiation, modification (Eqs. 5.6, 5.7) and Constraints 5.2-5.5, written once over
an :class:`~gmodsctl.semantics.algebra.Algebra`.

Every rule is about one key ``k`` of one instance goal ``g``:

- ``has`` - k in keys(params(g)); ``value`` - value(params(g), k);
- ``init`` - value(init(g), k) (Function 5.11);
- ``trig_has``/``trig`` - k in the parameter group of the trigger that created g, and its
  value (Function 5.8; the ``start`` values of the root and the explicit values of a
  supervisor ``create`` play the creating trigger's part);
- ``mod_has``/``mod`` - k in mod(g), the latest modification addressed to g itself
  (Function 5.10), and its value;
- ``parent_has``/``parent`` - the same key of parent(g).
"""

from __future__ import annotations

from typing import Generic

from gmodsctl._dataclass import dataclass
from gmodsctl.semantics.algebra import Algebra, B, V
from gmodsctl.semantics.readings import Semantics


# ---- instantiation (Constraints 5.1, 5.4) ---------------------------------------------
def created_value(alg: Algebra[V, B], sem: Semantics, *, trig_has: B, trig: V, parent_has: B,
                  parent: V, fresh: V) -> V:
    """A new instance's value for one of its keys: the creating trigger's value when the
    trigger carries the key (C5.4), else the parent's (inheritance, C5.1); ``fresh`` (a
    value with no source) when neither has it - which only a model violating C5.1 allows."""
    if sem.fresh_on_create:
        return fresh
    return alg.ite(trig_has, trig, alg.ite(parent_has, parent, fresh))


# ---- Eq. 5.6: the modified goal itself ----------------------------------------------
def modify_applies(alg: Algebra[V, B], sem: Semantics, *, has: B, in_p: B) -> B:
    """k in keys(p) ∩ keys(params(g)) (Def. 5.8: modifications do not add keys)."""
    return in_p if sem.modify_adds_keys else alg.and_(in_p, has)


@dataclass(frozen=True)
class Modified(Generic[V, B]):
    """A parameter's value after a modification: Eq. 5.6-5.7's terms, over the value algebra."""

    has: B
    value: V
    mod_has: B
    mod: V
    init: V


def modify_self(alg: Algebra[V, B], sem: Semantics, *, applies: B, new: V, has: B, value: V,
                mod_has: B, mod: V, init: V) -> Modified[V, B]:
    """Eq. 5.6, and mod(g) updated to the latest modification (Function 5.10)."""
    record = alg.and_(applies, alg.lit(sem.record_mod))
    new_value = alg.ite(applies, new, value)
    return Modified(
        has=alg.or_(has, applies) if sem.modify_adds_keys else has,
        value=new_value,
        mod_has=alg.or_(mod_has, record),
        mod=alg.ite(record, new, mod),
        init=new_value if sem.init_follows_modify else init,
    )


# ---- Eq. 5.7: propagation to descendants --------------------------------------------
@dataclass(frozen=True)
class Wave(Generic[V, B]):
    """What a modification carries down one parent -> child edge for one key."""

    changed: B          # the parent's value of k changed in this modification
    value: V            # the parent's value of k (after the change)
    has: B              # the parent has k
    carry: B            # a change to k is passing goals that lack k (one seeded bug)
    origin_changed: B   # the modified goal g1 changed k: k in keys(p) ∩ keys(g1)
    origin_value: V     # value(p, k)
    grand_has: B        # parent(g1) has k (Eq. 5.7 as printed reads its value)
    grand_value: V
    first: B            # this edge leaves g1 itself; deeper edges all look alike: no rule
    #                     can depend on how deep below g1 it is (docs/verifier.md)


def origin_wave(alg: Algebra[V, B], *, applies: B, new: V, has: B, value: V, grand_has: B,
                grand_value: V) -> Wave[V, B]:
    """The wave leaving the modified goal g1 for its children."""
    return Wave(changed=applies, value=value, has=has, carry=alg.lit(False),
                origin_changed=applies, origin_value=new, grand_has=grand_has,
                grand_value=grand_value, first=alg.lit(True))


def propagate(alg: Algebra[V, B], sem: Semantics, wave: Wave[V, B], *, has: B, trig_has: B,
              value: V) -> tuple[B, V, Wave[V, B]]:
    """One edge of Eq. 5.7: (changed, new value, wave for the child's children).

    Corrected reading: the child takes its parent's *new* value for a key it inherits -
    present in it and in its parent and not supplied by its creating trigger - and the
    recursion continues from the child (the §5.3.2.2 proof's ``modify(g', p')``)."""
    not_trig = alg.not_(trig_has) if sem.respect_trigger_keys else alg.lit(True)
    if sem.propagation == "none":
        changed = alg.lit(False)
        new_value = value
    elif sem.propagation == "flat":
        # Eq. 5.7 as one step over descendant(g1): no recursion through intermediates.
        changed = alg.and_(wave.origin_changed, has, wave.has, not_trig)
        source = wave.origin_value
        if sem.value_from == "modified-parent":
            changed = alg.and_(changed, wave.grand_has)
            source = wave.grand_value
        new_value = alg.ite(changed, source, value)
    elif not sem.require_parent_key:
        arrived = alg.ite_b(wave.has, wave.changed, wave.carry)
        changed = alg.and_(has, not_trig, arrived)
        new_value = alg.ite(changed, alg.ite(wave.has, wave.value, wave.origin_value), value)
    else:
        changed = alg.and_(wave.changed, has, wave.has, not_trig)
        if sem.propagation == "children":
            changed = alg.and_(changed, wave.first)
        new_value = alg.ite(changed, wave.value, value)
    carry = alg.ite_b(has, changed, alg.ite_b(wave.has, wave.changed, wave.carry))
    nxt = Wave(changed=changed, value=new_value, has=has, carry=carry,
               origin_changed=wave.origin_changed, origin_value=wave.origin_value,
               grand_has=wave.grand_has, grand_value=wave.grand_value, first=alg.lit(False))
    return changed, new_value, nxt


def propagated_mod(alg: Algebra[V, B], sem: Semantics, *, changed: B, value: V, mod_has: B,
                   mod: V) -> tuple[B, V]:
    """mod(g) of a descendant after an edge of Eq. 5.7: unchanged (a propagated value is
    justified by the parent, C5.3's first disjunct), or - under ``propagation-as-mod`` -
    the propagated value recorded as if addressed to g."""
    if not sem.mod_on_propagation:
        return mod_has, mod
    return alg.or_(mod_has, changed), alg.ite(changed, value, mod)


# ---- Constraints 5.2-5.5 ------------------------------------------------------------
def c52(alg: Algebra[V, B], *, has: B, in_spec: B) -> B:
    """Constraint 5.2: g has key k iff spec(g) declares k."""
    return alg.iff(has, in_spec)


def c53(alg: Algebra[V, B], *, has: B, value: V, parent_has: B, parent: V, trig_has: B, trig: V,
        mod_has: B, mod: V) -> B:
    """Constraint 5.3: a value comes from the parent, the creating trigger or mod(g)."""
    return alg.implies(has, alg.or_(alg.and_(parent_has, alg.eq(value, parent)),
                                    alg.and_(trig_has, alg.eq(value, trig)),
                                    alg.and_(mod_has, alg.eq(value, mod))))


def c54(alg: Algebra[V, B], *, has: B, value: V, trig_has: B, trig: V, mod_has: B) -> B:
    """Constraint 5.4: a key the creating trigger carries, and no modification of g has
    set, holds the trigger's value (a key g lacks cannot)."""
    return alg.implies(alg.and_(trig_has, alg.not_(mod_has)),
                       alg.and_(has, alg.eq(value, trig)))


def c55(alg: Algebra[V, B], *, has: B, value: V, init: V, parent_has: B, parent: V, trig_has: B,
        mod_has: B, mod: V) -> B:
    """Constraint 5.5: a value that has changed since init(g) comes from mod(g) or, for a
    key the trigger did not carry, from the parent."""
    from_mod = alg.and_(mod_has, alg.eq(value, mod))
    return alg.implies(
        alg.and_(has, alg.not_(alg.eq(value, init))),
        alg.and_(alg.implies(alg.not_(trig_has),
                             alg.or_(from_mod, alg.and_(parent_has, alg.eq(value, parent)))),
                 alg.implies(trig_has, from_mod)))


CONSTRAINTS = ("C5.2", "C5.3", "C5.4", "C5.5")
