"""The interactive loop (prompt_toolkit): completion of commands, instances, events, keys
and agents; a history file; Ctrl-C cancels the line; Ctrl-D leaves, offering to save."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from prompt_toolkit import PromptSession
from prompt_toolkit.completion import CompleteEvent, Completer, Completion
from prompt_toolkit.document import Document
from prompt_toolkit.history import FileHistory, InMemoryHistory

from gmodsctl.sim.session import COMMANDS, Session

_TAKES_INSTANCE = {"achieve", "fail", "modify", "remove", "show", "by", "under", "to", "from",
                   "of"}


class SimCompleter(Completer):
    def __init__(self, session: Session) -> None:
        self.s = session

    def get_completions(self, document: Document, complete_event: CompleteEvent
                        ) -> Iterable[Completion]:
        text = document.text_before_cursor
        words = text.split()
        current = "" if text.endswith(" ") else (words[-1] if words else "")
        before = words[:-1] if current else words
        for option in self.options(before):
            if option.startswith(current):
                yield Completion(option, start_position=-len(current))

    def options(self, before: list[str]) -> list[str]:
        e = self.s.engine
        if not before:
            return sorted(COMMANDS)
        last = before[-1]
        instances = list(e.instances)
        agents = list(e.org.agents)
        if before[0] == "event" and len(before) == 1:
            return sorted({t.event for i in e.instances.values() if i.state.value == "active"
                           for t in self.s.model.triggers_from.get(i.spec, ())})
        if before[0] == "event" and last != "by" and len(before) == 2:
            return ["by"]
        if last in _TAKES_INSTANCE:
            return instances
        if before[0] == "modify" and len(before) >= 2 and before[1] in e.instances:
            return [f"{k}=" for k in e.instances[before[1]].values]
        if before[0] in ("assign", "unassign", "set") and len(before) == 1:
            return agents
        if before[0] == "assign" and len(before) == 2:
            return ["to"]
        if before[0] == "unassign" and len(before) == 2:
            return ["from"]
        if before[0] == "remove" and len(before) == 1:
            return ["agent", *instances]
        if before[0] == "remove" and last == "agent":
            return agents
        if before[0] == "create" and len(before) == 1:
            return [g.name for g in self.s.model.goals]
        if before[0] == "help":
            return sorted(COMMANDS)
        return []


def _leave(session: Session, prompt: PromptSession[str], echo: Any) -> int:
    """Before leaving, offer to save unsaved work (the journal keeps it either way)."""
    if session.dirty:
        try:
            answer = prompt.prompt("save this session before leaving? file (empty: no): ")
        except (EOFError, KeyboardInterrupt):
            answer = ""
        if answer.strip():
            echo(session.execute(f"save {answer.strip()}").text)
    return 0


def run_repl(session: Session, history_file: Path | None, input: Any = None,
             output: Any = None, echo: Any = print) -> int:
    history = FileHistory(str(history_file)) if history_file is not None else InMemoryHistory()
    prompt: PromptSession[str] = PromptSession(history=history,
                                               completer=SimCompleter(session),
                                               input=input, output=output)
    echo(f"gmodsctl sim {session.model_path} - `help` lists the commands, Ctrl-D leaves")
    while True:
        try:
            line = prompt.prompt("sim> ")
        except KeyboardInterrupt:
            continue  # Ctrl-C cancels the line
        except EOFError:
            return _leave(session, prompt, echo)
        if line.strip() in ("quit", "exit"):
            return _leave(session, prompt, echo)  # quit and Ctrl-D behave alike
        words = line.split()
        if words and words[0] == "load" and session.dirty and "--discard" not in words:
            try:
                answer = prompt.prompt(f"{len(session.ops) - session.saved_len} unsaved "
                                       "operations would be replaced; load anyway? [y/N] ")
            except (EOFError, KeyboardInterrupt):
                answer = ""
            if answer.strip().lower() not in ("y", "yes"):
                echo("not loaded (save first, or answer y)")
                continue
            line = line.rstrip() + " --discard"
        reply = session.execute(line)
        if reply.text:
            echo(reply.text)
