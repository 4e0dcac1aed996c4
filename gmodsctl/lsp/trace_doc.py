"""What the language server knows about one ``.trace`` document: syntax errors, and the
steps that fail when the trace runs on its model (the same ``run_trace`` as ``gmodsctl
run``); hover shows the instance a line names as it is after that line runs."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import field
from functools import cached_property
from pathlib import Path

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model
from gmodsctl.model.span import Span
from gmodsctl.model.suggest import did_you_mean
from gmodsctl.parse import ParseFailure
from gmodsctl.parse.symbols import Occurrence
from gmodsctl.report.diagnostics import Diagnostic, Severity
from gmodsctl.runtime.engine import Engine
from gmodsctl.trace import ops as T
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import RunReport, TraceError, resolve_model_path, run_trace
from gmodsctl.trace.symbols import line_symbols, trace_symbols

OPERATIONS = ("model", "semantics", "start", "assign", "unassign", "event", "achieve", "fail",
              "modify", "create", "remove", "add", "set", "allocate", "reorganize", "expect")

ModelSource = Callable[[Path], "Model | Diagnostic"]
"""How the server gets a trace's model: the open editor buffer, else the file on disk."""


@dataclass
class TraceDoc:
    text: str
    path: str
    load_model: ModelSource
    _trace: T.Trace | None = field(default=None, repr=False)

    @cached_property
    def parsed(self) -> T.Trace | Diagnostic:
        try:
            return parse_trace(self.text, self.path)
        except ParseFailure as f:
            return Diagnostic("syntax", Severity.ERROR, f.message, f.span, f.hint, self.path)

    @cached_property
    def model_path(self) -> Path | None:
        t = self.parsed
        if isinstance(t, Diagnostic):
            return None
        try:
            return resolve_model_path(t)
        except TraceError:
            return None

    @cached_property
    def model(self) -> Model | Diagnostic:
        t = self.parsed
        if isinstance(t, Diagnostic):
            return t
        if self.model_path is None:
            return Diagnostic("trace-model", Severity.ERROR, "the trace names no model "
                              "(add `model \"FILE\"` as its first line)", Span(1, 1, 1, 2),
                              file=self.path)
        found = self.load_model(self.model_path)
        if isinstance(found, Diagnostic):
            line = next((op.line for op in t.ops if isinstance(op, T.ModelRef)), 1)
            return Diagnostic("trace-model", Severity.ERROR,
                              f"model {self.model_path}: {found.message}",
                              Span(line, 1, line, len(self._line(line)) + 1), file=self.path)
        return found

    def _line(self, n: int) -> str:
        lines = self.text.split("\n")
        return lines[n - 1] if 0 < n <= len(lines) else ""

    def run(self, until_line: int | None = None) -> RunReport | None:
        """Run the trace (up to and including ``until_line``), every step, going on after
        a failure so that each failing line gets its diagnostic."""
        t, m = self.parsed, self.model
        if isinstance(t, Diagnostic) or isinstance(m, Diagnostic):
            return None
        if until_line is not None:
            t = T.Trace(t.path, tuple(op for op in t.ops if op.line <= until_line))
        return run_trace(t, m, keep_going=True)

    @cached_property
    def diagnostics(self) -> list[Diagnostic]:
        for stage in (self.parsed, self.model):
            if isinstance(stage, Diagnostic):
                return [stage]
        report = self.run()
        assert report is not None
        out = []
        for s in report.failures:
            text = self._line(s.line)
            start = len(text) - len(text.lstrip())
            out.append(Diagnostic("trace-step", Severity.ERROR,
                                  f"step {s.step} failed: {s.error}{self._suggest(s.error)}",
                                  Span(s.line, start + 1, s.line, len(text.rstrip()) + 1),
                                  file=self.path))
        return out

    def _suggest(self, error: str | None) -> str:
        """A "did you mean" for a misspelt instance, goal or agent in a failing step."""
        m = self.model
        if error is None or isinstance(m, Diagnostic):
            return ""
        found = re.search(r"(?:no instance|no spec goal|unknown agent|no agent) '?([\w\[\]]+)",
                          error)
        if found is None or "did you mean" in error:
            return ""
        name = found.group(1)
        pool = [g.name for g in m.goals] + [a.name for a in m.agents]
        return did_you_mean(name.split("[")[0], pool)

    @cached_property
    def symbols(self) -> list[Occurrence]:
        return trace_symbols(self.text)

    def symbol_at(self, line: int, col: int, instance: bool = True) -> Occurrence | None:
        """The name under the cursor; on ``Goal[3]`` the instance (or, with
        ``instance=False``, its spec goal)."""
        found = [o for o in line_symbols(line, self._line(line)) if o.contains(line, col)]
        found.sort(key=lambda o: (o.kind == "instance") != instance)
        return found[0] if found else None


def engine_after(doc: TraceDoc, line: int) -> Engine | None:
    report = doc.run(until_line=line)
    return report.engine if report is not None else None


def hover(doc: TraceDoc, line: int, col: int) -> tuple[Span, str] | None:
    """For an instance: its state, keys and agents once this line has run."""
    occ = doc.symbol_at(line, col)
    if occ is None:
        return None
    m = doc.model
    if occ.kind == "instance":
        engine = engine_after(doc, line)
        if engine is None:
            return None
        inst = engine.instances.get(occ.name)
        if inst is None:
            return occ.span, f"no instance `{occ.name}` after line {line}"
        values = "\n".join(f"- `{k}` = {v!r}" for k, v in inst.values.items()) or "- no keys"
        agents = ", ".join(f"`{a.agent}` as `{a.role}`" for a in engine.assigned_to(occ.name))
        parent = inst.parent.id if inst.parent is not None else "none (the root)"
        return occ.span, (f"**`{occ.name}`** ({inst.spec}) is **{inst.state}** after line "
                          f"{line}\n\nparent: {parent}\n\n{values}\n\nassigned: "
                          f"{agents or 'nobody'}")
    if isinstance(m, Diagnostic):
        return None
    if occ.kind == "goal" and occ.name in m.goal_index:
        g = m.goal(occ.name)
        return occ.span, f"spec goal `{g.name}` keys ({', '.join(g.keys) or 'none'})"
    if occ.kind == "event":
        ts = [t for t in m.triggers if t.event == occ.name]
        if not ts:
            return None
        return occ.span, "\n".join(f"event `{t.event}`: `{t.source}` {t.arrow} `{t.target}` "
                                   f"({', '.join(t.keys)})" for t in ts)
    return None


def completion(doc: TraceDoc, line: int, col: int) -> list[tuple[str, str]]:
    """(label, kind): operations at the start of a line; then instances live before this
    line, events an instance can raise, keys of the instance or goal on the line."""
    text = doc._line(line)[:col - 1]
    if not text.strip() or re.fullmatch(r"\s*\w*", text):
        return [(op, "keyword") for op in OPERATIONS]
    m = doc.model
    if isinstance(m, Diagnostic):
        return []
    engine = engine_after(doc, line - 1)
    insts = list(engine.instances) if engine is not None else []
    words = text.split()
    if re.match(r"\s*event\s+\w*$", text):
        return sorted({(t.event, "event") for t in m.triggers})
    by = re.search(r"\bevent\s+(\w+).*\bby\s+[\w\[\]]*$", text)
    if by is not None:
        sources = {t.source for t in m.triggers if t.event == by.group(1)}
        return [(i, "instance") for i in insts
                if engine is not None and engine.instances[i].spec in sources]
    inst_on_line = re.search(r"\b(\w+)\[\d+\]", text)
    if re.search(r"[(,]\s*\w*$", text) or (words[0] == "modify" and inst_on_line):
        spec = None
        ev = re.search(r"\bevent\s+(\w+)", text)
        cr = re.search(r"\bcreate\s+(\w+)", text)
        if ev is not None:
            keys = {k for t in m.triggers if t.event == ev.group(1) for k in t.keys}
            return [(k, "key") for k in sorted(keys)]
        if cr is not None:
            spec = cr.group(1)
        elif inst_on_line is not None:
            spec = inst_on_line.group(1)
        if spec in m.goal_index:
            return [(k, "key") for k in m.goal(spec).keys]
    if re.search(r"\]\.\w*$", text) and inst_on_line is not None:
        spec = inst_on_line.group(1)
        return [(k, "key") for k in m.goal(spec).keys] if spec in m.goal_index else []
    if re.search(r"\b(create|count)\s+\w*$", text):
        return [(g.name, "goal") for g in m.goals]
    if re.search(r"\b(assign|unassign|remove agent|set)\s+\w*$", text) or \
            re.search(r"\b(assigned to|notified)\s*\w*$", text):
        return [(a.name, "agent") for a in m.agents]
    if re.search(r"\bas\s+\w*$", text):
        return [(r.name, "role") for r in m.roles]
    return [(i, "instance") for i in insts]
