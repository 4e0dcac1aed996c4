"""gmodsctl: goal models of adaptive multiagent organizations (GMoDS + goal modification, CzM).

Pipeline: parse -> model -> (check | verify | run | allocate) -> report.
"""

__version__ = "0.1.0"
