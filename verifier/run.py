"""One verification run over one model: C5.1 on the spec, the inductive proof of
C5.2-C5.5, bounded model checking for counterexamples, and the CzM checks."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from gmodsctl.model import Model
from gmodsctl.runtime.static import read_model
from gmodsctl.semantics.readings import Semantics
from verifier.bmc import Bmc, BmcReport
from verifier.czm import CzmChecker, CzmObligation
from verifier.ieee import IeeeChecker
from verifier.induction import CHECKS, Induction, InductionReport, Obligation
from verifier.props import PropResult, check_property, confirm
from verifier.spec import SpecObligation, c51_obligations
from verifier.z3api import Prover, Verdict

CONSTRAINTS = ("C5.1", "C5.2", "C5.3", "C5.4", "C5.5")
ENGINE_DEPTH = 3
ENGINE_CHECK_MAX_GOALS = 2_000
"""Above this many spec goals the engine check is skipped (and said so): a start alone
instantiates every untriggered goal, and each explored state holds a copy."""
"""Depth of the engine check: the bounded run that ``--bmc auto`` makes even when the
induction proves everything (docs/verifier.md, "What the proof covers")."""


@dataclass
class Options:
    depth: int = 6
    instances: int = 2
    timeout_s: float = 10.0
    bmc_budget_s: float = 60.0
    bmc: str = "auto"   # auto: only when the induction does not prove everything
    czm: bool = True
    properties: tuple[str, ...] | None = None
    """None: the constraints and every property; a tuple: only these properties."""
    max_states: int = 200_000
    bmc_traces: int = 400_000
    workers: int = 2
    """Processes for the bounded search's passes (results do not depend on it)."""
    templates: bool = True
    """Window proofs may search template lemmas (False: the model's own lemmas only)."""
    explorer: Any = None
    """The property searches' exploration (verifier/distributed.py's ClusterExplorer for
    ``--scheduler``); None: in this process."""


@dataclass
class Summary:
    constraint: str
    verdict: Verdict
    obligations: int
    detail: str = ""


@dataclass
class FileReport:
    path: str
    semantics: Semantics
    c51: list[SpecObligation]
    induction: InductionReport
    bmc: BmcReport | None
    czm: list[CzmObligation]
    seconds: float
    summaries: list[Summary] = field(default_factory=list)
    props: list[PropResult] = field(default_factory=list)
    constraints: bool = True
    """False when only properties were checked (``--property``)."""
    notes: list[str] = field(default_factory=list)

    @property
    def violated(self) -> bool:
        return any(s.verdict is Verdict.VIOLATED for s in self.summaries) or \
            any(o.verdict is Verdict.VIOLATED for o in self.czm) or \
            any(p.exit_code == 1 for p in self.props)

    @property
    def unknown(self) -> bool:
        return any(s.verdict in (Verdict.UNKNOWN, Verdict.VACUOUS) for s in self.summaries) or \
            any(o.verdict in (Verdict.UNKNOWN, Verdict.VACUOUS) for o in self.czm) or \
            any(p.exit_code == 3 for p in self.props)

    @property
    def obligation_count(self) -> int:
        return len(self.c51) + self.induction.count + len(self.czm)


def verify_model(m: Model, path: str, sem: Semantics, opts: Options) -> FileReport:
    """C5.1-C5.5 and the model's properties, on the model as the reading reads it
    (read_model: D10 under gmods-2.1.02), so that the proofs and the engine agree."""
    t0 = time.perf_counter()
    m = read_model(m, sem)
    if opts.properties is not None:
        rep = FileReport(path, sem, [], InductionReport([], 0, 0.0, 0), None, [], 0.0,
                         constraints=False)
        rep.props = check_properties(m, sem, opts, opts.properties)
        rep.seconds = time.perf_counter() - t0
        return rep
    prover = Prover(int(opts.timeout_s * 1000))
    c51 = c51_obligations(m, sem.c51)
    ind = Induction(m, sem, prover).run()
    inductive = not ind.coverage and \
        all(row[2] is Verdict.PROVED for _, _, rows in ind.edges for row in rows)
    bmc = None
    notes: list[str] = [ind.coverage] if ind.coverage else []
    if opts.bmc == "always" or (opts.bmc == "auto" and not inductive):
        bmc = Bmc(m, sem, prover, opts.depth, opts.instances, opts.bmc_budget_s,
                  opts.bmc_traces, workers=opts.workers).run()
    elif opts.bmc == "auto" and len(m.goals) > ENGINE_CHECK_MAX_GOALS:
        notes.append(f"engine check skipped: the model has {len(m.goals):,} spec goals "
                     f"(limit {ENGINE_CHECK_MAX_GOALS:,}; the engine's code is the same for "
                     "every model, and is checked on smaller ones); --bmc always runs it")
    elif opts.bmc == "auto":
        # the induction proves the shared rules; this checks how the engine calls them
        # (instantiation, trigger application, the fast propagation path) on the model
        bmc = Bmc(m, sem, prover, min(opts.depth, ENGINE_DEPTH), opts.instances,
                  min(opts.bmc_budget_s, 10.0), min(opts.bmc_traces, 20_000),
                  whole_modifies=True).run()
        bmc.engine_check = True
    czm = CzmChecker(m, prover).run() + IeeeChecker(m, prover).run() if opts.czm else []
    rep = FileReport(path, sem, c51, ind, bmc, czm, time.perf_counter() - t0, notes=notes)
    rep.summaries = summarise(rep, inductive)
    rep.props = check_properties(m, sem, opts, tuple(p.name for p in m.properties))
    rep.seconds = time.perf_counter() - t0
    return rep


def check_properties(m: Model, sem: Semantics, opts: Options, names: tuple[str, ...]
                     ) -> list[PropResult]:
    """The selected properties, in declaration order; each replayed on the interpreter
    (:func:`verifier.props.confirm`)."""
    out = []
    explorer = opts.explorer
    for p in m.properties:
        if p.name in names:
            r = check_property(m, sem, p, opts.depth, opts.max_states, opts.bmc_budget_s,
                               templates=opts.templates, explorer=explorer)
            confirm(m, sem, r)
            out.append(r)
    return out


def summarise(rep: FileReport, inductive: bool) -> list[Summary]:
    """Per constraint: proved only when the whole invariant (C5.2-C5.5 and the lemmas) is
    inductive; violated when bounded model checking found a replayable counterexample;
    otherwise unknown - never proved."""
    out: list[Summary] = []

    def tally(checks: tuple[str, ...]) -> tuple[int, Obligation | None]:
        """How many obligations check these, and the first that is not proved - read from
        the rows (a large model has millions of obligations: none is built here)."""
        n, first = 0, None
        for parent, spec, rows in rep.induction.edges:
            for op, check, verdict, key, detail, assumed in rows:
                if check in checks:
                    n += 1
                    if first is None and verdict is not Verdict.PROVED:
                        first = Obligation(parent, spec, op, check, verdict, key, detail,
                                           assumed)
        return n, first
    bad = [o for o in rep.c51 if o.verdict is not Verdict.PROVED]
    out.append(Summary("C5.1", Verdict.VIOLATED if bad else Verdict.PROVED, len(rep.c51),
                       f"{bad[0].subject}: {bad[0].detail}" if bad else ""))
    cx = rep.bmc.counterexample if rep.bmc else None
    if cx is not None and inductive:
        # the induction proved the rules, the engine (the code that runs) breaks them:
        # a gmodsctl bug. Nothing is reported proved.
        for c in CONSTRAINTS[1:] + ("lemmas",):
            n, _ = tally(("init", "source") if c == "lemmas" else (c,))
            if c == cx.constraint:
                out.append(Summary(c, Verdict.VIOLATED, n,
                                   f"counterexample: {cx.instance}.{cx.key} after "
                                   f"{len(cx.steps)} operations - the induction proved the "
                                   "shared rules, but the engine that runs does not follow "
                                   "them: a bug in gmodsctl (please report it)"))
            else:
                out.append(Summary(c, Verdict.UNKNOWN, n,
                                   "the induction's proof does not cover the engine (see "
                                   "the counterexample)"))
        rep.induction.demoted = "proved of the rules; the engine disagrees (counterexample)"
        return out
    for c in CONSTRAINTS[1:] + ("lemmas",):
        checks = ("init", "source") if c == "lemmas" else (c,)
        n, f = tally(checks)
        if cx is not None and cx.constraint == c:
            out.append(Summary(c, Verdict.VIOLATED, n,
                               f"counterexample: {cx.instance}.{cx.key} after "
                               f"{len(cx.steps)} operations"))
        elif inductive:
            out.append(Summary(c, Verdict.PROVED, n))
        else:
            if f is not None:
                why = (f"not preserved by {f.operation} on {f.edge} (key {f.key})"
                       if f.verdict is Verdict.VIOLATED else f"{f.verdict.value}: {f.detail}")
            else:
                others = sorted({row[1] for _, _, rows in rep.induction.edges for row in rows
                                 if row[2] is not Verdict.PROVED})
                why = (f"all {n} obligations preserved, but the invariant as a whole is not "
                       f"inductive (not preserved: {', '.join(others)})")
            if rep.bmc is not None and cx is None:
                why += f"; no counterexample within depth {rep.bmc.complete_depth}"
            out.append(Summary(c, Verdict.UNKNOWN, n, why))
    return out


__all__ = ["CHECKS", "FileReport", "Options", "verify_model"]
