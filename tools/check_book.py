r"""Check the built book as a reader sees it, in headless Chromium with no network.

    jupyter-book build -W -n --keep-going .  &&  python tools/check_book.py [--out DIR] [--json FILE]

For every page in _toc.yml (or the HTML files given with --page) it opens the built page in
Debian's headless Chromium (``apt-get install chromium``) at a 1280 x 900 window through the
DevTools protocol, waits for MathJax and the images, and fails (exit 1) on

* raw TeX: visible ``\(``, ``\[``, ``$$``, ``$...$`` or ``\command`` in the text (outside
  code), or a formula MathJax could not typeset (``mjx-merror``);
* overflow: an output (a code cell's output, a table, a ``pre``, a display formula, code that
  the reader can unfold) wider than its column — also when it sits in a scroll container;
* a wrapped table: a text output with aligned columns that fits only because its lines wrap;
* a figure shown below 75 % of its natural width (shrunk to fit the column);
* a broken image (an ``<img>`` that did not load or has no pixels), or fewer images on the page
  than the notebook's stored figure outputs;
* a Python traceback or error output anywhere in the page text;
* a widget output (it needs a kernel or a CDN: an empty box offline);
* anything fetched from the network (a script, style sheet, font or image from http(s)://):
  the book must read offline.

Each failure names the page, the section, the element and its widths.  A full-page screenshot
of each page as the reader first sees it (code toggles closed) goes to ``--out`` (pages taller
than 12000 px in numbered tiles); ``--json`` writes the report as JSON.  Only the standard
library is used (a minimal WebSocket client speaks to Chromium on the loopback interface).
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WIDTH, HEIGHT = 1280, 900          # the reader's window
MIN_FIGURE_SCALE = 0.75            # a figure shown smaller than this fraction of its width fails
TILE = 12000                       # screenshot tile height (Chromium's texture limit is ~16k)


class DevTools:
    """A tiny Chrome DevTools Protocol client over one WebSocket."""

    def __init__(self, ws_url: str):
        assert ws_url.startswith("ws://")
        hostport, path = ws_url[5:].split("/", 1)
        host, port = hostport.split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=60)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        response = b""
        while b"\r\n\r\n" not in response:
            response += self.sock.recv(4096)
        if b" 101 " not in response.split(b"\r\n", 1)[0]:
            raise RuntimeError(f"WebSocket handshake failed: {response[:200]!r}")
        self.buffer = response.split(b"\r\n\r\n", 1)[1]
        self.next_id = 0
        self.events: list[dict] = []

    def _recv_exact(self, n: int) -> bytes:
        while len(self.buffer) < n:
            chunk = self.sock.recv(1 << 20)
            if not chunk:
                raise RuntimeError("DevTools connection closed")
            self.buffer += chunk
        data, self.buffer = self.buffer[:n], self.buffer[n:]
        return data

    def _recv_message(self) -> dict:
        payload = b""
        while True:
            b0, b1 = self._recv_exact(2)
            length = b1 & 0x7F
            if length == 126:
                length = struct.unpack(">H", self._recv_exact(2))[0]
            elif length == 127:
                length = struct.unpack(">Q", self._recv_exact(8))[0]
            payload += self._recv_exact(length)
            if b0 & 0x80:
                return json.loads(payload.decode())

    def send(self, method: str, **params) -> dict:
        self.next_id += 1
        msg = json.dumps({"id": self.next_id, "method": method, "params": params}).encode()
        header = bytearray([0x81])
        mask = os.urandom(4)
        n = len(msg)
        if n < 126:
            header.append(0x80 | n)
        elif n < 1 << 16:
            header += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack(">Q", n)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(msg))
        self.sock.sendall(bytes(header) + mask + masked)
        while True:
            reply = self._recv_message()
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_event(self, method: str, timeout: float = 60.0) -> dict:
        end = time.time() + timeout
        while time.time() < end:
            for i, ev in enumerate(self.events):
                if ev.get("method") == method:
                    return self.events.pop(i)
            self.events.append(self._recv_message())
        raise TimeoutError(method)



def chapters() -> list[str]:
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    names = [toc["root"]]

    def walk(entries):
        for e in entries or []:
            if "file" in e:
                names.append(e["file"])
            walk(e.get("sections"))

    walk(toc.get("chapters"))
    for part in toc.get("parts", []):
        walk(part.get("chapters"))
    return names


def stored_figures(name: str) -> int:
    """Figure outputs stored in the chapter's notebook (0 for a Markdown page)."""
    path = ROOT / f"{name}.ipynb"
    if not path.exists():
        return 0
    nb = json.loads(path.read_text())
    count = 0
    for cell in nb["cells"]:
        tags = cell.get("metadata", {}).get("tags", [])
        if "remove-output" in tags or "remove-cell" in tags:
            continue
        for out in cell.get("outputs", []):
            if "image/png" in out.get("data", {}) or "image/svg+xml" in out.get("data", {}):
                count += 1
    return count


# Waits (at most ~15 s) until MathJax has typeset the page and every image has loaded.
SETTLE = """(async () => {
  const deadline = new Promise(r => setTimeout(r, 15000));
  const imgs = Array.from(document.images);
  imgs.forEach(i => { i.loading = 'eager'; });
  const loaded = Promise.all(imgs.map(i => i.complete ? null
      : new Promise(r => { i.addEventListener('load', r); i.addEventListener('error', r); })));
  const math = (window.MathJax && MathJax.startup && MathJax.startup.promise)
      ? MathJax.startup.promise : Promise.resolve();
  await Promise.race([Promise.all([loaded, math]), deadline]);
  return 'settled';
})()"""

# Opens every code toggle (hide-input and friends) so that hidden code is measured too.
UNFOLD = """(() => {
  document.querySelectorAll('details').forEach(d => { d.open = true; });
  document.querySelectorAll('.toggle-hidden, .toggle-details__container').forEach(e => {
    e.classList.remove('toggle-hidden'); });
  return document.querySelectorAll('details').length;
})()"""

PROBE = r"""((unfolded) => {
  const article = document.querySelector('article.bd-article') || document.querySelector('main')
      || document.body;
  const cs = getComputedStyle(article);
  const ar = article.getBoundingClientRect();
  const colLeft = ar.left + parseFloat(cs.paddingLeft) + parseFloat(cs.borderLeftWidth);
  const colRight = ar.right - parseFloat(cs.paddingRight) - parseFloat(cs.borderRightWidth);
  const column = Math.round(colRight - colLeft);
  // what the reader sees: laid out, not hidden, not inside a closed <details> (folded code)
  const visible = el => { const r = el.getBoundingClientRect();
    if (!(r.width > 0 && r.height > 0)) return false;
    if (el.closest('details:not([open])') && !(el.tagName === 'SUMMARY'
        || el.closest('summary'))) return false;
    return el.checkVisibility ? el.checkVisibility({visibilityProperty: true})
        : getComputedStyle(el).visibility !== 'hidden'; };
  const headings = Array.from(article.querySelectorAll('h1, h2, h3, h4'));
  const section = el => { let s = '';
    for (const h of headings) {
      if (h.compareDocumentPosition(el) & Node.DOCUMENT_POSITION_FOLLOWING)
        s = h.textContent.replace(/[#¶]/g, '').trim();
    }
    return s; };
  const snippet = el => (el.innerText || el.textContent || '').replace(/\s+/g, ' ').trim()
      .slice(0, 70);
  const kind = el => {
    const tag = el.tagName.toLowerCase();
    if (el.closest('.cell_input')) return 'code';
    if (tag === 'table') return 'table';
    if (tag === 'img') return 'image';
    if (tag === 'mjx-container' || el.classList.contains('math')) return 'formula';
    if (el.closest('.cell_output')) return tag === 'pre' ? 'text output' : 'output';
    return tag;
  };
  const cellIndex = el => { const cell = el.closest('.cell');
    if (!cell) return null;
    return Array.from(article.querySelectorAll('.cell')).indexOf(cell) + 1; };

  // --- overflow: elements whose content reaches past the column's right edge
  const sel = unfolded ? '.cell_input pre'
      : 'pre, table, img, mjx-container[display="true"], div.math, .cell_output > div.output, '
        + '.cell_output > *';
  let over = [];
  for (const el of article.querySelectorAll(sel)) {
    if (!visible(el)) continue;
    if (unfolded && !el.closest('details')) continue;   // only the code that was folded
    const r = el.getBoundingClientRect();
    const content = Math.max(r.width, el.scrollWidth);
    const right = r.left + content;
    if (right > colRight + 1) over.push({el, width: Math.round(content),
        over: Math.round(right - colRight)});
  }
  // keep the innermost element of nested reports (a pre inside an output inside a cell)
  over = over.filter(o => !over.some(p => p !== o && o.el.contains(p.el)));
  const overflow = over.map(o => {
    const d = {kind: kind(o.el), section: section(o.el), cell: cellIndex(o.el),
               width: o.width, column, past: o.over, text: snippet(o.el)};
    if (o.el.tagName === 'TABLE') d.columns = o.el.querySelectorAll('thead tr:last-child th, '
        + 'thead tr:last-child td').length || (o.el.rows[0] ? o.el.rows[0].cells.length : 0);
    if (o.el.tagName === 'PRE') d.longest_line = Math.max(...(o.el.textContent.split('\n')
        .map(l => l.length)));
    return d; });
  if (unfolded) return JSON.stringify({overflow});

  // --- text tables that fit only because they wrap: a text output whose lines, unwrapped, are
  // wider than the column and have aligned columns (gaps of 2+ spaces) is a table torn apart
  const wrapped = [];
  for (const pre of article.querySelectorAll('.cell_output pre')) {
    if (!visible(pre)) continue;
    const saved = pre.style.whiteSpace;
    pre.style.whiteSpace = 'pre';
    const natural = pre.scrollWidth;
    pre.style.whiteSpace = saved;
    const lines = pre.textContent.split('\n');
    const longest = Math.max(...lines.map(l => l.length));
    if (natural <= colRight - pre.getBoundingClientRect().left + 1 || !longest) continue;
    const cw = natural / longest;
    const torn = lines.filter(l => l.length * cw > column
                                   && (l.match(/\S {2,}(?=\S)/g) || []).length >= 2);
    if (torn.length) wrapped.push({kind: 'text table', section: section(pre),
        cell: cellIndex(pre), width: Math.round(natural), column, lines: torn.length,
        text: torn[0].replace(/\s+/g, ' ').trim().slice(0, 70)});
  }

  // --- figures: scale and broken images
  const imgs = Array.from(article.querySelectorAll('img'));
  const figures = [], broken = [];
  imgs.forEach((img, i) => {
    const file = (img.getAttribute('src') || '').split('/').pop();
    const name = file.length > 24 ? file.slice(0, 12) + '…' + file.slice(-8) : file;
    if (!img.complete || img.naturalWidth === 0) {
      broken.push({image: i + 1, src: name, section: section(img)}); return; }
    const shown = img.getBoundingClientRect().width;
    const scale = shown / img.naturalWidth;
    if (visible(img) && scale < %(min_scale)s) {
      const cap = img.closest('figure') && img.closest('figure').querySelector('figcaption');
      figures.push({image: i + 1, src: name, section: section(img), cell: cellIndex(img),
                    natural: img.naturalWidth, shown: Math.round(shown),
                    scale: Math.floor(1000 * scale) / 10, column,
                    caption: cap ? snippet(cap) : ''});
    }
  });

  // --- raw TeX in the text a reader sees (code is code: inputs and inline literals are skipped)
  const tex = [];
  const prose = /\\\(|\\\)|\\\[|\\\]|\$\$|\\(?:[A-Za-z]{2,}|[,;!])(?![A-Za-z])|\$[^$\s][^$\n]{0,80}\$/;
  const outputs = /\\\(|\\\[|\$\$/;
  const walker = document.createTreeWalker(article, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const p = n.parentElement;
    if (!p || p.closest('script, style, noscript, mjx-container, mjx-assistive-mml, textarea, '
        + '.cell_input, code, kbd, .highlight-ipython3, .highlight-python, .highlight-default, '
        + '.highlight-bash, .highlight-shell, .highlight-toml, .highlight-json, .highlight-text')) continue;
    if (!visible(p)) continue;
    const inOutput = !!p.closest('.cell_output, pre');
    const m = (inOutput ? outputs : prose).exec(n.textContent);
    if (m) {
      const t = n.textContent, k = m.index;
      tex.push({section: section(p), found: m[0].slice(0, 30),
                text: t.slice(Math.max(0, k - 30), k + 40).replace(/\s+/g, ' ').trim()});
    }
  }
  const merrors = Array.from(article.querySelectorAll('mjx-merror')).map(e => ({
      section: section(e), text: (e.getAttribute('data-mjx-error') || snippet(e)).slice(0, 80)}));

  // --- tracebacks, error outputs, widgets
  const text = article.innerText;
  const tb = text.match(/Traceback \(most recent call last\)|^\w+Error: .*$/m);
  const errors = Array.from(article.querySelectorAll('.output.traceback, .output.error, '
      + '.cell_output .error, .output.stderr')).map(e => ({section: section(e),
      text: snippet(e)}));
  const widgets = Array.from(document.querySelectorAll(
      'script[type="application/vnd.jupyter.widget-view+json"], .jupyter-widgets, '
      + '.widget-area')).map(e => ({section: section(e)}));
  return JSON.stringify({images: imgs.length, broken, figures, overflow, wrapped, tex, merrors,
      traceback: tb ? tb[0].slice(0, 100) : null, errors, widgets, column,
      mathjax: !!(window.MathJax && MathJax.version),
      formulas: article.querySelectorAll('mjx-container').length, height: Math.ceil(Math.max(
        document.documentElement.scrollHeight, document.body.scrollHeight)),
      title: document.title});
})"""


def _where(d: dict) -> str:
    bits = []
    if d.get("section"):
        bits.append(f'"{d["section"]}"')
    if d.get("cell"):
        bits.append(f"code cell {d['cell']}")
    return ", ".join(bits) or "page"


def problems_of(info: dict, stored: int) -> list[tuple[str, str]]:
    """(kind, message) for every failure found on one page."""
    out = []
    for d in info["tex"]:
        out.append(("raw TeX", f'{_where(d)}: "{d["found"]}" in "{d["text"]}"'))
    for d in info["merrors"]:
        out.append(("raw TeX", f"{_where(d)}: MathJax could not typeset: {d['text']}"))
    for d in info["overflow"]:
        extra = ""
        if "columns" in d:
            extra = f", {d['columns']} columns"
        if "longest_line" in d:
            extra = f", longest line {d['longest_line']} characters"
        out.append(("overflow", f"{d['kind']} in {_where(d)}: {d['width']} px wide, column "
                                f"{d['column']} px ({d['past']} px past its edge{extra}): "
                                f'"{d["text"]}"'))
    for d in info.get("wrapped", []):
        out.append(("wrapped table", f"text table in {_where(d)}: {d['width']} px wide unwrapped, "
                                     f"column {d['column']} px, {d['lines']} lines wrap (make it a "
                                     f'DataFrame, split or transpose it): "{d["text"]}"'))
    for d in info["figures"]:
        cap = f', caption "{d["caption"]}"' if d.get("caption") else ""
        out.append(("figure scale", f"image {d['image']} ({d['src']}) in {_where(d)}: shown at "
                                    f"{d['shown']} of its {d['natural']} px ({d['scale']:.1f} %, "
                                    f"column {d['column']} px){cap}"))
    for d in info["broken"]:
        out.append(("broken image", f"image {d['image']} ({d['src']}) in {_where(d)}"))
    if info["images"] < stored:
        out.append(("missing figure", f"{info['images']} images on the page, {stored} figure "
                                      "outputs stored in the notebook"))
    if info["traceback"]:
        out.append(("traceback", f'"{info["traceback"]}"'))
    for d in info["errors"]:
        out.append(("traceback", f'error output in {_where(d)}: "{d["text"]}"'))
    if info["widgets"]:
        out.append(("widget", f"{len(info['widgets'])} widget output(s) in "
                              f"{_where(info['widgets'][0])}: empty without a kernel"))
    for url in info.get("remote", []):
        out.append(("network", f"loads {url}"))
    return out


class Browser:
    """Headless Chromium with one tab, driven over DevTools."""

    def __init__(self, chromium: str):
        self.profile = tempfile.mkdtemp(prefix="bowlib-chromium-")
        self.proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--allow-file-access-from-files", "--hide-scrollbars",
             "--force-device-scale-factor=1", f"--user-data-dir={self.profile}",
             # a reader with no network: no host name resolves (nothing leaves the machine)
             "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE localhost, EXCLUDE 127.0.0.1",
             "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            port_file = Path(self.profile) / "DevToolsActivePort"
            for _ in range(300):
                if port_file.exists() and port_file.read_text().strip():
                    break
                if self.proc.poll() is not None:
                    raise RuntimeError(f"Chromium exited ({self.proc.returncode})")
                time.sleep(0.1)
            port = int(port_file.read_text().split()[0])
            req = urllib.request.Request(f"http://127.0.0.1:{port}/json/new?about:blank",
                                         method="PUT")
            target = json.loads(urllib.request.urlopen(req, timeout=30).read())
            self.dt = DevTools(target["webSocketDebuggerUrl"])
            for domain in ("Page", "Runtime", "Network"):
                self.dt.send(f"{domain}.enable")
        except Exception:
            self.close()
            raise

    def close(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)

    def evaluate(self, expression: str, promise: bool = False):
        res = self.dt.send("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=promise)
        if "exceptionDetails" in res:
            raise RuntimeError(f"page script failed: {res['exceptionDetails']}")
        return res["result"].get("value")

    def check(self, page: Path, stored: int, shot: Path | None) -> dict:
        dt = self.dt
        dt.send("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT,
                deviceScaleFactor=1, mobile=False)
        dt.events.clear()
        dt.send("Page.navigate", url=page.resolve().as_uri())
        dt.wait_event("Page.loadEventFired")
        self.evaluate(SETTLE, promise=True)
        time.sleep(0.3)
        remote = sorted({ev["params"]["request"]["url"][:120] for ev in dt.events
                         if ev.get("method") == "Network.requestWillBeSent"
                         and ev["params"]["request"]["url"].startswith(("http:", "https:"))
                         and not ev["params"]["request"]["url"].startswith(
                             ("http://127.0.0.1", "http://localhost"))})
        info = json.loads(self.evaluate(PROBE % {"min_scale": MIN_FIGURE_SCALE} + "(false)"))
        info["remote"] = remote
        if shot is not None:
            info["screenshots"] = self.screenshot(shot, info["height"])
        if self.evaluate(UNFOLD):
            info["overflow"] += json.loads(self.evaluate(
                PROBE % {"min_scale": MIN_FIGURE_SCALE} + "(true)"))["overflow"]
        info["problems"] = problems_of(info, stored)
        return info

    def screenshot(self, png: Path, height: int) -> list[str]:
        """The whole page at the reader's width, in tiles of at most TILE px."""
        tiles = max(1, -(-height // TILE))
        files = []
        for k in range(tiles):
            y0 = k * TILE
            h = min(TILE, height - y0)
            shot = self.dt.send("Page.captureScreenshot", format="png",
                                captureBeyondViewport=True,
                                clip=dict(x=0, y=y0, width=WIDTH, height=h, scale=1))
            name = png if tiles == 1 else png.with_name(f"{png.stem}-{k + 1}{png.suffix}")
            name.write_bytes(base64.b64decode(shot["data"]))
            files.append(str(name))
        # back to the reader's window (captureBeyondViewport may resize it)
        self.dt.send("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT,
                     deviceScaleFactor=1, mobile=False)
        return files


def check_pages(pages: list[tuple[str, Path, int]], out: Path | None,
                chromium: str) -> dict[str, dict]:
    """Check pages given as (name, html file, stored figures); returns {name: info}."""
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    browser = Browser(chromium)
    report = {}
    try:
        for name, page, stored in pages:
            if not page.exists():
                report[name] = {"problems": [("missing page", f"no page {page}")]}
                continue
            png = None if out is None else out / (name.replace("/", "_") + ".png")
            report[name] = browser.check(page, stored, png)
    finally:
        browser.close()
    return report


def format_report(report: dict[str, dict]) -> str:
    lines = []
    for name, info in report.items():
        probs = info["problems"]
        head = (f"{name}: {info.get('images', 0)} images, column {info.get('column', '?')} px, "
                f"{'ok' if not probs else f'FAIL ({len(probs)})'}")
        if info.get("screenshots"):
            head += " -> " + ", ".join(info["screenshots"])
        lines.append(head)
        lines += [f"    {kind}: {msg}" for kind, msg in probs]
    return "\n".join(lines)


def find_chromium() -> str:
    for c in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        if shutil.which(c):
            return shutil.which(c)
    return "/usr/bin/chromium"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--html", default=str(ROOT / "_build" / "html"))
    parser.add_argument("--out", default=str(ROOT / "_build" / "screenshots"),
                        help="screenshot directory")
    parser.add_argument("--json", help="write the report as JSON to this file")
    parser.add_argument("--page", action="append",
                        help="check only this page (a name from _toc.yml, e.g. book/kl_bow)")
    parser.add_argument("--chromium", default=find_chromium())
    args = parser.parse_args(argv)
    html = Path(args.html)
    if not Path(args.chromium).exists():
        print(f"check_book: no Chromium at {args.chromium} (apt-get install chromium)")
        return 2
    names = args.page or chapters()
    pages = [(n, html / f"{n}.html", stored_figures(n)) for n in names]
    report = check_pages(pages, Path(args.out), args.chromium)
    print(format_report(report))
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1))
    failed = [n for n, info in report.items() if info["problems"]]
    counts: dict[str, int] = {}
    for info in report.values():
        for kind, _ in info["problems"]:
            counts[kind] = counts.get(kind, 0) + 1
    if failed:
        print(f"FAILED: {len(failed)} of {len(report)} pages: "
              + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
        return 1
    print(f"all {len(report)} pages ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
