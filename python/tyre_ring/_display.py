"""How results show themselves in a terminal and in a notebook: aligned text tables whose long middle is
elided (as pandas does), and the same tables as HTML for Jupyter's ``_repr_html_``.

Only formatting lives here: each result type chooses its own rows and units.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "Cell",
    "Field",
    "Table",
    "byte_size",
    "fields_html",
    "fields_text",
    "html_table",
    "number",
    "ring_svg",
    "short_list",
    "text_table",
]

#: A table cell: text, a number, or None (shown as "–", JSON's null).
Cell = str | int | float | None

#: Rows shown at most before the middle is elided; that many split between head and tail.
MAX_ROWS = 20


def number(value: Cell, spec: str = ".4g", missing: str = "–") -> str:
    """A cell as text: numbers by ``spec``, NaN and None as ``missing``, booleans as yes/no."""
    if value is None:
        return missing
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return missing if math.isnan(value) else format(value, spec)
    return str(value)


def byte_size(n_bytes: int) -> str:
    """A memory size for people, in powers of 1000 (B, kB, MB, GB).

    Example:
        >>> byte_size(512), byte_size(144_120), byte_size(3_200_000_000)
        ('512 B', '144 kB', '3.2 GB')
    """
    size = float(n_bytes)
    for unit in ("B", "kB", "MB", "GB"):
        if size < 1000 or unit == "GB":
            return f"{size:.3g} {unit}" if unit != "B" else f"{int(size)} B"
        size /= 1000
    raise AssertionError("unreachable")


def short_list(values: Sequence[Cell], max_items: int = 8) -> str:
    """Values as a comma-separated list, the middle elided past ``max_items``.

    Example:
        >>> short_list([0, 18, 36, 54]), short_list(list(range(72)))
        ('0, 18, 36, 54', '0, 1, 2, 3, …, 68, 69, 70, 71 (72 in all)')
    """
    shown = [number(v) for v in values]
    if len(shown) <= max_items:
        return ", ".join(shown)
    head = max_items // 2
    return f"{', '.join(shown[:head])}, …, {', '.join(shown[-head:])} ({len(shown)} in all)"


def _cells(
    rows: Sequence[Sequence[Cell]],
    formats: Sequence[str] | None,
    n_columns: int,
    max_rows: int | None,
    missing: str = "–",
) -> tuple[list[list[str]], int | None, int]:
    """The rows to show as text, the index after which the elision mark goes (None: all shown) and how
    many rows it stands for."""
    specs = list(formats) if formats is not None else [".4g"] * n_columns
    cells = [[number(v, s, missing) for v, s in zip(row, specs, strict=True)] for row in rows]
    if max_rows is None or len(cells) <= max_rows:
        return cells, None, 0
    head = (max_rows + 1) // 2
    tail = max_rows - head
    return [*cells[:head], *cells[len(cells) - tail :]], head, len(cells) - max_rows


@dataclass(frozen=True)
class Table:
    """A table of a result: header, rows of cells with one number format per column, a title and a
    footer; shown as aligned text or as escaped HTML, the middle elided past ``max_rows`` rows (None:
    every row, as a command prints them).

    Text columns are right-aligned unless ``align`` gives ``"<"`` (left) for a column, and as wide as
    their header and cells, or ``widths`` where that is wider; a missing cell (None, NaN) reads
    ``missing``.

    Example:
        >>> print(Table(["n", "f Hz"], [[1, 82.2], [2, 95.4]], formats=[".0f", ".1f"]).text())
        n  f Hz
        1  82.2
        2  95.4
        >>> "<td>82.2</td>" in Table(["n", "f Hz"], [[1, 82.2]], formats=["d", ".1f"]).html()
        True

        A command's table: a left-aligned name, a column wider than its header, "-" where a value is
        missing, no row elided:

        >>> rows = [["front", 1.5], ["rear", None]]
        >>> print(Table(["sensor", "ms"], rows, formats=["", ".3f"], align="<>", widths=[0, 8],
        ...             missing="-", max_rows=None).text())
        sensor        ms
        front      1.500
        rear           -
    """

    headers: Sequence[str]
    rows: Sequence[Sequence[Cell]]
    formats: Sequence[str] | None = None
    title: str = ""
    footer: str = ""
    max_rows: int | None = MAX_ROWS
    align: Sequence[str] | None = None
    widths: Sequence[int] | None = None
    missing: str = "–"

    def text(self) -> str:
        shown, cut, hidden = _cells(self.rows, self.formats, len(self.headers), self.max_rows, self.missing)
        least = list(self.widths) if self.widths is not None else [0] * len(self.headers)
        widths = [max([len(h), least[i]] + [len(r[i]) for r in shown]) for i, h in enumerate(self.headers)]
        sides = list(self.align) if self.align is not None else [">"] * len(self.headers)

        def line(cells: Sequence[str]) -> str:
            return "  ".join(
                c.ljust(w) if side == "<" else c.rjust(w)
                for c, w, side in zip(cells, widths, sides, strict=True)
            ).rstrip()

        lines = [self.title] if self.title else []
        lines.append(line(self.headers))
        for k, row in enumerate(shown):
            if cut is not None and k == cut:
                lines.append(f"... {hidden} more rows ...")
            lines.append(line(row))
        if self.footer:
            lines.append(self.footer)
        return "\n".join(lines)

    def html(self) -> str:
        shown, cut, hidden = _cells(self.rows, self.formats, len(self.headers), self.max_rows, self.missing)
        out = ['<div class="tyre-ring">']
        if self.title:
            out.append(f"<p><b>{html.escape(self.title)}</b></p>")
        out.append('<table style="border-collapse:collapse;text-align:right">')
        out.append(
            "<thead><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in self.headers) + "</tr></thead>"
        )
        out.append("<tbody>")
        for k, row in enumerate(shown):
            if cut is not None and k == cut:
                out.append(
                    f'<tr><td colspan="{len(self.headers)}" style="text-align:center">'
                    f"… {hidden} more rows …</td></tr>"
                )
            out.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>")
        out.append("</tbody></table>")
        if self.footer:
            out.append(f"<p>{html.escape(self.footer)}</p>")
        out.append("</div>")
        return "\n".join(out)


def text_table(headers: Sequence[str], rows: Sequence[Sequence[Cell]], **options: Any) -> str:
    """``Table(headers, rows, **options).text()``."""
    return Table(headers, rows, **options).text()


def html_table(headers: Sequence[str], rows: Sequence[Sequence[Cell]], **options: Any) -> str:
    """``Table(headers, rows, **options).html()``."""
    return Table(headers, rows, **options).html()


#: One line of a summary: label, value, number format, unit.
Field = tuple[str, Cell, str, str]


def fields_text(title: str, fields: Sequence[Field]) -> str:
    """A result's summary as aligned ``label  value unit`` lines under a title.

    Example:
        >>> rows = [("speed", 230.0, ".1f", "km/h"), ("standing wave", True, "", "")]
        >>> print(fields_text("SteadyWave", rows))
        SteadyWave
          speed          230.0 km/h
          standing wave  yes
    """
    width = max((len(label) for label, *_ in fields), default=0)
    lines = [title]
    for label, value, spec, unit in fields:
        lines.append(f"  {label.ljust(width)}  {number(value, spec or '.4g')} {unit}".rstrip())
    return "\n".join(lines)


def ring_svg(n: int, *, size_px: int = 120, rim_fraction: float = 0.55, marked: Sequence[int] = ()) -> str:
    """A small inline SVG picture of a ring of ``n`` elements: the rim, a spring from it to each element
    (the elements as dots, element 0 at the top, counter-clockwise) and the belt joining them; the
    ``marked`` elements drawn larger and red. Plain SVG, so a notebook shows it without matplotlib.

    Example:
        >>> svg = ring_svg(8, marked=[0])
        >>> svg.startswith("<svg") and svg.count("<circle") == 1 + 8
        True
    """
    c = size_px / 2.0
    r = 0.42 * size_px
    rim = rim_fraction * r
    angles = [math.pi / 2 + 2 * math.pi * i / n for i in range(n)]
    pts = [(c + r * math.cos(a), c - r * math.sin(a)) for a in angles]
    spokes = "".join(
        f'<line x1="{c + rim * math.cos(a):.1f}" y1="{c - rim * math.sin(a):.1f}" x2="{x:.1f}" y2="{y:.1f}"/>'
        for a, (x, y) in zip(angles, pts, strict=True)
    )
    belt = " ".join(f"{x:.1f},{y:.1f}" for x, y in pts)
    dot = max(0.8, min(3.0, 40.0 / n))
    dots = "".join(
        f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{2.2 * dot if i in marked else dot:.1f}" '
        f'fill="{"#c0392b" if i in marked else "#1f4e9c"}"/>'
        for i, (x, y) in enumerate(pts)
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size_px}" height="{size_px}" '
        f'viewBox="0 0 {size_px} {size_px}" role="img" aria-label="a ring of {n} elements">'
        f'<circle cx="{c:.1f}" cy="{c:.1f}" r="{rim:.1f}" fill="#eef0f2" stroke="#bfc5cc" stroke-width="2"/>'
        f'<g stroke="#7f8c8d" stroke-width="0.5">{spokes}</g>'
        f'<polygon points="{belt}" fill="none" stroke="#222222" stroke-width="0.8"/>{dots}</svg>'
    )


def fields_html(title: str, fields: Sequence[Field]) -> str:
    """The same summary as a two-column HTML table."""
    rows = [[label, f"{number(value, spec or '.4g')} {unit}".rstrip()] for label, value, spec, unit in fields]
    body = "".join(
        f'<tr><th style="text-align:left">{html.escape(a)}</th><td>{html.escape(b)}</td></tr>'
        for a, b in rows
    )
    return (
        f'<div class="tyre-ring"><p><b>{html.escape(title)}</b></p>'
        f'<table style="border-collapse:collapse;text-align:right">{body}</table></div>'
    )
