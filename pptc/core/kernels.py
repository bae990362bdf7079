"""The paper's formulas, each written once: private, unchecked, fast kernels.

The checked public functions of :mod:`pptc.core.functions`, the scalar law
(:meth:`pptc.core.controller.PPTC.law`, run 10^4-10^5 times a simulation), the vectorised law
(:meth:`~pptc.core.controller.PPTC.law_many`), :class:`~pptc.core.constraints.StateConstraint` and
:mod:`pptc.paper.derivations` all call these, so that a formula cannot drift between its copies
(python-control's ``NonlinearIOSystem._rhs`` beside the checked ``dynamics`` is the model).

Nothing here checks an argument: the callers check once at the door. Every kernel's arithmetic is
generic (the same operators on a Python float and on a NumPy array), so a float in gives a float out
by Python arithmetic, without NumPy's overhead on scalars, and an array in gives an array out; the
branches (before/after T, inside/outside a bound) stay with the callers, as ``if`` on floats and
``np.where`` on arrays.
"""
from __future__ import annotations

import math

import numpy as np

INF = math.inf


# --------------------------------------------------------------------------- kappa (6)
def kappa_parts(s, eps, h):
    """``(den, num) = (eps + s^h, h s^{h-1})`` of (6) in ``s = 1 - t/T`` (s >= 0, s = 0 after T).

    kappa = 1/den, dkappa/dt = num/(T den^2) and kappa_dot/kappa = num/(T den) (the term of kbar_i
    in (25)) on [0, T); after T kappa = 1/eps and both rates are 0 (the callers' branch).
    """
    return eps + s**h, h * s ** (h - 1)


def kappa_terms(t: float, T: float, eps: float, h: int) -> tuple[float, float]:
    """(kappa(t), kappa_dot/kappa) of (6) for a float t (the scalar law's path)."""
    s = 1.0 - t / T
    if s <= 0.0:
        return 1.0 / eps, 0.0
    den, num = kappa_parts(s, eps, h)
    return 1.0 / den, num / (T * den)


def kappa_many(t, T: float, eps: float, h: int):
    """(kappa, dkappa/dt, kappa_dot/kappa) of (6) for a float array t (NaN stays NaN in kappa)."""
    s = np.clip(1.0 - t / T, 0.0, None)
    den, num = kappa_parts(s, eps, h)
    before = t < T  # the same as s > 0: t < T <=> t/T < 1 in floating point for T > 0
    # num = h 0^0 = h after T when h = 1; kappa is constant there, so the rates are 0
    return 1.0 / den, np.where(before, num / (T * den**2), 0.0), np.where(before, num / (T * den), 0.0)


# --------------------------------------------------------------------------- stretching (15)
def stretch_pieces(intervals, sig) -> tuple[tuple, tuple]:
    """(breaks, pieces) of (15) for ordered, disjoint intervals and sigma_1..sigma_{k+1} (checked).

    Piece j holds from ``breaks[j]`` (the first from -inf) to the next break, and is
    ``(kind, a, b, sigma)``: "before" the first interval (a = t_s1), "one" on an interval
    (S = 1), "gap" between intervals j and j+1 (a = (t_e,j + t_s,j+1)/2, b = (t_e,j - t_s,j+1)/2)
    and "after" the last (a = t_e,k). No interval: no piece (S = 0, Gamma = -inf).
    """
    pieces, breaks = [], []
    if intervals:
        breaks.append(-INF)
        pieces.append(("before", intervals[0][0], 0.0, float(sig[0])))
        for j, (ts, te) in enumerate(intervals):
            breaks.append(ts)
            pieces.append(("one", 0.0, 0.0, 1.0))
            if math.isfinite(te):
                breaks.append(te)
                if j + 1 < len(intervals):
                    ts2 = intervals[j + 1][0]
                    pieces.append(("gap", 0.5 * (te + ts2), 0.5 * (te - ts2), float(sig[j + 1])))
                else:
                    pieces.append(("after", te, 0.0, float(sig[-1])))
    return tuple(breaks), tuple(pieces)


def gamma_piece(kind: str, t, a: float, b: float, sg: float, e: int):
    """Gamma and dGamma/dt of (15) on one piece (not "one"), S = exp(Gamma), for a float or an array t.

    before: ``-(t - t_s1)^e / sigma_1``; gap: ``((t - a)^e - b^e) / sigma_{j+1}``;
    after: ``-(t_e,k - t)^e / sigma_{k+1}``, with e = 2q (printed 2n).
    """
    if kind == "before":
        d = t - a
        return -(d**e) / sg, -e * d ** (e - 1) / sg
    if kind == "gap":
        d = t - a
        return (d**e - b**e) / sg, e * d ** (e - 1) / sg
    d = a - t  # after
    return -(d**e) / sg, e * d ** (e - 1) / sg


def gamma_many(t, breaks: tuple, pieces: tuple, e: int):
    """(Gamma, dGamma/dt) of (15) at every time of a float array: -inf and 0 without a piece or for NaN."""
    t = np.asarray(t, dtype=float)
    g, dg = np.zeros(t.shape), np.zeros(t.shape)
    if not pieces:
        return np.full(t.shape, -INF), dg
    k = np.searchsorted(np.asarray(breaks), t, side="right") - 1
    with np.errstate(all="ignore"):
        for j, (kind, a, b, sg) in enumerate(pieces):
            if kind == "one":
                continue
            sel = k == j
            if sel.any():
                g[sel], dg[sel] = gamma_piece(kind, t[sel], a, b, sg, e)
    nan = np.isnan(t)
    if nan.any():
        g[nan], dg[nan] = -INF, 0.0
    return g, dg


# --------------------------------------------------------------------------- mapping (16)-(22)
def nmf_map(xi, eta, B, twom):
    """The mapping of state i: ``(w, Hm, mu, chi)`` for a float or arrays.

    ``w = (eta_i/B_i)^{2m}`` (17)-(18) (the exponent 2m restored in (18)), ``Hm_i = 1 - w`` (22),
    ``mu_i = (Hm + 2m w)/Hm^2`` (22) and ``chi_i = xi_i/Hm`` (19), with eta_i = xi_i S_i (16) and B_i
    the branch that N_i selects: L_i for eta <= 0, H_i for eta > 0 (the callers choose it).
    mu and chi mean something only where Hm > 0 (inside); the callers replace them outside. On
    floats a ratio far beyond 1 raises OverflowError and Hm = 0 (or Hm^2 below the smallest
    double) ZeroDivisionError, which the callers read.
    """
    w = (eta / B) ** twom
    hm = 1.0 - w
    return w, hm, (hm + twom * w) / (hm * hm), xi / hm
