"""The z3 encoding. ``z3api`` is the only module in the project that imports z3; the rest
of ``verifier`` speaks goal-model terms (windows, obligations, traces)."""
