"""rlstudy.report.html: the report's HTML fragments, every text escaped.

Tables (a newline in a cell is a line break, a missing value a dash, column shares and
per-cell classes), captions with their label in bold, headings, paragraphs, lists, the
missing-runs notice, the claims' tables and each original table's caption.
"""

import html

import pandas as pd

from rlstudy import report as R
from rlstudy.report.html import SHORT_TABLE_ROWS


def test_html_table_escapes_breaks_lines_and_dashes_missing_values():
    df = pd.DataFrame({"A <x>": ["one\ntwo", None], "B": [1.5, float("nan")]})
    out = R.html_table(df)
    assert out.startswith('<table class="rl-table rl-short"><thead><tr><th>A &lt;x&gt;</th>'
                          '<th>B</th></tr></thead><tbody>')
    assert "<tr><td>one<br>two</td><td>1.5</td></tr><tr><td>–</td><td>–</td></tr>" in out
    assert out.endswith("</tbody></table>") and "<colgroup>" not in out


def test_html_table_shares_the_width_and_colours_cells():
    df = pd.DataFrame({"a": ["x", "y"], "b": ["1", "2"]})
    out = R.html_table(df, classes="rl-dense", widths=[1, 3],
                       cell_classes={"b": ["good", "bad <"]})
    assert out.startswith('<table class="rl-table rl-fixed rl-short rl-dense"><colgroup>'
                          '<col style="width:25.0%"><col style="width:75.0%"></colgroup>')
    assert '<td>x</td><td class="good">1</td>' in out
    assert '<td class="bad &lt;">2</td>' in out


def test_only_a_short_table_is_kept_on_one_page():
    short = pd.DataFrame({"n": range(SHORT_TABLE_ROWS)})
    long = pd.DataFrame({"n": range(SHORT_TABLE_ROWS + 1)})
    assert 'class="rl-table rl-short"' in R.html_table(short)
    assert 'class="rl-table"' in R.html_table(long)


def test_captions_headings_paragraphs_and_lists_are_escaped():
    assert R.caption_html("Table 3: a <b> & c") == \
        '<p class="caption"><b>Table 3:</b> a &lt;b&gt; &amp; c</p>'
    assert R.section_html("1 Method", "a < b") == "<h3>1 Method</h3><p>a &lt; b</p>"
    assert R.section_html("Appendix", level=2) == "<h2>Appendix</h2>"
    assert R.paragraph_html("x & y") == "<p>x &amp; y</p>"
    assert R.bullets_html(["a", "<b>"]) == "<ul><li>a</li><li>&lt;b&gt;</li></ul>"
    assert R.bullets_html(["a"], ordered=True) == "<ol><li>a</li></ol>"


def test_missing_html_lists_each_item_or_says_all_are_present():
    none = R.missing_html(pd.DataFrame(columns=["what", "detail"]))
    assert none.startswith("<p><b>All runs are present:</b>")
    two = R.missing_html(pd.DataFrame({"what": ["Figure 2", "Table 1, row 1"],
                                       "detail": ["1 run found, two variants needed",
                                                  "no finished run (a < b)"]}))
    assert two.startswith('<div class="missing"><p><b>2 items missing.</b>')
    assert "<li><b>Figure 2</b>: 1 run found, two variants needed</li>" in two
    assert "<li><b>Table 1, row 1</b>: no finished run (a &lt; b)</li>" in two


def test_claims_tables_colour_each_verdict(store):
    claims = R.check_claims(store)
    out = R.claims_html(claims)
    assert out.count("<tr>") == len(claims) + 1  # the header and one row per claim
    assert out.count('class="verdict-') == 2 * len(claims)  # the verdict and the unadjusted
    first = claims[0]
    assert html.escape(f"{first.text}\n→ {first.sentence}").replace("\n", "<br>") in out
    assert "→" not in R.claims_html(claims, sentences=False)
    assert R.claims_summary_html([], []) == "<p>No claim is checked yet.</p>"
    summary = R.claims_summary_html(claims, [])  # no replica: its column is left uncoloured
    assert summary.count(">not checked</td>") == len(claims)
    assert summary.count('class="verdict-') == len(claims)


def test_tables_html_captions_each_original_table(store):
    out = R.tables_html(store, [1, 2])
    assert out.startswith('<p class="caption"><b>Table 1:</b> Configurations for Type 1 on '
                          "CartPole. Regret is mean ± std over seeds")
    assert "<b>Table 2:</b> Configurations for Type 2 on CartPole. Columns as in Table 1.</p>" \
        in out
    assert out.count("<table") == 2
