"""Retrieval problems for the allocation benchmarks: the shipped model (its distances are
typed numbers in [0, 100], issue 26) with another team and real-valued distances, built
through the engine."""

from __future__ import annotations

import random
from pathlib import Path

from gmodsctl.allocate.base import Problem
from gmodsctl.model import Model
from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine

SPEC = Path(__file__).resolve().parent.parent / "specs/retrieval.gmods"
TYPED = "distance : number in [0, 100]"


def team(capable: int = 2, average: int = 2, robots: int = 2) -> Model:
    text = SPEC.read_text()
    assert TYPED in text, "the retrieval spec's distance declaration changed"
    for kind, n in (("capable", capable), ("average", average), ("robot", robots)):
        text = text.replace(f"agents {kind}[1..2]", f"agents {kind}[1..{n}]")
    return parse_model(text)


def problem(m: Model, retrievals: int, relays: int, seed: int, real: bool = True) -> Problem:
    """``retrievals`` at distances uniform in [1, 10] (3 decimals) or integer 1..10."""
    e = Engine(m, reorganize=None)
    e.start({})
    rng = random.Random(seed)
    for i in range(retrievals):
        d = f"{rng.uniform(1, 10):.3f}" if real else str(rng.randint(1, 10))
        e.event("retrieve", {"task": f"r{i}", "distance": d}, "Initialize[1]")
    for i in range(relays):
        e.event("relay", {"task": f"l{i}"}, "Initialize[1]")
    return e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
