"""The retrieval task's progress model (§4.5.1, Eq. 4.27) and one task simulated to
completion, with fatigue growing by Eq. 4.25 as the agent works."""

from __future__ import annotations

from gmodsctl._dataclass import dataclass


def progress(distance: float, ability: float, fatigue: float, workload: float) -> float:
    """Eq. 4.27: the share of a retrieval task done in one time unit."""
    ect = distance + distance * (1 - ability) + distance * fatigue + \
        distance * max(workload - 1, 0)
    return 1 / ect


@dataclass
class TaskRun:
    steps: list[float]        # progress made in each time unit
    fatigue: float            # the agent's fatigue when the task is done
    time_units: int


def simulate_task(distance: float, ability: float, fatigue: float = 0.0,
                  workload: float = 0.0, fatigue_rate: float = 0.03,
                  human: bool = True) -> TaskRun:
    """Work one retrieval task to completion: each unit adds progress (Eq. 4.27, capped at
    what is left), and a human's fatigue grows by progress x distance x 3 % (Eq. 4.25)."""
    done = 0.0
    steps = []
    while done < 1 - 1e-12:
        step = min(progress(distance, ability, fatigue, workload), 1 - done)
        steps.append(step)
        done += step
        if human:
            fatigue += step * distance * fatigue_rate
    return TaskRun(steps, fatigue, len(steps))
