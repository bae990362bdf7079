"""Pure, vectorised functions of the paper: a float or an array in, the same shape out.

Equation numbers refer to the paper ("A Novel Prescribed-Time Control Approach of
State-Constrained High-Order Nonlinear Systems").  Nothing here has state.

Misprints met on the way (each corrected here and listed in the one misprint table, :data:`pptc.paper.errata.MISPRINTS`):

* (18) prints ``(eta/H)`` without the exponent ``2m``; the derivative (22) uses ``H^{2m}``,
  so (18) is ``hbar_2 = 1 - Nbar (eta/H)^{2m}``.
* Below (22): "with S_i(t) = 0 for t in [t_s, t_e]" means ``dS_i/dt = 0`` there (S_i = 1).
* Property 2 of (6): kappa is C^{h-1}, not C^h, at t = T (its h-th derivative jumps).
"""
from __future__ import annotations

import decimal
import math
import numbers
from fractions import Fraction

import numpy as np

from . import kernels as _k

INF = math.inf

__all__ = [
    "odd_exponent",
    "spow",
    "kappa",
    "kappa_dot",
    "kappa_log_rate",
    "kappa_log_rate_peak",
    "nmf",
    "nmf_inverse",
    "nmf_mu_upsilon",
    "nmf_product",
    "stretch",
    "Psi",
    "phi",
    "xi_lemma3",
    "gain_Lambda",
    "adaptive_rate",
]

# Every function of the library that implements a corrected form carries a marker comment "erratum: <id>"
# naming its record in pptc.paper.errata.MISPRINTS, the one misprint table (tests/test_errata.py checks both
# directions); the core does not import it (the law's list of notes the pages cite is pptc.MISPRINTS, built at the
# package's top from that table). This module's:
# erratum: eq6, eq9, lemma1-limit, lemma2, eq18, eq19, eq22-S, eq22-b12, eq22-b11, eq40, eq42, ex1-comma, ex2-P


# --------------------------------------------------------------------------- validation helpers
# The argument checks live in pptc.core.checks (one checker for the library); re-exported here, so that
# ``from pptc.core.functions import real`` keeps working.
from .checks import (DERIVATIVE_RTOL, REAL_TYPES, check_intervals, check_points, check_sigma,  # noqa: E402,F401
                     derivative_mismatch, finite, integer, positive, real, real_array, unit_open)
from .checks import show as _show  # noqa: E402


# --------------------------------------------------------------------------- helpers
def pair_values(f, t):
    """Vectorise a scalar ``f(t) -> (value, rate)`` over an array of times: (values, rates)."""
    t = real_array(t, "t")
    out = np.array([f(float(s)) for s in t.ravel()], dtype=float).reshape(t.shape + (2,))
    return out[..., 0], out[..., 1]


# --------------------------------------------------------------------------- exponents
def odd_exponent(p, name: str = "p") -> Fraction:
    """Validate an exponent of (1): ``p = q1/q2`` with ``q1 >= q2`` positive odd integers.

    Accepts an int (NumPy integers too), a :class:`fractions.Fraction`, a string such as ``"5/3"``
    or a float (NumPy floating, Decimal) that is within 1e-9 of such a ratio with denominator
    below 1000. Refuses bool (``True`` is not an exponent). Returns the exact Fraction.

    Raises
    ------
    ValueError
        naming ``name`` and the value, if the exponent is below one, even, or not a ratio of
        odd integers.
    """
    shown = p  # messages show the value as given
    try:
        if isinstance(p, (bool, np.bool_)) or p is None:
            raise ValueError
        if isinstance(p, np.integer):
            p = int(p)
        elif isinstance(p, (np.floating, decimal.Decimal)) or (isinstance(p, numbers.Real)
                                                              and not isinstance(p, numbers.Rational)):
            p = float(p)
        if isinstance(p, float):
            if not math.isfinite(p):
                raise ValueError
            f = Fraction(p).limit_denominator(999)
            if abs(float(f) - p) > 1e-9:
                raise ValueError
        else:
            f = Fraction(p)
    except (ValueError, TypeError, ZeroDivisionError):
        raise ValueError(
            f"`{name}` must be a ratio q1/q2 of positive odd integers with q1 >= q2; got {name}={shown!r}."
        ) from None
    if f < 1:
        raise ValueError(f"`{name}` must be at least 1 (q1 >= q2 in (1)); got {name}={shown!r}.")
    if f.numerator % 2 == 0 or f.denominator % 2 == 0:
        raise ValueError(
            f"`{name}` must be a ratio of odd integers (odd numerator and denominator); got {name}={shown!r}."
        )
    return f


def spow(x, p):
    """Sign-preserving power ``sign(x) |x|^p`` (the paper's ``x^p`` for ``p`` in R_odd, (1)).

    For ``p = q1/q2`` with odd ``q1, q2`` this is the real ``x^{q1/q2}``; for exponents with an
    even numerator (``z^{p+1}``, ``z^{P_i}``) use ``np.abs(x)**p`` instead.
    """
    x = real_array(x, "x")
    return np.sign(x) * np.abs(x) ** finite(p, "p")


# --------------------------------------------------------------------------- kappa (6)
def _check_T_eps(T, eps, h=1):
    """Validated (T, eps, h) of (6): T > 0 finite, 0 < eps < 1, h a positive integer."""
    return positive(T, "T"), unit_open(eps, "eps"), integer(h, "h", what=" (the exponent of (6))")


def kappa(t, T: float, eps: float, h: int = 2):
    """Scaling function (6): ``1/(eps + (1 - t/T)^h)`` on [0, T], ``1/eps`` after.

    ``h`` is the exponent printed as ``n`` (the system order) in (6).
    kappa(0) = 1/(1+eps), kappa(T) = 1/eps, nondecreasing and continuous.
    """
    # erratum: eq6
    T, eps, h = _check_T_eps(T, eps, h)
    return _k.kappa_many(real_array(t, "t"), T, eps, h)[0]


def kappa_dot(t, T: float, eps: float, h: int = 2):
    """Time derivative of (6): ``h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h)^2)`` on [0, T], 0 after."""
    T, eps, h = _check_T_eps(T, eps, h)
    return _k.kappa_many(real_array(t, "t"), T, eps, h)[1]


def kappa_log_rate(t, T: float, eps: float, h: int = 2):
    """``kappa_dot/kappa = h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h))``, the term of kbar_i in (25)."""
    T, eps, h = _check_T_eps(T, eps, h)
    return _k.kappa_many(real_array(t, "t"), T, eps, h)[2]


def kappa_log_rate_peak(T: float, eps: float, h: int = 2) -> tuple[float, float]:
    """Where kappa_dot/kappa (the term of kbar_i in (25)) is largest, and its value: (t*, peak).

    With s = 1 - t/T, kappa_dot/kappa = h s^{h-1} / (T (eps + s^h)), stationary at
    s* = ((h-1) eps)^{1/h}; the peak is s*^{h-1}/(T eps) (1/(T sqrt(eps)) for h = 2), and the
    rate tends to 0 at T from the left. For h = 1 the rate increases up to T: its supremum
    1/(T eps) is approached as t -> T^- and it drops to 0 at T.
    """
    T, eps, h = positive(T, "T"), unit_open(eps, "eps"), integer(h, "h")
    if h == 1:
        return T, 1.0 / (T * eps)
    s_star = ((h - 1) * eps) ** (1.0 / h)
    return T * (1.0 - s_star), s_star ** (h - 1) / (T * eps)


# --------------------------------------------------------------------------- NMF (16)-(19), (22)
def _nmf_args(S, L, H, m, **rates):
    """Validated float arrays S, L, H (and named rates) and int m of (16)-(22), or ValueError."""
    S = real_array(S, "S")
    if not np.all((S >= 0) & (S <= 1)):
        raise ValueError(f"`S` (the stretching function (15)) must lie in [0, 1]; got S={_show(S)}.")
    out = [S]
    for name, v in (("L", L), ("H", H)):
        a = real_array(v, name)
        # a boundary enters only where S > 0 (eta = xi S); there it must be positive
        try:
            bad = np.isnan(a) | (a < 0) | ((a == 0) & (S > 0))
        except ValueError:
            raise ValueError(f"`{name}` and `S` must broadcast to one shape; got shapes {np.shape(a)}, "
                             f"{np.shape(S)}.") from None
        if np.any(bad):
            raise ValueError(f"`{name}` (a boundary of (2)) must be positive where S > 0 (and never negative or "
                             f"NaN); got {name}={_show(a)}.")
        out.append(a)
    for name, v in rates.items():
        a = real_array(v, name)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"`{name}` must be finite; got {name}={_show(a)}.")
        out.append(a)
    out.append(integer(m, "m", what=" (the NMF exponent 2m of (17))"))
    return out


def _bound(eta, L, H):
    """The boundary that the branch N_i of (17)-(18) selects: L if eta <= 0 else H."""
    return np.where(eta <= 0.0, L, H)


def nmf(xi, S, L, H, m: int = 2):
    """Nonlinear mapping (16)-(19): ``chi = xi / (hbar_1 hbar_2)`` with ``eta = xi S``.

    ``xi`` is e_1 for i = 1 and x_i for i >= 2. Only the branch selected by ``N_i`` enters:
    ``hbar_1 hbar_2 = 1 - (eta/B)^{2m}``, ``B = L`` for eta <= 0, ``B = H`` for eta > 0
    (with the exponent 2m restored in (18), see pptc.paper.errata).

    Returns ``chi``; ``inf`` with the sign of ``xi`` where ``eta`` lies on or beyond the bound.
    ValueError for S outside [0, 1], a non-positive or non-finite L or H, or m not a positive integer.
    """
    # erratum: eq17-m, eq18, eq19
    S, L, H, m = _nmf_args(S, L, H, m)
    xi = real_array(xi, "xi")
    eta = xi * S
    B = _bound(eta, L, H)
    with np.errstate(divide="ignore", invalid="ignore"):
        _, Hm, _, chi = _k.nmf_map(xi, eta, B, 2 * m)
        chi = np.where(Hm > 0.0, chi, np.sign(xi) * np.inf)
    return chi


def nmf_product(xi, S, L, H, m: int = 2):
    """``script-H_i = hbar_i1 hbar_i2 = 1 - (eta/B)^{2m}`` of (22), in (0, 1] inside the bounds.

    Validates S, L, H and m as :func:`nmf` does.
    """
    # erratum: o1-bound
    S, L, H, m = _nmf_args(S, L, H, m)
    xi = real_array(xi, "xi")
    eta = xi * S
    B = _bound(eta, L, H)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _k.nmf_map(xi, eta, B, 2 * m)[1]


def nmf_inverse(chi, S, L, H, m: int = 2, tol: float = 1e-14, maxiter: int = 200):
    """Inverse of (19) (Remark 7): the ``xi`` with ``nmf(xi, S, L, H, m) == chi``.

    For S > 0 the map xi -> chi is strictly increasing from (-L/S, H/S) onto R, so the inverse
    exists and is unique; it is found by safeguarded Newton-bisection on each element.
    For S == 0, xi = chi. ``chi = +-inf`` maps to the bound ``H/S`` or ``-L/S``.

    Raises
    ------
    ValueError
        for a NaN chi, S outside [0, 1], a non-positive or non-finite L or H, m not a positive
        integer, a tol that is not positive and finite, or a maxiter that is not a positive integer.
    """
    S, L, H, m = _nmf_args(S, L, H, m)
    chi = real_array(chi, "chi")
    if np.any(np.isnan(chi)):
        raise ValueError(f"`chi` must not be NaN; got chi={_show(chi)}.")
    tol = positive(tol, "tol")
    maxiter = integer(maxiter, "maxiter")
    try:
        chi, S, L, H = np.broadcast_arrays(chi, S, L, H)
    except ValueError:
        raise ValueError(f"`chi`, `S`, `L` and `H` must broadcast to one shape; got shapes "
                         f"{np.shape(chi)}, {np.shape(S)}, {np.shape(L)}, {np.shape(H)}.") from None
    out = np.empty(chi.shape)
    for k in np.ndindex(chi.shape):
        c, s, lo, hi = chi[k], S[k], L[k], H[k]
        if s == 0.0 or c == 0.0:
            out[k] = c
            continue
        B = hi if c > 0 else lo
        # xi has the sign of chi and |xi| < B/s, |xi| <= |chi|
        a, b = 0.0, min(abs(c), B / s)
        sgn = 1.0 if c > 0 else -1.0
        x = 0.5 * (a + b)
        for _ in range(maxiter):
            w, Hm, dg, chi_x = _k.nmf_map(x, x * s, B, 2 * m)  # d chi/d xi = mu of (22), chi of (19)
            g = chi_x - abs(c)
            if g > 0:
                b = x
            else:
                a = x
            xn = x - g / dg
            if not (a < xn < b):
                xn = 0.5 * (a + b)
            if abs(xn - x) <= tol * max(1.0, abs(x)):
                x = xn
                break
            x = xn
        out[k] = sgn * x
    return out if out.shape else float(out)


def nmf_mu_upsilon(xi, S, Sdot, L, Ldot, H, Hdot, m: int = 2):
    """``mu_i`` and ``upsilon_i`` of (22): ``d chi/dt = mu dxi/dt + upsilon``.

    ``mu = (Hm + 2m eta^{2m} / B^{2m}) / Hm^2``,
    ``upsilon = 2m eta^{2m-1} xi (xi Sdot B - eta Bdot) / (B^{2m+1} Hm^2)``,
    with ``Hm = 1 - (eta/B)^{2m}``, ``eta = xi S`` and ``B, Bdot`` the branch selected by N_i.
    Validates S, L, H and m as :func:`nmf` does, and that the rates Sdot, Ldot, Hdot are finite.
    """
    # erratum: eq22-b12, eq22-b11
    S, L, H, Sdot, Ldot, Hdot, m = _nmf_args(S, L, H, m, Sdot=Sdot, Ldot=Ldot, Hdot=Hdot)
    xi = real_array(xi, "xi")
    eta = xi * S
    neg = eta <= 0.0
    B = np.where(neg, L, H)
    Bdot = np.where(neg, Ldot, Hdot)
    with np.errstate(divide="ignore", invalid="ignore"):  # chi, unused here, where Hm = 0
        w, Hm, mu, _ = _k.nmf_map(xi, eta, B, 2 * m)
    ups = 2 * m * eta ** (2 * m - 1) * xi * (xi * Sdot * B - eta * Bdot) / (B ** (2 * m + 1) * Hm**2)
    return mu, ups


# --------------------------------------------------------------------------- stretching (15)
def _stretch_pieces(intervals, sigma, q):
    """Validate and return (intervals as float pairs, per-gap sigmas, q) for (15)."""
    ivs = list(check_intervals(intervals))
    k = len(ivs)
    sig = check_sigma(sigma, k) if k else np.asarray([])
    q = integer(q, "q", what=" (the exponent 2q of (15))")
    return ivs, sig, q


def stretch(t, intervals, sigma=0.01, q: int = 2, derivative: bool = False):
    """Stretching function S_i(t) of (15) and, with ``derivative=True``, its derivative.

    Parameters
    ----------
    t : float or array
    intervals : sequence of (t_s, t_e)
        The constraint intervals [t_s,j, t_e,j], ordered and disjoint, 0 <= t_s <= t_e; ``t_e``
        may be ``inf`` (or None). An empty sequence means no constraint at all: S = 0 (the limit
        of (15)).
    sigma : float or sequence of k+1 floats
        sigma_1 (before the first interval), sigma_{j+1} (gaps), sigma_{k+1} (after the last).
    q : int
        Half the exponent of (15), printed there as ``2n``: pass the system order n. The default
        2 is the paper's value for its second-order Example 1 (and Fig. 1); a
        :class:`~pptc.constraints.StateConstraint` used with a controller gets q = n by default.

    S = 1 on every interval, ``exp(Gamma)`` elsewhere with Gamma from (15); dS/dt = S dGamma/dt.

    Raises
    ------
    ValueError
        for unordered, overlapping or malformed intervals, a sigma that is not positive and
        finite (or has neither 1 nor k+1 entries), a q that is not a positive integer, or a
        ``derivative`` that is not a bool.
    """
    # erratum: eq22-S
    if not isinstance(derivative, (bool, np.bool_)):
        raise ValueError(f"`derivative` must be True or False; got derivative={derivative!r}.")
    t = real_array(t, "t")
    ivs, sig, q = _stretch_pieces(intervals, sigma, q)
    gam, dgam = _k.gamma_many(t, *_k.stretch_pieces(ivs, sig), 2 * int(q))
    S = np.exp(gam)
    if derivative:
        return S, S * dgam
    return S


# --------------------------------------------------------------------------- constants of (25)-(26)
def _positive_array(v, name):
    a = real_array(v, name)
    if not np.all(np.isfinite(a) & (a > 0)):
        raise ValueError(f"`{name}` must be positive and finite; got {name}={_show(a)}.")
    return a


def _exponents(p, p_i):
    """(p, p_i) as floats with p >= p_i >= 1 (p = max_j p_j of (25)), or ValueError."""
    p, p_i = finite(p, "p"), finite(p_i, "p_i")
    if p_i < 1:
        raise ValueError(f"`p_i` must be at least 1 (the exponents of (1)); got p_i={p_i!r}.")
    if p < p_i:
        raise ValueError(f"`p` (= max_j p_j) must be at least p_i; got p={p!r}, p_i={p_i!r}.")
    return p, p_i


def Psi(theta_hat, pi_norm2, a):
    """Psi_i of (29)/(35): ``sqrt(1 + Theta_hat^2 ||Pi||^2) / (4 a) + a`` (see pptc.paper.errata for (40))."""
    # erratum: eq40
    th, n2 = real_array(theta_hat, "theta_hat"), real_array(pi_norm2, "pi_norm2")
    a = _positive_array(a, "a")
    return np.sqrt(1.0 + th**2 * n2) / (4.0 * a) + a


def phi(psi, p, p_i, delta):
    """phi_i of (29)/(35): ``[(P_i-1) Psi/(p+1)]^{(p+1)/(P_i-1)} [p_i/((P_i-1) delta)]^{p_i/(P_i-1)}``,
    with ``P_i = p - p_i + 2``."""
    p, p_i = _exponents(p, p_i)
    delta = _positive_array(delta, "delta")
    Pm1 = p - p_i + 1.0
    return (Pm1 * np.asarray(psi, dtype=float) / (p + 1.0)) ** ((p + 1.0) / Pm1) * (p_i / (Pm1 * delta)) ** (p_i / Pm1)


def xi_lemma3(p_i):
    """Xi of Lemma 3 (13): ``p (2^{p-2} + 2)``, for p_i >= 1."""
    p_i = _exponents(p_i, p_i)[1]
    return p_i * (2.0 ** (p_i - 2.0) + 2.0)


def gain_Lambda(kbar, sigma_i, P_i, phi_i, G_lower, p_i):
    """Lambda_i of (25): ``[(sigma_i kbar_i / P_i + phi_i) / G_lower_i]^{1/p_i}``."""
    kbar, phi_i = real_array(kbar, "kbar"), real_array(phi_i, "phi_i")
    G = _positive_array(G_lower, "G_lower")
    sigma_i, P_i = _positive_array(sigma_i, "sigma_i"), _positive_array(P_i, "P_i")
    p_i = _exponents(p_i, p_i)[1]
    return ((sigma_i * kbar / P_i + phi_i) / G) ** (1.0 / p_i)


def adaptive_rate(z, pi_norm2, theta_hat, kbar, r, a, P_i):
    """dTheta_hat_i/dt of (26): ``r/(4a) |z|^{P_i-1} ||Pi||^2 - kbar Theta_hat``."""
    z, n2, th, kbar = (real_array(v, k) for v, k in ((z, "z"), (pi_norm2, "pi_norm2"), (theta_hat, "theta_hat"),
                                                    (kbar, "kbar")))
    r, a, P_i = _positive_array(r, "r"), _positive_array(a, "a"), _positive_array(P_i, "P_i")
    return r / (4.0 * a) * np.abs(z) ** (P_i - 1.0) * n2 - kbar * th
