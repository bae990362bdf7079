"""The PDF edition's tool (tools/pdf_edition.py): its pure pieces on small synthetic inputs.

The PDF itself is checked by tests/editions/test_pdf.py, after a build.
"""
from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("pdf_edition", ROOT / "tools" / "pdf_edition.py")
E = importlib.util.module_from_spec(_spec)
sys.modules["pdf_edition"] = E  # dataclasses look their module up there
_spec.loader.exec_module(E)


def _bbox(*pages):
    """A pdftotext -bbox-layout document: each page a (width, [(word, xMin, xMax), ...])."""
    body = []
    for width, words in pages:
        ws = "".join(f'<word xMin="{a}" yMin="10" xMax="{b}" yMax="20">{w}</word>' for w, a, b in words)
        body.append(f'<page width="{width}" height="842"><flow><block><line>{ws}</line></block></flow></page>')
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE html PUBLIC "-//W3C//DTD XHTML 1.0 Transitional//EN" '
            '"http://www.w3.org/TR/xhtml1/DTD/xhtml1-transitional.dtd">\n<html xmlns="http://www.w3.org/1999/xhtml">'
            '<head><title></title></head><body><doc>' + "".join(body) + "</doc></body></html>")


# --------------------------------------------------------------------------- overflow detector
def test_overflow_flags_a_word_beyond_the_margin_and_names_its_page():
    doc = _bbox((600, [("inside", 50, 540)]), (600, [("fits", 50, 551.0), ("cut", 500, 552.5)]))
    over = E.overflowing_words(doc, right_margin_pt=50, tolerance_pt=1.0)
    assert [(o.page, o.word) for o in over] == [(2, "cut")]
    assert over[0].limit == 550 and over[0].x_max == 552.5


def test_overflow_tolerance_is_applied_and_zero_is_strict():
    doc = _bbox((600, [("edge", 500, 550.5)]))
    assert E.overflowing_words(doc, 50, 1.0) == []
    assert [o.word for o in E.overflowing_words(doc, 50, 0.0)] == ["edge"]


def test_overflow_skips_a_glyph_box_wider_than_the_page():
    # MathJax's stretched rules come out of pdftotext as one dash spanning thousands of points
    doc = _bbox((600, [("\u2013", -1159.5, 2181.6), ("real", 540, 580)]))
    assert [o.word for o in E.overflowing_words(doc, 50)] == ["real"]


def test_overflow_reads_entities_pdftotext_writes():
    doc = _bbox((600, [("a&amp;b", 0, 100), ("&lt;x&gt;", 560, 590)]))
    assert [o.word for o in E.overflowing_words(doc, 20)] == ["<x>"]


@pytest.mark.parametrize("margin, tol", [(-1, 1), (10, -0.5)])
def test_overflow_rejects_negative_margins(margin, tol):
    with pytest.raises(ValueError, match="must be >= 0"):
        E.overflowing_words(_bbox((600, [])), margin, tol)


def test_overflow_rejects_a_document_without_pages():
    with pytest.raises(ValueError, match="no <page> element"):
        E.overflowing_words("<html><body><doc></doc></body></html>", 10)


# --------------------------------------------------------------------------- the build log
def test_log_of_a_build_that_reused_the_environment():
    log = "\x1b[01mupdating environment: \x1b[39;49;00m0 added, 0 changed, 0 removed\nbuild succeeded."
    run = E.parse_sphinx_log(log)
    assert (run.added, run.changed, run.removed, run.executed, run.reread) == (0, 0, 0, (), 0)


def test_log_of_a_build_that_executed_notebooks():
    log = ("updating environment: [new config] 3 added, 1 changed, 0 removed\n"
           "/repo/book/a.ipynb: Executing notebook using local CWD [mystnb]\n"
           "/repo/book/b.ipynb: Executing notebook using local CWD [mystnb]\n")
    run = E.parse_sphinx_log(log)
    assert run.reread == 4 and run.executed == ("/repo/book/a.ipynb", "/repo/book/b.ipynb")


def test_a_log_that_is_not_sphinx_is_an_error():
    with pytest.raises(ValueError, match="no 'updating environment"):
        E.parse_sphinx_log("Traceback (most recent call last):\n")


# --------------------------------------------------------------------------- the print page
_VIEW = '<script type="application/vnd.jupyter.widget-view+json">{"model_id": "%s", "version_major": 2}</script>'
_STATE = {"version_major": 2, "version_minor": 0, "state": {"m1": {"model_name": "SliderModel"}}}
_WIDGET_PAGE = (f'<html><head><script type="application/vnd.jupyter.widget-state+json">{json.dumps(_STATE)}</script>'
                '<script src="../_static/widgets/embed.js?v=1"></script></head><body></body></html>')


def test_widget_states_come_with_the_manager_script_at_the_root():
    states, scripts = E.widget_states({"whatifs.html": _WIDGET_PAGE, "intro.html": "<html></html>"})
    assert [json.loads(s) for s in states] == [_STATE]
    assert scripts == ['<script src="_static/widgets/embed.js?v=1"></script>']


def test_print_page_links_in_page_and_inserts_the_state():
    single = ('<html><head><script src="searchindex.js"></script></head><body>'
              '<a href="book/intro.html#eq-6">(6)</a><a href="#x">x</a>' + _VIEW % "m1" + "</body></html>")
    states, scripts = E.widget_states({"w": _WIDGET_PAGE})
    out = E.print_page(single, "book/intro.html", states, scripts, css="_static/pptc-print.css")
    assert 'href="#eq-6"' in out and "book/intro.html#" not in out
    assert "searchindex.js" not in out
    head = out.split("</head>")[0]
    assert "widget-state+json" in head and "_static/widgets/embed.js" in head and "pptc-print.css" in head


def test_print_page_fails_when_a_view_has_no_state():
    single = "<html><head></head><body>" + _VIEW % "m2" + "</body></html>"
    states, scripts = E.widget_states({"w": _WIDGET_PAGE})
    with pytest.raises(E.EditionError, match="1 widget view.*no saved state.*m2"):
        E.print_page(single, "book/intro.html", states, scripts)


def test_print_page_leaves_a_page_with_its_own_state_alone():
    single = f"<html><head>{_WIDGET_PAGE.split('<head>')[1].split('</head>')[0]}</head><body>{_VIEW % 'm1'}</body></html>"
    assert E.print_page(single, "book/intro.html", [], []) == single


# --------------------------------------------------------------------------- sources of the title page
def test_bib_title_and_config_title():
    bib = "@misc{other,\n  title = {No},\n}\n@misc{paper,\n  shorthand = {Paper},\n  title = {{A Novel\n  Approach}},\n}\n"
    assert E.bib_title(bib) == "A Novel Approach"
    with pytest.raises(ValueError, match="no entry 'missing'"):
        E.bib_title(bib, "missing")
    assert E.config_title('# c\ntitle: "A: b"\nauthor: x\n') == "A: b"
    with pytest.raises(ValueError, match="no title"):
        E.config_title("author: x\n")


def test_root_page_reads_the_redirect(tmp_path):
    (tmp_path / "index.html").write_text('<meta http-equiv="Refresh" content="0; url=book/intro.html" />')
    assert E.root_page(tmp_path) == "book/intro.html"
    (tmp_path / "index.html").write_text("<html></html>")
    with pytest.raises(E.EditionError, match="does not redirect"):
        E.root_page(tmp_path)


def test_page_count_reads_the_page_tree():
    pdf = b"%PDF-1.4\n1 0 obj << /Type /Pages /Kids [3 0 R] /Count 227 >> endobj\n2 0 obj << /Type /Outlines /Count 5 >>"
    assert E.page_count(pdf) == 227
    with pytest.raises(ValueError, match="no page tree"):
        E.page_count(b"%PDF-1.4\n")


# --------------------------------------------------------------------------- the command line
def test_bad_options_exit_2_naming_the_option(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        E.main(["--build", str(tmp_path / "nowhere")])
    assert exc.value.code == 2 and "--build: no folder" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        E.main(["--build", str(tmp_path), "--timeout", "0"])
    assert exc.value.code == 2 and "--timeout must be a positive" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        E.main(["--build", str(tmp_path), "--out", str(tmp_path / "no" / "x.pdf")])
    assert exc.value.code == 2 and "--out: the folder" in capsys.readouterr().err


def test_a_build_folder_without_an_environment_fails_with_the_command(tmp_path, capsys):
    build = tmp_path / "_build"
    (build / "html").mkdir(parents=True)
    assert E.main(["--build", str(build)]) == 1
    assert "bash tools/book.sh build" in capsys.readouterr().err


def test_a_build_folder_not_named_build_is_refused(tmp_path, capsys):
    (tmp_path / "html").mkdir()
    assert E.main(["--build", str(tmp_path)]) == 1
    assert "named _build" in capsys.readouterr().err
