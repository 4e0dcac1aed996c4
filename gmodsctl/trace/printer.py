"""The canonical text of trace operations: counterexamples and witnesses are written
with it, and ``parse_trace`` reads them back (round-trip tested). An operation's text is
its own (:meth:`~gmodsctl.trace.ops.Step.render`); this adds the expectations the tools
write."""

from __future__ import annotations

from gmodsctl.trace import ops as T


def op_text(op: T.Op) -> str:
    if isinstance(op, T.Step):
        return op.render()
    match op:
        case T.Expect(kind="property", subject=s):
            return f"expect property {s}"
        case T.Expect(kind="constraints"):
            return "expect constraints hold"
    raise ValueError(f"no text for {op!r}")
