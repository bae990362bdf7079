"""Normalised Gaussian fuzzy basis of Lemma 2.

``Pi(Z) = [Pi_1(Z), ..., Pi_m(Z)] / sum_j Pi_j(Z)``, ``Pi_j(Z) = exp(-|Z - c_j|^2 / iota_j^2)``.
The sum runs over the m rules (the paper prints ``sum_{i=1}^n``, a misprint). Computed with
the largest exponent subtracted first, so it stays finite and sums to one however far Z
lies from every centre.

The width is iota_j itself, squared in the exponent. A basis written differently converts as

==============================================  =====================================================
your basis                                      this library
==============================================  =====================================================
``exp(-|Z - c|^2 / iota^2)``                    ``FuzzyBasis(width=iota)``
``exp(-|Z - c|^2 / w)``                         ``FuzzyBasis.from_denominator(w)`` (iota = sqrt(w))
``exp(-|Z - c|^2 / (2 s^2))`` (a Gaussian, s)   ``FuzzyBasis.from_std(s)`` (iota = sqrt(2) s)
==============================================  =====================================================
"""
# erratum: lemma2
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .functions import real, real_array

__all__ = ["FuzzyBasis", "basis", "basis_norm2"]

WIDTH_RANGE = (1e-150, 1e150)  # iota_j with iota_j^2 a normal double (no underflow, no overflow)
LEVEL_MAX = 1e100  # |c_j| with |c_j|^2 d finite


def _check_widths(widths, name="width", m=None):
    """One width iota or one per rule: positive, finite, within WIDTH_RANGE. Returns a float array."""
    w = real_array(widths, name)
    if w.ndim > 1 or (m is not None and w.ndim == 1 and w.size not in (1, m)) or w.size == 0:
        raise ValueError(f"`{name}` must be one number or one per rule ({m}); got {name}={widths!r}.")
    if not np.all(np.isfinite(w) & (w > 0)):
        raise ValueError(f"`{name}` must be positive and finite; got {name}={widths!r}.")
    if not np.all((w >= WIDTH_RANGE[0]) & (w <= WIDTH_RANGE[1])):
        raise ValueError(f"`{name}` must lie in [{WIDTH_RANGE[0]:g}, {WIDTH_RANGE[1]:g}] (iota^2 of Lemma 2 must "
                         f"neither underflow nor overflow); got {name}={widths!r}.")
    return w


def basis(Z, centres, widths):
    """Normalised basis vector(s) of Lemma 2.

    Parameters
    ----------
    Z : array (..., d)
        Inputs.
    centres : array (m, d)
        Centre vectors c_j.
    widths : float or array (m,)
        Spreads iota_j > 0 of ``exp(-|Z - c_j|^2 / iota_j^2)`` (squared in the exponent).

    Returns
    -------
    array (..., m), nonnegative, summing to one along the last axis.

    Raises
    ------
    ValueError
        for non-real entries, a width that is not positive and finite (0, negative, NaN), or
        shapes that do not match.
    """
    # erratum: lemma2
    Z = real_array(Z, "Z")
    c = real_array(centres, "centres")
    if c.ndim != 2 or c.shape[0] == 0 or not np.all(np.isfinite(c)):
        raise ValueError(f"`centres` must be a finite (m, d) array with m >= 1; got an array of shape {c.shape}.")
    if Z.ndim == 0 or Z.shape[-1] != c.shape[1]:
        raise ValueError(f"`Z` must have d = {c.shape[1]} entries along its last axis (the centres' d); "
                         f"got an array of shape {Z.shape}.")
    w = _check_widths(widths, "widths", c.shape[0])
    d2 = ((Z[..., None, :] - c) ** 2).sum(axis=-1)
    a = -d2 / w**2
    a = a - a.max(axis=-1, keepdims=True)
    e = np.exp(a)
    return e / e.sum(axis=-1, keepdims=True)


def basis_norm2(Z, centres, widths):
    """``||Pi(Z)||^2``, which is all that (25)-(26) use; lies in [1/m, 1]."""
    P = basis(Z, centres, widths)
    return (P**2).sum(axis=-1)


@dataclass(frozen=True)
class FuzzyBasis:
    """The fuzzy logic system's basis: m rules with centres ``c_j = level_j * (1, ..., 1)``.

    ``Pi_j(Z) = exp(-|Z - c_j|^2 / iota_j^2)`` with ``iota_j = width`` (or ``width[j]``): the width
    is iota, squared in the exponent. For a basis written ``exp(-|Z - c|^2 / w)`` use
    :meth:`from_denominator` (iota = sqrt(w)); for ``exp(-|Z - c|^2 / (2 s^2))``, :meth:`from_std`.

    The paper gives neither the rule count, the centres nor the widths. Our choice (stated in
    every scenario): m = 7 rules, levels -3, -2, ..., 3 along the diagonal of the input space,
    every spread iota_j = 2. ``||Pi||^2`` enters only through Psi_i and the adaptive law (26).

    Parameters
    ----------
    levels : sequence of m finite numbers
        Centre levels l_j (|l_j| <= 1e100); the centre of rule j for d inputs is l_j (1, ..., 1).
    width : float or sequence of m floats
        iota_j, one for every rule or one per rule, in [1e-150, 1e150] (iota^2 must be a normal
        double).
    """

    levels: tuple = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)  # centre levels (chosen)
    width: float | tuple = 2.0  # spread iota_j of exp(-|Z - c_j|^2 / iota_j^2) (chosen); one, or one per rule
    _iw2: object = field(init=False, repr=False, compare=False, default=None)
    _pairs: dict = field(init=False, repr=False, compare=False, default=None)  # d -> ((2 l_j, d l_j^2), ...)

    def __post_init__(self):
        lv = self.levels
        ok = not isinstance(lv, (str, bytes)) and hasattr(lv, "__len__") and len(lv) > 0
        try:
            lv = tuple(real(v, "levels") for v in lv) if ok else ()
        except ValueError:
            ok = False
        if not ok or not all(math.isfinite(v) for v in lv):
            raise ValueError(f"`levels` must be a non-empty sequence of finite numbers; got levels={self.levels!r}.")
        if any(abs(v) > LEVEL_MAX for v in lv):
            raise ValueError(f"`levels` must lie within +-{LEVEL_MAX:g} (|c_j|^2 must stay finite); "
                             f"got levels={self.levels!r}.")
        object.__setattr__(self, "levels", lv)
        object.__setattr__(self, "_pairs", {})
        w = _check_widths(self.width, "width", len(lv))
        if w.ndim == 0:
            wf = float(w)
            object.__setattr__(self, "width", wf)
            object.__setattr__(self, "_iw2", 1.0 / (wf * wf))  # one width: the fast path of norm2
        else:
            wt = tuple(float(v) for v in np.broadcast_to(w, (len(lv),)))
            object.__setattr__(self, "width", wt)
            object.__setattr__(self, "_iw2", tuple(1.0 / (v * v) for v in wt))

    @classmethod
    def from_denominator(cls, w, levels=None) -> "FuzzyBasis":
        """The basis ``exp(-|Z - c_j|^2 / w_j)``: iota_j = sqrt(w_j). ``w`` is one number or one per rule."""
        w = _check_widths(w, "w")
        kw = {} if levels is None else {"levels": levels}
        return cls(width=float(np.sqrt(w)) if w.ndim == 0 else tuple(np.sqrt(w).tolist()), **kw)

    @classmethod
    def from_std(cls, s, levels=None) -> "FuzzyBasis":
        """The Gaussian ``exp(-|Z - c_j|^2 / (2 s_j^2))``: iota_j = sqrt(2) s_j. ``s`` is one number or one per rule."""
        s = _check_widths(s, "s")
        kw = {} if levels is None else {"levels": levels}
        return cls(width=float(math.sqrt(2.0) * s) if s.ndim == 0 else tuple((math.sqrt(2.0) * s).tolist()), **kw)

    @property
    def widths(self) -> np.ndarray:
        """iota_j for every rule, an (m,) array."""
        return np.broadcast_to(np.asarray(self.width, dtype=float), (len(self.levels),)).copy()

    def centres(self, d: int) -> np.ndarray:
        """The (m, d) centre matrix for d inputs."""
        return np.repeat(np.asarray(self.levels)[:, None], d, axis=1)

    def norm2(self, Z) -> float:
        """``||Pi(Z)||^2`` for one input vector (fast scalar path of the right-hand side).

        The centres lie on the diagonal, c_j = l_j (1, ..., 1), so
        |Z - c_j|^2 = |Z|^2 - 2 l_j sum(Z) + d l_j^2 and, with one width for every rule, the
        common |Z|^2 cancels in the normalisation: only sum(Z) and d enter. With per-rule widths
        |Z|^2 stays. (The tests compare both with :func:`basis_norm2`.)
        """
        sz = sz2 = 0.0
        for z in Z:
            sz += z
            sz2 += z * z
        return self.norm2_sums(sz, sz2, len(Z))

    def norm2_sums(self, sz: float, sz2: float, d: int) -> float:
        """:meth:`norm2` from the sums of the input vector, sz = sum(Z) and sz2 = sum(Z^2), and its length d
        (the law keeps running sums over Z_i = [x_1..x_i, y_d, dy_d/dt]; sz2 is used only with per-rule widths)."""
        pairs = self._pairs.get(d)
        if pairs is None:
            pairs = self._pairs[d] = tuple((2.0 * lv, d * lv * lv) for lv in self.levels)
        iw2 = self._iw2
        if iw2.__class__ is float:
            a = [(tl * sz - q) * iw2 for tl, q in pairs]
        else:
            a = [(tl * sz - q - sz2) * w for (tl, q), w in zip(pairs, iw2)]
        amax = max(a)
        num = 0.0
        den = 0.0
        exp = math.exp
        for v in a:
            e = exp(v - amax)
            den += e
            num += e * e
        return num / (den * den)

    def norm2_many(self, sz, sz2, d: int) -> np.ndarray:
        """:meth:`norm2` for many input vectors at once, from their sums ``sz`` = sum(Z) and ``sz2`` =
        sum(Z^2) (arrays of one shape) and their common length d: the same arithmetic, vectorised
        (the simulator's recomputation of the signals uses it; tests compare it with :meth:`norm2`)."""
        sz = np.asarray(sz, dtype=float)
        lv = np.asarray(self.levels, dtype=float).reshape((-1,) + (1,) * sz.ndim)
        iw2 = self._iw2
        if iw2.__class__ is float:
            a = (2.0 * lv * sz - d * lv * lv) * iw2
        else:
            w = np.asarray(iw2, dtype=float).reshape(lv.shape)
            a = (2.0 * lv * sz - d * lv * lv - np.asarray(sz2, dtype=float)) * w
        e = np.exp(a - a.max(axis=0))
        den = e.sum(axis=0)
        return (e * e).sum(axis=0) / (den * den)

    def as_dict(self) -> dict:
        w = self.width if isinstance(self.width, float) else list(self.width)
        return {"rules": len(self.levels), "centre_levels": list(self.levels), "width": w}
