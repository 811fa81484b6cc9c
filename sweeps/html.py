"""Small HTML pieces shared by the self-contained reports (sweeps and realdata).

Pure string building: no renderer, no dataset code, so any report may use it
(:mod:`realdata` included, which must not import :mod:`render`).
"""

from __future__ import annotations

import base64
import html
from typing import Any

import numpy as np

CSS = """
body{font-family:system-ui,sans-serif;margin:24px;max-width:1150px;color:#222}
h1{font-size:22px} h2{font-size:18px;margin-top:28px;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:13px;margin:8px 0}
td,th{border:1px solid #ccc;padding:3px 7px;text-align:right} th{background:#f2f2f2}
td:first-child,th:first-child{text-align:left} .note{color:#555;font-size:13px}
img{max-width:100%;border:1px solid #ddd;margin:4px 0} .bad{color:#b00}
"""


def img_tag(png: bytes, alt: str) -> str:
    """An ``<img>`` with the PNG embedded as a data URI."""
    data = base64.b64encode(png).decode()
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def fmt_cell(v: Any, digits: int = 2) -> str:
    """A table cell: floats rounded, missing values as an en dash, text escaped."""
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return html.escape(str(v))


def table(header: list[str], rows: list[list[Any]]) -> str:
    """A plain HTML table of the rows under the header."""
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{fmt_cell(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"
