"""The catalogue of rule codes. Every code the checker can emit is listed here with its
severity and a one-line summary; docs/rules.md is generated from this table and the
examples in tests/models/invalid/ (scripts/gen_rules_doc.py)."""

from __future__ import annotations

from collections.abc import Iterable

from gmodsctl._dataclass import dataclass
from gmodsctl.model.span import NO_SPAN, Span
from gmodsctl.model.suggest import closest
from gmodsctl.report.diagnostics import Diagnostic, Edit, Fix, Severity

E, W = Severity.ERROR, Severity.WARNING


@dataclass(frozen=True)
class Rule:
    """A check's code, severity and advice, as docs/rules.md lists them."""

    code: str
    severity: Severity
    summary: str
    fix: str
    default: bool = True
    """Off-by-default rules run only when selected (``--enable``, ``[tool.gmodsctl]
    enable``)."""


RULES: dict[str, Rule] = {r.code: r for r in [
    # file level
    Rule("syntax", E, "the text is not in the .gmods language", "write what the message expects"),
    Rule("encoding", E, "the file is not valid UTF-8 text", "save the file as UTF-8"),
    Rule("empty", E, "the file holds no model", "start the file with `model NAME`"),
    Rule("limit", E, "a declaration beyond a size limit: an agent range of more than 100,000 "
         "agents, a property binding more than 4 variables at once (docs/language.md, "
         "Limits)", "declare fewer agents; split the property"),
    Rule("nesting", E, "goals or expressions nested deeper than the limit (256)",
         "flatten the tree or split the expression with `let`"),
    # names
    Rule("duplicate", E, "a name is declared twice", "rename or remove one declaration"),
    Rule("unknown-name", E, "a reference to something never declared",
         "declare it, or fix the spelling"),
    Rule("name-clash", E, "a capability and an attribute share a name (both read as agent.X)",
         "rename one of them"),
    Rule("root", E, "more than one top-level goal", "put every goal under one root goal"),
    Rule("decomposition-missing", E, "a goal with children says neither `and` nor `or`",
         "add `and` or `or` after its parameters"),
    Rule("decomposition-on-leaf", E, "a leaf goal says `and` or `or`", "remove it"),
    # GMoDS specification model
    Rule("C5.1", E, "a key of a goal has no source: neither its parent nor the positive "
         "trigger that creates it carries the key, or a negative trigger matches on a key its "
         "target lacks (Constraint 5.1 by soundness)",
         "add the key to the trigger, or to the parent"),
    Rule("C5.1-literal", E, "a goal lacks a key of its parent: Eq. 5.1 as printed demands "
         "params(g) = params(parent(g)) ∪ params(t) (off by default; harmless for goal "
         "modification, docs/errata.md)", "add the parent's key to the goal", default=False),
    Rule("trigger-key-ignored", W, "a positive trigger carries a key its target does not have; "
         "the new instance ignores it (often a misspelling)",
         "rename the key to one of the target's, or drop it"),
    Rule("event-keys", W, "one event from one source goal is declared with different keys; "
         "an occurrence carries the union and each target takes its trigger's keys",
         "give every trigger of the event the same keys"),
    Rule("trigger-duplicate", E, "the same trigger is declared twice", "remove one"),
    Rule("trigger-scope", E, "a trigger's target's parent is neither the source nor an "
         "ancestor of it, so the new instance has no determined parent",
         "move the target under an ancestor of the source, or trigger from below it"),
    Rule("trigger-root", E, "a trigger targets the root goal", "trigger a subgoal instead"),
    Rule("precedes-cycle", E, "`precedes` forms a cycle: none of its goals can ever start",
         "remove one edge of the cycle"),
    Rule("precedes-ancestor", E, "`precedes` between a goal and its own ancestor or descendant",
         "order siblings or cousins, never a goal and its subtree"),
    Rule("unreachable", W, "a goal only triggers whose sources can never exist would create",
         "add a trigger from a goal that exists, or remove the goal"),
    # CzM
    Rule("C4.6", E, "a role uses a PMF whose attribute it does not need (Constraint 4.6)",
         "add the attribute to the role's `needs`"),
    Rule("C4.7", E, "a role uses two PMFs that moderate the same attribute (Constraint 4.7)",
         "use only one of them"),
    Rule("C4.9", E, "`utilizes` forms a cycle (Constraint 4.9)", "break the cycle"),
    Rule("C4.10", E, "a role uses a PMF that (transitively) utilizes a PMF whose attribute "
         "the role does not need (Constraint 4.10)", "add the attribute to the role's `needs`"),
    Rule("achieves-nonleaf", W, "a role achieves a goal with subgoals; only leaves are assigned",
         "make the role achieve the leaves"),
    # expressions
    Rule("expr-missing-key", E, "an expression reads a goal key that a goal it can see lacks",
         "add the key to those goals, or write `goal.k ? default`"),
    Rule("expr-table-domain", E, "a table lookup whose key can take a value the table lacks",
         "give the parameter a domain the table covers, add entries, or write `t[k] ? d`"),
    Rule("expr-unknown-name", E, "an expression names something that is not in scope",
         "declare it, bind it with `let`, or `uses` the PMF"),
    Rule("expr-undeclared", E, "a role's expression reads an attribute it does not `need` or "
         "a capability it does not `require`", "add it to `needs` or `requires`"),
    Rule("expr-type", E, "a type error: string arithmetic, a boolean where a number goes, ...",
         "use `num(...)` to read a number from a parameter string"),
    Rule("expr-div-zero", E, "division by the literal 0", "divide by something else"),
    # properties
    Rule("property-scope", E, "a property names something that is not in scope (a spec goal, "
         "a bound variable, a key, a state, a capability) or uses a form properties lack",
         "bind variables with forall/exists; read VAR.KEY; see docs/properties.md"),
    Rule("property-type", E, "a type error in a property: a number compared with a parameter "
         "value, an ordering of parameter values, a non-boolean property",
         "parameter values compare only with == and != against strings"),
    # organization coverage
    Rule("no-role", W, "a leaf goal no role achieves", "add a role that achieves it"),
    Rule("unplayable-role", W, "a role no agent can play", "give some agent what it requires"),
    Rule("goodness-range", W, "a goodness is outside [0, 1] for some agent in the declared "
         "ranges (Def. 4.12): interval analysis, then a concrete example (verify proves it)",
         "bound it with min/max, or fix the ranges it reads"),
    Rule("pmf-range", W, "a PMF gives a value outside the range of the attribute it "
         "moderates for some agent in the declared ranges (Def. 4.1)",
         "bound it, or declare the attribute's kind to match"),
    Rule("div-zero", W, "a goodness or PMF divides by zero for some agent in the declared "
         "ranges (a literal 0 divisor is expr-div-zero)",
         "guard the division with `if`, or keep the divisor away from 0"),
    Rule("non-finite", E, "a goodness or PMF gives NaN or an infinity for some agent in the "
         "declared ranges (an intermediate overflows the doubles: inf - inf, 0 * inf); the "
         "runtime refuses such a score",
         "keep intermediate values within the finite doubles (scale before multiplying)"),
    Rule("key-type", W, "a key whose parent's key of the same name can hold no value the "
         "child's type accepts (bool into number, disjoint ranges, a domain of words into "
         "a number): every copy would be refused (issue 26)",
         "give the key compatible types in the parent and the child"),
    Rule("num-typed", W, "num() of a typed key (number or int), which already reads as a "
         "number (issue 26)", "drop num( ... )"),
    Rule("range", W, "a value outside its range: a quality attribute outside [0, 1], a "
         "quantity below 0, or a possesses score outside [0, 1]", "bring the value into range"),
]}


def diag(code: str, message: str, span: Span = NO_SPAN, hint: str | None = None,
         fixes: tuple[Fix, ...] = ()) -> Diagnostic:
    rule = RULES[code]
    return Diagnostic(code, rule.severity, message, span, hint if hint is not None else rule.fix,
                      fixes=fixes)


def replace_name(name: str, span: Span, candidates: Iterable[str]) -> tuple[Fix, ...]:
    """The "did you mean" as a quick fix, when ``span`` covers exactly the name (a span
    on an enclosing clause would replace too much)."""
    best = closest(name, candidates)
    if best is None or span.line != span.end_line or span.end_col - span.col != len(name):
        return ()
    return (Fix(f"replace '{name}' with '{best}'", (Edit(span, best),)),)
