"""HTML fragments of the report: tables, captions, sections, lists, claims and equations,
escaped. The page's CSS is :mod:`rlstudy.report.page`'s.
"""

from __future__ import annotations

import html
from collections.abc import Iterable

import pandas as pd

from rlstudy.report.claims import Claim
from rlstudy.report.original import SEED_TABLES
from rlstudy.report.store import RunStore
from rlstudy.report.tables import format_table, table_rows


__all__ = ["html_table", "caption_html", "tables_html", "section_html", "bullets_html",
           "missing_html", "claims_html", "equation_html"]


def html_table(df: pd.DataFrame, wrap: bool = False) -> str:
    """A plain, print-friendly HTML table (escaped, no index); ``wrap``: cells may wrap
    at spaces in print (for wide tables)."""
    classes = "rl-table rl-wrap" if wrap else "rl-table"
    return df.to_html(index=False, classes=classes, border=0, escape=True, na_rep="–")


def caption_html(text: str) -> str:
    """'Table N: ...' / 'Figure N: ...' as a caption paragraph, the label in bold."""
    head, _, rest = text.partition(":")
    return f'<p class="caption"><b>{html.escape(head)}:</b>{html.escape(rest)}</p>'


def tables_html(store: RunStore, tables: Iterable[int]) -> str:
    """Each seed table's caption and our rows beside the published ones, as HTML."""
    parts = []
    for t in tables:
        rows, spec = table_rows(store, t), SEED_TABLES[t]
        parts.append(caption_html(f"Table {t}: {spec.caption} ({spec.algorithm}, {spec.variant}). "
                                  "Our regret is mean ± std over seeds; the seed's published "
                                  "regret is beside it."))
        parts.append("<p class='missing'>No runs for this table.</p>" if rows.empty
                     else html_table(format_table(rows, t)))
    return "".join(parts)


def section_html(heading: str, text: str = "", level: int = 3) -> str:
    """A heading and a paragraph, escaped."""
    para = f"<p>{html.escape(text)}</p>" if text else ""
    return f"<h{level}>{html.escape(heading)}</h{level}>{para}"


def bullets_html(items: Iterable[str]) -> str:
    """An escaped bullet list."""
    return "<ul>" + "".join(f"<li>{html.escape(t)}</li>" for t in items) + "</ul>"


def missing_html(missing: pd.DataFrame) -> str:
    """A boxed notice listing the missing runs, or a line saying nothing is missing."""
    if missing.empty:
        return "<p><b>All runs are present:</b> every row of Tables 1–8 and every curve of " \
               "Figures 2–6 has a finished run.</p>"
    items = "".join(f"<li><b>{html.escape(w)}</b>: {html.escape(d)}</li>"
                    for w, d in zip(missing["what"], missing["detail"]))
    return (f'<div class="missing"><p><b>{len(missing)} item(s) missing.</b> The report below '
            f"is partial: tables, figures and claims that need these runs say so.</p>"
            f"<ul>{items}</ul></div>")


def claims_html(claims: list[Claim]) -> str:
    """The claims as a list: the seed's claim, the verdict (coloured), evidence, finding."""
    items = []
    for c in claims:
        cls = "verdict-" + c.verdict_text.replace(" ", "-")
        ev = f" ({c.evidence})" if c.evidence else ""
        items.append(f'<li><p><i>Seed: {html.escape(c.text)}</i><br><span class="{cls}">'
                     f"{c.verdict_text.capitalize()}</span>{html.escape(ev)}. "
                     f"{html.escape(c.sentence)}</p></li>")
    return f'<ol class="claims">{"".join(items)}</ol>'


def equation_html(name: str, tex: str, scale: float = 0.5) -> str:
    """One equation as an embedded PNG (matplotlib mathtext) with its name; ``scale``
    maps the PNG's pixels (drawn at 200 dpi) to CSS pixels, so all equations share a size."""
    import base64
    import struct

    from rlstudy.plots import render_math

    png = render_math(tex, fontsize=13, dpi=200)
    width = struct.unpack(">I", png[16:20])[0]
    data = base64.b64encode(png).decode()
    return (f'<p class="equation"><b>{html.escape(name)}</b>:<br><img alt="{html.escape(tex)}" '
            f'src="data:image/png;base64,{data}" style="width:{width * scale:.0f}px"></p>')

