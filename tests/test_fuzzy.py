"""pptc.fuzzy: the normalised Gaussian basis of Lemma 2."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pptc.core.fuzzy import FuzzyBasis, basis, basis_norm2


def _centres_widths(rng, m, d):
    return rng.uniform(-3, 3, (m, d)), rng.uniform(0.5, 3.0, m)


@pytest.mark.parametrize("m, d", [(1, 1), (3, 2), (7, 4), (12, 5)])
def test_basis_sums_to_one_and_is_nonnegative(rng, m, d):
    c, w = _centres_widths(rng, m, d)
    Z = rng.uniform(-5, 5, (300, d))
    P = basis(Z, c, w)
    assert P.shape == (300, m)
    assert np.all(P >= 0)
    np.testing.assert_allclose(P.sum(axis=-1), 1.0, rtol=0, atol=1e-14)


def test_basis_matches_lemma2_formula(rng):
    m, d = 5, 3
    c, w = _centres_widths(rng, m, d)
    Z = rng.uniform(-2, 2, (50, d))
    raw = np.exp(-((Z[:, None, :] - c[None]) ** 2).sum(-1) / w**2)
    np.testing.assert_allclose(basis(Z, c, w), raw / raw.sum(-1, keepdims=True), rtol=1e-12)


@pytest.mark.parametrize("far", [1e3, 1e6, -1e6])
def test_basis_finite_far_from_every_centre(rng, far):
    m, d = 7, 3
    c, w = _centres_widths(rng, m, d)
    Z = np.full((4, d), far)
    Z[1, 0] = -far
    Z[2] = far * rng.uniform(0.5, 1.0, d)
    P = basis(Z, c, w)
    assert np.all(np.isfinite(P))
    assert np.all(P >= 0)
    np.testing.assert_allclose(P.sum(axis=-1), 1.0, rtol=0, atol=1e-14)
    n2 = basis_norm2(Z, c, w)
    assert np.all(np.isfinite(n2))
    fb = FuzzyBasis()
    for z in Z:
        v = fb.norm2(list(z))
        assert math.isfinite(v) and 1 / 7 - 1e-15 <= v <= 1 + 1e-15


@pytest.mark.parametrize("levels, width", [
    ((-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0), 2.0),  # the library's default
    ((-1.0, 0.5, 2.0), 0.7),
    ((0.0,), 1.0),
    ((-5.0, -1.0, 0.0, 0.25, 4.0, 9.0), 3.5),
])
def test_fuzzybasis_norm2_equals_basis_norm2(rng, levels, width):
    fb = FuzzyBasis(levels, width)
    for d in (1, 3, 4):
        Z = rng.uniform(-6, 6, (100, d))
        Z[:3] = np.array([1e6, -1e6, 0.0])[:, None]  # far from every centre, and at the origin
        c = fb.centres(d)
        assert c.shape == (len(levels), d)
        np.testing.assert_array_equal(c, np.repeat(np.asarray(levels)[:, None], d, axis=1))
        vec = basis_norm2(Z, c, np.full(len(levels), width))
        sc = np.array([fb.norm2(list(z)) for z in Z])
        np.testing.assert_allclose(sc, vec, rtol=1e-12, atol=0)
        m = len(levels)
        assert np.all(vec >= 1 / m - 1e-15) and np.all(vec <= 1 + 1e-15)


def test_norm2_bounds_are_attained():
    """||Pi||^2 = 1/m for equidistant centres; -> 1 when one rule dominates."""
    fb = FuzzyBasis((-1.0, 1.0), 1.0)
    assert fb.norm2([0.0]) == pytest.approx(0.5, rel=1e-15)  # both rules equal
    assert fb.norm2([50.0]) == pytest.approx(1.0, rel=1e-12)  # only the rule at 1 counts
    c = np.array([[-1.0], [1.0]])
    assert basis_norm2(np.array([0.0]), c, np.ones(2)) == pytest.approx(0.5, rel=1e-15)


@pytest.mark.parametrize("kw, match", [
    (dict(levels=()), r"`levels` must be a non-empty sequence of finite numbers; got levels=\(\)"),
    (dict(levels=(0.0, math.nan)), r"`levels` must be a non-empty sequence of finite numbers"),
    (dict(width=0.0), r"`width` must be positive and finite; got width=0\.0"),
    (dict(width=-2.0), r"`width` must be positive and finite; got width=-2\.0"),
    (dict(width=math.inf), r"`width` must be positive and finite; got width=inf"),
])
def test_fuzzybasis_bad_input(kw, match):
    with pytest.raises(ValueError, match=match):
        FuzzyBasis(**kw)
