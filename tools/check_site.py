"""The browser check of the built book: every page in a real browser, offline.

Serves a built site (default ``_build/html``) on 127.0.0.1, opens every HTML page in Debian's
Chromium through Playwright and fails, loudly, when any of these breaks:

* a console error or an uncaught page error;
* a request that would leave the machine (any URL not on the local server: it is recorded and
  aborted), or a local request that fails or answers 4xx/5xx;
* an equation that MathJax did not typeset (every Sphinx ``.math`` element must hold an
  ``mjx-container``), a TeX error (``mjx-merror``), or raw TeX delimiters left in the text;
* an image that did not load (``naturalWidth`` 0), or a figure (any ``<figure>``: the paper's and
  every glued figure of a page) that holds no loaded image, e.g. the text line
  ``<Figure size 800x500 with 6 Axes>`` that a figure which did not render leaves in its place;
* a widget view that did not render (every ``application/vnd.jupyter.widget-view+json``
  script needs a rendered ``.jupyter-widgets`` element of non-zero size beside it), or a page
  with widget views and no saved widget state;
* a page of the book (under ``book/``) without a download link to its source (.ipynb or .md);
* a figure of the paper missing: ``fig-paper-1`` ... ``fig-paper-12`` must each appear, on
  exactly one page, as a figure with a loaded image;
* a what-if widget (class ``pptc-whatif``) whose sliders do not change what is shown: each
  slider (class ``pptc-whatif-slider``) is moved through every position with the keyboard and
  the shown label (class ``pptc-whatif-label``, the visible one) must change and name the
  slider's value; the shown image must change with it.

Usage::

    python tools/check_site.py [SITE_DIR] [--report report.json] [--screenshots DIR]

Exit code 0 when every check passed, 1 otherwise (each failure printed as ``FAIL page: ...``).
tests/test_site_check.py builds small broken sites and asserts that each breakage is caught.
"""
from __future__ import annotations

import argparse
import functools
import http.server
import json
import re
import socketserver
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-quic", "--disable-default-apps"]
PAPER_FIGURES = tuple(f"fig-paper-{k}" for k in range(1, 13))
SKIP_PAGES = ("genindex.html", "search.html", "py-modindex.html")


@dataclass
class PageReport:
    page: str
    failures: list = field(default_factory=list)
    counts: dict = field(default_factory=dict)
    seconds: float = 0.0


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # the check reports what matters
        pass


class _Server(socketserver.ThreadingMixIn, http.server.HTTPServer):
    daemon_threads = True
    allow_reuse_address = True


def serve(root: Path):
    """A threaded static server of ``root`` on 127.0.0.1 (a free port); returns (server, base URL)."""
    handler = functools.partial(_Quiet, directory=str(root))
    srv = _Server(("127.0.0.1", 0), handler)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    return srv, f"http://127.0.0.1:{srv.server_address[1]}/"


def pages(root: Path) -> list[str]:
    """Every HTML page of the site, relative to ``root`` (the index redirect and Sphinx's own
    generated pages included, ``_static`` and ``_sources`` excluded)."""
    out = []
    for p in sorted(root.rglob("*.html")):
        rel = p.relative_to(root).as_posix()
        if rel.startswith(("_static/", "_sources/", "_images/", "_downloads/")):
            continue
        out.append(rel)
    return out


_PAGE_STATE_JS = r"""
() => {
  const out = {};
  const maths = Array.from(document.querySelectorAll('.math'));
  out.math = maths.length;
  out.math_untypeset = maths.filter(m => !m.querySelector('mjx-container')).map(m => m.textContent.slice(0, 80));
  out.math_errors = Array.from(document.querySelectorAll('mjx-merror')).map(m => m.textContent.slice(0, 80));
  // raw TeX left in running text (outside code, math and scripts)
  const raw = [];
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  while (walker.nextNode()) {
    const n = walker.currentNode, p = n.parentElement;
    if (!p || p.closest('pre, code, script, style, textarea, .math, mjx-container, .highlight')) continue;
    const t = n.textContent;
    if (/\\\(|\\\[|\$\$/.test(t)) raw.push(t.trim().slice(0, 80));
  }
  out.raw_tex = raw;
  const imgs = Array.from(document.images);
  out.images = imgs.length;
  out.images_broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src').slice(0, 120));
  const views = Array.from(document.querySelectorAll('script[type="application/vnd.jupyter.widget-view+json"]'));
  out.widget_views = views.length;
  out.widget_state = document.querySelectorAll('script[type="application/vnd.jupyter.widget-state+json"]').length;
  out.widgets_unrendered = views.filter(s => {
    const area = s.parentElement && s.parentElement.querySelector('.widget-subarea .jupyter-widgets');
    if (!area) return true;
    const r = area.getBoundingClientRect();
    return !(r.width > 0 && r.height > 0);
  }).map(s => s.textContent.slice(0, 120));
  out.figures_without_image = Array.from(document.querySelectorAll('figure')).filter(f =>
    !Array.from(f.querySelectorAll('img')).some(i => i.complete && i.naturalWidth > 0)
  ).map(f => (f.id || '(no id)') + ': ' + (f.textContent || '').trim().slice(0, 60));
  out.paper_figures = Array.from(document.querySelectorAll('[id^="fig-paper-"]')).map(f => {
    const img = f.querySelector('img');
    return {id: f.id, image: !!(img && img.complete && img.naturalWidth > 0)};
  });
  out.whatifs = document.querySelectorAll('.pptc-whatif').length;
  out.downloads = Array.from(document.querySelectorAll('a[href*="_sources/"]')).map(a => a.getAttribute('href'));
  return out;
}
"""

_WHATIF_STATE_JS = r"""
(k) => {
  const w = document.querySelectorAll('.pptc-whatif')[k];
  const visible = el => { const r = el.getBoundingClientRect(); return r.width > 0 && r.height > 0; };
  const labels = Array.from(w.querySelectorAll('.pptc-whatif-label')).filter(visible).map(l => l.textContent.trim());
  const imgs = Array.from(w.querySelectorAll('img')).filter(visible).map(i => i.src.slice(-64));
  const sliders = Array.from(w.querySelectorAll('.pptc-whatif-slider')).map(s => {
    const d = s.querySelector('.widget-readout'), l = s.querySelector('.widget-label');
    return {label: l ? l.textContent.trim() : '', readout: d ? d.textContent.trim() : ''};
  });
  return {labels, imgs, sliders};
}
"""


def _move_sliders(page, k, rep: PageReport, max_steps: int = 60):
    """Move every slider of what-if ``k`` through its positions; record failures in ``rep``."""
    loc = page.locator(".pptc-whatif").nth(k)
    sliders = loc.locator(".pptc-whatif-slider")
    n_sl = sliders.count()
    if n_sl == 0:
        rep.failures.append(f"what-if {k}: no slider (class pptc-whatif-slider)")
        return 0
    moves = 0
    for s in range(n_sl):
        handle = sliders.nth(s).locator(".noUi-handle").first
        if handle.count() == 0:
            rep.failures.append(f"what-if {k}, slider {s}: no slider handle rendered")
            continue
        handle.focus()
        page.keyboard.press("Home")
        page.wait_for_timeout(80)
        seen = []
        for _ in range(max_steps):
            st = page.evaluate(_WHATIF_STATE_JS, k)
            readout = st["sliders"][s]["readout"]
            label = " | ".join(st["labels"])
            img = tuple(st["imgs"])
            if seen and seen[-1][0] == readout:
                break  # the end of the slider
            if not st["labels"]:
                rep.failures.append(f"what-if {k}, slider {s} at {readout!r}: no visible label (class pptc-whatif-label)")
            elif readout not in label:
                rep.failures.append(f"what-if {k}, slider {s} at {readout!r}: the shown label does not name the "
                                    f"slider's value: {label[:160]!r}")
            if seen and (label == seen[-1][1] or img == seen[-1][2]):
                rep.failures.append(f"what-if {k}, slider {s}: moving from {seen[-1][0]!r} to {readout!r} did not "
                                    f"change the shown {'label' if label == seen[-1][1] else 'image'}")
            seen.append((readout, label, img))
            moves += 1
            handle.focus()
            page.keyboard.press("ArrowRight")
            page.wait_for_timeout(60)
        if len(seen) < 2:
            rep.failures.append(f"what-if {k}, slider {s}: the slider did not move (positions seen: {len(seen)})")
        page.keyboard.press("Home")
        page.wait_for_timeout(60)
    return moves


def check_page(browser, base: str, rel: str, shots: Path | None = None, settle_ms: int = 400,
               timeout_ms: int = 20_000, root: Path = Path(".")) -> PageReport:
    """Open one page and run every check on it."""
    rep = PageReport(rel)
    start = time.perf_counter()
    ctx = browser.new_context(viewport={"width": 1280, "height": 900})
    page = ctx.new_page()
    errors, external, failed = [], [], []
    page.on("console", lambda m: errors.append(f"console {m.type}: {m.text[:300]}") if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"page error: {str(e)[:300]}"))

    def route(r):
        url = r.request.url
        if url.startswith(base):
            r.continue_()
        else:
            external.append(url)
            r.abort()

    page.route("**/*", route)
    page.on("response", lambda r: failed.append(f"{r.status} {r.url}") if r.status >= 400 and r.url.startswith(base) else None)
    page.on("requestfailed", lambda r: failed.append(f"failed {r.url}: {r.failure}") if r.url.startswith(base) else None)
    try:
        page.goto(base + rel, wait_until="load", timeout=60_000)
        # lazy images load only when scrolled to: make them eager, then wait for them
        page.evaluate("() => document.querySelectorAll('img[loading=lazy]').forEach(i => i.loading = 'eager')")
        has_math = page.evaluate("() => document.querySelectorAll('.math').length > 0")
        if has_math:
            try:
                page.wait_for_function("() => window.MathJax && window.MathJax.startup && window.MathJax.startup.promise",
                                       timeout=timeout_ms)
                page.evaluate("() => MathJax.startup.promise")
            except Exception as exc:  # noqa: BLE001 - reported as a failure below
                rep.failures.append(f"MathJax did not start: {str(exc).splitlines()[0]}")
        page.wait_for_function("() => Array.from(document.images).every(i => i.complete)", timeout=timeout_ms)
        page.wait_for_timeout(settle_ms)
        st = page.evaluate(_PAGE_STATE_JS)
        rep.counts = {k: (v if isinstance(v, int) else len(v)) for k, v in st.items()}
        if rel.startswith("book/"):  # every page of the book offers its source (.ipynb or .md) for download
            srcs = [d for d in st["downloads"] if (root / Path(rel).parent / d.split("#")[0]).is_file()]
            if not srcs:
                rep.failures.append(f"no download button for the page's source (links: {st['downloads'][:3]})")
        for m in st["math_untypeset"]:
            rep.failures.append(f"equation not typeset: {m!r}")
        for m in st["math_errors"]:
            rep.failures.append(f"TeX error: {m!r}")
        for m in st["raw_tex"]:
            rep.failures.append(f"raw TeX in the text: {m!r}")
        for m in st["images_broken"]:
            rep.failures.append(f"image did not load: {m}")
        for m in st["figures_without_image"]:
            rep.failures.append(f"figure without a loaded image: {m}")
        for m in st["widgets_unrendered"]:
            rep.failures.append(f"widget not rendered: {m}")
        if st["widget_views"] and not st["widget_state"]:
            rep.failures.append("widget views without saved widget state")
        rep.counts["paper_figure_ids"] = [f["id"] for f in st["paper_figures"]]
        for f in st["paper_figures"]:
            if not f["image"]:
                rep.failures.append(f"paper figure {f['id']} has no loaded image")
        moves = 0
        for k in range(st["whatifs"]):
            moves += _move_sliders(page, k, rep)
        rep.counts["slider_moves"] = moves
        if shots is not None:
            shots.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(shots / (rel.replace("/", "__") + ".png")), full_page=True)
    except Exception as exc:  # noqa: BLE001 - any failure to load or evaluate is a failure of the page
        rep.failures.append(f"could not check the page: {type(exc).__name__}: {str(exc).splitlines()[0]}")
    finally:
        ctx.close()
    rep.failures[:0] = errors + [f"request leaving the machine (aborted): {u}" for u in external] + \
        [f"local request failed: {f}" for f in failed]
    rep.seconds = time.perf_counter() - start
    return rep


_REFRESH = re.compile(r'<meta[^>]+http-equiv="refresh"[^>]+url=([^"]+)"', re.I)


def _redirect_target(root: Path, rel: str):
    """The page a meta-refresh page (Jupyter Book's index.html) points to, or None."""
    m = _REFRESH.search((root / rel).read_text(errors="replace")[:2000])
    return (Path(rel).parent / m.group(1).strip()).as_posix() if m else None


def check_site(root, shots=None, require_figures=PAPER_FIGURES, only=None, timeout_ms: int = 20_000) -> dict:
    """Check every page of the site at ``root``; returns the report (``ok``, ``pages``, ``failures``)."""
    from playwright.sync_api import sync_playwright

    root = Path(root)
    if not (root / "index.html").exists() and not any(root.glob("*.html")):
        raise SystemExit(f"check_site: no HTML pages in {root} (build the book first)")
    srv, base = serve(root)
    reports = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            try:
                for rel in pages(root):
                    if only and rel not in only:
                        continue
                    target = _redirect_target(root, rel)
                    if target is not None:  # a redirect: its target must exist (and is checked itself)
                        rep = PageReport(rel, counts={"redirect": 1})
                        if not (root / target.split("#")[0]).is_file():
                            rep.failures.append(f"redirects to {target}, which does not exist")
                        reports.append(rep)
                        continue
                    reports.append(check_page(browser, base, rel, Path(shots) if shots else None, timeout_ms=timeout_ms,
                                              root=root))
            finally:
                browser.close()
    finally:
        srv.shutdown()
    site_failures = []
    where = {}
    for r in reports:
        for fid in r.counts.get("paper_figure_ids", []):
            where.setdefault(fid, []).append(r.page)
    for fid in require_figures:
        if fid not in where:
            site_failures.append(f"paper figure {fid} is on no page")
        elif len(where[fid]) > 1:
            site_failures.append(f"paper figure {fid} is on {len(where[fid])} pages: {where[fid]}")
    failures = [f"{r.page}: {f}" for r in reports for f in r.failures] + [f"site: {f}" for f in site_failures]
    return {"ok": not failures, "failures": failures, "figures": where,
            "pages": [{"page": r.page, "failures": r.failures, "counts": r.counts, "seconds": round(r.seconds, 2)}
                      for r in reports]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Check the built book in Chromium, offline (see the module docstring).")
    ap.add_argument("site", nargs="?", default="_build/html")
    ap.add_argument("--report", help="write the full report as JSON here")
    ap.add_argument("--screenshots", help="save a full-page screenshot of every page into this folder")
    ap.add_argument("--no-figures", action="store_true", help="do not require the paper's figures (for small sites)")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    rep = check_site(args.site, args.screenshots, () if args.no_figures else PAPER_FIGURES)
    if args.report:
        Path(args.report).write_text(json.dumps(rep, indent=1))
    tot = {}
    for p in rep["pages"]:
        for k, v in p["counts"].items():
            if isinstance(v, int):
                tot[k] = tot.get(k, 0) + v
    print(f"browser check: {len(rep['pages'])} pages in {time.perf_counter() - start:.1f} s; "
          f"{tot.get('math', 0)} equations, {tot.get('images', 0)} images, {tot.get('widget_views', 0)} widgets, "
          f"{tot.get('slider_moves', 0)} slider positions, {len(rep['figures'])} paper figures")
    for f in rep["failures"]:
        print(f"FAIL {f}")
    print("browser check: " + ("PASSED" if rep["ok"] else f"FAILED with {len(rep['failures'])} failure(s)"))
    return 0 if rep["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
