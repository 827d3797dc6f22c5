"""The report page's style: the CSS added to the nbconvert (JupyterLab template) HTML, for the
screen and for print (WeasyPrint, A4).

Every table fits the page: at 1280 px in a browser and on A4 in the PDF, with no hidden
column and no horizontal scroll bar (tests/test_build.py lays both out). Every cell and
header wraps at spaces, hyphens and slashes (a run id breaks at its / and -), a token too
long for its column breaks inside, and in tables with given column shares (``rl-fixed``)
anywhere; print uses 8 pt tables in the body (8.5 pt for the claims table, 7 pt for the
appendix's, class ``rl-dense``). JupyterLab's output wrappers (display: table, padding,
``overflow: auto``) become plain blocks, so they neither add a scroll bar nor push content
past the page's edge. Numbers stay right-aligned (JupyterLab's table style).
"""

from __future__ import annotations

__all__ = ["PRINT_CSS"]


PRINT_CSS = """
<style id="rlstudy-print">
  /* the page: one centred column, narrower than a 1280 px window (the body is .jp-Notebook) */
  body, body.jp-Notebook { max-width: 80em; margin: 0 auto; padding: 0 1.5em;
    box-sizing: border-box; overflow: visible; }
  /* JupyterLab's wrappers: plain blocks, no side padding, no scroll bars of their own */
  .jp-Cell, .jp-Cell-inputWrapper, .jp-Cell-outputWrapper, .jp-InputArea,
  .jp-Cell-outputArea, .jp-OutputArea, .jp-OutputArea-child, .jp-OutputArea-output,
  .jp-RenderedHTMLCommon, .jp-RenderedMarkdown, .jp-MarkdownOutput, .jp-RenderedImage {
    display: block !important; width: auto !important; max-width: 100% !important;
    margin-left: 0 !important; margin-right: 0 !important;
    padding-left: 0 !important; padding-right: 0 !important;
    overflow: visible !important; overflow-x: visible !important; box-sizing: border-box; }
  .jp-InputPrompt, .jp-OutputPrompt, .jp-Collapser { display: none !important; }
  /* tables: never wider than the page; every cell and header may wrap */
  table, table.rl-table { max-width: 100%; table-layout: auto; }
  table.rl-table { border-collapse: collapse; font-size: 0.8em; margin: 0.3em 0 1em 0; }
  table tr, table thead, table tbody { padding: 0 !important; }  /* JupyterLab pads rows */
  table th, table td { white-space: normal !important; word-break: normal; max-width: none; }
  table th, table td { overflow-wrap: break-word; }  /* between words, not inside them */
  /* rl-fixed: the columns' shares are given (<colgroup>) and the table takes the width;
     a column still gets its longest word (auto layout), and text reads from the left */
  table.rl-fixed { table-layout: auto; width: 100%; }
  .jp-RenderedHTMLCommon table.rl-fixed td, .jp-RenderedHTMLCommon table.rl-fixed th,
  table.rl-fixed td, table.rl-fixed th { text-align: left; }
  table.rl-table th, table.rl-table td { border: 1px solid #bbb; padding: 2px 6px;
    vertical-align: top; }
  table.rl-table th { background: #eee; }
  img { max-width: 100% !important; height: auto; }
  pre { white-space: pre-wrap !important; overflow-wrap: anywhere; overflow-x: visible !important; }
  p, li { overflow-wrap: anywhere; }
  p.caption { font-size: 0.95em; margin: 0.2em 0 0.6em 0; }
  figure.rl-figure { margin: 0.6em 0 1em 0; }
  figure.rl-figure img { display: block; }
  .verdict-confirmed { color: #1a7f37; font-weight: bold; }
  .verdict-refuted { color: #b42318; font-weight: bold; }
  .verdict-equivalent { color: #0072b2; font-weight: bold; }
  .verdict-inconclusive { color: #6b6b6b; font-weight: bold; }
  .verdict-depends { color: #8a5a00; font-weight: bold; }
  td.rl-code { font-family: "DejaVu Sans Mono", monospace; font-size: 0.92em; }
  div.missing { border: 2px solid #b42318; padding: 0.4em 0.8em; background: #fff4f2; }
  @page { size: A4; margin: 14mm 12mm 16mm 12mm;
          @bottom-center { content: counter(page) " / " counter(pages); font-size: 8pt; } }
  @media print {
    body, body.jp-Notebook { font-size: 9pt; max-width: none; padding: 0; }
    .jp-Cell, .jp-Cell-outputWrapper, .jp-OutputArea, .jp-OutputArea-child,
    .jp-OutputArea-output { break-inside: auto !important; page-break-inside: auto !important; }
    ol.claims li { break-inside: avoid; }
    table.rl-table { font-size: 8pt; }  /* the body's tables */
    table.rl-table.rl-claims { font-size: 8.5pt; }  /* the claims table */
    table.rl-table.rl-dense { font-size: 7pt; }  /* the appendix's */
    table.rl-table th, table.rl-table td { padding: 1px 3px; }
    img, figure.rl-figure { break-inside: avoid; }
    table.rl-table tr, table.rl-short { break-inside: avoid; }  /* no row or short table cut */
    h1, h2, h3, p.caption { break-after: avoid; }  /* a caption stays with its table */
    figure.rl-figure p.caption { break-after: auto; }  /* below its figure: may end a page */
    p.caption { break-inside: avoid; }
    h2#Appendix { break-before: page; }  /* the appendix starts a page of its own */
  }
</style>
"""
