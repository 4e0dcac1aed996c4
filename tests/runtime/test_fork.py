"""`GoalEngine.fork` (the bounded model checker extends prefixes with it): a fork and a
replay from scratch reach the same goal state, and working on the fork leaves the original
as it was."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from gmodsctl.runtime import Engine, Refused
from tests.runtime.test_properties import IED, KEYS, MODEL, VALUES, apply_random, start

GOAL_OPS = st.lists(st.tuples(st.sampled_from(["event", "modify", "create", "remove",
                                                "achieve", "fail"]),
                              st.integers(0, 50), st.integers(0, 50),
                              st.dictionaries(KEYS, VALUES, max_size=3)), max_size=25)


def goal_state(e: Engine) -> tuple[object, ...]:
    snap = e.snapshot()
    return (snap[0], snap[1], snap[4], snap[5], snap[7])


def run(e: Engine, ops: list[tuple[str, int, int, dict[str, str]]]) -> None:
    for op in ops:
        try:
            apply_random(e, op)
        except Refused:
            pass


@given(st.sampled_from([MODEL, IED]), GOAL_OPS, st.integers(0, 25))
def test_fork_then_continue_equals_replay(model: object,
                                          ops: list[tuple[str, int, int, dict[str, str]]],
                                          cut: int) -> None:
    original = Engine(model, agents=False)  # type: ignore[arg-type]
    start(original)
    run(original, ops[:cut])
    before = goal_state(original)
    forked = original.fork()
    run(forked, ops[cut:])
    replay = Engine(model, agents=False)  # type: ignore[arg-type]
    start(replay)
    run(replay, ops)
    assert goal_state(forked) == goal_state(replay)
    assert goal_state(original) == before


def test_a_modification_of_the_fork_stays_in_the_fork() -> None:
    """Eq. 5.7 propagation writes values in place: the fork must own its dicts."""
    original = Engine(MODEL, agents=False)
    start(original)
    original.event("team", {"k2": "b"}, "Control[1]")
    before = goal_state(original)
    forked = original.fork()
    forked.modify("Root[1]", {"k1": "z"})
    forked.create("Job", {"k3": "c"}, "Root[1]")
    forked.achieve("Control[1]")
    assert goal_state(original) == before
    assert forked.instances["Team[1]"].values["k1"] == "z"
    assert original.instances["Team[1]"].values["k1"] == "a"
