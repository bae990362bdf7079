"""The PDF edition (``_build/html/pptc-book.pdf``, made by ``python tools/pdf_edition.py``) holds the book.

Read with poppler-utils (``pdftotext``, ``pdfinfo``, ``pdfimages``). What the PDF must hold is taken from
the book itself, never from a copy in this file: the paper's figures (``fig-paper-1`` ... ``fig-paper-12``),
the tables and the claims' verdicts as the html build shows them (``_build/html/book/*.html``), the
equation numbers from every ``\\tag{...}`` of the book's notebooks, the bibliography from
``book/references.bib``, the title from ``_config.yml``.

Matching: pdftotext breaks lines where Chromium did (and joins a hyphenated word's parts with a line
break), so both sides are compared with every whitespace removed and Unicode compatibility forms folded
(NFKC: a ligature is its letters); an expected text is its first :data:`PREFIX` characters up to the
first equation (the PDF has MathJax's glyphs where the html has TeX source).
"""
from __future__ import annotations

import importlib.util
import json
import re
import shutil
import subprocess
import sys
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("pdf_edition", ROOT / "tools" / "pdf_edition.py")
pdf_edition = importlib.util.module_from_spec(_spec)
sys.modules["pdf_edition"] = pdf_edition
_spec.loader.exec_module(pdf_edition)

PREFIX = 60  # characters (whitespace removed) of an expected text that must appear in the PDF
MAKE_HTML = "bash tools/book.sh build"
#: a page per document (each chapter starts a page) plus the title page and the contents is the least a
#: complete PDF can have; the book's 12 paper figures, its tables and listings need far more: fewer than
#: MIN_PAGES pages means whole chapters are missing (the edition of 2026-12 has about 225)
MIN_PAGES = 120
#: an equation number is set at the right end of its line: its right edge within this many points of the
#: column's right edge (MathJax right-aligns \tag; 30 pt is about three characters of slack)
TAG_SLACK_PT = 30.0


def _fold(text: str) -> str:
    return re.sub(r"\s+", "", unicodedata.normalize("NFKC", text))


# --------------------------------------------------------------------------- fixtures (module-scoped)
# build_dir, site_dir and the built PDF's pdf_path (a missing one fails naming its maker) are tests/editions/conftest.py's
@pytest.fixture(scope="module", autouse=True)
def _poppler():
    for tool in ("pdftotext", "pdfinfo", "pdfimages"):
        if shutil.which(tool) is None:
            pytest.fail(f"{tool} is not installed: apt-get install poppler-utils")


@pytest.fixture(scope="module")
def html_pages(site_dir) -> dict[str, "object"]:
    from bs4 import BeautifulSoup

    book = site_dir / "book"
    pages = sorted(book.glob("*.html")) if book.is_dir() else []
    if not pages:
        pytest.fail(f"no html pages in {book}: make them with {MAKE_HTML}")
    return {p.stem: BeautifulSoup(p.read_text(), "html.parser") for p in pages}


@pytest.fixture(scope="module")
def pdf_pages(pdf_path) -> list[str]:
    out = subprocess.run(["pdftotext", "-enc", "UTF-8", str(pdf_path), "-"], capture_output=True, text=True, check=True)
    return out.stdout.split("\f")


@pytest.fixture(scope="module")
def pdf_folded(pdf_pages) -> str:
    return _fold("".join(pdf_pages))


@pytest.fixture(scope="module")
def pdf_bbox(pdf_path) -> str:
    return subprocess.run(["pdftotext", "-bbox-layout", str(pdf_path), "-"], capture_output=True, text=True,
                          check=True).stdout


def _before_math(el) -> str:
    """The text of ``el`` up to its first equation (a Sphinx ``.math`` element or TeX delimiters)."""
    parts = []
    for node in el.descendants:
        if getattr(node, "name", None) and "math" in (node.get("class") or []):
            break
        if isinstance(node, str) and not any("math" in (p.get("class") or []) for p in node.parents if p.name):
            parts.append(str(node))
    text = "".join(parts)
    return re.split(r"\\\(|\$", text)[0]


def _expect(text: str) -> str:
    return _fold(text)[:PREFIX]


# --------------------------------------------------------------------------- the tests
def test_title_and_length(pdf_path, html_pages):
    info = subprocess.run(["pdfinfo", str(pdf_path)], capture_output=True, text=True, check=True).stdout
    title = re.search(r"^Title:\s*(.*)$", info, re.M)
    want = pdf_edition.config_title((ROOT / "_config.yml").read_text())
    assert title and title.group(1).strip() == want, f"PDF title {title.group(1) if title else None!r}, want {want!r}"
    pages = int(re.search(r"^Pages:\s*(\d+)", info, re.M).group(1))
    least = max(MIN_PAGES, len(html_pages) + 2)
    assert pages >= least, f"the PDF has {pages} pages, fewer than {least}: chapters are missing"
    size = re.search(r"^Page size:\s*([\d.]+) x ([\d.]+)", info, re.M)
    assert abs(float(size.group(1)) - pdf_edition.A4_PT[0]) < 2, f"page size {size.group(0)} is not A4"


def test_every_paper_figure_with_its_caption_and_image(html_pages, pdf_pages, pdf_path):
    images = subprocess.run(["pdfimages", "-list", str(pdf_path)], capture_output=True, text=True, check=True).stdout
    image_pages = {int(line.split()[0]) for line in images.splitlines()[2:] if line.split()}
    folded_pages = [_fold(p) for p in pdf_pages]
    missing = []
    for n in range(1, 13):
        fig = next((s.find(id=f"fig-paper-{n}") for s in html_pages.values() if s.find(id=f"fig-paper-{n}")), None)
        if fig is None:
            pytest.fail(f"the html build has no figure fig-paper-{n} (book/README.md: each paper figure is on one page)")
        cap = fig.find("figcaption")
        number = cap.find(class_="caption-number").get_text()
        text = _expect(number + _before_math(cap.find(class_="caption-text")))
        assert len(text) >= 20, f"fig-paper-{n}: caption prefix {text!r} is too short to look for"
        where = [k + 1 for k, p in enumerate(folded_pages) if text in p]
        if not where:
            missing.append(f"Fig. {n} ({number.strip()}): caption {text!r} not in the PDF")
        elif not any(k in image_pages or k - 1 in image_pages for k in where):
            missing.append(f"Fig. {n}: caption on page(s) {where}, but no image on that page or the one before")
    assert not missing, "paper figures missing from the PDF:\n" + "\n".join(missing)


def test_every_equation_number_on_the_right(pdf_bbox):
    tags = sorted({t for p in (ROOT / "book").glob("*.ipynb")
                   for t in re.findall(r"\\\\tag\{([^}]+)\}", p.read_text())})
    assert len(tags) >= 49, f"only {len(tags)} \\tag{{...}} found in book/*.ipynb: {tags}"
    right = pdf_edition.A4_PT[0] - pdf_edition.MARGINS_MM["right"] * pdf_edition.MM_PT
    at_right = set()
    for m in re.finditer(r'<word xMin="[\d.\-]+" yMin="[\d.\-]+" xMax="([\d.\-]+)" yMax="[\d.\-]+">\(([^<)]+)\)</word>',
                         pdf_bbox):
        if float(m.group(1)) >= right - TAG_SLACK_PT:
            at_right.add(m.group(2))
    missing = [t for t in tags if t not in at_right]
    assert not missing, f"equation number(s) not printed at the right of an equation: {', '.join(f'({t})' for t in missing)}"


def test_every_table_caption(html_pages, pdf_folded):
    captions = [(page, c) for page, s in html_pages.items() for c in s.select("table > caption")
                if c.find(class_="caption-number") and c.find(class_="caption-number").get_text().startswith("Table")]
    assert captions, "the html build has no numbered table (Table N.M): nothing to look for"
    missing = []
    for page, c in captions:
        want = _expect(c.find(class_="caption-number").get_text() + _before_math(c.find(class_="caption-text") or c))
        if want not in pdf_folded:
            missing.append(f"{page}: {want!r}")
    assert not missing, f"{len(missing)} of {len(captions)} table captions missing from the PDF:\n" + "\n".join(missing)


def test_every_verdict_sentence(html_pages, pdf_folded):
    claims = html_pages.get("claims")
    if claims is None:
        pytest.fail("the html build has no book/claims.html")
    cards = claims.select("div.pptc-claim")
    assert len(cards) >= 20, f"only {len(cards)} claim cards on the claims page"
    missing = []
    for card in cards:
        ps = card.find_all("p", recursive=False)
        # a card is the claim (its first paragraph: name, where, what the paper says) and the verdict with
        # its numbers (the second)
        name = ps[0].find("code").get_text() if ps and ps[0].find("code") else card.get_text(" ")[:40]
        if len(ps) < 2:
            missing.append(f"{name}: no verdict paragraph in the html card")
            continue
        verdict = ps[1]
        want = _expect(_before_math(verdict))
        if want not in pdf_folded:
            missing.append(f"{name}: {want!r}")
    assert not missing, f"{len(missing)} of {len(cards)} verdicts missing from the PDF:\n" + "\n".join(missing)


def test_every_bibliography_entry(pdf_pages):
    bib = (ROOT / "book" / "references.bib").read_text()
    entries = re.findall(r"@\w+\{\s*([^,\s]+)\s*,(.*?)\n\}", bib, re.S)
    assert entries, "book/references.bib has no entries"
    # the list is the book's last chapter: from the last page that names it to the end
    starts = [k for k, p in enumerate(pdf_pages) if "References" in p]
    assert starts, "no page of the PDF is titled References"
    tail = _fold("".join(pdf_pages[starts[-1]:]))
    missing = []
    for key, body in entries:
        short = re.search(r"shorthand\s*=\s*\{([^}]*)\}", body)
        text = re.search(r"\b(?:title|note)\s*=\s*\{(.*?)\},?\s*\n", body + "\n", re.S)
        label = f"[{short.group(1)}]" if short else key
        want = _fold(re.sub(r"[{}]", "", text.group(1)))[:40] if text else ""
        if label not in tail or want not in tail:
            missing.append(f"{key} {label}: {want!r}")
    assert not missing, "bibliography entries missing from the PDF:\n" + "\n".join(missing)


def test_no_unresolved_reference(pdf_pages):
    bad = []
    marks = ("??", "{numref}", "{ref}", "{eq}", "{glue:", "{cite}", "{prf:ref}", "{doc}", "\\tag{", "$$", "\\(")
    for k, page in enumerate(pdf_pages, 1):
        for m in marks:
            if m in page:
                i = page.index(m)
                bad.append(f"page {k}: {m!r} in {page[max(0, i - 40):i + 40]!r}")
    assert not bad, "unresolved references or raw markup in the PDF:\n" + "\n".join(bad[:20])


def test_no_text_beyond_the_right_margin(pdf_bbox):
    over = pdf_edition.overflowing_words(pdf_bbox, pdf_edition.MARGINS_MM["right"] * pdf_edition.MM_PT)
    assert not over, (f"{len(over)} word(s) beyond the right margin (more than {pdf_edition.OVERFLOW_TOLERANCE_PT} pt):\n"
                      + "\n".join(f"page {o.page}: {o.word!r} ends at {o.x_max:.1f} pt (margin {o.limit:.1f})"
                                  for o in over[:20]))


def test_links_are_internal(pdf_path):
    data = pdf_path.read_bytes()
    local = re.findall(rb"/URI\s*\((http://127\.0\.0\.1[^)]*)\)", data)
    assert not local, f"{len(local)} link(s) point at the print server, dead in the PDF: {local[:3]}"
    internal = len(re.findall(rb"/Dest\b", data))
    assert internal >= 100, f"only {internal} internal links in the PDF (the contents and cross-references make hundreds)"


def test_whatifs_say_what_paper_cannot_do(pdf_pages, html_pages):
    soup = html_pages.get("whatifs")
    if soup is None:
        pytest.fail("the html build has no book/whatifs.html")
    note = soup.select_one(".pptc-print-only")
    assert note is not None, "book/whatifs.ipynb has no pptc-print-only note for the PDF edition"
    want = _expect(note.get_text(" "))
    assert want in _fold("".join(pdf_pages)), f"the what-ifs' print note {want!r} is not in the PDF"
    assert note.get_text() and "default" in note.get_text(), "the print note does not say which state is shown"


def _whatif_defaults(soup) -> list[str]:
    """The label each precomputed what-if shows before a slider moves, read from the page's saved widget
    state: a ``Stack`` of positions, linked (``jslink``) from its slider's ``index``, each position a box
    holding an HTML label of class ``pptc-whatif-label``; the shown position is the slider's index."""
    import html as _html

    tag = soup.find("script", type="application/vnd.jupyter.widget-state+json")
    if tag is None:
        pytest.fail("book/whatifs.html holds no saved widget state")
    state = json.loads(tag.string)["state"]
    ref = lambda v: v.removeprefix("IPY_MODEL_") if isinstance(v, str) else None  # noqa: E731
    linked = {}
    for m in state.values():
        if m["model_name"] == "LinkModel":
            (src, src_attr), (dst, dst_attr) = m["state"]["source"], m["state"]["target"]
            if dst_attr == "selected_index":
                linked[ref(dst)] = state[ref(src)]["state"].get(src_attr)

    def label(mid):
        m = state[mid]
        if "pptc-whatif-label" in (m["state"].get("_dom_classes") or []):
            return m["state"]["value"]
        for child in m["state"].get("children") or []:
            found = label(ref(child))
            if found:
                return found
        return None

    out = []
    for mid, m in state.items():
        if m["model_name"] != "StackModel":
            continue
        index = linked.get(mid, m["state"].get("selected_index"))
        text = label(ref(m["state"]["children"][int(index)]))
        assert text, f"what-if stack {mid}: its shown position has no pptc-whatif-label"
        out.append(re.sub(r"<[^>]+>", "", _html.unescape(text)).split("(grey")[0].split("(the base")[0].strip())
    return out


def test_each_whatif_prints_its_default_position(html_pages, pdf_folded):
    soup = html_pages.get("whatifs")
    if soup is None:
        pytest.fail("the html build has no book/whatifs.html")
    defaults = _whatif_defaults(soup)
    assert len(defaults) >= 10, f"only {len(defaults)} precomputed what-ifs in book/whatifs.html"
    missing = [d for d in defaults if _fold(d) not in pdf_folded]
    assert not missing, "what-if default positions not printed in the PDF:\n" + "\n".join(missing)
