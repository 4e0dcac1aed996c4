"""Readings of the semantics (``--semantics``) and the seeded bugs of the verifier's tests.

Each is a :class:`Semantics`: a handful of switches the shared rules consult. The
interpreter and the verifier take the same object, so a counterexample found under a
reading replays under that reading.
"""

from __future__ import annotations

from typing import Literal

from gmodsctl._dataclass import dataclass

Propagation = Literal["recursive", "none", "children", "flat"]


@dataclass(frozen=True)
class Semantics:
    """One reading of the modify and trigger rules where the thesis and GMoDS differ
    (docs/semantics.md)."""

    name: str
    description: str
    propagation: Propagation = "recursive"
    value_from: Literal["parent", "modified-parent"] = "parent"
    respect_trigger_keys: bool = True
    require_parent_key: bool = True
    record_mod: bool = True
    modify_adds_keys: bool = False
    fresh_on_create: bool = False
    init_follows_modify: bool = False
    mod_on_propagation: bool = False
    """Record a propagated value in the descendant's mod(g) too (the proof's recursive
    modify(g', p') read literally; docs/errata.md): C5.3-C5.5 then hold whatever arrives."""
    c51: Literal["formula", "prose"] = "formula"
    # ---- the GMoDS 2.1.02 runtime's observable behaviour (docs/compatibility.md) ----
    keep_subtree_live: bool = False
    """D1: achieving or failing a non-leaf leaves its live subtree live."""
    modify_final: bool = False
    """D2: a final instance can be modified."""
    whole_set_removal: bool = False
    """D3/D12: a negative trigger removes an instance only when the event's values equal
    the instance's whole parameter set."""
    partial_event_keys: bool = False
    """D11: an event may carry only some of its triggers' keys; the others are null."""
    null_missing: bool = False
    """D14: a key with no source is null (gmodsctl: a fresh value ``?freshN``)."""
    precedes_on_settle: bool = False
    """D4: waiting instances are re-evaluated only after an ``achieve`` or ``fail``."""
    preceded_start_triggered: bool = False
    """D5: an instance of a spec some ``precedes`` holds back starts triggered, even when
    nothing it waits for is live (released at the next re-evaluation, D4)."""
    and_waits_all: bool = False
    """D6: an AND goal is achieved only when no instance of its child specs is live
    anywhere (other instances' subtrees included)."""
    global_removal: bool = False
    """D7: a negative trigger removes matching instances anywhere, not only in the
    source's scope."""
    descendant_raises: bool = False
    """D8: a descendant of a trigger's source may raise its event (as the nearest
    ancestor that is a source of it)."""
    crash_notes: bool = False
    """D9: say where the runtime would throw instead of answering (an event raised by
    the root); gmodsctl still runs the step."""
    negative_as_positive: bool = False
    """D10: a negative trigger whose event and source also have a positive trigger is
    read as a positive one (the runtime's parser)."""
    visible: bool = True
    """False for a bug that Constraints 5.2-5.5 cannot see (documented, not caught)."""

    @property
    def standard_states(self) -> bool:
        """The goal-state rules are the corrected reading's (the window relations of
        verifier/window.py and the liveness ranking argument are written for these)."""
        return not (self.keep_subtree_live or self.whole_set_removal or
                    self.precedes_on_settle or self.preceded_start_triggered or
                    self.and_waits_all or self.global_removal or self.descendant_raises or
                    self.negative_as_positive)


CORRECTED = Semantics(
    "corrected",
    "Eq. 5.7 with the typo fixed and applied recursively: a descendant takes its parent's "
    "new value for a key it inherits (present in it and its parent, not supplied by its "
    "creating trigger); C5.1 is the formula.")
LITERAL = Semantics(
    "literal",
    "The formulas as printed: Eq. 5.7 gives every descendant with an inherited key shape "
    "value(params(parent(g1)), k), and C5.1 is read from the prose of Fig. 5.21 (a key may "
    "come from any trigger).",
    propagation="flat", value_from="modified-parent", c51="prose")
FLAT = Semantics(
    "flat",
    "Eq. 5.7 with the typo fixed but read as one step over all descendants: every "
    "descendant with the key shape gets the modification's value, even below a goal whose "
    "trigger supplied the key.",
    propagation="flat")

GMODS_2_1_02 = Semantics(
    "gmods-2.1.02",
    "The GMoDS 2.1.02 Java runtime's observable behaviour where it differs from the "
    "corrected reading (docs/compatibility.md D1-D14): a non-leaf achieved or failed keeps "
    "its live subtree (D1), a final goal can be modified (D2), a negative trigger matches "
    "an instance's whole parameter set (D3/D12), `precedes` is re-evaluated only after an "
    "achieve or fail (D4) and a preceded goal starts triggered (D5), an AND goal waits for "
    "every instance of its child specs (D6), a negative trigger removes anywhere (D7), a "
    "descendant of a trigger's source may raise its event (D8), an event from the root is "
    "noted as a runtime crash (D9), a negative trigger sharing a positive one's event and "
    "source is positive (D10), an event may carry only some keys, the rest null (D11), and "
    "a key with no source is null (D14). Values and modifications follow the corrected "
    "Eq. 5.7.",
    keep_subtree_live=True, modify_final=True, whole_set_removal=True,
    partial_event_keys=True, null_missing=True, precedes_on_settle=True,
    preceded_start_triggered=True, and_waits_all=True, global_removal=True,
    descendant_raises=True, crash_notes=True, negative_as_positive=True)

READINGS: dict[str, Semantics] = {s.name: s for s in (CORRECTED, LITERAL, FLAT,
                                                       GMODS_2_1_02)}

MUTANTS: dict[str, Semantics] = {s.name: s for s in (
    Semantics("no-propagation", "modify changes only the addressed goal (no Eq. 5.7)",
              propagation="none"),
    Semantics("children-only", "Eq. 5.7 applied to children only, not recursively",
              propagation="children"),
    Semantics("overwrite-trigger-keys", "propagation overwrites keys the child's trigger "
              "supplied", respect_trigger_keys=False),
    Semantics("propagate-without-parent-key", "the modification's value reaches a "
              "descendant whose parent lacks the key; invisible under C5.1: such a "
              "descendant got the key from its creating trigger, which propagation still "
              "respects", require_parent_key=False, visible=False),
    Semantics("no-mod-record", "modify does not record mod(g) (Function 5.10)",
              record_mod=False),
    Semantics("modify-adds-keys", "modify adds keys the goal does not have",
              modify_adds_keys=True),
    Semantics("fresh-on-create", "a new instance takes fresh values instead of its "
              "trigger's and parent's", fresh_on_create=True),
    Semantics("init-overwritten", "modify overwrites init(g) (Function 5.11); invisible "
              "to C5.2-5.5: C5.5 becomes vacuous", init_follows_modify=True, visible=False),
    Semantics("propagation-as-mod", "a propagated value is recorded as a modification of "
              "each descendant (mod(g), Function 5.10): C5.3-C5.5's mod disjunct then holds "
              "for every descendant, so the constraints no longer constrain propagation "
              "(docs/errata.md); a reading, not a bug, with correct propagation",
              mod_on_propagation=True, visible=False),
    LITERAL,
    FLAT,
)}

ALL: dict[str, Semantics] = {**READINGS, **MUTANTS}


def semantics(name: str) -> Semantics:
    try:
        return ALL[name]
    except KeyError:
        raise ValueError(f"unknown semantics '{name}' (choose from "
                         f"{', '.join(ALL)})") from None
