"""The reproduction bundle's tool (tools/bundle.py), the page stamp and download menu (book/_ext/pptc_book.py)
and CITATION.cff, on small synthetic inputs (issue 15). The built archive itself: tests/editions/test_bundle.py."""
from __future__ import annotations

import datetime as dt
import hashlib
import importlib.util
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def _load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


ext = _load("pptc_book", ROOT / "book" / "_ext" / "pptc_book.py")
bundle = _load("bundle", ROOT / "tools" / "bundle.py")
HASH = "f8a288d12b9d03b168c8f9b0c50b23e6403094efb6ab178360307d7941d21696"
COMMIT = "bf02d17ed2ab860769be2da4ee1020eed5c3ff64"


# --------------------------------------------------------------------------- the stamp
def test_the_stamp_names_commit_source_and_date():
    prov = {"commit": COMMIT, "dirty": False, "pptc_source_hash": HASH, "date": "2026-12-24"}
    assert ext.stamp_html(prov) == ('<p class="pptc-stamp">Built from commit <code>bf02d17</code> '
                                    '(pptc source <code>f8a288d12b9d</code>) on 2026-12-24</p>')


def test_the_stamp_says_when_the_work_tree_was_dirty_or_the_commit_unknown():
    dirty = ext.stamp_html({"commit": COMMIT, "dirty": True, "pptc_source_hash": HASH, "date": "2026-12-24"})
    assert "<code>bf02d17</code> + uncommitted changes (pptc source" in dirty
    unknown = ext.stamp_html({"commit": None, "dirty": None, "pptc_source_hash": HASH, "date": "2026-12-24"})
    assert unknown == ('<p class="pptc-stamp">Built from commit unknown (pptc source <code>f8a288d12b9d</code>) '
                       'on 2026-12-24</p>')


def test_build_date_is_utc_and_honours_source_date_epoch():
    assert ext.build_date({"SOURCE_DATE_EPOCH": "1798070399"}) == "2026-12-23"  # 23:59:59 UTC
    assert ext.build_date({"SOURCE_DATE_EPOCH": "1798070400"}) == "2026-12-24"
    assert ext.build_date({}) == dt.datetime.now(dt.timezone.utc).date().isoformat()
    with pytest.raises(ValueError, match=r"`SOURCE_DATE_EPOCH` must be a whole number of seconds; got 'soon'"):
        ext.build_date({"SOURCE_DATE_EPOCH": "soon"})


def _git(repo, *args):
    subprocess.run(["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", *args], check=True,
                   capture_output=True)


def test_git_state_clean_dirty_and_without_a_repository(tmp_path):
    assert ext.git_state(tmp_path) == (None, None)  # a tarball: no repository
    repo = tmp_path / "r"
    repo.mkdir()
    _git(repo, "init", "-q")
    (repo / "a.txt").write_text("a\n")
    _git(repo, "add", "a.txt")
    _git(repo, "commit", "-q", "-m", "a")
    head = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    assert ext.git_state(repo) == (head, False)
    (repo / "a.txt").write_text("b\n")
    assert ext.git_state(repo) == (head, True)
    _git(repo, "checkout", "-q", "a.txt")
    (repo / "new.py").write_text("")  # an untracked file that .gitignore does not ignore
    assert ext.git_state(repo) == (head, True)


# --------------------------------------------------------------------------- the download menu, the role
def _context(pagename):
    depth = pagename.count("/")
    return {"pathto": lambda path, resource=0: "../" * depth + path,
            "header_buttons": [{"type": "group", "label": "download-buttons", "buttons": [
                {"type": "link", "url": "x.ipynb", "text": ".ipynb", "label": "download-source-button"},
                {"type": "javascript", "javascript": "window.print()", "text": ".pdf",
                 "label": "download-pdf-button"}]}]}


def test_the_download_menu_links_the_whole_books_pdf_and_the_bundle_relative_to_the_page():
    ctx = _context("book/intro")
    ext._download_menu(None, "book/intro", "page.html", ctx, None)
    buttons = ctx["header_buttons"][0]["buttons"]
    assert [b["text"] for b in buttons] == [".ipynb", "Print this page", "PDF edition (whole book)",
                                            "Reproduction bundle (.zip)"]
    assert [b.get("url") for b in buttons[2:]] == ["../pptc-book.pdf", "../pptc-book-reproduction.zip"]
    assert buttons[1]["javascript"] == "window.print()"  # still the one page's print, now named so
    top = _context("genindex")
    ext._download_menu(None, "genindex", "page.html", top, None)
    assert top["header_buttons"][0]["buttons"][-1]["url"] == "pptc-book-reproduction.zip"


def test_a_page_without_a_download_menu_is_left_alone():
    ctx = {"pathto": lambda p, r=0: p, "header_buttons": []}
    ext._download_menu(None, "search", "search.html", ctx, None)
    assert ctx["header_buttons"] == []


def test_the_stamp_is_appended_to_the_footer():
    app = type("App", (), {})()
    app.pptc_provenance = {"commit": COMMIT, "dirty": False, "pptc_source_hash": HASH, "date": "2026-12-24"}
    ctx = {"theme_extra_footer": "<p>kept</p>"}
    ext._add_stamp(app, "book/intro", "page.html", ctx, None)
    assert ctx["theme_extra_footer"] == "<p>kept</p>" + ext.stamp_html(app.pptc_provenance)


def test_the_artifact_role_refuses_an_unknown_file():
    class Reporter:
        def error(self, msg, line=None):
            return msg

    class Inliner:
        reporter = Reporter()

        def problematic(self, raw, text, msg):
            return ("problematic", raw)

    nodes_, msgs = ext.artifact_role("artifact", "{artifact}`pptc.pdf`", "pptc.pdf", 1, Inliner())
    assert msgs == ["{artifact} must name one of pptc-book.pdf, pptc-book-reproduction.zip; got 'pptc.pdf'."]
    (ref,), msgs = ext.artifact_role("artifact", "r", "the PDF <pptc-book.pdf>", 1, Inliner())
    assert msgs == [] and ref.astext() == "the PDF" and ref["pptc_artifact"] == "pptc-book.pdf"


def test_stream_merging_leaves_the_notebooks_outputs_as_executed():
    from myst_nb.core import render
    from myst_nb.core.utils import coalesce_streams
    from nbformat import from_dict

    outputs = [from_dict({"output_type": "stream", "name": "stdout", "text": "a\n"}),
               from_dict({"output_type": "stream", "name": "stdout", "text": "b\n"})]
    merged = ext._merge_copies(coalesce_streams)(outputs)
    assert [o["text"] for o in merged] == ["a\nb\n"]  # the page: one stream
    assert [o["text"] for o in outputs] == ["a\n", "b\n"]  # the notebook: as executed
    ext._patch_stream_merging()
    ext._patch_stream_merging()  # once only
    assert render.coalesce_streams.pptc_merges_copies
    assert render.coalesce_streams(outputs)[0]["text"] == "a\nb\n" and outputs[0]["text"] == "a\n"


# --------------------------------------------------------------------------- the tool's inputs
def _notebook(cells):
    return {"cells": cells, "metadata": {}, "nbformat": 4, "nbformat_minor": 5}


def _code(src, *texts):
    return {"cell_type": "code", "source": src, "metadata": {}, "execution_count": 1,
            "outputs": [{"output_type": "stream", "name": "stdout", "text": t} for t in texts]}


def test_a_missing_executed_notebook_is_refused_by_name(tmp_path):
    folder = tmp_path / "jupyter_execute" / "book"
    folder.mkdir(parents=True)
    (folder / "intro.ipynb").write_text(json.dumps(_notebook([])))
    (folder / "intro.glue.json").write_text("{}")
    got = bundle.notebook_files(tmp_path, ["intro"])
    assert got == {"notebooks/intro.ipynb": folder / "intro.ipynb", "notebooks/intro.glue.json": folder / "intro.glue.json"}
    with pytest.raises(bundle.BundleError, match=r"no executed notebook of 1 page\(s\) of _toc.yml .*: example1\. "
                                                 r"Build the book first: bash tools/book\.sh build"):
        bundle.notebook_files(tmp_path, ["intro", "example1"])


def test_the_toc_pages_that_are_notebooks(tmp_path):
    (tmp_path / "book").mkdir()
    for name in ("intro", "a", "b"):
        (tmp_path / "book" / f"{name}.ipynb").write_text("{}")
    (tmp_path / "book" / "refs.md").write_text("# refs\n")
    (tmp_path / "_toc.yml").write_text("format: jb-book\nroot: book/intro\nparts:\n  - caption: x\n    chapters:\n"
                                       "      - file: book/b\n      - file: book/refs\n  - chapters:\n"
                                       "      - file: book/a\n")
    assert bundle.toc_notebooks(tmp_path) == ["intro", "b", "a"]


def test_the_books_toc_lists_every_notebook_page():
    assert set(bundle.toc_notebooks(ROOT)) == {p.stem for p in (ROOT / "book").glob("*.ipynb")}


def _figures(folder, skip=(), missing_csv=None):
    folder.mkdir()
    for fig in bundle.FIGURES:
        if fig in skip:
            continue
        runs = [{"name": fig, "csv": f"{fig}__{fig}.csv"}]
        (folder / f"{fig}.json").write_text(json.dumps({"figure": fig, "runs": runs}))
        if fig != missing_csv:
            (folder / f"{fig}__{fig}.csv").write_text("t,e1\n0,1\n")
    return folder


def test_figure_data_missing_a_record_or_a_csv_is_refused(tmp_path):
    got = bundle.figure_files(_figures(tmp_path / "ok"))
    assert len(got) == 24 and "figures/fig12.json" in got
    with pytest.raises(bundle.BundleError, match=r"fig7\.json \(the record of fig7\) is missing\. Make it with: "
                                                 r"python -m pptc reproduce all --out"):
        bundle.figure_files(_figures(tmp_path / "a", skip=("fig7",)))
    with pytest.raises(bundle.BundleError, match=r"fig3__fig3\.csv \(run 'fig3' of fig3\) is missing"):
        bundle.figure_files(_figures(tmp_path / "b", missing_csv="fig3"))
    with pytest.raises(bundle.BundleError, match=r"no figure data: .* is not a folder"):
        bundle.figure_files(tmp_path / "none")


def test_missing_sweep_tables_are_refused_with_the_command_that_makes_them(tmp_path):
    with pytest.raises(bundle.BundleError, match=r"settling-T-1-\w{12}-\w{12}\.csv \(sweep_T Example 1\) is missing.*"
                                                 r"Make them with: bash tools/book\.sh sweeps"):
        bundle.sweep_files(tmp_path)


def test_a_build_of_other_code_is_refused(tmp_path):
    class Ext:
        BUILD_RECORD = "pptc-build.json"

        @staticmethod
        def provenance(root):
            return {"commit": COMMIT, "dirty": False, "pptc_source_hash": HASH, "date": "2026-12-24"}

    with pytest.raises(bundle.BundleError, match=r"no build record .*pptc-build\.json"):
        bundle.build_record(tmp_path, Ext)
    (tmp_path / "html").mkdir()
    record = tmp_path / "html" / "pptc-build.json"
    record.write_text(json.dumps({"commit": COMMIT, "dirty": False, "pptc_source_hash": "0" * 64, "date": "x"}))
    with pytest.raises(bundle.BundleError, match=r"built from pptc source 000000000000, the work tree's is f8a288d12b9d"):
        bundle.build_record(tmp_path, Ext)
    record.write_text(json.dumps({"commit": "1" * 40, "dirty": False, "pptc_source_hash": HASH, "date": "x"}))
    with pytest.raises(bundle.BundleError, match=r"built at commit 1{40}, the work tree is at bf02d17"):
        bundle.build_record(tmp_path, Ext)
    record.write_text(json.dumps({"commit": COMMIT, "dirty": False, "pptc_source_hash": HASH, "date": "2026-12-24"}))
    assert bundle.build_record(tmp_path, Ext)["dirty"] is False


def test_no_site_no_bundle(tmp_path, capsys):
    out = tmp_path / "b.zip"
    assert bundle.main(["--build", str(tmp_path), "--out", str(out)]) == 1
    assert "no bundle written: no built site" in capsys.readouterr().err
    assert not out.exists()


# --------------------------------------------------------------------------- checked outputs, the worked example
def test_checked_outputs_join_stream_chunks():
    nb = _notebook([_code("# NBVAL_CHECK_OUTPUT\nprint(1)", "a = 1\n", "b = 2\n"), _code("x = 1", "ignored\n"),
                    {"cell_type": "markdown", "source": "# NBVAL_CHECK_OUTPUT", "metadata": {}}])
    assert bundle.checked_outputs(nb) == [(0, "# NBVAL_CHECK_OUTPUT\nprint(1)", "a = 1\nb = 2\n")]


def _fig3(tmp_path, printed_stop="17.8", t_last=17.84):
    figures = tmp_path / "figures"
    figures.mkdir(parents=True)
    rows = [(0.0, 5.0, 4.2), (4.0, 0.02, 0.5), (10.0, -0.0142, 0.7), (t_last, 0.001, 0.976)]
    (figures / "fig3__fig3.csv").write_text("t,x1,x2,e1,hi2\n" + "".join(f"{t},0,{x2},{e},1\n" for t, e, x2 in rows))
    run = {"name": "fig3", "status": "boundary", "csv": "fig3__fig3.csv", "parameters": {"T": 4},
           "metrics": {"t_final": 17.84, "max_abs_e1_after_T": 0.02}}
    (figures / "fig3.json").write_text(json.dumps({"runs": [run]}))
    nb = tmp_path / "example1.ipynb"
    src = '# NBVAL_CHECK_OUTPUT\nr3 = results["fig3"]["fig3"]\nprint(...)'
    nb.write_text(json.dumps(_notebook([_code(src, f"fig3: boundary at t = {printed_stop} s\n",
                                              "  max |e_1| on [T, stop] = 0.02 (tolerance 0.109)\n")])))
    return nb, figures


def test_the_worked_example_is_read_from_the_files(tmp_path):
    ex = bundle.worked_example(*_fig3(tmp_path))
    assert ex["cell"] == 0 and ex["csv_max_abs_e1"] == 0.02 and ex["csv_t_last"] == 17.84
    assert ex["printed"] == ["fig3: boundary at t = 17.8 s", "  max |e_1| on [T, stop] = 0.02 (tolerance 0.109)"]
    text = bundle.readme({"commit": COMMIT, "dirty": False, "pptc_source_hash": HASH, "date": "2026-12-24"}, "top",
                         {"notebooks": 1, "figures": 2, "sweeps": 0}, ex)
    assert "notebooks/example1.ipynb`, cell 0" in text and f"git checkout {COMMIT}" in text
    assert "fig3: boundary at t = 17.8 s\n" in text


def test_a_worked_example_that_disagrees_with_its_record_is_refused(tmp_path):
    with pytest.raises(bundle.BundleError, match=r"printed .*17\.9.* but figures/fig3\.json gives stop time 17\.8"):
        bundle.worked_example(*_fig3(tmp_path / "a", printed_stop="17.9"))
    with pytest.raises(bundle.BundleError, match=r"does not give fig3\.json's numbers"):
        bundle.worked_example(*_fig3(tmp_path / "b", t_last=17.9))


# --------------------------------------------------------------------------- the archive
def test_the_manifest_holds_every_members_size_and_sha256_and_the_archive_is_deterministic(tmp_path):
    members = {"b/x.txt": b"hello\n", "a.json": b"{}", "README.md": b"# r\n"}
    prov = {"commit": COMMIT, "dirty": True, "pptc_source_hash": HASH, "date": "2026-12-24"}
    man = bundle.manifest(prov, members, {"s": "t.csv"}, ["intro"])
    assert [f["path"] for f in man["files"]] == ["README.md", "a.json", "b/x.txt"]
    assert man["files"][2] == {"path": "b/x.txt", "size": 6, "sha256": hashlib.sha256(b"hello\n").hexdigest()}
    assert (man["commit"], man["dirty"], man["pptc_source_hash"]) == (COMMIT, True, HASH)
    one, two = tmp_path / "1.zip", tmp_path / "2.zip"
    bundle.write_archive(one, "top", members, "2026-12-24")
    bundle.write_archive(two, "top", dict(reversed(list(members.items()))), "2026-12-24")
    assert one.read_bytes() == two.read_bytes()
    mask = os.umask(0o022)
    os.umask(mask)
    assert one.stat().st_mode & 0o777 == 0o666 & ~mask  # as any file written here, not mkstemp's 0600
    with zipfile.ZipFile(one) as z:
        assert z.namelist() == ["top/README.md", "top/a.json", "top/b/x.txt"]
        assert z.read("top/b/x.txt") == b"hello\n" and z.getinfo("top/a.json").date_time == (2026, 12, 24, 0, 0, 0)


def test_an_archive_that_fails_midway_leaves_nothing(tmp_path):
    out = tmp_path / "b.zip"
    with pytest.raises(TypeError):
        bundle.write_archive(out, "top", {"a": b"1", "b": None}, "2026-12-24")
    assert list(tmp_path.iterdir()) == []


def test_cpu_info_reads_model_and_processors():
    text = "processor\t: 0\nmodel name\t: Some CPU @ 2GHz\n\nprocessor\t: 1\nmodel name\t: Some CPU @ 2GHz\n"
    info = bundle.cpu_info(text)
    assert info["model"] == ["Some CPU @ 2GHz"] and info["processors_in_cpuinfo"] == 2
    assert info["os_cpu_count"] >= 1


# --------------------------------------------------------------------------- CITATION.cff
def test_citation_cff_has_the_structure_of_cff_1_2_0():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0"
    for key in ("message", "title"):
        assert isinstance(cff[key], str) and cff[key].strip(), key
    assert cff["type"] in ("software", "dataset")
    assert isinstance(cff["authors"], list) and cff["authors"]
    for person in cff["authors"] + [a for r in cff["references"] for a in r["authors"]]:
        assert isinstance(person, dict) and (person.get("name") or person.get("family-names")), person
    if sys.version_info >= (3, 11):
        import tomllib

        version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
        assert cff["version"] == version  # the package's version, not a second one
    dt.date.fromisoformat(cff["date-released"])
    assert ("license" in cff) == any(ROOT.glob("LICEN[CS]E*"))  # no license is invented
    (paper,) = [r for r in cff["references"] if "Prescribed-Time" in r["title"]]
    assert paper["type"] == "article"
    assert paper["title"] == ("A Novel Prescribed-Time Control Approach of State-Constrained High-Order "
                              "Nonlinear Systems")
    allowed = {"cff-version", "message", "type", "title", "abstract", "authors", "version", "date-released",
               "keywords", "references", "license", "repository-code", "url", "doi", "preferred-citation",
               "identifiers", "commit", "contact", "license-url", "repository", "repository-artifact"}
    assert set(cff) <= allowed, set(cff) - allowed
