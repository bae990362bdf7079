r"""Derivations of the paper's preliminaries with sympy, and the numbers they lead to.

The book's pages *Problem and preliminaries*, *Lemma 1, derived* and *Stretching and the
nonlinear mapping* call this module; nothing in the controller or the simulator depends on it.
Symbolic results are sympy expressions in the paper's symbols (``t, T, eps, c, rho, V0``);
numeric helpers take a float or an array and return the same shape, and validate their inputs
(``ValueError`` naming the argument and its value).

Sections
--------
* one-sided derivatives of a piecewise function at a break point (:func:`one_sided_derivatives`,
  :func:`smoothness`), used for (6), (15) and (17)-(18);
* Assumptions 1-2 and the stretched bounds (21): :func:`reference_kinks`,
  :func:`reference_bounds`, :func:`g_range`, :func:`stretched_bounds`;
* the scaling function (6) and Remark 3: :func:`kappa_expr`, :func:`kappa_smoothness`,
  :func:`kappa_derivative_table`, :func:`kappa_log_rate_peak`, :func:`kappa_log_rate_peak_symbolic`,
  :func:`kappa_log_rate_peak_width`, :func:`kappa_log_rate_smoothness`, :func:`singular_scaling`;
* Lemma 1 (7)-(10): :func:`lemma1_derivation` (each step with a residual that simplifies to 0)
  and :class:`Lemma1Case`, a V(t) meeting (7) with equality, against the printed and corrected
  bounds;
* the stretching function (15): :func:`log_stretch` (ln S_i, exact where S_i underflows),
  :func:`stretch_smoothness` (and its table), :func:`stretch_fall_times` (and its table),
  :func:`underflow_time`, :func:`underflow_intervals`;
* the mapping (16)-(22): :func:`nmf_derivation` (mu_i, upsilon_i and b_i2 by differentiating
  (19)), :func:`nmf_smoothness`, :func:`nmf_mu_upsilon_symbolic`, :func:`nmf_rate_check`
  ((22) against central differences), :func:`nmf_roundtrip_errors` (Remark 7);
* claims decided analytically: :func:`remark8_range` (Remark 8, e_1 = z_1 script-H_1 against [17]-[19]'s
  e_1 = z_1 p), :func:`remark4_relaxation` (Remark 4, (7) against V' <= -kappa_1 V of [42], [43]),
  :func:`nmf_blowup` ((20) in both directions), :func:`stf_at_T` (Remark 11, T/(T - t) against (6) at T).
"""
# erratum: eq8, eq9, lemma1-limit, eq18, eq19, eq22-b12, eq21
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..core import kernels as _k
from ..core.checks import check_intervals, check_sigma, integer, positive, unit_open
from ..core.functions import kappa as _kappa_num
from ..core.text import fmt
from ..core.functions import kappa_log_rate_peak  # noqa: F401 (its home is pptc.core.functions; the book calls it here)
from ..core.functions import nmf as _nmf
from ..core.functions import nmf_inverse as _nmf_inverse
from ..core.functions import nmf_mu_upsilon as _nmf_mu_upsilon

__all__ = [
    "t", "T", "eps", "c", "rho", "V0",
    "Jump", "Smoothness", "Step",
    "one_sided_derivatives", "smoothness",
    "Kink", "reference_kinks", "reference_bounds", "g_range", "stretched_bounds",
    "kappa_expr", "kappa_rate_expr", "kappa_smoothness", "kappa_log_rate_peak",
    "kappa_log_rate_peak_symbolic", "kappa_log_rate_expr", "kappa_log_rate_smoothness", "kappa_log_rate_peak_width",
    "kappa_derivative_table", "singular_scaling",
    "lemma1_derivation", "Lemma1Case",
    "log_stretch", "stretch_smoothness", "stretch_smoothness_table", "Fall", "stretch_fall_times",
    "fall_times_table", "underflow_time", "underflow_intervals",
    "LOG_TINY",
    "nmf_derivation", "nmf_smoothness", "nmf_mu_upsilon_symbolic", "RateCheck", "nmf_rate_check",
    "nmf_roundtrip_errors",
    "Remark8Range", "remark8_range", "Remark4Relaxation", "remark4_relaxation", "NmfBlowup", "nmf_blowup",
    "StfAtT", "stf_at_T",
]

# The paper's symbols (positive reals).
t, T, eps, c, rho, V0 = sp.symbols("t T varepsilon c varrho V_0", positive=True)
_s = sp.Symbol("s", nonnegative=True)  # s = 1 - t/T in (6)

#: ln of the smallest positive double (4.9e-324): below it, exp() returns 0 in double precision.
LOG_TINY = math.log(np.nextafter(0.0, 1.0))


# =========================================================================== validation
# The checks are pptc.core.checks' (one checker for the library): integer, positive, unit_open, check_sigma.
def _intervals(intervals):
    """Constraint intervals as float pairs, ordered and disjoint (t_e may be inf): pptc.core.checks.check_intervals."""
    try:
        return list(check_intervals(intervals))
    except ValueError as err:
        raise ValueError(f"`intervals` must be ordered, disjoint pairs 0 <= t_s <= t_e (t_e may be inf); "
                         f"got intervals={intervals!r} ({err})") from None


def _sigmas(sigma, k):
    return [float(v) for v in check_sigma(sigma, k)]


# =========================================================================== one-sided derivatives
@dataclass(frozen=True)
class Jump:
    """The k-th derivatives of the left and right pieces at a break point."""

    order: int
    left: sp.Expr
    right: sp.Expr

    @property
    def jump(self) -> sp.Expr:
        return sp.simplify(self.right - self.left)

    @property
    def continuous(self) -> bool:
        return self.jump == 0


@dataclass(frozen=True)
class Smoothness:
    """How smooth a piecewise function is at a break point.

    ``continuous_up_to`` is the largest k with derivatives 0..k equal on both sides (-1 when the
    function itself jumps; ``max_order`` when no checked derivative jumps); ``first_jump`` is the
    :class:`Jump` of the lowest order that differs (None if none did).
    """

    at: object
    continuous_up_to: int
    first_jump: Jump | None
    jumps: tuple = field(repr=False, default=())


def one_sided_derivatives(left, right, var, at, orders) -> tuple:
    """The derivatives of orders ``orders`` of two expressions at ``var = at``, as :class:`Jump`s.

    ``left`` is the piece that holds for ``var < at``, ``right`` the one for ``var > at``.
    """
    out = []
    for k in orders:
        k = int(k)
        if k < 0:
            raise ValueError(f"`orders` must be nonnegative integers; got orders={orders!r}.")
        dl = sp.simplify(sp.diff(left, var, k).subs(var, at)) if k else sp.simplify(sp.sympify(left).subs(var, at))
        dr = sp.simplify(sp.diff(right, var, k).subs(var, at)) if k else sp.simplify(sp.sympify(right).subs(var, at))
        out.append(Jump(k, dl, dr))
    return tuple(out)


def smoothness(left, right, var, at, max_order: int) -> Smoothness:
    """:class:`Smoothness` of the function equal to ``left`` before ``at`` and ``right`` after."""
    if isinstance(max_order, bool) or int(max_order) != max_order or max_order < 0:
        raise ValueError(f"`max_order` must be a nonnegative integer; got max_order={max_order!r}.")
    jumps = one_sided_derivatives(left, right, var, at, range(int(max_order) + 1))
    k = -1
    first = None
    for j in jumps:
        if j.continuous:
            k = j.order
        else:
            first = j
            break
    return Smoothness(at, k, first, jumps)


# =========================================================================== Assumptions 1-2, (21)
@dataclass(frozen=True)
class Kink:
    """A break point of y_d: its value and derivative just before and at it."""

    t: float
    y_left: float
    y_right: float
    dy_left: float
    dy_right: float

    @property
    def jump_y(self) -> float:
        return self.y_right - self.y_left

    @property
    def jump_dy(self) -> float:
        return self.dy_right - self.dy_left


def reference_kinks(reference) -> tuple:
    """Every break of a reference y_d (its ``breaks``) with the one-sided values of y_d, dy_d/dt.

    For a :class:`~pptc.systems.PiecewiseReference` both sides are evaluated exactly, from the
    piece before and the piece after the break at the break itself; for another reference with
    ``breaks`` the left side is taken 1e-9 s before it.
    """
    if not callable(reference):
        raise ValueError(f"`reference` must be a callable y_d(t) -> (y_d, dy_d/dt); got reference={reference!r}.")
    out = []
    pieces = getattr(reference, "pieces", None)
    for k, b in enumerate(getattr(reference, "breaks", ()) or ()):
        b = float(b)
        if pieces is not None:
            yl, dl = pieces[k](b)
            yr, dr = pieces[k + 1](b)
        else:
            yl, dl = reference(b - 1e-9)
            yr, dr = reference(b)
        out.append(Kink(b, float(yl), float(yr), float(dl), float(dr)))
    return tuple(out)


def reference_bounds(reference, t_final: float, dt: float = 1e-3) -> dict:
    """max |y_d| and max |dy_d/dt| sampled every ``dt`` on [0, t_final] (Assumption 1: bounded)."""
    t_final, dt = positive(t_final, "t_final"), positive(dt, "dt")
    tt = np.linspace(0.0, t_final, int(math.ceil(t_final / dt)) + 1)
    y, dy = reference.values(tt)
    return {"max_abs_yd": float(np.max(np.abs(y))), "max_abs_yd_dot": float(np.max(np.abs(dy))),
            "samples": int(tt.size)}


def g_range(system, lo: float, hi: float, samples: int = 9) -> tuple:
    """(min, max) of each g_i of (1) over the box [lo, hi]^n, on a grid of ``samples`` per axis.

    Assumption 2 asks 0 < g_lower <= |g_i|; the minimum over a box is what a chosen g_lower of
    (25) is compared with.
    """
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"`lo` and `hi` must be finite with lo < hi; got lo={lo!r}, hi={hi!r}.")
    samples = integer(samples, "samples")
    if samples < 2:
        raise ValueError(f"`samples` must be at least 2; got samples={samples!r}.")
    n = system.n
    axis = np.linspace(lo, hi, samples)
    grids = np.meshgrid(*([axis] * n), indexing="ij")
    pts = np.stack([g.ravel() for g in grids], axis=1)
    vals = np.array([[gi(list(x)) for gi in system.g] for x in pts], dtype=float)
    return tuple((float(vals[:, i].min()), float(vals[:, i].max())) for i in range(n))


def stretched_bounds(constraint, t):
    """The bounds (21) of xi_i (e_1 for i = 1, x_i for i >= 2): ``(-L_i/S_i, H_i/S_i)``.

    Equal to (-L_i, H_i) on the constraint intervals (S_i = 1); -inf and +inf where S_i is 0
    in double precision, and for a state with no constraint at all.
    """
    # erratum: eq21
    t = np.asarray(t, dtype=float)
    if not constraint.active:
        return np.full(t.shape, -np.inf), np.full(t.shape, np.inf)
    S = constraint.S_array(t)
    L, _ = constraint.lower.values(t)
    H, _ = constraint.upper.values(t)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lo = np.where(S > 0, -L / np.where(S > 0, S, 1.0), -np.inf)
        hi = np.where(S > 0, H / np.where(S > 0, S, 1.0), np.inf)
    return lo, hi


# =========================================================================== kappa (6), Remark 3
def kappa_expr(h: int = 2) -> sp.Expr:
    """kappa(t) of (6) on [0, T]: ``1/(eps + (1 - t/T)^h)`` (h printed as n); 1/eps after T."""
    h = integer(h, "h")
    return 1 / (eps + (1 - t / T) ** h)


def kappa_rate_expr(h: int = 2) -> sp.Expr:
    """The closed form of dkappa/dt on [0, T): ``h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h)^2)`` (>= 0)."""
    h = integer(h, "h")
    return h * (1 - t / T) ** (h - 1) / (T * (eps + (1 - t / T) ** h) ** 2)


def kappa_smoothness(h: int = 2, max_order: int | None = None) -> Smoothness:
    """One-sided derivatives of (6) at t = T (left: the first branch, right: 1/eps).

    The first branch is ``(1/eps) sum_j (-s^h/eps)^j`` in s = 1 - t/T, so only derivatives whose
    order is a multiple of h are nonzero at s = 0: kappa is C^{h-1} at T and its h-th derivative
    jumps by ``-(-1)^h h!/(T^h eps^2)`` (the paper's property 2 says C^h).
    """
    h = integer(h, "h")
    return _kappa_smoothness(h, h + 1 if max_order is None else int(max_order))


@functools.lru_cache(maxsize=None)
def _kappa_smoothness(h, max_order):
    return smoothness(kappa_expr(h), 1 / eps, t, T, max_order)


def kappa_log_rate_peak_symbolic(h: int = 2) -> tuple[sp.Expr, sp.Expr]:
    """(s*, peak) of kappa_dot/kappa by sympy: the positive root of d/ds [h s^{h-1}/(T(eps+s^h))]."""
    h = integer(h, "h")
    if h == 1:
        return sp.Integer(0), 1 / (T * eps)
    rate = h * _s ** (h - 1) / (T * (eps + _s ** h))
    roots = [r for r in sp.solve(sp.diff(rate, _s), _s) if r.is_positive]
    if len(roots) != 1:  # pragma: no cover - the stationarity condition has one positive root
        raise RuntimeError(f"expected one positive stationary point, got {roots!r}")
    s_star = sp.simplify(roots[0])
    return s_star, sp.simplify(rate.subs(_s, s_star))


def kappa_log_rate_expr(h: int = 2) -> sp.Expr:
    """kappa_dot/kappa on [0, T) (the term of kbar_i in (25)): ``h (1-t/T)^{h-1} / (T (eps + (1-t/T)^h))``; 0 after T."""
    h = integer(h, "h")
    return h * (1 - t / T) ** (h - 1) / (T * (eps + (1 - t / T) ** h))


def kappa_log_rate_smoothness(h: int = 2, max_order: int = 2) -> Smoothness:
    """One-sided derivatives of kappa_dot/kappa at T (right: 0). For h = 1 it jumps from 1/(T eps)
    to 0; for h = 2 it is continuous and its slope jumps from -2/(T^2 eps) to 0; for h >= 3 it is C^1."""
    h = integer(h, "h")
    return smoothness(kappa_log_rate_expr(h), sp.Integer(0), t, T, max_order)


def kappa_log_rate_peak_width(T: float, eps: float, h: int = 2, fraction: float = 0.5) -> tuple[float, float]:
    """The interval (t_lo, t_hi) on which kappa_dot/kappa is at least ``fraction`` of its peak.

    For h = 1 the rate increases up to T, so t_hi = T. Found by root finding on both sides of
    the peak (:func:`kappa_log_rate_peak`).
    """
    from scipy.optimize import brentq

    from ..core.functions import kappa_log_rate

    T, eps, h = positive(T, "T"), unit_open(eps, "eps"), integer(h, "h")
    fraction = unit_open(fraction, "fraction")
    tp, peak = kappa_log_rate_peak(T, eps, h)
    g = lambda s: float(kappa_log_rate(s, T, eps, h)) - fraction * peak  # noqa: E731
    t_left = T * (1 - 1e-15)  # the rate is 0 at T itself (the right branch of (6))
    lo = brentq(g, 0.0, tp if h > 1 else t_left) if g(0.0) < 0 else 0.0
    if h == 1:
        return lo, T
    return lo, brentq(g, tp, t_left)


def kappa_derivative_table(hs=(1, 2, 3, 4)) -> str:
    """Markdown table: for each exponent h of (6), the one-sided derivatives of kappa at T that differ.

    Columns: h; the smoothness order (C^k); the order of the first derivative that jumps; its
    value from the left (sympy) and from the right. Each row comes from :func:`kappa_smoothness`.
    """
    rows = ["| $h$ (printed $n$) | $\\kappa$ is $C^k$ at $T$, $k =$ | first jumping derivative | from the left | "
            "from the right |", "|---|---|---|---|---|"]
    for h in hs:
        sm = kappa_smoothness(h)
        j = sm.first_jump
        rows.append(f"| {h} | {sm.continuous_up_to} | $\\kappa^{{({j.order})}}$ | ${sp.latex(j.left)}$ | "
                    f"${sp.latex(j.right)}$ |")
    return "\n".join(rows)


def singular_scaling(t, T: float):
    """The scaling ``T/(T - t)`` of [39], [40] (Remark 3) and its log-rate ``1/(T - t)``.

    Both are +inf at t >= T (the function is not defined there: the singularity the paper
    criticises). Returns ``(kappa, kappa_dot/kappa)`` with the shape of ``t``.
    """
    T = positive(T, "T")
    t = np.asarray(t, dtype=float)
    with np.errstate(divide="ignore"):
        d = np.where(t < T, T - t, 0.0)
        k = np.where(t < T, T / np.where(d > 0, d, 1.0), np.inf)
        r = np.where(t < T, 1.0 / np.where(d > 0, d, 1.0), np.inf)
    return k, r


# =========================================================================== Lemma 1
@dataclass(frozen=True)
class Step:
    """One step of a derivation: what it states, the sympy result, and a residual that must be 0."""

    name: str
    statement: str  # the claim in words
    expr: sp.Expr  # the result of the step
    residual: sp.Expr  # simplifies to 0 when the step holds

    @property
    def holds(self) -> bool:
        return sp.simplify(self.residual) == 0

    def latex(self) -> str:
        return sp.latex(self.expr)


def lemma1_derivation() -> dict:
    r"""The proof of Lemma 1, step by step, each step with a residual that simplifies to 0.

    Steps (keys of the returned dict):

    ``"8"``
        Vbar = kappa V; with (7) as an equality, dVbar/dt = kappa_dot V + kappa V_dot equals
        -c Vbar + kappa rho (so (7) gives (8) as an inequality, kappa > 0).
    ``"variation"``
        The solution of (8) with equality: Vbar(t) = e^{-ct} (Vbar(0) + rho int_0^t e^{cs} kappa ds).
    ``"comparison"``
        The comparison system w' = -c w + rho/eps (kappa <= 1/eps), w(0) = Vbar(0) = V(0)/(1+eps),
        solved by ``dsolve``: w = V0 e^{-ct}/(1+eps) + rho/(c eps) (1 - e^{-ct}): the correct (9)
        has e^{-ct}; as printed it has e^{-t}.
    ``"9 printed gap"``
        corrected (9) minus printed (9) = V0 (e^{-ct} - e^{-t})/(1+eps): positive for c < 1, t > 0,
        so the printed bound is below the correct one there.
    ``"after T"``
        For t >= T, kappa = 1/eps and (10) gives V <= eps V0 e^{-ct}/(1+eps) + rho/c (1 - e^{-ct});
        the residual shows eps V0 + rho/c minus this is eps V0 (1 - e^{-ct}/(1+eps)) + rho e^{-ct}/c >= 0.
    ``"limit"``
        The bound tends to rho/c as t -> inf: an upper bound, so limsup V <= rho/c (not V -> rho/c).
    ``"counterexample"``
        V = V0 e^{-ct}/((1+eps) kappa) meets (7) with rho = 0 with equality and so, for every
        rho > 0, with strict inequality; it tends to 0, not to rho/c.
    """
    # erratum: eq8, eq9, lemma1-limit
    return dict(_lemma1_steps())


@functools.lru_cache(maxsize=None)
def _lemma1_steps():
    # erratum: eq8, eq9, lemma1-limit
    kap = sp.Function("kappa", positive=True)(t)
    V = sp.Function("V", positive=True)(t)
    kd = sp.diff(kap, t)
    Vdot_7 = -c * V - kd / kap * V + rho  # (7) with equality
    dVbar = sp.diff(kap * V, t).subs(sp.Derivative(V, t), Vdot_7)
    rhs8 = -c * kap * V + kap * rho
    steps = {"8": Step("8", "d(kappa V)/dt with (7) substituted equals -c kappa V + kappa rho", sp.expand(dVbar),
                       sp.simplify(dVbar - rhs8))}

    tau = sp.Symbol("tau", positive=True)
    kap_tau = sp.Function("kappa", positive=True)(tau)
    Vb0 = sp.Symbol(r"\bar{V}_0", positive=True)
    var = sp.exp(-c * t) * (Vb0 + rho * sp.Integral(sp.exp(c * tau) * kap_tau, (tau, 0, t)))
    steps["variation"] = Step("variation", "Vbar = e^{-ct}(Vbar(0) + rho int_0^t e^{c tau} kappa d tau) solves (8) with equality",
                              var, sp.simplify(sp.diff(var, t) + c * var - rho * kap))

    w = sp.Function("w")
    sol = sp.dsolve(sp.Eq(w(t).diff(t), -c * w(t) + rho / eps), w(t), ics={w(0): V0 / (1 + eps)}).rhs
    corrected = V0 * sp.exp(-c * t) / (1 + eps) + rho / (c * eps) * (1 - sp.exp(-c * t))
    steps["comparison"] = Step("comparison", "w' = -c w + rho/eps, w(0) = V0/(1+eps) has w = V0 e^{-ct}/(1+eps) + rho(1-e^{-ct})/(c eps)",
                               corrected, sp.simplify(sol - corrected))

    printed9 = V0 * sp.exp(-t) / (1 + eps) + rho / (c * eps)
    minimal9 = V0 * sp.exp(-c * t) / (1 + eps) + rho / (c * eps)
    gap = V0 * (sp.exp(-c * t) - sp.exp(-t)) / (1 + eps)
    steps["9 printed gap"] = Step("9 printed gap", "(9) with e^{-ct} minus (9) as printed = V0 (e^{-ct} - e^{-t})/(1+eps)",
                                  gap, sp.simplify(minimal9 - printed9 - gap))

    after = eps * corrected  # (10) with kappa = 1/eps
    claim = eps * V0 + rho / c
    margin = eps * V0 * (1 - sp.exp(-c * t) / (1 + eps)) + rho * sp.exp(-c * t) / c
    steps["after T"] = Step("after T", "eps V0 + rho/c - [eps V0 e^{-ct}/(1+eps) + rho(1-e^{-ct})/c] = "
                            "eps V0 (1 - e^{-ct}/(1+eps)) + rho e^{-ct}/c, a sum of positive terms",
                            eps * V0 * sp.exp(-c * t) / (1 + eps) + rho / c * (1 - sp.exp(-c * t)),
                            sp.simplify(claim - after - margin))

    lim = sp.cancel(sp.limit(after, t, sp.oo))
    steps["limit"] = Step("limit", "the bound of (10) tends to rho/c as t -> oo", lim, sp.simplify(lim - rho / c))

    kk = kappa_expr(2)
    Vc = V0 * sp.exp(-c * t) / ((1 + eps) * kk)
    res = sp.diff(Vc, t) - (-c * Vc - sp.diff(kk, t) / kk * Vc)
    steps["counterexample"] = Step("counterexample", "V = V0 e^{-ct}/((1+eps) kappa) meets (7) with rho = 0 with equality "
                                   "(h = 2; every h alike); it tends to 0", Vc, sp.simplify(res))
    return tuple(steps.items())


def _kappa_int(a, b, c_, T_, eps_, h):
    """int_a^b e^{c s} kappa(s) ds for 0 <= a <= b <= T (adaptive quadrature; kappa is smooth there)."""
    from scipy.integrate import quad

    if b <= a:
        return 0.0
    val, _ = quad(lambda s: math.exp(c_ * s) / (eps_ + (1.0 - s / T_) ** h), a, b, epsabs=0.0, epsrel=1e-12,
                  limit=200)
    return val


@dataclass(frozen=True)
class Lemma1Case:
    """A Lyapunov-like V(t) that meets (7) with equality, for checking (9)-(10).

    V(t) = e^{-ct} (V0/(1+eps) + rho int_0^t e^{cs} kappa(s) ds) / kappa(t), kappa of (6) with
    exponent h. It is positive, satisfies (7) (with equality), and so every bound Lemma 1 proves
    must hold for it.
    """
    # erratum: eq9

    V0: float = 1.0  # V(0)
    c: float = 0.1  # c of (7)
    rho: float = 1e-6  # varrho of (7)
    T: float = 4.0  # T of (6)
    eps: float = 1e-4  # eps of (6)
    h: int = 2  # exponent of (6), printed n

    def __post_init__(self):
        for k in ("V0", "c", "rho", "T"):
            positive(getattr(self, k), k)
        unit_open(self.eps, "eps")
        integer(self.h, "h")

    def _I(self, t):
        """int_0^t e^{cs} kappa(s) ds, for an array of times."""
        t = np.asarray(t, dtype=float)
        if np.any(t < 0) or not np.all(np.isfinite(t)):
            raise ValueError(f"`t` must be finite and nonnegative; got min t={np.min(t)!r}.")
        flat = t.ravel()
        order = np.argsort(flat)
        out = np.empty(flat.size)
        acc, prev = 0.0, 0.0
        IT = None
        for k in order:
            s = flat[k]
            if s <= self.T:
                acc += _kappa_int(prev, s, self.c, self.T, self.eps, self.h)
                prev = s
                out[k] = acc
            else:
                if IT is None:
                    IT = acc + _kappa_int(prev, self.T, self.c, self.T, self.eps, self.h)
                    prev = self.T
                out[k] = np.nan  # filled by V() in a stable form
        return out.reshape(t.shape), IT

    def V(self, t):
        """V(t), the solution of (7) with equality."""
        t = np.asarray(t, dtype=float)
        I, IT = self._I(t)
        kap = _kappa_num(t, self.T, self.eps, self.h)
        before = np.exp(-self.c * t) * (self.V0 / (1 + self.eps) + self.rho * np.nan_to_num(I)) / kap
        if IT is None:
            return before
        # t > T: kappa = 1/eps; Vbar = e^{-ct}(V0/(1+eps) + rho I(T)) + rho (1 - e^{-c(t-T)})/(c eps)
        after = (self.eps * np.exp(-self.c * t) * (self.V0 / (1 + self.eps) + self.rho * IT)
                 + self.rho / self.c * (1.0 - np.exp(-self.c * (t - self.T))))
        return np.where(t <= self.T, before, after)

    def V_homogeneous(self, t):
        """V0 e^{-ct} / ((1+eps) kappa(t)): (7) with equality for rho = 0, so strictly for this case's rho > 0.

        It tends to 0, not to rho/c: the lemma's "V -> rho/c" can only mean limsup V <= rho/c.
        """
        t = np.asarray(t, dtype=float)
        return self.V0 * np.exp(-self.c * t) / ((1 + self.eps) * _kappa_num(t, self.T, self.eps, self.h))

    def bound(self, t, form: str = "corrected"):
        """The right-hand side of (10).

        ``form="printed"``: V0 e^{-t}/((1+eps) kappa) + rho/(c eps kappa), as printed;
        ``"corrected"``: e^{-ct} in place of e^{-t}; ``"sharp"``: the comparison solution,
        V0 e^{-ct}/((1+eps) kappa) + rho (1 - e^{-ct})/(c eps kappa).
        """
        if form not in ("printed", "corrected", "sharp"):
            raise ValueError(f"`form` must be 'printed', 'corrected' or 'sharp'; got form={form!r}.")
        t = np.asarray(t, dtype=float)
        kap = _kappa_num(t, self.T, self.eps, self.h)
        decay = np.exp(-t) if form == "printed" else np.exp(-self.c * t)
        forcing = self.rho / (self.c * self.eps) * ((1.0 - np.exp(-self.c * t)) if form == "sharp" else 1.0)
        return (self.V0 * decay / (1 + self.eps) + forcing) / kap

    def claim_after_T(self) -> float:
        """Lemma 1's conclusion for t >= T: eps V(0) + rho/c."""
        return self.eps * self.V0 + self.rho / self.c

    def residual(self, t, dt: float = 1e-6):
        """Central difference of V minus the right-hand side of (7) at times ``t`` (0 if (7) holds with equality).

        Relative to max(|dV/dt|, rho): a number of the order of the quadrature and differencing error.
        """
        from ..core.functions import kappa_log_rate

        dt = positive(dt, "dt")
        t = np.asarray(t, dtype=float)
        Vp, Vm, V = self.V(t + dt), self.V(np.maximum(t - dt, 0.0)), self.V(t)
        dV = (Vp - Vm) / (t + dt - np.maximum(t - dt, 0.0))
        rhs = -self.c * V - kappa_log_rate(t, self.T, self.eps, self.h) * V + self.rho
        return (dV - rhs) / np.maximum(np.abs(dV), self.rho)


# =========================================================================== stretching (15)
def log_stretch(t, intervals, sigma=0.01, q: int = 2):
    """ln S_i(t) = Gamma of (15): 0 on the intervals, -inf when there is no interval.

    Exact where S_i itself underflows to 0 in double precision (Gamma < :data:`LOG_TINY`).
    ``q`` is half the exponent of (15), printed there as 2n.

    Pieces: before the first interval Gamma_1 = -(t - t_s1)^{2q}/sigma_1; in the gap j
    Gamma_{j+1} = ((t - (t_e,j + t_s,j+1)/2)^{2q} - ((t_e,j - t_s,j+1)/2)^{2q})/sigma_{j+1};
    after the last Gamma_{k+1} = -(t_e,k - t)^{2q}/sigma_{k+1}.
    """
    ivs = _intervals(intervals)
    q = integer(q, "q")
    sig = _sigmas(sigma, len(ivs))
    return _k.gamma_many(np.asarray(t, dtype=float), *_k.stretch_pieces(ivs, sig), 2 * q)[0]


def _rat(x):
    """A float as the exact decimal it prints as (0.01 -> 1/100), for readable sympy results."""
    return sp.Rational(repr(float(x))) if math.isfinite(x) else sp.oo


def stretch_smoothness(intervals, sigma=0.01, q: int = 2, max_order: int | None = None) -> tuple:
    """How smooth S_i of (15) is at every interval end, from sympy's one-sided derivatives.

    Returns one ``(kind, Smoothness)`` per break point, kind among ``"start of the first
    interval"``, ``"end of an interval, a gap follows"``, ``"start of an interval after a gap"``,
    ``"end of the last interval"``. The end pieces Gamma_1, Gamma_{k+1} leave S_i C^{2q-1};
    a gap piece starts with slope dGamma/dt = -2q |half|^{2q-1}/sigma, so S_i' jumps at both ends of
    every gap (S_i is only continuous there, property 3 of (15)).
    """
    ivs = _intervals(intervals)
    q = integer(q, "q")
    sig = _sigmas(sigma, len(ivs))
    mo = 2 * q + 1 if max_order is None else max_order
    e = 2 * q
    out = []
    if not ivs:
        return ()
    ts1 = _rat(ivs[0][0])
    if ivs[0][0] > 0:
        out.append(("start of the first interval",
                    smoothness(sp.exp(-(t - ts1) ** e / _rat(sig[0])), sp.Integer(1), t, ts1, mo)))
    for j, (a, b) in enumerate(ivs):
        if not math.isfinite(b):
            break
        if j + 1 < len(ivs):
            a2 = ivs[j + 1][0]
            mid, half = (_rat(b) + _rat(a2)) / 2, (_rat(b) - _rat(a2)) / 2
            gam = sp.exp(((t - mid) ** e - half ** e) / _rat(sig[j + 1]))
            out.append(("end of an interval, a gap follows", smoothness(sp.Integer(1), gam, t, _rat(b), mo)))
            out.append(("start of an interval after a gap", smoothness(gam, sp.Integer(1), t, _rat(a2), mo)))
        else:
            out.append(("end of the last interval",
                        smoothness(sp.Integer(1), sp.exp(-(_rat(b) - t) ** e / _rat(sig[-1])), t, _rat(b), mo)))
    return tuple(out)


@dataclass(frozen=True)
class Fall:
    """How long S_i of (15) takes to go between 1 (at a break point) and ``level`` (None: never)."""

    kind: str
    t_break: float  # the interval end or start
    t_level: float | None  # where S_i = level
    duration: float | None  # |t_level - t_break|


def stretch_fall_times(intervals, sigma=0.01, q: int = 2, level: float = 0.01) -> tuple:
    """Closed-form times for S_i of (15) to fall from 1 to ``level`` away from each interval.

    Solving Gamma = ln(level): before the first interval and after the last,
    |t - t_break| = (-sigma ln level)^{1/(2q)}; in a gap of half-length |half|,
    |t - mid| = (half^{2q} + sigma ln level)^{1/(2q)} (no solution when the gap's minimum
    exp(-half^{2q}/sigma) stays above ``level``). This is Fig. 1's claim in numbers.
    """
    ivs = _intervals(intervals)
    q = integer(q, "q")
    sig = _sigmas(sigma, len(ivs))
    level = unit_open(level, "level")
    e = 2 * q
    ln = math.log(level)
    out = []
    if not ivs:
        return ()
    if ivs[0][0] > 0:
        d = (-sig[0] * ln) ** (1.0 / e)
        tl = ivs[0][0] - d
        out.append(Fall("before the first interval", ivs[0][0], tl if tl >= 0 else None, d if tl >= 0 else None))
    for j, (a, b) in enumerate(ivs):
        if not math.isfinite(b):
            break
        if j + 1 < len(ivs):
            a2 = ivs[j + 1][0]
            mid, half = 0.5 * (b + a2), 0.5 * (a2 - b)
            rhs = half ** e + sig[j + 1] * ln
            if rhs <= 0:
                out.append(Fall(f"after interval {j + 1} (gap)", b, None, None))
                out.append(Fall(f"before interval {j + 2} (gap)", a2, None, None))
            else:
                r = rhs ** (1.0 / e)
                out.append(Fall(f"after interval {j + 1} (gap)", b, mid - r, mid - r - b))
                out.append(Fall(f"before interval {j + 2} (gap)", a2, mid + r, a2 - (mid + r)))
        else:
            d = (-sig[-1] * ln) ** (1.0 / e)
            out.append(Fall("after the last interval", b, b + d, d))
    return tuple(out)


def underflow_time(intervals, sigma=0.01, q: int = 2) -> float | None:
    """The time before the first interval where S_i of (15) reaches the smallest positive double.

    Before it, S_i evaluates to exactly 0 in double precision (exact value exp(Gamma_1) with
    Gamma_1 < ln 4.9e-324 = -744.4), so the stretched bounds are infinite there and the
    constraint is numerically absent. None when S_i(0) is representable, or there is no
    interval.
    """
    ivs = _intervals(intervals)
    q = integer(q, "q")
    sig = _sigmas(sigma, len(ivs))
    if not ivs or ivs[0][0] == 0:
        return None
    d = (-sig[0] * LOG_TINY) ** (1.0 / (2 * q))
    tu = ivs[0][0] - d
    return tu if tu > 0 else None


def underflow_intervals(intervals, sigma=0.01, q: int = 2, t_final: float | None = None) -> tuple:
    """Where S_i of (15) is below the smallest positive double: ``((a, b), ...)`` with Gamma < :data:`LOG_TINY`.

    There S_i evaluates to 0 (within ln 2 of an edge, rounding may still give 4.9e-324).

    Before the first interval that is [0, t_u) (:func:`underflow_time`); inside a gap of half-length
    |half| it is |t - mid| < (half^{2q} + sigma ln tiny)^{1/(2q)} when that is real; after the last
    interval it is (t_e + (-sigma ln tiny)^{1/(2q)}, t_final) (``t_final`` None: inf). On these
    intervals the stretched bounds (21) are infinite and the constraint is numerically absent.
    """
    ivs = _intervals(intervals)
    q = integer(q, "q")
    sig = _sigmas(sigma, len(ivs))
    tf = math.inf if t_final is None else positive(t_final, "t_final")
    e = 2 * q
    out = []
    if not ivs:
        return ((0.0, tf),)
    tu = underflow_time(ivs, sig, q)
    if tu is not None:
        out.append((0.0, tu))
    for j, (a, b) in enumerate(ivs):
        if not math.isfinite(b):
            break
        if j + 1 < len(ivs):
            a2 = ivs[j + 1][0]
            mid, half = 0.5 * (b + a2), 0.5 * (a2 - b)
            rhs = half ** e + sig[j + 1] * LOG_TINY
            if rhs > 0:
                r = rhs ** (1.0 / e)
                out.append((mid - r, mid + r))
        else:
            d = (-sig[-1] * LOG_TINY) ** (1.0 / e)
            if b + d < tf:
                out.append((b + d, tf))
    return tuple((lo, min(hi, tf)) for lo, hi in out if lo < tf)


def fall_times_table(intervals, sigmas=(0.01, 0.02, 0.03), qs=(2,), level: float = 0.01) -> str:
    """Markdown table of :func:`stretch_fall_times`: one row per break point, one column per (sigma, q).

    Entries are the time (s) for S_i to go between 1 at the break and ``level``; "never" when S_i
    stays above ``level`` in that gap.
    """
    cols = [(s_, q_) for q_ in qs for s_ in sigmas]
    per = [stretch_fall_times(intervals, s_, q_, level) for s_, q_ in cols]
    head = " | ".join((f"$\\sigma = {s_:g}$" if len(qs) == 1 else f"$\\sigma = {s_:g}$, $2n = {2 * q_}$")
                      for s_, q_ in cols)
    rows = [f"| break point | where | {head} |", "|---|---|" + "---|" * len(cols)]
    for k, f0 in enumerate(per[0]):
        cells = " | ".join("never" if p[k].duration is None else fmt(p[k].duration) for p in per)
        rows.append(f"| $t = {f0.t_break:g}$ | {f0.kind} | {cells} |")
    return "\n".join(rows)


def stretch_smoothness_table(intervals, sigma=0.01, q: int = 2) -> str:
    """Markdown table of :func:`stretch_smoothness`: per break point, the order k of C^k and the
    first derivative of S_i that jumps, with its values from the left and the right."""
    rows = ["| break point | where | $\\mathscr S_i$ is $C^k$, $k =$ | first jumping derivative | from the left | "
            "from the right |", "|---|---|---|---|---|---|"]
    for kind, sm in stretch_smoothness(intervals, sigma, q):
        j = sm.first_jump
        rows.append(f"| $t = {float(sm.at):g}$ | {kind} | {sm.continuous_up_to} | $\\mathscr S_i^{{({j.order})}}$ | "
                    f"{fmt(float(j.left), 4)} | {fmt(float(j.right), 4)} |")
    return "\n".join(rows)


# =========================================================================== NMF (16)-(22)
def nmf_derivation(m: int = 2) -> dict:
    r"""(22) derived by differentiating (19) with sympy, for one branch of N_i.

    ``xi`` is e_1 (i = 1) or x_i (i >= 2), ``B`` the boundary that N_i selects (L_i for
    eta_i <= 0, H_i for eta_i > 0), all functions of t; eta = xi S and script-H = 1 - (eta/B)^{2m}.
    Keys of the returned dict (each a :class:`Step` whose residual simplifies to 0):

    ``"chi"``  chi = xi / script-H, the mapping (19) (for i >= 2 the paper prints chi_i = chi_i/...);
    ``"mu"``   the coefficient of dxi/dt in dchi/dt against the printed mu_i = (script-H + 2m eta^{2m} b_i1)/script-H^2,
               b_i1 = 1/B^{2m} on the branch;
    ``"upsilon"`` the rest of dchi/dt against the printed upsilon_i = 2m eta^{2m-1} b_i2 / script-H^2 with
               b_i2 = xi (xi S_dot B - eta B_dot) / B^{2m+1} on the branch: the printed b_i2 with x_i -> xi,
               which is also the corrected form of the garbled b_12 (xi = e_1);
    ``"mu if (18) as printed"`` on the H branch with (18) as printed, (eta/H) without 2m: the mu that
               would follow, and its difference from (22)'s mu (the residual is that nonzero difference,
               kept in ``expr``; ``holds`` is False on purpose).
    """
    # erratum: eq18, eq19, eq22-b12, eq22-b11
    return dict(_nmf_steps(integer(m, "m")))


@functools.lru_cache(maxsize=None)
def _nmf_steps(m):
    # erratum: eq18, eq19, eq22-b12
    xi, S, B = (sp.Function(nm)(t) for nm in ("xi", "S", "B"))
    eta = xi * S
    Hm = 1 - (eta / B) ** (2 * m)
    chi = xi / Hm
    d = sp.expand(sp.diff(chi, t))
    xid = sp.Derivative(xi, t)
    mu = sp.simplify(d.coeff(xid))
    ups = sp.simplify(d - mu * xid)
    b1 = 1 / B ** (2 * m)
    mu_printed = (Hm + 2 * m * eta ** (2 * m) * b1) / Hm ** 2
    b2 = xi * (xi * sp.diff(S, t) * B - eta * sp.diff(B, t)) / B ** (2 * m + 1)
    ups_printed = 2 * m * eta ** (2 * m - 1) * b2 / Hm ** 2
    steps = {
        "chi": Step("chi", "chi = xi / (hbar_1 hbar_2) on the branch of N_i", chi, sp.Integer(0)),
        "mu": Step("mu", "coefficient of dxi/dt equals the printed mu_i", mu, sp.simplify(mu - mu_printed)),
        "upsilon": Step("upsilon", "the remaining terms equal 2m eta^{2m-1} b_i2 / script-H^2", ups,
                        sp.simplify(ups - ups_printed)),
    }
    Hm18 = 1 - eta / B
    mu18 = sp.simplify(sp.expand(sp.diff(xi / Hm18, t)).coeff(xid))
    steps["mu if (18) as printed"] = Step(
        "mu if (18) as printed", "with (eta/H) to the power 1 in (18), the coefficient of dxi/dt is not (22)'s mu_i",
        mu18, sp.simplify(mu18 - mu_printed))
    steps["b2"] = Step("b2", "b_i2 = xi (xi S_dot B - eta B_dot)/B^{2m+1} on the branch", b2, sp.Integer(0))
    return tuple(steps.items())


def nmf_smoothness(m: int = 2, printed_18: bool = False) -> Smoothness:
    """Smoothness of script-H_i = hbar_i1 hbar_i2 of (17)-(18) in eta at eta = 0, where N_i switches.

    Left (eta <= 0): 1 - (eta/L)^{2m}; right: 1 - (eta/H)^{2m}, or 1 - eta/H with
    ``printed_18=True`` ((18) as printed, without the exponent 2m). With 2m the product is
    C^{2m-1} (the paper's "C^n" needs 2m > n); as printed it would be only C^0.
    """
    # erratum: eq18
    m = integer(m, "m")
    e_ = sp.Symbol("eta", real=True)
    L_, H_ = sp.symbols("L H", positive=True)
    left = 1 - (e_ / L_) ** (2 * m)
    right = 1 - (e_ / H_) if printed_18 else 1 - (e_ / H_) ** (2 * m)
    return smoothness(left, right, e_, 0, 2 * m + 1)


def nmf_mu_upsilon_symbolic(m: int = 2):
    """A numeric function ``(xi, S, Sdot, B, Bdot) -> (mu, upsilon)`` lambdified from :func:`nmf_derivation`.

    Independent of :func:`pptc.functions.nmf_mu_upsilon` (which the tests compare it with).
    """
    m = integer(m, "m")
    st = nmf_derivation(m)
    xi, S, B = (sp.Function(nm)(t) for nm in ("xi", "S", "B"))
    a = sp.symbols("xi S Sdot B Bdot")
    rep = {sp.Derivative(S, t): a[2], sp.Derivative(B, t): a[4]}
    mu = st["mu"].expr.subs(rep).subs({xi: a[0], S: a[1], B: a[3]})
    ups = st["upsilon"].expr.subs(rep).subs({xi: a[0], S: a[1], B: a[3]})
    fmu, fups = sp.lambdify(a, mu, "numpy"), sp.lambdify(a, ups, "numpy")

    def f(xi_, S_, Sdot_, B_, Bdot_):
        return fmu(xi_, S_, Sdot_, B_, Bdot_), fups(xi_, S_, Sdot_, B_, Bdot_)

    return f


@dataclass(frozen=True)
class RateCheck:
    """(22) against fourth-order central differences of chi(t) along a signal xi(t): arrays and errors."""

    t: np.ndarray  # the interior sample times used
    fd: np.ndarray  # central differences of chi
    analytic: np.ndarray  # mu dxi/dt + upsilon from pptc.functions.nmf_mu_upsilon
    max_abs_error: float
    max_rel_error: float  # max |fd - analytic| / max |analytic|
    excluded: int  # samples dropped next to an interval end (S_i' jumps there)


def nmf_rate_check(t, xi, xi_dot, constraint, m: int = 2) -> RateCheck:
    """Check d chi/dt = mu dxi/dt + upsilon of (22) against central differences of chi = nmf(xi).

    The differences are fourth-order, (-chi_{k+2} + 8 chi_{k+1} - 8 chi_{k-1} + chi_{k-2})/(12 dt).

    ``t`` is a uniform grid; ``xi`` and ``xi_dot`` the signal and its exact derivative on it;
    S_i, dS_i/dt, L_i, H_i and their rates come from ``constraint``. Samples whose difference
    stencil straddles an interval end are left out (S_i' jumps at gap ends, see
    :func:`stretch_smoothness`).
    """
    t = np.asarray(t, dtype=float)
    xi, xi_dot = np.asarray(xi, dtype=float), np.asarray(xi_dot, dtype=float)
    if t.ndim != 1 or t.size < 5 or xi.shape != t.shape or xi_dot.shape != t.shape:
        raise ValueError(f"`t`, `xi` and `xi_dot` must be 1-D arrays of one length >= 5; got shapes "
                         f"{t.shape}, {xi.shape}, {xi_dot.shape}.")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-9, atol=0):
        raise ValueError("`t` must be a uniform grid.")
    if not constraint.active:
        raise ValueError("`constraint` must have at least one interval (an unconstrained state has chi = xi).")
    S, Sd = constraint.S_array(t, derivative=True)
    L, Ld = constraint.lower.values(t)
    H, Hd = constraint.upper.values(t)
    chi = _nmf(xi, S, L, H, m)
    mu, ups = _nmf_mu_upsilon(xi, S, Sd, L, Ld, H, Hd, m)
    an = mu * xi_dot + ups
    h = dt[0]
    # fourth-order central differences: error h^4 chi^(5)/30 (chi is steep next to a gap end)
    fd = (-chi[4:] + 8.0 * chi[3:-1] - 8.0 * chi[1:-3] + chi[:-4]) / (12.0 * h)
    keep = np.ones(t.size - 4, bool)
    for v in constraint.ends():
        keep &= ~((t[:-4] <= v) & (v <= t[4:]))
    tm, an_m = t[2:-2][keep], an[2:-2][keep]
    err = np.abs(fd[keep] - an_m)
    scale = float(np.max(np.abs(an_m))) if an_m.size else 1.0
    return RateCheck(tm, fd[keep], an_m, float(err.max()), float(err.max() / scale), int((~keep).sum()))


def nmf_roundtrip_errors(chi, S, L, H, m: int = 2) -> dict:
    """Remark 7 in numbers: ``xi = nmf_inverse(chi)``, then how well ``nmf(xi)`` returns chi.

    Returns the largest relative round-trip error |nmf(xi) - chi| / max(1, |chi|), whether every
    eta = xi S lies strictly inside (-L, H), and whether xi is increasing in chi along each
    row of the (broadcast) inputs' last axis.
    """
    chi, S, L, H = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (chi, S, L, H)))
    xi = np.asarray(_nmf_inverse(chi, S, L, H, m))
    back = _nmf(xi, S, L, H, m)
    eta = xi * S
    rel = np.abs(back - chi) / np.maximum(1.0, np.abs(chi))
    inc = bool(np.all(np.diff(xi, axis=-1) > 0)) if xi.ndim and xi.shape[-1] > 1 else True
    return {"max_rel_error": float(rel.max()), "inside": bool(np.all((eta > -L) & (eta < H))),
            "increasing": inc, "samples": int(chi.size)}


# =========================================================================== claims decided analytically
@dataclass(frozen=True)
class Remark8Range:
    """Remark 8 decided analytically: the range of e_1/z_1 in this paper and in [17]-[19].

    ``ratio_range``: sympy's range of script-H_1 = 1 - u^{2m} (u = eta_1/B on either branch of N_1,
    u in (-1, 1)), the factor in e_1 = z_1 script-H_1; ``p_max``: the largest value of
    p = (L_1 + e_1)(H_1 - e_1) of [17]-[19] on (-L_1, H_1), (L_1 + H_1)^2/4, at e_1 = (H_1 - L_1)/2;
    ``grid``: |e_1| - |z_1| over a grid of (e_1, S_1, L_1, H_1) through :func:`pptc.functions.nmf`.
    """

    m: int
    ratio_range: sp.Set
    p_max: sp.Expr
    p_argmax: sp.Expr
    grid_max_excess: float  # max(|e_1| - |z_1|) over the grid (<= 0 when Remark 8 holds)
    grid_points: int
    equality_points: int  # grid points with |e_1| = |z_1| exactly
    equality_only_at_eta0: bool  # every equality point has eta_1 = 0 (e_1 = 0 or S_1 = 0)
    p_at: tuple  # ((L, H, p_max), ...) at sample boundaries

    @property
    def holds(self) -> bool:
        """|e_1| <= |z_1|: script-H_1 in (0, 1] and no grid point above."""
        return self.ratio_range == sp.Interval.Lopen(0, 1) and self.grid_max_excess <= 0.0


def remark8_range(m: int = 2, boundaries=((1.25, 1.25), (0.1, 0.1), (2.5, 2.5), (0.5, 3.0)),
                  n_e: int = 41, S_values=(0.0, 1e-3, 0.5, 1.0)) -> Remark8Range:
    """Remark 8 (|e_1| <= |z_1|, against e_1 = z_1 p(L_1, H_1) of [17]-[19]) decided analytically.

    (19) gives e_1 = z_1 script-H_1 with script-H_1 = hbar_11 hbar_12 = 1 - (eta_1/B)^{2m} (B = L_1
    for eta_1 <= 0, H_1 for eta_1 > 0); sympy's ``function_range`` of 1 - u^{2m} over u in (-1, 1) is
    (0, 1], so |e_1| <= |z_1| with equality exactly where eta_1 = e_1 S_1 = 0 (including S_1 = 0).
    In [17]-[19], p = (L_1 + e_1)(H_1 - e_1) ranges over (0, (L_1 + H_1)^2/4]: above 1 when
    L_1 + H_1 > 2, so there |e_1| > |z_1| is possible and the range depends on the boundaries.
    The grid: e_1 from -L_1/S_1 to H_1/S_1 (open ends; |e_1| <= 3 max(L, H) where S_1 = 0) at every
    ``S_values`` and ``boundaries`` pair.
    """
    m = integer(m, "m")
    n_e = integer(n_e, "n_e")
    u = sp.Symbol("u", real=True)
    from sympy.calculus.util import function_range

    rng = function_range(1 - u ** (2 * m), u, sp.Interval.open(-1, 1))
    Ls, Hs = sp.symbols("L_1 H_1", positive=True)
    e = sp.Symbol("e_1", real=True)
    p = (Ls + e) * (Hs - e)
    crit = sp.solve(sp.diff(p, e), e)[0]
    pmax = sp.factor(p.subs(e, crit))
    worst, count, eq, eq_ok, p_at = -np.inf, 0, 0, True, []
    for L_, H_ in boundaries:
        positive(L_, "L"), positive(H_, "H")
        p_at.append((float(L_), float(H_), float(pmax.subs({Ls: L_, Hs: H_}))))
        for S_ in S_values:
            S_ = float(S_)
            lo, hi = (-L_ / S_, H_ / S_) if S_ > 0 else (-3 * max(L_, H_), 3 * max(L_, H_))
            xi = np.concatenate([np.linspace(lo, hi, n_e + 2)[1:-1], [0.0]])
            chi = _nmf(xi, S_, L_, H_, m)
            d = np.abs(xi) - np.abs(chi)
            worst = max(worst, float(d.max()))
            count += xi.size
            on = d == 0.0
            eq += int(on.sum())
            eq_ok &= bool(np.all(xi[on] * S_ == 0.0))
    return Remark8Range(m, rng, pmax, crit, worst, count, eq, eq_ok, tuple(p_at))


@dataclass(frozen=True)
class Remark4Relaxation:
    """Remark 4 decided: V' <= -kappa_1 V of [42], [43] (kappa_1 = c + kappa_dot/kappa) against (7)."""

    implication: Step  # the right-hand side of (7) minus -kappa_1 V: rho (>= 0), so [42]'s condition implies (7)
    times: tuple  # t of the sample points
    V: tuple  # V(t) of a V meeting (7) with equality (Lemma1Case)
    excess: tuple  # V' + kappa_1 V at those t (central differences): rho > 0, so V' <= -kappa_1 V fails
    excess_rel_error: float  # max |excess/rho - 1|: the differencing and quadrature error
    forced: tuple  # the bound V(0) kappa(0) e^{-ct}/kappa(t) that V' <= -kappa_1 V would force
    limit: float  # rho/c, where this V tends
    rho: float
    c: float


def remark4_relaxation(c: float = 1.0, rho: float = 0.1, T: float = 4.0, eps: float = 1e-4, h: int = 2,
                       V0: float = 1.0, times=(0.5, 2.0, 3.9, 4.5, 8.0, 20.0)) -> Remark4Relaxation:
    """Remark 4: is (7) more relaxed than the condition V' <= -kappa_1(t) V of [42], [43]?

    With kappa_1 = c + kappa_dot/kappa (the one (7) contains), the right-hand side of (7) minus
    -kappa_1 V is rho >= 0 (sympy), so every V meeting [42]'s condition meets (7). The converse
    fails: :class:`Lemma1Case` (V meeting (7) with equality) has V' + kappa_1 V = rho > 0 at every t
    and tends to rho/c, while [42]'s condition forces V(t) <= V(0) kappa(0) e^{-ct}/kappa(t) -> 0.
    So (7) is strictly weaker for rho > 0 (and the same condition for rho = 0, Remark 3).
    """
    from ..core.functions import kappa_log_rate

    Vs, kr, cs, rs = sp.symbols("V kappa_r c varrho", nonnegative=True)  # kappa_r = kappa_dot/kappa >= 0
    gap = sp.expand((-cs * Vs - kr * Vs + rs) - (-(cs + kr) * Vs))
    imp = Step("implication", "RHS of (7) minus -kappa_1 V equals rho >= 0", gap, sp.simplify(gap - rs))
    c, rho, V0 = positive(c, "c"), positive(rho, "rho"), positive(V0, "V0")
    case = Lemma1Case(V0=V0, c=c, rho=rho, T=T, eps=eps, h=h)
    ts = np.asarray(times, dtype=float)
    if np.any(ts <= 0) or not np.all(np.isfinite(ts)):
        raise ValueError(f"`times` must be finite and positive; got times={times!r}.")
    dt = 1e-5
    Vt = case.V(ts)
    dV = (case.V(ts + dt) - case.V(ts - dt)) / (2 * dt)
    k1 = c + kappa_log_rate(ts, T, eps, h)
    excess = dV + k1 * Vt
    forced = V0 * _kappa_num(0.0, T, eps, h) * np.exp(-c * ts) / _kappa_num(ts, T, eps, h)
    return Remark4Relaxation(imp, tuple(ts.tolist()), tuple(Vt.tolist()), tuple(excess.tolist()),
                             float(np.max(np.abs(excess / rho - 1))), tuple(np.asarray(forced).tolist()), rho / c,
                             float(rho), float(c))


@dataclass(frozen=True)
class NmfBlowup:
    """(20): chi_i -> infinity if and only if eta_i reaches a boundary, checked on :func:`pptc.functions.nmf`."""

    limits: tuple  # sympy one-sided limits of chi at eta -> H^- and eta -> -L^+ (each oo or -oo)
    toward: tuple  # (S, side, distances, chi values, |chi| * distance): chi grows like 1/distance, B^2/(2m S) times
    compact: tuple  # (S, d, max |chi| on |eta| <= (1 - d) B over a grid, closed-form bound)
    s_zero: tuple  # (xi, eta, chi) at S = 0: chi = xi, unbounded with eta = 0 inside
    m: int


def nmf_blowup(L: float = 1.0, H: float = 2.0, m: int = 2, S_values=(1.0, 0.5), depths=(1, 3, 6, 9, 12),
               margins=(0.5, 0.1, 0.01), n_grid: int = 2001) -> NmfBlowup:
    """(20) in both directions on the mapping (17)-(19) (:func:`pptc.functions.nmf`).

    'If': sympy's one-sided limits of xi/(1 - (xi S/B)^{2m}) at xi -> B/S are infinite, and numerically
    chi at eta = H(1 - 10^-k), -L(1 - 10^-k) grows like 1/distance (chi times the distance tends to
    B^2/(2m S)). 'Only if' for S > 0: on |eta| <= (1 - d) B the largest |chi| over a grid equals the
    closed form (1 - d) B/(S (1 - (1 - d)^{2m})), finite. At S = 0, eta = 0 and chi = xi: chi is
    unbounded whenever xi is, with eta inside, so the 'only if' needs S_i > 0.
    """
    L, H = positive(L, "L"), positive(H, "H")
    m = integer(m, "m")
    n_grid = integer(n_grid, "n_grid")
    xs, Ss, Bs = sp.symbols("xi S B", positive=True)
    f = xs / (1 - (xs * Ss / Bs) ** (2 * m))
    lim_hi = sp.limit(f, xs, Bs / Ss, "-")
    lim_lo = sp.limit(f.subs(xs, -xs), xs, Bs / Ss, "-")  # xi -> -B/S from above
    toward, compact = [], []
    for S_ in S_values:
        if isinstance(S_, bool) or not isinstance(S_, (int, float, np.floating)) or not (0 < S_ <= 1):
            raise ValueError(f"`S_values` must lie in (0, 1] (S = 0 is checked separately); got S={S_!r}.")
        S_ = float(S_)
        for side, B in (("H", H), ("-L", L)):
            dist = np.array([B * 10.0 ** -k for k in depths])
            eta = (B - dist) * (1 if side == "H" else -1)
            chi = _nmf(eta / S_, S_, L, H, m)
            toward.append((S_, side, tuple(dist.tolist()), tuple(chi.tolist()), tuple((np.abs(chi) * dist).tolist())))
        for d in margins:
            eta = np.linspace(-(1 - d) * L, (1 - d) * H, n_grid)
            chi = _nmf(eta / S_, S_, L, H, m)
            bound = max(B * (1 - d) / (S_ * (1 - (1 - d) ** (2 * m))) for B in (L, H))
            compact.append((S_, float(d), float(np.max(np.abs(chi))), float(bound)))
    xi0 = np.array([1.0, 1e3, 1e6, 1e12])
    chi0 = _nmf(xi0, 0.0, L, H, m)
    s_zero = tuple((float(a), 0.0, float(b)) for a, b in zip(xi0, chi0))
    return NmfBlowup((lim_hi, lim_lo), tuple(toward), tuple(compact), s_zero, m)


@dataclass(frozen=True)
class StfAtT:
    """Remark 11: the STF T/(T - t) of [39], [40] (Remark 3) and (6) near the prescribed time T."""

    T: float
    distances: tuple  # T - t
    singular: tuple  # T/(T - t) there
    left_limit: sp.Expr  # sympy limit of T/(T - t) at t -> T^-: oo
    kappa_left: float  # (6) at T - 1e-9
    kappa_T: float  # (6) at T: 1/eps
    kappa_limits: tuple  # sympy one-sided limits of (6) at T


def stf_at_T(T: float = 4.0, eps: float = 1e-4, h: int = 2, depths=(1, 3, 6, 9)) -> StfAtT:
    """Remark 11's 'the existing STFs are discontinuous at T', on the one STF the paper writes out.

    T/(T - t) (Remark 3, [39], [40]) has the left limit +oo at T (sympy) and is not defined there:
    no value at T makes it continuous, so it is discontinuous in the sense of a pole (unbounded),
    not of a finite jump. (6) has equal one-sided limits 1/eps at T. The other STFs Remark 11 names
    ([35]-[38], [41], [44], [45]) are not written in the paper.
    """
    T = positive(T, "T")
    unit_open(eps, "eps")
    h = integer(h, "h")
    d = np.array([10.0 ** -k for k in depths])
    k_s, _ = singular_scaling(T - d, T)
    ts, Ts, es = sp.symbols("t T varepsilon", positive=True)
    lim = sp.limit(Ts / (Ts - ts), ts, Ts, "-")
    left = sp.limit(1 / (es + (1 - ts / Ts) ** h), ts, Ts, "-")  # the first branch of (6) at T^-
    right = 1 / es  # the second branch
    return StfAtT(float(T), tuple(d.tolist()), tuple(k_s.tolist()), lim,
                  float(_kappa_num(T - 1e-9, T, eps, h)), float(_kappa_num(T, T, eps, h)),
                  (sp.simplify(left), sp.simplify(right)))
