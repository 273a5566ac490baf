"""The browser check of the book (tools/check_book.py) in headless Chromium.

First its teeth, on tiny doctored pages (one per kind of failure, and one page that must pass);
then the built book itself.  Both need Chromium (``apt-get install chromium``) and are skipped,
saying so, without it.  The book is taken from ``_build/html`` when that is newer than every
chapter, the config and the style sheet (or from ``$BOWLIB_BOOK_HTML``); otherwise it is built
into a temporary directory from the notebooks' stored outputs (``jupyter-book build`` with
execution off, ~20 s; nbval checks those outputs against a fresh execution).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("check_book", ROOT / "tools" / "check_book.py")
check_book = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(check_book)

CHROMIUM = check_book.find_chromium()
needs_chromium = pytest.mark.skipif(
    not Path(CHROMIUM).exists(),
    reason="no Chromium: `apt-get install -y chromium` enables the browser check of the book")

PAGE = """<!DOCTYPE html><html><head><meta charset="utf-8">{head}
<style>body {{ margin: 0; font: 16px sans-serif; }}
article.bd-article {{ width: 600px; margin-left: 100px; padding: 0 20px; }}
pre {{ white-space: pre; }} img {{ max-width: 100%; }}</style></head>
<body><main><article class="bd-article"><h1>Doctored</h1><h2>The section</h2>
{body}</article></main></body></html>"""

WIDE_TABLE = ("<table><thead><tr>" + "".join(f"<th>column {i} [unit]</th>" for i in range(14))
              + "</tr></thead><tbody><tr>" + "".join(f"<td>{i}.123456</td>" for i in range(14))
              + "</tr></tbody></table>")

# name -> (body, the one kind of failure the check must report)
DOCTORED = {
    "tex_inline": (r"<p>The energy \(E = \tfrac12 k x^2\) is stored.</p>", "raw TeX"),
    "tex_display": (r"<p>$$E = \frac{1}{2} k x^2$$</p>", "raw TeX"),
    "tex_dollar": (r"<p>The stiffness $EI(s)$ along the limb.</p>", "raw TeX"),
    "tex_command": (r"<p>with \alpha and \eta the efficiency</p>", "raw TeX"),
    "tex_in_output": (r'<div class="cell_output"><pre>\[ v = \sqrt{2E/m} \]</pre></div>',
                      "raw TeX"),
    "long_text_output": ('<div class="cell_output"><div class="output"><pre>'
                         + "explanation " * 80 + "</pre></div></div>", "overflow"),
    "wrapped_text_table": ('<div class="cell_output"><pre style="white-space: pre-wrap">'
                           + "quantity" + " " * 20 + "Kooi (paper)   simple   bowlib   difference\n"
                           + "draw weight [lbf]" + " " * 11 + "35.08          34.9     34.97    "
                           "-0.3 %" + " " * 40 + "\n" + "</pre></div>", "wrapped table"),
    "wide_table": (f'<div class="cell_output"><div class="output">{WIDE_TABLE}</div></div>',
                   "overflow"),
    "table_in_scroller": ('<div class="cell_output"><div class="output" '
                          f'style="overflow-x: auto">{WIDE_TABLE}</div></div>', "overflow"),
    "wide_formula": ('<div class="math"><span style="display: inline-block; width: 900px">'
                     "a very long formula</span></div>", "overflow"),
    "folded_code": ('<details><summary>Show code</summary><div class="cell_input"><pre>'
                    + "x = 1; " * 120 + "</pre></div></details>", "overflow"),
    "shrunk_figure": ('<div class="cell_output"><img src="wide.png" alt="a grid"></div>',
                      "figure scale"),
    "broken_image": ('<div class="cell_output"><img src="no-such-figure.png"></div>',
                     "broken image"),
    "traceback": ('<div class="cell_output"><pre>Traceback (most recent call last):\n'
                  '  File "x.py", line 1\nValueError: brace_in: 30 is above draw_in</pre></div>',
                  "traceback"),
    "widget": ('<div class="cell_output"><script type="application/vnd.jupyter.widget-view+json">'
               '{"model_id": "x", "version_major": 2}</script></div>', "widget"),
    "remote_script": ('<script src="https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-chtml.js">'
                      "</script><p>plain text</p>", "network"),
}


def _png(path: Path, width: int, height: int):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
    fig.add_subplot().plot([0, 1], [0, 1])
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _mathjax() -> Path:
    spec = importlib.util.find_spec("sphinx-mathjax-offline")
    return Path(spec.origin).parent / "static" / "mathjax" / "tex-chtml.js"


@pytest.fixture(scope="module")
def doctored(tmp_path_factory):
    d = tmp_path_factory.mktemp("doctored")
    _png(d / "wide.png", 1000, 300)     # 60 % in a 600 px column
    _png(d / "fits.png", 500, 300)
    pages = []
    for name, (body, _) in DOCTORED.items():
        (d / f"{name}.html").write_text(PAGE.format(head="", body=body))
        pages.append((name, d / f"{name}.html", 0))
    # a page a reader can read: MathJax from the installed package typesets the formulas, the
    # figure fits, text wraps, the table is narrow, the folded code wraps too
    good = PAGE.format(
        head=f'<script defer src="{_mathjax().as_uri()}"></script>',
        body=r"""<p>The energy \(E = \tfrac12 k x^2\) and</p><div class="math">\[v = \sqrt{2E/m}\]
        </div><div class="cell_output"><img src="fits.png"></div>
        <div class="cell_output"><pre style="white-space: pre-wrap">""" + "explanation " * 80
        + """</pre></div><div class="cell_output"><table><tr><th>speed [ft/s]</th></tr>
        <tr><td>176.8</td></tr></table></div><p>A price of $5 and <code>\\(x\\)</code>.</p>
        <details><summary>code</summary><div class="cell_input"><pre>x = 1</pre></div>
        </details>""")
    (d / "good.html").write_text(good)
    pages.append(("good", d / "good.html", 1))
    report = check_book.check_pages(pages, d / "shots", CHROMIUM)
    return d, report


@needs_chromium
@pytest.mark.parametrize("name", sorted(DOCTORED))
def test_check_fails_on_a_doctored_page(doctored, name):
    _, report = doctored
    kinds = [kind for kind, _ in report[name]["problems"]]
    assert kinds == [DOCTORED[name][1]], check_book.format_report({name: report[name]})


@needs_chromium
def test_check_passes_a_readable_page(doctored):
    d, report = doctored
    info = report["good"]
    assert info["problems"] == [], check_book.format_report({"good": info})
    assert info["mathjax"] and info["images"] == 1
    assert (d / "shots" / "good.png").stat().st_size > 1000


@needs_chromium
def test_report_names_the_element_and_its_widths(doctored):
    _, report = doctored
    (kind, msg), = report["wide_table"]["problems"]
    assert 'table in "The section"' in msg and "column 600 px" in msg and "14 columns" in msg
    (kind, msg), = report["shrunk_figure"]["problems"]
    assert "shown at 600 of its 1000 px (60.0 %" in msg
    (kind, msg), = report["long_text_output"]["problems"]
    assert "text output" in msg and "longest line 960 characters" in msg


# ---------------------------------------------------------------------------- the built book

# Known content failures, owned by the chapters (issue 11: figures drawn wider than the 700 px
# column and shown below 75 %, text tables that wrap, a display formula wider than the column):
# (kind, a piece of the message naming the section), as of the infrastructure commit.  A page may fail with these only; anything else fails the test.
# Remove an entry when its chapter is fixed.
KNOWN_CONTENT_FAILURES: dict[str, list[tuple[str, str]]] = {
    # (kind, a piece of the message) of content failures still to fix, per page; none today
}


def _known(name: str, kind: str, message: str) -> bool:
    return any(kind == k and piece in message for k, piece in KNOWN_CONTENT_FAILURES.get(name, []))


def _fresh(html: Path) -> bool:
    """Is the build in ``html`` newer than every chapter, the config and the style sheets?"""
    pages = {name: html / f"{name}.html" for name in check_book.chapters()}
    if not all(p.exists() for p in pages.values()):
        return False
    for name, page in pages.items():
        for src in (ROOT / f"{name}.ipynb", ROOT / f"{name}.md"):
            if src.exists() and src.stat().st_mtime > page.stat().st_mtime:
                return False
    oldest = min(p.stat().st_mtime for p in pages.values())
    if any((ROOT / f).stat().st_mtime > oldest for f in ("_config.yml", "_toc.yml")):
        return False
    for css in (ROOT / "book" / "_static").glob("*"):
        built = html / "_static" / css.name
        if not built.exists() or built.read_bytes() != css.read_bytes():
            return False
    return True


@pytest.fixture(scope="module")
def built_book(tmp_path_factory) -> Path:
    if os.environ.get("BOWLIB_BOOK_HTML"):
        return Path(os.environ["BOWLIB_BOOK_HTML"])
    html = ROOT / "_build" / "html"
    if _fresh(html):
        return html
    import yaml
    out = tmp_path_factory.mktemp("book")
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    # the stored outputs, not a second execution: nbval (in the same pytest run) checks that they
    # are what the chapters compute, and executing every chapter again would cost minutes
    config.setdefault("execute", {})["execute_notebooks"] = "off"
    # the config moves to a temp dir: its paths become absolute (local extensions are found
    # relative to the config file)
    sphinx = config.setdefault("sphinx", {})
    sphinx["local_extensions"] = {k: str(ROOT / v)
                                  for k, v in (sphinx.get("local_extensions") or {}).items()}
    (out / "_config.yml").write_text(yaml.safe_dump(config, allow_unicode=True))
    jb = Path(sys.executable).with_name("jupyter-book")
    run = subprocess.run([str(jb), "build", "-W", "-n", "--keep-going", "--config",
                          str(out / "_config.yml"), "--path-output", str(out), str(ROOT)],
                         cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return out / "_build" / "html"


@needs_chromium
def test_built_book_reads_offline(built_book):
    names = check_book.chapters()
    assert "book/bibliography" in names and names[-1] == "book/bibliography"
    pages = [(n, built_book / f"{n}.html", check_book.stored_figures(n)) for n in names]
    report = check_book.check_pages(pages, None, CHROMIUM)   # no screenshots: faster
    bad = {}
    for name, info in report.items():
        unknown = [(k, m) for k, m in info["problems"] if not _known(name, k, m)]
        if unknown:
            bad[name] = dict(info, problems=unknown)
    assert not bad, check_book.format_report(bad)
    # the math is typeset offline (no raw TeX above), the explorer page shows figures
    assert report["book/kl_bow"]["mathjax"] and report["book/kl_bow"]["formulas"] > 0
    assert report["book/explorer"]["images"] >= 3
