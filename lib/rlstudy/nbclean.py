"""A notebook as it is committed: no outputs, no execution counts, no editor metadata.

``make setup`` installs this as git's ``nbclean`` clean filter for ``notebooks/*.ipynb``
(``.gitattributes``), so what JupyterLab's autosave writes into a notebook (outputs,
execution counts, the kernel's language_info, a cell's ``scrolled`` or ``execution``
metadata) never reaches a commit, while the file you work on keeps it. It runs as a plain
script (``python lib/rlstudy/nbclean.py < in.ipynb > out.ipynb``) that imports nothing but
the standard library, so git calls it in a few milliseconds. A committed notebook is a
fixed point: cleaning it changes no byte (tested), so the filter never shows a clean
checkout as modified.
"""

from __future__ import annotations

import json
import sys
from typing import Any

__all__ = ["clean", "clean_text", "main"]

#: Notebook-level metadata that is kept; of language_info only its name.
_KEPT_METADATA = ("kernelspec", "language_info")
#: Cell metadata that is kept (papermill's parameters cell is tagged).
_KEPT_CELL_METADATA = ("tags",)


def clean(nb: dict[str, Any]) -> dict[str, Any]:
    """``nb`` (a notebook's JSON) without outputs, execution counts and editor metadata."""
    meta = {k: v for k, v in nb.get("metadata", {}).items() if k in _KEPT_METADATA}
    if isinstance(meta.get("language_info"), dict):
        meta["language_info"] = {"name": meta["language_info"].get("name", "python")}
    cells = []
    for cell in nb.get("cells", []):
        cell = dict(cell)
        cell["metadata"] = {k: v for k, v in cell.get("metadata", {}).items()
                            if k in _KEPT_CELL_METADATA}
        if cell.get("cell_type") == "code":
            cell["outputs"] = []
            cell["execution_count"] = None
        cells.append(cell)
    return {**nb, "metadata": meta, "cells": cells}


def clean_text(text: str) -> str:
    """A notebook file's text, cleaned and written as Jupyter writes it (one-space indent,
    a final newline), its keys in the order they come (Jupyter sorts them)."""
    return json.dumps(clean(json.loads(text)), indent=1, ensure_ascii=False) + "\n"


def main() -> int:
    """git's clean filter: a notebook on stdin, the cleaned notebook on stdout (a file that
    is not JSON passes through unchanged)."""
    text = sys.stdin.read()
    try:
        out = clean_text(text)
    except ValueError:
        out = text
    sys.stdout.write(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
