"""Fixtures of the tests that read what the build made: the PDF edition and the reproduction bundle.

These tests run after the book is built (``./run.sh test`` runs them as the stage after the browser check;
the unit stage leaves this folder out). A missing artifact fails with the command that makes it: a
check of the editions that skipped when they are absent would pass on a build that made neither.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

# what makes each artifact, named in the failure when it is missing
MAKERS = {
    "html": "bash tools/book.sh build",
    "pptc-book.pdf": "bash tools/book.sh pdf (after the html build)",
    "pptc-book-reproduction.zip": "bash tools/book.sh bundle (after the html build and python -m pptc reproduce all)",
}


@pytest.fixture(scope="session")
def build_dir() -> Path:
    """The build folder: ``$PPTC_BUILD_DIR``, default ``<repo>/_build``."""
    d = Path(os.environ.get("PPTC_BUILD_DIR", REPO / "_build")).resolve()
    if not (d / "html").is_dir():
        pytest.fail(f"no built book in {d}: make it with {MAKERS['html']} (or set PPTC_BUILD_DIR)")
    return d


@pytest.fixture(scope="session")
def site_dir(build_dir: Path) -> Path:
    return build_dir / "html"


def artifact(site: Path, name: str) -> Path:
    """The artifact ``name`` of the served site, or a failure naming the command that makes it."""
    p = site / name
    if not p.is_file() or p.stat().st_size == 0:
        pytest.fail(f"{p} is missing or empty: make it with {MAKERS.get(name, '?')}")
    return p


@pytest.fixture(scope="session")
def pdf_path(site_dir: Path) -> Path:
    return artifact(site_dir, "pptc-book.pdf")


@pytest.fixture(scope="session")
def bundle_path(site_dir: Path) -> Path:
    return artifact(site_dir, "pptc-book-reproduction.zip")
