"""``gmodsctl experiment cms``: figures 4.4-4.9, the CSV and the points of interest."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import field
from pathlib import Path
from typing import Any

from gmodsctl import __version__
from gmodsctl._dataclass import dataclass
from gmodsctl.experiments.cms import (
    METRICS,
    SECTIONS,
    Setup,
    chunk_seed,
    model_hash,
    model_path,
    run_chunk,
)
from gmodsctl.experiments.figures import figure_bytes
from gmodsctl.experiments.runner import (
    Progress,
    Provenance,
    Result,
    atomic_write,
    combine,
    run_units,
    summary,
)

_SETUPS: dict[str, Setup] = {}


def unit(section: str, papers: int, algorithm: str, chunk: int, runs: int, seed: int,
         mix: tuple[float, float, float] | None = None) -> Result:
    """One unit of work (module level: it runs in other processes and on Dask)."""
    if section not in _SETUPS:
        _SETUPS[section] = Setup.load(section)
    return run_chunk(section, papers, algorithm, runs,
                     chunk_seed(seed, section, papers, algorithm, chunk), _SETUPS[section],
                     mix=mix)


@dataclass
class CmsResult:
    rows: list[tuple[int, str, str, float, float, float, int]] = field(default_factory=list)
    interest: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)


def experiment(section: str, papers: tuple[int, int], runs: int, seed: int, out: Path,
               workers: int | None, scheduler: Any, resume: bool, chunk: int, command: str,
               echo: Callable[[str], None], plots: bool = True,
               mix: tuple[float, float, float] | None = None) -> CmsResult:
    algorithms = SECTIONS[section]
    out.mkdir(parents=True, exist_ok=True)
    partial = out / "partial"
    partial.mkdir(exist_ok=True)
    mpath = model_path()
    prov = Provenance(command, seed, __version__, model_hash(mpath),
                      {"experiment": "cms", "section": section, "runs": runs, "chunk": chunk,
                       **({"paper_mix": ":".join(f"{x:.6g}" for x in mix)} if mix else {})})
    counts = list(range(papers[0], papers[1] + 1))
    chunks = [(i, min(chunk, runs - i * chunk)) for i in range((runs + chunk - 1) // chunk)]
    done: dict[int, dict[str, Result]] = {}
    for p in counts:
        f = partial / f"cms-{section}-{p}.json"
        if resume and f.exists():
            doc = json.loads(f.read_text())
            if doc.get("fingerprint") == prov.fingerprint():
                done[p] = {a: {k: (int(v[0]), float(v[1]), float(v[2])) for k, v in r.items()}
                           for a, r in doc["results"].items()}
    todo = [p for p in counts if p not in done]
    if done:
        echo(f"resuming: {len(done)} paper counts already done")
    units = [(section, p, a, ci, n, seed, mix) for p in todo for a in algorithms
             for ci, n in chunks]
    pending: dict[tuple[int, str], list[tuple[int, Result]]] = {}
    need = len(chunks)
    progress = Progress(len(todo), f"cms {section}", echo)

    def on_result(u: tuple[Any, ...], res: Result) -> None:
        _, p, a, ci = u[:4]
        pending.setdefault((p, a), []).append((ci, res))
        if all(len(pending.get((p, x), [])) == need for x in algorithms):
            results = {x: combine(pending.pop((p, x))) for x in algorithms}
            atomic_write(partial / f"cms-{section}-{p}.json",
                         json.dumps({"fingerprint": prov.fingerprint(), "results": results},
                                    sort_keys=True))
            done[p] = results
            progress.advance(f"{p} papers")

    try:
        run_units(unit, units, workers, scheduler, on_result)
    finally:
        progress.close()
    result = CmsResult()
    for p in counts:
        for a in algorithms:
            for metric in METRICS:
                n, s, ss = done[p][a][metric]
                mean, lo, hi = summary(n, s, ss)
                result.rows.append((p, a, metric, mean, lo, hi, n))
    csv = out / "cms.csv"
    lines = prov.lines() + ["papers,algorithm,metric,mean,ci_low,ci_high,runs"]
    lines += [f"{p},{a},{m},{mean:.6f},{lo:.6f},{hi:.6f},{n}"
              for p, a, m, mean, lo, hi, n in result.rows]
    atomic_write(csv, "\n".join(lines) + "\n")
    result.files.append(csv)
    result.interest = points_of_interest(result.rows, section)
    if plots:
        result.files += plot(result.rows, section, out, prov)
    return result


def _series(rows: list[tuple[int, str, str, float, float, float, int]], metric: str,
            algorithm: str) -> list[tuple[int, float, float, float]]:
    return [(p, mean, lo, hi) for p, a, m, mean, lo, hi, _ in rows if m == metric and
            a == algorithm]


def interest_points(rows: list[tuple[int, str, str, float, float, float, int]],
                    section: str) -> tuple[dict[str, int | None], int | None]:
    """Where each algorithm leaves the ideal set (set commonality below 99 %), and where
    attributes-greedy meets round robin (overlapping 95 % intervals, from 70 papers)."""
    leave: dict[str, int | None] = {}
    for a in SECTIONS[section]:
        s = _series(rows, "set_commonality", a)
        leave[a] = next((p for p, mean, _, _ in s if mean < 99.0), None)
    rr = {p: (mean, lo, hi) for p, mean, lo, hi in _series(rows, "set_commonality",
                                                            "round-robin")}
    ag = {p: (mean, lo, hi) for p, mean, lo, hi in _series(rows, "set_commonality",
                                                            "attributes-greedy")}
    meet = next((p for p in sorted(ag) if p >= 70 and p in rr and
                 ag[p][1] <= rr[p][2] and rr[p][1] <= ag[p][2]), None)
    return leave, meet


def points_of_interest(rows: list[tuple[int, str, str, float, float, float, int]],
                       section: str) -> list[str]:
    """Where the set-commonality curves separate (the text's 'points of interest')."""
    leave, meet = interest_points(rows, section)
    out = [f"{a} leaves the ideal set (set commonality below 99 %) "
           + (f"at {p} papers" if p is not None else "at no paper count")
           for a, p in leave.items()]
    out.append("attributes-greedy meets round-robin (overlapping 95 % intervals, from 70 "
               "papers) " + (f"at {meet} papers" if meet is not None else "at no paper count"))
    return out


THESIS_POINTS = {"4.4.3": [(52, "round robin leaves (thesis)"),
                           (70, "attributes leave (thesis)"),
                           (94, "attributes-greedy meets round robin (thesis, 90-98)")]}
"""§4.4.3's points of interest as the text states them (drawn on the plot)."""


def plot(rows: list[tuple[int, str, str, float, float, float, int]], section: str,
         out: Path, prov: Provenance) -> list[Path]:

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figures = {"score_difference": ("Score difference", "Figs. 4.4 / 4.7"),
               "set_commonality": ("Set commonality (%)", "Figs. 4.5 / 4.8"),
               "review_quality": ("Review quality (%)", "Figs. 4.6 / 4.9")}
    files = []
    runs = rows[0][6] if rows else 0
    leave, meet = interest_points(rows, section)
    for metric, (label, fig) in figures.items():
        f, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
        for a in SECTIONS[section]:
            s = _series(rows, metric, a)
            xs = [x[0] for x in s]
            line, = ax.plot(xs, [x[1] for x in s], label=a, linewidth=1.4)
            ax.fill_between(xs, [x[2] for x in s], [x[3] for x in s], alpha=0.2,
                            color=line.get_color())
            p = leave.get(a)
            if metric == "set_commonality" and p is not None:
                y = next(x[1] for x in s if x[0] == p)
                ax.plot([p], [y], marker="o", color=line.get_color(), markersize=5)
                ax.annotate(f"{p}", (p, y), textcoords="offset points", xytext=(3, 4),
                            fontsize=7, color=line.get_color())
        if metric == "set_commonality":
            if meet is not None:
                ax.axvline(meet, color="black", linestyle="--", linewidth=0.8,
                           label=f"attributes-greedy meets round robin ({meet})")
            for x, what in THESIS_POINTS.get(section, []):
                ax.axvline(x, color="grey", linestyle=":", linewidth=0.8)
                ax.annotate(what, (x, ax.get_ylim()[0]), rotation=90, fontsize=6,
                            color="grey", xytext=(2, 4), textcoords="offset points")
        ax.text(0.0, -0.16, f"{runs} runs per point; bands: 95 % confidence intervals of "
                "the mean; dots: where each algorithm leaves the ideal set (below 99 %)"
                if metric == "set_commonality" else
                f"{runs} runs per point; bands: 95 % confidence intervals of the mean",
                transform=ax.transAxes, fontsize=7, va="top")
        ax.set_xlabel("submitted papers")
        ax.set_ylabel(label)
        ax.set_title(f"CMS section {section}: {label.split(' (')[0].lower()} ({fig})",
                     fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right" if metric != "score_difference" else "best")
        meta = {"Description": " | ".join(prov.lines())}
        for ext in ("png", "svg"):
            path = out / f"cms-{metric}.{ext}"
            atomic_write(path, figure_bytes(f, ext, meta["Description"]))
            files.append(path)
        plt.close(f)
    return files
