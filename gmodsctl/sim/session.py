"""A simulation session: the trace operations applied so far, undo/redo, save/load, a
journal on disk, and the extra commands of the REPL. The REPL and the non-interactive
mode are thin layers over :meth:`Session.execute`.

Undo replays the remaining operations from the start (the interpreter is deterministic),
so any number of steps can be undone and redone."""

from __future__ import annotations

import os
from dataclasses import field
from pathlib import Path

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model
from gmodsctl.parse import ParseFailure
from gmodsctl.report.runlog import state_tree, step_lines
from gmodsctl.runtime.constraints import check_instances
from gmodsctl.runtime.engine import Engine, Refused, StepResult
from gmodsctl.semantics.readings import CORRECTED, Semantics
from gmodsctl.trace import ops as T
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import StepLog, apply, check_expect

COMMANDS = {
    "event": "event NAME[(k=v, ...)] by G[n]   raise an event from an active goal",
    "achieve": "achieve G[n]                    mark an active goal achieved",
    "fail": "fail G[n]                       mark an active goal failed",
    "modify": "modify G[n] k=v, ...            goal modification (Eqs. 5.6, 5.7)",
    "create": "create Spec[(k=v)] under G[n]   supervisor create",
    "remove": "remove G[n] | remove agent A    supervisor remove",
    "add": "add agent A [: TYPE] [{...}]    an agent joins",
    "assign": "assign A to G[n] [as ROLE]      create an assignment",
    "unassign": "unassign A from G[n]            remove an assignment",
    "set": "set A possesses|has X = n       change an agent's score or value",
    "allocate": "allocate [with ALG] [seed S]    run an allocation algorithm",
    "reorganize": "reorganize with ALG | off       what happens when an agent is lost",
    "expect": "expect ...                      a check (see docs/traces.md)",
    "start": "start k=v, ...                  instantiate the root",
    "show": "show [G[n]]                     the instance tree, or one instance",
    "agents": "agents                          agents and their values",
    "assignments": "assignments                     who is working on what",
    "events": "events                          what each active goal may raise",
    "check": "check                           Constraints 5.2-5.5 now",
    "verify": "verify                          the verifier on this model",
    "undo": "undo [n]                        undo the last n operations",
    "redo": "redo [n]                        redo undone operations",
    "save": "save FILE.trace                 the session as a replayable trace",
    "load": "load FILE.trace [--discard]     replace the session by a trace (asks over "
            "unsaved work)",
    "history": "history                         the operations so far",
    "help": "help [cmd]                      this list, or one command",
    "quit": "quit                            leave (Ctrl-D)",
}


@dataclass
class Reply:
    text: str
    ok: bool = True
    changed: bool = False


@dataclass
class Session:
    model: Model
    model_path: str
    semantics: Semantics = CORRECTED
    journal: Path | None = None
    ops: list[T.Op] = field(default_factory=list)
    redo_stack: list[T.Op] = field(default_factory=list)
    saved_len: int = 0
    last: StepResult | None = None

    def __post_init__(self) -> None:
        self.engine = self._fresh()

    def _fresh(self) -> Engine:
        return Engine(self.model, self.semantics)

    @property
    def dirty(self) -> bool:
        return len(self.ops) != self.saved_len

    # ---- journal -------------------------------------------------------------------------
    def _journal(self, line: str) -> None:
        if self.journal is None:
            return
        with open(self.journal, "a", encoding="utf-8") as f:
            f.write(line + "\n")
            f.flush()
            os.fsync(f.fileno())

    def _rewrite_journal(self) -> None:
        if self.journal is None:
            return
        tmp = self.journal.with_suffix(self.journal.suffix + ".tmp")
        tmp.write_text("".join(T.source_text(op) + "\n" for op in self.ops), encoding="utf-8")
        os.replace(tmp, self.journal)

    # ---- commands -----------------------------------------------------------------------
    OPERATION_WORDS = ("remove", "start", "expect", "event")
    """Words that are both a command name here and a trace operation: operations."""

    def is_command(self, word: str) -> bool:
        """A simulator command (``save``, ``undo``, ...), not a trace operation."""
        return hasattr(self, f"cmd_{word}") and word not in self.OPERATION_WORDS

    def execute(self, line: str) -> Reply:
        text = line.strip()
        if not text or text.startswith("//"):
            return Reply("")
        word, _, rest = text.partition(" ")
        handler = getattr(self, f"cmd_{word}", None)
        if handler is not None and word not in self.OPERATION_WORDS:
            reply: Reply = handler(rest.strip())
            return reply
        return self.operation(text)

    def operation(self, text: str) -> Reply:
        try:
            trace = parse_trace(text, "<sim>")
        except ParseFailure as f:
            return Reply(f"error: {f.message} (column {f.span.col}); try `help`", ok=False)
        out: list[str] = []
        ok = True
        changed = False
        for op in trace.ops:
            if isinstance(op, T.ModelRef | T.SemanticsOp):
                out.append("(model and semantics are fixed for a session)")
                continue
            if isinstance(op, T.Expect):
                err = check_expect(self.engine, op, self.last)
                out.append("ok" if err is None else f"expect failed: {err}")
                ok = ok and err is None
                continue
            if isinstance(op, T.ExpectRefused):
                snapshot_engine = self._replay(self.ops)
                try:
                    apply(snapshot_engine, op.op)
                    out.append("expect failed: the operation was carried out")
                    ok = False
                except Refused as r:
                    out.append(f"ok (refused: {r.reason})")
                continue
            try:
                res = apply(self.engine, op)
            except Refused as r:
                out.append(f"refused: {r.reason} (nothing changed)")
                ok = False
                continue
            self.last = res
            self.ops.append(op)
            self.redo_stack.clear()
            self._journal(T.source_text(op))
            changed = True
            log = StepLog(len(self.ops), 0, T.source_text(op), "op", result=res)
            lines = step_lines(self.engine, log)[1:]
            out.extend(x.strip() for x in lines)
            found = check_instances(self.model, self.engine.instances.values())
            if found:
                out.append(f"constraint violated: {found[0]}")
        return Reply("\n".join(out) if out else "ok", ok, changed)

    def _replay(self, ops: list[T.Op]) -> Engine:
        e = self._fresh()
        self.last = None
        for op in ops:
            self.last = apply(e, op)
        return e

    def cmd_undo(self, arg: str) -> Reply:
        n = int(arg) if arg.isdigit() else 1
        if not self.ops:
            return Reply("nothing to undo", ok=False)
        n = min(n, len(self.ops))
        for _ in range(n):
            self.redo_stack.append(self.ops.pop())
        self.engine = self._replay(self.ops)
        self._rewrite_journal()
        return Reply(f"undid {n} operation(s); {len(self.ops)} remain", changed=True)

    def cmd_redo(self, arg: str) -> Reply:
        n = int(arg) if arg.isdigit() else 1
        if not self.redo_stack:
            return Reply("nothing to redo", ok=False)
        done = []
        for _ in range(min(n, len(self.redo_stack))):
            op = self.redo_stack.pop()
            try:
                self.last = apply(self.engine, op)
            except Refused as r:  # cannot happen: the same ops replay the same way
                return Reply(f"refused on redo: {r.reason}", ok=False)
            self.ops.append(op)
            self._journal(T.source_text(op))
            done.append(T.source_text(op))
        return Reply("redid: " + "; ".join(done), changed=True)

    def cmd_show(self, arg: str) -> Reply:
        if not arg:
            return Reply(state_tree(self.engine))
        inst = self.engine.instances.get(arg)
        if inst is None:
            return Reply(f"no instance {arg}", ok=False)
        who = ", ".join(f"{a.agent} as {a.role}" for a in self.engine.assigned_to(arg))
        from gmodsctl.report.runlog import values_text

        lines = [f"{inst.id}  {inst.state}  spec {inst.spec}",
                 f"  values   {values_text(inst) or '-'}",
                 f"  init     {inst.init or '-'}",
                 f"  trigger  {inst.trigger} {inst.trig or ''}".rstrip(),
                 f"  mod      {inst.mod or '-'}",
                 f"  parent   {inst.parent.id if inst.parent else '-'}",
                 f"  children {', '.join(c.id for c in inst.children) or '-'}",
                 f"  assigned {who or '-'}"]
        return Reply("\n".join(lines))

    def cmd_agents(self, arg: str) -> Reply:
        lines = []
        for a in self.engine.org.agents.values():
            pos = ", ".join(f"{k}={v:g}" for k, v in a.possesses.items())
            has = ", ".join(f"{k}={v:g}" for k, v in a.has.items())
            lines.append(f"{a.name}" + (f" : {a.type}" if a.type else "") +
                         (f"  possesses {pos}" if pos else "") + (f"  has {has}" if has else ""))
        return Reply("\n".join(lines) or "no agents")

    def cmd_assignments(self, arg: str) -> Reply:
        rows = [f"{a.agent} as {a.role} -> {a.goal}" for a in self.engine.org.assignments]
        return Reply("\n".join(rows) or "no assignments")

    def cmd_events(self, arg: str) -> Reply:
        lines = []
        for inst in self.engine.instances.values():
            if inst.state.value != "active":
                continue
            for t in self.model.triggers_from.get(inst.spec, ()):
                keys = f"({', '.join(f'{k}=...' for k in t.keys)})" if t.keys else ""
                lines.append(f"event {t.event}{keys} by {inst.id}   "
                             f"({'creates' if t.positive else 'removes'} {t.target})")
        return Reply("\n".join(lines) or "no active goal can raise an event")

    def cmd_check(self, arg: str) -> Reply:
        found = check_instances(self.model, self.engine.instances.values())
        if not found:
            return Reply(f"C5.2-C5.5 hold at all {len(self.engine.instances)} instances")
        return Reply("\n".join(str(v) for v in found), ok=False)

    def cmd_verify(self, arg: str) -> Reply:
        from gmodsctl.report.verify import render_text
        from verifier.run import Options, verify_model

        rep = verify_model(self.model, self.model_path, self.semantics,
                           Options(bmc_budget_s=10.0))
        return Reply(render_text(rep, None, False), ok=not rep.violated)

    def cmd_history(self, arg: str) -> Reply:
        return Reply("\n".join(f"{i:>3}  {T.source_text(op)}" for i, op in enumerate(self.ops, 1))
                     or "no operations yet")

    def trace_text(self) -> str:
        lines = [f'model "{self.model_path}"']
        if self.semantics is not CORRECTED:
            lines.append(f"semantics {self.semantics.name}")
        lines += [T.source_text(op) for op in self.ops]
        return "\n".join(lines) + "\n"

    def cmd_save(self, arg: str) -> Reply:
        if not arg:
            return Reply("save needs a file name", ok=False)
        path = Path(arg)
        model_abs = Path(self.model_path).resolve()
        rel = os.path.relpath(model_abs, path.resolve().parent)
        text = self.trace_text().replace(f'model "{self.model_path}"',
                                         f'model "{Path(rel).as_posix()}"', 1)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
        self.saved_len = len(self.ops)
        return Reply(f"saved {len(self.ops)} operations to {path}")

    def cmd_load(self, arg: str) -> Reply:
        """Replace the session by a trace; over unsaved work only with ``--discard``
        (the REPL asks first)."""
        words = arg.split()
        discard = "--discard" in words
        arg = " ".join(w for w in words if w != "--discard")
        if self.dirty and not discard:
            return Reply(f"{len(self.ops) - self.saved_len} unsaved operations would be "
                         f"replaced: save them first, or `load {arg} --discard`", ok=False)
        try:
            text = Path(arg).read_text(encoding="utf-8")
            trace = parse_trace(text, arg)
        except (OSError, ParseFailure) as err:
            return Reply(f"cannot load {arg}: {err}", ok=False)
        return self.load_ops(trace)

    def load_ops(self, trace: T.Trace) -> Reply:
        """Apply a trace's operations until the first failure (a counterexample opens at
        its failing step)."""
        self.ops, self.redo_stack = [], []
        self.engine = self._fresh()
        self.last = None
        out = []
        for op in trace.ops:
            if isinstance(op, T.ModelRef | T.SemanticsOp):
                continue
            r = self.operation(T.source_text(op))
            if not r.ok or "constraint violated" in r.text:
                out.append(f"stopped at line {op.line}: {T.source_text(op)}")
                out.append(r.text)
                break
        self._rewrite_journal()
        out.append(f"{len(self.ops)} operations loaded")
        return Reply("\n".join(out))

    def cmd_help(self, arg: str) -> Reply:
        if arg:
            return Reply(COMMANDS.get(arg, f"no command {arg}"), ok=arg in COMMANDS)
        return Reply("\n".join(COMMANDS.values()))
