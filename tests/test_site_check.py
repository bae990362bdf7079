"""The browser check (tools/check_site.py) fails loudly on each kind of breakage.

Each test builds a small static site in a temporary folder, with the book's own vendored
MathJax and widget manager (book/_vendor, made by tools/vendor_js.sh), breaks one thing, and
asserts that the check names it, while the unbroken site passes. Needs Debian's Chromium
(/usr/bin/chromium), which ./run.sh test installs.
"""
from __future__ import annotations

import importlib.util
import io
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
VENDOR = ROOT / "book" / "_vendor"
_spec = importlib.util.spec_from_file_location("check_site", ROOT / "tools" / "check_site.py")
check_site = importlib.util.module_from_spec(_spec)
sys.modules["check_site"] = check_site  # dataclasses look their module up there
_spec.loader.exec_module(check_site)

# The checks of issues 1-14 are tested on pages without the theme, the stamp or the editions: in the light mode
# alone and without axe (each of those has its own tests below).
LIGHT_ONLY = {"modes": ("light",), "editions": False, "axe": False}
LIGHT_ONLY_ARGS = ("--modes", "light", "--no-editions", "--no-axe")


def _png(color="C0", record=True, height: float = 1.0) -> bytes:
    """A 100 px wide PNG (1 inch at 100 dpi) with tick labels; ``record=True`` writes the size of its
    smallest text (pptc.present.legibility.png_bytes), a string writes that record, False none."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from pptc.present import legibility

    fig, ax = plt.subplots(figsize=(1, height), dpi=100)
    ax.plot([0, 1], [0, 1], color=color)
    if record is True:
        data = legibility.png_bytes(fig)
    else:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", metadata={legibility.PNG_KEY: record} if record else None)
        data = buf.getvalue()
    plt.close(fig)
    return data


def _png_compressed_record(chunk: str, value: str = "12.0") -> bytes:
    """A PNG whose text-size record is in a compressed ``zTXt`` or ``iTXt`` chunk (the check must read
    those too), written by Pillow."""
    from PIL import Image, PngImagePlugin

    from pptc.present import legibility

    info = PngImagePlugin.PngInfo()
    if chunk == "zTXt":
        info.add_text(legibility.PNG_KEY, value, zip=True)
    else:
        info.add_itxt(legibility.PNG_KEY, value, zip=True)
    buf = io.BytesIO()
    Image.open(io.BytesIO(_png(record=False))).save(buf, format="png", pnginfo=info)
    data = buf.getvalue()
    assert chunk.encode() in data and legibility.read_png_text(data)[legibility.PNG_KEY] == value
    return data


def _whatif_box(linked: bool = True, heights=(1.0, 1.0, 1.0)):
    """A what-if widget as the book builds them: a slider linked in JavaScript to a Stack of
    (label, image) pairs; ``linked=False`` forgets the link (the slider then changes nothing);
    ``heights`` (inches) of its three images."""
    import ipywidgets as w

    children = []
    for k, (c, h) in enumerate(zip(("C0", "C1", "C2"), heights)):
        lab = w.HTML(f"T = {k}")
        lab.add_class("pptc-whatif-label")
        children.append(w.VBox([lab, w.Image(value=_png(c, height=h), format="png")]))
    stack = w.Stack(children, selected_index=0)
    slider = w.IntSlider(value=0, min=0, max=2, description="T")
    slider.add_class("pptc-whatif-slider")
    if linked:
        w.jslink((slider, "value"), (stack, "selected_index"))
    box = w.VBox([slider, stack])
    box.add_class("pptc-whatif")
    return box


def _embed(*views):
    from ipywidgets.embed import embed_data

    return embed_data(views=list(views))


def _whatif(linked: bool = True, heights=(1.0, 1.0, 1.0)):
    return _embed(_whatif_box(linked, heights))


def _widget_image(px, on_parent: bool = False):
    """A widget image (a PNG without a tEXt record) whose text-size record is the DOM class for ``px``,
    on the Image itself or (``on_parent``) on a box around it."""
    import ipywidgets as w

    from pptc.present import legibility

    img = w.Image(value=_png(record=False), format="png")
    if not on_parent:
        img.add_class(legibility.dom_class(px))
        return img
    box = w.VBox([img])
    box.add_class(legibility.dom_class(px))
    return box


def _plain_slider(description="gain"):
    import ipywidgets as w

    return w.FloatSlider(value=1.0, min=0.0, max=2.0, step=0.5, description=description)


def _page(body: str, head: str = "", math: bool = True, widgets=None, views_in: str = "") -> str:
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>t</title>",
             "<link rel='icon' href='data:,'>", head]
    if math:  # as the book: the shim of book/_static_src (see there), the configuration, MathJax 3
        parts.append("<script src='_static/mathjax2-shim.js'></script>")
        parts.append("<script>window.MathJax = {options: {processHtmlClass: 'math', ignoreHtmlClass: 'document'}};"
                     "</script><script defer src='_static/mathjax/tex-mml-chtml.js'></script>")
    if widgets is not None:
        parts.append("<script src='_static/widgets/embed.js'></script>")
        parts.append("<script type='application/vnd.jupyter.widget-state+json'>"
                     + json.dumps(widgets["manager_state"]) + "</script>")
    parts.append("</head><body><div class='document'>")
    parts.append(body)
    if widgets is not None:
        if views_in:  # the views inside an element of this class, after a sentence naming the command
            parts.append(f"<div class='{views_in}'><p>Needs a kernel: run <code>jupyter lab book/x.ipynb</code>.</p>")
        for v in widgets["view_specs"]:
            parts.append("<div><script type='application/vnd.jupyter.widget-view+json'>" + json.dumps(v)
                         + "</script></div>")
        if views_in:
            parts.append("</div>")
    parts.append("</div></body></html>")
    return "".join(parts)


GOOD_BODY = ("<p>An equation <span class='math'>\\(\\kappa(t) = 1/(\\varepsilon + (1 - t/T)^2)\\)</span>.</p>"
             "<figure id='fig-paper-1'><img src='f.png'></figure>")


@pytest.fixture(scope="module")
def vendored():
    if not (VENDOR / "mathjax" / "tex-mml-chtml.js").is_file():
        subprocess.run(["bash", str(ROOT / "tools" / "vendor_js.sh")], check=True)
    return VENDOR


def _site(tmp: Path, vendored: Path, pages: dict, image: bool = True) -> Path:
    tmp.mkdir(parents=True, exist_ok=True)
    shutil.copytree(vendored, tmp / "_static", dirs_exist_ok=True)
    shutil.copy(ROOT / "book" / "_static_src" / "mathjax2-shim.js", tmp / "_static")
    if image:
        (tmp / "f.png").write_bytes(_png())
        (tmp / "small.png").write_bytes(_png(record="12.0"))  # 12 px text in 100 px: 6 px shown 50 px wide
        (tmp / "plain.png").write_bytes(_png(record=False))
        (tmp / "notext.png").write_bytes(_png(record="none"))
        (tmp / "ztxt.png").write_bytes(_png_compressed_record("zTXt"))
        (tmp / "itxt.png").write_bytes(_png_compressed_record("iTXt"))
    for name, html in pages.items():
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_text(html)
    (tmp / "_sources" / "book").mkdir(parents=True, exist_ok=True)
    (tmp / "_sources" / "book" / "download.ipynb").write_text("{}")
    return tmp


def _check(site: Path, figures=("fig-paper-1",)):
    return check_site.check_site(site, require_figures=figures, timeout_ms=4000, **LIGHT_ONLY)


def _without_state(html: str) -> str:
    start = html.index("<script type='application/vnd.jupyter.widget-state+json'>")
    return html[:start] + html[html.index("</script>", start) + len("</script>"):]


def _article(body: str, width: str = "600px") -> str:
    """``body`` in an article (the theme's content column) of the given CSS width and 20 px padding."""
    return f"<article class='bd-article' style='width:{width};padding:0 20px;box-sizing:border-box'>{body}</article>"


def _table(width: str = "", text: str = "cell", caption: str = "") -> str:
    style = f" style='width:{width}'" if width else ""
    cap = f"<caption>{caption}</caption>" if caption else ""
    return (f"<table{style}>{cap}<thead><tr><th>name</th><th>verdict</th></tr></thead>"
            f"<tbody><tr><td>a</td><td style='white-space:nowrap'>{text}</td></tr></tbody></table>")


WIDE = "a verdict far too long for the column " * 3  # about 800 px of unbreakable text


def _output(lines: int) -> str:
    return "<div class='cell_output'><pre>" + "\n".join(f"line {k + 1}" for k in range(lines)) + "</pre></div>"


# one page per breakage, all in one site (one browser session): page -> (html, what the check must say)
def _broken_pages():
    w = _whatif()
    return {
        "console.html": (_page(GOOD_BODY + "<script>console.error('boom')</script>"), ["console error: boom"]),
        "pageerror.html": (_page(GOOD_BODY + "<script>undefinedFunction()</script>"), ["page error"]),
        "cdn.html": (_page(GOOD_BODY + "<script src='https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js'>"
                           "</script>"), ["request leaving the machine (aborted): https://cdn.jsdelivr.net"]),
        "missing.html": (_page(GOOD_BODY, head="<link rel='stylesheet' href='missing.css'>"),
                         ["local request failed: 404"]),
        # MathJax never loads (the mistake of a CDN path offline): the equation stays raw
        "nomathjax.html": (_page(GOOD_BODY, math=False), ["equation not typeset"]),
        "texerror.html": (_page(GOOD_BODY + "<p><span class='math'>\\(x^2^3\\)</span></p>"), ["TeX error"]),
        "rawtex.html": (_page(GOOD_BODY + "<p>raw $$x^2$$ here</p>"), ["raw TeX in the text"]),
        "brokenimg.html": (_page(GOOD_BODY.replace("f.png", "nothere.png")),
                           ["image did not load: nothere.png", "paper figure fig-paper-1 has no loaded image",
                            "figure without a loaded image: fig-paper-1"]),
        # a glued figure that did not render: its output is the text line, not an image
        "textfigure.html": (_page(GOOD_BODY + "<figure id='fig-x'><pre>&lt;Figure size 800x500 with 6 Axes&gt;</pre>"
                                  "<figcaption>Figure 2</figcaption></figure>"),
                            ["figure without a loaded image: fig-x: <Figure size 800x500 with 6 Axes>"]),
        "nomanager.html": (_page(GOOD_BODY, widgets=w).replace("<script src='_static/widgets/embed.js'></script>", ""),
                           ["widget not rendered"]),
        "nostate.html": (_without_state(_page(GOOD_BODY, widgets=w)), ["widget"]),
        "deadslider.html": (_page(GOOD_BODY, widgets=_whatif(linked=False)), ["did not change the shown"]),
        "redirect.html": ('<meta http-equiv="Refresh" content="0; url=gone.html" />', ["redirects to gone.html"]),
        # a page of the book must offer its source; this one links to a source that is not there
        "book/nodownload.html": ("<!DOCTYPE html><html><head><link rel='icon' href='data:,'></head><body>"
                                 "<a href='../_sources/book/nodownload.ipynb'>.ipynb</a></body></html>",
                                 ["no download button for the page's source"]),
        "book/download.html": ("<!DOCTYPE html><html><head><link rel='icon' href='data:,'></head><body>"
                               "<a href='../_sources/book/download.ipynb'>.ipynb</a></body></html>", []),
        # tables: wider than the article at both widths; wider than its scroll box; too wide at 768 px only;
        # folded in a closed <details> (measured opened); the control: one that fits, and one wider than the
        # article inside the theme's full-width cell (136 % of the column), which it may use
        "table_wide.html": (_page(GOOD_BODY + _article(_table(text=WIDE, caption="Wide table"))),
                            ["table 'Wide table' overflows at 1280 px by", "table 'Wide table' overflows at 768 px by",
                             "its right edge is beyond the article"]),
        "table_scroll.html": (_page(GOOD_BODY + _article("<div class='pst-scrollable-table-container' "
                                                         "style='overflow-x:auto'>" + _table(text=WIDE) + "</div>")),
                              ["table 1 (headers 'name | verdict') overflows at 1280 px by",
                               "wider than its scroll box (div.pst-scrollable-table-container)"]),
        "table_narrow.html": (_page(GOOD_BODY + _article(_table(width="600px"), width="60vw")),
                              ["overflows at 768 px by"]),
        "table_folded.html": (_page(GOOD_BODY + _article("<details><summary>more</summary>" + _table(text=WIDE)
                                                         + "</details>")), ["overflows at 1280 px by"]),
        "table_fits.html": (_page(GOOD_BODY + _article(
            _table() + "<div class='cell tag_full-width' style='width:136%'>" + _table(width="400px") + "</div>",
            width="50vw")), []),
        # images: text 12 px in a 100 px image shown 50 px wide (6 px); no record; the same folded (measured
        # opened); a widget image whose DOM class says 5 px; the control: a record 'none', a PNG shown at full
        # size, widget images with DOM classes of 12 px on the image and on its box
        "img_small.html": (_page(GOOD_BODY + "<figure id='fig-small'><img src='small.png' style='width:50px'>"
                                 "<figcaption>Small text</figcaption></figure>"),
                           ["image text too small as displayed: figure fig-small ('Small text'): smallest text 6.0 px"]),
        "img_compressed.html": (_page(GOOD_BODY + "<figure id='fig-z'><img src='ztxt.png' style='width:50px'></figure>"
                                      "<figure id='fig-i'><img src='itxt.png' style='width:50px'></figure>"),
                                ["figure fig-z: smallest text 6.0 px", "figure fig-i: smallest text 6.0 px"]),
        "img_norecord.html": (_page(GOOD_BODY + "<p><img src='plain.png'></p>"),
                              ["image with no text-size record (pptc:min_text_px): image plain.png"]),
        "img_folded.html": (_page(GOOD_BODY + "<details><summary>more</summary><figure id='fig-folded'>"
                                  "<img src='small.png' style='width:50px'></figure></details>"),
                            ["image text too small as displayed: figure fig-folded: smallest text 6.0 px"]),
        "img_widget.html": (_page(GOOD_BODY, widgets=_embed(_widget_image(5.0))),
                            ["image text too small as displayed: widget image (blob: URL): smallest text 5.0 px"]),
        "img_ok.html": (_page(GOOD_BODY + "<p><img src='notext.png' style='width:20px'><img src='small.png'></p>",
                              widgets=_embed(_widget_image(12.0), _widget_image(12.0, on_parent=True))), []),
        # controls: a widget slider and a plain range input outside any what-if, changing nothing; one marked as
        # needing Jupyter without the command; the control: a marked widget slider, and a range input that
        # changes a number shown beside it
        "dead_widget.html": (_page(GOOD_BODY, widgets=_embed(_plain_slider("gain"))),
                             ["control that changes nothing in the static page: slider 'gain'",
                              "not marked as needing Jupyter"]),
        "dead_range.html": (_page(GOOD_BODY + "<p><input type='range' aria-label='sigma'></p>"),
                            ["control that changes nothing in the static page: slider 'sigma'"]),
        "dead_marked.html": (_page(GOOD_BODY + "<div class='pptc-needs-jupyter'><p>Needs a kernel.</p>"
                                   "<input type='range' aria-label='eps'></div>"),
                             ["slider 'eps'", "does not name the command"]),
        "controls_ok.html": (_page(GOOD_BODY + "<p><input type='range' aria-label='k' "
                                   "oninput=\"document.getElementById('kv').textContent = this.value\">"
                                   "<span id='kv'>50</span></p>", widgets=_embed(_plain_slider("T")),
                                   views_in="pptc-needs-jupyter"), []),
        # a precomputed what-if whose images differ in height; a visible output too long; the control: the same
        # output folded, and one of 20 lines visible (counted, not failed) in a tall page
        "whatif_height.html": (_page(GOOD_BODY, widgets=_whatif(heights=(1.0, 1.5, 1.0))),
                               ["what-if 0: its height changes while its sliders move"]),
        "long_output.html": (_page(GOOD_BODY + _output(41)),
                             ["visible cell output of 41 lines (more than 40; fold it or offer it as a file): 'line 1'"]),
        "long_ok.html": (_page(GOOD_BODY + "<details><summary>listing</summary>" + _output(80) + "</details>"
                               + _output(20) + "<div style='height:3000px'></div>"), []),
    }


@pytest.fixture(scope="module")
def broken(tmp_path_factory, vendored):
    pages = _broken_pages()
    site = _site(tmp_path_factory.mktemp("broken"), vendored, {k: v[0] for k, v in pages.items()})
    rep = check_site.check_site(site, require_figures=(), timeout_ms=4000, **LIGHT_ONLY)
    return rep, {k: v[1] for k, v in pages.items()}


def test_good_site_passes(tmp_path, vendored):
    site = _site(tmp_path / "good", vendored, {"index.html": _page(GOOD_BODY, widgets=_whatif())})
    rep = _check(site)
    assert rep["ok"], rep["failures"]
    counts = rep["pages"][0]["counts"]
    assert counts["math"] == 1 and counts["images"] >= 1 and counts["widget_views"] == 1
    assert counts["slider_moves"] == 3  # the what-if slider visited its three positions


BROKEN = ("console.html", "pageerror.html", "cdn.html", "missing.html", "nomathjax.html", "texerror.html", "rawtex.html",
          "brokenimg.html", "textfigure.html", "nomanager.html", "nostate.html", "deadslider.html", "redirect.html",
          "book/nodownload.html", "book/download.html",
          "table_wide.html", "table_scroll.html", "table_narrow.html", "table_folded.html", "table_fits.html",
          "img_small.html", "img_compressed.html", "img_norecord.html", "img_folded.html", "img_widget.html", "img_ok.html",
          "dead_widget.html", "dead_range.html", "dead_marked.html", "controls_ok.html",
          "whatif_height.html", "long_output.html", "long_ok.html")


@pytest.mark.parametrize("page", BROKEN)
def test_each_breakage_is_named(broken, page):
    rep, expected = broken
    assert not rep["ok"]
    got = next(p for p in rep["pages"] if p["page"] == page)["failures"]
    text = "\n".join(got)
    if not expected[page]:  # the control: a book page whose source link resolves passes
        assert got == [], got
    for needle in expected[page]:
        assert needle in text, f"{page}: expected a failure mentioning {needle!r}; got:\n{text}"


def test_missing_paper_figure_fails(tmp_path, vendored):
    site = _site(tmp_path / "s", vendored, {"index.html": _page(GOOD_BODY)})
    rep = _check(site, figures=("fig-paper-1", "fig-paper-2"))
    assert not rep["ok"] and rep["failures"] == ["site: paper figure fig-paper-2 is on no page"], rep["failures"]


def test_paper_figure_on_two_pages_fails(tmp_path, vendored):
    site = _site(tmp_path / "s", vendored, {"index.html": _page(GOOD_BODY), "b.html": _page(GOOD_BODY)})
    rep = _check(site)
    assert not rep["ok"] and any("paper figure fig-paper-1 is on 2 pages" in f for f in rep["failures"]), rep["failures"]


def test_command_line_exit_code(tmp_path, vendored):
    site = _site(tmp_path / "s", vendored, {"index.html": _page(GOOD_BODY + "<script>console.error('x')</script>")})
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "check_site.py"), str(site), "--no-figures", *LIGHT_ONLY_ARGS],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "FAIL index.html: console error: x" in r.stdout and "FAILED" in r.stdout


def test_every_broken_page_is_asserted():
    assert set(BROKEN) == set(_broken_pages())


def _counts(broken, page):
    rep, _ = broken
    return next(p for p in rep["pages"] if p["page"] == page)


def test_measurements_are_recorded(broken):
    """The numbers behind the new checks, as the report gives them (measured, not only judged)."""
    narrow = _counts(broken, "table_narrow.html")["counts"]
    # a 600 px table in a column of 60vw less 40 px padding: it fits at 1280 px, not at 768 px
    assert (narrow["tables"], narrow["tables_overflowing_1280"], narrow["tables_overflowing_768"]) == (1, 0, 1)
    t768 = _counts(broken, "table_narrow.html")["measures"]["tables_768"][0]
    assert t768["width"] == 600 and 400 < t768["space"] < 460 and abs(t768["over"] - (600 - t768["space"])) <= 1
    assert narrow["table_overflow_max_1280"] == 0 and narrow["table_overflow_max_768"] == t768["over"]
    fits = _counts(broken, "table_fits.html")
    assert fits["counts"]["tables"] == 2 and [t["full_width"] for t in fits["measures"]["tables_1280"]] == [False, True]
    small = _counts(broken, "img_small.html")["measures"]["min_text"]
    assert (small["displayed_px"], small["record_px"], small["natural_width"], small["shown_width"]) == (6.0, 12.0, 100, 50)
    ok = _counts(broken, "img_ok.html")
    assert ok["counts"]["images_without_text"] == 1 and ok["measures"]["min_text"]["displayed_px"] == 12.0
    assert sorted(e["record_from"] for e in ok["measures"]["images"]) == ["class", "class", "png", "png"]
    long_ok = _counts(broken, "long_ok.html")["counts"]
    assert long_ok["long_listings"] == 1  # the 20-line output; the folded 80 lines are not counted
    assert long_ok["height_1280"] > 3000 and long_ok["height_768"] > 3000
    controls = _counts(broken, "controls_ok.html")["counts"]
    assert (controls["controls_live"], controls["controls_needing_jupyter"], controls["controls_dead"]) == (1, 1, 0)
    heights = _counts(broken, "whatif_height.html")["measures"]["whatif_heights"]["0"]
    assert len(heights) == 3 and heights[1][1] - heights[0][1] >= 40  # a 1.5 inch image against 1 inch at 100 dpi
    good = _counts(broken, "deadslider.html")["measures"]["whatif_heights"]["0"]
    assert len({h for _, h in good}) == 1


def test_record_names_match_the_library():
    from pptc.present import legibility

    assert check_site._RECORD == legibility.PNG_KEY and check_site._RECORD_CLASS == legibility.DOM_PREFIX


def test_min_text_px_option_and_bad_values(tmp_path, vendored):
    site = _site(tmp_path / "s", vendored, {"index.html": _page(GOOD_BODY + "<figure id='fig-small'><img "
                                                                "src='small.png' style='width:50px'></figure>")})
    assert not _check(site)["ok"]
    rep = check_site.check_site(site, require_figures=("fig-paper-1",), timeout_ms=4000, min_text_px=5.5, **LIGHT_ONLY)
    assert rep["ok"], rep["failures"]
    with pytest.raises(ValueError, match="min_text_px must be a positive number of px, got 0"):
        check_site.check_site(site, min_text_px=0)
    with pytest.raises(ValueError, match="only: no page of .* is named 'nothere'"):
        check_site.check_site(site, only=["nothere"])


def test_only_checks_the_named_pages(tmp_path, vendored):
    site = _site(tmp_path / "s", vendored, {"index.html": _page(GOOD_BODY + "<script>console.error('x')</script>"),
                                            "good.html": _page(GOOD_BODY)})
    report = tmp_path / "r.json"
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "check_site.py"), str(site), "--only", "good", *LIGHT_ONLY_ARGS,
                        "--report", str(report)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    rep = json.loads(report.read_text())
    assert [p["page"] for p in rep["pages"]] == ["good.html"]
    assert {"height_1280", "height_768", "tables_overflowing_1280", "images_measured"} <= set(rep["pages"][0]["counts"])
    assert "page lengths" in r.stdout and "\ngood.html " in r.stdout and "smallest displayed text 13.9 px" in r.stdout
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "check_site.py"), str(site), "--only", "nothere"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "no page of" in r.stderr and "'nothere'" in r.stderr, r.stdout + r.stderr


# --------------------------------------------------------------------------- issue 15: light and dark, axe, editions
def _opaque_png(alpha: bool = False) -> bytes:
    """A small plot PNG on a white face, or (``alpha``) on a transparent one, as the inline backend can draw."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1, 1), dpi=100)
    ax.plot([0, 1], [0, 1])
    buf = io.BytesIO()
    fig.savefig(buf, format="png", transparent=alpha)
    plt.close(fig)
    return buf.getvalue()


STAMP_HTML = ("<footer><p class='pptc-stamp'>Built from commit <code>abc1234</code> (pptc source "
              "<code>f8a288d12b9d</code>) on 2026-12-24</p></footer>")


def _themed_page(body: str, lang: bool = True, stamp: str = STAMP_HTML, links: bool = True) -> str:
    """A page that sets its mode as pydata-sphinx-theme does (localStorage ``theme``, before it paints), with a
    stamp and a download menu linking the editions (``links``)."""
    menu = ("<div class='dropdown-download-buttons'><a href='../pptc-book.pdf'>PDF edition</a> "
            "<a href='../pptc-book-reproduction.zip'>reproduction bundle</a> "
            "<a href='../_sources/book/download.ipynb'>.ipynb</a></div>") if links else ""
    return ("<!DOCTYPE html><html" + (" lang='en'" if lang else "") + "><head><meta charset='utf-8'><title>page</title>"
            "<link rel='icon' href='data:,'><script>document.documentElement.dataset.theme = "
            "localStorage.getItem('theme') || 'light';</script><style>html[data-theme=dark] body {background: #121212; "
            "color: #ced6dd} html[data-theme=dark] a {color: #8ab4f8}</style></head><body><header>" + menu + "</header><main><article class='bd-article'>"
            + body + "</article></main>" + stamp + "</body></html>")


FIG = "<figure id='fig-x'><img src='../{src}' alt='{alt}' class='pptc-min-text-px-12_0'><figcaption>c</figcaption></figure>"
GOOD_ALT = "A line rising from 0 to 1 over one second"


@pytest.fixture(scope="module")
def themed(tmp_path_factory, vendored):
    site = tmp_path_factory.mktemp("themed")
    (site / "opaque.png").write_bytes(_opaque_png())
    (site / "clear.png").write_bytes(_opaque_png(alpha=True))
    for name in check_site.EDITIONS:
        (site / name).write_bytes(b"x")
    pages = {
        "index.html": _themed_page("<h1>Index</h1>", links=False),  # outside book/: no download menu needed
        "book/good.html": _themed_page("<h1>Good</h1>" + FIG.format(src="opaque.png", alt=GOOD_ALT)),
        "book/clear.html": _themed_page("<h1>Clear</h1>" + FIG.format(src="clear.png", alt=GOOD_ALT)),
        "book/filename.html": _themed_page("<h1>File</h1>" + FIG.format(src="opaque.png", alt="../_images/opaque.png")),
        "book/nolang.html": _themed_page("<h1>No lang</h1>", lang=False),
        "book/nostamp.html": _themed_page("<h1>No stamp</h1>", stamp="<footer><p>built</p></footer>"),
        "book/nolinks.html": _themed_page("<h1>No links</h1>", links=False),
    }
    _site(site, vendored, pages, image=False)
    return check_site.check_site(site, require_figures=(), timeout_ms=4000, switch_page=None), site


def _fails(rep, page):
    return "\n".join(next(p for p in rep["pages"] if p["page"] == page)["failures"])


def test_both_modes_axe_and_editions_on_a_small_site(themed):
    rep, _ = themed
    assert rep["modes"] == ["light", "dark"] and rep["axe"] and rep["editions"]
    good = next(p for p in rep["pages"] if p["page"] == "book/good.html")
    assert good["failures"] == [], good["failures"]
    c = good["counts"]
    assert (c["theme_light"], c["theme_dark"], c["images_bad_alt"], c["images_transparent"]) == ("light", "dark", 0, 0)
    assert all(c[f"axe_{m}_{i}"] == 0 for m in ("light", "dark") for i in ("critical", "serious"))
    assert "axe_light" in good["measures"] and "axe_dark" in good["measures"]
    assert good["measures"]["images_transparent_share"] == [0.0]
    clear = _fails(rep, "book/clear.html")
    assert "(dark mode) image with a transparent background" in clear and "unreadable on a dark page" in clear
    assert "transparent" not in _fails(rep, "book/good.html")
    assert "an alt text that is a file name ('../_images/opaque.png')" in _fails(rep, "book/filename.html")
    nolang = _fails(rep, "book/nolang.html")
    assert "axe serious in light mode: html-has-lang" in nolang and "axe serious in dark mode: html-has-lang" in nolang
    assert "no build stamp (p.pptc-stamp in the footer)" in _fails(rep, "book/nostamp.html")
    nolinks = _fails(rep, "book/nolinks.html")
    assert "the download menu has no link to ../pptc-book.pdf" in nolinks
    assert "the download menu has no link to ../pptc-book-reproduction.zip" in nolinks


def test_editions_missing_from_the_site_fail_and_no_editions_turns_them_off(themed, tmp_path):
    _, site = themed
    bare = tmp_path / "bare"
    shutil.copytree(site, bare)
    (bare / "pptc-book.pdf").unlink()
    rep = check_site.check_site(bare, require_figures=(), timeout_ms=4000, only=["good"], modes=("light",), axe=False)
    assert "pptc-book.pdf is not in the site (the link would be dead): python tools/pdf_edition.py makes it" in \
        _fails(rep, "book/good.html")
    rep = check_site.check_site(bare, require_figures=(), timeout_ms=4000, only=["nostamp"], modes=("light",),
                                axe=False, editions=False)
    assert rep["ok"], rep["failures"]


def test_alt_text_judgement():
    assert check_site.alt_problem(GOOD_ALT, None, "x.png") is None
    assert check_site.alt_problem(None, "Plot over time of the output y", "blob:1") is None  # a widget's title
    assert check_site.alt_problem(None, None, "x.png") == "no alt text (nor a title)"
    assert "empty alt" in check_site.alt_problem("", None, "x.png")
    assert "file name" in check_site.alt_problem("../_images/ab12.png", None, "../_images/ab12.png")
    assert "file name" in check_site.alt_problem("figure ab12cd", None, "../_images/ab12cd")
    assert "1 word(s)" in check_site.alt_problem("plot", None, "x.png")


def test_background_and_stamp_judgement():
    assert check_site.background_problem(0.0, 400) is None and check_site.background_problem(0.01, 400) is None
    assert "transparent background (50.0% of its pixels" in check_site.background_problem(0.5, 400)
    assert check_site.background_problem(0.0, 0) == "its pixels could not be read"
    good = {"text": "Built from commit abc1234 (pptc source f8a288d12b9d) on 2026-12-24",
            "codes": ["abc1234", "f8a288d12b9d"], "in_footer": True}
    dirty = dict(good, text="Built from commit abc1234 + uncommitted changes (pptc source f8a288d12b9d) on 2026-12-24")
    assert check_site.stamp_problem([good]) is None and check_site.stamp_problem([dirty]) is None
    assert check_site.stamp_problem([]) == "no build stamp (p.pptc-stamp in the footer)"
    assert "2 build stamps" in check_site.stamp_problem([good, good])
    assert "does not read" in check_site.stamp_problem([dict(good, text="Built from commit abc (pptc source x) today")])
    assert check_site.stamp_problem([dict(good, in_footer=False)]) == "a build stamp outside the page footer"
    assert "not in <code>" in check_site.stamp_problem([dict(good, codes=[])])


def test_axe_results_are_judged_by_impact():
    v = [{"id": "image-alt", "impact": "critical", "help": "Images must have alternative text",
          "nodes": [{"target": ["img"], "excluded": ""}]},
         {"id": "color-contrast", "impact": "serious", "help": "contrast",
          "nodes": [{"target": ["#a"], "excluded": "the theme's own"}]},
         {"id": "heading-order", "impact": "moderate", "help": "order", "nodes": [{"target": ["h3"], "excluded": ""}] * 2},
         {"id": "empty-table-header", "impact": "minor", "help": "th", "nodes": [{"target": ["th"], "excluded": ""}]}]
    fails, counts = check_site.judge_axe(v, "dark")
    assert len(fails) == 1 and fails[0].startswith("axe critical in dark mode: image-alt")  # the excluded one passes
    assert counts == {"axe_dark_critical": 1, "axe_dark_serious": 0, "axe_dark_moderate": 2, "axe_dark_minor": 1,
                      "axe_dark_excluded": 1}
    with pytest.raises(ValueError, match="unknown impact 'severe'"):
        check_site.judge_axe([{"id": "x", "impact": "severe", "nodes": []}], "light")


def test_switch_judgement_and_modes():
    ok_after = {"seen": [["light", "light"], ["auto", "light"], ["dark", "dark"]], "stored": ["dark", "dark"],
                "background": "rgb(18, 18, 18)", "background_before": "rgb(255, 255, 255)"}
    assert check_site.judge_switch({"mode": "light", "theme": "light"}, ok_after) == []
    assert "not light (the default)" in check_site.judge_switch({"mode": "dark", "theme": "dark"}, ok_after)[0]
    stuck = dict(ok_after, seen=[["light", "light"], ["auto", "light"]])
    assert "never reached the dark theme" in check_site.judge_switch({"mode": "light", "theme": "light"}, stuck)[0]
    same = dict(ok_after, background="rgb(255, 255, 255)")
    assert "background stayed" in check_site.judge_switch({"mode": "light", "theme": "light"}, same)[0]
    assert "'dark'" in check_site.mode_script("dark")
    with pytest.raises(ValueError, match="mode must be one of"):
        check_site.mode_script("sepia")
    with pytest.raises(ValueError, match="modes must be distinct modes of"):
        check_site.check_site(ROOT, modes=("dark",))
