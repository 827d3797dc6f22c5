"""rlstudy.report.page: the page's CSS styles every class the HTML fragments write.

How the tables lay out with it (A4 in WeasyPrint, 1280 px in Chromium) is tests/test_build.py's.
"""

import re

from rlstudy.report import plan
from rlstudy.report.page import PRINT_CSS


def test_the_css_is_one_style_element_for_screen_and_print():
    assert PRINT_CSS.strip().startswith('<style id="rlstudy-print">')
    assert PRINT_CSS.strip().endswith("</style>") and PRINT_CSS.count("<style") == 1
    assert re.search(r"@page \{ size: A4;", PRINT_CSS)
    assert "@media print {" in PRINT_CSS


def test_every_verdict_and_table_class_has_a_style():
    for outcome in plan.OUTCOMES:  # html.claims_html colours cells verdict-<outcome>
        assert f".verdict-{outcome} {{" in PRINT_CSS, outcome
    for cls in ("rl-table", "rl-fixed", "rl-short", "rl-dense", "rl-claims", "rl-figure"):
        assert f".{cls}" in PRINT_CSS, cls  # html.html_table's and figure_html's classes
    assert "p.caption" in PRINT_CSS and "div.missing" in PRINT_CSS
