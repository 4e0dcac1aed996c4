"""Rendering verification reports: test-runner text, ``--explain``, JSON."""

from __future__ import annotations

import json
from typing import Any

from gmodsctl.model.printer import property_text
from gmodsctl.model.span import Span
from gmodsctl.report.diagnostics import Diagnostic, Severity
from gmodsctl.trace.printer import op_text
from verifier.props import PropResult
from verifier.run import FileReport
from verifier.z3api import Verdict

_TAG = {Verdict.PROVED: "PROVED", Verdict.VIOLATED: "VIOLATED", Verdict.UNKNOWN: "UNKNOWN",
        Verdict.VACUOUS: "VACUOUS"}


def results(rep: FileReport) -> list[tuple[str, str]]:
    """(name, verdict) of every row the report prints: C5.1-C5.5 and the lemmas (each
    derived from its obligations and the joint invariant), the CzM row, each property.
    Totals are counted from these rows, so text and JSON cannot disagree with them."""
    out = [(s.constraint, s.verdict.value) for s in rep.summaries]
    if rep.czm:
        bad = [o for o in rep.czm if o.verdict is not Verdict.PROVED]
        v = Verdict.VIOLATED if any(o.verdict is Verdict.VIOLATED for o in bad) else \
            Verdict.UNKNOWN if bad else Verdict.PROVED
        out.append(("CzM", v.value))
    for r in rep.props:
        out.append((f"{'lemma' if r.prop.lemma else 'property'} {r.prop.name}",
                    {0: "proved" if r.verdict.value == "proved" else "holds", 1: "violated",
                     3: "unknown"}[r.exit_code]))
    return out


def result_counts(rep: FileReport) -> dict[str, int]:
    """Rows by verdict: proved, holds (properties that hold to a depth, are possible, or
    fail as @expect says), violated, unknown."""
    c = {"proved": 0, "holds": 0, "violated": 0, "unknown": 0}
    for _, v in results(rep):
        c[v if v in c else "unknown"] += 1
    return c


def counts(rep: FileReport) -> dict[str, int]:
    """Obligations by verdict. An obligation is local - it assumes the whole invariant
    before the operation - so "proved" here means *preserved*; a constraint is proved
    only when every obligation of the invariant is (the rows say so)."""
    demoted = bool(rep.induction.demoted)
    verdicts = [o.verdict for o in rep.c51] + \
        [Verdict.UNKNOWN if demoted and row[2] is Verdict.PROVED else row[2]
         for _, _, rows in rep.induction.edges for row in rows] + \
        [o.verdict for o in rep.czm]
    return {v.value: sum(x is v for x in verdicts) for v in Verdict}


_PTAG = {"proved": "PROVED", "holds to depth": "HOLDS", "violated": "VIOLATED",
         "vacuous": "VACUOUS", "possible": "POSSIBLE", "impossible": "IMPOSSIBLE",
         "not found": "NOT FOUND", "unknown": "UNKNOWN"}


def property_lines(rep: FileReport) -> list[str]:
    out = []
    for r in rep.props:
        p = r.prop
        tag = _PTAG[r.verdict.value]
        if p.expected == "violated":
            tag = {0: "EXPECTED", 1: "SURPRISE", 3: "UNKNOWN"}[r.exit_code]
        kw = "lemma" if p.lemma else "property"
        line = f"  {tag:<9} {kw} {p.name} ({property_text(p)}) - {r.summary()}"
        if p.expected == "violated":
            line += {0: " (as @expect(\"violated\") says)",
                     1: " - but @expect(\"violated\") says it fails",
                     3: " - @expect(\"violated\"), but no violation was found"}[r.exit_code]
        out.append(line)
        if p.kind != "robust":
            out.append(f"      {r.states} states, complete to depth {r.complete_depth} of "
                       f"{r.depth}, {r.seconds:.2f} s")
        for n in r.notes:
            out.append(f"      note: {n}")
        if p.lemma and r.verdict.value != "proved":
            out.append("      note: not proved, so no other proof assumes it")
        for line in certificate_lines(r):
            out.append(f"      {line}")
        show = r.allocate_command(rep.path)
        if show:
            out.append(f"      show it: {show}")
        if r.ops is not None:
            for i, op in enumerate(r.ops, start=1):
                out.append(f"    {i:>2}  {op_text(op)}")
            if r.replay:
                out.append(f"        {r.replay}")
    return out


def certificate_lines(r: PropResult) -> list[str]:
    """The certificate of a window proof as ``lemma`` declarations one can paste."""
    return [f"lemma {r.prop.name}_L{i} : {text}"
            for i, text in enumerate(r.certificate, start=1)]


def render_text(rep: FileReport, replay: str | None, explain: bool) -> str:
    out = [f"verify {rep.path} (semantics {rep.semantics.name})"]
    if not rep.constraints:
        out += property_lines(rep)
        return "\n".join(out)
    for s in rep.summaries:
        how = "spec" if s.constraint == "C5.1" else "induction"
        line = f"  {_TAG[s.verdict]:<9} {s.constraint:<7} {s.obligations:>5} obligations ({how})"
        if s.detail:
            line += f" - {s.detail}"
        out.append(line)
    if rep.czm:
        bad = [o for o in rep.czm if o.verdict is not Verdict.PROVED]
        tag = _TAG[Verdict.VIOLATED] if any(o.verdict is Verdict.VIOLATED for o in bad) else \
            _TAG[Verdict.UNKNOWN] if bad else _TAG[Verdict.PROVED]
        by_construction = sum(1 for o in rep.czm if o.detail.startswith("by construction"))
        out.append(f"  {tag:<9} {'CzM':<7} {len(rep.czm):>5} obligations (goodness in [0, 1], "
                   f"defined, finite in IEEE doubles; {by_construction} rcf roles by "
                   "construction)")
        for o in bad:
            out.append(f"      {o.verdict.value}: {o.subject}: {o.check}: {o.detail}")
    for note in rep.notes:
        out.append(f"  note: {note}")
    if rep.bmc is None:
        if not rep.notes:
            out.append("  bounded model checking: not run (--bmc never)")
    else:
        b = rep.bmc
        state = "found a counterexample" if b.counterexample else \
            f"no counterexample; complete to depth {b.complete_depth} of {b.depth}" + \
            ((f" (budget reached: {b.shapes:,} traces)" if b.shapes >= (b.max_traces or 0) > 0
              else " (time limit reached)") if b.timed_out else "")
        what = "engine check (bounded model checking of the engine that runs, after the " \
            "proof of the rules)" if b.engine_check else "bounded model checking"
        out.append(f"  {what}: {b.shapes} traces, {b.seconds:.2f} s, {state}")
    cx = rep.bmc.counterexample if rep.bmc else None
    if cx is not None:
        out.append(f"  counterexample (semantics {cx.semantics}; values as z3 chose them):")
        for i, op in enumerate(cx.ops(), start=1):
            out.append(f"    {i:>2}  {op_text(op)}")
        out.append(f"        {replay or f'{cx.constraint} violated at {cx.instance}.{cx.key}'}")
    if explain:
        out.append("  obligations:")
        for so in rep.c51:
            out.append(f"    {so.verdict.value:<8} C5.1  {so.subject}" +
                       (f" - {so.detail}" if so.detail else ""))
        for ob in rep.induction.obligations:
            out.append(f"    {ob.verdict.value:<8} {ob.check:<6} {ob.edge} x {ob.operation}"
                       f" (assumed: {ob.assumed})" + (f" - key {ob.key}: {ob.detail}"
                                                      if ob.key and ob.verdict is not
                                                      Verdict.PROVED else ""))
        for cz in rep.czm:
            out.append(f"    {cz.verdict.value:<8} CzM   {cz.subject}: {cz.check}" +
                       (f" (assumed: {cz.assumed})" if cz.assumed else "") +
                       (f" - {cz.detail}" if cz.detail else ""))
    out += property_lines(rep)
    rc = result_counts(rep)
    out.append("  results: " + ", ".join(f"{n} {v}" for v, n in rc.items() if n) +
               f" (of {sum(rc.values())} rows)")
    c = counts(rep)
    total = sum(c.values())
    rate = total / rep.seconds if rep.seconds > 0 else 0.0
    out.append(f"  {total} obligations (each assumes the invariant before its step): "
               f"{c['proved']} preserved, {c['violated']} not preserved, "
               f"{c['unknown'] + c['vacuous']} undecided in {rep.seconds:.2f} s "
               f"({rate:,.0f} obligations/s; {rep.induction.signatures} distinct window "
               f"formulas, {rep.induction.queries} solver queries)")
    return "\n".join(out)


def report_json(rep: FileReport, cx_trace: str | None, replay: str | None,
                prop_traces: dict[str, tuple[str | None, str | None]] | None = None
                ) -> dict[str, Any]:
    cx = rep.bmc.counterexample if rep.bmc else None
    traces = prop_traces or {}
    props = [property_json(r, *traces.get(r.prop.name, (None, None)), rep.path)
             for r in rep.props]
    if not rep.constraints:
        return {"path": rep.path, "semantics": rep.semantics.name, "seconds": rep.seconds,
                "summary": [], "counts": result_counts(rep),
                "obligation_counts": {"preserved": 0, "not_preserved": 0, "unknown": 0,
                                      "vacuous": 0},
                "obligations": [], "bmc": None,
                "counterexample": None, "properties": props}
    return {
        "properties": props,
        "path": rep.path, "semantics": rep.semantics.name, "seconds": rep.seconds,
        "summary": [{"constraint": s.constraint, "verdict": s.verdict.value,
                     "obligations": s.obligations, "detail": s.detail} for s in rep.summaries],
        "counts": result_counts(rep),
        "obligation_counts": {"preserved": counts(rep)["proved"],
                              "not_preserved": counts(rep)["violated"],
                              "unknown": counts(rep)["unknown"],
                              "vacuous": counts(rep)["vacuous"]},
        "obligations": (
            [{"kind": "C5.1", "subject": o.subject, "verdict": o.verdict.value,
              "detail": o.detail, "line": o.line} for o in rep.c51] +
            [{"kind": "induction", "edge": o.edge, "operation": o.operation,
              "check": o.check, "verdict": o.verdict.value, "key": o.key,
              "detail": o.detail, "assumed": o.assumed} for o in rep.induction.obligations] +
            [{"kind": "czm", "subject": o.subject, "check": o.check,
              "verdict": o.verdict.value, "detail": o.detail, "assumed": o.assumed}
             for o in rep.czm]),
        "bmc": None if rep.bmc is None else {
            "traces": rep.bmc.shapes, "complete_depth": rep.bmc.complete_depth,
            "depth": rep.bmc.depth, "seconds": rep.bmc.seconds,
            "timed_out": rep.bmc.timed_out, "engine_check": rep.bmc.engine_check},
        "notes": rep.notes,
        "counterexample": None if cx is None else {
            "constraint": cx.constraint, "instance": cx.instance, "key": cx.key,
            "operations": len(cx.steps), "trace": cx_trace, "replay": replay},
    }


def property_json(r: PropResult, trace: str | None, path: str | None, rep_path: str = ""
                  ) -> dict[str, Any]:
    p = r.prop
    return {"name": p.name, "kind": p.kind, "text": property_text(p),
            "verdict": r.verdict.value, "summary": r.summary(), "expected": p.expected,
            "exit_code": r.exit_code, "depth": r.depth, "complete_depth": r.complete_depth,
            "states": r.states, "seconds": r.seconds, "notes": r.notes,
            "proof": r.proof, "lemma": p.lemma,
            "certificate": certificate_lines(r), "cti": r.cti,
            "fairness": p.fair if p.live else None, "loop_start": r.loop_start,
            "operations": r.operations if r.ops is not None else None,
            "breaking_agents": r.breaking, "lost_goals": r.lost_goals or None,
            "trace": trace, "trace_path": path, "replay": r.replay,
            "allocate": r.allocate_command(rep_path),
            "line": p.span.line}


def verify_diagnostics(rep: FileReport,
                       traces: dict[str, tuple[str | None, str | None]] | None = None
                       ) -> list[Diagnostic]:
    """What is not proved, as diagnostics for SARIF and GitHub annotations: a violation is
    an error, an unknown or inconclusive verdict a warning. Properties are located at
    their declarations; constraint verdicts at the model."""
    out: list[Diagnostic] = []
    for s in rep.summaries:
        if s.verdict is Verdict.PROVED:
            continue
        sev = Severity.ERROR if s.verdict is Verdict.VIOLATED else Severity.WARNING
        out.append(Diagnostic(s.constraint, sev, f"{s.constraint} {s.verdict.value}: "
                              f"{s.detail}", Span(1, 1, 1, 1), None, rep.path))
    for o in rep.czm:
        if o.verdict is not Verdict.PROVED:
            sev = Severity.ERROR if o.verdict is Verdict.VIOLATED else Severity.WARNING
            out.append(Diagnostic("CzM", sev, f"{o.subject}: {o.check} {o.verdict.value}: "
                                  f"{o.detail}", Span(1, 1, 1, 1), None, rep.path))
    for r in rep.props:
        if r.exit_code == 0:
            continue
        where = (traces or {}).get(r.prop.name, (None, None))[1]
        out.append(Diagnostic(f"property/{r.prop.name}",
                              Severity.ERROR if r.exit_code == 1 else Severity.WARNING,
                              f"property {r.prop.name}: {r.summary()}", r.prop.span,
                              f"replay: gmodsctl run {where}" if where else None, rep.path))
    return out


def render_json(reports: list[dict[str, Any]]) -> str:
    return json.dumps({"version": 1, "tool": "gmodsctl verify", "files": reports}, indent=2,
                      ensure_ascii=False)
