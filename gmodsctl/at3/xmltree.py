"""A small, safe XML tree with source positions, built by expat.

Document type declarations and entities are refused (no entity expansion, no external
resources: a model file is data), the file size and element depth are bounded, and every
element remembers its line and column for diagnostics."""

from __future__ import annotations

from dataclasses import field
from xml.parsers import expat

from gmodsctl._dataclass import dataclass
from gmodsctl.model.span import Span

MAX_BYTES = 256 * 1024 * 1024
MAX_DEPTH = 64


class XmlError(Exception):
    def __init__(self, message: str, span: Span) -> None:
        super().__init__(message)
        self.message = message
        self.span = span


@dataclass(slots=True)
class Element:
    tag: str
    attrs: dict[str, str]
    line: int
    col: int
    children: list[Element] = field(default_factory=list)
    text: str = ""

    @property
    def span(self) -> Span:
        return Span(self.line, self.col, self.line, self.col + len(self.tag) + 1)


def parse_xml(data: bytes) -> Element:
    """The root element of ``data``; :class:`XmlError` with a position otherwise."""
    if len(data) > MAX_BYTES:
        raise XmlError(f"the file is larger than {MAX_BYTES // (1024 * 1024)} MiB",
                       Span(1, 1, 1, 2))
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[Element] = []
    roots: list[Element] = []

    def here() -> Span:
        line, col = parser.CurrentLineNumber, parser.CurrentColumnNumber + 1
        return Span(line, col, line, col + 1)

    def refuse_doctype(*_: object) -> None:
        raise XmlError("a document type declaration (DOCTYPE) is not allowed in a model "
                       "file", here())

    def refuse_entity(*_: object) -> None:
        raise XmlError("entity declarations are not allowed in a model file", here())

    def start(tag: str, attrs: dict[str, str]) -> None:
        if len(stack) >= MAX_DEPTH:
            raise XmlError(f"elements are nested more than {MAX_DEPTH} deep", here())
        el = Element(tag, attrs, parser.CurrentLineNumber, parser.CurrentColumnNumber + 1)
        if stack:
            stack[-1].children.append(el)
        else:
            roots.append(el)
        stack.append(el)

    def end(tag: str) -> None:
        stack.pop()

    def chars(text: str) -> None:
        if stack:
            stack[-1].text += text

    parser.StartDoctypeDeclHandler = refuse_doctype
    parser.EntityDeclHandler = refuse_entity
    parser.UnparsedEntityDeclHandler = refuse_entity
    parser.ExternalEntityRefHandler = lambda *_: 0
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    parser.buffer_text = True
    try:
        parser.Parse(data, True)
    except expat.ExpatError as err:
        line, col = err.lineno, err.offset + 1
        reason = expat.errors.messages.get(err.code, str(err)) if err.code else str(err)
        raise XmlError(f"not well-formed XML: {reason}", Span(line, col, line, col + 1)) \
            from None
    if not roots:
        raise XmlError("the file holds no XML element", Span(1, 1, 1, 2))
    return roots[0]
