"""Local Sphinx extension of the pptc book: text alternatives and keyboard access (issue 15).

* Every image of a figure gets an ``alt`` text that says what it shows: the figure's caption (for the
  paper's figures "Fig. 3, recomputed: ..." as the library writes it, pptc.present.pages.figure_parts), so
  that the caption has one home. Without it docutils writes the image's file name as its alt, which says
  nothing (the browser check, tools/check_site.py, fails on that). The figures are pasted with
  ``{glue:figure}``, whose output metadata cannot carry an alt (myst-nb 1.4 keeps only width and height
  from it) and whose cell metadata is not consulted; an explicit ``:alt:`` on the directive is kept.
* ``pptc-a11y.js`` (book/_static_src) names the ipywidgets slider handles by their visible description
  and makes scrolling widget areas focusable (see that file).

Wired by ``app.setup_extension("pptc_a11y")`` in pptc_book.setup (or ``local_extensions`` in _config.yml).
"""
from __future__ import annotations

from pathlib import Path

from docutils import nodes

STATIC = Path(__file__).resolve().parent.parent / "_static_src"
ALT_MAX = 400  # characters: an alt text is read in one go; the caption's full text stays beside the image


def caption_alt(text: str, limit: int = ALT_MAX) -> str:
    """A figure caption's text as an alt text: whitespace collapsed, cut at a word boundary within ``limit``
    characters (with an ellipsis) when longer.

    Raises
    ------
    ValueError
        When ``text`` holds no words, or ``limit`` is below 20.
    """
    if not isinstance(limit, int) or limit < 20:
        raise ValueError(f"limit must be an integer of at least 20 characters, got {limit!r}")
    words = " ".join(str(text).split())
    if not words:
        raise ValueError(f"text: a caption with no words cannot describe a figure, got {text!r}")
    if len(words) <= limit:
        return words
    cut = words[: limit - 1].rsplit(" ", 1)[0].rstrip(",;:")
    return cut + " …"


def add_figure_alts(doctree) -> int:
    """Give every image inside a captioned figure that has no alt text its caption as alt; returns how many."""
    n = 0
    for fig in doctree.findall(nodes.figure):
        caps = [c for c in fig.children if isinstance(c, nodes.caption)]
        if not caps or not caps[0].astext().strip():
            continue
        alt = caption_alt(caps[0].astext())
        for img in fig.findall(nodes.image):
            if not str(img.get("alt", "")).strip():
                img["alt"] = alt
                n += 1
    return n


def _on_doctree_resolved(app, doctree, docname):
    add_figure_alts(doctree)


def setup(app):
    if str(STATIC) not in [str(p) for p in app.config.html_static_path]:
        app.config.html_static_path.append(str(STATIC))
    app.add_js_file("pptc-a11y.js", defer="defer")
    app.connect("doctree-resolved", _on_doctree_resolved)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
