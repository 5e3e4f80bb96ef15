"""A report as a list of blocks, rendered to Markdown and to one self-contained HTML file.

Blocks: :class:`Heading`, :class:`Paragraph`, :class:`Bullets`, :class:`Table`,
:class:`Figure`. Text may use `backticks` for code; everything else is plain text (escaped in
HTML). Figures are PNG files referenced by a path relative to the report's folder: Markdown
links them, HTML embeds them as base64 data so the file can be mailed on its own.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError


@dataclass(frozen=True)
class Heading:
    text: str
    level: int = 2


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def __post_init__(self):
        bad = [r for r in self.rows if len(r) != len(self.header)]
        if bad:
            raise InputError(f"table rows must have {len(self.header)} cells, got {bad[0]!r}")


@dataclass(frozen=True)
class Figure:
    path: str  # relative to the report folder
    caption: str


Block = Heading | Paragraph | Bullets | Table | Figure

_CODE = re.compile(r"`([^`]+)`")


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def to_markdown(blocks: Sequence[Block]) -> str:
    out: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append(f"{'#' * b.level} {b.text}")
        elif isinstance(b, Paragraph):
            out.append(b.text)
        elif isinstance(b, Bullets):
            out.append("\n".join(f"- {item}" for item in b.items))
        elif isinstance(b, Table):
            lines = ["| " + " | ".join(_md_cell(h) for h in b.header) + " |"]
            lines.append("|" + "---|" * len(b.header))
            lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in b.rows]
            out.append("\n".join(lines))
        elif isinstance(b, Figure):
            out.append(f"![{b.caption}]({b.path})\n\n*{b.caption}*")
        else:
            raise TypeError(f"not a report block: {b!r}")
    return "\n\n".join(out) + "\n"


def _inline(text: str) -> str:
    """Escape, then turn `code` spans into <code>."""
    return _CODE.sub(r"<code>\1</code>", html.escape(str(text), quote=False))


def _image(folder: Path, path: str) -> str:
    data = base64.b64encode((folder / path).read_bytes()).decode("ascii")
    return f"data:image/png;base64,{data}"


_STYLE = """
body { font-family: sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em;
       line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #eee; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-style: italic; margin-top: 0.3em; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def to_html(blocks: Sequence[Block], folder: str | Path, title: str) -> str:
    """Self-contained HTML; figure files are read from ``folder`` and embedded."""
    folder = Path(folder)
    body: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            body.append(f"<h{b.level}>{_inline(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            body.append(f"<p>{_inline(b.text)}</p>")
        elif isinstance(b, Bullets):
            items = "".join(f"<li>{_inline(i)}</li>" for i in b.items)
            body.append(f"<ul>{items}</ul>")
        elif isinstance(b, Table):
            head = "".join(f"<th>{_inline(h)}</th>" for h in b.header)
            rows = "".join(
                "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in b.rows
            )
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif isinstance(b, Figure):
            body.append(
                f'<figure><img src="{_image(folder, b.path)}" alt="{html.escape(b.caption)}">'
                f"<figcaption>{_inline(b.caption)}</figcaption></figure>"
            )
        else:
            raise TypeError(f"not a report block: {b!r}")
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )


def report_paths(folder: str | Path, stem: str = "report") -> tuple[Path, Path]:
    """The Markdown and HTML files :func:`write_report` writes."""
    return Path(folder) / f"{stem}.md", Path(folder) / f"{stem}.html"


def write_report(
    blocks: Sequence[Block], folder: str | Path, title: str, stem: str = "report"
) -> tuple[Path, Path]:
    """Write ``stem``.md and ``stem``.html into ``folder``; returns both paths."""
    folder = Path(folder)
    md, page = report_paths(folder, stem)
    md.write_text(to_markdown(blocks), encoding="utf-8")
    page.write_text(to_html(blocks, folder, title), encoding="utf-8")
    return md, page
