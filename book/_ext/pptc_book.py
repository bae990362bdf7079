"""Local Sphinx extension of the pptc book: what offline rendering needs beyond _config.yml.

* Sphinx 7.4 emits late inline scripts twice on a page (once with filename None, once with
  ''), so sphinx-thebe's ``THEBE_JS_URL`` is declared twice and the browser logs a
  SyntaxError ("Identifier 'THEBE_JS_URL' has already been declared"); no setting removes it.
  :func:`_drop_repeated_scripts` keeps the first of identical scripts.
* The ipywidgets HTML manager calls the MathJax 2 API; ``mathjax2-shim.js`` (loaded before
  MathJax 3, not deferred) answers it. See that file.
* ``pptc.css``: glued text in captions is not bold; tables fit the content column (long words break, no sideways scroll).
* The paper's statements carry the paper's numbers. sphinx-proof numbers its statements like
  figures, per chapter (``numfig_secnum_depth: 1`` makes the paper's Lemma 1 "Lemma 2.1");
  :func:`_paper_numbers` replaces, after Sphinx has numbered everything, the number of every
  numbered sphinx-proof statement by the one its label carries (``lem-1`` is Lemma 1,
  ``asm-2`` Assumption 2), in its title and in every ``{prf:ref}`` to it. The book's figures and
  tables keep their per-chapter numbers. A numbered statement whose label carries no number is
  a warning (an error under ``-W``); the paper's unnumbered Theorem is ``:nonumber:``, and
  :func:`_trim_unnumbered_refs` drops the space sphinx-proof leaves after "Theorem" in its links.
* Citations: :class:`PaperStyle`, a pybtex style (``bibtex_default_style: pptc``) whose label is
  an entry's ``shorthand`` (the number in the paper's reference list, "Paper" for the paper),
  cited with ``bibtex_reference_style: label`` as [20], [47] and listed in that order.
* Provenance (issue 15). :func:`provenance` reads, once per build, the commit (and whether the work
  tree has uncommitted changes), the hash of the pptc source that computed every number
  (:func:`pptc.studies.sweeps.source_hash`) and the UTC build date. Every page's footer gets the stamp
  :func:`stamp_html` (``<p class="pptc-stamp">``, through the theme's ``extra_footer``), and the build
  writes the same record as ``pptc-build.json`` beside the pages, which ``tools/bundle.py`` checks the
  work tree against before it packs the reproduction bundle.
* Every page's download menu (sphinx-book-theme's "download-buttons" group) gains the whole book's PDF
  edition and the reproduction bundle (:data:`ARTIFACTS`, links relative to the page); the theme's own
  ``window.print()`` entry, which prints the one page, is renamed "Print this page" so the two PDFs are
  not confused. In the text, ``{artifact}`pptc-book.pdf``` links the same files relative to its page.
* ``pptc-print.css`` (print-only and screen-only rules, tools/pdf_edition.py's) is registered here.
* myst-nb 1.4 merges a cell's stream outputs for the page (``nb_merge_streams``) *in place*: the first
  stream's text gains the later ones, which stay behind, and the executed notebook it then writes to
  ``_build/jupyter_execute`` (the reproduction bundle's) shows those lines twice. :func:`_merge_copies`
  makes it merge copies: the page is the same, the written notebook holds the outputs as executed.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
import re
import subprocess
from pathlib import Path

from docutils import nodes
from pybtex.plugin import register_plugin
from pybtex.style.formatting.unsrt import Style as UnsrtStyle
from pybtex.style.labels import BaseLabelStyle
from pybtex.style.sorting import BaseSortingStyle
from sphinx.util import logging

LOG = logging.getLogger(__name__)

STATIC = Path(__file__).resolve().parent.parent / "_static_src"
ROOT = Path(__file__).resolve().parents[2]  # the repository (book/_ext/ is two levels below it)

#: the whole-book files served beside the pages (paths relative to the site's root) and their menu entries
ARTIFACTS = {
    "pptc-book.pdf": {"text": "PDF edition (whole book)", "icon": "fas fa-book",
                      "tooltip": "The whole book as one PDF", "label": "download-pdf-edition-button"},
    "pptc-book-reproduction.zip": {"text": "Reproduction bundle (.zip)", "icon": "fas fa-file-archive",
                                   "tooltip": "Executed notebooks, figure data, sweep tables, environment",
                                   "label": "download-reproduction-bundle-button"},
}
BUILD_RECORD = "pptc-build.json"  # the provenance of a build, written beside its pages


# --------------------------------------------------------------------------- provenance and the stamp
def _git(root, *args):
    """stdout of ``git -C root ARGS``, or None when git or the repository is not there."""
    try:
        done = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def git_state(root=ROOT):
    """``(commit, dirty)`` of the work tree at ``root``: the full hash of HEAD and whether ``git status``
    lists any change (untracked files that .gitignore does not ignore included); ``(None, None)`` without
    git or outside a repository (a tarball)."""
    commit = _git(root, "rev-parse", "--verify", "HEAD")
    if commit is None:
        return None, None
    status = _git(root, "status", "--porcelain")
    return commit.strip(), (None if status is None else bool(status.strip()))


def build_date(environ=None):
    """The UTC date of the build, ``YYYY-MM-DD``: ``$SOURCE_DATE_EPOCH`` (the reproducible-builds convention)
    when set, else today."""
    environ = os.environ if environ is None else environ
    epoch = environ.get("SOURCE_DATE_EPOCH")
    if epoch:
        try:
            when = _dt.datetime.fromtimestamp(int(epoch), _dt.timezone.utc)
        except (ValueError, OverflowError, OSError) as err:
            raise ValueError(f"`SOURCE_DATE_EPOCH` must be a whole number of seconds; got {epoch!r}.") from err
    else:
        when = _dt.datetime.now(_dt.timezone.utc)
    return when.date().isoformat()


def provenance(root=ROOT, environ=None):
    """What a build is made from: commit (None when unknown), dirty flag, pptc source hash, UTC date."""
    from pptc.studies.sweeps import source_hash

    commit, dirty = git_state(root)
    return {"commit": commit, "dirty": dirty, "pptc_source_hash": source_hash(), "date": build_date(environ)}


def stamp_html(prov):
    """The page stamp: ``<p class="pptc-stamp">Built from commit <code>abc1234</code> (pptc source
    <code>f8a288d12b9d</code>) on 2026-12-24</p>``; `` + uncommitted changes`` follows the commit when the
    work tree was dirty, "commit unknown" stands for it without git."""
    from html import escape

    commit = prov.get("commit")
    if commit:
        what = f"commit <code>{escape(commit[:7])}</code>" + (" + uncommitted changes" if prov.get("dirty") else "")
    else:
        what = "commit unknown"
    source = escape(str(prov["pptc_source_hash"])[:12])
    return f'<p class="pptc-stamp">Built from {what} (pptc source <code>{source}</code>) on {escape(prov["date"])}</p>'


def _read_provenance(app):
    app.pptc_provenance = provenance(Path(app.srcdir))
    if app.pptc_provenance["commit"] is None:
        LOG.info("pptc_book: no git repository at %s: the page stamp says 'commit unknown'", app.srcdir)


def _add_stamp(app, pagename, templatename, context, doctree):
    """Append the stamp to the footer's ``extra_footer`` item (sphinx-book-theme's footer_content_items)."""
    stamp = stamp_html(app.pptc_provenance)
    context["theme_extra_footer"] = (context.get("theme_extra_footer") or "") + stamp


def _write_record(app, exception):
    if exception is None and app.builder.format == "html":
        path = Path(app.outdir) / BUILD_RECORD
        path.write_text(json.dumps(dict(app.pptc_provenance, builder=app.builder.name), indent=1) + "\n")


# --------------------------------------------------------------------------- myst-nb's stream merging
def _merge_copies(coalesce):
    """``coalesce`` (myst-nb's ``coalesce_streams``) applied to a copy of the outputs, leaving the notebook's own."""
    import copy

    def merged(outputs):
        return coalesce(copy.deepcopy(outputs))

    merged.pptc_merges_copies = True
    return merged


def _patch_stream_merging():
    from myst_nb.core import render

    if not getattr(render.coalesce_streams, "pptc_merges_copies", False):
        render.coalesce_streams = _merge_copies(render.coalesce_streams)


# --------------------------------------------------------------------------- the download menu and links
def _download_menu(app, pagename, templatename, context, doctree):
    """The whole book's PDF and the bundle in the page's download menu; the theme's print entry renamed."""
    group = next((b for b in context.get("header_buttons", ()) if b.get("label") == "download-buttons"), None)
    if group is None:
        return
    buttons = group["buttons"]
    for b in buttons:
        if b.get("label") == "download-pdf-button":  # the theme's window.print() of this one page
            b.update(text="Print this page", tooltip="Print this page, or save it as a PDF, from the browser")
    for path, entry in ARTIFACTS.items():
        buttons.append({"type": "link", "url": context["pathto"](path, 1), **entry})


def artifact_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{artifact}`pptc-book.pdf``` or ``{artifact}`the PDF <pptc-book.pdf>```: a link to a file of
    :data:`ARTIFACTS`, relative to the page (resolved by :func:`_resolve_artifacts`)."""
    from sphinx.util.nodes import split_explicit_title

    has_title, title, target = split_explicit_title(text)
    if target not in ARTIFACTS:
        msg = inliner.reporter.error(f"{{artifact}} must name one of {', '.join(ARTIFACTS)}; got {target!r}.",
                                     line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    node = nodes.reference(rawtext, title if has_title else ARTIFACTS[target]["text"], refuri=target,
                           classes=["pptc-artifact"])
    node["pptc_artifact"] = target
    return [node], []


def _resolve_artifacts(app, doctree, docname):
    from sphinx.util.osutil import relative_uri

    if app.builder.format != "html" or app.builder.name == "singlehtml":
        return  # one page at the root (singlehtml) or no pages (LaTeX): the bare name, relative to the root
    for ref in doctree.findall(nodes.reference):
        target = ref.get("pptc_artifact")
        if target:
            ref["refuri"] = relative_uri(app.builder.get_target_uri(docname), target)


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


#: a label that carries the paper's number: kind, "-", number ("lem-1", "asm-2", "def-1")
PAPER_LABEL = re.compile(r"^[a-z]+-(\d+)$")


def paper_number(label):
    """The paper's number a statement's label carries (``"lem-2"`` -> ``(2,)``), or None."""
    match = PAPER_LABEL.match(label)
    return (int(match.group(1)),) if match else None


def _paper_numbers(app, env):
    """Renumber sphinx-proof's numbered statements by their labels, after Sphinx numbered them.

    Connected to ``env-get-updated`` after Sphinx's toctree collector, which fills
    ``env.toc_fignumbers[docname][countertype][label]`` with per-chapter numbers; sphinx-proof
    reads that table both for a statement's title and for every ``{prf:ref}`` to it.
    """
    changed = []
    for label, entry in sorted(getattr(env, "proof_list", {}).items()):
        if entry.get("nonumber"):
            continue
        docname, countertype = entry["docname"], entry["countertype"]
        number = paper_number(label)
        if number is None:
            LOG.warning("%s %r is numbered but its label carries no number of the paper: label it "
                        "like lem-1 or asm-2, or give it :nonumber:", entry["realtype"], label,
                        location=docname)
            continue
        numbers = env.toc_fignumbers.setdefault(docname, {}).setdefault(countertype, {})
        if numbers.get(label) != number:
            numbers[label] = number
            changed.append(docname)
    return sorted(set(changed))


def _trim_unnumbered_refs(app, doctree, docname):
    """sphinx-proof links an unnumbered statement as "Theorem " (with the number's space): trim it."""
    from sphinx_proof.proof_type import PROOF_TYPES

    for ref in doctree.findall(nodes.reference):
        if len(ref.children) == 1 and isinstance(ref[0], nodes.Text):
            text = str(ref[0])
            if text.endswith(" ") and text.strip().lower() in PROOF_TYPES:
                ref.replace(ref[0], nodes.Text(text.rstrip()))


class ShorthandLabelStyle(BaseLabelStyle):
    """Label an entry by its ``shorthand`` field (biblatex's name for a fixed citation label)."""

    def format_labels(self, sorted_entries):
        for entry in sorted_entries:
            shorthand = entry.fields.get("shorthand")
            if not shorthand:
                raise ValueError(f"bibliography entry {entry.key!r} has no shorthand")
            yield str(shorthand)


class ShorthandSortingStyle(BaseSortingStyle):
    """The paper first, then its references in the order of their numbers."""

    def sorting_key(self, entry):
        shorthand = str(entry.fields.get("shorthand", ""))
        return (0, 0, shorthand) if not shorthand.isdigit() else (1, int(shorthand), shorthand)


class PaperStyle(UnsrtStyle):
    """unsrt's entries, labelled by shorthand and sorted by it (:class:`ShorthandSortingStyle`)."""

    default_label_style = ShorthandLabelStyle
    default_sorting_style = ShorthandSortingStyle


def setup(app):
    register_plugin("pybtex.style.formatting", "pptc", PaperStyle)
    app.connect("env-get-updated", _paper_numbers, priority=900)
    app.connect("doctree-resolved", _trim_unnumbered_refs)
    app.config.html_static_path.append(str(STATIC))
    app.add_js_file("mathjax2-shim.js", priority=100)
    app.add_css_file("pptc.css")
    app.connect("html-page-context", _drop_repeated_scripts, priority=1000)
    app.add_css_file("pptc-print.css")
    _patch_stream_merging()
    app.add_role("artifact", artifact_role)
    app.connect("builder-inited", _read_provenance)
    app.connect("html-page-context", _add_stamp)
    app.connect("html-page-context", _download_menu, priority=900)  # after sphinx-book-theme's (501)
    app.connect("doctree-resolved", _resolve_artifacts)
    app.connect("build-finished", _write_record)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
