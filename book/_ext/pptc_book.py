"""Local Sphinx extension of the pptc book: what offline rendering needs beyond _config.yml.

* Sphinx 7.4 emits late inline scripts twice on a page (once with filename None, once with
  ''), so sphinx-thebe's ``THEBE_JS_URL`` is declared twice and the browser logs a
  SyntaxError ("Identifier 'THEBE_JS_URL' has already been declared"); no setting removes it.
  :func:`_drop_repeated_scripts` keeps the first of identical scripts.
* The ipywidgets HTML manager calls the MathJax 2 API; ``mathjax2-shim.js`` (loaded before
  MathJax 3, not deferred) answers it. See that file.
* ``pptc.css``: glued text in captions is not bold; wide tables scroll.
"""
from __future__ import annotations

from pathlib import Path

STATIC = Path(__file__).resolve().parent.parent / "_static_src"


def _drop_repeated_scripts(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, kept = set(), []
    for js in scripts:
        key = (str(getattr(js, "filename", js) or ""), tuple(sorted((k, str(v)) for k, v in getattr(js, "attributes", {}).items())))
        if key in seen:
            continue
        seen.add(key)
        kept.append(js)
    scripts[:] = kept


def setup(app):
    app.config.html_static_path.append(str(STATIC))
    app.add_js_file("mathjax2-shim.js", priority=100)
    app.add_css_file("pptc.css")
    app.connect("html-page-context", _drop_repeated_scripts, priority=1000)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
