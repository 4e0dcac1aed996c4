"""The search reassignment demonstration of §5.3.1.1: thirty equal rooms along a corridor
(fifteen a side), three agents starting at one end, one of them at half speed, ten rooms
each; without and with the supervisor's reassignment when the fast agents go idle.

The thesis reports 2590 turns without and 1681 with the intervention but not its costs;
ours (documented in docs/experiments.md): a step between neighbouring rooms costs
``move`` turns, searching a room ``search`` turns, and the slow agent needs ``slow``
times as long for both. ``deal``: ``blocks`` - rooms dealt in corridor order (agent1 the
nearest ten, agent3 the farthest); ``interleaved`` - dealt round robin along the corridor
(L1 agent3, R1 agent2, L2 agent1, R2 agent3, ...), which reproduces the thesis's
intermediate states for any costs (docs/experiments.md). An agent visits its rooms in
corridor order."""

from __future__ import annotations

from dataclasses import field
from pathlib import Path

from gmodsctl._dataclass import dataclass
from gmodsctl.experiments.figures import save_figure

ROOMS_PER_SIDE = 15
AGENTS = ("agent1", "agent2", "agent3")


@dataclass
class Params:
    move: int = 10
    search: int = 60
    slow: int = 2
    slow_agent: str = "agent3"
    deal: str = "blocks"


@dataclass
class Timeline:
    finish: dict[str, int]                              # agent -> turn it finished
    searched: list[tuple[int, str, str]]                # (turn done, agent, room)
    reassigned: list[tuple[int, str, str, str]] = field(default_factory=list)
    """(turn, room, from agent, to agent)"""

    @property
    def turns(self) -> int:
        return max(self.finish.values())


def rooms() -> list[tuple[str, int]]:
    """(name, position): L1, R1, L2, R2, ... along the corridor."""
    out = []
    for i in range(1, ROOMS_PER_SIDE + 1):
        out += [(f"L{i}", i), (f"R{i}", i)]
    return out


def initial(params: Params) -> dict[str, list[tuple[str, int]]]:
    rs = rooms()
    if params.deal == "interleaved":  # round robin, agent3 first: L1 agent3, R1 agent2, ...
        order = list(reversed(AGENTS))
        return {a: rs[order.index(a)::len(AGENTS)] for a in AGENTS}
    per = len(rs) // len(AGENTS)
    return {a: rs[i * per:(i + 1) * per] for i, a in enumerate(AGENTS)}


@dataclass(frozen=True)
class Milestones:
    """The states Figs. 5.17-5.20 show: the slow agent's rooms done when the fast ones
    have done five (Fig. 5.17: the thesis 2), its rooms left when they go idle (Fig.
    5.18: 5), what it keeps after the reassignment (Fig. 5.19: 1) and the final split
    (Fig. 5.20: 12 / 12 / 6)."""

    slow_done_at_half: int
    slow_left_when_idle: int
    slow_kept: int
    final: tuple[int, ...]


def milestones(without: Timeline, with_: Timeline, params: Params) -> Milestones:
    fast = [a for a in AGENTS if a != params.slow_agent]
    fifth = max(sorted(t for t, a, _ in without.searched if a == x)[4] for x in fast)
    done_half = sum(1 for t, a, _ in without.searched if a == params.slow_agent and t <= fifth)
    idle = max(without.finish[x] for x in fast)
    done_idle = sum(1 for t, a, _ in without.searched if a == params.slow_agent and t <= idle)
    total = sum(1 for _, a, _ in without.searched if a == params.slow_agent)
    final = tuple(sum(1 for _, a, _ in with_.searched if a == x) for x in AGENTS)
    moved = sum(1 for _, _, frm, _ in with_.reassigned if frm == params.slow_agent)
    left = total - done_idle
    return Milestones(done_half, left, left - moved, final)


def simulate(params: Params, supervise: bool) -> Timeline:
    plan = {a: list(rs) for a, rs in initial(params).items()}
    pos = {a: 0 for a in AGENTS}
    clock = {a: 0 for a in AGENTS}
    searched: list[tuple[int, str, str]] = []
    reassigned: list[tuple[int, str, str, str]] = []
    factor = {a: params.slow if a == params.slow_agent else 1 for a in AGENTS}
    intervened = False
    while any(plan.values()):
        # the agent whose next room finishes first moves on (discrete events)
        nxt = {}
        for a in AGENTS:
            if plan[a]:
                room, p = plan[a][0]
                nxt[a] = clock[a] + factor[a] * (abs(p - pos[a]) * params.move + params.search)
        a = min(nxt, key=lambda x: (nxt[x], x))
        room, p = plan[a].pop(0)
        clock[a], pos[a] = nxt[a], p
        searched.append((clock[a], a, room))
        fast = [x for x in AGENTS if x != params.slow_agent]
        if supervise and not intervened and all(not plan[x] for x in fast):
            intervened = True
            left = plan[params.slow_agent]
            keep = max(len(left) - 2 * len(fast), 1) if len(left) > 1 else len(left)
            give = left[keep:] if keep < len(left) else []
            plan[params.slow_agent] = left[:keep]
            now = max(clock[x] for x in fast)
            for i, r in enumerate(give):
                to = fast[i % len(fast)]
                plan[to].append(r)
                reassigned.append((now, r[0], params.slow_agent, to))
            for x in fast:
                clock[x] = max(clock[x], now)
                plan[x].sort(key=lambda r: r[1])
    return Timeline({a: clock[a] for a in AGENTS}, searched, reassigned)


def trace_text(t: Timeline, model_line: str, params: Params | None = None) -> str:
    """The run as a trace `gmodsctl run` replays: rooms created, dealt out, searched in
    the order the simulation finished them, with the supervisor's reassignments."""
    deal = {a: [r for r, _ in rs] for a, rs in initial(params or Params()).items()}
    lines = ["// section 5.3.1.1, generated by `gmodsctl experiment search`",
             f'model "{model_line}"', "start", "assign supervisor to Coordinate[1]"]
    ids = {}
    for n, (r, _) in enumerate(rooms(), start=1):
        lines.append(f'event search(room="{r}") by Coordinate[1]')
        ids[r] = f"SearchRoom[{n}]"
    for a, rs in deal.items():
        lines += [f"assign {a} to {ids[r]}" for r in rs]
    pending = sorted(t.reassigned)
    for turn, agent, room in t.searched:
        while pending and pending[0][0] <= turn:
            _, r, frm, to = pending.pop(0)
            lines.append(f"// turn {_}: the supervisor moves {r} from {frm} to {to}")
            lines += [f"unassign {frm} from {ids[r]}", f"assign {to} to {ids[r]}",
                      f"expect {ids[r]} assigned to {to}"]
        lines.append(f"achieve {ids[room]}   // turn {turn}, {agent}")
    lines += ["expect count SearchRoom == 0", "expect constraints hold"]
    return "\n".join(lines) + "\n"


def plot(without: Timeline, with_: Timeline, path_png: str, path_svg: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f, axes = plt.subplots(1, 2, figsize=(10, 3.8), dpi=110, sharey=True)
    for ax, t, title in ((axes[0], without, f"without intervention: {without.turns} turns"),
                         (axes[1], with_, f"with reassignment: {with_.turns} turns")):
        for a in AGENTS:
            turns = [0] + [x[0] for x in t.searched if x[1] == a]
            ax.step(turns, range(len(turns)), where="post", label=a)
        for turn, *_ in t.reassigned:
            ax.axvline(turn, color="grey", linestyle=":", linewidth=0.8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("turn")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("rooms searched")
    axes[1].legend(fontsize=8)
    save_figure(f, Path(path_png))
    save_figure(f, Path(path_svg))
    plt.close(f)
