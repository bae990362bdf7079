"""Pure, vectorised functions of the paper: a float or an array in, the same shape out.

Equation numbers refer to the paper ("A Novel Prescribed-Time Control Approach of
State-Constrained High-Order Nonlinear Systems").  Nothing here has state.

Misprints met on the way (each corrected here and listed in :data:`MISPRINTS`):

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

INF = math.inf
DERIVATIVE_RTOL = 1e-4  # rate vs central difference of the value, for Custom boundaries and references

__all__ = [
    "odd_exponent",
    "spow",
    "kappa",
    "kappa_dot",
    "kappa_log_rate",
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
# directions); the core does not import it (pptc.functions.MISPRINTS, the law's list of notes the pages cite,
# is attached by pptc/__init__.py). This module's:
# erratum: eq6, eq9, lemma1-limit, lemma2, eq18, eq19, eq22-S, eq22-b12, eq22-b11, eq40, eq42, ex1-comma, ex2-P


# --------------------------------------------------------------------------- validation helpers
# Every public constructor and function of the library checks its arguments with these, so that a
# bad value is refused with one kind of message: "`name` must be ...; got name=value."
REAL_TYPES = "an int, a float, a NumPy real scalar, a Fraction or a Decimal"


def real(v, name: str) -> float:
    """``v`` as a Python float, or ValueError naming ``name`` and the value.

    Accepts every real number type users pass: int, float, NumPy integer and floating scalars
    (and 0-d arrays of them), :class:`fractions.Fraction`, :class:`decimal.Decimal`. Refuses
    bool (``True`` is not a time or an exponent), strings, None, complex numbers and
    containers. NaN and inf pass through: the caller states the range it needs.
    """
    if v.__class__ is float:  # the common case first (np.float64, a float subclass, is made a float below)
        return v
    ok = False
    if isinstance(v, (bool, np.bool_)) or isinstance(v, (str, bytes)):
        ok = False
    elif isinstance(v, numbers.Real) or isinstance(v, decimal.Decimal):
        ok = True
    elif isinstance(v, np.ndarray) and v.ndim == 0 and v.dtype.kind in "iuf":
        ok = True
    if ok:
        try:
            return float(v)
        except (ValueError, OverflowError, TypeError):
            pass
    kind = type(v).__name__
    hint = "; write 1 or 1.0 for a number" if isinstance(v, (bool, np.bool_)) else ""
    raise ValueError(f"`{name}` must be a real number ({REAL_TYPES}); got {name}={v!r} (a {kind}{hint}).")


def positive(v, name: str, finite: bool = True) -> float:
    """``v`` as a float > 0 (finite unless ``finite=False``), else ValueError naming it."""
    x = real(v, name)
    if not (x > 0 and (math.isfinite(x) or (not finite and x == math.inf))):
        raise ValueError(f"`{name}` must be positive{' and finite' if finite else ''}; got {name}={v!r}.")
    return x


def finite(v, name: str) -> float:
    """``v`` as a finite float, else ValueError naming it."""
    x = real(v, name)
    if not math.isfinite(x):
        raise ValueError(f"`{name}` must be a finite number; got {name}={v!r}.")
    return x


def integer(v, name: str, minimum: int | None = 1, maximum: int | None = None, what: str = "") -> int:
    """``v`` as an int in [minimum, maximum] (a float with an integral value counts), else ValueError.

    Refuses bool. ``what`` is inserted after the name in the message, e.g. ``" (the exponent 2q of (15))"``.
    """
    ok = not isinstance(v, (bool, np.bool_))
    x = None
    if ok:
        try:
            x = real(v, name)
        except ValueError:
            ok = False
    if ok and not (math.isfinite(x) and x == int(x)):
        ok = False
    if ok and ((minimum is not None and x < minimum) or (maximum is not None and x > maximum)):
        ok = False
    if not ok:
        if minimum == 1 and maximum is None:
            rng = "a positive integer"
        elif minimum == 0 and maximum is None:
            rng = "a non-negative integer"
        elif maximum is None:
            rng = f"an integer >= {minimum}"
        else:
            rng = f"an integer in {minimum}..{maximum}"
        raise ValueError(f"`{name}`{what} must be {rng}; got {name}={v!r}.")
    return int(x)


def real_array(v, name: str) -> np.ndarray:
    """``v`` as a float array (any shape), or ValueError naming it (strings, None, bool, complex refused)."""
    if isinstance(v, np.ndarray) and v.dtype.kind in "iuf":
        return v.astype(float, copy=False)
    if isinstance(v, (float, int)) and not isinstance(v, bool):
        return np.asarray(v, dtype=float)
    a = np.asarray(v, dtype=object)
    flat = a.ravel()
    for k, e in enumerate(flat):
        try:
            real(e, name)
        except ValueError:
            where = f"{name}[{k}]={e!r} in " if a.ndim else ""
            raise ValueError(f"`{name}` must hold real numbers ({REAL_TYPES}); got {where}{name}={v!r}.") from None
    return np.array([float(e) for e in flat], dtype=float).reshape(a.shape)


def check_intervals(intervals, name: str = "intervals") -> tuple[tuple[float, float], ...]:
    """Constraint intervals [(t_s, t_e), ...] of (2)/(15): ordered, disjoint, 0 <= t_s <= t_e <= inf.

    ``t_e`` may be ``inf`` or None (no end); an interval after one that never ends is refused.
    Returns float pairs; ValueError naming the offending interval otherwise.
    """
    if isinstance(intervals, (str, bytes)) or not hasattr(intervals, "__iter__"):
        raise ValueError(f"`{name}` must be a sequence of pairs (t_s, t_e); got {name}={intervals!r}.")
    out = []
    prev_end = 0.0
    for j, iv in enumerate(intervals):
        try:
            if isinstance(iv, (str, bytes)) or len(iv) != 2:
                raise ValueError
            ts, te = (real(v, "t") if v is not None else INF for v in iv)
        except (TypeError, ValueError):
            raise ValueError(f"`{name}[{j}]` must be a pair (t_s, t_e); got {iv!r}.") from None
        if not (math.isfinite(ts) and ts >= 0) or math.isnan(te):
            raise ValueError(f"`{name}[{j}]` needs a finite t_s >= 0; got {iv!r}.")
        if te < ts:
            raise ValueError(f"`{name}[{j}]` has t_e < t_s; got {iv!r}.")
        if j and ts < prev_end:
            raise ValueError(
                f"`{name}` must be ordered and disjoint; {name}[{j}]={iv!r} starts before "
                f"the previous one ends at {prev_end!r}."
            )
        if j and not math.isfinite(prev_end):
            raise ValueError(f"`{name}[{j}]` follows an interval that never ends; got {intervals!r}.")
        prev_end = te
        out.append((ts, te))
    return tuple(out)


def derivative_mismatch(pair, times, rtol: float = DERIVATIVE_RTOL):
    """First t in ``times`` where the rate of ``pair(t) -> (value, rate)`` is not the derivative of its value.

    Compared with the central difference ``(value(t+h) - value(t-h)) / (2h)``, ``h = 1e-6 max(1, |t|)``:
    a mismatch is ``|rate - fd| > rtol max(1, |rate|, |fd|) + 100 eps max|value(t +- h)| / h`` (the second
    term is the rounding error of the difference). Returns None, or ``(t, rate, fd, h)``. Exceptions and
    non-finite values of ``pair`` propagate / are returned as a mismatch with the non-finite number, for
    the caller to report.
    """
    for t in times:
        t = float(t)
        h = 1e-6 * max(1.0, abs(t))
        v0, r = pair(t)
        vp, _ = pair(t + h)
        vm, _ = pair(t - h)
        vals = [float(v) for v in (v0, r, vp, vm)]
        if not all(math.isfinite(v) for v in vals):
            return t, float(r), math.nan, h
        r = vals[1]
        fd = (vals[2] - vals[3]) / (2.0 * h)
        tol = rtol * max(1.0, abs(r), abs(fd)) + 100 * np.finfo(float).eps * max(abs(vals[2]), abs(vals[3])) / h
        if abs(r - fd) > tol:
            return t, r, fd, h
    return None


def check_points(t_final: float, avoid=(), k: int = 7) -> list[float]:
    """``k`` irregular times in (0, t_final] (and at least 1e-3 s from each time in ``avoid``)."""
    fr = (0.0531, 0.1687, 0.3119, 0.4603, 0.6217, 0.7883, 0.9719, 0.2377, 0.5521, 0.8839)[:k]
    pts = []
    for f in fr:
        t = f * float(t_final)
        if all(abs(t - b) > 1e-3 for b in avoid):
            pts.append(t)
    return pts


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
    Tf = positive(T, "T")
    e = real(eps, "eps")
    if not (0 < e < 1):
        raise ValueError(f"`eps` must lie in (0, 1); got eps={eps!r}.")
    return Tf, e, integer(h, "h", what=" (the exponent of (6))")


def kappa(t, T: float, eps: float, h: int = 2):
    """Scaling function (6): ``1/(eps + (1 - t/T)^h)`` on [0, T], ``1/eps`` after.

    ``h`` is the exponent printed as ``n`` (the system order) in (6).
    kappa(0) = 1/(1+eps), kappa(T) = 1/eps, nondecreasing and continuous.
    """
    # erratum: eq6
    T, eps, h = _check_T_eps(T, eps, h)
    t = real_array(t, "t")
    s = np.clip(1.0 - t / T, 0.0, None)
    return 1.0 / (eps + s**h)


def kappa_dot(t, T: float, eps: float, h: int = 2):
    """Time derivative of (6): ``h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h)^2)`` on [0, T], 0 after."""
    T, eps, h = _check_T_eps(T, eps, h)
    t = real_array(t, "t")
    s = np.clip(1.0 - t / T, 0.0, None)
    # s**(h-1) is 0**0 = 1 after T when h = 1; kappa is constant there, so the rate is 0
    return np.where(t < T, h * s ** (h - 1) / (T * (eps + s**h) ** 2), 0.0)


def kappa_log_rate(t, T: float, eps: float, h: int = 2):
    """``kappa_dot/kappa = h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h))``, the term of kbar_i in (25)."""
    T, eps, h = _check_T_eps(T, eps, h)
    t = real_array(t, "t")
    s = np.clip(1.0 - t / T, 0.0, None)
    return np.where(t < T, h * s ** (h - 1) / (T * (eps + s**h)), 0.0)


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


def _show(a):
    """A short text of an array argument for an error message: the value, or its offending entries."""
    a = np.asarray(a)
    if a.size <= 6:
        return repr(a.tolist() if a.ndim else float(a))
    return f"an array of shape {a.shape} (min {np.nanmin(a):.6g}, max {np.nanmax(a):.6g}, {int(np.isnan(a).sum())} NaN)"


def _bound(eta, L, H):
    """The boundary that the branch N_i of (17)-(18) selects: L if eta <= 0 else H."""
    return np.where(eta <= 0.0, L, H)


def nmf(xi, S, L, H, m: int = 2):
    """Nonlinear mapping (16)-(19): ``chi = xi / (hbar_1 hbar_2)`` with ``eta = xi S``.

    ``xi`` is e_1 for i = 1 and x_i for i >= 2. Only the branch selected by ``N_i`` enters:
    ``hbar_1 hbar_2 = 1 - (eta/B)^{2m}``, ``B = L`` for eta <= 0, ``B = H`` for eta > 0
    (with the exponent 2m restored in (18), see MISPRINTS).

    Returns ``chi``; ``inf`` with the sign of ``xi`` where ``eta`` lies on or beyond the bound.
    ValueError for S outside [0, 1], a non-positive or non-finite L or H, or m not a positive integer.
    """
    # erratum: eq17-m, eq18, eq19
    S, L, H, m = _nmf_args(S, L, H, m)
    xi = real_array(xi, "xi")
    eta = xi * S
    B = _bound(eta, L, H)
    with np.errstate(divide="ignore", invalid="ignore"):
        Hm = 1.0 - (eta / B) ** (2 * m)
        chi = np.where(Hm > 0.0, xi / Hm, np.sign(xi) * np.inf)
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
        return 1.0 - (eta / B) ** (2 * m)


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
            w = (x * s / B) ** (2 * m)
            Hm = 1.0 - w
            g = x / Hm - abs(c)
            if g > 0:
                b = x
            else:
                a = x
            dg = (Hm + 2 * m * w) / Hm**2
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
    w = (eta / B) ** (2 * m)
    Hm = 1.0 - w
    mu = (Hm + 2 * m * w) / Hm**2
    ups = 2 * m * eta ** (2 * m - 1) * xi * (xi * Sdot * B - eta * Bdot) / (B ** (2 * m + 1) * Hm**2)
    return mu, ups


# --------------------------------------------------------------------------- stretching (15)
def check_sigma(sigma, k: int) -> np.ndarray:
    """sigma_j of (15): one positive finite number, or k+1 of them (before, gaps, after)."""
    sig = real_array(sigma, "sigma").ravel() if not isinstance(sigma, float) else np.asarray([sigma])
    if sig.size not in (1, k + 1):
        raise ValueError(f"`sigma` must be one number or {k + 1} numbers (k + 1 for k = {k} intervals); "
                         f"got sigma={sigma!r}.")
    for s in sig:
        if not (np.isfinite(s) and s > 0):
            raise ValueError(f"`sigma` must be positive and finite; got sigma={sigma!r}.")
    return np.broadcast_to(sig, (k + 1,))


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
    e = 2 * int(q)
    gam = np.full(t.shape, -np.inf)
    dgam = np.zeros(t.shape)
    if ivs:
        ts1 = ivs[0][0]
        before = t < ts1
        gam = np.where(before, -((t - ts1) ** e) / sig[0], gam)
        dgam = np.where(before, -e * (t - ts1) ** (e - 1) / sig[0], dgam)
        for j, (ts, te) in enumerate(ivs):
            inside = (t >= ts) & (t < te) if np.isfinite(te) else (t >= ts)
            gam = np.where(inside, 0.0, gam)
            dgam = np.where(inside, 0.0, dgam)
            if j + 1 < len(ivs):
                ts2 = ivs[j + 1][0]
                mid, half = 0.5 * (te + ts2), 0.5 * (te - ts2)
                gap = (t >= te) & (t < ts2)
                gam = np.where(gap, ((t - mid) ** e - half**e) / sig[j + 1], gam)
                dgam = np.where(gap, e * (t - mid) ** (e - 1) / sig[j + 1], dgam)
        te_k = ivs[-1][1]
        if np.isfinite(te_k):
            after = t >= te_k
            gam = np.where(after, -((te_k - t) ** e) / sig[-1], gam)
            dgam = np.where(after, e * (te_k - t) ** (e - 1) / sig[-1], dgam)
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
    """Psi_i of (29)/(35): ``sqrt(1 + Theta_hat^2 ||Pi||^2) / (4 a) + a`` (see MISPRINTS for (40))."""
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
