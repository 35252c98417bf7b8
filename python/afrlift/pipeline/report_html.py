"""The report's HTML pieces: style, tables with readable headers and units, figures.

A table is a list of :class:`Col` (the row key, the header an engineer reads, with its unit in
brackets, and how a value is written) and a list of row dicts; every table sits in a box that
scrolls sideways when it is wider than the page, so the page itself never does.
"""
from __future__ import annotations

import html
import math
from dataclasses import dataclass
from typing import Callable, Sequence

CSS = """body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}
.scroll{overflow-x:auto;max-width:100%;margin:.6em 0}
table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 7px;font-size:13px}
th{background:#eee;vertical-align:bottom}td.num{text-align:right;font-variant-numeric:tabular-nums}
caption{font-weight:bold;text-align:left;padding:3px;white-space:nowrap}
figure{display:inline-block;margin:.5em;vertical-align:top;max-width:100%}
figure img{max-width:520px;width:100%;border:1px solid #ccc}figcaption{font-size:12px;max-width:520px}
.note{color:#555;font-size:13px}code{background:#f4f4f4;padding:0 3px}
.summary{border:2px solid #4a7;background:#f5fbf7;padding:.2em 1em .6em;margin:1em 0}
.warnings{border:2px solid #c60;background:#fff6ec;padding:.2em 1em;margin:1em 0}
.warnings li{margin:.3em 0}.ok{color:#276;font-weight:bold}.bad{color:#a40;font-weight:bold}"""


def text(v) -> str:
    """A value as an engineer reads it: floats to 4 significant digits, booleans as yes/no,
    NaN and None as a dash."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def speed(v) -> str:
    """A belt speed [m/s] to the centimetre per second."""
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{float(v):.2f}"


def percent(v) -> str:
    """A share (0-1) as a percentage to one decimal."""
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{100 * float(v):.1f}"


def ratio(v) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{float(v):.3f}"


@dataclass(frozen=True)
class Col:
    key: str
    """Key of the row dict."""
    header: str
    """What the reader sees, with the unit in brackets."""
    fmt: Callable = text


def table(cols: Sequence[Col], rows: Sequence[dict], caption: str = "") -> str:
    """An HTML table of ``rows`` in a sideways-scrolling box."""
    h = ["<div class='scroll'><table>"]
    if caption:
        h.append(f"<caption>{html.escape(caption)}</caption>")
    h.append("<tr>" + "".join(f"<th>{html.escape(c.header)}</th>" for c in cols) + "</tr>")
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c.key)
            cls = " class='num'" if isinstance(v, (int, float)) and not isinstance(v, bool) else ""
            cells.append(f"<td{cls}>{html.escape(c.fmt(v))}</td>")
        h.append("<tr>" + "".join(cells) + "</tr>")
    h.append("</table></div>")
    return "\n".join(h)


def grid(header: Sequence[str], rows: Sequence[Sequence], caption: str = "") -> str:
    """A table given as a header and rows of values (first column: the row's name)."""
    cols = [Col(str(k), h) for k, h in enumerate(header)]
    return table(cols, [{str(k): v for k, v in enumerate(r)} for r in rows], caption)


def figure(name: str, caption: str) -> str:
    return (f'<figure><img src="figures/{html.escape(name)}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def psd_text(psd: Sequence[float]) -> str:
    """Mass fractions as percentages, e.g. ``21/17/62``."""
    return "/".join(f"{100 * p:.0f}" for p in psd)
