"""The console entry point, ``gmodsctl``: the command line, with the cyclic garbage
collector off while it starts (issue 24, target 2).

A start allocates what lives as long as the process: modules, classes, functions, the
click commands. CPython's collector still runs over them as they are made - about 40
collections, 5-7 ms of a 65-70 ms start-only `run` (benchmarks/startup.py) - and frees
nothing. So collection is off from here until the command to run has been imported
(`gmodsctl.cli.resume_collection`); then what the start made is frozen (`gc.freeze`:
kept out of every later collection, as it would never be freed) and the collector is on
again for the command's own work. In-process callers of `gmodsctl.cli.main` (tests,
library users) are not affected: only this entry point turns collection off.
"""

from __future__ import annotations

import gc


def main() -> None:
    gc.disable()
    from gmodsctl import cli

    cli.COLLECTION_PAUSED = True
    cli.main()
