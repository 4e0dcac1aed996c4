"""The retrieval evaluation of §4.5 on specs/retrieval.gmods: tasks appear over time and
are allocated incrementally, by the OMACS brute force (Eqs. 4.28, 4.29), by the CzM
optimum (Eq. 4.32, computed by `exact`, which equals `brute-force-czm`), and by the CzM
optimum with six perfect agents (the lower-bound line of Fig. 4.14).

Choices the thesis leaves open (docs/experiments.md; the first three are options, see
:class:`RetrievalSetup`): relay tasks per retrieval task (half as many); how a held
retrieval waits (one at a time, in the order got); tie-breaking; every task appears at a
uniform time in [1, 15]; a relay takes 2 time units and an agent may relay several at
once; a human's fatigue grows by Eq. 4.25 as it works (3 % x
distance x progress for a retrieval, 2 % per relay) and is what the PMFs read; robots
never tire; workload is the PMF's sum over the agent's current tasks.
"""

from __future__ import annotations

import hashlib
import random
import statistics
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gmodsctl._dataclass import dataclass
from gmodsctl.allocate import allocate
from gmodsctl.experiments.figures import save_figure
from gmodsctl.experiments.retrieval import progress
from gmodsctl.model import Model
from gmodsctl.runtime import Engine

RELAY_TIME = 2
HORIZON = 15


@dataclass(frozen=True)
class RetrievalSetup:
    """The setup choices the thesis leaves open, which decide Figs. 4.13-4.15's shape
    (docs/experiments.md, sensitivity). Defaults are our first reading.

    ``relays``: relay tasks per retrieval task (0.5: half as many).
    ``queueing``: ``serial`` - an agent works its retrieval tasks one at a time in the
    order it got them, so a second one waits for the whole first; ``concurrent`` - every
    retrieval it holds progresses each time unit, slowed by Eq. 4.27's over-100 %
    workload term (what Eq. 4.30 charges a queued task).
    ``ties``: ``fixed`` - each run's allocations break ties in one seeded agent order;
    ``fresh`` - every allocation draws a new seeded order.
    ``semantics``: the reading the goal engine runs under (issue 25: ``gmods-2.1.02``
    behaves as the GMoDS runtime; the run raises events carrying all their keys and
    achieves leaves only, so no D row applies and the figures are the same - a test)."""

    relays: float = 0.5
    queueing: str = "serial"
    ties: str = "fixed"
    semantics: str = "corrected"

    def __post_init__(self) -> None:
        from gmodsctl.semantics.readings import ALL

        if self.relays < 0 or self.queueing not in ("serial", "concurrent") or \
                self.ties not in ("fixed", "fresh") or self.semantics not in ALL:
            raise ValueError(f"bad retrieval setup {self}")

    @property
    def described(self) -> str:
        """The setup as the CSV header and the figure name it (the default reading is
        left unsaid, so committed results stay byte-identical)."""
        text = (f"relays {self.relays:g} per retrieval, queueing {self.queueing}, "
                f"ties {self.ties}")
        return text if self.semantics == "corrected" else \
            f"{text}, semantics {self.semantics}"


@dataclass
class Task:
    kind: str     # Retrieve | Relay
    appear: int
    distance: int


def tasks_for(n_retrieve: int, seed: int, relays: float = 0.5) -> list[Task]:
    rng = random.Random(seed)
    out = [Task("Retrieve", rng.randint(1, HORIZON), rng.randint(1, 10))
           for _ in range(n_retrieve)]
    out += [Task("Relay", rng.randint(1, HORIZON), 0)
            for _ in range(int(n_retrieve * relays + 1e-9))]
    return out


def simulate(m: Model, tasks: list[Task], allocator: str, perfect: bool = False,
             seed: int = 0, setup: RetrievalSetup = RetrievalSetup()) -> int:
    """Completion time of all tasks."""
    from gmodsctl.semantics.readings import semantics

    e = Engine(m, semantics(setup.semantics), reorganize=None, seed=seed)
    e.start({})
    if perfect:  # best ability; never tired; the allocator still sees their workload
        for a in e.org.agents.values():
            if "retrieval" in a.possesses:
                a.possesses["retrieval"] = 1.0
                a.has["human"] = 1.0
    humans = {a.name for a in e.org.agents.values() if a.has.get("human", 0) > 0}
    affected = set() if perfect else humans
    remaining: dict[str, float] = {}       # goal id -> progress left (retrieve) / time left
    queue: dict[str, list[str]] = {a: [] for a in e.org.agents}
    distance: dict[str, int] = {}
    t = 0
    pending = sorted(tasks, key=lambda x: x.appear)
    while pending or remaining:
        t += 1
        new = [x for x in pending if x.appear == t]
        pending = [x for x in pending if x.appear > t]
        ids = []
        for x in new:
            if x.kind == "Retrieve":
                res = e.event("retrieve", {"task": f"t{len(distance)}",
                                           "distance": str(x.distance)}, "Initialize[1]")
            else:
                res = e.event("relay", {"task": f"t{len(distance)}"}, "Initialize[1]")
            gid = res.created[0]
            distance[gid] = x.distance
            remaining[gid] = 1.0 if x.kind == "Retrieve" else RELAY_TIME
            ids.append(gid)
        if ids:
            p = e.problem(ids)
            p.agents = [a for a in p.agents if a != "environment"]
            tie_seed = seed if setup.ties == "fixed" else int.from_bytes(
                hashlib.sha256(f"{seed}/t{t}".encode()).digest()[:8], "little")
            for prop in allocate(allocator, p, tie_seed):
                e.assign(prop.agent, prop.goal, prop.role)
                queue[prop.agent].append(prop.goal)
        # one time unit of work
        for agent, goals in queue.items():
            state = e.org.agents[agent]
            load = sum(0.55 if g.startswith("Retrieve") else 0.15 for g in goals)
            relays = [g for g in goals if g.startswith("Relay")]
            for g in relays:
                remaining[g] -= 1
            retrieves = [g for g in goals if g.startswith("Retrieve")]
            working = retrieves[:1] if setup.queueing == "serial" else retrieves
            human = agent in affected
            fatigue = state.has["fatigue"] if human else 0.0
            for g in working:
                d = distance[g]
                step = min(progress(d, state.possesses["retrieval"], fatigue,
                                    load if human else 0.0), remaining[g])
                remaining[g] -= step
                if human:
                    state.has["fatigue"] += step * d * 0.03
            for g in [g for g in goals if remaining[g] <= 1e-12]:
                if g.startswith("Relay") and agent in affected:
                    state.has["fatigue"] += 0.02
                e.achieve(g)
                goals.remove(g)
                del remaining[g]
        if t > 10_000:
            raise RuntimeError("the simulation does not finish")
    return t


@dataclass
class RetrievalPoint:
    tasks: int
    omacs: list[int]
    czm: list[int]
    perfect: list[int]

    def cases(self) -> tuple[int, int, int]:
        worse = sum(c > o for c, o in zip(self.czm, self.omacs, strict=True))
        equal = sum(c == o for c, o in zip(self.czm, self.omacs, strict=True))
        return worse, equal, len(self.czm) - worse - equal


def point(m: Model, n: int, runs: int, seed: int, omacs: str = "brute-force-omacs"
          ) -> RetrievalPoint:
    out = RetrievalPoint(n, [], [], [])
    for r in range(runs):
        s = int.from_bytes(hashlib.sha256(f"{seed}/{n}/{r}".encode()).digest()[:8], "little")
        ts = tasks_for(n, s)
        out.omacs.append(simulate(m, ts, omacs, seed=s))
        out.czm.append(simulate(m, ts, "exact", seed=s))
        out.perfect.append(simulate(m, ts, "exact", perfect=True, seed=s))
    return out


def describe(p: RetrievalPoint) -> str:
    w, eq, b = p.cases()
    def ms(xs: list[int]) -> str:
        return f"{statistics.mean(xs):.1f} ± {statistics.pstdev(xs):.1f}"
    return (f"{p.tasks:>3} retrieval tasks: CzM worse/equal/better than OMACS in {w}/{eq}/{b} "
            f"runs; completion time OMACS {ms(p.omacs)}, CzM {ms(p.czm)}, perfect "
            f"{ms(p.perfect)}")


_MODEL: dict[str, Model] = {}


def unit(n: int, run: int, seed: int, omacs: str = "brute-force-omacs",
         setup: RetrievalSetup = RetrievalSetup()) -> dict[str, tuple[int, float, float]]:
    """One run (module level, for worker processes): completion times by allocator.
    ``omacs``: the reading of Eq. 4.29's Φ (``brute-force-omacs``: the agents' whole sets;
    ``brute-force-omacs-batch``: the new combination alone)."""
    from gmodsctl.experiments.cms import model_path
    from gmodsctl.parse import parse_model_file

    if "m" not in _MODEL:
        _MODEL["m"] = parse_model_file(model_path().parent / "retrieval.gmods")
    m = _MODEL["m"]
    s = int.from_bytes(hashlib.sha256(f"{seed}/{n}/{run}".encode()).digest()[:8], "little")
    ts = tasks_for(n, s, setup.relays)
    o = simulate(m, ts, omacs, seed=s, setup=setup)
    c = simulate(m, ts, "exact", seed=s, setup=setup)
    p = simulate(m, ts, "exact", perfect=True, seed=s, setup=setup)
    return {"omacs": (1, o, o * o), "czm": (1, c, c * c), "perfect": (1, p, p * p),
            "czm_worse": (1, float(c > o), 0.0), "czm_equal": (1, float(c == o), 0.0),
            "czm_better": (1, float(c < o), 0.0)}


def experiment(counts: list[int], runs: int, seed: int, d: Path, workers: int | None,
               scheduler: Any, omacs_phi: str, setup: RetrievalSetup, command: str,
               tasks: str, echo: Callable[[str], None]) -> list[Path]:
    """Run §4.5's evaluation and write DIR/retrieval.csv, retrieval-cases.csv, the plot
    (PNG, SVG) and manifest.json; ``echo`` gets one line per task count. Returns the
    files written (the CLI only prints them)."""
    import math

    from gmodsctl import __version__
    from gmodsctl.experiments.cms import model_hash, model_path
    from gmodsctl.experiments.runner import atomic_write, combine, run_units, write_manifest

    d.mkdir(parents=True, exist_ok=True)
    parts: dict[int, list[tuple[int, dict[str, tuple[int, float, float]]]]] = {}
    omacs = "brute-force-omacs" + ("-batch" if omacs_phi == "batch" else "")
    units = [(n, r, seed, omacs, setup) for n in counts for r in range(runs)]
    run_units(unit, units, workers, scheduler,
              lambda u, res: parts.setdefault(u[0], []).append((u[1], res)))
    rows: list[tuple[Any, ...]] = []
    for n in counts:
        agg = combine(parts[n])
        for k in ("omacs", "czm", "perfect"):
            c, s, ss = agg[k]
            mean = s / c
            sd = math.sqrt(max(ss / c - mean * mean, 0.0))
            rows.append((n, k, mean, sd, c))
        cases = tuple(int(agg[k][1]) for k in ("czm_worse", "czm_equal", "czm_better"))
        echo(f"{n:>3} retrieval tasks: CzM worse/equal/better than OMACS in "
             f"{cases[0]}/{cases[1]}/{cases[2]} runs; mean completion OMACS "
             f"{rows[-3][2]:.1f}, CzM {rows[-2][2]:.1f}, perfect {rows[-1][2]:.1f}")
        rows.append((n, "cases", *cases))
    mhash = model_hash(model_path().parent / "retrieval.gmods")
    head = [f"# command: {command}", f"# seed: {seed}",
            f"# gmodsctl: {__version__}", f"# model sha256: {mhash}",
            f"# omacs: {omacs}",
            f"# setup: {setup.described}",
            "tasks,allocator,mean_completion,sd,runs"]
    body = [f"{r[0]},{r[1]},{r[2]:.6f},{r[3]:.6f},{r[4]}" for r in rows if r[1] != "cases"]
    atomic_write(d / "retrieval.csv", "\n".join(head + body) + "\n")
    cases_lines = ["tasks,czm_worse,czm_equal,czm_better"] + \
        [f"{r[0]},{r[2]},{r[3]},{r[4]}" for r in rows if r[1] == "cases"]
    atomic_write(d / "retrieval-cases.csv", "\n".join(head[:6] + cases_lines) + "\n")
    plot(rows, runs, seed, setup, omacs_phi, d)
    names = ["retrieval.csv", "retrieval-cases.csv", "retrieval.png", "retrieval.svg"]
    manifest = write_manifest(d, "retrieval", command, seed,
                              model_path().parent / "retrieval.gmods",
                              {"runs": runs, "tasks": tasks, "omacs_phi": omacs_phi,
                               "relays": setup.relays, "queueing": setup.queueing,
                               "ties": setup.ties,
                               **({"semantics": setup.semantics}
                                  if setup.semantics != "corrected" else {})},
                              [d / n for n in names])
    return [*(d / n for n in names), manifest]


def plot(rows: list[tuple[Any, ...]], runs: int, seed: int, setup: RetrievalSetup,
         omacs_phi: str, d: Path) -> None:
    """Figs. 4.13 (cases) and 4.14/4.15 (completion time), with what they show."""

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f, ax = plt.subplots(1, 2, figsize=(10, 3.8), dpi=110)
    cs = [r for r in rows if r[1] == "cases"]
    xs = [r[0] for r in cs]
    ax[0].bar([x - 1.2 for x in xs], [r[2] for r in cs], width=1.2, label="CzM worse")
    ax[0].bar(xs, [r[3] for r in cs], width=1.2, label="equal")
    ax[0].bar([x + 1.2 for x in xs], [r[4] for r in cs], width=1.2, label="CzM better")
    ax[0].set_title("cases (Fig. 4.13)", fontsize=10)
    ax[0].set_xlabel("retrieval tasks")
    ax[0].legend(fontsize=8)
    for k in ("omacs", "czm", "perfect"):
        series = [r for r in rows if r[1] == k]
        ys = [r[2] for r in series]
        sds = [r[3] for r in series]
        ax[1].plot(xs, ys, label=k)
        ax[1].fill_between(xs, [y - s for y, s in zip(ys, sds, strict=True)],
                           [y + s for y, s in zip(ys, sds, strict=True)], alpha=0.15)
    ax[1].set_title("completion time ± 1 s.d. (Figs. 4.14, 4.15)", fontsize=10)
    ax[1].set_xlabel("retrieval tasks")
    ax[1].legend(fontsize=8)
    f.text(0.01, -0.04, f"{runs} runs per point (seed {seed}); left: runs in which CzM is "
           "worse, equal, better than OMACS; right: mean completion time, bands ± 1 "
           f"standard deviation; setup: {setup.described}, Φ {omacs_phi}", fontsize=7,
           va="top")
    for ext in ("png", "svg"):
        save_figure(f, d / f"retrieval.{ext}")
    plt.close(f)
