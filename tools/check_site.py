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
  slider's value; the shown image must change with it;
* a what-if widget whose height changes (by more than 1 px) between the positions of its sliders;
* a table that overflows the space it is shown in, at 1280 px and again at 768 px (the viewport
  resized, not reloaded): its own or any scroll container's (up to the article) ``scrollWidth``
  beyond its ``clientWidth`` + 1, or its edge beyond the article's content box (a table inside the
  theme's full-width cell, ``tag_full-width``, may use that cell's box, within the viewport);
  tables inside a collapsed ``<details>`` are measured opened;
* an image inside the article whose smallest text, as displayed at 1280 px, is below
  :data:`MIN_TEXT_PX` (``--min-text-px``): its record (``pptc.present.legibility``: a PNG's
  ``tEXt`` chunk ``pptc:min_text_px``, read from the image's bytes in the page, or a
  ``pptc-min-text-px-...`` class on the image or its nearest ancestor) times displayed width over
  natural width; an image without a record fails ("no text-size record") unless its record is
  ``none``; images inside a collapsed ``<details>`` are measured opened, each what-if image at
  every slider position; an image with no width even then is counted as not shown;
* a control that changes nothing in the static page: a visible slider (``.widget-slider``,
  ``.noUi-target``, ``input[type=range]``) outside a ``pptc-whatif`` is moved; unless what the
  article shows changes, it must sit inside a ``pptc-needs-jupyter`` element whose visible text
  names the command that opens the page in Jupyter (``jupyter lab``);
* a visible cell output (``<pre>`` of a ``.cell_output``, not inside a collapsed ``<details>`` or a
  sphinx-togglebutton ``.toggle-hidden`` block) longer than :data:`MAX_VISIBLE_LINES` lines.

Light and dark, accessibility, the editions (issue 15), in each colour mode (``--modes``, default light,dark):
light opens as a first visit (nothing stored; the page must show ``data-theme="light"``, the default), dark as the
theme's switch leaves it (localStorage ``mode``/``theme``, :func:`mode_script`); the first mode gets every check
above, the second those the mode can change. In both, a failure is:

* a page that shows another ``data-theme`` than the mode it was opened in;
* an axe-core violation (axe injected by Playwright from ``tools/js/vendor/axe.min.js``, never served with the
  book) of impact serious or critical; moderate and minor ones are counted (``axe_<mode>_<impact>``), and every
  violation is in the report (``measures.axe_<mode>``). :data:`AXE_EXCLUDE` excludes an exact selector for a
  rule, with its reason (one today: docutils' bibliography list, see there);
* (dark) an article image whose pixels are more than :data:`TRANSPARENT_MAX` transparent (a transparent figure is
  unreadable on a dark page);
* (light; the same in both; with axe) an article image without a text alternative that says what it shows: no ``alt`` (for a
  widget image, no ``title``), an empty one, a file name, or fewer than three words;
* (``--no-editions`` turns these off) a page without exactly one well-formed build stamp ``p.pptc-stamp`` in its
  footer (common contract: ``Built from commit <code>abc1234</code> (pptc source <code>f8a288d12b9d</code>) on
  2026-12-24``), or a page of the book whose download menu lacks ``../pptc-book.pdf`` or
  ``../pptc-book-reproduction.zip``, or either file missing from the site.

The theme's switch is clicked on ``book/intro.html`` (a first visit) until it shows dark: it must start light, reach
``data-theme="dark"``, store it and change the page's background.

Measured and reported without failing (``--report`` has them all, per page under ``measures``):
the page's length (``scrollHeight``) at 1280 and 768 px, printed as a table in the summary; the
number of tables and the largest overflow at each width; the smallest displayed text per page;
the number of visible cell outputs longer than 15 lines (``long_listings``); the what-ifs' heights.

Usage::

    python tools/check_site.py [SITE_DIR] [--report report.json] [--screenshots DIR]
                               [--only PAGE ...] [--min-text-px PX] [--no-figures]
                               [--modes light,dark] [--no-editions] [--no-axe] [--jobs N]

``--only PAGE`` (repeatable; ``book/claims.html``, ``book/claims`` or ``claims``) checks those pages
alone, without requiring the paper's figures site-wide. Exit code 0 when every check passed, 1
otherwise (each failure printed as ``FAIL page: ...``), 2 on a bad option (an ``--only`` that names
no page, a ``--min-text-px`` that is not positive).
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
WIDTHS = (1280, 768)  # the viewport widths at which tables must fit (the first is the reading width)
MIN_TEXT_PX = 9.0  # the smallest em size of an image's text as displayed, in CSS px
MAX_VISIBLE_LINES = 40  # the longest visible cell output, in lines
LONG_LISTING_LINES = 15  # a visible cell output longer than this is counted as a long listing
_RECORD = "pptc:min_text_px"  # pptc.present.legibility.PNG_KEY (the check does not import the library)
_RECORD_CLASS = "pptc-min-text-px-"  # pptc.present.legibility.DOM_PREFIX


@dataclass
class PageReport:
    page: str
    failures: list = field(default_factory=list)
    counts: dict = field(default_factory=dict)
    measures: dict = field(default_factory=dict)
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
  const r = w.getBoundingClientRect();
  return {labels, imgs, sliders, height: r.height, complete: Array.from(w.querySelectorAll('img')).filter(visible).every(i => i.complete && i.naturalWidth > 0)};
}
"""


# Shared by the layout measurements below: the article (the theme's content column), whether an element is
# shown (not inside a collapsed <details> or toggle, rendered, of non-zero size), an element's content box.
_PRELUDE = r"""
  const ART = document.querySelector('article.bd-article') || document.querySelector('article') ||
              document.querySelector('main') || document.querySelector('.document') || document.body;
  const collapsed = el => {
    for (let d = el.closest('details'); d; d = d.parentElement ? d.parentElement.closest('details') : null) {
      if (!d.open) { const s = d.querySelector(':scope > summary'); if (!(s && s.contains(el))) return true; }
    }
    return !!el.closest('.toggle-hidden');
  };
  const shown = el => {
    if (collapsed(el)) return false;
    if (el.checkVisibility && !el.checkVisibility({checkVisibilityCSS: true})) return false;
    const r = el.getBoundingClientRect();
    return r.width > 0 && r.height > 0;
  };
  const contentBox = el => {
    const r = el.getBoundingClientRect(), c = getComputedStyle(el);
    return {left: r.left + parseFloat(c.borderLeftWidth) + parseFloat(c.paddingLeft),
            right: r.right - parseFloat(c.borderRightWidth) - parseFloat(c.paddingRight)};
  };
  const text = (el, n) => (el ? (el.textContent || '') : '').replace(/\s+/g, ' ').trim().slice(0, n);
  const WHATIFS = Array.from(document.querySelectorAll('.pptc-whatif'));
"""


def _js(body: str, args: str = "()", run: str = "") -> str:
    return f"{run}{args} => {{{_PRELUDE}{body}}}"


# The page as the reader first sees it: its length, its visible long cell outputs, its controls.
_LAYOUT_JS = _js(r"""
  const out = {height: document.documentElement.scrollHeight};
  out.listings = Array.from(ART.querySelectorAll('.cell_output pre, .output pre')).filter(shown).map(p => {
    const lines = p.textContent.replace(/\n+$/, '').split('\n');
    return {lines: lines.length, first: lines[0].trim().slice(0, 100)};
  }).filter(x => x.lines > LONG);
  let cs = Array.from(document.querySelectorAll('.widget-slider, .noUi-target, input[type=range]'));
  cs = cs.filter(e => !cs.some(o => o !== e && o.contains(e)));
  out.controls = cs.filter(shown).map((e, k) => {
    e.setAttribute('data-pptc-control', String(k));
    const m = e.closest('.pptc-needs-jupyter'), lab = e.querySelector('.widget-label');
    return {id: String(k), whatif: !!e.closest('.pptc-whatif'), marked: !!m,
            names_command: !!m && /jupyter\s+lab/i.test(m.innerText),
            name: text(lab, 40) || e.getAttribute('aria-label') || e.getAttribute('name') || e.id || ('slider ' + (k + 1))};
  });
  return out;
""", "(LONG)")

# Every table of the article, measured against the space it is shown in (see the module docstring).
_TABLES_JS = _js(r"""
  const vw = document.documentElement.clientWidth;
  return Array.from(ART.querySelectorAll('table')).map((t, k) => {
    const cap = t.querySelector('caption');
    const o = {k, id: t.id || '', caption: text(cap, 60),
               heads: Array.from(t.querySelectorAll('th')).slice(0, 3).map(h => text(h, 30)),
               start: text(t, 40), shown: shown(t), over: 0, how: ''};
    if (!o.shown) return o;
    const full = t.closest('.tag_full-width, .tag_full_width, .full-width, .full_width');
    const space = (full && ART.contains(full)) ? full : ART;
    const box = contentBox(space);
    box.right = Math.min(box.right, vw); box.left = Math.max(box.left, 0);
    let raw = 0;  // the largest overflow so far; a later reason must exceed it by 1 px (sub-px edges)
    const note = (d, how) => { if (d > 1 && d > raw + 1) { raw = d; o.over = Math.round(d); o.how = how; } };
    for (let e = t; e && e !== space; e = e.parentElement) {
      if (e !== t && !/(auto|scroll|hidden|clip)/.test(getComputedStyle(e).overflowX)) continue;
      note(e.scrollWidth - e.clientWidth, e === t ? 'its content is wider than the table'
           : 'it is wider than its scroll box (' + e.tagName.toLowerCase() + '.' + String(e.className).split(' ')[0] + ')');
    }
    const r = t.getBoundingClientRect();
    const what = full ? 'the full-width cell' : 'the article';
    note(r.right - box.right, 'its right edge is beyond ' + what);
    note(box.left - r.left, 'its left edge is before ' + what);
    o.width = Math.round(r.width); o.space = Math.round(box.right - box.left); o.full_width = !!full;
    return o;
  });
""", "()")

# Every image of the article (or of what-if ``scope``): its text-size record and its displayed width.
_IMAGES_JS = _js(r"""
  const KEY = '%s', PREFIX = '%s';
  const cache = window.__pptcPngRecords = window.__pptcPngRecords || {};
  const latin = new TextDecoder('latin1'), utf8 = new TextDecoder('utf-8');
  const inflate = b => new Response(new Blob([b]).stream().pipeThrough(new DecompressionStream('deflate'))).text();
  async function pngRecord(src) {  // the tEXt/zTXt/iTXt chunk KEY of the PNG at src; null when none (or not a PNG)
    if (src in cache) return cache[src];
    let val = null;
    try {
      const buf = new Uint8Array(await (await fetch(src)).arrayBuffer());
      if ([137, 80, 78, 71, 13, 10, 26, 10].every((b, j) => buf[j] === b)) {
        const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
        for (let pos = 8; pos + 8 <= buf.length; ) {
          const len = dv.getUint32(pos), type = latin.decode(buf.subarray(pos + 4, pos + 8));
          const body = buf.subarray(pos + 8, pos + 8 + len);
          if (type === 'IEND') break;
          if (type === 'tEXt' || type === 'zTXt' || type === 'iTXt') {
            const z = body.indexOf(0);
            if ((type === 'iTXt' ? utf8 : latin).decode(body.subarray(0, z)) === KEY) {
              if (type === 'tEXt') val = latin.decode(body.subarray(z + 1));
              else if (type === 'zTXt') val = await inflate(body.subarray(z + 2));
              else {
                const lang = body.indexOf(0, z + 3), tkey = body.indexOf(0, lang + 1), t = body.subarray(tkey + 1);
                val = body[z + 1] ? await inflate(t) : utf8.decode(t);
              }
              break;
            }
          }
          pos += 12 + len;
        }
      }
    } catch (e) { val = null; }
    cache[src] = val;
    return val;
  }
  const root = scope === null ? ART : WHATIFS[scope];
  const out = [];
  for (const i of Array.from(root.querySelectorAll('img'))) {
    const fig = i.closest('figure'), w = i.closest('.pptc-whatif');
    const o = {src: i.currentSrc || i.src || '', natural: i.naturalWidth, shown: 0, record: null, source: '',
               figure: fig ? fig.id : '', caption: fig ? text(fig.querySelector('figcaption'), 50) : '',
               whatif: w ? WHATIFS.indexOf(w) : -1, label: ''};
    if (w) o.label = Array.from(w.querySelectorAll('.pptc-whatif-label')).filter(shown).map(l => text(l, 60)).join(' | ');
    if (!shown(i) || !i.naturalWidth) { out.push(o); continue; }
    o.shown = i.getBoundingClientRect().width;
    for (let e = i; e && o.record === null; e = e.parentElement) {
      const c = Array.from(e.classList || []).find(c => c.startsWith(PREFIX));
      if (c) { o.record = c.slice(PREFIX.length).replace('_', '.'); o.source = 'class'; }
    }
    if (o.record === null) { o.record = await pngRecord(o.src); o.source = o.record === null ? '' : 'png'; }
    out.push(o);
  }
  return out;
""" % (_RECORD, _RECORD_CLASS), "async (scope)")

# What the article shows (visible text and images), leaving out control ``id`` itself.
_SHOWN_JS = _js(r"""
  const c = document.querySelector('[data-pptc-control="' + id + '"]');
  const parts = [];
  const walker = document.createTreeWalker(ART, NodeFilter.SHOW_TEXT);
  while (walker.nextNode()) {
    const n = walker.currentNode, p = n.parentElement;
    if (!p || (c && c.contains(n)) || collapsed(p) || (p.checkVisibility && !p.checkVisibility({checkVisibilityCSS: true}))) continue;
    parts.push(n.textContent);
  }
  const imgs = Array.from(ART.querySelectorAll('img')).filter(i => !(c && c.contains(i)) && shown(i)).map(i => i.src);
  return parts.join('') + '\n' + imgs.join('\n');
""", "(id)")

_OPEN_DETAILS_JS = """() => {
  const ds = Array.from(document.querySelectorAll('details:not([open])'));
  ds.forEach(d => { d.open = true; d.setAttribute('data-pptc-opened', ''); });
  return ds.length;
}"""
_CLOSE_DETAILS_JS = """() => document.querySelectorAll('details[data-pptc-opened]').forEach(d => {
  d.open = false; d.removeAttribute('data-pptc-opened'); })"""
_SETTLE_JS = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


def _settle(page, ms: int = 60):
    """Wait for two animation frames (a layout after a change), then ``ms`` more."""
    page.evaluate(_SETTLE_JS)
    if ms:
        page.wait_for_timeout(ms)


def _whatif_state(page, k, tries: int = 20):
    """The state of what-if ``k`` once its images have loaded (at most ``tries`` waits of 50 ms)."""
    st = page.evaluate(_WHATIF_STATE_JS, k)
    for _ in range(tries):
        if st["complete"]:
            break
        page.wait_for_timeout(50)
        st = page.evaluate(_WHATIF_STATE_JS, k)
    return st


def _move_sliders(page, k, rep: PageReport, images: list | None = None, max_steps: int = 60):
    """Move every slider of what-if ``k`` through its positions; record failures in ``rep``, the what-if's
    height at each position in ``rep.measures["whatif_heights"]``, and (into ``images``) its images as
    shown at each position."""
    loc = page.locator(".pptc-whatif").nth(k)
    sliders = loc.locator(".pptc-whatif-slider")
    n_sl = sliders.count()
    if n_sl == 0:
        rep.failures.append(f"what-if {k}: no slider (class pptc-whatif-slider)")
        return 0
    moves = 0
    heights = []  # (position, height in px)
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
            _settle(page, 0)
            st = _whatif_state(page, k)
            readout = st["sliders"][s]["readout"]
            label = " | ".join(st["labels"])
            img = tuple(st["imgs"])
            if seen and seen[-1][0] == readout:
                break  # the end of the slider
            heights.append((f"slider {s} ({st['sliders'][s]['label'] or '?'}) = {readout}", round(st["height"], 1)))
            if images is not None:
                images.extend(page.evaluate(_IMAGES_JS, k))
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
    rep.measures.setdefault("whatif_heights", {})[str(k)] = heights
    if heights:
        lo, hi = min(heights, key=lambda h: h[1]), max(heights, key=lambda h: h[1])
        if hi[1] - lo[1] > 1:
            rep.failures.append(f"what-if {k}: its height changes while its sliders move: {lo[1]:g} px at {lo[0]}, "
                                f"{hi[1]:g} px at {hi[0]} (by {hi[1] - lo[1]:g} px; a precomputed widget keeps its height)")
            rep.counts["whatif_height_changes"] = rep.counts.get("whatif_height_changes", 0) + 1
    return moves


def _table_name(t: dict) -> str:
    if t["id"]:
        return f"table #{t['id']}"
    if t["caption"]:
        return f"table {t['caption']!r}"
    if any(t["heads"]):
        return f"table {t['k'] + 1} (headers {' | '.join(t['heads'])!r})"
    return f"table {t['k'] + 1} ({t['start']!r})"


def _judge_tables(rep: PageReport, tables: list, width: int):
    """Fail on every table that overflows at viewport ``width``; count them."""
    over = [t for t in tables if t["shown"] and t["over"] > 0]
    for t in over:
        rep.failures.append(f"{_table_name(t)} overflows at {width} px by {t['over']} px: {t['how']} "
                            f"(table {t['width']} px wide, space {t['space']} px)")
    rep.measures[f"tables_{width}"] = tables
    rep.counts["tables"] = len(tables)
    rep.counts[f"tables_not_shown_{width}"] = sum(1 for t in tables if not t["shown"])
    rep.counts[f"tables_overflowing_{width}"] = len(over)
    rep.counts[f"table_overflow_max_{width}"] = max((t["over"] for t in over), default=0)


def _image_name(m: dict) -> str:
    if m["whatif"] >= 0:
        return f"what-if {m['whatif']} image at {m['label'][:80]!r}"
    if m["figure"] or m["caption"]:
        cap = f" ({m['caption'][:40]!r})" if m["caption"] else ""
        return f"figure {m['figure'] or '(no id)'}{cap}"
    src = m["src"]
    if src.startswith(("blob:", "data:")):
        return f"widget image ({src[:5]} URL)"
    return f"image {src.rsplit('/', 1)[-1][-60:]}"


def _judge_images(rep: PageReport, measured: list, min_text_px: float):
    """Judge every image's smallest text as displayed: the record times displayed over natural width. Each
    what-if counts as one image (its worst position), any other image once per source."""
    groups: dict = {}
    for m in measured:
        groups.setdefault(("what-if", m["whatif"]) if m["whatif"] >= 0 else ("src", m["src"]), []).append(m)
    done, unrecorded, not_shown, no_record, text_none = [], [], 0, 0, 0
    for ms in groups.values():
        shown = [m for m in ms if m["shown"] > 0 and m["natural"] > 0]
        if not shown:
            not_shown += 1
            continue
        missing = [m for m in shown if m["record"] is None]
        if missing:
            no_record += 1
            unrecorded.append({"image": _image_name(missing[0]), "shown_width": round(missing[0]["shown"], 1),
                               "natural_width": missing[0]["natural"]})
            rep.failures.append(f"image with no text-size record ({_RECORD}): {_image_name(missing[0])}")
            continue
        sizes = []
        for m in shown:
            if m["record"] == "none":
                continue
            try:
                rec = float(m["record"])
            except ValueError:
                rep.failures.append(f"image with an unreadable text-size record {m['record']!r}: {_image_name(m)}")
                continue
            sizes.append((rec * m["shown"] / m["natural"], rec, m))
        if not sizes:
            text_none += 1
            continue
        px, rec, m = min(sizes, key=lambda x: x[0])
        entry = {"image": _image_name(m), "displayed_px": round(px, 2), "record_px": rec,
                 "shown_width": round(m["shown"], 1), "natural_width": m["natural"], "record_from": m["source"]}
        done.append(entry)
        if px < min_text_px:
            rep.failures.append(f"image text too small as displayed: {entry['image']}: smallest text {px:.1f} px "
                                f"(recorded {rec:g} px in an image {m['natural']} px wide shown {m['shown']:.0f} px "
                                f"wide; limit {min_text_px:g} px)")
    rep.measures["images"] = done
    rep.measures["images_without_record"] = unrecorded  # their displayed/natural width, for whoever adds one
    rep.counts["images_measured"] = len(done)
    rep.counts["images_not_shown"] = not_shown
    rep.counts["images_no_record"] = no_record
    rep.counts["images_without_text"] = text_none
    if done:
        worst = min(done, key=lambda e: e["displayed_px"])
        rep.measures["min_text"] = worst
        rep.counts["images_too_small"] = sum(1 for e in done if e["displayed_px"] < min_text_px)


def _judge_listings(rep: PageReport, listings: list):
    rep.measures["long_listings"] = listings
    rep.counts["long_listings"] = len(listings)
    for x in listings:
        if x["lines"] > MAX_VISIBLE_LINES:
            rep.failures.append(f"visible cell output of {x['lines']} lines (more than {MAX_VISIBLE_LINES}; fold it or "
                                f"offer it as a file): {x['first']!r}")


def _check_controls(page, rep: PageReport, controls: list):
    """Every visible slider outside a what-if is moved (right, then left); it must change what the article
    shows, or sit in a ``pptc-needs-jupyter`` element naming the command (``jupyter lab``)."""
    dead = live = marked = 0
    for c in controls:
        if c["whatif"]:
            continue
        if c["marked"] and c["names_command"]:
            marked += 1
            continue
        sel = f'[data-pptc-control="{c["id"]}"]'
        target = page.locator(sel + " .noUi-handle").first
        if target.count() == 0:
            target = page.locator(sel).first
        before = page.evaluate(_SHOWN_JS, c["id"])
        changed = False
        for key in ("ArrowRight", "ArrowLeft"):  # at its right end, the first key moves nothing, the second does
            try:
                target.focus(timeout=2000)
                page.keyboard.press(key)
            except Exception:  # noqa: BLE001 - a control that cannot be focused changes nothing
                break
            _settle(page, 80)
            if page.evaluate(_SHOWN_JS, c["id"]) != before:
                changed = True
                break
        if changed:
            live += 1
            continue
        dead += 1
        why = ("its pptc-needs-jupyter element does not name the command (jupyter lab ...)" if c["marked"] else
               "and it is not marked as needing Jupyter (a pptc-needs-jupyter element naming jupyter lab ...)")
        rep.failures.append(f"control that changes nothing in the static page: slider {c['name']!r} (moved, nothing "
                            f"shown changed; {why})")
    rep.counts["controls"] = len(controls)
    rep.counts["controls_dead"] = dead
    rep.counts["controls_live"] = live
    rep.counts["controls_needing_jupyter"] = marked


# ---- light and dark, accessibility, the editions (issue 15) -------------------------------------------------------
MODES = ("light", "dark")  # the theme's two colour modes; light is the default (_config.yml: default_mode)
AXE_JS = Path(__file__).resolve().parent / "js" / "vendor" / "axe.min.js"  # tools/vendor_js.sh puts it there
AXE_FAILING = ("critical", "serious")  # an axe violation of these impacts fails the page; moderate/minor are counted
AXE_IMPACTS = ("critical", "serious", "moderate", "minor")
# Violations that come from code we do not write and cannot mend by CSS, excluded by exact selector (never by
# rule): {rule id: ((CSS selector the offending element matches via closest(), reason), ...)}. Each exclusion
# is counted in the report (``axe_excluded``), so that an exclusion that no longer matches anything is seen.
AXE_EXCLUDE: dict = {
    # docutils' HTML5 writer (Sphinx 7.4) wraps the bibliography in <div role="list" class="citation-list"> whose
    # children are <div role="doc-biblioentry"> entries, not role="listitem": the markup is the writer's, no CSS
    # can give the entries another role, and each entry is still read as a bibliography entry.
    "aria-required-children": ((".citation-list", "docutils writes the bibliography as role=list of "
                                                  "doc-biblioentry items (not listitem)"),),
    # (pydata-sphinx-theme 0.17 leaves the primary sidebar's first item outside any landmark: axe's "region",
    # moderate, is counted on every page and not excluded, as it does not fail.)
}
TRANSPARENT_MAX = 0.01  # the largest share of an article image's pixels that may be (partly) transparent
EDITIONS = ("pptc-book.pdf", "pptc-book-reproduction.zip")  # at the site's root (common.md: the shared contract)
STAMP = re.compile(r"^Built from commit (?P<commit>[0-9a-f]{7,40})(?P<dirty> \+ uncommitted changes)? "
                   r"\(pptc source (?P<source>[0-9a-f]{12})\) on (?P<date>\d{4}-\d{2}-\d{2})$")
_IMAGE_FILE = re.compile(r"(^|/)[^/\s]+\.(png|jpe?g|gif|svg|webp|avif|bmp)$", re.I)


def mode_script(mode: str) -> str:
    """The init script that opens a page in ``mode`` as the theme's switch leaves it: pydata-sphinx-theme keeps
    the chosen mode in localStorage ``mode`` and the resolved theme in ``theme``, and reads them before the page
    paints (``html[data-mode]``, ``html[data-theme]``)."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    return f"localStorage.setItem('mode', '{mode}'); localStorage.setItem('theme', '{mode}');"


def alt_problem(alt, title, src: str = "") -> str | None:
    """What is wrong with an image's text alternative, or None: an image needs an ``alt`` (or, for a widget's image,
    which has no alt, a ``title``) that says what it shows -- not empty, not a file name or path."""
    text = (alt if alt is not None else title) or ""
    text = text.strip()
    if alt is None and not text:
        return "no alt text (nor a title)"
    if not text:
        return "an empty alt text (the image is not decorative)"
    base = src.split("?")[0].rsplit("/", 1)[-1]
    if _IMAGE_FILE.search(text) or (base and base in text) or "_images/" in text:
        return f"an alt text that is a file name ({text[:80]!r}): say what the image shows"
    if len(text.split()) < 3:
        return f"an alt text of {len(text.split())} word(s) ({text!r}): say what the image shows"
    return None


def background_problem(transparent: float, sampled: int, limit: float = TRANSPARENT_MAX) -> str | None:
    """Whether an image's pixels show a transparent background (``transparent``: the share of ``sampled`` pixels
    with alpha below 250), which is unreadable on a dark page; None when opaque enough."""
    if sampled <= 0:
        return "its pixels could not be read"
    if transparent > limit:
        return (f"a transparent background ({100 * transparent:.1f}% of its pixels, limit {100 * limit:g}%): "
                "unreadable on a dark page; give the figure an opaque face colour")
    return None


def stamp_problem(stamps: list) -> str | None:
    """The build stamp (``<p class="pptc-stamp">`` in the footer, common.md) judged: ``stamps`` is a list of
    ``{"text", "codes", "in_footer"}``, one per stamp on the page; None when there is exactly one, well formed."""
    if not stamps:
        return "no build stamp (p.pptc-stamp in the footer)"
    if len(stamps) > 1:
        return f"{len(stamps)} build stamps (one expected)"
    s = stamps[0]
    text = " ".join(s["text"].split())
    m = STAMP.match(text)
    if not m:
        return f"a build stamp that does not read 'Built from commit ... (pptc source ...) on YYYY-MM-DD': {text[:120]!r}"
    if not s["in_footer"]:
        return "a build stamp outside the page footer"
    if s["codes"][:2] != [m["commit"], m["source"]]:
        return f"a build stamp whose commit and source hash are not in <code> ({s['codes']!r})"
    return None


def editions_problems(links: list, root: Path, rel: str) -> list:
    """What is missing of the editions on page ``rel``: its download menu (``links``: the hrefs in
    ``.dropdown-download-buttons``) must link to each of :data:`EDITIONS` at the site's root, and the file must exist."""
    out = []
    depth = len(Path(rel).parts) - 1
    for name in EDITIONS:
        want = "../" * depth + name
        if not any(h.split("#")[0].split("?")[0] == want for h in links):
            out.append(f"the download menu has no link to {want} (links: {links[:4]})")
        if not (root / name).is_file():
            out.append(f"{name} is not in the site (the link would be dead): " +
                       ("python tools/pdf_edition.py" if name.endswith(".pdf") else "python tools/bundle.py") + " makes it")
    return out


def judge_axe(violations: list, mode: str) -> tuple[list, dict]:
    """(failures, counts) from axe's violations in ``mode``: each ``{"id", "impact", "help", "nodes": [{"target",
    "excluded"}]}``; a node with ``excluded`` (a reason from :data:`AXE_EXCLUDE`) is counted apart; a violation of
    impact in :data:`AXE_FAILING` fails, the others are counted per impact."""
    failures, counts = [], {f"axe_{mode}_{i}": 0 for i in AXE_IMPACTS}
    counts[f"axe_{mode}_excluded"] = 0
    for v in violations:
        if v.get("impact") not in AXE_IMPACTS:
            raise ValueError(f"violations: an axe result of unknown impact {v.get('impact')!r} (rule {v.get('id')!r})")
        nodes = [n for n in v["nodes"] if not n.get("excluded")]
        counts[f"axe_{mode}_excluded"] += len(v["nodes"]) - len(nodes)
        if not nodes:
            continue
        counts[f"axe_{mode}_{v['impact']}"] += len(nodes)
        if v["impact"] in AXE_FAILING:
            where = "; ".join(" ".join(n["target"])[-90:] for n in nodes[:2])
            failures.append(f"axe {v['impact']} in {mode} mode: {v['id']} ({v['help']}) on {len(nodes)} element(s), "
                            f"e.g. {where}")
    return failures, counts


# Every image of the article: its text alternative, and the share of (partly) transparent pixels among up to
# 200 x 200 samples (a figure's own background: the theme paints some images' boxes, not what an image
# downloaded or printed shows), and the page's build stamp and download menu.
_MODE_STATE_JS = _js(r"""
  const imgs = Array.from(ART.querySelectorAll('img')).map(i => {
    const o = {src: (i.getAttribute('src') || '').slice(-120), alt: i.getAttribute('alt'), title: i.getAttribute('title'),
               role: i.getAttribute('role') || '', hidden: i.getAttribute('aria-hidden') === 'true', transparent: 0, sampled: 0};
    if (!(i.complete && i.naturalWidth)) return o;
    const w = Math.min(i.naturalWidth, 200), h = Math.max(1, Math.round(i.naturalHeight * w / i.naturalWidth));
    const c = document.createElement('canvas'); c.width = w; c.height = h;
    const g = c.getContext('2d');
    try { g.drawImage(i, 0, 0, w, h); const d = g.getImageData(0, 0, w, h).data; let t = 0;
          for (let k = 3; k < d.length; k += 4) if (d[k] < 250) t++;
          o.transparent = t / (w * h); o.sampled = w * h; } catch (e) { o.error = String(e); }
    return o;
  });
  const stamps = Array.from(document.querySelectorAll('p.pptc-stamp')).map(p => ({
    text: p.textContent, codes: Array.from(p.querySelectorAll('code')).map(c => c.textContent.trim()),
    in_footer: !!p.closest('footer')}));
  const links = Array.from(document.querySelectorAll('.dropdown-download-buttons a[href]')).map(a => a.getAttribute('href'));
  const de = document.documentElement;
  return {imgs, stamps, links, theme: de.dataset.theme || '', mode: de.dataset.mode || '',
          background: getComputedStyle(document.body).backgroundColor};
""")

_AXE_RUN_JS = r"""
async (exclude) => {
  // preload off: axe's CSSOM preload re-fetches the theme's @import (basic.css) against the site root (a 404)
  const r = await axe.run(document, {resultTypes: ['violations'], preload: false});
  return r.violations.map(v => ({id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.map(n => {
    let el = null;
    try { el = document.querySelector(n.target[0]); } catch (e) { el = null; }
    const ex = (exclude[v.id] || []).find(([sel, why]) => el && el.closest(sel));
    return {target: n.target, excluded: ex ? ex[1] : '', summary: (n.failureSummary || '').slice(0, 300)};
  })}));
}
"""


def check_mode(page, rep: PageReport, mode: str, root: Path, editions: bool, axe: bool, themed: bool = True) -> None:
    """The checks that depend on the colour mode (``page`` open in ``mode``): the theme's mode as set (``themed``:
    when more than one mode is checked), every article image's background, the build stamp and the editions' links
    (``editions``), and the accessibility audit (``axe``: axe-core and every article image's alt text)."""
    st = page.evaluate(_MODE_STATE_JS)
    rep.counts[f"theme_{mode}"] = st["theme"]
    if themed and st["theme"] != mode:
        rep.failures.append(f"opened in {mode} mode, the page shows data-theme={st['theme']!r}")
    if mode == MODES[0]:  # alt texts, stamp and links do not change with the mode: judged once
        bad_alt = 0
        for im in (st["imgs"] if axe else []):
            if im["hidden"] or im["role"] in ("presentation", "none"):
                continue
            why = alt_problem(im["alt"], im["title"], im["src"])
            if why:
                bad_alt += 1
                rep.failures.append(f"image with {why}: {im['src'][-60:]}")
        rep.counts["images_bad_alt"] = bad_alt
        if editions:
            why = stamp_problem(st["stamps"])
            if why:
                rep.failures.append(why)
            if rep.page.startswith("book/"):
                rep.failures.extend(editions_problems(st["links"], root, rep.page))
    else:
        transparent = 0
        for im in st["imgs"]:
            why = background_problem(im["transparent"], im["sampled"])
            if why:
                transparent += 1
                rep.failures.append(f"image with {why} ({mode} mode): {im['src'][-60:]}")
        rep.counts["images_transparent"] = transparent
        rep.measures["images_transparent_share"] = [round(im["transparent"], 4) for im in st["imgs"]]
    if axe:
        t0 = time.perf_counter()
        page.add_script_tag(path=str(AXE_JS))
        exclude = {rule: [list(e) for e in sels] for rule, sels in AXE_EXCLUDE.items()}
        violations = page.evaluate(_AXE_RUN_JS, exclude)
        fails, counts = judge_axe(violations, mode)
        rep.failures.extend(fails)
        rep.counts.update(counts)
        rep.measures[f"axe_{mode}"] = [{"id": v["id"], "impact": v["impact"], "help": v["help"],
                                        "nodes": v["nodes"][:20], "count": len(v["nodes"])} for v in violations]
        rep.measures[f"axe_{mode}_seconds"] = round(time.perf_counter() - t0, 2)


_SWITCH_JS = r"""
async () => {
  const de = document.documentElement, seen = [[de.dataset.mode, de.dataset.theme]];
  for (let k = 0; k < 3 && de.dataset.theme !== 'dark'; k++) {
    const b = Array.from(document.querySelectorAll('.theme-switch-button')).find(b => b.offsetParent !== null)
              || document.querySelector('.theme-switch-button');
    if (!b) break;
    b.click();
    await new Promise(r => setTimeout(r, 50));
    seen.push([de.dataset.mode, de.dataset.theme]);
  }
  return {seen, stored: [localStorage.getItem('mode'), localStorage.getItem('theme')],
          background: getComputedStyle(document.body).backgroundColor};
}
"""


def judge_switch(first: dict, after: dict) -> list:
    """Failures of the theme switch: ``first`` is a first visit's ``{"mode", "theme"}`` (light expected: the default),
    ``after`` what clicking the switch gave (``seen``: the (mode, theme) after each click, ``stored``,
    ``background``, and ``background_before``)."""
    out = []
    if (first.get("mode"), first.get("theme")) != ("light", "light"):
        out.append(f"a first visit shows mode={first.get('mode')!r} theme={first.get('theme')!r}, not light (the default)")
    seen = after.get("seen", [])
    if not seen or seen[-1][1] != "dark":
        out.append(f"clicking the theme switch never reached the dark theme (mode, theme after each click: {seen})")
    elif after.get("stored") != ["dark", "dark"]:
        out.append(f"the switch set the dark theme but stored {after.get('stored')!r} (a reload would lose it)")
    elif after.get("background") == after.get("background_before"):
        out.append(f"the switch set data-theme=dark but the page background stayed {after.get('background')!r}")
    return out


def check_switch(browser, base: str, rel: str) -> dict:
    """Open ``rel`` as a first visit (no stored mode) and click the theme's switch until it shows dark."""
    ctx = browser.new_context(viewport={"width": WIDTHS[0], "height": 900})
    try:
        page = ctx.new_page()
        page.route("**/*", lambda r: r.continue_() if r.request.url.startswith(base) else r.abort())
        page.goto(base + rel, wait_until="load", timeout=60_000)
        first = page.evaluate("() => ({mode: document.documentElement.dataset.mode, theme: document.documentElement."
                              "dataset.theme, background: getComputedStyle(document.body).backgroundColor})")
        after = page.evaluate(_SWITCH_JS)
        after["background_before"] = first["background"]
        return {"page": rel, "first": first, "after": after, "failures": judge_switch(first, after)}
    finally:
        ctx.close()


# what the page script finds, each item one failure: (its key in the page state, the failure's text)
_PAGE_PROBLEMS = (
    ("math_untypeset", lambda m: f"equation not typeset: {m!r}"),
    ("math_errors", lambda m: f"TeX error: {m!r}"),
    ("raw_tex", lambda m: f"raw TeX in the text: {m!r}"),
    ("images_broken", lambda m: f"image did not load: {m}"),
    ("figures_without_image", lambda m: f"figure without a loaded image: {m}"),
    ("widgets_unrendered", lambda m: f"widget not rendered: {m}"),
)


def check_page(browser, base: str, rel: str, shots: Path | None = None, settle_ms: int = 400,
               timeout_ms: int = 20_000, root: Path = Path("."), min_text_px: float = MIN_TEXT_PX,
               mode: str = MODES[0], full: bool = True, editions: bool = True, axe: bool = True,
               themed: bool = True) -> PageReport:
    """Open one page in colour ``mode`` and run every check on it (``full``) or, for a second mode, those that
    can change with the mode: what loads and logs, the theme, the images' backgrounds and axe (:func:`check_mode`).
    The first mode (light) opens as a first visit does, with nothing stored; another as the theme's switch
    leaves it (:func:`mode_script`)."""
    rep = PageReport(rel)
    start = time.perf_counter()
    ctx = browser.new_context(viewport={"width": WIDTHS[0], "height": 900})
    if mode != MODES[0]:
        ctx.add_init_script(mode_script(mode))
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
        if not full:  # a second colour mode: what loads, and what the mode can change
            for m in st["images_broken"]:
                rep.failures.append(f"image did not load: {m}")
            for m in st["widgets_unrendered"]:
                rep.failures.append(f"widget not rendered: {m}")
            check_mode(page, rep, mode, root, editions, axe, themed)
            if shots is not None:
                shots.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(shots / (rel.replace("/", "__") + f".{mode}.png")), full_page=True)
        else:  # the first mode: every check
            rep.counts = {k: (v if isinstance(v, int) else len(v)) for k, v in st.items()}
            if rel.startswith("book/"):  # every page of the book offers its source (.ipynb or .md) for download
                srcs = [d for d in st["downloads"] if (root / Path(rel).parent / d.split("#")[0]).is_file()]
                if not srcs:
                    rep.failures.append(f"no download button for the page's source (links: {st['downloads'][:3]})")
            for key, say in _PAGE_PROBLEMS:
                rep.failures += [say(m) for m in st[key]]
            if st["widget_views"] and not st["widget_state"]:
                rep.failures.append("widget views without saved widget state")
            rep.counts["paper_figure_ids"] = [f["id"] for f in st["paper_figures"]]
            for f in st["paper_figures"]:
                if not f["image"]:
                    rep.failures.append(f"paper figure {f['id']} has no loaded image")
            check_mode(page, rep, mode, root, editions, axe, themed)
            # the page as the reader first sees it (folds closed): its length, long outputs, controls
            lay = page.evaluate(_LAYOUT_JS, LONG_LISTING_LINES)
            heights = {WIDTHS[0]: lay["height"]}
            _judge_listings(rep, lay["listings"])
            if shots is not None:
                shots.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(shots / (rel.replace("/", "__") + ".png")), full_page=True)
            # then every fold opened, as a reader may: tables and images measured where they would be shown
            if page.evaluate(_OPEN_DETAILS_JS):
                _settle(page, 100)
                page.wait_for_function("() => Array.from(document.images).every(i => i.complete)", timeout=timeout_ms)
            _judge_tables(rep, page.evaluate(_TABLES_JS), WIDTHS[0])
            images = page.evaluate(_IMAGES_JS, None)
            moves = 0
            for k in range(st["whatifs"]):
                moves += _move_sliders(page, k, rep, images)
            rep.counts["slider_moves"] = moves
            _judge_images(rep, images, min_text_px)
            _check_controls(page, rep, lay["controls"])
            for width in WIDTHS[1:]:  # the same page resized (not reloaded): its length, then its tables
                page.evaluate(_CLOSE_DETAILS_JS)
                page.set_viewport_size({"width": width, "height": 900})
                _settle(page, 250)
                heights[width] = page.evaluate("() => document.documentElement.scrollHeight")
                page.evaluate(_OPEN_DETAILS_JS)
                _settle(page, 100)
                _judge_tables(rep, page.evaluate(_TABLES_JS), width)
            rep.measures["height"] = {str(w): h for w, h in heights.items()}
            for w, h in heights.items():
                rep.counts[f"height_{w}"] = h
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


def _matches(rel: str, want: str) -> bool:
    """Whether page ``rel`` (``book/claims.html``) is the page ``want`` names: ``book/claims.html``,
    ``book/claims``, ``claims.html`` or ``claims``."""
    want = want.strip().lstrip("./")
    stem = rel[:-5] if rel.endswith(".html") else rel
    return want in (rel, stem) or want in (rel.rsplit("/", 1)[-1], stem.rsplit("/", 1)[-1])


def _check_in_modes(browser, base: str, rel: str, *, root: Path, shots, timeout_ms, min_text_px, modes, editions,
                    axe) -> PageReport:
    """Check one page in each of ``modes`` (the first gets every check, the others :func:`check_mode`'s), merged
    into one report; a redirect page only has its target checked for existence."""
    target = _redirect_target(root, rel)
    if target is not None:  # a redirect: its target must exist (and is checked itself)
        rep = PageReport(rel, counts={"redirect": 1})
        if not (root / target.split("#")[0]).is_file():
            rep.failures.append(f"redirects to {target}, which does not exist")
        return rep
    rep = check_page(browser, base, rel, shots, timeout_ms=timeout_ms, root=root, min_text_px=min_text_px,
                     mode=modes[0], editions=editions, axe=axe, themed=len(modes) > 1)
    for mode in modes[1:]:  # the same page in the other mode(s), merged into its report
        other = check_page(browser, base, rel, shots, timeout_ms=timeout_ms, root=root, min_text_px=min_text_px,
                           mode=mode, full=False, editions=editions, axe=axe, themed=True)
        rep.failures += [f if f"in {mode} mode" in f else f"({mode} mode) {f}" for f in other.failures]
        rep.counts.update({k: v for k, v in other.counts.items() if k not in rep.counts})
        rep.measures.update(other.measures)
        rep.measures[f"seconds_{mode}"] = round(other.seconds, 2)
        rep.seconds += other.seconds
    return rep


def _check_pages(todo: list, check, base: str, jobs: int) -> list:
    """``check(browser, base, rel)`` for every page of ``todo``, in page order, by ``jobs`` browsers side by side:
    each thread has its own Playwright and Chromium (Playwright's sync API is per thread) and takes the next page
    from a shared queue, so a long page (the what-ifs, moving every slider) does not hold the others back. An
    exception in a thread is raised here, after the others have stopped."""
    import queue

    from playwright.sync_api import sync_playwright

    tasks: queue.Queue = queue.Queue()
    for k, rel in enumerate(todo):
        tasks.put((k, rel))
    done: dict = {}
    errors: list = []

    def worker():
        try:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
                try:
                    while not errors:
                        try:
                            k, rel = tasks.get_nowait()
                        except queue.Empty:
                            return
                        done[k] = check(browser, base, rel)
                finally:
                    browser.close()
        except BaseException as exc:  # noqa: BLE001 -- re-raised in the caller's thread
            errors.append(exc)

    threads = [threading.Thread(target=worker, daemon=True) for _ in range(max(1, min(jobs, len(todo))))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return [done[k] for k in sorted(done)]


def default_jobs() -> int:
    """Browsers side by side: one per core, at most 2 (each Chromium takes about a core while it lays out)."""
    import os

    return max(1, min(2, os.cpu_count() or 1))


def check_site(root, shots=None, require_figures=PAPER_FIGURES, only=None, timeout_ms: int = 20_000,
               min_text_px: float = MIN_TEXT_PX, modes=MODES, editions: bool = True, axe: bool = True,
               switch_page: str | None = "book/intro.html", jobs: int | None = None) -> dict:
    """Check every page of the site at ``root`` (or only the pages ``only`` names, see :func:`_matches`) in each of
    ``modes`` (the first gets every check, the others :func:`check_mode`'s); with ``editions``, each page's build
    stamp and its download links to the PDF and the bundle; with ``axe``, the accessibility audit; the theme's
    switch is clicked on ``switch_page`` (when it is checked); ``jobs`` browsers check pages side by side (default
    :func:`default_jobs`); returns the report (``ok``, ``pages``, ``failures``,
    ``figures``, ``switch``).

    Raises
    ------
    ValueError
        When ``min_text_px`` is not a positive number, a name in ``only`` matches no page, or ``modes`` is not a
        sequence of :data:`MODES` starting with light.
    """
    from playwright.sync_api import sync_playwright

    if not (isinstance(min_text_px, (int, float)) and min_text_px > 0):
        raise ValueError(f"min_text_px must be a positive number of px, got {min_text_px!r}")
    modes = tuple(modes)
    if not modes or modes[0] != MODES[0] or any(m not in MODES for m in modes) or len(set(modes)) != len(modes):
        raise ValueError(f"modes must be distinct modes of {MODES} starting with {MODES[0]!r}, got {modes!r}")
    jobs = default_jobs() if jobs is None else jobs
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be a positive number of browsers, got {jobs!r}")
    if axe and not AXE_JS.is_file():
        raise SystemExit(f"check_site: {AXE_JS} is missing: run bash tools/vendor_js.sh (it vendors axe-core)")
    root = Path(root)
    if not (root / "index.html").exists() and not any(root.glob("*.html")):
        raise SystemExit(f"check_site: no HTML pages in {root} (build the book first)")
    if only:
        unknown = [o for o in only if not any(_matches(rel, o) for rel in pages(root))]
        if unknown:
            raise ValueError(f"only: no page of {root} is named {unknown[0]!r}")
    todo = [rel for rel in pages(root) if not only or any(_matches(rel, o) for o in only)]
    check = functools.partial(_check_in_modes, root=root, shots=Path(shots) if shots else None, timeout_ms=timeout_ms,
                              min_text_px=min_text_px, modes=modes, editions=editions, axe=axe)
    srv, base = serve(root)
    switch = None
    try:
        reports = _check_pages(todo, check, base, jobs)
        if switch_page and "dark" in modes and any(r.page == switch_page for r in reports):
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
                try:
                    switch = check_switch(browser, base, switch_page)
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
    if switch is not None:
        site_failures += [f"theme switch on {switch['page']}: {f}" for f in switch["failures"]]
    failures = [f"{r.page}: {f}" for r in reports for f in r.failures] + [f"site: {f}" for f in site_failures]
    return {"ok": not failures, "failures": failures, "figures": where, "min_text_px": min_text_px,
            "modes": list(modes), "editions": editions, "axe": axe, "switch": switch,
            "axe_exclusions": {k: [list(e) for e in v] for k, v in AXE_EXCLUDE.items()},
            "max_visible_lines": MAX_VISIBLE_LINES, "widths": list(WIDTHS),
            "pages": [{"page": r.page, "failures": r.failures, "counts": r.counts, "measures": r.measures,
                       "seconds": round(r.seconds, 2)} for r in reports]}


def _summary(rep: dict) -> list[str]:
    """The new measurements: the largest table overflow, the smallest displayed text, dead controls, and a
    table of every page's length at each width."""
    pg = [p for p in rep["pages"] if "height_%d" % WIDTHS[0] in p["counts"]]
    overs = [(p["counts"].get(f"table_overflow_max_{w}", 0), w, p["page"]) for p in pg for w in WIDTHS]
    worst_over = max(overs, default=(0, WIDTHS[0], "-"))
    texts = [(p["measures"]["min_text"]["displayed_px"], p["page"], p["measures"]["min_text"]["image"])
             for p in pg if "min_text" in p["measures"]]
    worst_text = min(texts, default=None)
    tot = lambda k: sum(p["counts"].get(k, 0) for p in pg)  # noqa: E731
    lines = [f"browser check: largest table overflow {worst_over[0]} px"
             + (f" ({worst_over[2]} at {worst_over[1]} px)" if worst_over[0] else "")
             + f"; {sum(tot(f'tables_overflowing_{w}') for w in WIDTHS)} overflowing table(s) over {len(WIDTHS)} widths"
             + "; smallest displayed text " + (f"{worst_text[0]:.1f} px ({worst_text[1]}: {worst_text[2]})"
                                              if worst_text else "n/a")
             + f" (limit {rep['min_text_px']:g} px; {tot('images_too_small')} image(s) below, "
               f"{tot('images_no_record')} without a record, {tot('images_not_shown')} not shown)"
             + f"; {tot('controls_dead')} dead control(s) ({tot('controls_needing_jupyter')} marked as needing "
               f"Jupyter, {tot('controls_live')} live outside the what-ifs)"
             + f"; {tot('whatif_height_changes')} what-if(s) changing height"
             + f"; {tot('long_listings')} visible output(s) over {LONG_LISTING_LINES} lines"]
    modes = rep.get("modes", [MODES[0]])
    if rep.get("axe"):
        for mode in modes:
            lines.append(f"axe ({mode} mode): " + ", ".join(f"{tot(f'axe_{mode}_{i}')} {i}" for i in AXE_IMPACTS)
                         + f" violation(s) (elements; {' and '.join(AXE_FAILING)} fail), "
                         f"{tot(f'axe_{mode}_excluded')} excluded by selector; "
                         f"{sum(p['measures'].get(f'axe_{mode}_seconds', 0) for p in pg):.1f} s")
    if len(modes) > 1:
        lines.append(f"light and dark: {tot('images_bad_alt')} image(s) with an alt text that says nothing; "
                     f"{tot('images_transparent')} image(s) with a transparent background in dark mode; "
                     + "; ".join(f"{m} mode {sum(p['measures'].get(f'seconds_{m}', 0) for p in pg):.1f} s"
                                 for m in modes[1:])
                     + (f"; theme switch: {' -> '.join('/'.join(map(str, x)) for x in rep['switch']['after']['seen'])}"
                        if rep.get("switch") else ""))
    head = f"{'page':<28}" + "".join(f"{str(w) + ' px':>10}" for w in WIDTHS) + \
        f"{'tables':>8}" + "".join(f"{'over@' + str(w):>10}" for w in WIDTHS) + f"{'min text':>10}{'long out':>10}"
    lines.append("page lengths (document scrollHeight, px) and the new measurements:")
    lines.append(head)
    for p in pg:
        c, m = p["counts"], p["measures"]
        lines.append(f"{p['page']:<28}" + "".join(f"{c.get(f'height_{w}', 0):>10}" for w in WIDTHS)
                     + f"{c.get('tables', 0):>8}" + "".join(f"{c.get(f'table_overflow_max_{w}', 0):>10}" for w in WIDTHS)
                     + (f"{m['min_text']['displayed_px']:>10.1f}" if "min_text" in m else f"{'-':>10}")
                     + f"{c.get('long_listings', 0):>10}")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Check the built book in Chromium, offline (see the module docstring).")
    ap.add_argument("site", nargs="?", default="_build/html")
    ap.add_argument("--report", help="write the full report as JSON here")
    ap.add_argument("--screenshots", help="save a full-page screenshot of every page into this folder")
    ap.add_argument("--no-figures", action="store_true", help="do not require the paper's figures (for small sites)")
    ap.add_argument("--only", action="append", metavar="PAGE",
                    help="check this page alone (book/claims.html, book/claims or claims; repeatable); the paper's "
                         "figures are then not required site-wide")
    ap.add_argument("--min-text-px", type=float, default=MIN_TEXT_PX,
                    help=f"the smallest text an image may show, in CSS px (default {MIN_TEXT_PX:g})")
    ap.add_argument("--modes", default=",".join(MODES),
                    help=f"the colour modes to check, comma-separated, light first (default {','.join(MODES)})")
    ap.add_argument("--no-editions", action="store_true",
                    help="do not require the build stamp and the download links to the PDF and the bundle (for sites "
                         "built without them)")
    ap.add_argument("--no-axe", action="store_true",
                    help="skip the accessibility audit (axe-core and the images' alt texts)")
    ap.add_argument("--jobs", type=int, default=None,
                    help="browsers that check pages side by side (default: one per core, at most 2)")
    args = ap.parse_args(argv)
    if not args.min_text_px > 0:
        ap.error(f"--min-text-px must be a positive number of px, got {args.min_text_px!r}")
    start = time.perf_counter()
    try:
        rep = check_site(args.site, args.screenshots, () if (args.no_figures or args.only) else PAPER_FIGURES,
                         only=args.only, min_text_px=args.min_text_px,
                         modes=tuple(m.strip() for m in args.modes.split(",") if m.strip()),
                         editions=not args.no_editions, axe=not args.no_axe, jobs=args.jobs)
    except ValueError as exc:
        ap.error(str(exc))
    if args.report:
        Path(args.report).write_text(json.dumps(rep, indent=1))
    tot = {}
    for p in rep["pages"]:
        for k, v in p["counts"].items():
            if isinstance(v, int):
                tot[k] = tot.get(k, 0) + v
    print(f"browser check: {len(rep['pages'])} pages in {time.perf_counter() - start:.1f} s; "
          f"{tot.get('math', 0)} equations, {tot.get('images', 0)} images, {tot.get('widget_views', 0)} widgets, "
          f"{tot.get('slider_moves', 0)} slider positions, {len(rep['figures'])} paper figures, "
          f"{tot.get('tables', 0)} tables")
    for line in _summary(rep):
        print(line)
    for f in rep["failures"]:
        print(f"FAIL {f}")
    print("browser check: " + ("PASSED" if rep["ok"] else f"FAILED with {len(rep['failures'])} failure(s)"))
    return 0 if rep["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
