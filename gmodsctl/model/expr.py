"""The one expression language (goodness and PMF bodies, Defs. 4.1 and 4.12).

One AST, several evaluators (scalar, numpy, z3). Expressions are pure and total:
nothing here can run Python code from a model file.
"""

from __future__ import annotations

from gmodsctl._dataclass import dataclass
from gmodsctl.model.span import Span, span_field


@dataclass(frozen=True, slots=True)
class Num:
    """A number literal."""

    value: float
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Str:
    """A string literal."""

    value: str
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Ref:
    """A dotted name: ``agent.fatigue``, ``goal.type``, ``a.goal.type``, ``role.c``,
    a let-bound name, or the name of a PMF the role uses."""

    path: tuple[str, ...]
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Index:
    """Table lookup ``t[e]``."""

    table: str
    key: Expr
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Default:
    """``e ? d``: ``d`` when ``e`` reads a key that its goal or its table lacks."""

    expr: Expr
    default: Expr
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Neg:
    """Unary minus."""

    operand: Expr
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Not:
    """Logical negation."""

    operand: Expr
    span: Span = span_field()


BINARY_OPS = ("=>", "or", "and", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/")


@dataclass(frozen=True, slots=True)
class Binary:
    """``left op right`` (``BINARY_OPS``)."""

    op: str
    left: Expr
    right: Expr
    span: Span = span_field()


FUNCTIONS = {"min": (1, None), "max": (1, None), "abs": (1, 1), "sqrt": (1, 1),
             "pow": (2, 2), "num": (1, 1)}
"""Built-in functions and their (min, max) arity; ``None`` means variadic."""


@dataclass(frozen=True, slots=True)
class Call:
    """A built-in function or a PMF applied to arguments (Def. 4.8)."""

    fn: str
    args: tuple[Expr, ...]
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class If:
    """``if cond then a else b``."""

    cond: Expr
    then: Expr
    orelse: Expr
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Let:
    """``let x = e, ... in body``: local names."""

    bindings: tuple[tuple[str, Expr], ...]
    body: Expr
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Sum:
    """``sum(a in assignments: e)`` over the agent's relevant assignments (Def. 4.1)."""

    var: str
    collection: str
    body: Expr
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Count:
    """``count(NAME)``: the agent's relevant assignments in goodness; the live instances
    of a spec goal in a property."""

    collection: str
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class CountOf:
    """``count(e)`` in a property: how many instances satisfy ``Spec is STATE`` (or
    agents are in ``assigned(g)``)."""

    operand: Expr
    span: Span = span_field()


STATES = ("triggered", "active", "achieved", "failed", "obviated", "removed", "live", "final")
"""What ``x is STATE`` may name: an instance state (Def. 3.3, §3.2.2), or ``live``
(triggered or active) and ``final`` (any of the other four)."""


@dataclass(frozen=True, slots=True)
class Is:
    """``x is STATE`` (properties): an instance, or some instance of a spec goal, is in
    the state."""

    subject: Expr
    state: str
    span: Span = span_field()
    state_span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Quant:
    """``forall|exists a, b in D: body`` (properties) over the instances of the spec goal
    D, or ``goals`` (every instance) or ``leaves`` (instances of leaf spec goals), final
    ones included. Each variable ranges over the whole domain (write ``a != b`` for two
    different instances)."""

    kind: str
    vars: tuple[str, ...]
    domain: str
    body: Expr
    span: Span = span_field()
    domain_span: Span = span_field()


Expr = (Num | Str | Ref | Index | Default | Neg | Not | Binary | Call | If | Let | Sum | Count
        | CountOf | Is | Quant)


def children(e: Expr) -> tuple[Expr, ...]:
    """Direct sub-expressions, for generic walks."""
    match e:
        case Index(key=k):
            return (k,)
        case Default(expr=x, default=d):
            return (x, d)
        case Neg(operand=o) | Not(operand=o):
            return (o,)
        case Binary(left=left, right=right):
            return (left, right)
        case Call(args=args):
            return args
        case If(cond=c, then=t, orelse=o):
            return (c, t, o)
        case Let(bindings=bs, body=b):
            return (*(v for _, v in bs), b)
        case Sum(body=b) | Quant(body=b):
            return (b,)
        case CountOf(operand=o) | Is(subject=o):
            return (o,)
    return ()


def walk(e: Expr) -> list[Expr]:
    """Every node, pre-order, without recursion (expressions may be deep)."""
    out: list[Expr] = []
    stack = [e]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(reversed(children(node)))
    return out

