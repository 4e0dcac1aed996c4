"""Static checks of goodness and PMF expressions: scope, types, keys, table domains.

Each expression is checked in the context that evaluates it: a role's goodness sees
the goals the role achieves; a PMF sees the goals of every role that uses it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.check.incremental import Each, Key, Part, Whole, run_parts
from gmodsctl.check.rules import diag
from gmodsctl.model import Model, Role, SpecGoal
from gmodsctl.model import expr as E
from gmodsctl.report.diagnostics import Diagnostic

NUM, STR, BOOL, ANY = "number", "string", "boolean", "any"


@dataclass
class Scope:
    """The names an expression may read where it stands (a role's goodness, a PMF)."""

    where: str
    goals: list[SpecGoal]
    m: Model
    pmfs: set[str]
    role: Role | None
    roles: list[Role]
    locals: dict[str, str] = field(default_factory=dict)
    sum_vars: set[str] = field(default_factory=set)

    @property
    def assignment_goals(self) -> list[SpecGoal]:
        """The goals an assignment can be for (read only under ``sum``/``count``)."""
        return list(self.m.assignable)


class ExprChecker:
    def __init__(self, m: Model) -> None:
        self.m = m
        self.out: list[Diagnostic] = []

    def err(self, code: str, msg: str, e: E.Expr, hint: str | None = None) -> None:
        self.out.append(diag(code, msg, e.span, hint))

    # ---- entry points -----------------------------------------------------------------
    def role(self, r: Role) -> list[Diagnostic]:
        m = self.m
        goals = [m.goal_index[g] for g in r.achieves if g in m.goal_index]
        scope = Scope(f"goodness of role '{r.name}'", goals, m, set(r.uses), r, [r])
        if r.goodness is not None:
            self.expect(r.goodness, NUM, scope)
        for gain in r.gains:
            if gain.when is not None:
                s = Scope(f"gains of role '{r.name}'", goals, m, set(r.uses), r, [r])
                self.expect(gain.when, BOOL, s)
        return self.out

    def pmfs(self) -> list[Diagnostic]:
        m = self.m
        for p in m.pmfs:
            users = [r for r in m.roles if any(p.name == u or p.name in m.pmf_closure(u)
                                               for u in r.uses)]
            goals = [m.goal_index[g] for r in users for g in r.achieves if g in m.goal_index]
            scope = Scope(f"pmf '{p.name}'", goals, m, set(p.utilizes), None, users)
            self.expect(p.body, NUM, scope)
        return self.out

    def expect(self, e: E.Expr, want: str, scope: Scope, guarded: bool = False) -> str:
        got = self.infer(e, scope, guarded)
        if got not in (want, ANY):
            self.err("expr-type", f"{scope.where}: expected a {want}, found a {got}", e)
        return got

    # ---- inference ----------------------------------------------------------------------
    def infer(self, e: E.Expr, s: Scope, guarded: bool) -> str:
        match e:
            case E.Is() | E.Quant() | E.CountOf() | E.Binary(op="=>"):
                form = {E.Is: "'is'", E.Quant: "forall/exists", E.CountOf: "count(...)"}.get(
                    type(e), "'=>'")
                self.err("expr-type", f"{s.where}: {form} belongs to properties, not to "
                         "goodness or PMF expressions", e,
                         "count(assignments) counts the agent's assignments" if
                         isinstance(e, E.CountOf) else None)
                return ANY
            case E.Num():
                return NUM
            case E.Str():
                return STR
            case E.Ref():
                return self.ref(e, s, guarded)
            case E.Index():
                return self.index(e, s, guarded)
            case E.Default(expr=x, default=d):
                t1 = self.infer(x, s, True)
                t2 = self.infer(d, s, guarded)
                if ANY not in (t1, t2) and t1 != t2:
                    self.err("expr-type", f"{s.where}: '?' joins a {t1} with a {t2}", e)
                return t1 if t1 != ANY else t2
            case E.Neg(operand=o):
                self.expect(o, NUM, s, guarded)
                return NUM
            case E.Not(operand=o):
                self.expect(o, BOOL, s, guarded)
                return BOOL
            case E.Binary(op=op, left=left, right=right):
                return self.binary(e, op, left, right, s, guarded)
            case E.Call(fn=fn, args=args):
                return self.call(e, fn, args, s, guarded)
            case E.If(cond=c, then=t, orelse=o):
                self.expect(c, BOOL, s, guarded)
                t1, t2 = self.infer(t, s, guarded), self.infer(o, s, guarded)
                if ANY not in (t1, t2) and t1 != t2:
                    self.err("expr-type", f"{s.where}: the branches of 'if' are a {t1} "
                             f"and a {t2}", e)
                return t1 if t1 != ANY else t2
            case E.Let(bindings=bs, body=b):
                saved = dict(s.locals)
                for name, value in bs:
                    s.locals[name] = self.infer(value, s, guarded)
                result = self.infer(b, s, guarded)
                s.locals = saved
                return result
            case E.Sum(var=v, collection=coll, body=b):
                self.collection(e, coll, s)
                s.sum_vars.add(v)
                self.expect(b, NUM, s, guarded)
                s.sum_vars.discard(v)
                return NUM
            case E.Count(collection=coll):
                self.collection(e, coll, s)
                return NUM
        return ANY

    def collection(self, e: E.Expr, coll: str, s: Scope) -> None:
        if coll != "assignments":
            self.err("expr-unknown-name", f"{s.where}: unknown collection '{coll}'", e,
                     "the only collection is 'assignments'")

    def binary(self, e: E.Expr, op: str, left: E.Expr, right: E.Expr, s: Scope,
               guarded: bool) -> str:
        if op in ("and", "or"):
            self.expect(left, BOOL, s, guarded)
            self.expect(right, BOOL, s, guarded)
            return BOOL
        if op in ("==", "!="):
            t1, t2 = self.infer(left, s, guarded), self.infer(right, s, guarded)
            if ANY not in (t1, t2) and t1 != t2:
                self.err("expr-type", f"{s.where}: '{op}' compares a {t1} with a {t2}", e)
            return BOOL
        t1 = self.infer(left, s, guarded)
        t2 = self.infer(right, s, guarded)
        for t, side in ((t1, left), (t2, right)):
            if t not in (NUM, ANY):
                what = "string arithmetic" if t == STR else f"a {t} in arithmetic"
                self.err("expr-type", f"{s.where}: {what} ('{op}' needs numbers)", side,
                         "use num(...) to read a number from a parameter string"
                         if t == STR else None)
        if op == "/" and isinstance(right, E.Num) and right.value == 0:
            self.err("expr-div-zero", f"{s.where}: division by the literal 0", right)
        return BOOL if op in ("<", "<=", ">", ">=") else NUM

    def call(self, e: E.Expr, fn: str, args: tuple[E.Expr, ...], s: Scope,
             guarded: bool) -> str:
        if fn not in E.FUNCTIONS:
            self.err("expr-unknown-name", f"{s.where}: unknown function '{fn}'", e,
                     f"functions are {', '.join(sorted(E.FUNCTIONS))}")
            return ANY
        lo, hi = E.FUNCTIONS[fn]
        if len(args) < lo or (hi is not None and len(args) > hi):
            self.err("expr-type", f"{s.where}: {fn} takes "
                     f"{lo if hi == lo else f'{lo} or more'} argument(s), got {len(args)}", e)
        want = STR if fn == "num" else NUM
        for a in args:
            got = self.infer(a, s, guarded)
            if fn == "num" and got == NUM and isinstance(a, E.Ref | E.Default):
                self.out.append(diag("num-typed", f"{s.where}: num() of a typed key, which "
                                     "already reads as a number", e.span,
                                     "drop num( ... ) (issue 26: typed keys)"))
            elif got not in (want, ANY):
                self.err("expr-type", f"{s.where}: expected a {want}, found a {got}", a)
        return NUM

    # ---- names ----------------------------------------------------------------------------
    def ref(self, e: E.Ref, s: Scope, guarded: bool) -> str:
        path = e.path
        head = path[0]
        if len(path) == 1:
            if head in s.locals:
                return s.locals[head]
            if head in s.pmfs:
                return NUM
            if head in self.m.pmf_index:
                self.err("expr-unknown-name", f"{s.where}: pmf '{head}' is not in scope", e,
                         f"add 'uses {head}'" if s.role else f"add 'utilizes {head}'")
                return NUM
            self.err("expr-unknown-name", f"{s.where}: unknown name '{head}'", e)
            return ANY
        if head == "agent" and len(path) == 2:
            return self.agent_read(e, path[1], s)
        if path == ("goal", "spec"):
            return STR
        if head == "goal" and len(path) == 2:
            self.key_read(e, path[1], s.goals, s, guarded, "goal")
            return self.typed_read(e, s.goals, path[1], s)
        if head == "role" and len(path) == 2:
            ch = path[1]
            if ch not in self.m.characteristic_names:
                self.err("expr-unknown-name", f"{s.where}: unknown characteristic '{ch}'", e)
            else:
                for r in s.roles:
                    if ch not in dict(r.contains) and not guarded:
                        self.err("expr-missing-key", f"{s.where}: role '{r.name}' does not "
                                 f"contain characteristic '{ch}'", e)
            return NUM
        if head in s.sum_vars:
            rest = path[1:]
            if rest == ("role",) or rest == ("goal", "spec"):
                return STR
            if len(rest) == 2 and rest[0] == "goal":
                self.key_read(e, rest[1], s.assignment_goals, s, guarded, f"{head}.goal")
                return self.typed_read(e, s.assignment_goals, rest[1], s)
        self.err("expr-unknown-name", f"{s.where}: unknown name '{'.'.join(path)}'", e,
                 "names are agent.X, goal.k, role.c, a.goal.k, a.goal.spec, a.role, "
                 "let-bound names and used PMFs")
        return ANY

    def typed_read(self, e: E.Ref, goals: list[SpecGoal], key: str, s: Scope) -> str:
        got = key_type(goals, key)
        if got == ANY:
            kinds = ", ".join(sorted({f"{p.type} in {g.name}" for g in goals
                                      for p in g.params if p.name == key}))
            self.err("expr-type", f"{s.where}: {'.'.join(e.path)} has different types in "
                     f"the goals it can read ({kinds})", e,
                     "give the key one type in every goal the role can be assigned")
        return got

    def agent_read(self, e: E.Ref, x: str, s: Scope) -> str:
        m = self.m
        is_cap, is_attr = x in m.capability_names, x in m.attribute_index
        if not is_cap and not is_attr:
            self.err("expr-unknown-name", f"{s.where}: agent.{x} is neither a capability nor "
                     "an attribute", e)
        elif s.role is not None:
            r = s.role
            if is_cap and x not in r.requires and not is_attr:
                self.err("expr-undeclared", f"{s.where}: reads capability '{x}', which role "
                         f"'{r.name}' does not require", e, f"add '{x}' to 'requires'")
            if is_attr and x not in r.needs and not is_cap:
                self.err("expr-undeclared", f"{s.where}: reads attribute '{x}', which role "
                         f"'{r.name}' does not need", e, f"add '{x}' to 'needs'")
        return NUM

    def key_read(self, e: E.Expr, key: str, goals: list[SpecGoal], s: Scope, guarded: bool,
                 what: str) -> None:
        if guarded:
            return
        lacking = [g.name for g in goals if key not in g.keys]
        if lacking:
            self.err("expr-missing-key", f"{s.where}: {what}.{key} is read, but goal"
                     f"{'s' if len(lacking) > 1 else ''} {', '.join(lacking)} "
                     f"{'lack' if len(lacking) > 1 else 'lacks'} key '{key}'", e,
                     f"add '{key}' to {', '.join(lacking)} or write '{what}.{key} ? default'")

    def index(self, e: E.Index, s: Scope, guarded: bool) -> str:
        table = self.m.table_index.get(e.table)
        key_t = self.infer(e.key, s, guarded)
        if table is None:
            self.err("expr-unknown-name", f"{s.where}: unknown table '{e.table}'", e)
            return ANY
        keys = {k for k, _ in table.entries}
        if not guarded:
            self.table_domain(e, table.name, keys, key_t, s)
        kinds = {NUM if isinstance(v, float) else STR for _, v in table.entries}
        return kinds.pop() if len(kinds) == 1 else ANY

    def table_domain(self, e: E.Index, name: str, keys: set[str | float], key_t: str,
                     s: Scope) -> None:
        k = e.key
        if isinstance(k, E.Str | E.Num):
            if k.value not in keys:
                self.err("expr-table-domain", f"{s.where}: table '{name}' has no key "
                         f"{k.value!r}", e)
            return
        goals: list[SpecGoal] | None = None
        key = ""
        spec_of = None
        if isinstance(k, E.Ref) and k.path == ("goal", "spec"):
            spec_of = s.goals
        elif isinstance(k, E.Ref) and len(k.path) == 3 and k.path[0] in s.sum_vars \
                and k.path[1:] == ("goal", "spec"):
            spec_of = s.assignment_goals
        if spec_of is not None:
            missing_specs = [g.name for g in spec_of if g.name not in keys]
            if missing_specs:
                self.err("expr-table-domain", f"{s.where}: table '{name}' lacks "
                         f"{', '.join(repr(v) for v in missing_specs)}, spec goals the "
                         "lookup can see", e, f"add the entries or write '{name}[...] ? d'")
            return
        if isinstance(k, E.Ref) and len(k.path) == 2 and k.path[0] == "goal":
            goals, key = s.goals, k.path[1]
        elif isinstance(k, E.Ref) and len(k.path) == 3 and k.path[0] in s.sum_vars \
                and k.path[1] == "goal":
            goals, key = s.assignment_goals, k.path[2]
        if goals is None:
            self.err("expr-table-domain", f"{s.where}: the key of '{name}[...]' is computed, so "
                     "it may take a value the table lacks", e, f"write '{name}[...] ? default'")
            return
        for g in goals:
            p = g.param(key)
            if p is None:
                continue  # reported as expr-missing-key
            if p.domain is None:
                self.err("expr-table-domain", f"{s.where}: '{name}' is looked up with "
                         f"'{key}' of goal '{g.name}', which has no domain, so any string "
                         "may reach the table", e,
                         f"declare '{key} in {{...}}' on '{g.name}' or write '... ? default'")
                continue
            missing = [v for v in p.domain if v not in keys]
            if missing:
                self.err("expr-table-domain", f"{s.where}: table '{name}' lacks "
                         f"{', '.join(repr(v) for v in missing)} from the domain of "
                         f"'{g.name}.{key}'", e)


def check_exprs(m: Model) -> Iterator[Diagnostic]:
    yield from run_parts(EXPRS, m)


def _role_exprs(m: Model, r: Role) -> list[Diagnostic]:
    return ExprChecker(m).role(r)


def _role_reads(m: Model, r: Role) -> Iterator[Key]:
    """The goals it achieves, the names an expression can resolve, and the assignable
    goals when it sums over assignments."""
    yield from (("goal", g) for g in r.achieves)
    yield from (("pool", n) for n in _ROLE_POOLS if n != "assignment-goals")
    exprs = [r.goodness, *(g.when for g in r.gains)]
    if any(isinstance(x, E.Sum | E.Count) for e in exprs if e is not None
           for x in E.walk(e)):
        yield ("pool", "assignment-goals")


_ROLE_POOLS = ("pmf-names", "capability-names", "attribute-names", "characteristic-names",
               "tables", "assignment-goals")


def _pmf_exprs(m: Model) -> list[Diagnostic]:
    return ExprChecker(m).pmfs()


EXPRS: tuple[Part, ...] = (
    Each("roles", _role_exprs, _role_reads, _ROLE_POOLS),
    Whole(("goals", "roles", "pmfs", "attributes", "capabilities", "characteristics",
           "tables"), _pmf_exprs),
)


_KIND = {"string": STR, "number": NUM, "int": NUM, "bool": BOOL}


def key_type(goals: list[SpecGoal], key: str) -> str:
    """What ``goal.key`` reads as over the goals in scope: a string, or a typed key's
    number or truth value; ``any`` when the goals declare the key with different kinds
    (each read is then checked at run time)."""
    kinds = {_KIND[p.type] for g in goals for p in g.params if p.name == key}
    if not kinds:
        return STR
    return kinds.pop() if len(kinds) == 1 else ANY
