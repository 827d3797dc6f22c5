"""``python -m rlstudy report``: execute notebooks/report.ipynb with papermill on a profile's
runs, convert it to self-contained HTML (nbconvert) and to PDF (WeasyPrint), each file
written to a temporary name and renamed into place; the notebook writes claims.csv and
rows.csv beside them.

Same runs in, same bytes out: the executed notebook keeps fixed cell ids (papermill's
injected-parameters cell gets a fixed one) and loses papermill's and the kernel's
timestamps; the HTML and PDF carry no build date, only the latest run's finish (as the
PDF's creation date). A build prints its progress and nothing else: papermill and the
kernel log warnings and errors only, every image gets alt text (its caption), and
WeasyPrint's progress messages are off.
"""

from __future__ import annotations

import argparse
import copy
import html as html_lib
import json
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
from rlstudy.report.store import discover_runs, left_out

log = logging.getLogger(__name__)


__all__ = ["self_contained_html", "external_refs", "normalise_notebook", "image_alts",
           "runs_date", "notebook_html", "build_report", "add_parser"]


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


# papermill in a child process, as its CLI would run it, but with the kernel's log at ERROR
# (ipykernel warns "Kernel is running over TCP without encryption" on every start; the
# kernel listens on 127.0.0.1 only) and papermill's own log at WARNING (no "Input
# Notebook:" lines). An error in a cell still ends it with papermill's traceback, exit 1.
_PAPERMILL = """
import json, logging, sys
logging.basicConfig(level=logging.WARNING, format="%(message)s")
import papermill
a = json.loads(sys.argv[1])
papermill.execute_notebook(a["input"], a["output"], parameters=a["parameters"],
                           kernel_name="python3", cwd=".", progress_bar=False,
                           execution_timeout=a["timeout"],
                           extra_arguments=["--IPKernelApp.log_level=ERROR"])
"""


_INJECTED_ID = "injected-parameters"


def normalise_notebook(nb: Any, output_path: str) -> Any:
    """Make an executed notebook depend on its inputs only (in place; returns it): every
    cell keeps its own id and papermill's injected-parameters cell gets a fixed one
    (papermill gives it a random id on every run); papermill's start/end times and
    durations and the kernel's execution timestamps are dropped; the output path is the
    final one, not the temporary file's."""
    for cell in nb.cells:
        if _INJECTED_ID in cell.get("metadata", {}).get("tags", []):
            cell["id"] = _INJECTED_ID
        cell.get("metadata", {}).pop("execution", None)
        for key in ("start_time", "end_time", "duration"):
            cell.get("metadata", {}).get("papermill", {}).pop(key, None)
    ids = [c.get("id") for c in nb.cells]
    if None in ids or len(set(ids)) != len(ids):  # never two cells with one id
        for i, cell in enumerate(nb.cells):
            cell["id"] = f"cell-{i}"
    pm = nb.metadata.get("papermill")
    if pm is not None:
        for key in ("start_time", "end_time", "duration"):
            pm.pop(key, None)
        pm["output_path"] = output_path
    return nb


_CAPTION_RE = re.compile(r"<p\b[^>]*class=[\"']caption[\"'][^>]*>(.*?)</p>", re.S | re.I)
_TAG_RE = re.compile(r"<[^>]+>")
_IMAGE_TYPES = ("image/png", "image/jpeg")


def _text(value: Any) -> str:
    return "".join(value) if isinstance(value, list) else str(value)


def image_alts(nb: Any) -> Any:
    """A copy of ``nb`` for the HTML export in which every image output (a figure the
    notebook displayed) carries its alt text in ``metadata["alt"]``: the text of the first
    caption (``<p class="caption">``) among the outputs after it, up to the next image, or
    "figure" where none follows."""
    nb = copy.deepcopy(nb)
    for cell in nb.cells:
        outputs = cell.get("outputs", [])
        for i, out in enumerate(outputs):
            if not any(t in out.get("data", {}) for t in _IMAGE_TYPES):
                continue
            alt = "figure"
            for later in outputs[i + 1:]:
                data = later.get("data", {})
                if any(t in data for t in _IMAGE_TYPES):
                    break
                m = _CAPTION_RE.search(_text(data.get("text/html", "")))
                if m:
                    alt = " ".join(html_lib.unescape(_TAG_RE.sub("", m.group(1))).split())
                    break
            out.setdefault("metadata", {})["alt"] = alt
    return nb


# the lab template with alt text on embedded images (nbconvert's own has none, and warns)
_TEMPLATE = "rlstudy-lab.html.j2"
_TEMPLATE_SOURCE = """{%- extends 'index.html.j2' -%}
{%- block data_png scoped -%}
{{ super() | replace('<img src=', '<img alt="' ~ (output.metadata.get('alt', 'figure')
   | escape_html) ~ '" src=') }}
{%- endblock data_png -%}
{%- block data_jpg scoped -%}
{{ super() | replace('<img src=', '<img alt="' ~ (output.metadata.get('alt', 'figure')
   | escape_html) ~ '" src=') }}
{%- endblock data_jpg -%}
"""


def runs_date(runs_root: str | Path) -> str | None:
    """The latest ``finished_at`` of the finished runs under ``runs_root`` (ISO 8601, as
    meta.json has it), or None: the date of the data, used as the PDF's creation date."""
    dates = []
    for run in discover_runs(runs_root):
        try:
            when = json.loads((run / "meta.json").read_text()).get("finished_at")
        except (OSError, ValueError):
            continue
        if isinstance(when, str) and when:
            dates.append(when)
    return max(dates) if dates else None


def _date_meta(html: str, when: str | None) -> str:
    """``<meta name="dcterms.created/modified">`` (WeasyPrint's PDF dates) from ``when``."""
    if not when:
        return html
    tags = "".join(f'<meta name="dcterms.{k}" content="{html_lib.escape(when)}">'
                   for k in ("created", "modified"))
    return html.replace("</head>", tags + "</head>", 1)


def _quiet_weasyprint() -> None:
    """WeasyPrint logs its progress at INFO, three lines of it while importing (so the
    level is set before the import), and a warning for every CSS rule of JupyterLab's
    stylesheet it does not support: errors only (an unreadable image, say)."""
    for name in ("weasyprint", "weasyprint.progress", "fontTools"):
        logging.getLogger(name).setLevel(logging.ERROR)


def notebook_html(nb: Any, title: str, date: str | None = None) -> str:
    """An executed notebook as the report's page: nbconvert's lab template without inputs
    or prompts, every image with alt text, made self-contained (:func:`self_contained_html`,
    the page's CSS) and dated ``date`` (the PDF's creation date) when given."""
    import jinja2
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="lab", exclude_input=True,
                            exclude_input_prompt=True, exclude_output_prompt=True,
                            extra_loaders=[jinja2.DictLoader({_TEMPLATE: _TEMPLATE_SOURCE})],
                            template_file=_TEMPLATE)
    body, _ = exporter.from_notebook_node(image_alts(nb), resources={"metadata": {"name": title}})
    return _date_meta(self_contained_html(body), date)


def build_report(profile: str = "full", runs_root: str | Path | None = None,
                 out_dir: str | Path | None = None, params_dir: str | Path | None = "params",
                 notebook: str | Path = "notebooks/report.ipynb", pdf: bool = True,
                 timeout_s: int = 1800) -> dict[str, Path]:
    """Execute the report notebook on a profile's runs, then write report.ipynb,
    report.html (self-contained) and report.pdf into ``out_dir``, each atomically; the
    notebook writes the findings as data beside them (claims.csv, rows.csv).

    Returns the paths written. Raises subprocess.CalledProcessError if the notebook fails.
    """
    import nbformat

    runs = Path(runs_root or layout.runs_root(profile)).resolve()
    out_dir = Path(out_dir or layout.profile_root(profile)).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"ipynb": out_dir / "report.ipynb", "html": out_dir / "report.html",
             "pdf": out_dir / "report.pdf"}
    tmp = {k: Path(tempfile.mkstemp(prefix=".tmp-report-", suffix=f".{k}", dir=out_dir)[1])
           for k in paths}
    try:
        # papermill runs the notebook in the project root; the notebook resolves its paths
        # there too (so it reads the same runs opened in JupyterLab from notebooks/)
        cwd = layout.project_root()
        args = {"input": str(notebook), "output": str(tmp["ipynb"]), "timeout": timeout_s,
                "parameters": {"runs_dir": relative_path(runs, cwd), "profile": profile,
                               "params_dir": (relative_path(Path(params_dir), cwd)
                                              if params_dir else ""),
                               "findings_dir": relative_path(out_dir, cwd)}}
        log.info("executing %s", notebook)
        subprocess.run([sys.executable, "-c", _PAPERMILL, json.dumps(args)], check=True,
                       cwd=cwd)
        nb = normalise_notebook(nbformat.read(tmp["ipynb"], as_version=4),
                                relative_path(paths["ipynb"], cwd))
        nbformat.write(nb, tmp["ipynb"])
        html = notebook_html(nb, f"rlstudy report ({profile} profile)", runs_date(runs))
        refs = external_refs(html)
        if refs:
            raise RuntimeError(f"report HTML still loads external resources: {refs[:5]}")
        tmp["html"].write_text(html, encoding="utf-8")
        for t in tmp.values():
            t.chmod(0o644)
        if pdf:
            _quiet_weasyprint()
            import weasyprint

            # no identifier and no dates but the runs' (meta dcterms.*): same HTML, same bytes
            weasyprint.HTML(filename=str(tmp["html"]), base_url=str(out_dir)).write_pdf(
                str(tmp["pdf"]), pdf_identifier=False)
        for k in paths:
            if k == "pdf" and not pdf:
                continue
            os.replace(tmp[k], paths[k])
    finally:
        for t in tmp.values():
            t.unlink(missing_ok=True)
    paths.update(claims=out_dir / "claims.csv", rows=out_dir / "rows.csv")
    return {k: v for k, v in paths.items() if v.exists()}


def _cmd(args: argparse.Namespace) -> int:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    t = time.perf_counter()
    known = layout.profile_names(args.params_dir or "params")
    if args.runs_root is None and args.profile not in known:
        print(f"error: --profile {args.profile!r}: no such profile; profiles in "
              f"{Path(args.params_dir or 'params') / 'profiles'}: {', '.join(known) or 'none'} "
              f"(or name a runs folder with --runs-root)", file=sys.stderr)
        return 2
    runs = args.runs_root or layout.runs_root(args.profile, args.reports)
    out_dir = args.out_dir or layout.profile_root(args.profile, args.reports)
    n, bad = len(discover_runs(runs)), left_out(runs)
    print(f"report ({args.profile} profile): {n - len(bad)} finished runs under {runs}"
          + (f", {len(bad)} left out (listed in the report's missing box):" if bad else ""),
          flush=True)
    for run_id, why in sorted(bad.items()):
        print(f"  left out {run_id}: {why}", flush=True)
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
                                      "write report.ipynb, report.html and report.pdf",
                       description="Build the report of a profile's finished runs (the full "
                                   "profile: reports/runs -> reports/report.{ipynb,html,pdf}; "
                                   "the replica's runs are read from the same runs folder). "
                                   "Missing runs do not stop it: the report lists them.")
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
