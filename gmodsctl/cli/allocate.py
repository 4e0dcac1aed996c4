"""``gmodsctl allocate``: run a task-allocation algorithm on a model's tasks."""

from __future__ import annotations

import json

import click

from gmodsctl.allocate import ALGORITHMS
from gmodsctl.cli.common import UsageFailure, role_paths, roles_option
from gmodsctl.cli.run import load_model, read_trace
from gmodsctl.runtime.allocation import run_allocation, task_space
from gmodsctl.runtime.engine import Refused
from gmodsctl.trace.run import run_trace


@click.command()
@click.argument("model_path", metavar="MODEL", type=click.Path())
@click.option("--trace", "trace_file", type=click.Path(), default=None,
              help="Allocate in the state a trace leaves (else: the model's task space).")
@click.option("--algorithm", type=click.Choice(list(ALGORITHMS)), default="greedy",
              show_default=True, help="The allocation algorithm (docs/allocation.md).")
@click.option("--policy", default=None, metavar="POLICY",
              help="A problem-specific rule: one-task-per-agent, or distinct-by:KEY.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed of every random choice (same seed, same allocation).")
@click.option("--without", "lost", default="", metavar="A,B,...",
              help="Allocate as if these agents were lost (a robust property's breaking "
                   "set).")
@click.option("--explain", is_flag=True, help="Candidates, scores and why each choice won.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True, help="json: docs/schemas/allocate.schema.json.")
@roles_option
def allocate(model_path: str, trace_file: str | None, algorithm: str, policy: str | None,
             seed: int, explain: bool, fmt: str, lost: str = "",
        roles: tuple[str, ...] = ()) -> None:
    """Assign the unassigned active leaf goals of MODEL to agents.

    Exit 0: allocated (goals no agent can take are listed); 1: the model does not parse;
    2: usage errors (an unknown agent, a trace that fails).
    """
    from pathlib import Path

    model = load_model(Path(model_path), role_paths(roles))
    try:
        if trace_file is not None:
            report = run_trace(read_trace(trace_file), model, seed=seed)
            if report.failures:
                f = report.failures[0]
                raise UsageFailure(f"{trace_file}:{f.line}: the trace fails: {f.error}")
            engine = report.engine
        else:
            engine = task_space(model, seed)
        for name in (n.strip() for n in lost.split(",") if n.strip()):
            engine.reorganize = None
            engine.remove_agent(name)
        outcome = run_allocation(engine, algorithm, seed, policy)
    except Refused as err:
        raise UsageFailure(err.reason) from None
    except ValueError as err:
        raise UsageFailure(str(err)) from None
    if fmt == "json":
        click.echo(json.dumps({
            "algorithm": algorithm, "seed": seed, "objective": outcome.objective,
            "assignments": [{"agent": p.agent, "role": p.role, "goal": p.goal,
                             "spec": engine.instances[p.goal].spec,
                             "values": engine.instances[p.goal].values,
                             "goodness": p.goodness} for p in outcome.proposals],
            "unassigned": [{"goal": g, "spec": engine.instances[g].spec,
                            "values": engine.instances[g].values} for g in outcome.left],
            "plan": outcome.plan,
            "notes": outcome.notes, "search": outcome.search,
            "candidates": {g: [{"agent": c.agent, "role": c.role, "goodness": c.goodness,
                                "reason": c.reason} for c in cs]
                           for g, cs in outcome.candidates.items()} if explain else None,
            "reasoning": outcome.reasoning if explain else None}, indent=2))
        return
    rows = []
    for p in outcome.proposals:
        vals = engine.instances[p.goal].values
        label = p.goal + (f" ({', '.join(f'{k}={v}' for k, v in vals.items())})" if vals else "")
        rows.append((p.agent, p.role, label, f"{p.goodness:.4g}"))
    wa = max([13] + [len(r[0]) for r in rows]) + 1
    wr = max([19] + [len(r[1]) for r in rows]) + 1
    wg = max([27] + [len(r[2]) for r in rows]) + 1
    lines = [f"{'agent':<{wa}} {'role':<{wr}} {'goal':<{wg}} goodness"]
    lines += [f"{a:<{wa}} {r:<{wr}} {g:<{wg}} {v}" for a, r, g, v in rows]
    lines.append(f"objective (Eq. 4.32, sum of goodness): {outcome.objective:.6g}")
    if outcome.left:
        lines.append(f"unassigned: {', '.join(outcome.left)}")
    lines.extend(outcome.notes)
    if explain:
        lines.append("")
        lines.append("candidates:")
        chosen = {p.goal: p for p in outcome.proposals}
        for g, cs in outcome.candidates.items():
            lines.append(f"  {g}")
            for c in sorted(cs, key=lambda c: -c.goodness):
                mark = "*" if g in chosen and chosen[g].agent == c.agent and \
                    chosen[g].role == c.role else " "
                lines.append(f"   {mark} {c.agent:<12} {c.role:<20} {c.goodness:.4g}  {c.reason}")
            if g in chosen:
                lines.append(f"     chosen by {algorithm}: {chosen[g].agent} "
                             f"({_why(algorithm, outcome.search)})")
        if outcome.reasoning:
            lines.append("")
            lines.append("lookahead (gains):")
            lines.extend(outcome.reasoning)
    click.echo("\n".join(lines))


def _why(algorithm: str, search: dict[str, object] | None = None) -> str:
    if algorithm == "exact" and search is not None and not search["proved_optimal"]:
        return "part of the best set found by Eq. 4.32, not proved optimal"
    from gmodsctl.allocate import INFO

    return INFO[algorithm].why
