"""The twin-leaf reduction is sound: every pair of steps it merges leads to isomorphic
states, checked against a brute-force isomorphism (every order of every instance's
children, values renamed in visiting order), not against the search's own signature.
The seeded version (the parent left out of the twin key) must fail it (issue 28)."""

from __future__ import annotations

from itertools import permutations, product
from typing import Any

import pytest

from gmodsctl.model.spec import Model
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import CORRECTED
from tests.conftest import ROOT
from verifier import bmc as B
from verifier.bmc import Bmc, State
from verifier.z3api import Prover

# Two P instances (one per `spawn`) each hold an L with the same value term for `a`;
# achieving one P's M makes the two Ps differ, so the two Ls are not twins.
UNDER_TWO_PARENTS = parse_model("""model twins
goal R(a) and {
    goal S(a)
    goal P(a, b) and {
        goal L(a)
        goal M(a)
    }
}
trigger spawn(b) : S -> P
""")


def _text(v: Any) -> list[str]:
    t = v if isinstance(v, str) else v.sexpr()
    return B._NAME_SPLIT.split(t)


def canonical(e: Any, label: dict[str, str]) -> str:
    """The least text of the state over every order of every instance's children, the
    symbolic inputs named in visiting order: equal for isomorphic states, by brute force."""
    inner = [i for i in e.instances.values() if len(i.children) > 1]
    best: str | None = None
    for orders in product(*[list(permutations(i.children)) for i in inner]):
        order = {id(i): o for i, o in zip(inner, orders, strict=True)}
        names: dict[str, str] = {}
        parts: list[str] = []

        def value(v: Any, names: dict[str, str] = names) -> str:
            sp = _text(v)
            return "".join(x if j % 2 == 0 else names.setdefault(x, f"x{len(names)}")
                           for j, x in enumerate(sp))

        def emit(i: Any, depth: int, parts: list[str] = parts,
                 order: dict[int, Any] = order, value: Any = value) -> None:
            fields = "|".join(";".join(f"{k}={value(v)}" for k, v in sorted(d.items()))
                              for d in (i.values, i.trig, i.mod, i.init))
            parts.append(f"{depth}:{label.get(i.spec, i.spec)}|{i.state.value}|{fields}")
            for c in order.get(id(i), i.children):
                emit(c, depth + 1)

        if e.root is not None:
            emit(e.root, 0)
        text = "\n".join(parts)
        best = text if best is None or text < best else best
    return best or ""


def merged_pairs_are_isomorphic(model: Model, depth: int) -> int:
    """Every state to ``depth`` steps: for each group of steps with one twin key, the
    states they lead to are isomorphic. Returns how many merges were checked."""
    bmc = Bmc(model, CORRECTED, Prover(), depth=depth, instances=2)
    label = bmc.label or {}
    frontier: list[State] = [bmc.initial()]
    checked = 0
    for d in range(depth):
        nxt: dict[str, State] = {}
        for st in frontier:
            groups: dict[tuple[object, ...], list[State]] = {}
            for step in bmc.menu(st.engine):
                after = bmc.extend(st, step, d)
                if after is None:
                    continue
                nxt.setdefault(B.signature(after.engine), after)
                key = bmc._twin_key(st.engine, step)
                if key is not None:
                    groups.setdefault(key, []).append(after)
            for states in groups.values():
                if len(states) < 2:
                    continue
                forms = {canonical(s.engine, label) for s in states}
                assert len(forms) == 1, "merged steps lead to different states:\n" + \
                    "\n---\n".join(sorted(forms))
                checked += len(states) - 1
        frontier = list(nxt.values())
    return checked


@pytest.mark.parametrize("model,depth", [
    (UNDER_TWO_PARENTS, 5),
    (parse_model_file(ROOT / "specs/recon.gmods"), 2),
    (parse_model_file(ROOT / "examples/errata/fig525.gmods"), 4),
], ids=["two-parents", "recon", "fig525"])
def test_every_merge_of_twin_leaves_is_an_isomorphism(model: Model, depth: int) -> None:
    assert merged_pairs_are_isomorphic(model, depth) > 0


def test_seeded_twins_under_different_parents_are_caught(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The seeded bug: the parent left out of the twin key merges leaves under
    non-isomorphic parents; the brute-force check above must see it."""
    real = Bmc._twin_key

    def no_parent(self: Bmc, e: Any, step: Any) -> tuple[object, ...] | None:
        key = real(self, e, step)
        return None if key is None else key[:3] + key[4:]

    monkeypatch.setattr(Bmc, "_twin_key", no_parent)
    with pytest.raises(AssertionError, match="different states"):
        merged_pairs_are_isomorphic(UNDER_TWO_PARENTS, 5)
