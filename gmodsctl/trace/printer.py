"""The canonical text of trace operations: counterexamples and witnesses are written
with it, and ``parse_trace`` reads them back (round-trip tested)."""

from __future__ import annotations

import json

from gmodsctl.trace import ops as T


def _value(v: str) -> str:
    return json.dumps(v, ensure_ascii=False)


def _kvs(v: tuple[tuple[str, str], ...]) -> str:
    return ", ".join(f"{k}={_value(x)}" for k, x in v)


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(float(x))


def op_text(op: T.Op) -> str:
    match op:
        case T.Start(values=v):
            return f"start {_kvs(v)}".rstrip()
        case T.Event(name=n, values=v, by=b):
            return f"event {n}({_kvs(v)}) by {b}" if v else f"event {n} by {b}"
        case T.Create(spec=sp, values=v, under=u):
            return f"create {sp}({_kvs(v)}) under {u}" if v else f"create {sp} under {u}"
        case T.Modify(goal=g, values=v):
            return f"modify {g} {_kvs(v)}"
        case T.Achieve(goal=g):
            return f"achieve {g}"
        case T.Fail(goal=g):
            return f"fail {g}"
        case T.Remove(goal=g):
            return f"remove {g}"
        case T.Assign(agent=a, goal=g, role=r):
            return f"assign {a} to {g}" + (f" as {r}" if r else "")
        case T.Unassign(agent=a, goal=g):
            return f"unassign {a} from {g}"
        case T.RemoveAgent(name=n):
            return f"remove agent {n}"
        case T.SetValue(agent=a, kind=k, key=key, value=v):
            return f"set {a} {k} {key} = {_num(v)}"
        case T.Reorganize(algorithm=alg):
            return f"reorganize with {alg}" if alg else "reorganize off"
        case T.Allocate(algorithm=alg, seed=seed):
            return f"allocate with {alg}" + (f" seed {seed}" if seed is not None else "")
        case T.Expect(kind="property", subject=s):
            return f"expect property {s}"
        case T.Expect(kind="constraints"):
            return "expect constraints hold"
    raise ValueError(f"no text for {op!r}")
