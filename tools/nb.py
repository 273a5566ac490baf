"""Notebook helper for the book's chapters.

    python tools/nb.py new SRC.py book/NAME.ipynb   # percent-format script -> notebook, executed
    python tools/nb.py run book/NAME.ipynb [...]    # re-execute notebooks in place (cwd book/)

A percent-format script splits cells at lines ``# %%`` (code) and ``# %% [markdown]`` (markdown,
each line prefixed with ``# ``).  A code cell whose first line is ``# tags: a, b`` gets those cell
tags (e.g. ``nbval-ignore-output``, ``remove-input``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient


def from_percent(text: str) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.metadata["language_info"] = {"name": "python"}
    chunks: list[tuple[str, list[str]]] = []
    kind, lines = None, []
    for line in text.splitlines():
        if line.startswith("# %%"):
            if kind is not None:
                chunks.append((kind, lines))
            kind = "markdown" if "[markdown]" in line else "code"
            lines = []
        elif kind is not None:
            lines.append(line)
    if kind is not None:
        chunks.append((kind, lines))
    for kind, lines in chunks:
        while lines and not lines[-1].strip():
            lines.pop()
        while lines and not lines[0].strip():
            lines.pop(0)
        if kind == "markdown":
            body = "\n".join(l[2:] if l.startswith("# ") else l.lstrip("#") for l in lines)
            nb.cells.append(nbformat.v4.new_markdown_cell(body))
        else:
            tags = []
            if lines and lines[0].startswith("# tags:"):
                tags = [t.strip() for t in lines[0][len("# tags:"):].split(",") if t.strip()]
                lines = lines[1:]
            cell = nbformat.v4.new_code_cell("\n".join(lines))
            if tags:
                cell.metadata["tags"] = tags
            nb.cells.append(cell)
    return nb


def execute(nb: nbformat.NotebookNode, cwd: Path) -> nbformat.NotebookNode:
    NotebookClient(nb, timeout=1200, kernel_name="python3",
                   resources={"metadata": {"path": str(cwd)}}).execute()
    # no widget state in the stored notebook: the static book shows the explorer's figures, and
    # a live widget's output (tagged remove-output) is never part of it
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if "remove-output" in cell.metadata.get("tags", []):
            cell.outputs = []
    return nb


def main(argv: list[str]) -> int:
    if len(argv) >= 3 and argv[0] == "new":
        src, dst = Path(argv[1]), Path(argv[2])
        nb = execute(from_percent(src.read_text()), dst.parent.resolve())
        nbformat.write(nb, dst)
        print(f"wrote {dst}")
        return 0
    if len(argv) >= 2 and argv[0] == "run":
        for name in argv[1:]:
            path = Path(name)
            nb = execute(nbformat.read(path, as_version=4), path.parent.resolve())
            nbformat.write(nb, path)
            print(f"executed {path}")
        return 0
    print(__doc__)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
