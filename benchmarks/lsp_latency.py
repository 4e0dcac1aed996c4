"""Language-server latency: how long after a change to a model its diagnostics arrive,
measured over the real protocol (``gmodsctl lsp`` as a subprocess, JSON-RPC on stdio),
median and worst of 20 edits in a role and 20 in the goal tree; after each edit, the
first request of each kind (hover, definition, references, completion: the kind asked
first rotates, so that every kind is timed as the first request after an edit); edits
that add and remove a line (near the top, inside the goal tree: every later line moves)
with the first hover after one; and, beside it, the in-process ``lint_text``.

Targets (issue 15): diagnostics within 100 ms of a change on a 1,000-goal file. Issue 24,
at 10,000 goals: every edit <= 100 ms median, <= 250 ms worst; each request <= 50 ms,
the first after an edit included; didOpen <= 1 s; memory <= 300 MB.
Run: python benchmarks/lsp_latency.py [goals]
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from lint_scale import generate  # noqa: E402

from gmodsctl.check.lint import lint_text  # noqa: E402


class Client:
    """The smallest LSP client: Content-Length framed JSON-RPC over a pipe."""

    def __init__(self) -> None:
        self.proc = subprocess.Popen([sys.executable, "-m", "gmodsctl.cli", "lsp"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.next_id = 0

    def send(self, method: str, params: Any, request: bool = False) -> int | None:
        msg: dict[str, Any] = {"jsonrpc": "2.0", "method": method, "params": params}
        if request:
            self.next_id += 1
            msg["id"] = self.next_id
        body = json.dumps(msg).encode()
        assert self.proc.stdin is not None
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()
        return msg.get("id")

    def read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        length = 0
        while True:
            line = self.proc.stdout.readline()
            if line in (b"\r\n", b""):
                break
            if line.lower().startswith(b"content-length:"):
                length = int(line.split(b":")[1])
        return json.loads(self.proc.stdout.read(length))

    def until(self, method: str | None = None, id_: int | None = None) -> dict[str, Any]:
        while True:
            msg = self.read()
            if method is not None and msg.get("method") == method:
                return msg
            if id_ is not None and msg.get("id") == id_ and "method" not in msg:
                return msg


def main(goals: int) -> None:
    text = generate(goals)
    n = text.count("goal ")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.gmods"
        path.write_text(text)
        uri = path.as_uri()
        c = Client()
        rid = c.send("initialize", {"processId": None, "rootUri": None, "capabilities": {}},
                     True)
        c.until(id_=rid)
        c.send("initialized", {})
        t_open = time.perf_counter()
        c.send("textDocument/didOpen", {"textDocument": {
            "uri": uri, "languageId": "gmods", "version": 1, "text": text}})
        c.until("textDocument/publishDiagnostics")
        opened = time.perf_counter() - t_open
        figures = []
        edits = (("a role (outside the goal tree)", "achieves Lead0", "achieves Laed0"),
                 ("a goal in the tree", "goal Task0_1(mission, spot)",
                  "goal Task0_1(mission, spott)"))
        version = 1
        kinds = ("hover", "definition", "references", "completion")
        first: dict[str, list[float]] = {k: [] for k in kinds}
        later: dict[str, list[float]] = {k: [] for k in kinds}
        n_edit = 0
        for label, old, typo in edits:
            waits = []
            for k in range(20):
                # alternate a typo (diagnostics) and its fix (none)
                version += 1
                new = text.replace(old, typo) if k % 2 == 0 else text
                t0 = time.perf_counter()
                c.send("textDocument/didChange", {
                    "textDocument": {"uri": uri, "version": version},
                    "contentChanges": [{"text": new}]})
                msg = c.until("textDocument/publishDiagnostics")
                waits.append(time.perf_counter() - t0)
                assert (len(msg["params"]["diagnostics"]) > 0) == (k % 2 == 0), msg
                order = kinds[n_edit % 4:] + kinds[:n_edit % 4]
                n_edit += 1
                for i, kind in enumerate(order):
                    took = request(c, uri, new, kind)
                    (first if i == 0 else later)[kind].append(took)
            figures.append((label, waits))
        shifts: dict[str, list[float]] = {}   # edits that change the number of lines
        middle = f"        goal Task{max(n // 22, 1)}_3(mission, spot)\n"
        for where, anchor in (("near the top", "model bench\n"),
                              ("inside the goal tree", middle)):
            at = text.index(anchor) + len(anchor)
            for k in range(6):   # Enter, then Backspace
                version += 1
                new = text[:at] + "\n" + text[at:] if k % 2 == 0 else text
                t0 = time.perf_counter()
                c.send("textDocument/didChange", {
                    "textDocument": {"uri": uri, "version": version},
                    "contentChanges": [{"text": new}]})
                c.until("textDocument/publishDiagnostics")
                shifts.setdefault(where, []).append(time.perf_counter() - t0)
                if k == 4:
                    took = request(c, uri, new, "hover")
                    shifts.setdefault(f"hover after a line added {where}", []).append(took)
        typing: list[float] = []     # a new goal typed key by key inside the tree
        at = text.index(middle) + len(middle)
        typed = "        goal Added(mission)"
        for k in range(len(typed) + 1):
            version += 1
            new = text[:at] + typed[:k] + "\n" + text[at:]   # Enter first, then the keys
            t0 = time.perf_counter()
            c.send("textDocument/didChange", {
                "textDocument": {"uri": uri, "version": version},
                "contentChanges": [{"text": new}]})
            c.until("textDocument/publishDiagnostics")
            typing.append(time.perf_counter() - t0)
        version += 1
        c.send("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                          "contentChanges": [{"text": text}]})
        c.until("textDocument/publishDiagnostics")
        outline: list[tuple[str, float]] = []   # documentSymbol (outline, breadcrumbs)
        for label in ("first", "again (same version)", "after an edit (a role)"):
            if label.startswith("after"):
                version += 1
                c.send("textDocument/didChange", {
                    "textDocument": {"uri": uri, "version": version},
                    "contentChanges": [{"text": text.replace(*edits[0][1:])}]})
                c.until("textDocument/publishDiagnostics")
            t0 = time.perf_counter()
            rid = c.send("textDocument/documentSymbol", {"textDocument": {"uri": uri}}, True)
            got = c.until(id_=rid)
            outline.append((label, time.perf_counter() - t0))
            assert isinstance(got.get("result"), list) and got["result"], got.get("error")
        peak_kb = 0
        try:
            status = Path(f"/proc/{c.proc.pid}/status").read_text()
            peak_kb = int(next(ln.split()[1] for ln in status.splitlines()
                               if ln.startswith("VmHWM:")))
        except (OSError, StopIteration, ValueError):
            pass
        rid = c.send("shutdown", None, True)
        c.until(id_=rid)
        c.send("exit", None)
        c.proc.wait(timeout=10)
    t0 = time.perf_counter()
    lint_text(text)
    inproc = time.perf_counter() - t0
    print(f"{n} goals, {text.count(chr(10))} lines; lint_text in process "
          f"{inproc * 1000:.1f} ms")
    print(f"  didOpen -> diagnostics {opened * 1000:.0f} ms (target 1 s); server peak "
          f"memory {peak_kb / 1024:.0f} MB (target 300 MB)")
    for label, waits in figures:
        print(f"  edit in {label}: change -> diagnostics median "
              f"{statistics.median(waits) * 1000:.1f} ms, worst {max(waits) * 1000:.1f} ms "
              "(target 100 ms median, 250 ms worst)")
    for where, waits in shifts.items():
        if where.startswith("hover"):
            print(f"  {where}: {waits[0] * 1000:.1f} ms (target 50 ms)")
            continue
        print(f"  a line added or removed {where} (every later line moves): median "
              f"{statistics.median(waits) * 1000:.0f} ms, worst {max(waits) * 1000:.0f} ms "
              "(target 100 ms median, 250 ms worst; docs/editors.md)")
    print(f"  a goal line typed key by key inside the tree ({len(typing)} versions, most do "
          f"not parse): median {statistics.median(typing) * 1000:.0f} ms, worst "
          f"{max(typing) * 1000:.0f} ms (target 100 ms median, 250 ms worst)")
    print("  document symbols (the whole outline; includes this client reading the JSON): "
          + ", ".join(f"{label} {took * 1000:.0f} ms" for label, took in outline))
    for kind in first:
        print(f"  {kind:<10}: first request after an edit median "
              f"{statistics.median(first[kind]) * 1000:.1f} ms, worst "
              f"{max(first[kind]) * 1000:.1f} ms; later requests median "
              f"{statistics.median(later[kind]) * 1000:.1f} ms (target 50 ms)")


def request(c: Client, uri: str, text: str, kind: str) -> float:
    """One request at a fixed place: hover on a goal's name, definition and references
    of a goal named in a trigger, completion after a role's ``achieves``."""
    if kind == "completion":
        at = text.index("achieves ", text.index("role Worker3")) + len("achieves ")
    elif kind == "hover":
        at = text.index("goal Task0_1") + len("goal ") + 1
    else:
        at = text.index("-> Task0_2") + len("-> ") + 1
    line = text.count("\n", 0, at)
    col = at - (text.rfind("\n", 0, at) + 1)
    method = {"hover": "textDocument/hover", "definition": "textDocument/definition",
              "references": "textDocument/references",
              "completion": "textDocument/completion"}[kind]
    params: dict[str, Any] = {"textDocument": {"uri": uri},
                              "position": {"line": line, "character": col}}
    if kind == "references":
        params["context"] = {"includeDeclaration": True}
    t0 = time.perf_counter()
    rid = c.send(method, params, True)
    got = c.until(id_=rid)
    took = time.perf_counter() - t0
    assert got.get("result"), (kind, got)
    return took

if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
