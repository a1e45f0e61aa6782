"""The evaluation report's ``index.html``: one self-contained page that ties the tables and figures together.

The page needs no code to read: each section has a short explanation, its tables (rendered from the
Markdown tables written beside it, with links to the CSV files) and its figures (PNG files in the same
folder, linked relative so the folder can be moved or zipped).
"""

from __future__ import annotations

import datetime as _dt
import html
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from .._version import __version__

__all__ = ["ReportSection", "write_index", "markdown_tables_to_html"]


@dataclass
class ReportSection:
    """One part of the report.

    Attributes
    ----------
    title : str
        Heading.
    paragraphs : list of str
        Explanations (plain text; ``*x*`` is shown in italics, ``**x**`` in bold).
    markdown : list of str
        Names of Markdown files in the report folder whose pipe tables (and ``#`` headings) are shown.
    figures : list of (str, str)
        ``(png name, caption)``.
    downloads : list of str
        Other files to link (CSV, JSON).
    """

    title: str
    paragraphs: list[str] = field(default_factory=list)
    markdown: list[str] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)
    downloads: list[str] = field(default_factory=list)


def _inline(text: str) -> str:
    t = html.escape(text)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    t = re.sub(r"\*(.+?)\*", r"<i>\1</i>", t)
    t = re.sub(r"`(.+?)`", r"<code>\1</code>", t)
    return t


def markdown_tables_to_html(text: str) -> str:
    """Render the headings, paragraphs and pipe tables of a small Markdown text as HTML."""
    out: list[str] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].rstrip()
        if line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                cells = [c.strip() for c in lines[i].strip().strip("|").split("|")]
                if not all(re.fullmatch(r":?-{3,}:?", c) for c in cells):
                    rows.append(cells)
                i += 1
            if rows:
                head = "".join(f"<th>{_inline(c)}</th>" for c in rows[0])
                body = "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in rows[1:])
                out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
            continue
        m = re.match(r"(#+)\s+(.*)", line)
        if m:
            level = min(len(m.group(1)) + 2, 6)  # the page's own h1/h2 stay above
            out.append(f"<h{level}>{_inline(m.group(2))}</h{level}>")
        elif line.strip():
            out.append(f"<p>{_inline(line.strip())}</p>")
        i += 1
    return "\n".join(out)


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { border-bottom: 2px solid #c33; padding-bottom: .2em; }
h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: .8em 0; font-size: 90%; }
th, td { border: 1px solid #bbb; padding: .25em .6em; text-align: right; }
th { background: #f2f2f2; } td:first-child, th:first-child { text-align: left; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 90%; color: #555; } .meta { color: #666; font-size: 85%; }
"""


def write_index(report_dir: str | Path, sections: Sequence[ReportSection], title: str = "dvsgrasp evaluation", intro: Sequence[str] = ()) -> Path:
    """Write ``report_dir/index.html`` from ``sections``; files a section names but the folder lacks are skipped.

    Returns
    -------
    Path
        The written ``index.html``.
    """
    report_dir = Path(report_dir)
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="meta">dvsgrasp {html.escape(__version__)} · written {now}</p>',
        *(f"<p>{_inline(p)}</p>" for p in intro),
    ]
    for s in sections:
        parts.append(f"<h2>{html.escape(s.title)}</h2>")
        parts += [f"<p>{_inline(p)}</p>" for p in s.paragraphs]
        for name in s.markdown:
            path = report_dir / name
            if path.is_file():
                parts.append(markdown_tables_to_html(path.read_text()))
        for name, caption in s.figures:
            if (report_dir / name).is_file():
                parts.append(
                    f'<figure><a href="{html.escape(name)}"><img src="{html.escape(name)}" alt="{html.escape(caption)}"></a>'
                    f"<figcaption>{_inline(caption)}</figcaption></figure>"
                )
        links = [n for n in s.downloads if (report_dir / n).is_file()]
        if links:
            parts.append("<p>Files: " + " · ".join(f'<a href="{html.escape(n)}">{html.escape(n)}</a>' for n in links) + "</p>")
    parts.append("</body></html>")
    out = report_dir / "index.html"
    out.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return out
