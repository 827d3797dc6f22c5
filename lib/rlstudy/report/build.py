"""``python -m rlstudy report``: execute notebooks/report.ipynb with papermill on a profile's
runs, convert it to self-contained HTML (nbconvert) and to PDF (WeasyPrint), each file
written to a temporary name and renamed into place.
"""

from __future__ import annotations

import argparse
import logging
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from rlstudy import layout
from rlstudy.layout import relative_path
from rlstudy.report.page import PRINT_CSS
from rlstudy.report.store import discover_runs

log = logging.getLogger(__name__)


__all__ = ["self_contained_html", "external_refs", "build_report", "add_parser"]


_SCRIPT_RE = re.compile(r"<script\b[^>]*>.*?</script\s*>", re.S | re.I)


_EXT_LINK_RE = re.compile(r"<link\b[^>]*href\s*=\s*[\"']?https?://[^>]*>", re.I)


_REF_RE = re.compile(r"""(?:\bsrc|\bhref)\s*=\s*["']?(https?://[^"'\s>]+)|"""
                     r"""url\(\s*["']?(https?://[^"')]+)|@import\s+["'](https?://[^"']+)""", re.I)


def self_contained_html(html: str) -> str:
    """Drop every <script> (the report needs none: no MathJax, no require.js) and every
    external stylesheet link, and add the report's screen and print CSS."""
    html = _SCRIPT_RE.sub("", html)
    html = _EXT_LINK_RE.sub("", html)
    return html.replace("</head>", PRINT_CSS + "</head>", 1)


def external_refs(html: str) -> list[str]:
    """Every http(s) URL the page would load: src=, href= of stylesheets/scripts, CSS url()
    and @import. Plain <a href> links to outside pages are not loads and are ignored."""
    refs = []
    for m in _REF_RE.finditer(html):
        url = next(g for g in m.groups() if g)
        start = html.rfind("<", 0, m.start())
        tag = html[start:start + 3].lower() if start >= 0 else ""
        if m.group(1) and tag.startswith("<a"):
            continue
        refs.append(url)
    return refs


def build_report(profile: str = "full", runs_root: str | Path | None = None,
                 out_dir: str | Path | None = None, params_dir: str | Path | None = "params",
                 notebook: str | Path = "notebooks/report.ipynb", pdf: bool = True,
                 timeout_s: int = 1800) -> dict[str, Path]:
    """Execute the report notebook on a profile's runs, then write report.ipynb,
    report.html (self-contained) and report.pdf into ``out_dir``, each atomically.

    Returns the paths written. Raises subprocess.CalledProcessError if the notebook fails.
    """
    from nbconvert import HTMLExporter
    import nbformat

    runs = Path(runs_root or layout.runs_root(profile)).resolve()
    out_dir = Path(out_dir or layout.profile_root(profile)).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"ipynb": out_dir / "report.ipynb", "html": out_dir / "report.html",
             "pdf": out_dir / "report.pdf"}
    tmp = {k: Path(tempfile.mkstemp(prefix=".tmp-report-", suffix=f".{k}", dir=out_dir)[1])
           for k in paths}
    try:
        cwd = Path.cwd()  # papermill runs the notebook there (--cwd .): paths shown below it
        cmd = [sys.executable, "-m", "papermill", "-k", "python3", "--cwd", ".",
               "--no-progress-bar", "--execution-timeout", str(timeout_s), str(notebook),
               str(tmp["ipynb"]), "-p", "runs_dir", relative_path(runs, cwd),
               "-p", "profile", profile,
               "-p", "params_dir", relative_path(Path(params_dir), cwd) if params_dir else ""]
        log.info("executing %s", notebook)
        subprocess.run(cmd, check=True)
        nb = nbformat.read(tmp["ipynb"], as_version=4)
        exporter = HTMLExporter(template_name="lab", exclude_input=True,
                                exclude_input_prompt=True, exclude_output_prompt=True)
        body, _ = exporter.from_notebook_node(
            nb, resources={"metadata": {"name": f"rlstudy report ({profile} profile)"}})
        html = self_contained_html(body)
        refs = external_refs(html)
        if refs:
            raise RuntimeError(f"report HTML still loads external resources: {refs[:5]}")
        tmp["html"].write_text(html, encoding="utf-8")
        for t in tmp.values():
            t.chmod(0o644)
        if pdf:
            import weasyprint

            for name in ("weasyprint", "weasyprint.progress"):
                logging.getLogger(name).setLevel(logging.ERROR)
            logging.getLogger("fontTools").setLevel(logging.ERROR)
            weasyprint.HTML(filename=str(tmp["html"]), base_url=str(out_dir)).write_pdf(
                str(tmp["pdf"]))
        for k in paths:
            if k == "pdf" and not pdf:
                continue
            os.replace(tmp[k], paths[k])
    finally:
        for t in tmp.values():
            t.unlink(missing_ok=True)
    return {k: v for k, v in paths.items() if v.exists()}


def _cmd(args: argparse.Namespace) -> int:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    t = time.perf_counter()
    runs = args.runs_root or layout.runs_root(args.profile, args.reports)
    out_dir = args.out_dir or layout.profile_root(args.profile, args.reports)
    n = len(discover_runs(runs))
    print(f"report ({args.profile} profile): {n} finished runs under {runs}", flush=True)
    try:
        paths = build_report(args.profile, runs, out_dir, args.params_dir, args.notebook,
                             pdf=not args.no_pdf, timeout_s=args.timeout)
    except subprocess.CalledProcessError as err:
        print(f"error: the report notebook failed (exit {err.returncode}); see the traceback "
              f"above", file=sys.stderr)
        return 1
    for p in paths.values():
        print(f"wrote {p}")
    print(f"report built in {time.perf_counter() - t:.0f} s")
    return 0


def add_parser(sub: Any) -> None:
    p = sub.add_parser("report", help="execute notebooks/report.ipynb on a profile's runs and "
                                      "write report.ipynb, report.html and report.pdf")
    p.add_argument("--profile", default="full",
                   help="profile whose runs to report (default full: reports/runs -> reports/; "
                        "other: reports/profiles/NAME/)")
    p.add_argument("--reports", default="reports", help="reports folder (default reports)")
    p.add_argument("--runs-root", help="read runs from here instead of the profile's runs folder")
    p.add_argument("--out-dir", help="write the report here instead of the profile's folder")
    p.add_argument("--params-dir", default="params",
                   help="params folder, to list params files without a finished run")
    p.add_argument("--notebook", default="notebooks/report.ipynb", help="the report notebook")
    p.add_argument("--no-pdf", action="store_true", help="skip the PDF")
    p.add_argument("--timeout", type=int, default=1800, help="notebook cell timeout, seconds")
    p.set_defaults(func=_cmd)
