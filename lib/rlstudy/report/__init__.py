"""The report: finished runs -> tables, figures, checked claims and ablations, rendered by
notebooks/report.ipynb and built to HTML and PDF by ``python -m rlstudy report``.

Modules, each one concept, imports pointing down the list: ``original`` (the original
report's tables, figures and sections as data), ``text`` (number formats), ``store``
(finding and loading runs), ``tables``, ``method``, ``provenance``, ``claims``, ``figures``,
``ablations``, ``html`` (fragments and CSS), ``build`` (papermill -> nbconvert -> WeasyPrint).
Which run belongs where comes from each run's meta.json config: ``table`` and ``row`` place
it in one of Tables 1-8, ``figure`` in one of Figures 2-6. No agent and no torch here.
This file only re-exports.
"""

from rlstudy.report.build import add_parser, build_report, external_refs, self_contained_html
from rlstudy.report.claims import (Claim, check_claims, claims_summary, claims_table,
                                   convergence_window)
from rlstudy.report.figures import (figure_caption, figure_curves, figure_label, figure_plot,
                                    many_seed_plot)
from rlstudy.report.html import (bullets_html, caption_html, claims_html, equation_html,
                                 html_table, missing_html, section_html, tables_html)
from rlstudy.report.method import equations, method_settings, method_text
from rlstudy.report.original import (SECTIONS, SEED_FIGURES, SEED_SOLVED, SEED_TABLES,
                                     FigureSpec, TableSpec, seed_episodes)
from rlstudy.report.page import PRINT_CSS
from rlstudy.report.provenance import elapsed_s, provenance_table, timing_table
from rlstudy.report.store import (RunStore, discover_runs, figure_runs, load_runs,
                                  many_seed_runs, study_runs, table_runs, variant_label)
from rlstudy.report.tables import evaluation_table, format_table, missing_runs, table_rows

__all__ = ["add_parser", "build_report", "external_refs", "self_contained_html", "Claim",
           "check_claims", "claims_summary", "claims_table", "convergence_window",
           "figure_caption", "figure_curves", "figure_label", "figure_plot", "many_seed_plot",
           "PRINT_CSS", "bullets_html", "caption_html", "claims_html", "equation_html",
           "html_table", "missing_html", "section_html", "tables_html", "equations",
           "method_settings", "method_text", "SECTIONS", "SEED_FIGURES", "SEED_SOLVED",
           "SEED_TABLES", "FigureSpec", "TableSpec", "seed_episodes", "elapsed_s",
           "provenance_table", "timing_table", "RunStore", "discover_runs", "figure_runs",
           "load_runs", "many_seed_runs", "study_runs", "table_runs", "variant_label",
           "evaluation_table", "format_table", "missing_runs", "table_rows"]
