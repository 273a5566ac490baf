"""The explorer live, as a reader runs it: JupyterLab, the notebook, a slider moved in the browser.

    pip install -r environment.txt jupyterlab==4.6.7   # JupyterLab is not a test dependency
    python tools/check_explorer_live.py [--shot explorer-live.png]

Starts JupyterLab on a copy of book/explorer.ipynb in a temporary directory (loopback only, a
random token), opens it in headless Chromium (``apt-get install chromium``), runs all cells,
and checks that the widget shows: the sliders, the figure (an image with pixels) and the line of
numbers of the first state.  Then it types 500 into the arrow slider's readout, as a reader
would, and checks that the figure and the numbers follow.  Exit 0 when all of that holds.
Uses tools/check_book.py's Chromium driver.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import check_book  # noqa: E402

STATE = """(() => {
  const img = document.querySelector('.jp-OutputArea img.widget-image, .jp-OutputArea .widget-image img, .jp-OutputArea .jupyter-widgets img');
  const labels = Array.from(document.querySelectorAll('.jp-OutputArea .widget-slider .widget-label'))
      .map(e => e.textContent);
  const html = Array.from(document.querySelectorAll('.jp-OutputArea .widget-html-content'))
      .map(e => e.textContent).join(' | ');
  const errors = Array.from(document.querySelectorAll('.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"], .jp-RenderedText[data-mime-type="application/vnd.jupyter.error"]'))
      .map(e => e.textContent.slice(0, 200));
  return JSON.stringify({sliders: labels, image: img ? {src: img.src.slice(0, 40),
      width: img.naturalWidth, shown: img.getBoundingClientRect().width} : null,
      summary: html, errors, kernel: !!window.jupyterapp});
})()"""


def wait_for(browser, predicate, timeout, what):
    end = time.time() + timeout
    state = None
    while time.time() < end:
        state = json.loads(browser.evaluate(STATE))
        if predicate(state):
            return state
        time.sleep(1)
    raise TimeoutError(f"{what}: last state {state}")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shot", help="save a screenshot of the running explorer here")
    parser.add_argument("--chromium", default=check_book.find_chromium())
    args = parser.parse_args(argv)
    jupyter = shutil.which("jupyter-lab") or str(Path(sys.executable).with_name("jupyter-lab"))
    if not Path(jupyter).exists():
        print("check_explorer_live: no jupyter-lab (pip install jupyterlab==4.6.7)")
        return 2
    work = Path(tempfile.mkdtemp(prefix="bowlib-lab-"))
    shutil.copy(ROOT / "book" / "explorer.ipynb", work / "explorer.ipynb")
    port, token = free_port(), secrets.token_hex(16)
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(work / "config"),
               JUPYTER_RUNTIME_DIR=str(work / "runtime"))
    lab = subprocess.Popen(
        [jupyter, "--no-browser", "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}",
         f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={work}",
         "--LabApp.expose_app_in_browser=True", "--allow-root"],
        stdout=open(work / "lab.log", "w"), stderr=subprocess.STDOUT, env=env)
    browser = None
    try:
        base = f"http://127.0.0.1:{port}"
        for _ in range(120):
            try:
                urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2)
                break
            except OSError:
                time.sleep(0.5)
        browser = check_book.Browser(args.chromium)
        dt = browser.dt
        dt.send("Emulation.setDeviceMetricsOverride", width=1400, height=1000,
                deviceScaleFactor=1, mobile=False)
        dt.send("Page.navigate", url=f"{base}/lab/tree/explorer.ipynb?token={token}")
        wait_for(browser, lambda s: s["kernel"], 90, "JupyterLab did not start")
        ready = """(async () => {
          const app = window.jupyterapp;
          const sleep = ms => new Promise(r => setTimeout(r, ms));
          let w = null, k = null;
          await app.restored;
          w = await app.commands.execute('docmanager:open',
                                         {path: 'explorer.ipynb', factory: 'Notebook'});
          if (!w || !w.sessionContext) return 'no notebook panel';
          window.bowlibPanel = w;
          await w.sessionContext.ready;
          for (let i = 0; i < 360; i++) {
            k = w.sessionContext.session && w.sessionContext.session.kernel;
            if (k && k.status === 'idle') return 'idle';
            await sleep(500);
          }
          const d = document.querySelector('.jp-Dialog');
          return 'kernel ' + (k ? k.status : 'none') + (d ? '; dialog: ' + d.innerText : '');
        })()"""
        status = browser.evaluate(ready, promise=True)
        if status != "idle":
            raise RuntimeError(f"kernel: {status}")
        browser.evaluate("""(async () => {
          const w = window.bowlibPanel;
          window.jupyterapp.shell.activateById(w.id);
          await window.jupyterapp.commands.execute('notebook:run-all-cells');
          return 'ran';
        })()""", promise=True)
        first = wait_for(browser, lambda s: s["image"] and s["image"]["width"] > 0
                         and "ft/s" in s["summary"], 240, "no explorer figure")
        problems = []
        if len(first["sliders"]) < 10:
            problems.append(f"only {len(first['sliders'])} sliders: {first['sliders']}")
        if first["image"]["shown"] < 0.75 * first["image"]["width"]:
            problems.append(f"figure shown at {first['image']['shown']:.0f} of its "
                            f"{first['image']['width']} px")
        if "176.8 ft/s" not in first["summary"]:
            problems.append(f"first state's numbers missing: {first['summary']!r}")
        print(f"first state: {len(first['sliders'])} sliders, figure "
              f"{first['image']['width']} px shown at {first['image']['shown']:.0f} px; "
              f"{first['summary']}")
        # the reader types 500 into the arrow slider's readout and presses Enter
        focus = """(() => {
          for (const s of document.querySelectorAll('.jp-OutputArea .widget-slider')) {
            const label = s.querySelector('.widget-label');
            if (label && label.textContent.trim() === 'arrow [gr]') {
              const r = s.querySelector('.widget-readout');
              r.scrollIntoView(); r.focus();
              const range = document.createRange(); range.selectNodeContents(r);
              const sel = window.getSelection(); sel.removeAllRanges(); sel.addRange(range);
              return r.textContent;
            }
          }
          return null;
        })()"""
        before = browser.evaluate(focus)
        if before is None:
            raise RuntimeError("no 'arrow [gr]' slider")
        dt.send("Input.insertText", text="500")
        for kind in ("keyDown", "keyUp"):
            dt.send("Input.dispatchKeyEvent", type=kind, key="Enter", code="Enter",
                    windowsVirtualKeyCode=13, nativeVirtualKeyCode=13)
        after = wait_for(browser, lambda s: "500 gr arrow" in s["summary"], 60,
                         "the figure did not follow the slider")
        if after["image"]["src"] == first["image"]["src"]:
            problems.append("the figure did not change")
        print(f"arrow {before} -> 500 gr: {after['summary']}")
        if after["errors"]:
            problems.append(f"errors in the notebook: {after['errors']}")
        if args.shot:
            shot = dt.send("Page.captureScreenshot", format="png")
            import base64
            Path(args.shot).write_bytes(base64.b64decode(shot["data"]))
            print(f"screenshot -> {args.shot}")
        if problems:
            print("FAILED:\n  " + "\n  ".join(problems))
            return 1
        print("the explorer works live")
        return 0
    finally:
        if browser is not None:
            browser.close()
        lab.terminate()
        try:
            lab.wait(timeout=20)
        except subprocess.TimeoutExpired:
            lab.kill()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
