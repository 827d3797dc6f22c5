"""HTML fragments of the report, every text escaped: tables (a newline in a cell is a line
break), captions, figures as embedded PNGs whose alt text is their caption, sections,
lists, the claims' table with coloured verdicts, and equations. The page's CSS is
:mod:`rlstudy.report.page`'s.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import pandas as pd

from rlstudy.report.claims import Claim, claims_table
from rlstudy.report.explain import claims_compared
from rlstudy.report.original import SEED_TABLES
from rlstudy.report.store import RunStore
from rlstudy.report.tables import format_table
from rlstudy.report.text import fmt_count

__all__ = ["html_table", "caption_html", "figure_html", "tables_html", "section_html",
           "paragraph_html", "bullets_html", "missing_html", "claims_html", "equation_html",
           "claims_summary_html"]


def _cell(value: Any) -> str:
    text = "–" if value is None or (isinstance(value, float) and math.isnan(value)) else str(value)
    return html.escape(text).replace("\n", "<br>")


#: A table of at most this many rows is kept on one page in print (``rl-short``).
SHORT_TABLE_ROWS = 12


def html_table(df: pd.DataFrame, classes: str = "", widths: Sequence[float] | None = None,
               cell_classes: Mapping[str, Sequence[str]] | None = None) -> str:
    """A plain, print-friendly HTML table (escaped, no index). ``widths``: the columns'
    shares of the width (they wrap within them); ``cell_classes``: column -> one CSS class
    per row (e.g. a verdict's colour). A short table (:data:`SHORT_TABLE_ROWS`) does not
    break across pages in print."""
    cols = list(df.columns)
    colgroup = ""
    if widths is not None:
        total = float(sum(widths))
        colgroup = "<colgroup>" + "".join(f'<col style="width:{100 * w / total:.1f}%">'
                                          for w in widths) + "</colgroup>"
    head = "".join(f"<th>{_cell(c)}</th>" for c in cols)
    body = []
    for i, (_, row) in enumerate(df.iterrows()):
        cells = []
        for c in cols:
            cls = (cell_classes or {}).get(c)
            attr = f' class="{html.escape(cls[i])}"' if cls is not None else ""
            cells.append(f"<td{attr}>{_cell(row[c])}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    names = " ".join(["rl-table"] + (["rl-fixed"] if widths is not None else []) +
                     (["rl-short"] if len(df) <= SHORT_TABLE_ROWS else []) +
                     ([classes] if classes else []))
    return (f'<table class="{names}">{colgroup}<thead><tr>{head}</tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table>')


def caption_html(text: str) -> str:
    """'Table N: ...' / 'Figure N: ...' as a caption paragraph, the label in bold."""
    head, _, rest = text.partition(":")
    return f'<p class="caption"><b>{html.escape(head)}:</b>{html.escape(rest)}</p>'


def figure_html(fig: Any, caption: str, dpi: int = 110) -> str:
    """A matplotlib Figure as an embedded PNG (closed afterwards) whose alt text is its
    caption, with the caption below; only the caption when ``fig`` is None."""
    if fig is None:
        return f"<p class='missing'>{html.escape(caption)}</p>"
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight",
                metadata={"Software": None})
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode()
    return (f'<figure class="rl-figure"><img alt="{html.escape(caption)}" '
            f'src="data:image/png;base64,{data}">{caption_html(caption)}</figure>')


def tables_html(store: RunStore, tables: Iterable[int]) -> str:
    """Each original table: its caption, then our rows beside the replica's and the
    published ones."""
    parts = []
    for t in tables:
        spec = SEED_TABLES[t]
        df = format_table(store, t)
        how = ("Regret is mean ± std over seeds with the 95% interval of the mean below it, "
               "for our corrected code and for the replica of the original's code; the "
               "published regret is beside them, and ✓ marks it inside an interval; a row "
               "with a seed that never learns also gives the interval of the seeds that learn "
               "(the mixture rule: the interval over all seeds mixes the two)"
               if t == min(SEED_TABLES) else f"Columns as in Table {min(SEED_TABLES)}")
        parts.append(caption_html(f"Table {t}: {spec.caption}. {how}."))
        parts.append("<p class='missing'>No runs for this table.</p>" if df.empty else
                     html_table(df, widths=[4, 20, 10, 15, 15, 8, 13, 15]))
    return "".join(parts)


def section_html(heading: str, text: str = "", level: int = 3) -> str:
    """A heading and a paragraph, escaped."""
    para = f"<p>{html.escape(text)}</p>" if text else ""
    return f"<h{level}>{html.escape(heading)}</h{level}>{para}"


def paragraph_html(text: str) -> str:
    """One escaped paragraph."""
    return f"<p>{html.escape(text)}</p>"


def bullets_html(items: Iterable[str], ordered: bool = False) -> str:
    """An escaped bullet (or numbered) list."""
    tag = "ol" if ordered else "ul"
    return f"<{tag}>" + "".join(f"<li>{html.escape(t)}</li>" for t in items) + f"</{tag}>"


def missing_html(missing: pd.DataFrame) -> str:
    """A boxed notice listing the missing runs, or a line saying nothing is missing."""
    if missing.empty:
        return "<p><b>All runs are present:</b> every row of Tables 1–8, every curve of " \
               "Figures 2–6 and every configuration file has a finished run.</p>"
    items = "".join(f"<li><b>{html.escape(w)}</b>: {html.escape(d)}</li>"
                    for w, d in zip(missing["what"], missing["detail"]))
    return (f'<div class="missing"><p><b>{fmt_count(len(missing), "item")} missing.</b> The '
            f"report below is partial: tables, figures and claims that need these runs say so.</p>"
            f"<ul>{items}</ul></div>")


def claims_html(claims: list[Claim], sentences: bool = True) -> str:
    """The claims as one table (claim, the original, our estimate, test, p and Holm's p, the
    headline verdict and the unadjusted one), verdicts coloured; with ``sentences`` each
    claim's finding below it, and what an inconclusive one would need."""
    df = claims_table(claims)
    if sentences:
        df["Claim"] = [f"{c.text}\n→ {c.sentence}" + (
            f" Inconclusive: {c.reason}." if c.verdict == "inconclusive" and c.reason
            and c.reason.lower() not in c.sentence.lower() else "") for c in claims]
    classes = {"Verdict": [f"verdict-{v}" for v in df["Verdict"]],
               "Unadjusted": [f"verdict-{v}" for v in df["Unadjusted"]]}
    return html_table(df, classes="rl-dense", widths=[40, 12, 16, 10, 8, 7, 7],
                      cell_classes=classes)


def claims_summary_html(ours: list[Claim], replica: list[Claim]) -> str:
    """The body's claims table (:func:`~rlstudy.report.explain.claims_compared`): one row per
    claim, both codes' verdicts coloured, printed larger than the other tables."""
    df = claims_compared(ours, replica)
    if df.empty:
        return "<p>No claim is checked yet.</p>"
    classes = {c: [f"verdict-{v}" if v != "not checked" else "" for v in df[c]]
               for c in ("Our code", "The original's code")}
    return html_table(df, classes="rl-claims", widths=[29, 10, 16, 16, 9, 9, 11],
                      cell_classes=classes)


def equation_html(name: str, tex: str, scale: float = 0.5) -> str:
    """One equation as an embedded PNG (matplotlib mathtext) with its name; ``scale``
    maps the PNG's pixels (drawn at 200 dpi) to CSS pixels, so all equations share a size."""
    import struct

    from rlstudy.plots import render_math

    png = render_math(tex, fontsize=13, dpi=200)
    width = struct.unpack(">I", png[16:20])[0]
    data = base64.b64encode(png).decode()
    return (f'<p class="equation"><b>{html.escape(name)}</b>:<br><img alt="{html.escape(tex)}" '
            f'src="data:image/png;base64,{data}" style="width:{width * scale:.0f}px"></p>')
