"""The PDF edition of the book: the single-page HTML build printed by Debian's Chromium.

Run after the html build (``tools/book.sh build``), in the same directory::

    python tools/pdf_edition.py [--build _build] [--out _build/html/pptc-book.pdf]

Steps, each timed and printed:

1. ``jupyter-book build . --builder singlehtml`` into ``BUILD/singlehtml``. It reuses the html
   build's Sphinx environment (``BUILD/.doctrees``), so no notebook is executed again and the PDF
   shows the numbers of the HTML edition. The build's output is read as it runs: a notebook executed
   again (the environment was invalid: another source folder, a changed configuration, an edited page)
   stops the build with an error, because the PDF would then hold another execution's numbers, after
   minutes (``--allow-execute`` accepts it).
2. The print page ``BUILD/singlehtml/pptc-book-print.html``, made from the single page
   (``book/intro.html``, named by the site's ``index.html``). Sphinx writes that page one folder down
   but with links relative to the site root, so it is written at the root, and its links to itself
   (``book/intro.html#eq-6``) become in-page links (``#eq-6``), which Chromium turns into internal
   PDF links. myst-nb saves the widget state of a notebook on that notebook's page only, and the
   single page is the root document's, so the what-ifs' widget state (and the widget manager's
   script) is copied from the html build's pages; a widget view whose model is in no state is an error.
3. The page served on 127.0.0.1 and opened in Chromium (every other request aborted; a 404, a failed
   local request, a console error or a page error fails the run, as ``tools/check_site.py`` does);
   MathJax, the images and every widget view waited for; a title page (the book's title, the paper's
   title from ``book/references.bib``, the build stamp ``.pptc-stamp`` when the page has one) and the
   contents (the book's parts and chapters, linked) put in front; the tails of long verdicts and the
   dropdowns (the claims page's errata and measured values) opened, as they are content; display
   equations wider than the column set smaller until they fit; printed with ``page.pdf`` on A4 with the book's
   title and the page number in the margins, a PDF outline and tags. The print rules are the book's
   own ``pptc-print.css`` (it must be linked from the page: ``--inject-print-css`` adds it for
   development, before the extension registers it).
4. The PDF's pages counted and its words measured against the right margin (``pdftotext -bbox-layout``
   when poppler-utils is installed): words beyond the margin are reported.

Exit code 0 with the PDF written; 1 (and no PDF) when a step fails, with the reason; 2 on bad options.
"""
from __future__ import annotations

import argparse
import functools
import html
import http.server
import json
import os
import re
import shutil
import signal
import socketserver
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-quic", "--disable-default-apps"]
PRINT_PAGE = "pptc-book-print.html"
PRINT_CSS = "pptc-print.css"
PDF_NAME = "pptc-book.pdf"
#: A4 in PostScript points and the margins of the printed page (CSS units for page.pdf)
A4_PT = (595.28, 841.89)
MARGINS_MM = {"top": 18, "bottom": 16, "left": 17, "right": 17}
MM_PT = 72 / 25.4
#: a word whose right edge lies beyond the right margin by more than this many points overflows; 1 pt
#: absorbs the rounding of pdftotext's boxes (they are given to 0.001 pt, glyph side bearings and
#: italic overhang reach a fraction of a point) while a clipped character (> 2 pt at 7 pt text) fails
OVERFLOW_TOLERANCE_PT = 1.0
STATE_MIME = "application/vnd.jupyter.widget-state+json"
VIEW_MIME = "application/vnd.jupyter.widget-view+json"


class EditionError(RuntimeError):
    """A step of the PDF edition could not be done; the message says which and why."""


# --------------------------------------------------------------------------- pure pieces (unit-tested)
@dataclass(frozen=True)
class SphinxRun:
    """What a Sphinx run's log says it did: documents read again and notebooks executed."""
    added: int
    changed: int
    removed: int
    executed: tuple[str, ...]

    @property
    def reread(self) -> int:
        return self.added + self.changed


_UPDATING = re.compile(r"updating environment:\s*(?:\[[^\]]*\]\s*)?(\d+) added, (\d+) changed, (\d+) removed")
_EXECUTING = re.compile(r"^(\S+?\.(?:ipynb|md)): Executing notebook", re.M)
_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def parse_sphinx_log(text: str) -> SphinxRun:
    """The documents a Sphinx (jupyter-book) log says were read again and the notebooks it executed.

    Raises
    ------
    ValueError
        When the log has no ``updating environment`` line (it is not the log of a Sphinx build).
    """
    text = _ANSI.sub("", text)
    m = _UPDATING.search(text)
    if m is None:
        raise ValueError("the build log has no 'updating environment: N added, M changed, K removed' line; "
                         "it is not a Sphinx build's log")
    return SphinxRun(int(m.group(1)), int(m.group(2)), int(m.group(3)), tuple(_EXECUTING.findall(text)))


def root_page(site: Path) -> str:
    """The page a site's ``index.html`` redirects to (``book/intro.html``), relative to the site."""
    index = site / "index.html"
    if not index.is_file():
        raise EditionError(f"{site} has no index.html: the single-page build did not finish")
    m = re.search(r'url=([^"\'\s>]+)', index.read_text(errors="replace"), re.I)
    if m is None:
        raise EditionError(f"{index} does not redirect to the book's page")
    return m.group(1)


_SCRIPT = re.compile(r"<script\b([^>]*)>(.*?)</script>", re.S | re.I)


def widget_states(pages: dict[str, str]) -> tuple[list[str], list[str]]:
    """The saved widget states of html pages (``{name: html}``) and the script tags that render them.

    Returns ``(states, scripts)``: each state is the JSON text of one page's
    ``application/vnd.jupyter.widget-state+json`` script; ``scripts`` are the ``<script src=...>`` tags
    that follow a state on its page (myst-nb adds the widget manager there), with ``../`` removed from
    their ``src`` (the print page lies at the site's root), each once.
    """
    states, scripts = [], []
    for text in pages.values():
        found = False
        for m in _SCRIPT.finditer(text):
            attrs, body = m.group(1), m.group(2)
            if STATE_MIME in attrs:
                states.append(body)
                found = True
            elif found and "src=" in attrs and "widgets/" in attrs:
                tag = m.group(0).replace('src="../', 'src="')
                if tag not in scripts:
                    scripts.append(tag)
    return states, scripts


def view_models(text: str) -> list[str]:
    """The model ids of the widget views a page shows."""
    out = []
    for m in _SCRIPT.finditer(text):
        if VIEW_MIME in m.group(1):
            out.append(json.loads(m.group(2))["model_id"])
    return out


def state_models(states: list[str]) -> set[str]:
    """The model ids the widget states hold."""
    ids: set[str] = set()
    for s in states:
        ids.update(json.loads(s)["state"])
    return ids


def print_page(text: str, self_uri: str, states: list[str], scripts: list[str], css: str | None = None) -> str:
    """The single page made printable at the site's root.

    ``self_uri`` is the page's own path as its links write it (``book/intro.html``): links to it become
    in-page links. When the page shows widget views and holds no widget state, ``states`` (JSON texts)
    and ``scripts`` (tags) are inserted before ``</head>``; every view's model must then be in a state.
    ``css`` (a stylesheet's href) is linked last in the head when given. The script tag of
    ``searchindex.js`` is dropped: the single-page builder writes no search index (a 404 otherwise).

    Raises
    ------
    EditionError
        When a widget view's model is in none of the states.
    """
    out = text.replace(f'href="{self_uri}#', 'href="#')
    # the single-page builder writes no search index, but the theme's template still loads it
    out = re.sub(r'<script[^>]*src="searchindex\.js"[^>]*>\s*</script>\s*', "", out)
    views = view_models(out)
    head = []
    if views and STATE_MIME not in out:
        missing = sorted(set(views) - state_models(states))
        if missing:
            raise EditionError(f"{len(missing)} widget view(s) of the single page have no saved state in the html "
                               f"build (first model {missing[0]}): the what-ifs would print empty")
        head += [f'<script type="{STATE_MIME}">{s}</script>' for s in states] + scripts
    if css:
        head.append(f'<link rel="stylesheet" type="text/css" href="{html.escape(css)}" />')
    if head:
        if "</head>" not in out:
            raise EditionError("the single page has no </head>")
        out = out.replace("</head>", "\n".join(head) + "\n</head>", 1)
    return out


@dataclass(frozen=True)
class Overflow:
    page: int
    word: str
    x_max: float
    limit: float


def overflowing_words(bbox_xhtml: str, right_margin_pt: float, tolerance_pt: float = OVERFLOW_TOLERANCE_PT) -> list[Overflow]:
    """The words of a ``pdftotext -bbox-layout`` document whose right edge lies beyond the page's
    width minus ``right_margin_pt`` by more than ``tolerance_pt``, page by page (pages counted from 1).

    A "word" wider than the page itself is not text but a glyph whose box pdftotext cannot size (MathJax's
    stretched rules, e.g. an underline, come out as one dash spanning thousands of points on both sides
    of the page while nothing shows beyond the margin): it is skipped.

    Raises
    ------
    ValueError
        When the text is not a bbox document (no ``<page>`` element) or a margin/tolerance is negative.
    """
    if right_margin_pt < 0 or tolerance_pt < 0:
        raise ValueError(f"right_margin_pt and tolerance_pt must be >= 0; got {right_margin_pt!r}, {tolerance_pt!r}")
    # pdftotext writes XHTML with a namespace and HTML entities XML does not know: strip both
    body = re.sub(r'\sxmlns="[^"]*"', "", bbox_xhtml)
    body = re.sub(r"<!DOCTYPE[^>]*>", "", body)
    body = re.sub(r"&(?!(?:amp|lt|gt|quot|apos|#\d+|#x[0-9a-fA-F]+);)", "&amp;", body)
    root = ET.fromstring(body)
    pages = root.iter("page")
    out, n = [], 0
    for n, page in enumerate(pages, 1):
        width = float(page.get("width"))
        limit = width - right_margin_pt
        for w in page.iter("word"):
            x_min, x_max = float(w.get("xMin")), float(w.get("xMax"))
            if x_max - x_min > width:
                continue
            if x_max > limit + tolerance_pt:
                out.append(Overflow(n, (w.text or "").strip(), x_max, limit))
    if n == 0:
        raise ValueError("the bbox document has no <page> element (is it pdftotext -bbox-layout output?)")
    return out


def bib_title(bib: str, key: str = "paper") -> str:
    """The title of entry ``key`` of a BibTeX text, braces removed.

    Raises
    ------
    ValueError
        When the entry or its title is missing.
    """
    m = re.search(r"@\w+\{\s*" + re.escape(key) + r"\s*,(.*?)\n\}", bib, re.S)
    if m is None:
        raise ValueError(f"references.bib has no entry {key!r}")
    t = re.search(r"\btitle\s*=\s*\{(.*?)\},?\s*\n", m.group(1) + "\n", re.S)
    if t is None:
        raise ValueError(f"entry {key!r} of references.bib has no title")
    return re.sub(r"\s+", " ", t.group(1).replace("{", "").replace("}", "")).strip()


def config_title(config_text: str) -> str:
    """The book's ``title:`` in ``_config.yml`` (quotes removed)."""
    m = re.search(r"^title:\s*(.+?)\s*$", config_text, re.M)
    if m is None:
        raise ValueError("_config.yml has no title")
    t = m.group(1)
    if len(t) >= 2 and t[0] == t[-1] and t[0] in "\"'":
        t = t[1:-1]
    return t


def page_count(pdf: bytes) -> int:
    """The number of pages of a PDF, from its page tree (the largest ``/Count`` of a ``/Pages`` node)."""
    counts = [int(m.group(1)) for m in re.finditer(rb"/Type\s*/Pages\b[^>]*?/Count\s+(\d+)", pdf)]
    counts += [int(m.group(1)) for m in re.finditer(rb"/Count\s+(\d+)[^>]*?/Type\s*/Pages\b", pdf)]
    if not counts:
        raise ValueError("no page tree (/Type /Pages ... /Count N) in the PDF")
    return max(counts)


# --------------------------------------------------------------------------- steps
def build_singlehtml(build: Path, allow_execute: bool) -> tuple[float, SphinxRun]:
    """Step 1: the single-page build into ``build/singlehtml`` from the html build's environment."""
    if build.name != "_build":
        raise EditionError(f"--build must be a folder named _build (jupyter-book writes there); got {build}")
    if not (build / ".doctrees" / "environment.pickle").is_file():
        raise EditionError(f"{build}/.doctrees holds no Sphinx environment: run the html build first "
                           f"(bash tools/book.sh build)")
    jb = Path(sys.executable).parent / "jupyter-book"
    if not jb.exists():
        jb = Path(shutil.which("jupyter-book") or "jupyter-book")
    cmd = [str(jb), "build", str(ROOT), "--builder", "singlehtml", "--path-output", str(build.parent), "-W",
           "--keep-going"]
    start = time.perf_counter()
    # read as it runs: a notebook executed again is seen on its first line, and the build stopped there
    # (executing every notebook again takes minutes, and its numbers would not be the HTML edition's)
    lines: list[str] = []
    # in a session of its own, so that stopping it stops the kernel it may have started too
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    stopped = None
    for line in proc.stdout:
        lines.append(line)
        if not allow_execute and _EXECUTING.search(_ANSI.sub("", line)):
            stopped = _ANSI.sub("", line).split(":")[0]
            os.killpg(proc.pid, signal.SIGKILL)
            break
    proc.wait()
    seconds = time.perf_counter() - start
    log = "".join(lines)
    (build / "singlehtml.log").write_text(log)
    if stopped is not None:
        head = parse_sphinx_log(log) if _UPDATING.search(_ANSI.sub("", log)) else None
        raise EditionError(
            f"the single-page build began to execute the notebooks again ({stopped}"
            + (f"; {head.reread} document(s) to read again" if head else "") + "): the html build's environment in "
            f"{build}/.doctrees was not valid for it (built from another folder, with another configuration, or pages "
            f"changed since), so the PDF would hold another execution's numbers; stopped. Run the html build and this "
            f"tool in the same folder, one after the other (or pass --allow-execute).")
    if proc.returncode != 0:
        bad = [ln for ln in _ANSI.sub("", log).splitlines() if re.search(r"WARNING|ERROR|Error|Traceback", ln)]
        raise EditionError("the single-page build failed (log: %s/singlehtml.log):\n  %s"
                           % (build, "\n  ".join(bad[:20]) or log[-2000:]))
    run = parse_sphinx_log(log)
    return seconds, run


def make_print_page(build: Path, inject_css: bool) -> Path:
    """Step 2: ``build/singlehtml/pptc-book-print.html`` (see the module docstring)."""
    site = build / "singlehtml"
    rel = root_page(site)
    text = (site / rel).read_text()
    html_pages = {p.name: p.read_text() for p in sorted((build / "html").rglob("*.html"))
                  if STATE_MIME in p.read_text()} if (build / "html").is_dir() else {}
    states, scripts = widget_states(html_pages)
    linked = f'_static/{PRINT_CSS}' in text
    if not linked and not inject_css:
        raise EditionError(f"the single page does not link _static/{PRINT_CSS} (book/_ext/pptc_book.py registers it "
                           f"with app.add_css_file); pass --inject-print-css to add it for development")
    css = None
    if not linked:
        src = ROOT / "book" / "_static_src" / PRINT_CSS
        shutil.copyfile(src, site / "_static" / PRINT_CSS)
        css = f"_static/{PRINT_CSS}"
    out = site / PRINT_PAGE
    out.write_text(print_page(text, rel, states, scripts, css))
    return out


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


class _Server(socketserver.ThreadingMixIn, http.server.HTTPServer):
    daemon_threads = True
    allow_reuse_address = True


# The links to the book's artifacts ({artifact} role, class pptc-artifact): relative to the site, which a PDF does not
# have (Chromium would print them as links to the print server). On paper they name the file instead: the PDF is this
# file, the bundle is published beside it.
_ARTIFACT_LINKS_JS = r"""
() => {
  let n = 0;
  for (const a of Array.from(document.querySelectorAll('a.pptc-artifact'))) {
    const file = (a.getAttribute('href') || '').split('/').pop();
    const span = document.createElement('span');
    span.className = 'pptc-artifact';
    span.textContent = a.textContent + (file === 'pptc-book.pdf' ? ' (this file)'
                                        : ` (${file}, published beside this PDF and the HTML pages)`);
    a.replaceWith(span);
    n += 1;
  }
  return n;
}
"""

_FRONT_JS = r"""
([title, paper]) => {
  const art = document.querySelector('article.bd-article') || document.querySelector('main') || document.body;
  const stamp = document.querySelector('.pptc-stamp');
  // the single page nests every chapter (an h2) under the introduction's h1; on paper the introduction is a
  // chapter like the others, so that the PDF's outline lists the chapters side by side
  const introH1 = art.querySelector('section > h1');
  if (introH1) {
    const h2 = document.createElement('h2');
    h2.className = 'pptc-pdf-chapter';
    while (introH1.firstChild) h2.appendChild(introH1.firstChild);
    introH1.replaceWith(h2);
  }
  const front = document.createElement('section');
  front.className = 'pptc-pdf-title';
  const h = document.createElement('h2'); h.className = 'pptc-pdf-chapter'; h.textContent = title; front.appendChild(h);
  const p = document.createElement('p'); p.className = 'pptc-pdf-paper';
  p.innerHTML = 'A reproducible companion to the paper <em></em>'; p.querySelector('em').textContent = paper;
  front.appendChild(p);
  const meta = document.createElement('div'); meta.className = 'pptc-pdf-meta';
  const ed = document.createElement('p');
  ed.textContent = 'PDF edition, printed from the HTML edition of the same build: every figure and number was ' +
    'computed when the book was built. The what-ifs show their sliders\u2019 default positions and folded code is ' +
    'not printed; both are in the HTML edition and in the notebooks.';
  meta.appendChild(ed);
  if (stamp) { const s = stamp.cloneNode(true); meta.appendChild(s); }
  front.appendChild(meta);
  const toc = document.createElement('nav'); toc.className = 'pptc-pdf-contents';
  const th = document.createElement('h2'); th.className = 'pptc-pdf-chapter'; th.textContent = 'Contents'; toc.appendChild(th);
  // the theme's print contents (#jb-print-toc: the book's parts and chapters, linked) in front of the book
  const nav = document.querySelector('#jb-print-toc nav') || document.querySelector('#jb-print-toc');
  let entries = 0;
  if (nav) {
    for (const el of nav.querySelectorAll(':scope > p.caption, :scope > ul')) {
      const c = el.cloneNode(true);
      c.querySelectorAll('[class]').forEach(e => { if (!e.matches('.caption-text')) e.removeAttribute('class'); });
      c.removeAttribute('class');
      toc.appendChild(c);
      entries += c.querySelectorAll('a').length;
    }
  }
  art.prepend(toc);
  art.prepend(front);
  // the tail of a long verdict is part of the verdict, and the claims page's dropdowns (the misprints, the
  // typesetting slips, the measured parameters, how each claim is checked) are its content: open on paper
  const more = document.querySelectorAll('details.pptc-more, details.sd-dropdown');
  more.forEach(d => { d.open = true; });
  document.title = title;
  return {entries, verdict_tails_opened: more.length, stamp: stamp ? stamp.textContent.trim() : null};
}
"""

_WAIT_WIDGETS_JS = r"""
() => Array.from(document.querySelectorAll('script[type="application/vnd.jupyter.widget-view+json"]')).every(s => {
  const a = s.parentElement && s.parentElement.querySelector('.jupyter-widgets');
  if (!a) return false;
  const r = a.getBoundingClientRect();
  return r.width > 0 && r.height > 0;
}) && Array.from(document.images).every(i => i.complete)
"""

# MathJax sets a display equation at its natural width; on paper one wider than the column would be cut at
# the margin, so it is set smaller until it fits (returns how many were, and the smallest scale)
_FIT_MATH_JS = r"""
() => {
  let n = 0, smallest = 1;
  for (const m of document.querySelectorAll('mjx-container[display="true"]')) {
    const box = m.parentElement.getBoundingClientRect().width, inner = m.firstElementChild;
    const w = Math.max(inner ? inner.getBoundingClientRect().width : 0, m.scrollWidth);
    if (box > 0 && w > box + 0.5) {
      const scale = Math.max(0.5, Math.floor((box / w) * 100) / 100);
      m.style.fontSize = (scale * 100) + '%';
      n += 1; smallest = Math.min(smallest, scale);
    }
  }
  return {n, smallest};
}
"""

_STATE_JS = r"""
() => ({
  math: document.querySelectorAll('.math').length,
  math_untypeset: Array.from(document.querySelectorAll('.math')).filter(m => !m.querySelector('mjx-container')).length,
  math_errors: document.querySelectorAll('mjx-merror').length,
  images_broken: Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src.slice(-80)),
  widget_views: document.querySelectorAll('script[type="application/vnd.jupyter.widget-view+json"]').length,
  whatifs: Array.from(document.querySelectorAll('.pptc-whatif')).map(w =>
    Array.from(w.querySelectorAll('.pptc-whatif-label')).filter(l => { const r = l.getBoundingClientRect(); return r.width > 0 && r.height > 0; })
      .map(l => l.textContent.trim().split(/\s*\(grey|\n/)[0]).join(' | ')),
})
"""


def content_width_px() -> int:
    """The width of the printed column in CSS px (96 per inch): A4's width inside the side margins."""
    return int((210 - MARGINS_MM["left"] - MARGINS_MM["right"]) / 25.4 * 96)


def _header_footer(title: str) -> tuple[str, str]:
    style = "font-family: sans-serif; font-size: 7.5pt; color: #555; width: 100%; margin: 0 17mm;"
    header = f'<div style="{style} text-align: left;">{html.escape(title)}</div>'
    footer = (f'<div style="{style} text-align: right;"><span class="pageNumber"></span> / '
              f'<span class="totalPages"></span></div>')
    return header, footer


def print_pdf(site: Path, page_name: str, out: Path, title: str, paper: str, timeout_ms: int) -> dict:
    """Step 3: the print page opened in Chromium and printed to ``out``; returns what was seen."""
    from playwright.sync_api import sync_playwright

    handler = functools.partial(_Quiet, directory=str(site))
    srv = _Server(("127.0.0.1", 0), handler)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{srv.server_address[1]}/"
    errors, external, failed = [], [], []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            try:
                page = browser.new_context(viewport={"width": 1100, "height": 1400}).new_page()
                page.on("console", lambda m: errors.append(f"console {m.type}: {m.text[:300]}") if m.type == "error" else None)
                page.on("pageerror", lambda e: errors.append(f"page error: {str(e)[:300]}"))

                def route(r):
                    if r.request.url.startswith(base):
                        r.continue_()
                    else:
                        external.append(r.request.url)
                        r.abort()

                page.route("**/*", route)
                page.on("response", lambda r: failed.append(f"{r.status} {r.url}") if r.status >= 400 else None)
                page.on("requestfailed", lambda r: failed.append(f"failed {r.url}: {r.failure}") if r.url.startswith(base) else None)
                page.goto(base + page_name, wait_until="load", timeout=timeout_ms)
                page.evaluate("() => document.querySelectorAll('img[loading=lazy]').forEach(i => i.loading = 'eager')")
                page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=timeout_ms)
                page.evaluate("() => MathJax.startup.promise")
                page.wait_for_function(_WAIT_WIDGETS_JS, timeout=timeout_ms)
                page.wait_for_timeout(500)
                front = page.evaluate(_FRONT_JS, [title, paper])
                page.evaluate(_ARTIFACT_LINKS_JS)
                # laid out as on paper (print rules, the width inside the margins) before anything is measured
                page.emulate_media(media="print")
                page.set_viewport_size({"width": content_width_px(), "height": 1400})
                page.evaluate("() => MathJax.startup.document && MathJax.typesetPromise ? MathJax.typesetPromise() : null")
                page.wait_for_timeout(300)
                fitted = page.evaluate(_FIT_MATH_JS)
                st = page.evaluate(_STATE_JS)
                problems = errors + [f"request leaving the machine (aborted): {u}" for u in external] + \
                    [f"local request failed: {f}" for f in failed]
                if st["math_untypeset"] or st["math_errors"]:
                    problems.append(f"{st['math_untypeset']} equation(s) not typeset, {st['math_errors']} TeX error(s)")
                problems += [f"image did not load: {i}" for i in st["images_broken"]]
                if problems:
                    raise EditionError("the page did not render cleanly:\n  " + "\n  ".join(problems[:20]))
                header, footer = _header_footer(title)
                tmp = out.with_suffix(".pdf.part")
                page.pdf(path=str(tmp), format="A4", print_background=True, display_header_footer=True,
                         header_template=header, footer_template=footer, outline=True, tagged=True,
                         margin={k: f"{v}mm" for k, v in MARGINS_MM.items()})
                tmp.replace(out)
            finally:
                browser.close()
    finally:
        srv.shutdown()
    return {**st, **front, "math_fitted": fitted}


def measure(pdf: Path) -> dict:
    """Step 4: pages, size and words beyond the right margin (when poppler-utils is installed)."""
    data = pdf.read_bytes()
    info = {"pages": page_count(data), "bytes": len(data), "overflow": None}
    if shutil.which("pdftotext"):
        bbox = subprocess.run(["pdftotext", "-bbox-layout", str(pdf), "-"], capture_output=True, text=True, check=True).stdout
        info["overflow"] = overflowing_words(bbox, MARGINS_MM["right"] * MM_PT)
    return info


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Print the built book to a PDF (see the module docstring).")
    ap.add_argument("--build", default="_build", help="the build folder, named _build (default: _build)")
    ap.add_argument("--out", help="the PDF to write (default: BUILD/html/pptc-book.pdf)")
    ap.add_argument("--reuse-singlehtml", action="store_true",
                    help="print BUILD/singlehtml as it is, without building it again (development)")
    ap.add_argument("--inject-print-css", action="store_true",
                    help=f"link book/_static_src/{PRINT_CSS} when the page does not (development)")
    ap.add_argument("--allow-execute", action="store_true",
                    help="accept a single-page build that executed notebooks again")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds to wait for the page to render (default 120)")
    args = ap.parse_args(argv)
    build = Path(args.build).resolve()
    if not build.is_dir():
        ap.error(f"--build: no folder {args.build!r} (build the book first: bash tools/book.sh build)")
    if not args.timeout > 0:
        ap.error(f"--timeout must be a positive number of seconds; got {args.timeout!r}")
    out = Path(args.out).resolve() if args.out else build / "html" / PDF_NAME
    if not out.parent.is_dir():
        ap.error(f"--out: the folder {str(out.parent)!r} does not exist")
    total = time.perf_counter()
    try:
        title = config_title((ROOT / "_config.yml").read_text())
        paper = bib_title((ROOT / "book" / "references.bib").read_text())
        if args.reuse_singlehtml:
            print("pdf_edition: single-page build reused (--reuse-singlehtml)")
        else:
            secs, run = build_singlehtml(build, args.allow_execute)
            print(f"pdf_edition: single-page build in {secs:.0f} s ({run.reread} document(s) read again, "
                  f"{len(run.executed)} notebook(s) executed)")
        t = time.perf_counter()
        page = make_print_page(build, args.inject_print_css)
        seen = print_pdf(page.parent, page.name, out, title, paper, int(args.timeout * 1000))
        fit = seen["math_fitted"]
        print(f"pdf_edition: printed in {time.perf_counter() - t:.0f} s ({seen['math']} equations, "
              f"{fit['n']} display equation(s) set smaller to fit the column (down to {fit['smallest']:.0%}), "
              f"{seen['widget_views']} widget views, {seen['verdict_tails_opened']} folded verdict tails and dropdowns printed open, "
              f"{seen['entries']} contents entries; stamp: {seen['stamp'] or 'none'})")
        print(f"pdf_edition: {len(seen['whatifs'])} what-if sliders printed at their default position:")
        for w in seen["whatifs"]:
            print(f"pdf_edition:   {w}")
        info = measure(out)
    except (EditionError, ValueError, OSError, subprocess.CalledProcessError) as exc:
        print(f"pdf_edition: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - Playwright's timeouts and errors: say which step stopped
        print(f"pdf_edition: printing failed: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}",
              file=sys.stderr)
        return 1
    over = info["overflow"]
    print(f"pdf_edition: {out} written: {info['pages']} pages, {info['bytes'] / 2**20:.1f} MB, "
          + (f"{len(over)} word(s) beyond the right margin" if over is not None else "margins not measured (no pdftotext)")
          + f"; {time.perf_counter() - total:.0f} s in total")
    for o in (over or [])[:10]:
        print(f"pdf_edition:   page {o.page}: {o.word!r} ends at {o.x_max:.1f} pt, margin at {o.limit:.1f} pt")
    return 0


if __name__ == "__main__":
    sys.exit(main())
