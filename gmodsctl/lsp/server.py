"""``gmodsctl lsp``: the Language Server Protocol over stdio (pygls).

A thin layer: every answer comes from :mod:`gmodsctl.lsp.model_doc` or
:mod:`gmodsctl.lsp.trace_doc`, which are pure functions of the documents; this module
converts positions and types and keeps the open documents (docs/editors.md).
"""

from __future__ import annotations

import asyncio
import heapq
import inspect
import json
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlparse
from urllib.request import pathname2url

from lsprotocol import types as L
from pygls.exceptions import JsonRpcException, JsonRpcInternalError
from pygls.lsp.server import LanguageServer
from pygls.protocol import LanguageServerProtocol, lsp_method

from gmodsctl import __version__
from gmodsctl.check.checkers import RuleCache
from gmodsctl.check.lint import config_for, lint_text
from gmodsctl.check.results import ConfigError
from gmodsctl.format import format_text
from gmodsctl.lsp import model_doc as MD
from gmodsctl.lsp import trace_doc as TD
from gmodsctl.lsp.files import LIVE_LIMIT, Unreadable, read_text
from gmodsctl.lsp.stdio import ReadAhead
from gmodsctl.model import Model
from gmodsctl.model.span import Span
from gmodsctl.parse.gmods import IncrementalParser
from gmodsctl.parse.symbols import IncrementalIndex, Occurrence
from gmodsctl.report.diagnostics import Diagnostic, Severity

_SEVERITY = {Severity.ERROR: L.DiagnosticSeverity.Error,
             Severity.WARNING: L.DiagnosticSeverity.Warning,
             Severity.NOTE: L.DiagnosticSeverity.Information}
_SYMBOL_KIND = {"goal": L.SymbolKind.Class, "key": L.SymbolKind.Field,
                "event": L.SymbolKind.Event, "capability": L.SymbolKind.Interface,
                "attribute": L.SymbolKind.Property, "characteristic": L.SymbolKind.Property,
                "table": L.SymbolKind.Array, "pmf": L.SymbolKind.Function,
                "role": L.SymbolKind.Module, "agenttype": L.SymbolKind.Struct,
                "agent": L.SymbolKind.Object, "property": L.SymbolKind.Boolean,
                "model": L.SymbolKind.File, "variable": L.SymbolKind.Variable}
_COMPLETION_KIND = {"keyword": L.CompletionItemKind.Keyword, "goal": L.CompletionItemKind.Class,
                    "key": L.CompletionItemKind.Field, "event": L.CompletionItemKind.Event,
                    "instance": L.CompletionItemKind.Value, "role": L.CompletionItemKind.Module,
                    "agent": L.CompletionItemKind.Variable, "pmf": L.CompletionItemKind.Function}
_WORKSPACE_LIMIT = 2000
"""At most this many ``.gmods`` files are read for workspace symbols."""


def path_of(uri: str) -> Path:
    parsed = urlparse(uri)
    return Path(unquote(parsed.path)) if parsed.scheme in ("file", "") else Path(parsed.path)


def uri_of(path: Path) -> str:
    return "file://" + pathname2url(str(path.resolve()))


def to_range(s: Span) -> L.Range:
    if s.line <= 0:
        return L.Range(L.Position(0, 0), L.Position(0, 0))
    return L.Range(L.Position(s.line - 1, max(s.col - 1, 0)),
                   L.Position(max(s.end_line - 1, 0), max(s.end_col - 1, 0)))


def to_diagnostic(d: Diagnostic) -> L.Diagnostic:
    message = d.message + (f"\nhint: {d.hint}" if d.hint else "")
    return L.Diagnostic(to_range(d.span), message, severity=_SEVERITY[d.severity], code=d.code,
                        source="gmodsctl")


class Refusal(JsonRpcException):
    """A request the server answers with an error in words: no traceback in the response,
    no pop-up (LSP's RequestFailed)."""

    CODE = -32803


class InvalidParams(Refusal):
    CODE = -32602


MAX_POSITION = 2 ** 31 - 1


class _Answered:
    """A request already answered with an error (pygls's dispatcher ignores it)."""

    jsonrpc = "answered"


class RawResult:
    """A result already in JSON (the outline of a large model: built from the JSON of
    its entries, kept across versions, instead of one object per entry serialised on
    every request)."""

    __slots__ = ("json",)

    def __init__(self, json_text: str) -> None:
        self.json = json_text


class GmodsProtocol(LanguageServerProtocol):
    """pygls's protocol, but a change to a document that was never opened is logged and
    ignored (pygls raises KeyError, shown as a pop-up), and a request whose parameters do
    not validate (a negative position, one beyond 2**31) gets an error response (pygls
    answers nothing: the client waits forever)."""

    def structure_message(self, data: dict[str, Any]) -> Any:
        try:
            return super().structure_message(data)
        except JsonRpcException as err:
            if isinstance(data, dict) and "id" in data and "method" in data:
                cause: BaseException | None = err.__cause__
                while isinstance(cause, BaseExceptionGroup) and cause.exceptions:
                    cause = cause.exceptions[0]   # cattrs' grouped errors: the first leaf
                why = str(cause).splitlines()[0] if cause is not None else err.message
                self._send_response(data["id"], None, InvalidParams(
                    f"invalid parameters of {data['method']}: {why}").to_response_error())
                return _Answered()
            raise

    def _send_response(self, msg_id: Any, result: Any | None = None,
                       error: Any | None = None) -> None:
        """pygls's, but a :class:`RawResult` is written as it is."""
        if error is not None or not isinstance(result, RawResult):
            super()._send_response(msg_id, result, error)
            return
        self._result_types.pop(msg_id, None)
        body = f'{{"id":{json.dumps(msg_id)},"jsonrpc":"2.0","result":{result.json}}}'
        if self.writer is None:
            return
        data = body.encode("utf-8")
        if getattr(self, "_include_headers", True):
            data = b"Content-Length: %d\r\nContent-Type: %s; charset=utf-8\r\n\r\n" % (
                len(data), self.CONTENT_TYPE.encode()) + data
        try:                                    # (as pygls's _send_data)
            got = self.writer.write(data)
            if inspect.isawaitable(got):
                asyncio.ensure_future(got)
        except BrokenPipeError:
            raise
        except Exception as err:  # noqa: BLE001 - reported, as pygls does
            self._server._report_server_error(err, JsonRpcInternalError)

    @lsp_method(L.TEXT_DOCUMENT_DID_CHANGE)
    def lsp_text_document__did_change(self, params: L.DidChangeTextDocumentParams
                                      ) -> Any:
        uri = params.text_document.uri
        if unquote(uri) not in self.workspace.text_documents and \
                uri not in self.workspace.text_documents:
            self._server.window_log_message(L.LogMessageParams(
                L.MessageType.Warning, f"gmodsctl: ignored a change to {uri}, which is not "
                "open (didOpen comes first)"))
            return
        yield from super().lsp_text_document__did_change(params)


class GmodsServer(LanguageServer):
    """Keeps one analysis per open document and version, and the last model of each
    ``.gmods`` that parsed (completion while typing needs names from it)."""

    def __init__(self) -> None:
        super().__init__("gmodsctl", __version__, protocol_cls=GmodsProtocol)
        self.models: dict[str, MD.ModelDoc] = {}
        self.last_good: dict[str, MD.ModelDoc] = {}
        self.traces: dict[str, TD.TraceDoc] = {}
        self.parsers: dict[str, IncrementalParser] = {}
        self.indexers: dict[str, IncrementalIndex] = {}
        self.rule_caches: dict[str, RuleCache] = {}
        self.outlines: dict[str, MD.OutlineCache] = {}
        self._settle: asyncio.TimerHandle | None = None

    def text(self, uri: str) -> str:
        """An open document's text; a document that is not open is read from disk only
        as the CLI reads files (regular, limited, UTF-8). Too large to analyse live, or
        unreadable: the request is refused in words."""
        if uri in self.workspace.text_documents or unquote(uri) in \
                self.workspace.text_documents:
            text = self.workspace.get_text_document(uri).source
        else:
            try:
                text = read_text(path_of(uri))
            except Unreadable as err:
                raise Refusal(f"{uri} is not open and cannot be read: {err}") from None
        if len(text) > LIVE_LIMIT:
            raise Refusal(too_large(len(text)))
        return text

    def report_server_error(self, error: Exception, source: Any) -> None:
        """Refusals are answered in the response; nothing else pops up either: it is
        logged (the client's output panel)."""
        if isinstance(error, Refusal):
            return
        self.window_log_message(L.LogMessageParams(
            L.MessageType.Error, f"gmodsctl: {type(error).__name__}: {error}"))

    def is_trace(self, uri: str) -> bool:
        return uri.endswith(".trace")

    def model_doc(self, uri: str) -> MD.ModelDoc:
        text = self.text(uri)
        doc = self.models.get(uri)
        if doc is None or doc.text != text:
            path = path_of(uri)
            doc = MD.ModelDoc(text, str(path), _config(path),
                              self.parsers.setdefault(uri, IncrementalParser()),
                              self.indexers.setdefault(uri, IncrementalIndex()),
                              self.rule_caches.setdefault(uri, RuleCache()),
                              self.outlines.setdefault(uri, MD.OutlineCache()))
            self.models[uri] = doc
            if doc.model is not None:
                self.last_good[uri] = doc
        return doc

    def trace_doc(self, uri: str) -> TD.TraceDoc:
        text = self.text(uri)
        doc = self.traces.get(uri)
        if doc is None or doc.text != text:
            doc = TD.TraceDoc(text, str(path_of(uri)), self.load_model)
            self.traces[uri] = doc
        return doc

    def load_model(self, path: Path) -> Model | Diagnostic:
        """A trace's model: the editor's buffer when it is open, else the file (a
        regular file within the limits: a `model` line naming a device, a FIFO or
        /dev/stdin is a diagnostic, never a read)."""
        uri = uri_of(path)
        try:
            if uri in self.workspace.text_documents:
                lint = self.model_doc(uri).lint
            else:
                lint = lint_text(read_text(path), str(path))
        except Unreadable as err:
            return Diagnostic("trace-model", Severity.ERROR, f"cannot read it: {err}")
        except Refusal as err:
            return Diagnostic("trace-model", Severity.ERROR, err.message)
        if lint.model is None:
            first = lint.diagnostics[0] if lint.diagnostics else None
            why = f"line {first.span.line}: {first.message}" if first else "does not parse"
            return Diagnostic("trace-model", Severity.ERROR, why)
        return lint.model

    def publish(self, uri: str) -> None:
        """Analyse a document and publish its diagnostics, with the cyclic collector off.

        An analysis allocates up to a model's worth of objects (at 10,000 goals, copies of
        every declaration when lines move). With the collector on, the first collection
        after the parser (which keeps it off while it reads) walked all of them: 100-290
        ms of an edit at 10,000 goals. The analysis makes no reference cycles (tested on
        every model of the corpus, edited), so a model document that analysed is frozen
        (``gc.freeze``) before the collector comes back: its objects are never walked,
        and die by reference count when a later version replaces them. One that did not
        analyse is left to the collector: a failure may leave a traceback's cycles."""
        import gc

        was_enabled = gc.isenabled()
        gc.disable()
        try:
            if self._publish(uri):
                gc.freeze()
        finally:
            if was_enabled:
                gc.enable()
        if not self.is_trace(uri):
            # traces on this model see the new version, with the collector on (replaying
            # a trace is not covered by the no-cycles test of an analysis)
            for t in list(self.traces):
                if t in self.workspace.text_documents:
                    self.traces.pop(t, None)
                    self.publish_trace(t)
        self.settle_later()

    def _publish(self, uri: str) -> bool:
        """:meth:`publish`; True when it analysed a model document into a model."""
        try:
            size = len(self.workspace.get_text_document(uri).source) \
                if uri in self.workspace.text_documents else 0
        except Exception:   # noqa: BLE001 - a document pygls cannot give: nothing to say
            return False
        if size > LIVE_LIMIT:
            self.text_document_publish_diagnostics(L.PublishDiagnosticsParams(uri, [
                to_diagnostic(Diagnostic("limit", Severity.WARNING, too_large(size),
                                         Span(1, 1, 1, 2)))]))
            return False
        if self.is_trace(uri):
            found = self.trace_doc(uri).diagnostics
        else:
            found = self.model_doc(uri).diagnostics
        self.text_document_publish_diagnostics(L.PublishDiagnosticsParams(
            uri, [to_diagnostic(d) for d in found]))
        if self.is_trace(uri):
            return False
        self.warm(uri)
        doc = self.models.get(uri)
        return doc is not None and doc.model is not None

    def warm(self, uri: str) -> None:
        """A model's first version, once its diagnostics are out: build its symbol index
        now, so that the first request does not pay for the whole model (later versions
        update it for what an edit changed, in the first request). Run inside
        :meth:`publish`, so what it builds is frozen with the model. The name tables
        (what definition and references read) are built after, a step at a time
        between messages (:meth:`SymbolIndex.warm_steps`): an edit that arrives
        meanwhile goes first (docs/editors.md)."""
        indexer = self.indexers.get(uri)
        doc = self.models.get(uri)
        if indexer is None or indexer.ready or doc is None:
            return
        try:
            index = doc.index
            if index is None:
                return
            try:
                loop = asyncio.get_running_loop()
            except RuntimeError:      # no event loop (a direct call): all of it now
                index.warm()
                return
            loop.call_soon(self._warm_step, index.warm_steps())
        except Exception:  # noqa: BLE001 - a request computes it again and reports
            return

    def _warm_step(self, steps: Iterator[None]) -> None:
        """One step of a name-table warm, unless a message is waiting on stdin: then the
        step waits (``WARM_WAIT``) and the message is read and handled first."""
        loop = asyncio.get_running_loop()
        if STDIN[0] is not None and STDIN[0].pending():
            loop.call_later(WARM_WAIT, self._warm_step, steps)
            return
        try:
            next(steps)
        except StopIteration:
            return
        except Exception:  # noqa: BLE001 - a request computes it again and reports
            return
        loop.call_soon(self._warm_step, steps)

    def settle_later(self) -> None:
        """:func:`settle_heap` once no analysis came for ``SETTLE_AFTER`` seconds."""
        if self._settle is not None:
            self._settle.cancel()
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:          # no event loop (a direct call): settle now
            settle_heap()
            return
        self._settle = loop.call_later(SETTLE_AFTER, self.idle)

    def idle(self) -> None:
        """The editor paused: build the symbol index of every open model now (the first
        hover, definition or rename after an edit then finds it ready), then settle."""
        for uri, doc in list(self.models.items()):
            if uri in self.workspace.text_documents:
                try:
                    doc.index  # noqa: B018 - a cached property: computed once per version
                except Exception:  # noqa: BLE001 - a request computes it again and reports
                    pass
        settle_heap()

    def publish_trace(self, uri: str) -> None:
        self.text_document_publish_diagnostics(L.PublishDiagnosticsParams(
            uri, [to_diagnostic(d) for d in self.trace_doc(uri).diagnostics]))


STDIN: list[ReadAhead | None] = [None]
"""The server's stdin when it runs over stdio (:func:`serve`): background steps ask it
whether a message is waiting."""
WARM_WAIT = 0.002
"""Seconds a background step waits while a message is being read."""

_SETTLED = [0]
SETTLE_AFTER = 0.3
"""Seconds without a new analysis before the heap is settled."""
SWEEP_EVERY = 32
"""Settles between two collections of the frozen heap too."""


def settle_heap() -> None:
    """When the editor pauses: collect what the analyses since the last settle left
    (young objects only: cheap) and move what is alive - the models, indexes and parsers
    the server keeps - out of the collector's sight (``gc.freeze``). At 10,000 goals a
    full collection walks millions of objects and landed, at random, inside the next
    edit's checks (100+ ms); frozen objects are skipped by every later collection.
    Objects still die by reference count; a cycle among objects frozen while alive waits
    for the sweep every ``SWEEP_EVERY`` settles (docs/editors.md)."""
    import gc

    _SETTLED[0] += 1
    if _SETTLED[0] % SWEEP_EVERY == 0:
        gc.unfreeze()
    gc.collect()
    gc.freeze()


def too_large(size: int) -> str:
    return (f"this document is too large for live analysis ({size / 2**20:.1f} MiB; the "
            f"limit is {LIVE_LIMIT // 2**20} MiB): run `gmodsctl check` on it")


def _config(path: Path) -> Any:
    """The file's rule selection; a broken [tool.gmodsctl] falls back to the defaults
    (`gmodsctl check` reports it as the usage error it is)."""
    try:
        return config_for(path.resolve().parent)
    except (OSError, ConfigError):
        return None


def _pos(p: L.Position) -> tuple[int, int]:
    if not (0 <= p.line <= MAX_POSITION and 0 <= p.character <= MAX_POSITION):
        raise InvalidParams(f"position {p.line}:{p.character} is outside 0..{MAX_POSITION}")
    return p.line + 1, p.character + 1


server = GmodsServer()


@server.feature(L.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: GmodsServer, params: L.DidOpenTextDocumentParams) -> None:
    ls.publish(params.text_document.uri)


@server.feature(L.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: GmodsServer, params: L.DidChangeTextDocumentParams) -> None:
    ls.publish(params.text_document.uri)


@server.feature(L.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: GmodsServer, params: L.DidSaveTextDocumentParams) -> None:
    ls.publish(params.text_document.uri)


@server.feature(L.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: GmodsServer, params: L.DidCloseTextDocumentParams) -> None:
    uri = params.text_document.uri
    ls.models.pop(uri, None)
    ls.traces.pop(uri, None)
    ls.parsers.pop(uri, None)
    ls.indexers.pop(uri, None)
    ls.rule_caches.pop(uri, None)
    ls.outlines.pop(uri, None)
    ls.text_document_publish_diagnostics(L.PublishDiagnosticsParams(uri, []))


@server.feature(L.TEXT_DOCUMENT_HOVER)
def hover(ls: GmodsServer, params: L.HoverParams) -> L.Hover | None:
    uri = params.text_document.uri
    line, col = _pos(params.position)
    found = (TD.hover(ls.trace_doc(uri), line, col) if ls.is_trace(uri)
             else MD.hover(ls.model_doc(uri), line, col))
    if found is None:
        return None
    span, text = found
    return L.Hover(L.MarkupContent(L.MarkupKind.Markdown, text), to_range(span))


def _model_uri_of_trace(ls: GmodsServer, uri: str) -> str | None:
    path = ls.trace_doc(uri).model_path
    return uri_of(path) if path is not None else None


def _trace_target(ls: GmodsServer, uri: str, line: int, col: int
                  ) -> tuple[str, Occurrence] | None:
    """A name in a trace, as the symbol of its model it stands for."""
    occ = ls.trace_doc(uri).symbol_at(line, col, instance=False)
    muri = _model_uri_of_trace(ls, uri)
    if occ is None or muri is None or occ.kind == "instance":
        return None
    doc = ls.model_doc(muri) if muri in ls.workspace.text_documents else _disk_doc(muri)
    if doc is None or doc.index is None:
        return None
    ls.models.setdefault(muri, doc)
    defs = doc.index.definitions(occ.kind, occ.name)
    return (muri, defs[0]) if defs else None


def _disk_doc(uri: str) -> MD.ModelDoc | None:
    path = path_of(uri)
    try:
        return MD.ModelDoc(read_text(path), str(path))
    except Unreadable:
        return None


@server.feature(L.TEXT_DOCUMENT_DEFINITION)
def definition(ls: GmodsServer, params: L.DefinitionParams) -> list[L.Location]:
    uri = params.text_document.uri
    line, col = _pos(params.position)
    if ls.is_trace(uri):
        found = _trace_target(ls, uri, line, col)
        return [L.Location(found[0], to_range(found[1].span))] if found else []
    return [L.Location(uri, to_range(s)) for s in MD.definition(ls.model_doc(uri), line, col)]


def _trace_occurrences(ls: GmodsServer, model_uri: str, occ: Occurrence
                       ) -> list[tuple[str, Span]]:
    """The open traces' names of the symbol ``occ`` of the model at ``model_uri``."""
    out: list[tuple[str, Span]] = []
    if occ.kind not in ("goal", "event", "key", "agent", "role", "property", "capability",
                        "attribute", "agenttype"):
        return out
    for uri in list(ls.workspace.text_documents):
        if not ls.is_trace(uri) or _model_uri_of_trace(ls, uri) != model_uri:
            continue
        out += [(uri, o.span) for o in ls.trace_doc(uri).symbols
                if o.kind == occ.kind and o.name == occ.name]
    return out


@server.feature(L.TEXT_DOCUMENT_REFERENCES)
def references(ls: GmodsServer, params: L.ReferenceParams) -> list[L.Location]:
    uri = params.text_document.uri
    line, col = _pos(params.position)
    if ls.is_trace(uri):
        found = _trace_target(ls, uri, line, col)
        if found is None:
            return []
        uri, occ = found
        line, col = occ.span.line, occ.span.col
    doc = ls.models.get(uri) if uri not in ls.workspace.text_documents else None
    doc = doc or ls.model_doc(uri)
    occ_here = MD.symbol_at(doc, line, col)
    out = [L.Location(uri, to_range(s)) for s in
           MD.references(doc, line, col, params.context.include_declaration)]
    if occ_here is not None:
        out += [L.Location(u, to_range(s)) for u, s in _trace_occurrences(ls, uri, occ_here)]
    return out


@server.feature(L.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def document_symbols(ls: GmodsServer, params: L.DocumentSymbolParams) -> Any:
    """The outline as LSP DocumentSymbols, in JSON made from each entry's JSON: an entry
    the last version had (its declaration unchanged and unmoved) keeps its JSON."""
    uri = params.text_document.uri
    if ls.is_trace(uri):
        return []
    return RawResult(outline_json(ls.model_doc(uri)))


def outline_json(doc: MD.ModelDoc) -> str:
    """The document's outline as the JSON of a DocumentSymbol list (kept with the
    version: asked again, it is not made again)."""
    import gc

    done = doc.__dict__.get("_outline_json")
    if isinstance(done, str):
        return done
    symbols = MD.document_symbols(doc)
    cache = doc.outline_cache
    old = cache.rendered if cache is not None else {}
    new: dict[int, tuple[MD.Symbol, str]] = {}
    out: list[str] = ["["]
    was_enabled = gc.isenabled()
    gc.disable()            # (acyclic strings and tuples: no collection walks the heap)
    try:
        for i, s in enumerate(symbols):
            if i:
                out.append(",")
            symbol_json(s, old, new, out)
    finally:
        if was_enabled:
            gc.enable()
    out.append("]")
    text = "".join(out)
    if cache is not None:
        cache.rendered = new
    doc.__dict__["_outline_json"] = text
    return text


def symbol_json(s: MD.Symbol, old: dict[int, tuple[MD.Symbol, str]],
                new: dict[int, tuple[MD.Symbol, str]], out: list[str]) -> None:
    """One DocumentSymbol's JSON as pygls writes it (no ``detail`` when empty, no
    ``children`` when none: tested equal), appended to ``out``. Its own part (all but
    its children's) is kept by the entry's identity: each entry's text is kept once,
    not again inside each of its ancestors'."""
    hit = old.get(id(s))
    if hit is not None and hit[0] is s:
        new[id(s)] = hit
        head = hit[1]
    else:
        r = to_range(s.span)
        where = (f'{{"start":{{"line":{r.start.line},"character":{r.start.character}}},'
                 f'"end":{{"line":{r.end.line},"character":{r.end.character}}}}}')
        kind = _SYMBOL_KIND.get(s.kind, L.SymbolKind.Variable).value
        head = (f'{{"name":{json.dumps(s.name)},"kind":{kind},"range":{where},'
                f'"selectionRange":{where}'
                + (f',"detail":{json.dumps(s.detail)}' if s.detail else "")
                + (',"children":[' if s.children else "}"))
        new[id(s)] = (s, head)
    out.append(head)
    if s.children:
        for i, c in enumerate(s.children):
            if i:
                out.append(",")
            symbol_json(c, old, new, out)
        out.append("]}")


@server.feature(L.WORKSPACE_SYMBOL)
def workspace_symbols(ls: GmodsServer, params: L.WorkspaceSymbolParams
                      ) -> list[L.WorkspaceSymbol]:
    """Declarations in the open models and the ``.gmods`` files of the workspace folders."""
    docs: dict[str, MD.ModelDoc] = {}
    for uri in ls.workspace.text_documents:
        if uri.endswith(".gmods"):
            docs[uri] = ls.model_doc(uri)
    seen = 0
    for folder in ls.workspace.folders.values():
        for path in sorted(path_of(folder.uri).rglob("*.gmods")):
            seen += 1
            if seen > _WORKSPACE_LIMIT:
                break
            uri = uri_of(path)
            if uri not in docs:
                found = _disk_doc(uri)
                if found is not None:
                    docs[uri] = found
    query = params.query.lower()
    out: list[L.WorkspaceSymbol] = []
    for uri, doc in docs.items():
        if doc.index is None:
            continue
        for o in doc.index.occurrences:
            if o.definition and o.kind != "variable" and query in o.name.lower():
                out.append(L.WorkspaceSymbol(
                    name=o.name, kind=_SYMBOL_KIND.get(o.kind, L.SymbolKind.Variable),
                    location=L.Location(uri, to_range(o.span)), container_name=o.scope))
    return out


@server.feature(L.TEXT_DOCUMENT_COMPLETION,
                L.CompletionOptions(trigger_characters=[".", "(", ",", " ", "["]))
def completion(ls: GmodsServer, params: L.CompletionParams) -> L.CompletionList:
    uri = params.text_document.uri
    line, col = _pos(params.position)
    prefix = _typed_prefix(ls.text(uri), line, col)
    if ls.is_trace(uri):
        pairs = TD.completion(ls.trace_doc(uri), line, col)
        ranked, matched = best_completions(dict.fromkeys(pairs), prefix, MAX_COMPLETIONS)
    else:
        items = MD.completion(ls.model_doc(uri), line, col, ls.last_good.get(uri))
        ranked, matched = _ranked(items, prefix)
    out = [L.CompletionItem(label, kind=_COMPLETION_KIND.get(
        kind, L.CompletionItemKind.Reference), detail=kind, sort_text=f"{i:05d}")
        for i, (label, kind) in enumerate(ranked)]
    return L.CompletionList(is_incomplete=matched > MAX_COMPLETIONS, items=out)


_RANKED: list[tuple[list[MD.Completion], str, tuple[list[tuple[str, str]], int]]] = []
"""The last ranking, by the very list ranked and the prefix (the model's lists are shared
per version, gmodsctl.lsp.model_doc._pool)."""


def _ranked(items: list[MD.Completion], prefix: str) -> tuple[list[tuple[str, str]], int]:
    if _RANKED and _RANKED[0][0] is items and _RANKED[0][1] == prefix:
        return _RANKED[0][2]
    got = best_completions(dict.fromkeys((c.label, c.kind) for c in items), prefix,
                           MAX_COMPLETIONS)
    _RANKED[:] = [(items, prefix, got)]
    return got


MAX_COMPLETIONS = 100
"""Completion lists at most this many items, the best first (issue 24: 10,000 goals
were sent on every keystroke); the list says it is incomplete, so the editor asks again
as the prefix grows."""


def _typed_prefix(text: str, line: int, col: int) -> str:
    """The identifier characters just before the cursor."""
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return ""
    before = lines[line - 1][:max(col - 1, 0)]
    i = len(before)
    while i > 0 and (before[i - 1].isalnum() or before[i - 1] == "_"):
        i -= 1
    return before[i:]


def rank_completions(pairs: Iterable[tuple[str, str]], prefix: str) -> list[tuple[str, str]]:
    """Matches of the typed prefix, best first: case-sensitive prefix, then any-case
    prefix, then containing it; within each, shorter labels first, then by name."""
    low = prefix.lower()

    def grade(label: str) -> int | None:
        if label.startswith(prefix):
            return 0
        if label.lower().startswith(low):
            return 1
        return 2 if low in label.lower() else None

    graded = [(g, len(label), label, kind) for label, kind in pairs
              if (g := grade(label)) is not None]
    return [(label, kind) for _, _, label, kind in sorted(graded)]


def best_completions(pairs: Iterable[tuple[str, str]], prefix: str, cap: int
                     ) -> tuple[list[tuple[str, str]], int]:
    """The first ``cap`` of :func:`rank_completions` (a partial sort: the order is the
    same) and how many matched."""
    low = prefix.lower()
    graded = []
    for label, kind in pairs:
        if label.startswith(prefix):
            graded.append((0, len(label), label, kind))
        elif label.lower().startswith(low):
            graded.append((1, len(label), label, kind))
        elif low in label.lower():
            graded.append((2, len(label), label, kind))
    best = heapq.nsmallest(cap, graded)
    return [(label, kind) for _, _, label, kind in best], len(graded)


@server.feature(L.TEXT_DOCUMENT_PREPARE_RENAME)
def prepare_rename(ls: GmodsServer, params: L.PrepareRenameParams) -> L.Range | None:
    uri = params.text_document.uri
    if ls.is_trace(uri):
        return None
    occ = MD.symbol_at(ls.model_doc(uri), *_pos(params.position))
    return to_range(occ.span) if occ is not None and occ.kind != "model" else None


@server.feature(L.TEXT_DOCUMENT_RENAME)
def rename(ls: GmodsServer, params: L.RenameParams) -> L.WorkspaceEdit:
    """Renames in the model and in the open traces that run on it."""
    uri = params.text_document.uri
    line, col = _pos(params.position)
    if ls.is_trace(uri):
        found = _trace_target(ls, uri, line, col)
        if found is None:
            raise Refusal("rename a name from the model, or put the cursor on a goal, "
                          "event, key, agent or role the model declares")
        uri, target = found
        line, col = target.span.line, target.span.col
    doc = ls.models.get(uri) if uri not in ls.workspace.text_documents else None
    doc = doc or ls.model_doc(uri)
    try:
        occ, edits = MD.rename(doc, line, col, params.new_name)
    except MD.RenameError as err:
        raise Refusal(str(err)) from None
    changes: dict[str, list[L.TextEdit]] = {uri: [L.TextEdit(to_range(e.span), e.text)
                                                  for e in edits]}
    for turi, span in _trace_occurrences(ls, uri, occ):
        changes.setdefault(turi, []).append(L.TextEdit(to_range(span), params.new_name))
    return L.WorkspaceEdit(changes=changes)


@server.feature(L.TEXT_DOCUMENT_FORMATTING)
def formatting(ls: GmodsServer, params: L.DocumentFormattingParams) -> list[L.TextEdit]:
    """The whole document, formatted as ``gmodsctl fmt`` would (whitespace only, so it is
    safe on text that does not parse yet)."""
    uri = params.text_document.uri
    text = ls.text(uri)
    new = format_text(text, str(path_of(uri)))
    if new == text:
        return []
    lines = text.split("\n")
    end = L.Position(len(lines) - 1, len(lines[-1]))
    return [L.TextEdit(L.Range(L.Position(0, 0), end), new)]


@server.feature(L.TEXT_DOCUMENT_CODE_ACTION)
def code_actions(ls: GmodsServer, params: L.CodeActionParams) -> list[L.CodeAction]:
    uri = params.text_document.uri
    if ls.is_trace(uri):
        return []
    r = params.range
    span = Span(r.start.line + 1, r.start.character + 1, r.end.line + 1, r.end.character + 1)
    out = []
    for title, d, edits in MD.code_actions(ls.model_doc(uri), span):
        out.append(L.CodeAction(title, kind=L.CodeActionKind.QuickFix,
                                diagnostics=[to_diagnostic(d)], is_preferred=len(d.fixes) == 1,
                                edit=L.WorkspaceEdit(changes={uri: [
                                    L.TextEdit(to_range(e.span), e.text) for e in edits]})))
    return out


def serve() -> None:
    import sys

    STDIN[0] = ReadAhead(sys.stdin.buffer)
    server.start_io(STDIN[0], sys.stdout.buffer)  # type: ignore[arg-type]
