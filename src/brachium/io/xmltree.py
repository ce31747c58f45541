"""A minimal XML tree that remembers line numbers, so errors can name the line at fault."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from ..errors import OsimError


@dataclass
class Node:
    """An XML element: tag, attributes, children, text and its line in the file."""

    tag: str
    attrib: dict[str, str]
    line: int
    children: list[Node] = field(default_factory=list)
    text: str = ""

    def find(self, tag: str) -> Node | None:
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag: str) -> list[Node]:
        return [c for c in self.children if c.tag == tag]

    def child_text(self, tag: str, default: str | None = None) -> str | None:
        node = self.find(tag)
        return default if node is None else node.text.strip()

    @property
    def name(self) -> str:
        return self.attrib.get("name", "")


def parse(path: str | Path) -> Node:
    """Parse ``path``; a malformed or truncated file raises :class:`OsimError` with its line."""
    parser = expat.ParserCreate()
    stack: list[Node] = []
    roots: list[Node] = []

    def start(tag, attrib):
        node = Node(tag, attrib, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(node)
        stack.append(node)

    def end(tag):
        stack.pop()

    def text(data):
        if stack:
            stack[-1].text += data

    parser.StartElementHandler, parser.EndElementHandler = start, end
    parser.CharacterDataHandler = text
    try:
        parser.Parse(Path(path).read_bytes(), True)
    except expat.ExpatError as err:
        raise OsimError(f"{path}:{err.lineno}: malformed XML ({expat.errors.messages[err.code]}); "
                        "is the file complete?") from None
    return roots[0]
