"""The bounded property search at depth 8 (issue 23 targets: depth 8 on every shipped spec
within the default budget, 60 s; recon <= 60 s on 2 cores), in one process and, with
--dask, on a local 2-worker dask cluster (the answers must be identical).

Run: python benchmarks/search_depth.py [depth] [--dask]
The window proofs are off here: this measures the search itself (with them, a PROVED
property's search only cross-checks for 1 s).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from gmodsctl.parse import parse_model_file
from gmodsctl.semantics.readings import CORRECTED
from verifier.props import PropertySearch

ROOT = Path(__file__).resolve().parent.parent
BUDGET_S = 60.0      # verify's default --bmc-budget, the property search's budget


def run(m: Any, p: Any, depth: int, scheduler: Any, symmetry: bool = True) -> Any:
    s = PropertySearch(m, CORRECTED, p, depth, max_states=5_000_000, budget_s=BUDGET_S,
                       windows=False)
    s.symmetry = symmetry
    explorer = None
    if scheduler is not None:
        from verifier.distributed import ClusterExplorer

        s.explorer = explorer = ClusterExplorer(scheduler)
    t0 = time.perf_counter()
    r = s.run()
    if explorer is not None:
        explorer.close()
    return r, time.perf_counter() - t0


def main(depth: int, use_dask: bool) -> None:
    cluster = None
    if use_dask:
        from dask.distributed import LocalCluster

        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,  # type: ignore[no-untyped-call]
                               dashboard_address=":0")
    print(f"depth {depth}, budget {BUDGET_S:g} s per property")
    print(f"{'spec':<10} {'property':<24} {'verdict':<12} {'states':>8} {'depth':>5} "
          f"{'one process':>11}" + (f" {'dask x2':>8} same" if use_dask else ""))
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model_file(path)
        for p in m.properties:
            if p.kind not in ("always", "never", "possible"):
                continue
            r, secs = run(m, p, depth, None)
            line = (f"{path.stem:<10} {p.name:<24} {r.verdict.value:<12} {r.states:>8,} "
                    f"{r.complete_depth:>5} {secs:>10.1f}s")
            if cluster is not None:
                r2, secs2 = run(m, p, depth, cluster)
                same = (r2.verdict, r2.states, r2.complete_depth, r2.ops) == \
                    (r.verdict, r.states, r.complete_depth, r.ops)
                timed = any(n.startswith("stopped at") or "agrees" in n
                            for n in (*r.notes, *r2.notes))
                line += f" {secs2:>7.1f}s " + ("yes" if same else
                                               "n/a (a time budget stopped it)" if timed
                                               else "NO")
            print(line + ("   OVER BUDGET" if secs > BUDGET_S else ""), flush=True)
    if cluster is not None:
        cluster.close()  # type: ignore[no-untyped-call]


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 8, "--dask" in sys.argv)
