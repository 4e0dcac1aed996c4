"""Static checks of properties (docs/properties.md): names in scope, types, and the forms
a property may use. ``verify`` checks only properties that pass these."""

from __future__ import annotations

from collections.abc import Iterator

from gmodsctl.check.rules import diag
from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.model.suggest import did_you_mean
from gmodsctl.report.diagnostics import Diagnostic

BOOL, NUM, VALUE, INST, SPEC, AGENTS, BAD = (
    "boolean", "number", "parameter value", "instance", "spec goal", "set of agents", "?")

DOMAINS = ("goals", "leaves")
PROPERTY_FUNCTIONS = {"parent": INST, "assigned": AGENTS, "capable": BOOL}
EXPECTS = ("violated",)
MAX_BOUND = 4
"""At most this many variables bound at once (listed or nested): a quantifier ranges over
every instance, so k variables cost n^k evaluations per state."""


class PropChecker:
    def __init__(self, m: Model, p: Property) -> None:
        self.m = m
        self.p = p
        self.out: list[Diagnostic] = []
        self.where = f"property '{p.name}'"

    def scope(self, msg: str, x: E.Expr, hint: str | None = None) -> None:
        self.out.append(diag("property-scope", f"{self.where}: {msg}", x.span, hint))

    def type_err(self, msg: str, x: E.Expr, hint: str | None = None) -> None:
        self.out.append(diag("property-type", f"{self.where}: {msg}", x.span, hint))

    def run(self) -> list[Diagnostic]:
        p = self.p
        if p.expected is not None and p.expected not in EXPECTS:
            self.out.append(diag("property-scope", f"{self.where}: @expect(\"{p.expected}\") "
                                 f"is not an outcome; write @expect(\"violated\")", p.span))
        if p.assuming:
            lemmas = {q.name for q in self.m.properties if q.lemma}
            for name in p.assuming:
                if name not in lemmas:
                    self.out.append(diag(
                        "property-scope", f"{self.where}: assuming '{name}', which is not "
                        f"a lemma of the model{did_you_mean(name, lemmas)}", p.span,
                        "declare it: lemma NAME : always ..."))
        if p.kind == "robust":
            if p.lose_capability is not None and \
                    p.lose_capability not in self.m.capability_names:
                self.out.append(diag(
                    "property-scope", f"{self.where}: unknown capability "
                    f"'{p.lose_capability}'"
                    f"{did_you_mean(p.lose_capability, self.m.capability_names)}",
                    p.detail_span))
            return self.out
        assert p.body is not None
        deepest = _bound_depth(p.body)
        if deepest > MAX_BOUND:
            self.out.append(diag("limit", f"{self.where} binds {deepest} variables at once; "
                                 f"the limit is {MAX_BOUND} (each ranges over every instance)",
                                 p.detail_span, "split it into several properties"))
            return self.out
        if p.kind == "leadsto":
            body = p.body
            env: dict[str, str | None] = {}
            if isinstance(body, E.Quant):
                if body.domain not in self.m.goal_index:
                    self.scope(f"unknown spec goal '{body.domain}' (leads to quantifies "
                               f"over the instances of one goal)"
                               f"{did_you_mean(body.domain, self.m.goal_index)}", body)
                    return self.out
                env = {v: body.domain for v in body.vars}
                body = body.body
            assert isinstance(body, E.Binary)
            self.expect(body.left, BOOL, env)
            self.expect(body.right, BOOL, env)
            return self.out
        self.expect(p.body, BOOL, {})
        return self.out

    def expect(self, x: E.Expr, want: str, env: dict[str, str | None]) -> str:
        got = self.infer(x, env)
        if got not in (want, BAD):
            self.type_err(f"expected a {want}, found a {got}", x)
        return got

    def infer(self, x: E.Expr, env: dict[str, str | None]) -> str:
        """``env`` maps bound variables to their spec goal (None: goals or leaves)."""
        m = self.m
        match x:
            case E.Num():
                return NUM
            case E.Str():
                return VALUE
            case E.Ref(path=(name,)):
                if name in env:
                    return INST
                if name in m.goal_index:
                    return SPEC
                self.scope(f"unknown name '{name}'"
                           f"{did_you_mean(name, [*env, *m.goal_index])}", x,
                           "bind it with forall/exists, or name a spec goal")
                return BAD
            case E.Ref(path=(name, key)):
                if name not in env:
                    self.scope(f"'{name}.{key}': '{name}' is not a bound variable", x,
                               "read keys of a variable bound by forall/exists")
                    return BAD
                self.key(x, env[name], key)
                return self.key_kind(env[name], key)
            case E.Ref():
                self.scope(f"'{'.'.join(x.path)}' is not a property expression", x,
                           "a property reads VAR or VAR.KEY")
                return BAD
            case E.Is(subject=s, state=st):
                if st not in E.STATES:
                    self.scope(f"unknown state '{st}'{did_you_mean(st, E.STATES)}", x,
                               f"states are {', '.join(E.STATES)}")
                t = self.infer(s, env)
                if t not in (INST, SPEC, BAD):
                    self.type_err(f"'is' needs an instance or a spec goal, found a {t}", s)
                return BOOL
            case E.Count(collection=c):
                if c not in m.goal_index:
                    self.scope(f"count({c}): '{c}' is not a spec goal"
                               f"{did_you_mean(c, m.goal_index)}", x)
                return NUM
            case E.CountOf(operand=o):
                if isinstance(o, E.Is) and isinstance(o.subject, E.Ref) and \
                        len(o.subject.path) == 1 and o.subject.path[0] not in env:
                    self.infer(o, env)
                    return NUM
                t = self.infer(o, env)
                if t not in (AGENTS, BAD):
                    self.type_err(f"count(...) counts 'Spec is STATE' or assigned(g), "
                                  f"found a {t}", o)
                return NUM
            case E.Call(fn=fn, args=args):
                if fn not in PROPERTY_FUNCTIONS:
                    self.scope(f"unknown function '{fn}' in a property"
                               f"{did_you_mean(fn, PROPERTY_FUNCTIONS)}", x,
                               f"properties use {', '.join(PROPERTY_FUNCTIONS)}")
                    return BAD
                if len(args) != 1:
                    self.type_err(f"{fn} takes 1 argument, got {len(args)}", x)
                    return PROPERTY_FUNCTIONS[fn]
                self.expect(args[0], INST, env)
                return PROPERTY_FUNCTIONS[fn]
            case E.Not(operand=o):
                self.expect(o, BOOL, env)
                return BOOL
            case E.Neg(operand=o):
                self.expect(o, NUM, env)
                return NUM
            case E.If(cond=c, then=t, orelse=o):
                self.expect(c, BOOL, env)
                t1, t2 = self.infer(t, env), self.infer(o, env)
                if BAD not in (t1, t2) and t1 != t2:
                    self.type_err(f"the branches of 'if' are a {t1} and a {t2}", x)
                return t1
            case E.Quant(vars=names, domain=d, body=b):
                spec: str | None = None
                if d in m.goal_index:
                    spec = d
                elif d not in DOMAINS:
                    self.out.append(diag(
                        "property-scope", f"{self.where}: '{d}' is not a spec goal, "
                        f"'goals' or 'leaves'{did_you_mean(d, [*m.goal_index, *DOMAINS])}",
                        x.domain_span))
                if len(set(names)) != len(names):
                    self.scope("a variable is bound twice", x)
                inner = dict(env)
                for n in names:
                    if n in m.goal_index:
                        self.scope(f"variable '{n}' hides the spec goal '{n}'", x,
                                   "choose a lower-case variable name")
                    inner[n] = spec
                self.expect(b, BOOL, inner)
                return BOOL
            case E.Binary(op=op, left=a, right=b):
                return self.binary(x, op, a, b, env)
        self.scope(f"{_form(x)} is not available in a property", x,
                   "properties use and/or/not/=>, comparisons, is, count, forall/exists, "
                   "parent, assigned, capable")
        return BAD

    def key_kind(self, spec: str | None, key: str) -> str:
        """A typed key reads as a number or truth value (issue 26), a string key as a
        value; over `goals`/`leaves`, typed only when every goal types it alike."""
        pool = [self.m.goal_index[spec]] if spec is not None else list(self.m.goals)
        types = {p.type for g in pool for p in g.params if p.name == key}
        if types and types <= {"number", "int"}:
            return NUM
        if types == {"bool"}:
            return BOOL
        return VALUE

    def key(self, x: E.Expr, spec: str | None, key: str) -> None:
        m = self.m
        pool = [m.goal_index[spec]] if spec is not None else list(m.goals)
        if not any(key in g.keys for g in pool):
            keys = sorted({k for g in pool for k in g.keys})
            self.scope(f"no goal {'' if spec is None else f'{spec!r} '}has the key "
                       f"'{key}'{did_you_mean(key, keys)}", x)

    def binary(self, x: E.Expr, op: str, a: E.Expr, b: E.Expr,
               env: dict[str, str | None]) -> str:
        if op in ("and", "or", "=>"):
            self.expect(a, BOOL, env)
            self.expect(b, BOOL, env)
            return BOOL
        t1, t2 = self.infer(a, env), self.infer(b, env)
        if op in ("==", "!="):
            if BAD not in (t1, t2) and t1 != t2:
                self.type_err(f"'{op}' compares a {t1} with a {t2}", x,
                              "parameter values are strings: write \"3\" for the value 3"
                              if {t1, t2} == {VALUE, NUM} else None)
            if SPEC in (t1, t2) or AGENTS in (t1, t2):
                self.type_err(f"'{op}' cannot compare a {SPEC if SPEC in (t1, t2) else AGENTS}",
                              x, "compare instances bound by forall/exists")
            return BOOL
        for t, side in ((t1, a), (t2, b)):
            if t not in (NUM, BAD):
                self.type_err(f"'{op}' needs numbers, found a {t}", side,
                              "parameter values compare only with == and !="
                              if t == VALUE else None)
        return BOOL if op in ("<", "<=", ">", ">=") else NUM


def _bound_depth(body: E.Expr) -> int:
    """The most variables bound at once anywhere in the body (iterative)."""
    best = 0
    stack: list[tuple[E.Expr, int]] = [(body, 0)]
    while stack:
        node, n = stack.pop()
        if isinstance(node, E.Quant):
            n += len(node.vars)
            best = max(best, n)
        stack.extend((c, n) for c in E.children(node))
    return best


def _form(x: E.Expr) -> str:
    return {E.Let: "'let'", E.Sum: "'sum'", E.Index: "a table lookup",
            E.Default: "'?'"}.get(type(x), type(x).__name__)


def check_properties(m: Model) -> Iterator[Diagnostic]:
    seen: dict[str, Property] = {}
    for p in m.properties:
        if p.name in seen:
            yield diag("duplicate", f"property '{p.name}' is declared twice (first at line "
                       f"{seen[p.name].span.line})", p.name_span)
            continue
        seen[p.name] = p
        yield from PropChecker(m, p).run()


__all__ = ["check_properties"]
