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

def _png(color="C0") -> str:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1], color=color)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def _whatif(linked: bool = True):
    """A what-if widget as the book builds them: a slider linked in JavaScript to a Stack of
    (label, image) pairs; ``linked=False`` forgets the link (the slider then changes nothing)."""
    import ipywidgets as w
    from ipywidgets.embed import embed_data

    children = []
    for k, c in enumerate(("C0", "C1", "C2")):
        lab = w.HTML(f"T = {k}")
        lab.add_class("pptc-whatif-label")
        children.append(w.VBox([lab, w.Image(value=_png(c), format="png")]))
    stack = w.Stack(children, selected_index=0)
    slider = w.IntSlider(value=0, min=0, max=2, description="T")
    slider.add_class("pptc-whatif-slider")
    if linked:
        w.jslink((slider, "value"), (stack, "selected_index"))
    box = w.VBox([slider, stack])
    box.add_class("pptc-whatif")
    return embed_data(views=[box])


def _page(body: str, head: str = "", math: bool = True, widgets=None) -> str:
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
        for v in widgets["view_specs"]:
            parts.append("<div><script type='application/vnd.jupyter.widget-view+json'>" + json.dumps(v)
                         + "</script></div>")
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
    for name, html in pages.items():
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_text(html)
    (tmp / "_sources" / "book").mkdir(parents=True, exist_ok=True)
    (tmp / "_sources" / "book" / "download.ipynb").write_text("{}")
    return tmp


def _check(site: Path, figures=("fig-paper-1",)):
    return check_site.check_site(site, require_figures=figures, timeout_ms=4000)


def _without_state(html: str) -> str:
    start = html.index("<script type='application/vnd.jupyter.widget-state+json'>")
    return html[:start] + html[html.index("</script>", start) + len("</script>"):]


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
    }


@pytest.fixture(scope="module")
def broken(tmp_path_factory, vendored):
    pages = _broken_pages()
    site = _site(tmp_path_factory.mktemp("broken"), vendored, {k: v[0] for k, v in pages.items()})
    rep = check_site.check_site(site, require_figures=(), timeout_ms=4000)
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
          "book/nodownload.html", "book/download.html")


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
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "check_site.py"), str(site), "--no-figures"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "FAIL index.html: console error: x" in r.stdout and "FAILED" in r.stdout


def test_every_broken_page_is_asserted():
    assert set(BROKEN) == set(_broken_pages())
