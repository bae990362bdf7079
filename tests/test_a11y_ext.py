"""book/_ext/pptc_a11y.py: a captioned figure's image gets its caption as alt text (issue 15)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from docutils import nodes
from docutils.frontend import get_default_settings
from docutils.utils import new_document

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("pptc_a11y", ROOT / "book" / "_ext" / "pptc_a11y.py")
A = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(A)


def _doc(*figures):
    doc = new_document("t", get_default_settings())
    for fig in figures:
        doc += fig
    return doc


def _figure(caption, alt=None):
    img = nodes.image(uri="_images/abc123.png", **({"alt": alt} if alt is not None else {}))
    fig = nodes.figure("", img)
    if caption is not None:
        fig += nodes.caption(caption, caption)
    return fig, img


def test_a_captioned_figure_gets_its_caption_as_alt_and_an_explicit_alt_stays():
    cap = "Fig. 3, recomputed: x_1 and its   time-varying constraints over 0-10 s."
    (f1, i1), (f2, i2), (f3, i3) = _figure(cap), _figure("Fig. 5", alt="as the author wrote it"), _figure(None)
    assert A.add_figure_alts(_doc(f1, f2, f3)) == 1
    assert i1["alt"] == "Fig. 3, recomputed: x_1 and its time-varying constraints over 0-10 s."
    assert i2["alt"] == "as the author wrote it" and "alt" not in i3  # no caption: nothing to say (the check fails it)


def test_a_long_caption_is_cut_at_a_word():
    long = "Fig. 11, recomputed: " + " ".join(f"word{k}" for k in range(200))
    alt = A.caption_alt(long, limit=60)
    assert len(alt) <= 60 and alt.endswith(" …") and alt.startswith("Fig. 11, recomputed: word0")
    assert not alt[:-2].endswith(("word", "wor"))  # cut between words, not inside one
    assert A.caption_alt("short caption") == "short caption"


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="text: a caption with no words"):
        A.caption_alt("   ")
    with pytest.raises(ValueError, match="limit must be an integer of at least 20"):
        A.caption_alt("a caption", limit=5)
