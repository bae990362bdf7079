"""The PPTC law (24)-(26) for a system (1) of any order n.

Given t, the plant state x and the estimates Theta_hat, the law computes, step by step:

    eta_i = xi_i S_i                       (16)   xi_1 = e_1 = x_1 - y_d, xi_i = x_i
    Hm_i  = 1 - (eta_i / B_i)^{2m}         (17)-(18), B_i = L_i (eta <= 0) or H_i (eta > 0)
    chi_i = xi_i / Hm_i                    (19)
    mu_i  = (Hm_i + 2m eta_i^{2m}/B_i^{2m}) / Hm_i^2                       (22)
    z_1 = chi_1,  z_i = chi_i - alpha_{i-1}
    kbar_i  = c_i + kappa_dot/kappa                                        (25)
    Psi_i   = sqrt(1 + That_i^2 ||Pi_i(Z_i)||^2) / (4 a_i) + a_i            (29), (35)
    phi_i   = [(P_i - 1) Psi_i/(p+1)]^{(p+1)/(P_i-1)} [p_i/((P_i-1) delta_i)]^{p_i/(P_i-1)}
    Gl_i    = mu_i g_lower Hm_{i+1}^{p_i}  (i < n),  Gl_n = mu_n g_lower
    Lambda_i = [(sigma_i kbar_i / P_i + phi_i) / Gl_i]^{1/p_i}             (25)
    alpha_i = -Lambda_i z_i,  u = alpha_n                                  (24)
    dThat_i/dt = r_i/(4 a_i) |z_i|^{P_i-1} ||Pi_i||^2 - kbar_i That_i        (26)

with p = max p_i, P_i = p - p_i + 2 and the Lemma 4 constant
sigma_i = ((p_i-1)/(P_i nu_i))^{(p_i-1)/P_i} (P_i/(p+1))^{(p+1)/P_i} (sigma_i = 1 when p_i = 1).
The fuzzy input is Z_i = [x_1, ..., x_i, y_d, dy_d/dt] (Z_1 as printed below (28); for i >= 2
the paper leaves Z_i open: our choice).

The unknowns F_i of (28)-(40) are never computed: the law needs only the quantities above.
This module evaluates them in plain-Python scalar arithmetic (fast for the ODE right-hand side);
:mod:`pptc.functions` holds the vectorised reference versions and the tests compare the two.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, asdict
from typing import Sequence

import numpy as np

from .constraints import StateConstraint, unconstrained
from . import kernels as _k
from .checks import integer, real, unit_open
from .functions import odd_exponent
from .fuzzy import FuzzyBasis
from .systems import HighOrderSystem, Reference

__all__ = ["PPTCParams", "PPTC", "lemma4_sigma", "design_constants", "resolve_g_lower"]


def _is_seq(v):
    return isinstance(v, (tuple, list, np.ndarray))


def _as_tuple(name, v, n, positive=True):
    t = tuple(real(a, name) for a in (v if _is_seq(v) else (v,) * n))
    if len(t) != n:
        raise ValueError(f"`{name}` must be one number or {n} numbers; got {name}={v!r}.")
    for a in t:
        if not math.isfinite(a) or (positive and a <= 0):
            raise ValueError(f"`{name}` must be {'positive and ' if positive else ''}finite; got {name}={v!r}.")
    return t


def _per_step_field(obj, k, positive=True):
    """Validate a scalar-or-sequence field of a frozen dataclass and store it as float(s)."""
    v = getattr(obj, k)
    seq = _is_seq(v)
    vals = tuple(v) if seq else (v,)
    if seq and not vals:
        raise ValueError(f"`{k}` must be one number or one per state; got {k}={v!r}.")
    out = []
    for x in vals:
        try:
            xf = real(x, k)
        except ValueError:
            raise ValueError(f"`{k}` must hold real numbers; got {k}={v!r}.") from None
        if not math.isfinite(xf) or (positive and xf <= 0):
            raise ValueError(f"`{k}` must be {'positive and ' if positive else ''}finite; got {k}={v!r}.")
        out.append(xf)
    object.__setattr__(obj, k, tuple(out) if seq else out[0])


def resolve_g_lower(params_g_lower, system, owner: str = "PPTCParams") -> float:
    """The design g_lower of (25): the params' value, or the system's known bound when that is None.

    ValueError when neither is known, or when the design value exceeds the system's known bound
    inf |g_i| (Assumption 2 needs g_lower <= inf |g_i|).
    """
    sg = getattr(system, "g_lower", None)
    if params_g_lower is None:
        if sg is None:
            raise ValueError(
                f"`g_lower` is None in {owner} and the system {system.name!r} gives no known lower bound of |g_i| "
                "(HighOrderSystem.g_lower=None): pass a design g_lower of (25) with 0 < g_lower <= inf |g_i| "
                "(Assumption 2), or set the system's g_lower.")
        return float(sg)
    if sg is not None and params_g_lower > sg * (1.0 + 1e-12):
        raise ValueError(
            f"`g_lower` = {params_g_lower!r} of {owner} exceeds the known lower bound of |g_i| of the system "
            f"{system.name!r} (HighOrderSystem.g_lower = {sg!r}); Assumption 2 needs g_lower <= inf |g_i|.")
    return float(params_g_lower)


@dataclass(frozen=True)
class PPTCParams:
    """Every design parameter of the PPTC law. Scalars apply to every step i.

    Printed in Section IV: T, eps, c_i, a_i, r_i, Theta_hat_i(0). Not printed (our choices,
    each stated in the scenarios and measured by :mod:`pptc.paramstudy`): m, delta_i, nu_i,
    g_lower, the fuzzy basis, and the exponent h of (6) (printed there as n, the order).

    Every number may be given as any real type (int, float, NumPy scalar, Fraction, Decimal);
    it is stored as a float (m and h as int). bool, strings and complex numbers are refused.

    ``g_lower`` is the design value of the lower bound of g_i in (25). None (the default) means
    "the system's known bound", :attr:`pptc.systems.HighOrderSystem.g_lower`; the controller
    refuses a design value above that bound, and the simulator warns where g_i(x) falls below
    the design value along a run (Assumption 2).
    """

    T: float = 4.0  # prescribed time T of (6)
    eps: float = 1e-4  # epsilon of (6), 0 < eps << 1
    c: float | tuple = 25.0  # c_i of kbar_i (25)
    a: float | tuple = 1.0  # a_i of (26), (29)
    r: float | tuple = 50.0  # r_i of (26), (27)
    delta: float | tuple = 1.0  # delta_i of (29), (35): NOT PRINTED, chosen
    nu: float | tuple = 1.0  # nu_i of Lemma 4 / sigma_i: NOT PRINTED, chosen
    m: int | None = None  # NMF exponent 2m > n of (17): NOT PRINTED; None -> smallest, n//2 + 1
    g_lower: float | None = None  # lower bound of g_i in (25), Assumption 2: NOT PRINTED, chosen; None: system's
    theta0: float | tuple = 0.1  # Theta_hat_i(0)
    h: int | None = None  # exponent of (6), printed n; None -> the system order
    fuzzy: FuzzyBasis = field(default_factory=FuzzyBasis)  # Lemma 2 basis: NOT PRINTED, chosen

    def __post_init__(self):
        T = real(self.T, "T")
        if not (math.isfinite(T) and T > 0):
            raise ValueError(f"`T` must be positive; got T={self.T!r}.")
        object.__setattr__(self, "T", T)
        object.__setattr__(self, "eps", unit_open(self.eps, "eps"))
        if self.g_lower is not None:
            gl = real(self.g_lower, "g_lower")
            if not (math.isfinite(gl) and gl > 0):
                raise ValueError(f"`g_lower` must be positive; got g_lower={self.g_lower!r}.")
            object.__setattr__(self, "g_lower", gl)
        if self.m is not None:
            object.__setattr__(self, "m", integer(self.m, "m"))
        if self.h is not None:
            object.__setattr__(self, "h", integer(self.h, "h"))
        for k in ("c", "a", "r", "delta", "nu"):
            _per_step_field(self, k)
        _per_step_field(self, "theta0", positive=False)
        if not isinstance(self.fuzzy, FuzzyBasis):
            raise ValueError(f"`fuzzy` must be a FuzzyBasis; got fuzzy={self.fuzzy!r}.")

    def as_dict(self, n: int | None = None) -> dict:
        d = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items() if k != "fuzzy"}
        if n is not None:
            d["m"] = self.resolved_m(n)
            d["h"] = self.h if self.h is not None else n
        d["fuzzy"] = self.fuzzy.as_dict()
        return d

    def resolved_m(self, n: int) -> int:
        return int(self.m) if self.m is not None else n // 2 + 1


def lemma4_sigma(p_i, p, nu_i) -> float:
    """sigma_i of (25) from Lemma 4: z^{P_i} <= nu_i + sigma_i z^{p+1}; 1 when p_i = 1."""
    # erratum: eq25-sigma
    p_i, p, nu_i = real(p_i, "p_i"), real(p, "p"), real(nu_i, "nu_i")
    if not (math.isfinite(p_i) and 1.0 <= p_i <= p and math.isfinite(p)):
        raise ValueError(f"`p_i` and `p` must satisfy 1 <= p_i <= p (p = max_j p_j); got p_i={p_i!r}, p={p!r}.")
    if not (math.isfinite(nu_i) and nu_i > 0):
        raise ValueError(f"`nu_i` must be positive and finite; got nu_i={nu_i!r}.")
    P = p - p_i + 2.0
    g = (p + 1.0) / P
    if p_i == 1.0:
        return 1.0
    return ((p_i - 1.0) / (P * nu_i)) ** ((p_i - 1.0) / P) * (P / (p + 1.0)) ** ((p + 1.0) / P) if g > 1 else 1.0


def design_constants(p_tuple: Sequence, params: PPTCParams) -> dict:
    """The constants of (25)-(26) that do not depend on the state: p, P_i, sigma_i, Xi_i, ..."""
    ps = [float(odd_exponent(v, f"p[{i}]")) for i, v in enumerate(p_tuple)]
    n = len(ps)
    p = max(ps)
    delta = _as_tuple("delta", params.delta, n)
    nu = _as_tuple("nu", params.nu, n)
    P = [p - pi + 2.0 for pi in ps]
    try:
        out = {
            "p": p,
            "P": P,
            "sigma": [lemma4_sigma(pi, p, nu[i]) for i, pi in enumerate(ps)],
            "Xi": [pi * (2.0 ** (pi - 2.0) + 2.0) for pi in ps],  # Lemma 3 (13)
            "phi_exp": [(p + 1.0) / (P[i] - 1.0) for i in range(n)],
            "phi_coef": [(ps[i] / ((P[i] - 1.0) * delta[i])) ** (ps[i] / (P[i] - 1.0)) for i in range(n)],
        }
    except (OverflowError, ZeroDivisionError):
        out = None
    if out is None or not all(math.isfinite(v) and v > 0 for v in out["sigma"] + out["phi_coef"]):
        raise ValueError(
            f"the constants of (25) and (29) (sigma_i of Lemma 4, the factor of phi_i) are not finite positive numbers "
            f"for `delta`={params.delta!r}, `nu`={params.nu!r} with p={[str(v) for v in p_tuple]}: a value beyond the "
            "range of double precision.")
    return out


def check_system(system):
    if not isinstance(system, HighOrderSystem):
        raise ValueError(f"`system` must be a pptc.HighOrderSystem; got system={system!r}.")


def check_reference(reference):
    """A reference is required and must be callable, t -> (y_d, dy_d/dt)."""
    if reference is None:
        raise ValueError("`reference` (y_d with its derivative) is required.")
    if not callable(reference):
        raise ValueError("`reference` must be a pptc.Reference (SumOfSines, PiecewiseReference, FunctionReference, ...) "
                         f"or a callable t -> (y_d, dy_d/dt); got reference={reference!r}.")


def check_constraints(constraints, n: int) -> list:
    """One StateConstraint per state, each with q resolved to n where it was left None (15)."""
    if constraints is None:
        return [unconstrained(q=n) for _ in range(n)]
    if isinstance(constraints, StateConstraint):
        raise ValueError(f"`constraints` must be a sequence of {n} StateConstraint (one per state); got a single "
                         f"StateConstraint: write [constraint] + [pptc.unconstrained()] * {n - 1} or similar.")
    if isinstance(constraints, (str, bytes, dict)) or not hasattr(constraints, "__iter__"):
        raise ValueError(f"`constraints` must be a sequence of {n} StateConstraint (one per state); "
                         f"got constraints={constraints!r}.")
    constraints = list(constraints)
    if len(constraints) != n:
        raise ValueError(f"`constraints` must hold one StateConstraint per state ({n}); got {len(constraints)}.")
    for i, c in enumerate(constraints):
        if not isinstance(c, StateConstraint):
            raise ValueError(f"`constraints[{i}]` must be a StateConstraint; got {c!r}.")
    return [c.resolved(n) for c in constraints]


_FREE = (0.0, None)  # (S_i, bounds_i) of a state without constraint at t
_kappa_terms, _nmf_map = _k.kappa_terms, _k.nmf_map  # the kernels, as module globals (one lookup each)


class PPTC:
    """The proposed controller for a given system, constraints and reference.

    ``law(t, x, theta)`` returns ``(u, dtheta/dt)``; ``law(..., full=True)`` returns every
    intermediate quantity as a dict. Outside a constraint the mapping's ``Hm_i <= 0`` is reported by
    ``margins`` (the simulator's terminal event); exceptions of the user's functions propagate (the
    simulator names them).

    ``constraints`` (None: every state unconstrained) are kept as given, except that a constraint
    whose ``q`` was left None gets q = n, the order of ``system`` (the exponent 2n of (15)). The
    design ``g_lower`` of (25) is ``params.g_lower``, or ``system.g_lower`` when that is None
    (:func:`resolve_g_lower`); ``self.g_lower`` holds the value used.
    """

    name = "pptc"

    def __init__(self, system: HighOrderSystem, params: PPTCParams, constraints=None, reference: Reference = None):
        check_system(system)
        if not isinstance(params, PPTCParams):
            raise ValueError(f"`params` must be a PPTCParams; got params={params!r}.")
        n = system.n
        constraints = check_constraints(constraints, n)
        check_reference(reference)
        self.system, self.params, self.constraints, self.reference = system, params, constraints, reference
        self.n = n
        self.g_lower = resolve_g_lower(params.g_lower, system)  # the design value of (25)
        self.m = params.resolved_m(n)
        if 2 * self.m <= n:
            raise ValueError(f"`m` must satisfy 2m > n (17); got m={self.m} for n={n}.")
        self.h = params.h if params.h is not None else n
        k = design_constants(system.p, params)
        self.p, self.P, self.sig = k["p"], k["P"], k["sigma"]
        self._phi_exp, self._phi_coef = k["phi_exp"], k["phi_coef"]
        self.pf = system.p_float
        self._inv_p = [1.0 / v for v in self.pf]
        self.c = _as_tuple("c", params.c, n)
        self.a = _as_tuple("a", params.a, n)
        self.r = _as_tuple("r", params.r, n)
        self.theta0 = _as_tuple("theta0", params.theta0, n, positive=False)
        self._fz = params.fuzzy
        self._T, self._eps = float(params.T), float(params.eps)
        self._tc = None  # (t, terms of t) of the last call: see _time_terms
        self._own_kappa = type(self).kappa_terms is PPTC.kappa_terms
        # per step i, the constants of the loop of law(), computed as the loop did (so the values are the same)
        self._steps = tuple(
            (self.a[i], 4.0 * self.a[i], self.P[i] - 1.0, self.p + 1.0, self._phi_exp[i], self._phi_coef[i],
             self.c[i], self.sig[i], self.P[i], self.pf[i], self._inv_p[i], self.r[i] / (4.0 * self.a[i]))
            for i in range(n))

    # ---- pieces shared by law, signals and margins
    def kappa_terms(self, t: float) -> tuple[float, float]:
        """(kappa(t), kappa_dot/kappa) of (6) (:func:`pptc.core.kernels.kappa_terms`)."""
        return _kappa_terms(t, self._T, self._eps, self.h)

    def _time_terms(self, t):
        """What the law needs of t alone: (y_d, dy_d/dt, kappa, kappa_dot/kappa, [(S_i, bounds_i or None)]).

        Kept for the last t: the solver evaluates the right-hand side several times at the same t (the
        columns of its finite-difference Jacobian, about half of the calls), and these terms depend on t
        only, so a repeat costs nothing. The memo holds values of pure functions of t; it changes no result.
        """
        c = self._tc
        if c is not None and c[0] == t:
            return c[1]
        yd, ydd = self.reference(t)
        # (6) through the kernel directly unless a subclass has its own scaling (Ref20, Ref47: none)
        ka, lr = _kappa_terms(t, self._T, self._eps, self.h) if self._own_kappa else self.kappa_terms(t)
        cons = []
        for con in self.constraints:
            if not con.intervals:  # never constrained: S_i = 0 at every t
                cons.append(_FREE)
                continue
            s = con.S(t)[0]
            cons.append((s, con.bounds(t)) if s != 0.0 else _FREE)
        v = (yd, ydd, ka, lr, cons)
        self._tc = (t, v)
        return v

    def _map(self, t, x, yd, bounds=None, cons=None):
        """eta, Hm, mu, chi, S, B per state at time t; Hm <= 0 outside the stretched bounds.

        ``bounds``, a list, receives (L, dL/dt, H, dH/dt) per state where S_i > 0 (None elsewhere);
        ``cons`` is the list of (S_i, bounds_i) of :meth:`_time_terms` (computed here when None).
        """
        twom = 2 * self.m
        nmap = _nmf_map
        if cons is None:
            cons = self._time_terms(t)[4]
        n = len(cons)
        Hm, mu, S, eta = [1.0] * n, [1.0] * n, [0.0] * n, [0.0] * n  # a state with S_i = 0 keeps these
        chi = list(x[:n])
        chi[0] = x[0] - yd  # chi_i = xi_i where S_i = 0: e_1 for i = 1, x_i after
        for i, (s, bd) in enumerate(cons):
            if bounds is not None:
                bounds.append(bd)  # None where S_i = 0
            if s == 0.0:
                continue
            xi = chi[i]
            e = xi * s
            L, H = bd[0], bd[2]
            B = L if e <= 0.0 else H
            if L > 0.0 and H > 0.0:
                try:
                    _, hm, m_, c_ = nmap(xi, e, B, twom)
                except OverflowError:  # |eta/B| far beyond 1: far outside the bounds
                    hm = -math.inf
                except ZeroDivisionError:  # Hm = 0, or Hm^2 below the smallest double: on the bound
                    hm = 0.0
            else:  # a boundary that is not positive (or NaN) leaves no room: outside, whichever side e is on
                hm = -math.inf
            Hm[i], S[i], eta[i] = hm, s, e
            if hm <= 0.0:
                mu[i], chi[i] = math.inf, math.copysign(math.inf, xi)
            else:
                mu[i], chi[i] = m_, c_
        return eta, Hm, mu, chi, S

    def margins(self, t: float, x) -> list[float]:
        """Hm_i = 1 - (eta_i/B_i)^{2m} per state: 1 when unconstrained, 0 on the boundary, -inf where
        S_i > 0 and a boundary is not positive (or NaN)."""
        yd, _, _, _, cons = self._time_terms(t)
        return self._map(t, x, yd, None, cons)[1]

    def law(self, t: float, x, theta, full: bool = False):
        """The control u = alpha_n of (24) and dTheta_hat/dt of (26)."""
        # erratum: eq18, eq19, eq35, eq40
        yd, ydd, ka, lr, cons = self._time_terms(t)
        bounds = [] if full else None
        eta, Hm, mu, chi, S = self._map(t, x, yd, bounds, cons)
        n, norm2, gl = self.n, self._fz.norm2_sums, self.g_lower
        alpha_prev = 0.0
        dth = [0.0] * n
        z_l, alpha_l, Lam_l = [], [], []
        sx = sx2 = 0.0  # running sums of Z_i = [x_1..x_i, y_d, dy_d/dt], in the order norm2 sums them
        ydd2 = ydd * ydd
        ys2 = yd * yd
        inf, isinf, sqrt = math.inf, math.isinf, math.sqrt
        for i, (ai, a4, Pm1, p1, phi_exp, phi_coef, ci, sig, P, pf, inv_p, r4) in enumerate(self._steps):
            xi_ = x[i]
            sx += xi_
            sx2 += xi_ * xi_
            zi = chi[i] - alpha_prev
            n2 = norm2(sx + yd + ydd, sx2 + ys2 + ydd2, i + 3)
            th = theta[i]
            Psi = sqrt(1.0 + th * th * n2) / a4 + ai
            phi = ((Pm1 * Psi / p1) ** phi_exp) * phi_coef
            kbar = ci + lr
            Gl = mu[i] * gl * (Hm[i + 1] ** pf if i + 1 < n else 1.0)
            if not (Gl > 0.0) or isinf(Gl):
                Lam = inf
            else:
                Lam = ((sig * kbar / P + phi) / Gl) ** inv_p
            alpha = -Lam * zi
            dth[i] = r4 * abs(zi) ** Pm1 * n2 - kbar * th
            alpha_prev = alpha
            if full:
                z_l.append(zi), alpha_l.append(alpha), Lam_l.append(Lam)
        u = alpha_prev
        if not full:
            return u, dth
        return {
            "u": u, "dtheta": dth, "z": z_l, "alpha": alpha_l, "Lambda": Lam_l, "chi": chi,
            "eta": eta, "Hm": Hm, "mu": mu, "S": S, "yd": yd, "yd_dot": ydd,
            "kappa": ka, "bounds": bounds,
        }

    _law_many_mirrors = law  # the scalar law that law_many reproduces (a subclass with its own law does not use it)

    def law_many(self, t, X, Theta) -> dict:
        """:meth:`law` with ``full=True`` at many samples at once: t (N,), X and Theta (n, N) arrays.

        The same quantities as arrays, (N,) or (n, N), by the same arithmetic vectorised (the tests
        compare it with :meth:`law` sample by sample to ~1e-12); ``bounds`` holds, per state, None for a
        state without constraint, else the arrays (L, dL/dt, H, dH/dt) at every sample. The simulator
        recomputes a run's signals with it after the solve (and falls back to :meth:`law`, sample by
        sample, wherever it gives a value that is not finite, or raises). NumPy warnings are silenced:
        an overflow gives inf, which the caller checks for.
        """
        # erratum: eq18, eq19, eq35, eq40
        from .functions import pair_values

        t = np.asarray(t, dtype=float).ravel()
        X = np.asarray(X, dtype=float).reshape(self.n, -1)
        Theta = np.asarray(Theta, dtype=float).reshape(self.n, -1)
        n, N = self.n, t.size
        ref = self.reference
        vals = getattr(ref, "values", None)
        yd, ydd = vals(t) if vals is not None else pair_values(ref, t)
        yd, ydd = np.asarray(yd, dtype=float), np.asarray(ydd, dtype=float)
        twom = 2 * self.m
        S, eta, Hm, mu = np.zeros((n, N)), np.zeros((n, N)), np.ones((n, N)), np.ones((n, N))
        chi = np.empty((n, N))
        bounds = []
        with np.errstate(all="ignore"):
            if type(self).kappa_terms is PPTC.kappa_terms:  # kappa (6) and kappa_dot/kappa, as kappa_terms
                kappa, _, lr = _k.kappa_many(t, self._T, self._eps, self.h)
            else:  # a subclass with its own scaling (pptc.baselines.Ref20: none)
                kl = np.array([self.kappa_terms(tk) for tk in t.tolist()], dtype=float).reshape(N, 2)
                kappa, lr = kl[:, 0], kl[:, 1]
            for i, con in enumerate(self.constraints):
                xi = X[0] - yd if i == 0 else X[i]
                chi[i] = xi
                if not con.active:
                    bounds.append(None)
                    continue
                Si = con.S_many(t)
                L, Ld = con.lower.values(t)
                H, Hd = con.upper.values(t)
                L, Ld, H, Hd = (np.broadcast_to(np.asarray(v, dtype=float), (N,)) for v in (L, Ld, H, Hd))
                bounds.append((L, Ld, H, Hd))
                on = Si != 0.0
                e = xi * Si
                room = (L > 0.0) & (H > 0.0)
                w, hm, mu_i, chi_i = _k.nmf_map(xi, e, np.where(e <= 0.0, L, H), twom)
                hm = np.where(room, hm, -np.inf)  # no room (a boundary not positive): w = inf, outside
                inside = hm > 0.0
                S[i] = np.where(on, Si, 0.0)
                eta[i] = np.where(on, e, 0.0)
                Hm[i] = np.where(on, hm, 1.0)
                mu[i] = np.where(on, np.where(inside, mu_i, np.inf), 1.0)
                chi[i] = np.where(on, np.where(inside, chi_i, np.copysign(np.inf, xi)), xi)
            fz, gl = self._fz, self.g_lower
            z, alpha, Lam, dth = (np.empty((n, N)) for _ in range(4))
            alpha_prev = np.zeros(N)
            sz, sz2 = np.zeros(N), np.zeros(N)
            for i in range(n):
                sz = sz + X[i]
                sz2 = sz2 + X[i] * X[i]
                zi = chi[i] - alpha_prev
                n2 = fz.norm2_many(sz + yd + ydd, sz2 + yd * yd + ydd * ydd, i + 3)  # Z_i = [x_1..x_i, y_d, dy_d]
                th = Theta[i]
                ai = self.a[i]
                Psi = np.sqrt(1.0 + th * th * n2) / (4.0 * ai) + ai
                Pm1 = self.P[i] - 1.0
                phi = ((Pm1 * Psi / (self.p + 1.0)) ** self._phi_exp[i]) * self._phi_coef[i]
                kbar = self.c[i] + lr
                Gl = mu[i] * gl * (Hm[i + 1] ** self.pf[i] if i + 1 < n else 1.0)
                good = (Gl > 0.0) & ~np.isinf(Gl)
                Li = np.where(good, ((self.sig[i] * kbar / self.P[i] + phi) / np.where(good, Gl, 1.0)) ** self._inv_p[i],
                              np.inf)
                alpha_prev = -Li * zi
                dth[i] = self.r[i] / (4.0 * ai) * np.abs(zi) ** Pm1 * n2 - kbar * th
                z[i], alpha[i], Lam[i] = zi, alpha_prev, Li
        return {"u": alpha_prev, "dtheta": dth, "z": z, "alpha": alpha, "Lambda": Lam, "chi": chi, "eta": eta,
                "Hm": Hm, "mu": mu, "S": S, "yd": yd, "yd_dot": ydd, "kappa": kappa, "bounds": bounds}

    def describe(self) -> dict:
        design = self.params.as_dict(self.n)
        design["g_lower"] = self.g_lower
        return {
            "controller": self.name,
            "design": design,
            "constants": {"p": self.p, "P": self.P, "sigma_lemma4": self.sig},
        }
