"""Traces: the operations of a run (§5.1's organization control) as a small language."""
