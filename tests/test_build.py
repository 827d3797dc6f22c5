"""The report's build: every table fits the page (A4 in WeasyPrint, 1280 px in Chromium),
the same runs give the same bytes, a build prints its progress only, and ``make lab``."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pandas as pd
import pytest

from rlstudy.report.build import (
    external_refs,
    image_alts,
    normalise_notebook,
    notebook_html,
    runs_date,
    self_contained_html,
)
from rlstudy.report.html import html_table

sys.path.insert(0, str(Path(__file__).parent))
from report_fixtures import ROWS, write_run  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
COMMITTED = REPO / "reports" / "report.html"
CHROMIUM = Path("/usr/bin/chromium")
_OWN_STYLE = re.compile(r'<style id="rlstudy-print">.*?</style>\s*', re.S)


# --- helpers ---------------------------------------------------------------------------

def wide_table() -> pd.DataFrame:
    """A table as wide as the report's widest: 12 columns, long headers, run ids, ± values."""
    rows = []
    for i in range(1, 7):
        rows.append({
            "Row": i, "Run": f"replica/reinforce/cartpole/baseline-h32-lr1e-2-clr5e-3-{i}",
            "Policy": "epsilon-greedy", "Epsilon / tau": 0.01, "Learning rate": "1e-3",
            "Episodes": 1000, "Seeds": 5,
            "Our regret (mean ± std)": f"123,456.7 ± 12,345.{i}",
            "95% CI of the mean": "[111,111.1, 135,802.3]",
            "Replica regret (mean ± std)": "234,567.8 ± 23,456.7",
            "Published regret / episode": "160,185.8 (320.37)",
            "Published regret inside our interval": "no (below)"})
    return pd.DataFrame(rows)


def fixed_table(df: pd.DataFrame) -> str:
    """``df`` as a table with given column shares (class rl-fixed, a <colgroup>), the other
    kind of table the report emits."""
    cols = "".join(f'<col style="width:{100 / len(df.columns):.1f}%">' for _ in df.columns)
    head = "".join(f"<th>{c}</th>" for c in df.columns)
    body = "".join("<tr>" + "".join(f"<td>{v}</td>" for v in row) + "</tr>"
                   for row in df.itertuples(index=False))
    return (f'<table class="rl-table rl-fixed"><colgroup>{cols}</colgroup>'
            f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")


def wide_page() -> str:
    """The wide table both ways, with a caption, as the report's page."""
    df = wide_table()
    caption = ('<p class="caption"><b>Table 1:</b> Configurations for Type 1 on CartPole; '
               "our regret beside the replica's and the published.</p>")
    return nb_page(caption + html_table(df), caption + fixed_table(df))


def nb_page(*fragments: str) -> str:
    """A notebook whose outputs are ``fragments`` (HTML), as the report's page (the path
    build.py takes: nbconvert's lab template, self_contained_html, the page's CSS)."""
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("")
    cell.outputs = [nbformat.v4.new_output("display_data", data={"text/html": f})
                    for f in fragments]
    nb.cells = [nbformat.v4.new_markdown_cell("# A wide table"), cell]
    return notebook_html(nb, "test page")


def restyled(html: str) -> str:
    """A built page (e.g. the committed report) with today's page CSS instead of its own."""
    return self_contained_html(_OWN_STYLE.sub("", html))


def _boxes(box):
    yield box
    for child in (box.all_children() if hasattr(box, "all_children")
                  else getattr(box, "children", ())):
        yield from _boxes(child)


# CSS: rows, row groups and columns take no padding; WeasyPrint still stores it on the box
_NO_PADDING = ("TableRowBox", "TableRowGroupBox", "TableColumnBox", "TableColumnGroupBox")


def overflowing_boxes(html: str) -> list[str]:
    """Every box of the laid-out PDF (A4, as the page's @page says) whose right margin edge
    lies beyond its page's content box (0.5 px of slack), as 'page N: tag.class +D px'."""
    import logging

    for name in ("weasyprint", "weasyprint.progress", "fontTools"):
        logging.getLogger(name).setLevel(logging.ERROR)
    import weasyprint

    doc = weasyprint.HTML(string=html).render()
    bad = []
    for n, page in enumerate(doc.pages, start=1):
        pb = page._page_box
        right = pb.content_box_x() + pb.width
        for box in _boxes(pb):
            if box is pb or not hasattr(box, "margin_width"):
                continue
            edge = box.position_x + (box.width if type(box).__name__ in _NO_PADDING
                                     else box.margin_width())
            if edge > right + 0.5:
                el = getattr(box, "element", None)
                cls = (el.get("class") or "") if el is not None else ""
                bad.append(f"page {n}: {getattr(box, 'element_tag', '?')}.{cls} "
                           f"+{edge - right:.1f} px")
    return bad


_INK = ("LineBox", "InlineReplacedBox", "BlockReplacedBox", "TableRowBox")


def page_fill(html: str) -> list[tuple[int, float, str]]:
    """Per page of the laid-out PDF: (page number, the share of its content height that
    boxes fill, the tag of the first heading-or-box that the next page starts with)."""
    import logging

    for name in ("weasyprint", "weasyprint.progress", "fontTools"):
        logging.getLogger(name).setLevel(logging.ERROR)
    import weasyprint

    pages = weasyprint.HTML(string=html).render().pages
    out, firsts = [], []
    for page in pages:
        pb = page._page_box
        top, height = pb.content_box_y(), pb.height
        bottom, first = top, ""
        content = [c for c in pb.all_children() if type(c).__name__ != "MarginBox"]
        for box in (b for c in content for b in _boxes(c)):  # not the page number's box
            tag = getattr(box, "element_tag", "") or ""
            if not first and tag in ("h1", "h2", "h3", "h4", "p", "table", "img", "li", "pre"):
                first = tag
            # what ink lands on the page: lines of text, images, table rows (a wrapper
            # split across pages reaches the page's foot whatever it holds)
            if type(box).__name__ in _INK and box.margin_height() > 0:
                bottom = max(bottom, box.position_y + box.margin_height())
        out.append((min(1.0, (bottom - top) / height), first))
        firsts.append(first)
    return [(n + 1, fill, firsts[n + 1] if n + 1 < len(firsts) else "end")
            for n, (fill, _) in enumerate(out)]


_PROBE = """<script>
window.addEventListener("load", function () {
  var de = document.documentElement, bad = [], all = document.querySelectorAll("body *");
  for (var i = 0; i < all.length; i++) {
    var el = all[i], cs = getComputedStyle(el), r = el.getBoundingClientRect();
    if ((cs.overflowX === "auto" || cs.overflowX === "scroll") &&
        el.scrollWidth > el.clientWidth + 1)
      bad.push("scroll bar: " + el.tagName + "." + el.className);
    if (r.width > 0 && r.right > de.clientWidth + 0.5)
      bad.push("past the edge: " + el.tagName + "." + el.className);
  }
  if (de.scrollWidth > de.clientWidth) bad.unshift("page: scrollWidth " + de.scrollWidth +
                                                   " > " + de.clientWidth);
  var out = document.createElement("pre");
  out.id = "rlstudy-probe";
  out.textContent = JSON.stringify(bad.slice(0, 20));
  document.body.appendChild(out);
});
</script>"""


def chromium_overflow(html: str, tmp_path: Path, width: int = 1280) -> list[str]:
    """What scrolls sideways in headless Chromium at ``width`` px: the page itself, any
    element with its own horizontal scroll bar, any element past the window's edge."""
    page = tmp_path / "probe.html"
    page.write_text(html.replace("</body>", _PROBE + "</body>", 1), encoding="utf-8")
    done = subprocess.run([str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
                           f"--window-size={width},1000", "--virtual-time-budget=10000",
                           "--dump-dom", page.as_uri()],
                          capture_output=True, text=True, timeout=180)
    m = re.search(r'<pre id="rlstudy-probe">(.*?)</pre>', done.stdout, re.S)
    assert m, f"no probe result from chromium: {done.stderr[-2000:]}"
    import html as html_lib

    return json.loads(html_lib.unescape(m.group(1)))


def pdf_text(pdf: bytes) -> bytes:
    """The PDF's bytes with every Flate stream decompressed (its Info may be in one)."""
    import zlib

    parts = [pdf]
    for m in re.finditer(rb"stream\r?\n(.*?)endstream", pdf, re.S):
        try:
            parts.append(zlib.decompress(m.group(1)))
        except zlib.error:
            pass
    return b"\n".join(parts)


needs_chromium = pytest.mark.skipif(not CHROMIUM.exists(), reason="needs /usr/bin/chromium")
needs_committed = pytest.mark.skipif(not COMMITTED.exists(),
                                     reason="no committed reports/report.html")


# --- every table fits: A4 -------------------------------------------------------------

def test_a_wide_table_fits_an_a4_page():
    assert overflowing_boxes(wide_page()) == []


def test_the_check_catches_a_table_that_does_not_fit():
    """The same table with cells that may not wrap (the old CSS) passes the page's edge."""
    nowrap = "<style>table td, table th { white-space: nowrap !important; }</style>"
    html = wide_page().replace("</head>", nowrap + "</head>", 1)
    assert overflowing_boxes(html)


@pytest.mark.slow
@needs_committed
def test_the_committed_report_fits_a4_with_the_page_css():
    html = COMMITTED.read_text(encoding="utf-8")
    assert overflowing_boxes(restyled(html)) == []


def test_the_page_fill_check_sees_a_page_left_mostly_empty():
    html = nb_page("<p>A short paragraph.</p>",
                   '<h2>Next section</h2><p style="break-before: page">Went over.</p>')
    fills = page_fill(html)
    assert len(fills) == 2 and fills[0][1] < 0.3 and fills[0][2] == "p"
    assert fills[-1][2] == "end"


@pytest.mark.slow
@needs_committed
def test_no_body_page_of_the_committed_report_is_more_than_a_third_empty():
    """Before the appendix, a page may end more than a third empty only where a section
    ends (the next page starts with a section's heading) or the body ends."""
    html = restyled(COMMITTED.read_text(encoding="utf-8"))
    appendix = html.find('id="Appendix') if 'id="Appendix' in html else html.find(">Appendix<")
    body = html[:appendix] + "</body></html>" if appendix > 0 else html
    fills = page_fill(body)
    bad = [(n, round(fill, 2)) for n, fill, nxt in fills[:-1] if fill < 2 / 3 and nxt != "h2"]
    assert not bad, f"pages more than a third empty mid-section: {bad}"


# --- every table fits: 1280 px --------------------------------------------------------

@needs_chromium
def test_a_wide_table_needs_no_scroll_bar_at_1280_px(tmp_path):
    assert chromium_overflow(wide_page(), tmp_path) == []


@pytest.mark.slow
@needs_chromium
@needs_committed
def test_the_committed_report_needs_no_scroll_bar_at_1280_px(tmp_path):
    html = COMMITTED.read_text(encoding="utf-8")
    assert chromium_overflow(restyled(html), tmp_path) == []


# --- same inputs, same bytes; alt text ---------------------------------------------------

def test_self_contained_html_drops_scripts_and_cdn_links():
    page = ('<html><head><script src="https://cdn.example/mathjax.js"></script>'
            '<link rel="stylesheet" href="https://cdn.example/x.css"><script>var a=1;</script>'
            '</head><body><a href="https://example.org">ok</a></body></html>')
    assert external_refs(page) == ["https://cdn.example/mathjax.js", "https://cdn.example/x.css"]
    clean = self_contained_html(page)
    assert "<script" not in clean and external_refs(clean) == []
    assert "@page" in clean


def test_executed_notebook_is_normalised():
    nb = nbformat.v4.new_notebook()
    cells = [nbformat.v4.new_code_cell("a = 1"), nbformat.v4.new_code_cell("runs_dir = 'x'")]
    cells[1].metadata["tags"] = ["injected-parameters"]
    for c in cells:
        c.metadata["papermill"] = {"start_time": "now", "end_time": "later", "duration": 1.0,
                                   "status": "completed", "exception": False}
        c.metadata["execution"] = {"iopub.status.busy": "now"}
    nb.cells = cells
    nb.metadata["papermill"] = {"start_time": "now", "end_time": "later", "duration": 2.0,
                                "output_path": "/tmp/.tmp-report-x.ipynb",
                                "parameters": {"profile": "smoke"}}
    own = cells[0].id
    normalise_notebook(nb, "reports/report.ipynb")
    assert [c.id for c in nb.cells] == [own, "injected-parameters"]
    assert all("execution" not in c.metadata for c in nb.cells)
    assert all(set(c.metadata["papermill"]) == {"status", "exception"} for c in nb.cells)
    assert nb.metadata["papermill"] == {"output_path": "reports/report.ipynb",
                                        "parameters": {"profile": "smoke"}}
    nbformat.validate(nb)


def test_every_displayed_image_gets_its_caption_as_alt_text():
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("")
    png = "iVBORw0KGgo="
    cell.outputs = [
        nbformat.v4.new_output("display_data", data={"image/png": png}),
        nbformat.v4.new_output("display_data", data={
            "text/html": '<p class="caption"><b>Figure 2:</b> return &amp; episode</p>'}),
        nbformat.v4.new_output("display_data", data={"image/png": png})]
    nb.cells = [cell]
    assert [o.metadata.get("alt") for o in image_alts(nb).cells[0].outputs] == \
        ["Figure 2: return & episode", None, "figure"]
    assert "alt" not in nb.cells[0].outputs[0].get("metadata", {})  # a copy: ipynb unchanged
    imgs = re.findall(r"<img\b[^>]*>", notebook_html(nb, "t"))
    assert len(imgs) == 2 and all(re.search(r'\balt="[^"]+"', i) for i in imgs), imgs
    assert 'alt="Figure 2: return &amp; episode"' in imgs[0]


def tiny_runs(root: Path) -> Path:
    """Four synthetic runs: two DQN rows of Table 1, two REINFORCE rows of Table 5."""
    picked = [r for r in ROWS if r[2] in ("type1_row1", "type1_row2")][:2] + \
        [r for r in ROWS if r[0] == "reinforce" and r[2].startswith("nobaseline")][:2]
    for k, (algo, envdir, name, fields) in enumerate(picked):
        write_run(root / algo / envdir / name, dict(fields, algorithm=algo), seed=k)
    return root


def test_runs_date_is_the_latest_finish(tmp_path):
    root = tiny_runs(tmp_path / "runs")
    meta = next(root.rglob("meta.json"))
    m = json.loads(meta.read_text())
    m["finished_at"] = "2025-03-04T05:06:07+00:00"
    meta.write_text(json.dumps(m))
    assert runs_date(root) == "2025-03-04T05:06:07+00:00"
    assert runs_date(tmp_path / "none") is None


_PROGRESS = [r"report \(smoke profile\): \d+ finished runs under \S+",
             r"executing \S+report\.ipynb",
             r"wrote \S+/(report\.(ipynb|html|pdf)|claims\.csv|rows\.csv)",
             r"report built in \d+ s"]


@pytest.mark.slow
def test_same_runs_same_bytes_and_only_progress_printed(tmp_path):
    """Two builds of the same runs into one folder: identical report.ipynb, .html and .pdf,
    and the findings beside them (claims.csv, rows.csv); each prints its progress lines and
    nothing else (no kernel or WeasyPrint noise)."""
    runs, out = tiny_runs(tmp_path / "runs"), tmp_path / "out"
    cmd = [sys.executable, "-m", "rlstudy", "report", "--profile", "smoke", "--runs-root",
           str(runs), "--out-dir", str(out), "--params-dir", ""]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    built = []
    for _ in range(2):
        done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600,
                              env=env)
        assert done.returncode == 0, done.stderr[-3000:]
        lines = (done.stdout + done.stderr).splitlines()
        noise = [ln for ln in lines if not any(re.fullmatch(p, ln) for p in _PROGRESS)]
        assert noise == [], noise[:10]
        assert sum(ln.startswith("wrote ") for ln in lines) == 5
        files = ["report.ipynb", "report.html", "report.pdf", "claims.csv", "rows.csv"]
        built.append({k: (out / k).read_bytes() for k in files})
    for k in built[0]:
        assert built[0][k] == built[1][k], f"{k} differs between two builds"
    html = built[0]["report.html"].decode()
    assert "report built" not in html
    assert all(re.search(r'\balt="[^"]+"', i) for i in re.findall(r"<img\b[^>]*>", html))
    assert b"/CreationDate (D:20240101000000" in pdf_text(built[0]["report.pdf"])  # runs' date
    nb = json.loads(built[0]["report.ipynb"])
    assert "injected-parameters" in [c["id"] for c in nb["cells"]]
    assert "start_time" not in nb["metadata"]["papermill"]
    assert not list(out.glob(".tmp-*"))


# --- make lab -----------------------------------------------------------------------------

@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_lab_listens_on_localhost_with_a_token():
    """``make -n lab`` (prints, runs nothing): 127.0.0.1 only, Jupyter's own token (none
    set empty), --allow-root exactly when run as root."""
    done = subprocess.run(["make", "-n", "lab"], cwd=REPO, capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    cmd = next(ln for ln in done.stdout.splitlines() if "jupyter lab" in ln)
    assert "--ip=127.0.0.1" in cmd and "0.0.0.0" not in cmd
    assert not re.search(r"token=(''|\"\"|\s|$)", cmd), cmd
    assert ("--allow-root" in cmd) == (os.geteuid() == 0), cmd
