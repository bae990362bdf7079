"""Normalised Gaussian fuzzy basis of Lemma 2.

``Pi(Z) = [Pi_1(Z), ..., Pi_m(Z)] / sum_j Pi_j(Z)``, ``Pi_j(Z) = exp(-|Z - c_j|^2 / iota_j^2)``.
The sum runs over the m rules (the paper prints ``sum_{i=1}^n``, a misprint). Computed with
the largest exponent subtracted first, so it stays finite and sums to one however far Z
lies from every centre.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["FuzzyBasis", "basis", "basis_norm2"]


def basis(Z, centres, widths):
    """Normalised basis vector(s) of Lemma 2.

    Parameters
    ----------
    Z : array (..., d)
        Inputs.
    centres : array (m, d)
        Centre vectors c_j.
    widths : array (m,)
        Spreads iota_j > 0.

    Returns
    -------
    array (..., m), nonnegative, summing to one along the last axis.
    """
    Z = np.asarray(Z, dtype=float)
    c = np.asarray(centres, dtype=float)
    w = np.asarray(widths, dtype=float)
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

    The paper gives neither the rule count, the centres nor the widths. Our choice (stated in
    every scenario): m = 7 rules, levels -3, -2, ..., 3 along the diagonal of the input space,
    every spread iota_j = 2. ``||Pi||^2`` enters only through Psi_i and the adaptive law (26).
    """

    levels: tuple = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)  # centre levels (chosen)
    width: float = 2.0  # spread iota_j (chosen)

    def __post_init__(self):
        lv = tuple(float(v) for v in self.levels)
        if not lv or not all(math.isfinite(v) for v in lv):
            raise ValueError(f"`levels` must be a non-empty sequence of finite numbers; got levels={self.levels!r}.")
        object.__setattr__(self, "levels", lv)
        if not (math.isfinite(self.width) and self.width > 0):
            raise ValueError(f"`width` must be positive and finite; got width={self.width!r}.")

    def centres(self, d: int) -> np.ndarray:
        """The (m, d) centre matrix for d inputs."""
        return np.repeat(np.asarray(self.levels)[:, None], d, axis=1)

    def norm2(self, Z) -> float:
        """``||Pi(Z)||^2`` for one input vector (fast scalar path of the right-hand side).

        The centres lie on the diagonal, c_j = l_j (1, ..., 1), so
        |Z - c_j|^2 = |Z|^2 - 2 l_j sum(Z) + d l_j^2 and the common |Z|^2 cancels in the
        normalisation: only sum(Z) and d enter. (The tests compare with :func:`basis_norm2`.)
        """
        d = len(Z)
        sz = 0.0
        for z in Z:
            sz += z
        iw2 = 1.0 / (self.width * self.width)
        a = [(2.0 * lv * sz - d * lv * lv) * iw2 for lv in self.levels]
        amax = max(a)
        num = 0.0
        den = 0.0
        for v in a:
            e = math.exp(v - amax)
            den += e
            num += e * e
        return num / (den * den)

    def as_dict(self) -> dict:
        return {"rules": len(self.levels), "centre_levels": list(self.levels), "width": self.width}
