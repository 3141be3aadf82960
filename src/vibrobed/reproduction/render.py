"""The report's text: blocks (heading, paragraph, list, table, image) rendered as Markdown, and the
Markdown as one standalone HTML page with the figures inline.

A block is a tuple: ``("h1", text)``, ``("h2", text)``, ``("p", text)``, ``("ul", [items])``,
``("table", header, rows)`` or ``("img", path relative to the report, caption)``;
:mod:`vibrobed.reproduction.sections` builds them.
"""

from __future__ import annotations

import base64
import math
from pathlib import Path


def fmt(x: float | None, spec: str = ".3g") -> str:
    """A number as the report prints it (``spec``), or "—" when missing or not finite."""
    return "—" if x is None or not math.isfinite(x) else format(x, spec)


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(blocks: list[tuple]) -> str:
    """The report's blocks as Markdown (CommonMark with tables): the text of ``REPORT.md``."""
    lines: list[str] = []
    for blk in blocks:
        kind = blk[0]
        if kind == "h1":
            lines += [f"# {blk[1]}", ""]
        elif kind == "h2":
            lines += [f"## {blk[1]}", ""]
        elif kind == "p":
            lines += [blk[1], ""]
        elif kind == "ul":
            lines += [f"- {x}" for x in blk[1]] + [""]
        elif kind == "table":
            header, rows = blk[1], blk[2]
            lines.append("| " + " | ".join(_md_cell(h) for h in header) + " |")
            lines.append("|" + "---|" * len(header))
            lines += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in rows]
            lines.append("")
        elif kind == "img":
            lines += [f"![{blk[2]}]({blk[1]})", "", f"*{blk[2]}*", ""]
    return "\n".join(lines)


HTML_STYLE = ("body{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;line-height:1.45}"
              "table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:0.3em 0.5em;"
              "vertical-align:top}th{background:#eee}img{max-width:100%}code{background:#f4f4f4}")


def render_html(markdown: str, out: Path) -> str:
    """REPORT.md as one standalone HTML page (markdown-it-py, CommonMark + tables), figures inline as data URIs."""
    from markdown_it import MarkdownIt

    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    tokens = md.parse(markdown)
    for tok in tokens:
        for child in tok.children or ():
            if child.type == "image":
                data = base64.b64encode((out / str(child.attrGet("src"))).read_bytes()).decode("ascii")
                child.attrSet("src", f"data:image/png;base64,{data}")
    body = md.renderer.render(tokens, md.options, {})
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
            f"<title>vibrobed reproduction report</title>\n<style>{HTML_STYLE}</style></head><body>\n"
            f"{body}</body></html>\n")


def splice_section(markdown: str, section: str) -> str:
    """``markdown`` with the section (``## heading`` to the next ``## ``, or the end) whose heading opens
    ``section`` replaced by ``section``. Raises ValueError when ``markdown`` has no such section."""
    head = section.split("\n", 1)[0]
    if not head.startswith("## "):
        raise ValueError(f"a section starts with its '## ' heading, got {head[:60]!r}")
    lines = markdown.split("\n")
    try:
        i = lines.index(head)
    except ValueError:
        raise ValueError(f"the report has no section {head[3:]!r}") from None
    j = next((k for k in range(i + 1, len(lines)) if lines[k].startswith("## ")), len(lines))
    body = section.rstrip("\n").split("\n") + [""]
    return "\n".join(lines[:i] + body + lines[j:])

