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

import math
from fractions import Fraction

import numpy as np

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
    "MISPRINTS",
]

MISPRINTS = {
    "(6) property 2": "kappa is C^(h-1) at t=T, not C^h: the h-th derivative of (1-t/T)^h "
    "is h!/(-T)^h on the left and 0 on the right.",
    "(9)": "e^{-t} should be e^{-ct}: the comparison lemma applied to (8) gives "
    "Vbar(t) <= Vbar(0) e^{-ct} + (rho/(c eps)) (1 - e^{-ct}). (As printed it holds only for c >= 1.)",
    "Lemma 1": "'V(t) -> rho/c' should read 'limsup V(t) <= rho/c': (10) is an upper bound.",
    "Lemma 2": "the normalising sum runs over the m rules (sum_{i=1}^m), not to n.",
    "(18)": "(eta_i/H_i) lacks the exponent 2m; (22) uses H_i^{2m}, so hbar_i2 = 1 - Nbar_i (eta_i/H_i)^{2m}.",
    "(22)": "'S_i(t) = 0 for t in [t_s, t_e]' means dS_i/dt = 0 there.",
    "(40)": "Psi_n is printed sqrt(1+Theta_n^2)||Pi_n||^2; (29) and (35) give sqrt(1+Theta^2 ||Pi||^2). "
    "We use the latter for every step.",
    "(42)": "the constant from Lemma 4 is kbar_j nu_j / P_j, not nu_j / sigma_j "
    "(sigma kbar/P z^{p+1} >= kbar/P (z^P - nu)).",
    "Section IV, Example 1": "'f_1 = x_1 e^{-0.5 x_1} f_2 = ...' lacks a comma; read f_1 = x_1 e^{-0.5x_1}, f_2 = -3x_1 - 0.5x_2.",
    "Section IV, Fig. 7": "'The subgraph in Fig. 8' (four initial states) is the lower subgraph of Fig. 7; Fig. 8 is Example 2.",
    "Section IV, Example 2": "'P = 1 = S = 1' reads script-P = 1 and S = 1.",
    "Fig. 1 caption text": "'t_s,1 = 2, t_s,1 = 3, t_s,2 = 5, t_s,2 = 6' is t_s1=2, t_e1=3, t_s2=5, t_e2=6 (the text repeats it correctly).",
}


# --------------------------------------------------------------------------- helpers
def pair_values(f, t):
    """Vectorise a scalar ``f(t) -> (value, rate)`` over an array of times: (values, rates)."""
    t = np.asarray(t, dtype=float)
    out = np.array([f(float(s)) for s in t.ravel()]).reshape(t.shape + (2,))
    return out[..., 0], out[..., 1]


# --------------------------------------------------------------------------- exponents
def odd_exponent(p, name: str = "p") -> Fraction:
    """Validate an exponent of (1): ``p = q1/q2`` with ``q1 >= q2`` positive odd integers.

    Accepts an int, a :class:`fractions.Fraction`, a string such as ``"5/3"`` or a float that
    is within 1e-9 of such a ratio with denominator below 1000. Returns the exact Fraction.

    Raises
    ------
    ValueError
        naming ``name`` and the value, if the exponent is below one, even, or not a ratio of
        odd integers.
    """
    try:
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
            f"`{name}` must be a ratio q1/q2 of positive odd integers with q1 >= q2; got {name}={p!r}."
        ) from None
    if f < 1:
        raise ValueError(f"`{name}` must be at least 1 (q1 >= q2 in (1)); got {name}={p!r}.")
    if f.numerator % 2 == 0 or f.denominator % 2 == 0:
        raise ValueError(
            f"`{name}` must be a ratio of odd integers (odd numerator and denominator); got {name}={p!r}."
        )
    return f


def spow(x, p):
    """Sign-preserving power ``sign(x) |x|^p`` (the paper's ``x^p`` for ``p`` in R_odd, (1)).

    For ``p = q1/q2`` with odd ``q1, q2`` this is the real ``x^{q1/q2}``; for exponents with an
    even numerator (``z^{p+1}``, ``z^{P_i}``) use ``np.abs(x)**p`` instead.
    """
    x = np.asarray(x, dtype=float)
    return np.sign(x) * np.abs(x) ** float(p)


# --------------------------------------------------------------------------- kappa (6)
def _check_T_eps(T, eps):
    if not (np.isfinite(T) and T > 0):
        raise ValueError(f"`T` must be positive and finite; got T={T!r}.")
    if not (0 < eps < 1):
        raise ValueError(f"`eps` must lie in (0, 1); got eps={eps!r}.")


def kappa(t, T: float, eps: float, h: int = 2):
    """Scaling function (6): ``1/(eps + (1 - t/T)^h)`` on [0, T], ``1/eps`` after.

    ``h`` is the exponent printed as ``n`` (the system order) in (6).
    kappa(0) = 1/(1+eps), kappa(T) = 1/eps, nondecreasing and continuous.
    """
    _check_T_eps(T, eps)
    t = np.asarray(t, dtype=float)
    s = np.clip(1.0 - t / T, 0.0, None)
    return 1.0 / (eps + s**h)


def kappa_dot(t, T: float, eps: float, h: int = 2):
    """Time derivative of (6): ``h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h)^2)`` on [0, T], 0 after."""
    _check_T_eps(T, eps)
    t = np.asarray(t, dtype=float)
    s = np.clip(1.0 - t / T, 0.0, None)
    # s**(h-1) is 0**0 = 1 after T when h = 1; kappa is constant there, so the rate is 0
    return np.where(t < T, h * s ** (h - 1) / (T * (eps + s**h) ** 2), 0.0)


def kappa_log_rate(t, T: float, eps: float, h: int = 2):
    """``kappa_dot/kappa = h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h))``, the term of kbar_i in (25)."""
    _check_T_eps(T, eps)
    t = np.asarray(t, dtype=float)
    s = np.clip(1.0 - t / T, 0.0, None)
    return np.where(t < T, h * s ** (h - 1) / (T * (eps + s**h)), 0.0)


# --------------------------------------------------------------------------- NMF (16)-(19), (22)
def _bound(eta, L, H):
    """The boundary that the branch N_i of (17)-(18) selects: L if eta <= 0 else H."""
    return np.where(eta <= 0.0, L, H)


def nmf(xi, S, L, H, m: int = 2):
    """Nonlinear mapping (16)-(19): ``chi = xi / (hbar_1 hbar_2)`` with ``eta = xi S``.

    ``xi`` is e_1 for i = 1 and x_i for i >= 2. Only the branch selected by ``N_i`` enters:
    ``hbar_1 hbar_2 = 1 - (eta/B)^{2m}``, ``B = L`` for eta <= 0, ``B = H`` for eta > 0
    (with the exponent 2m restored in (18), see MISPRINTS).

    Returns ``chi``; ``inf`` with the sign of ``xi`` where ``eta`` lies on or beyond the bound.
    """
    xi = np.asarray(xi, dtype=float)
    eta = xi * S
    B = _bound(eta, L, H)
    with np.errstate(divide="ignore", invalid="ignore"):
        Hm = 1.0 - (eta / B) ** (2 * m)
        chi = np.where(Hm > 0.0, xi / Hm, np.sign(xi) * np.inf)
    return chi


def nmf_product(xi, S, L, H, m: int = 2):
    """``script-H_i = hbar_i1 hbar_i2 = 1 - (eta/B)^{2m}`` of (22), in (0, 1] inside the bounds."""
    xi = np.asarray(xi, dtype=float)
    eta = xi * S
    B = _bound(eta, L, H)
    with np.errstate(divide="ignore", invalid="ignore"):
        return 1.0 - (eta / B) ** (2 * m)


def nmf_inverse(chi, S, L, H, m: int = 2, tol: float = 1e-14, maxiter: int = 200):
    """Inverse of (19) (Remark 7): the ``xi`` with ``nmf(xi, S, L, H, m) == chi``.

    For S > 0 the map xi -> chi is strictly increasing from (-L/S, H/S) onto R, so the inverse
    exists and is unique; it is found by safeguarded Newton-bisection on each element.
    For S == 0, xi = chi.
    """
    chi, S, L, H = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (chi, S, L, H)))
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
    """
    xi = np.asarray(xi, dtype=float)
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
def _stretch_pieces(intervals, sigma, q):
    """Validate and return (intervals as float pairs, per-gap sigmas) for (15)."""
    ivs = [(float(a), float(b)) for a, b in intervals]
    k = len(ivs)
    sig = np.broadcast_to(np.asarray(sigma, dtype=float), (k + 1,)) if k else np.asarray([])
    for s in sig:
        if not (np.isfinite(s) and s > 0):
            raise ValueError(f"`sigma` must be positive and finite; got sigma={sigma!r}.")
    if int(q) != q or q < 1:
        raise ValueError(f"`q` (the exponent 2q of (15)) must be a positive integer; got q={q!r}.")
    return ivs, sig


def stretch(t, intervals, sigma=0.01, q: int = 2, derivative: bool = False):
    """Stretching function S_i(t) of (15) and, with ``derivative=True``, its derivative.

    Parameters
    ----------
    t : float or array
    intervals : sequence of (t_s, t_e)
        The constraint intervals [t_s,j, t_e,j], ordered and disjoint; ``t_e`` may be ``inf``.
        An empty sequence means no constraint at all: S = 0 (the limit of (15)).
    sigma : float or sequence of k+1 floats
        sigma_1 (before the first interval), sigma_{j+1} (gaps), sigma_{k+1} (after the last).
    q : int
        Half the exponent of (15), printed there as ``2n`` (q = n, the system order).

    S = 1 on every interval, ``exp(Gamma)`` elsewhere with Gamma from (15); dS/dt = S dGamma/dt.
    """
    t = np.asarray(t, dtype=float)
    ivs, sig = _stretch_pieces(intervals, sigma, q)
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
def Psi(theta_hat, pi_norm2, a):
    """Psi_i of (29)/(35): ``sqrt(1 + Theta_hat^2 ||Pi||^2) / (4 a) + a`` (see MISPRINTS for (40))."""
    th, n2 = np.asarray(theta_hat, dtype=float), np.asarray(pi_norm2, dtype=float)
    return np.sqrt(1.0 + th**2 * n2) / (4.0 * a) + a


def phi(psi, p, p_i, delta):
    """phi_i of (29)/(35): ``[(P_i-1) Psi/(p+1)]^{(p+1)/(P_i-1)} [p_i/((P_i-1) delta)]^{p_i/(P_i-1)}``,
    with ``P_i = p - p_i + 2``."""
    p, p_i = float(p), float(p_i)
    Pm1 = p - p_i + 1.0
    return (Pm1 * np.asarray(psi, dtype=float) / (p + 1.0)) ** ((p + 1.0) / Pm1) * (p_i / (Pm1 * delta)) ** (p_i / Pm1)


def xi_lemma3(p_i):
    """Xi of Lemma 3 (13): ``p (2^{p-2} + 2)``."""
    p_i = float(p_i)
    return p_i * (2.0 ** (p_i - 2.0) + 2.0)


def gain_Lambda(kbar, sigma_i, P_i, phi_i, G_lower, p_i):
    """Lambda_i of (25): ``[(sigma_i kbar_i / P_i + phi_i) / G_lower_i]^{1/p_i}``."""
    kbar, phi_i, G = (np.asarray(v, dtype=float) for v in (kbar, phi_i, G_lower))
    return ((sigma_i * kbar / P_i + phi_i) / G) ** (1.0 / float(p_i))


def adaptive_rate(z, pi_norm2, theta_hat, kbar, r, a, P_i):
    """dTheta_hat_i/dt of (26): ``r/(4a) |z|^{P_i-1} ||Pi||^2 - kbar Theta_hat``."""
    z, n2, th, kbar = (np.asarray(v, dtype=float) for v in (z, pi_norm2, theta_hat, kbar))
    return r / (4.0 * a) * np.abs(z) ** (P_i - 1.0) * n2 - kbar * th
