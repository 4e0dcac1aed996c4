"""What the language server knows about one ``.gmods`` document: its diagnostics (the
same library call as ``check``), hover, definitions, references, outline, completion,
rename and quick fixes. Pure functions of the text: the server only converts types.

Positions are 1-based line and column (the model's spans); the server converts from
LSP's 0-based ones.
"""

from __future__ import annotations

import re
from dataclasses import field
from functools import cached_property
from typing import NamedTuple

from gmodsctl import _regex
from gmodsctl._dataclass import dataclass
from gmodsctl.check.checkers import RuleCache
from gmodsctl.check.lint import Config, LintResult, lint_text
from gmodsctl.model import Model
from gmodsctl.model.describe import goal_facts, goal_markdown, key_sources
from gmodsctl.model.lines import line_map
from gmodsctl.model.printer import expr_text, fmt_literal, fmt_number, property_text
from gmodsctl.model.span import Span
from gmodsctl.model.types import expected
from gmodsctl.parse.gmods import IncrementalParser
from gmodsctl.parse.symbols import IncrementalIndex, Occurrence, SymbolIndex
from gmodsctl.report.diagnostics import Diagnostic

KEYWORDS = ("model", "title", "goal", "and", "or", "in", "trigger", "precedes", "capability",
            "attribute", "quality", "quantity", "unbounded", "higher", "lower", "characteristic",
            "table", "pmf", "moderates", "utilizes", "role", "achieves", "requires", "needs",
            "uses", "contains", "goodness", "gains", "when", "agenttype", "possesses", "has",
            "agent", "agents", "property", "lemma", "assuming", "always", "never", "possible",
            "eventually", "leads", "to", "under", "fairness", "leaf", "event", "no", "robust",
            "against", "loss", "of", "if", "then", "else", "let", "not", "is", "forall", "exists",
            "sum", "count")
"""Every keyword of grammar/gmods.lark (a test keeps this list and the grammar equal)."""

IDENT = _regex.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class Symbol:
    """An outline entry (document symbols): the goal tree, then the organization."""

    name: str
    kind: str
    span: Span
    detail: str = ""
    children: tuple[Symbol, ...] = ()


class Completion(NamedTuple):
    """One completion item (a tuple: a 10,000-goal model offers 10,000 of them)."""

    label: str
    kind: str
    detail: str = ""


@dataclass(frozen=True)
class TextEdit:
    span: Span
    text: str


class RenameError(ValueError):
    """The rename cannot be done (no symbol there, or a bad new name)."""


@dataclass
class ModelDoc:
    text: str
    path: str = "<input>"
    config: Config | None = None
    parser: IncrementalParser | None = field(default=None, repr=False)
    """The document's parser across versions (re-parses only the edited declarations)."""
    indexer: IncrementalIndex | None = field(default=None, repr=False)
    """The document's symbol index across versions (the same: the first hover after an
    edit re-parses only the edited declarations)."""
    rules: RuleCache | None = field(default=None, repr=False)
    """The document's checkers' last inputs and diagnostics (a checker whose declarations
    an edit did not touch is not run again)."""
    outline_cache: OutlineCache | None = field(default=None, repr=False)
    """The document's outline entries across versions (unchanged declarations keep
    theirs)."""
    _lint: LintResult | None = field(default=None, repr=False)

    @property
    def lint(self) -> LintResult:
        if self._lint is None:
            parse = self.parser.parse if self.parser is not None else None
            self._lint = lint_text(self.text, self.path, self.config, parse, self.rules)
        return self._lint

    @property
    def diagnostics(self) -> list[Diagnostic]:
        return self.lint.diagnostics

    @property
    def model(self) -> Model | None:
        return self.lint.model

    @cached_property
    def index(self) -> SymbolIndex | None:
        if self.model is None:
            return None
        indexer = self.indexer if self.indexer is not None else IncrementalIndex(shared=False)
        # the fast readers: equal to build_index (tested); the parser's pieces as read
        return indexer.build(self.text, line_map(self.model))

    @cached_property
    def outline(self) -> list[Symbol]:
        """The outline of this version (computed once: editors ask for it after every
        edit, and again when a view opens), with the collector paused: it makes tens of
        thousands of acyclic objects at 10,000 goals, and a collection in the middle
        walks the whole heap."""
        import gc

        was_enabled = gc.isenabled()
        gc.disable()
        try:
            return _outline(self)
        finally:
            if was_enabled:
                gc.enable()

    @cached_property
    def lines(self) -> list[str]:
        return self.text.split("\n")


# ---- navigation --------------------------------------------------------------------
def symbol_at(doc: ModelDoc, line: int, col: int) -> Occurrence | None:
    return doc.index.at(line, col) if doc.index is not None else None


def definition(doc: ModelDoc, line: int, col: int) -> list[Span]:
    occ = symbol_at(doc, line, col)
    if occ is None or doc.index is None:
        return []
    return [o.span for o in doc.index.same(occ) if o.definition]


def references(doc: ModelDoc, line: int, col: int, include_declaration: bool = True
               ) -> list[Span]:
    occ = symbol_at(doc, line, col)
    if occ is None or doc.index is None:
        return []
    return [o.span for o in doc.index.same(occ) if include_declaration or not o.definition]


def rename(doc: ModelDoc, line: int, col: int, new: str) -> tuple[Occurrence, list[TextEdit]]:
    """Every edit of this file that renames the symbol under the cursor. A key or an event
    is one symbol by name across the model (Def. 5.4), so all of its uses change."""
    occ = symbol_at(doc, line, col)
    if occ is None or doc.index is None:
        raise RenameError("no goal, role, key, event or other name here")
    if occ.kind == "model":
        raise RenameError("the model's name is not renamed from here")
    if not IDENT.match(new) or new in KEYWORDS:
        raise RenameError(f"'{new}' is not a name (a letter or '_', then letters, digits or "
                          "'_'; not a keyword)")
    if new != occ.name and doc.index.definitions(occ.kind, new):
        raise RenameError(f"there is already a {occ.kind} named '{new}'")
    return occ, [TextEdit(o.span, new) for o in doc.index.same(occ)]


# ---- outline -----------------------------------------------------------------------
class OutlineCache:
    """A document's outline entries of its last version, by what they show: a version's
    outline makes new entries only for the declarations an edit changed or moved, and an
    entry whose declaration did not is the very object it was (the server keeps each
    entry's JSON with it: at 10,000 goals the outline is 8 MB of JSON, and editors ask
    for it after every edit). Places are kept too: while the version's read lines are
    the last one's, a span is made a text line by a look-up."""

    def __init__(self) -> None:
        self.goals: dict[tuple[str, Span], tuple[tuple[object, ...], tuple[Span, ...],
                                                 Symbol]] = {}
        self.events: dict[tuple[str, Span], tuple[tuple[str, str, str], Symbol]] = {}
        self.named: dict[tuple[str, str, Span], Symbol] = {}
        self.reads: list[int] | None = None
        self.placed: dict[Span, Span] = {}
        self.rendered: dict[int, tuple[Symbol, str]] = {}
        """The server's JSON of an entry, by the entry's identity (the entry is kept)."""


def document_symbols(doc: ModelDoc) -> list[Symbol]:
    """The outline: the goal trees (keys, then subgoals), the events, then the
    organization's declarations, each at its name (the index's definition)."""
    return doc.outline


def _outline(doc: ModelDoc) -> list[Symbol]:
    m, ix = doc.model, doc.index
    if m is None or ix is None:
        return []
    cache = doc.outline_cache if doc.outline_cache is not None else OutlineCache()
    lm = line_map(m)        # the model's spans are at read lines (model/lines.py)
    same_lines = lm is not None and cache.reads is not None and cache.reads == lm.reads
    was_placed = cache.placed if same_lines else {}
    placed: dict[Span, Span] = {}

    def place(s: Span) -> Span:
        got = was_placed.get(s)
        if got is None:
            got = lm.span(s) if lm is not None else s
        placed[s] = got
        return got

    where = ix.definition_spans(place if lm is not None else None)
    old_goals = cache.goals
    goals: dict[tuple[str, Span], tuple[tuple[object, ...], tuple[Span, ...], Symbol]] = {}

    def goal(name: str) -> Symbol:
        g = m.goal(name)
        got = where.get(("goal", name))
        span = got if got is not None else place(g.span)
        keys = tuple(place(p.span) for p in g.params)
        kids = tuple(goal(c) for c in g.children)
        shown = (g.decomposition, g.keys)
        hit = old_goals.get((name, span))
        if hit is not None and hit[0] == shown and hit[1] == keys and \
                len(hit[2].children) == len(keys) + len(kids) and \
                all(a is b for a, b in zip(hit[2].children[len(keys):], kids, strict=True)):
            sym = hit[2]
        else:
            detail = " ".join(x for x in (g.decomposition or "",
                                          f"({', '.join(g.keys)})" if g.keys else "") if x)
            sym = Symbol(name, "goal", span, detail, tuple(
                Symbol(p.name, "key", s) for p, s in zip(g.params, keys, strict=True)) + kids)
        goals[(name, span)] = (shown, keys, sym)
        return sym

    out: list[Symbol] = [goal(g.name) for g in m.goals if g.parent is None]
    old_events = cache.events
    events: dict[tuple[str, Span], tuple[tuple[str, str, str], Symbol]] = {}
    for t in m.triggers:
        span = place(t.event_span or t.span)
        arc = (t.source, t.arrow, t.target)
        was = old_events.get((t.event, span))
        sym = was[1] if was is not None and was[0] == arc else \
            Symbol(t.event, "event", span, f"{t.source} {t.arrow} {t.target}")
        events[(t.event, span)] = (arc, sym)
        out.append(sym)
    named: dict[tuple[str, str, Span], Symbol] = {}
    for kind, names in (("capability", [c.name for c in m.capabilities]),
                        ("attribute", [a.name for a in m.attributes]),
                        ("characteristic", [c.name for c in m.characteristics]),
                        ("table", [t.name for t in m.tables]),
                        ("pmf", [p.name for p in m.pmfs]),
                        ("role", [r.name for r in m.roles]),
                        ("agenttype", [t.name for t in m.agent_types]),
                        ("agent", [a.name for a in m.agents]),
                        ("property", [p.name for p in m.properties])):
        for n in names:
            k = (kind, n, where.get((kind, n), Span(1, 1, 1, 1)))
            sym = named.get(k) or cache.named.get(k) or Symbol(n, kind, k[2])
            named[k] = sym
            out.append(sym)
    cache.goals, cache.events, cache.named = goals, events, named
    cache.reads = list(lm.reads) if lm is not None else None
    cache.placed = placed
    return out


def _same_span(s: Span) -> Span:
    return s


# ---- hover -------------------------------------------------------------------------
def hover(doc: ModelDoc, line: int, col: int) -> tuple[Span, str] | None:
    """Markdown for the name under the cursor, from the model (not from the text)."""
    occ = symbol_at(doc, line, col)
    m = doc.model
    if occ is None or m is None:
        return None
    describe = _HOVER.get(occ.kind)
    text = describe(m, occ) if describe is not None else None
    return (occ.span, text) if text else None


def _goal(m: Model, occ: Occurrence) -> str | None:
    if occ.name not in m.goal_index:
        return None
    return goal_markdown(goal_facts(m, occ.name))


def _role(m: Model, occ: Occurrence) -> str | None:
    r = m.role_index.get(occ.name)
    if r is None:
        return None
    lines = [f"**role `{r.name}`**"]
    for label, names in (("achieves", r.achieves), ("requires", r.requires),
                         ("needs", r.needs), ("uses", r.uses)):
        if names:
            lines.append(f"- {label}: " + ", ".join(f"`{n}`" for n in names))
    if r.contains:
        lines.append("- contains: " + ", ".join(f"`{n}` = {fmt_number(v)}"
                                                for n, v in r.contains))
    if r.goodness is not None:
        lines.append(f"\ngoodness (Def. 4.12):\n```gmods\n{expr_text(r.goodness)}\n```")
    else:
        lines.append("\ngoodness: the OMACS default (Def. 4.12)")
    return "\n".join(lines)


def _holders(m: Model, name: str, clause: str) -> list[str]:
    out = [f"agent type `{t.name}`" for t in m.agent_types
           if name in dict(getattr(t, clause))]
    out += [f"agent `{a.name}`" for a in m.agents if name in dict(getattr(a, clause))]
    return out


def _listed(items: list[str], none: str) -> str:
    """At most HOVER_LIST of them, then how many there are."""
    if not items:
        return none
    more = f", ... ({len(items)} in all)" if len(items) > HOVER_LIST else ""
    return ", ".join(items[:HOVER_LIST]) + more


def _capability(m: Model, occ: Occurrence) -> str | None:
    roles = [f"`{r.name}`" for r in m.roles if occ.name in r.requires]
    have = _holders(m, occ.name, "possesses")
    return "\n".join([f"**capability `{occ.name}`**",
                      f"- required by: {_listed(roles, 'no role')}",
                      f"- possessed by: {_listed(have, 'no agent')}"])


def _attribute(m: Model, occ: Occurrence) -> str | None:
    a = m.attribute_index.get(occ.name)
    kind = f"{a.kind}, {a.better} is better" if a is not None else "characteristic"
    roles = [f"`{r.name}`" for r in m.roles if occ.name in r.needs]
    pmfs = [f"`{p.name}`" for p in m.pmfs if p.moderates == occ.name]
    have = _holders(m, occ.name, "has")
    lines = [f"**{occ.kind} `{occ.name}`** ({kind})", f"- needed by: {_listed(roles, '-')}"]
    if pmfs:
        lines.append(f"- moderated by: {_listed(pmfs, '-')}")
    lines.append(f"- had by: {_listed(have, 'no agent')}")
    return "\n".join(lines)


HOVER_LIST = 20
"""A hover lists at most this many goals or events (a key of 10,000 goals is one line
and a count, not 10,000 lines)."""


def _key(m: Model, occ: Occurrence) -> str | None:
    goals = list(dict.fromkeys(g.name for g in m.goals if occ.name in g.keys))
    lines = [f"**key `{occ.name}`** (a goal parameter, Def. 5.4)"]
    for g in goals[:HOVER_LIST]:
        p = m.goal(g).param(occ.name)
        typed = f" — {expected(p)}" if p is not None and (p.type != "string" or p.domain) \
            else ""
        lines.append(f"- `{g}`: from {key_sources(m, g, occ.name)}{typed}")
    if len(goals) > HOVER_LIST:
        lines.append(f"- ... and {len(goals) - HOVER_LIST} more goals")
    trig = sorted({t.event for t in m.triggers if occ.name in t.keys})
    if trig:
        more = f", ... ({len(trig)} events)" if len(trig) > HOVER_LIST else ""
        lines.append("- carried by: " + ", ".join(f"`{t}`" for t in trig[:HOVER_LIST]) +
                     more)
    return "\n".join(lines)


def _event(m: Model, occ: Occurrence) -> str | None:
    ts = [t for t in m.triggers if t.event == occ.name]
    if not ts:
        return None
    return "\n".join([f"**event `{occ.name}`**"] + [
        f"- `{t.source}` {t.arrow} `{t.target}`" + (f" with ({', '.join(t.keys)})"
                                                    if t.keys else "") for t in ts])


def _table(m: Model, occ: Occurrence) -> str | None:
    t = m.table_index.get(occ.name)
    if t is None:
        return None
    shown = ", ".join(f"{fmt_literal(k)}: {fmt_literal(v)}" for k, v in t.entries[:8])
    more = f", ... ({len(t.entries)} entries)" if len(t.entries) > 8 else ""
    return f"**table `{t.name}`**\n\n`{{{shown}{more}}}`"


def _pmf(m: Model, occ: Occurrence) -> str | None:
    p = m.pmf_index.get(occ.name)
    if p is None:
        return None
    uses = f" utilizes {', '.join(p.utilizes)}" if p.utilizes else ""
    return (f"**pmf `{p.name}`** moderates `{p.moderates}`{uses} (Def. 4.1)\n"
            f"```gmods\n{expr_text(p.body)}\n```")


def _agenttype(m: Model, occ: Occurrence) -> str | None:
    t = m.agent_type_index.get(occ.name)
    if t is None:
        return None
    agents = [f"`{a.name}`" for a in m.agents if a.type == t.name]
    vals = ", ".join(f"{n} = {fmt_number(v)}" for n, v in t.possesses + t.has)
    return f"**agent type `{t.name}`**: {vals or 'no values'}\n- agents: {_listed(agents, '-')}"


def _agent(m: Model, occ: Occurrence) -> str | None:
    a = next((a for a in m.agents if a.name == occ.name), None)
    if a is None:
        return None
    pos = ", ".join(f"{k} = {fmt_number(v)}" for k, v in sorted(m.agent_possesses(a).items()))
    has = ", ".join(f"{k} = {fmt_number(v)}" for k, v in sorted(m.agent_has(a).items()))
    kind = f" : `{a.type}`" if a.type else ""
    return f"**agent `{a.name}`**{kind}\n- possesses: {pos or '-'}\n- has: {has or '-'}"


def _property(m: Model, occ: Occurrence) -> str | None:
    p = next((p for p in m.properties if p.name == occ.name), None)
    if p is None:
        return None
    return f"```gmods\n{property_text(p)}\n```\nchecked by `gmodsctl verify --property {p.name}`"


def _variable(m: Model, occ: Occurrence) -> str | None:
    return f"**variable `{occ.name}`** (bound at line {occ.scope.split(':')[0]})" \
        if occ.scope else None


_HOVER = {"goal": _goal, "role": _role, "capability": _capability, "attribute": _attribute,
          "characteristic": _attribute, "key": _key, "event": _event, "table": _table,
          "pmf": _pmf, "agenttype": _agenttype, "agent": _agent, "property": _property,
          "variable": _variable}


# ---- completion --------------------------------------------------------------------
_CLAUSE_KINDS = {"achieves": "goal", "requires": "capability", "needs": "attribute",
                 "uses": "pmf", "utilizes": "pmf", "moderates": "attribute",
                 "precedes": "goal", "possesses": "capability", "has": "attribute"}


def completion(doc: ModelDoc, line: int, col: int, last_good: ModelDoc | None = None
               ) -> list[Completion]:
    """Keywords and names in scope at the cursor. The text being typed seldom parses, so
    names come from the last version that did (``last_good``)."""
    src = doc if doc.model is not None else (last_good or doc)
    m = src.model
    before = doc.lines[line - 1][:col - 1] if 0 < line <= len(doc.lines) else ""
    if m is None:
        return [Completion(k, "keyword") for k in KEYWORDS]
    names = _names(m)
    if before.rstrip().endswith("agent.") or re.search(r"\bagent\.\w*$", before):
        return [Completion(n, k) for k in ("capability", "attribute", "characteristic")
                for n in names[k]]
    if re.search(r"\bgoal\.\w*$", before):
        goals = _achieved_here(doc, line, m) or [g.name for g in m.goals]
        keys = dict.fromkeys(k for g in goals for k in m.goal_index[g].keys)
        return [Completion("spec", "key", "the spec goal's name")] + [
            Completion(k, "key", f"key of {', '.join(g for g in goals if k in m.params(g))}")
            for k in keys]
    if re.search(r"\btrigger\s+\w+\s*\([^)]*$", before):
        return [Completion(k, "key") for k in sorted({k for g in m.goals for k in g.keys})]
    if re.search(r"(->|-x)\s*\w*$", before) or re.search(r"\btrigger\b[^:]*:\s*\w*$", before):
        return _pool(m, ("goal",))
    if re.search(r"\bagents?\b.*:\s*\w*$", before):
        return [Completion(t, "agenttype") for t in names["agenttype"]]
    clause = re.findall(r"\b(" + "|".join(_CLAUSE_KINDS) + r")\b", before)
    if clause and re.search(r"(\b" + clause[-1] + r"\b|,)\s*\w*$", before):
        kind = _CLAUSE_KINDS[clause[-1]]
        return _pool(m, (kind, "characteristic") if kind == "attribute" else (kind,))
    return _pool(m, ("keyword", *names))


_POOLS: dict[tuple[str, ...], tuple[tuple[object, ...], tuple[tuple[str, ...], ...],
                                    list[Completion]]] = {}
"""The completion lists by the kinds they hold, with the model's fields each was made
from: the same list object while those fields are the very same objects (a later
version keeps the fields an edit did not touch: an edit of a role keeps the goals), or
while their names are the same (a leaf goal line edited in place keeps its goal's
name), so that the server ranks it once per typed prefix (issue 24: at 10,000 goals a
list is 10,000 items, 20 ms to make and rank after every edit). Shared: do not change a
returned list."""

_SOURCES = {"goal": "goals", "capability": "capabilities", "attribute": "attributes",
            "characteristic": "characteristics", "pmf": "pmfs", "table": "tables",
            "role": "roles", "agenttype": "agent_types", "agent": "agents"}
"""The model's field each kind of name comes from (``_names``)."""


def _pool(m: Model, kinds: tuple[str, ...]) -> list[Completion]:
    """Names of ``kinds`` as completions (an attribute clause also offers the
    characteristics under the attribute kind, as before); ``keyword`` the keywords."""
    sources = tuple(getattr(m, _SOURCES[k]) for k in kinds if k in _SOURCES)
    kept = _POOLS.get(kinds)
    if kept is not None and len(kept[0]) == len(sources) and \
            all(a is b for a, b in zip(kept[0], sources, strict=True)):
        return kept[2]
    names = _names(m)
    listed = tuple(tuple(names[k]) for k in kinds if k in _SOURCES)
    if kept is not None and kept[1] == listed:   # other objects, the same names (a leaf
        _POOLS[kinds] = (sources, listed, kept[2])   # goal line edited keeps its name)
        return kept[2]
    got: list[Completion] = []
    for k in kinds:
        if k == "keyword":
            got += [Completion(w, "keyword") for w in KEYWORDS]
        else:
            label = kinds[0] if kinds[0] == "attribute" else k
            got += [Completion(n, label) for n in names[k]]
    _POOLS[kinds] = (sources, listed, got)
    return got


def _names(m: Model) -> dict[str, list[str]]:
    return {"goal": [g.name for g in m.goals], "capability": sorted(m.capability_names),
            "attribute": list(m.attribute_index), "characteristic": sorted(
                m.characteristic_names), "pmf": list(m.pmf_index), "table": list(m.table_index),
            "role": list(m.role_index), "agenttype": list(m.agent_type_index),
            "agent": [a.name for a in m.agents]}


def _achieved_here(doc: ModelDoc, line: int, m: Model) -> list[str]:
    """The goals the role around ``line`` achieves (the keys a goodness may read)."""
    for n in range(min(line, len(doc.lines)), 0, -1):
        found = re.match(r"\s*(?:@\w+\([^)]*\)\s*)*role\s+(\w+)", doc.lines[n - 1])
        if found:
            r = m.role_index.get(found.group(1))
            return [g for g in r.achieves if g in m.goal_index] if r is not None else []
        if re.match(r"\s*(goal|pmf|agenttype|agents?|property|trigger)\b", doc.lines[n - 1]):
            return []
    return []


# ---- quick fixes -------------------------------------------------------------------
def code_actions(doc: ModelDoc, span: Span) -> list[tuple[str, Diagnostic, list[TextEdit]]]:
    """The fixes of the diagnostics on the lines of ``span`` (Diagnostic.fixes)."""
    out: list[tuple[str, Diagnostic, list[TextEdit]]] = []
    for d in doc.diagnostics:
        if d.span.line < span.line or d.span.line > span.end_line:
            continue
        for f in d.fixes:
            out.append((f.title, d, [TextEdit(e.span, e.text) for e in f.edits]))
    return out
