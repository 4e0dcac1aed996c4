"""Running an experiment like a real experiment tool: units of work with their own seeds
(results do not depend on the number of workers), local processes by default or a Dask
cluster (``--scheduler``), partial results kept per paper count (``--resume``; nothing is
lost on Ctrl-C), atomic CSV and plots, provenance in every output."""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from gmodsctl._dataclass import dataclass

Unit = tuple[Any, ...]
Result = dict[str, tuple[int, float, float]]


@dataclass
class Provenance:
    command: str
    seed: int
    version: str
    model_hash: str
    config: dict[str, Any]

    def lines(self) -> list[str]:
        return [f"# command: {self.command}", f"# seed: {self.seed}",
                f"# gmodsctl: {self.version}", f"# model sha256: {self.model_hash}",
                f"# config: {json.dumps(self.config, sort_keys=True)}"]

    def fingerprint(self) -> str:
        return json.dumps({"seed": self.seed, "model": self.model_hash, **self.config},
                          sort_keys=True)


def atomic_write(path: Path, data: bytes | str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    if isinstance(data, str):
        tmp.write_text(data, encoding="utf-8")
    else:
        tmp.write_bytes(data)
    os.replace(tmp, path)


def write_manifest(out: Path, experiment: str, command: str, seed: int | None,
                   model: Path, parameters: dict[str, object], files: list[Path]) -> Path:
    """``manifest.json`` beside an experiment's results: what ran, on which model (by
    hash), with which parameters, and what it wrote - each file with its sha256
    (docs/schemas/experiment-manifest.schema.json). No clock time: the same command and
    seed give the same manifest byte for byte."""
    import hashlib
    import json

    from gmodsctl import __version__

    digest = hashlib.sha256(model.read_bytes()).hexdigest()
    doc = {"version": 1, "experiment": experiment, "command": command, "seed": seed,
           "gmodsctl": __version__, "model": {"name": model.name, "sha256": digest},
           "parameters": parameters,
           "outputs": [{"file": f.name, "sha256": hashlib.sha256(f.read_bytes()).hexdigest()}
                       for f in sorted(files, key=lambda p: p.name) if f.is_file()]}
    path = out / "manifest.json"
    atomic_write(path, json.dumps(doc, indent=2, sort_keys=False) + "\n")
    return path


class Progress:
    """A rich progress bar on a terminal; quiet, line-oriented progress in CI and logs."""

    def __init__(self, total: int, label: str, echo: Callable[[str], None]) -> None:
        self.total, self.label, self.echo = total, label, echo
        self.done = 0
        self.bar: Any = None
        if sys.stdout is not None and sys.stdout.isatty() and not os.environ.get("CI"):
            from rich.progress import Progress as RichProgress

            self.bar = RichProgress(transient=True)
            self.bar.start()
            self.task = self.bar.add_task(label, total=total)
        self.last_line = 0.0

    def advance(self, what: str) -> None:
        self.done += 1
        if self.bar is not None:
            self.bar.update(self.task, advance=1, description=f"{self.label} {what}")
        elif time.monotonic() - self.last_line > 5 or self.done == self.total:
            self.last_line = time.monotonic()
            self.echo(f"{self.label}: {self.done}/{self.total} ({what})")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def run_units(fn: Callable[..., Result], units: list[Unit], workers: int | None,
              scheduler: str | None, on_result: Callable[[Unit, Result], None]) -> None:
    """Run ``fn(*unit)`` for every unit: in this process (workers == 1), local processes,
    or a Dask cluster. Results arrive in any order; callers aggregate deterministically."""
    if not units:
        return
    if scheduler is not None:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed

        client = Client(scheduler)  # type: ignore[no-untyped-call]
        try:
            futures = {client.submit(fn, *u, pure=False): u for u in units}
            for fut in dask_completed(list(futures)):  # type: ignore[no-untyped-call]
                on_result(futures[fut], fut.result())
        finally:
            client.close()  # type: ignore[no-untyped-call]
        return
    if workers == 1:
        for u in units:
            on_result(u, fn(*u))
        return
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
        futs = {pool.submit(fn, *u): u for u in units}
        try:
            for fut in as_completed(futs):
                on_result(futs[fut], fut.result())
        except KeyboardInterrupt:
            for f in futs:
                f.cancel()
            raise


def combine(parts: Iterable[tuple[int, Result]]) -> Result:
    """Sum (count, sum, sum of squares) over chunks, in chunk order (byte-identical)."""
    out: dict[str, list[float]] = {}
    for _, res in sorted(parts, key=lambda x: x[0]):
        for k, (n, s, ss) in res.items():
            acc = out.setdefault(k, [0, 0.0, 0.0])
            acc[0] += n
            acc[1] += s
            acc[2] += ss
    return {k: (int(v[0]), v[1], v[2]) for k, v in out.items()}


def summary(n: int, s: float, ss: float) -> tuple[float, float, float]:
    """Mean and a 95 % confidence interval (normal approximation)."""
    mean = s / n
    var = max(ss / n - mean * mean, 0.0) * (n / (n - 1) if n > 1 else 0.0)
    half = 1.96 * math.sqrt(var / n) if n > 0 else 0.0
    return mean, mean - half, mean + half
