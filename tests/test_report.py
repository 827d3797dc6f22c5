"""The report as a whole: the smoke report built end to end, its command and its notebook.

The tests of one report module live in tests/test_<module>.py; here stay those of the whole
report.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

from rlstudy import layout
from rlstudy import report as R
from rlstudy.report import ablations as A

REPO = Path(__file__).resolve().parents[1]


def pdf_pages(pdf: bytes) -> int:
    """Count /Type /Page objects, inflating compressed object streams (no PDF library)."""
    text = pdf
    for m in re.finditer(rb"stream\r?\n(.*?)endstream", pdf, re.S):
        try:
            text += zlib.decompress(m.group(1))
        except zlib.error:
            pass
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", text))


@pytest.mark.slow
def test_smoke_report_builds(tmp_path, runs_root):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "rlstudy", "report", "--profile", "smoke", "--runs-root",
           str(runs_root), "--out-dir", str(out), "--params-dir", ""]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    html = (out / "report.html").read_text()
    for t in range(1, 9):
        assert f"<b>Table {t}:</b>" in html
    for f in range(2, 7):
        assert f"<b>Figure {f}:</b>" in html
    assert "All runs are present" in html
    text = html.replace("&#x27;", "'")
    for heading in ("Summary", "1 Method", "6 Ours against the published values",
                    "7 The original's claims", "8 Greedy evaluation and seeds that never learn",
                    "9 What explains the original's numbers", "10 Ablations", "11 Other runs",
                    "12 Discussion and limitations", "13 Timing and provenance", "Appendix"):
        assert f">{heading}" in text, heading
    refs = R.report_numbering(others=len(R.other_runs_table(
        R.load_runs(runs_root), R.covered_runs(R.load_runs(runs_root)))))
    for i, ab in enumerate(A.ABLATIONS):
        assert f"10.{i + 1} {ab.title}" in text
        assert f"<b>{refs.ref('ablation:' + ab.key)}:</b>" in html
        assert f"<b>{refs.ref('ablation-figure:' + ab.key)}:</b>" in html
    for kind, first in (("Table", 9), ("Figure", 7)):  # ours, numbered in order of appearance
        seen = [int(n) for n in re.findall(rf"<b>{kind} (\d+):</b>", html) if int(n) >= first]
        assert list(dict.fromkeys(seen)) == refs.in_order(kind), kind
    assert "cannot be decided yet" not in html and "not run yet" not in html
    assert "<b>Figure 5b:</b>" in html and "with 8 seeds" in html
    assert "inconclusive" in html and "confirmed" in html
    assert len(re.findall(r'<img alt="Figure [^"]+" src="data:image/png;base64,', html)) >= 5 + 3
    assert "<script" not in html and R.external_refs(html) == []
    claims_csv, rows_csv = (out / "claims.csv").read_text(), (out / "rows.csv").read_text()
    assert claims_csv.splitlines()[0] == ",".join(R.findings.CLAIM_COLUMNS)
    assert rows_csv.splitlines()[0] == ",".join(R.findings.ROW_COLUMNS)
    assert len(rows_csv.splitlines()) == 1 + len(R.reproduction(R.load_runs(runs_root)))
    assert "Traceback" not in html
    assert 'data-mime-type="application/vnd.jupyter.stderr"' not in html  # no warnings
    pdf = (out / "report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and pdf_pages(pdf) >= 1
    nb = json.loads((out / "report.ipynb").read_text())
    assert nb["metadata"]["papermill"]["parameters"]["profile"] == "smoke"
    assert not list(out.glob(".tmp-*"))


def test_cli_registers_report():
    from rlstudy.cli import build_parser

    args = build_parser().parse_args(["report", "--profile", "smoke"])
    assert args.profile == "smoke" and callable(args.func)


@pytest.mark.slow
def test_the_report_notebook_runs_where_jupyterlab_starts_it(tmp_path, runs_root):
    """Opened in JupyterLab, report.ipynb's kernel starts in notebooks/: its default
    runs_dir ("reports/runs") is the project root's, found above that folder."""
    from conftest import papermill_command

    project = tmp_path / "project"
    (project / "params").mkdir(parents=True)
    (project / "notebooks").mkdir()
    shutil.copytree(runs_root, project / "reports/runs")
    out = tmp_path / "report.ipynb"
    env = {k: v for k, v in os.environ.items() if k != layout.ROOT_ENV}
    proc = subprocess.run(papermill_command(REPO / "notebooks/report.ipynb", out, "-p",
                                            "profile", "smoke", "-p", "params_dir", "",
                                            cwd=project / "notebooks"),
                          cwd=project / "notebooks", capture_output=True, text=True,
                          timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = out.read_text()
    n = len(R.load_runs(runs_root).runs)
    assert f"from {n} finished runs" in text
