"""The report: finished runs -> tables, figures, checked claims, the replica's story and the
ablations, rendered by notebooks/report.ipynb and built to HTML and PDF by
``python -m rlstudy report``.

Modules, each one concept, imports pointing up the list: ``original`` (the original
report as data: citation, tables, figures, sections, defects, inferences), ``claim_specs``
(the original's claims as data: one spec per claim), ``text`` (number
formats), ``plan`` (the analysis plan: the verdict rule, the tests, Holm, the two codes'
reading, for the claims and the ablations alike), ``confirm`` (the pre-registered
confirmatory round's plan as data), ``store`` (finding and loading runs),
``tables``, ``failures`` (the seeds that never learn), ``solved`` (is each figure's run
solved), ``provenance``, ``claims_words`` (the checks' sentences, read from their
facts), ``claims`` (the checks), ``method``, ``checks`` (which runs each claim reads),
``figures``, ``ablation_plan`` (which runs each ablation compares), ``numbering`` (our
tables' and figures' numbers, by reference), ``ablations``, ``explain`` (what explains the
original's numbers), ``findings`` (claims.csv and rows.csv), ``cross_cpu`` (the conclusions
across kinds of CPU: the committed runs beside a retrain on another), ``diagnosis`` (why seeds never
learn), ``facts`` (the headline facts, computed once), ``summary`` (the first page: the
facts in words), ``conclusions`` (discussion and limitations), ``html`` (fragments),
``page`` (the CSS), ``build`` (papermill -> nbconvert -> WeasyPrint). Which run belongs
where comes from each run's meta.json config: ``table`` and ``row`` place it in one of
Tables 1-8, ``figure`` in one of Figures 2-6. No agent and no torch here. This file
only re-exports.
"""

from rlstudy.report.ablation_plan import MATCHED_BASELINE
from rlstudy.report.ablations import (
                                      ABLATIONS,
                                      ablation_effects,
                                      ablation_figure,
                                      ablation_sentences,
                                      ablation_table,
                                      effects_forest,
)
from rlstudy.report.build import add_parser, build_report, external_refs, self_contained_html
from rlstudy.report.checks import check_claims, construction_notes
from rlstudy.report.claims import Claim, claims_table
from rlstudy.report.conclusions import discussion, limitations
from rlstudy.report.confirm import load_plan, plan_commit, plan_sentence
from rlstudy.report.cross_cpu import (
                                      cross_cpu_facts,
                                      cross_cpu_sentence,
                                      cross_cpu_table,
                                      load_cross,
)
from rlstudy.report.diagnosis import (
                                      baseline_in_light,
                                      diagnoses,
                                      diagnosis_runs,
                                      diagnosis_sentences,
                                      dqn_stuck,
                                      entropy_caption,
                                      entropy_plot,
                                      fail_rate_rows,
                                      fail_rates,
                                      study_extras,
                                      yardstick,
)
from rlstudy.report.explain import (
                                      changed_claims,
                                      claims_compared,
                                      compared_sentence,
                                      construction_sentence,
                                      explain_table,
                                      inferences_table,
                                      unexplained_sentences,
)
from rlstudy.report.facts import covered_runs, report_facts
from rlstudy.report.failures import all_learn_note, failure_table, never_learned_rule
from rlstudy.report.figures import (
                                      claims_forest,
                                      curves_plot,
                                      figure_caption,
                                      figure_curves,
                                      figure_plot,
                                      many_seed_plot,
                                      scatter_plot,
)
from rlstudy.report.findings import claims_frame, rows_frame, write_findings
from rlstudy.report.html import (
                                      bullets_html,
                                      caption_html,
                                      claims_html,
                                      claims_summary_html,
                                      equation_html,
                                      figure_html,
                                      html_table,
                                      missing_html,
                                      paragraph_html,
                                      section_html,
                                      tables_html,
)
from rlstudy.report.method import equations, method_settings, method_text, verdict_rule
from rlstudy.report.numbering import Numbering, report_numbering
from rlstudy.report.original import (
                                      ALGORITHMS,
                                      CITATION,
                                      DEFECTS,
                                      SECTIONS,
                                      SEED_FIGURES,
                                      SEED_SOLVED,
                                      SEED_TABLES,
                                      FigureSpec,
                                      TableSpec,
                                      seed_episodes,
)
from rlstudy.report.page import PRINT_CSS
from rlstudy.report.plan import reading
from rlstudy.report.provenance import (
                                      busy_s,
                                      elapsed_s,
                                      provenance_table,
                                      timing_summary,
                                      timing_table,
)
from rlstudy.report.solved import solved_table
from rlstudy.report.store import (
                                      RunStore,
                                      discover_runs,
                                      figure_runs,
                                      left_out,
                                      load_runs,
                                      many_seed_runs,
                                      other_runs,
                                      study_runs,
                                      table_runs,
                                      timings_path,
                                      variant_label,
)
from rlstudy.report.summary import summary_sentences, summary_table
from rlstudy.report.tables import (
                                      REPLICA,
                                      defects_table,
                                      format_table,
                                      missing_runs,
                                      other_runs_table,
                                      reproduction,
                                      run_label,
                                      table_rows,
)

__all__ = ["load_plan", "plan_commit", "plan_sentence", "construction_notes",
           "construction_sentence", "cross_cpu_facts",
           "cross_cpu_sentence", "cross_cpu_table", "load_cross",
           "baseline_in_light", "MATCHED_BASELINE", "ALGORITHMS", "inferences_table",
           "claims_summary_html",
           "compared_sentence",
           "covered_runs", "report_facts", "Numbering", "report_numbering",
           "ABLATIONS", "ablation_effects", "ablation_figure", "ablation_sentences",
           "ablation_table", "effects_forest", "add_parser", "build_report", "external_refs",
           "self_contained_html", "Claim", "check_claims", "claims_table",
           "changed_claims", "claims_compared", "explain_table", "unexplained_sentences",
           "claims_forest",
           "figure_caption", "figure_curves", "run_label", "figure_plot", "many_seed_plot",
           "scatter_plot", "bullets_html", "caption_html", "claims_html", "equation_html",
           "figure_html", "html_table", "missing_html", "paragraph_html", "section_html",
           "tables_html", "equations", "method_settings", "method_text", "verdict_rule",
           "CITATION", "DEFECTS", "SECTIONS", "SEED_FIGURES", "SEED_SOLVED", "SEED_TABLES",
           "FigureSpec", "TableSpec", "seed_episodes", "PRINT_CSS", "elapsed_s", "busy_s",
           "provenance_table", "timing_table", "RunStore", "discover_runs",
           "left_out", "figure_runs",
           "load_runs", "many_seed_runs", "other_runs", "study_runs", "table_runs",
           "timings_path", "variant_label", "discussion", "limitations", "summary_sentences",
           "curves_plot", "timing_summary",
           "defects_table", "summary_table", "REPLICA", "failure_table", "all_learn_note",
           "never_learned_rule",
           "format_table", "missing_runs", "other_runs_table", "reproduction", "solved_table",
           "table_rows", "claims_frame", "rows_frame", "write_findings", "reading",
           "diagnoses", "diagnosis_runs", "diagnosis_sentences", "dqn_stuck", "entropy_caption",
           "entropy_plot", "fail_rate_rows", "fail_rates", "study_extras", "yardstick"]
