r"""The comparison controller of Figs. 4 and 9: a [47]-class practical prescribed-time law.

[47] (as the paper describes it in its Introduction and in Remark 4) is an adaptive fuzzy
backstepping controller for *strict-feedback* systems -- system (1) with every p_i = 1 and no
state constraint -- whose Lyapunov function obeys

    dV/dt <= -(pi/(r T)) (V^{1+r/2} + V^{1-r/2}) + rho,        r in (0, 1), T > 0, rho > 0.   (L)

The paper prints neither [47]'s law nor its gains; this module designs a law of that class from
first principles and proves (L) for it (below). Its virtual controls contain sig(z)^{1+r}, a
power greater than one: the term the paper blames for [47]'s large initial control input.

Notation: sig(v)^q = sign(v) |v|^q (continuous, 0 at v = 0 for every q > 0); ||.|| is the
Euclidean norm; i = 1..n.

Law
---
    z_1 = x_1 - y_d,   z_i = x_i - alpha_{i-1}  (i = 2..n)
    Z_i = [x_1, ..., x_i, y_d, dy_d/dt]                    (fuzzy input, as the PPTC's)
    N_i = ||Pi_i(Z_i)||^2                                   (pptc.fuzzy.FuzzyBasis.norm2)
    alpha_i = -(1/g_lower) [ k_a,i sig(z_i)^{1+r} + k_b,i sig(z_i)^{1-r}
                             + z_i/2 + z_i Theta_hat_i N_i / (2 a_i^2) ]
    u = alpha_n
    dTheta_hat_i/dt = gamma_i z_i^2 N_i / (2 a_i^2) - s_i Theta_hat_i - s2_i sig(Theta_hat_i)^{1+r}

with the constants, for c_i >= 1,

    k_a,i = c_i (pi/(r T)) (2n)^{r/2} 2^{-(1+r/2)}  = c_i (pi/(r T)) n^{r/2} / 2
    k_b,i = c_i (pi/(r T)) 2^{-(1-r/2)}
    s_i  >= s_min   = (pi/(r T)) (1 - r/2)
    s2_i >= s2_min,i = (pi/(r T)) (2 + r) (4n / gamma_i)^{r/2}

(s_i = s_min and s2_i = s2_min,i when left as None).

Parameters (:class:`Ref47Params`)
---------------------------------
=======  ==============  ===============================================================  ===============
field    symbol          meaning                                                          default
=======  ==============  ===============================================================  ===============
T        T               prescribed-time parameter of (L); the settling bound is T/theta  required
r        r               exponent of (L), 0 < r < 1                                       0.5
g_lower  g_lower         design lower bound of every g_i (Assumption 2), g_lower > 0      None (system's)
a        a_i             Young constant of the fuzzy term (enters rho as a_i^2/2)         1.0
gamma    gamma_i         adaptation gain; V holds Theta_tilde_i^2/(2 gamma_i)             50.0
s        s_i             linear leakage of the adaptive law, s_i >= s_min                 None (s_min)
s2       s2_i            power leakage of the adaptive law, s2_i >= s2_min,i              None (s2_min,i)
c        c_i             gain factor on k_a,i and k_b,i, c_i >= 1 (1: the proof's least)  6.0
theta0   Theta_hat_i(0)  initial estimates, >= 0 (the proof needs Theta_hat_i >= 0)       0.1
fuzzy    Pi_i            the Lemma 2 basis (the PPTC's default: 7 rules, spread 2)        FuzzyBasis()
=======  ==============  ===============================================================  ===============

``a, gamma, s, s2, c, theta0`` take one number (every step) or n numbers.

Why these defaults: T, theta0 = 0.1, a = 1 and the fuzzy basis follow the PPTC runs of
Section IV, and gamma = 50 is the PPTC's printed adaptation gain r_i = 50 (the tracking error
hardly depends on gamma: the leakage s_i >= s_min keeps Theta_hat_i small); r = 0.5 is the
middle of (0, 1) (r = 0.75 makes sig(z)^{1-r} so steep at z = 0 that the runs turn stiff:
Example 1 took 39 s with c = 4 and 416 s with c = 8, against 0.1 s at r = 0.5); g_lower = 1 is the true inf g_i of both examples (a scenario may
pass the PPTC's own, smaller, g_lower: every alpha_i then scales by 1/g_lower). c = 6 is the
smallest value on the ladder 1, 2, 3, 4, 5, 6, 8 for which both comparison runs (Example 1 with
p = (1, 1), y_d = 0.5 sin t, x0 = [1, 1.2], T = 4; Example 2, x0 = [1.1, 1.2, 1.1], T = 3; with
g_lower = 1) keep max |e_1| after T/theta = 2T within 5% of max |y_d|, the project's tracking
criterion (measured: 0.0189 <= 0.025 and 0.0296 <= 0.05; with c = 5, Example 1 gives 0.0267).
With c = 1 the law satisfies (L) as well, but max |e_1| after T is 0.27 (Example 1) and 1.0
(Example 2). With the PPTC's g_lower (0.1 for Example 1, 0.5 for Example 2) the same criterion
holds from c = 1 (Example 1: 0.0065) and c = 3 (Example 2: 0.029; c = 2 gives 0.067) on.

Derivation of (L)
-----------------
Let g_i >= g_lower > 0 (Assumption 2) and write F_i = f_i - d(alpha_{i-1})/dt + g_{i-1} z_{i-1}
(alpha_0 = y_d, g_0 z_0 = 0), an unknown function that the FLS approximates on Z_i:
F_i = W_i^T Pi_i + delta_i, |delta_i| <= eps_i, Theta_i = ||W_i||^2, Theta_tilde_i = Theta_i -
Theta_hat_i. (Through d(alpha_{i-1})/dt, F_i also depends on Theta_hat_1..i-1 and d^2y_d/dt^2;
approximating it on Z_i is the simplification the PPTC makes too. Nothing below needs W_i to be
a good fit: every step holds for any W_i, W_i = 0 included, with the matching eps_i.) Then

    z_i dz_i/dt = z_i F_i - g_{i-1} z_{i-1} z_i + g_i z_i alpha_i + g_i z_i z_{i+1}

and the cross terms g_i z_i z_{i+1} telescope (none for i = n). Young's inequality gives

    z_i W_i^T Pi_i <= z_i^2 Theta_i N_i / (2 a_i^2) + a_i^2 / 2,    z_i delta_i <= z_i^2/2 + eps_i^2/2.

Theta_hat_i(t) >= 0 for all t (Theta_hat_i(0) >= 0 and dTheta_hat_i/dt >= 0 at Theta_hat_i = 0),
so every term of -z_i alpha_i g_lower is >= 0 and g_i/g_lower >= 1 gives

    g_i z_i alpha_i <= -k_a,i |z_i|^{2+r} - k_b,i |z_i|^{2-r} - z_i^2/2 - z_i^2 Theta_hat_i N_i/(2 a_i^2).

The adaptive law gives -(1/gamma_i) Theta_tilde_i dTheta_hat_i/dt
= -Theta_tilde_i z_i^2 N_i/(2 a_i^2) + (s_i/gamma_i) Theta_tilde_i Theta_hat_i
+ (s2_i/gamma_i) Theta_tilde_i Theta_hat_i^{1+r}; the first cancels the Theta_tilde term left above
(z_i^2 Theta_i N_i/(2 a_i^2) - z_i^2 Theta_hat_i N_i/(2 a_i^2)), and

    Theta_tilde Theta_hat       <= -Theta_tilde^2/2 + Theta^2/2,
    Theta_tilde Theta_hat^{1+r} <= -(2^{-(1+r)}/(2+r)) |Theta_tilde|^{2+r} + (2/(2+r)) Theta^{2+r},

so the Theta_tilde_i part of dV/dt is at most -s_i w_i - (s2_i/gamma_i)(2^{-(1+r)}/(2+r))
|Theta_tilde_i|^{2+r} + s_i Theta_i^2/(2 gamma_i) + 2 s2_i Theta_i^{2+r}/((2+r) gamma_i), with w_i below.

(The second: Theta_tilde Theta_hat^q = Theta Theta_hat^q - Theta_hat^{q+1}, q = 1 + r; Young,
Theta Theta_hat^q <= Theta^{q+1}/(q+1) + q Theta_hat^{q+1}/(q+1); and |Theta_tilde|^{q+1}
<= (Theta + Theta_hat)^{q+1} <= 2^q (Theta^{q+1} + Theta_hat^{q+1}).)

Write v_i = z_i^2/2 and w_i = Theta_tilde_i^2/(2 gamma_i), so V = sum (v_i + w_i), 2n terms, and
K = pi/(r T). The constants are chosen so that, term by term,

    k_a,i |z_i|^{2+r} = c_i K (2n)^{r/2} v_i^{1+r/2}            (|z|^{2+r} = 2^{1+r/2} v^{1+r/2})
    k_b,i |z_i|^{2-r} = c_i K v_i^{1-r/2}                        (|z|^{2-r} = 2^{1-r/2} v^{1-r/2})
    (s2_i/gamma_i)(2^{-(1+r)}/(2+r)) |Theta_tilde_i|^{2+r} >= K (2n)^{r/2} w_i^{1+r/2}
                                                                 (<=> s2_i >= s2_min,i)
    s_i w_i >= K (1 - r/2) w_i >= K w_i^{1-r/2} - K r/2         (<=> s_i >= s_min; the weighted
                                                                  AM-GM y^{1-r/2} <= (1-r/2) y + r/2)

and with c_i >= 1, the power-mean inequality sum_j y_j^{1+r/2} >= (2n)^{-r/2} (sum_j y_j)^{1+r/2}
and the subadditivity sum_j y_j^{1-r/2} >= (sum_j y_j)^{1-r/2}, (L) follows with

    rho = sum_i [ a_i^2/2 + eps_i^2/2 + s_i Theta_i^2/(2 gamma_i)
                  + 2 s2_i Theta_i^{2+r}/((2+r) gamma_i) + pi/(2T) ]          (:meth:`Ref47.rho`)

Settling bound
--------------
rho = 0: W = V^{r/2} obeys dW/dt = (r/2) V^{r/2-1} dV/dt <= -(pi/(2T)) (1 + W^2), so
arctan W(t) <= arctan W(0) - pi t/(2T) and V = 0 from t = (2T/pi) arctan W(0) < T on, whatever
V(0). rho > 0, theta in (0, 1): outside the residual set
Omega_theta = {V : (1-theta) K (V^{1+r/2} + V^{1-r/2}) <= rho}, (L) gives
dV/dt <= -theta K (V^{1+r/2} + V^{1-r/2}), the rho = 0 case with T/theta for T, so V enters
Omega_theta by (2T/(pi theta)) arctan W(0) < T/theta and stays (dV/dt < 0 on its boundary)
(:meth:`Ref47.settling_bound`, :func:`residual_bound`); there |e_1| = |z_1| <= sqrt(2 V*).

Signals for the simulator
-------------------------
[47] has no constraint and no nonlinear mapping, so ``law(full=True)`` reports the PPTC's
mapping at the identity: chi = (e_1, x_2, ..., x_n) (the PPTC's chi_i with every Hm_i = 1),
eta = S = 0, Hm = mu = 1, kappa = 1. The law is evaluated in plain-Python scalar arithmetic.
"""
# erratum: remark4-47
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from ..constraints import unconstrained
from ..controller import check_reference, check_system, resolve_g_lower
from ..functions import real
from ..fuzzy import FuzzyBasis
from ..systems import HighOrderSystem, Reference

__all__ = ["Ref47Params", "Ref47", "residual_bound", "settling_bound", "sig", "gain_constants"]


def sig(v: float, q: float) -> float:
    """sig(v)^q = sign(v) |v|^q, continuous with value 0 at v = 0 for every q > 0.

    Parameters
    ----------
    v : float
        Argument.
    q : float
        Positive exponent.

    Returns
    -------
    float
    """
    if v == 0.0:
        return 0.0
    return math.copysign(abs(v) ** q, v)


def _is_number(v) -> bool:
    """A finite real number of any type users pass (int, float, NumPy scalar, Fraction, Decimal); not bool."""
    try:
        return math.isfinite(real(v, "v"))
    except ValueError:
        return False


def _floats(obj, *names):
    """Store the named scalar-or-sequence fields of a frozen dataclass as floats (after validation)."""
    for k in names:
        v = getattr(obj, k)
        if v is None:
            continue
        seq = isinstance(v, (tuple, list)) or hasattr(v, "__len__")
        object.__setattr__(obj, k, tuple(float(real(x, k)) for x in v) if seq else float(real(v, k)))


def _check_per_step(name, v, *, minimum=None, strict=True, allow_none=False):
    """Validate a scalar-or-sequence field; returns nothing, raises ValueError."""
    if v is None and allow_none:
        return
    if isinstance(v, (str, bytes)):
        vals = (v,)
    else:
        vals = tuple(v) if (isinstance(v, (tuple, list)) or hasattr(v, "__len__")) else (v,)
    if not vals:
        raise ValueError(f"`{name}` must be a number or a non-empty sequence of numbers; got {name}={v!r}.")
    for x in vals:
        if not _is_number(x):
            raise ValueError(f"`{name}` must hold finite numbers; got {name}={v!r}.")
        if minimum is not None and (x <= minimum if strict else x < minimum):
            rel = "greater than" if strict else "at least"
            raise ValueError(f"`{name}` must be {rel} {minimum:g}; got {name}={v!r}.")


def _per_step(name, v, n):
    seq = hasattr(v, "__len__") and not isinstance(v, str)
    t = tuple(float(a) for a in (v if seq else (v,) * n))
    if len(t) != n:
        raise ValueError(f"`{name}` must be one number or {n} numbers; got {name}={v!r}.")
    return t


@dataclass(frozen=True)
class Ref47Params:
    """Design parameters of the [47]-class law (see the module docstring for every symbol).

    Parameters
    ----------
    T : float
        Prescribed-time parameter of (L), T > 0.
    r : float
        Exponent of (L), 0 < r < 1. Default 0.5.
    g_lower : float or None
        Design lower bound of every g_i (Assumption 2), > 0. Default None: the system's known
        bound :attr:`pptc.systems.HighOrderSystem.g_lower` (1 for both examples); a value above
        that bound is refused by :class:`Ref47`.
    a : float or tuple
        a_i > 0 of the Young step on the fuzzy term. Default 1.0.
    gamma : float or tuple
        Adaptation gains gamma_i > 0. Default 50.0.
    s : float, tuple or None
        Linear leakage s_i >= s_min = (pi/(rT))(1 - r/2); None: s_min. Default None.
    s2 : float, tuple or None
        Power leakage s2_i >= s2_min,i = (pi/(rT))(2+r)(4n/gamma_i)^{r/2} (checked by
        :class:`Ref47`, which knows n); None: s2_min,i. Default None.
    c : float or tuple
        Gain factor c_i >= 1 on k_a,i and k_b,i. Default 6.0.
    theta0 : float or tuple
        Initial estimates Theta_hat_i(0) >= 0. Default 0.1.
    fuzzy : FuzzyBasis
        Basis of the fuzzy logic systems. Default ``FuzzyBasis()`` (the PPTC's).

    Raises
    ------
    ValueError
        For r outside (0, 1), T <= 0, g_lower <= 0, a non-positive a, gamma, s or s2, s below
        s_min, c below 1, a negative theta0, or a fuzzy that is not a FuzzyBasis; the message
        names the argument and its value.
    """

    T: float
    r: float = 0.5
    g_lower: float | None = None
    a: float | tuple = 1.0
    gamma: float | tuple = 50.0
    s: float | tuple | None = None
    s2: float | tuple | None = None
    c: float | tuple = 6.0
    theta0: float | tuple = 0.1
    fuzzy: FuzzyBasis = field(default_factory=FuzzyBasis)

    def __post_init__(self):
        if not (_is_number(self.T) and self.T > 0):
            raise ValueError(f"`T` must be a positive finite number; got T={self.T!r}.")
        if not (_is_number(self.r) and 0.0 < self.r < 1.0):
            raise ValueError(f"`r` must lie in the open interval (0, 1); got r={self.r!r}.")
        if self.g_lower is not None and not (_is_number(self.g_lower) and self.g_lower > 0):
            raise ValueError(f"`g_lower` must be a positive finite number; got g_lower={self.g_lower!r}.")
        _check_per_step("a", self.a, minimum=0.0)
        _check_per_step("gamma", self.gamma, minimum=0.0)
        _check_per_step("s", self.s, minimum=0.0, allow_none=True)
        _check_per_step("s2", self.s2, minimum=0.0, allow_none=True)
        _check_per_step("c", self.c, minimum=1.0, strict=False)
        _check_per_step("theta0", self.theta0, minimum=0.0, strict=False)
        if self.s is not None:
            smin = self.s_min
            for v in (self.s if isinstance(self.s, (tuple, list)) else (self.s,)):
                if v < smin:
                    raise ValueError(
                        f"`s` must be at least s_min = (pi/(r T))(1 - r/2) = {smin:.6g} for T={self.T!r}, "
                        f"r={self.r!r} (below it (L) is not proved); got s={self.s!r}."
                    )
        if not isinstance(self.fuzzy, FuzzyBasis):
            raise ValueError(f"`fuzzy` must be a pptc.fuzzy.FuzzyBasis; got fuzzy={self.fuzzy!r}.")
        _floats(self, "T", "r", "g_lower", "a", "gamma", "s", "s2", "c", "theta0")

    @property
    def K(self) -> float:
        """pi/(r T), the rate of (L)."""
        return math.pi / (self.r * self.T)

    @property
    def s_min(self) -> float:
        """Least s_i of the proof: (pi/(r T))(1 - r/2)."""
        return self.K * (1.0 - 0.5 * self.r)

    def s2_min(self, n: int, gamma: float) -> float:
        """Least s2_i of the proof for order n and gain gamma_i: (pi/(rT))(2+r)(4n/gamma_i)^{r/2}."""
        return self.K * (2.0 + self.r) * (4.0 * n / gamma) ** (0.5 * self.r)

    def as_dict(self, n: int | None = None) -> dict:
        """Every field as JSON-ready values (s, s2 resolved when n is given)."""
        d = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items() if k != "fuzzy"}
        d["fuzzy"] = self.fuzzy.as_dict()
        if n is not None:
            k = gain_constants(self, n)
            d["s"], d["s2"] = list(k["s"]), list(k["s2"])
        return d


def gain_constants(params: Ref47Params, n: int) -> dict:
    """The state-independent constants of the law for order n.

    Parameters
    ----------
    params : Ref47Params
    n : int
        System order.

    Returns
    -------
    dict
        ``K`` = pi/(rT); per step ``k_a``, ``k_b``, ``s``, ``s2`` (resolved), ``s_min``, ``s2_min``,
        ``gamma``, ``a``, ``c``.

    Raises
    ------
    ValueError
        When a per-step field has neither 1 nor n values, or s2_i < s2_min,i.
    """
    K, r = params.K, params.r
    c = _per_step("c", params.c, n)
    gamma = _per_step("gamma", params.gamma, n)
    a = _per_step("a", params.a, n)
    s_min = params.s_min
    s2_min = tuple(params.s2_min(n, g) for g in gamma)
    s = (s_min,) * n if params.s is None else _per_step("s", params.s, n)
    s2 = s2_min if params.s2 is None else _per_step("s2", params.s2, n)
    for i in range(n):
        if s2[i] < s2_min[i] * (1.0 - 1e-12):
            raise ValueError(
                f"`s2` must be at least s2_min = (pi/(r T))(2 + r)(4n/gamma_i)^(r/2) = {s2_min[i]:.6g} "
                f"for step {i + 1} (n={n}, gamma_{i + 1}={gamma[i]!r}); got s2={params.s2!r}."
            )
    ka0 = K * (2.0 * n) ** (0.5 * r) * 2.0 ** (-(1.0 + 0.5 * r))
    kb0 = K * 2.0 ** (-(1.0 - 0.5 * r))
    return {
        "K": K, "k_a": tuple(ci * ka0 for ci in c), "k_b": tuple(ci * kb0 for ci in c),
        "s": s, "s2": s2, "s_min": s_min, "s2_min": s2_min, "gamma": gamma, "a": a, "c": c,
    }


def settling_bound(T: float, theta: float) -> float:
    """T/theta: the time within which V enters the residual set Omega_theta.

    Parameters
    ----------
    T : float
        Prescribed-time parameter, > 0.
    theta : float
        Split of the decay rate, 0 < theta < 1.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For T <= 0 or theta outside (0, 1).
    """
    if not (_is_number(T) and T > 0):
        raise ValueError(f"`T` must be a positive finite number; got T={T!r}.")
    if not (_is_number(theta) and 0.0 < theta < 1.0):
        raise ValueError(f"`theta` must lie in the open interval (0, 1); got theta={theta!r}.")
    return T / theta


def residual_bound(rho: float, theta: float, T: float, r: float) -> float:
    """V*: the largest V of Omega_theta = {V : (1-theta)(pi/(rT))(V^{1+r/2} + V^{1-r/2}) <= rho}.

    The left side increases strictly from 0, so Omega_theta = [0, V*] with V* its unique root;
    |e_1| = |z_1| <= sqrt(2 V*) on it.

    Parameters
    ----------
    rho : float
        Constant of (L), >= 0 (0 gives V* = 0).
    theta : float
        0 < theta < 1.
    T, r : float
        As in :class:`Ref47Params`.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For a negative or non-finite rho, theta outside (0, 1), T <= 0 or r outside (0, 1).
    """
    if not (_is_number(rho) and rho >= 0):
        raise ValueError(f"`rho` must be a non-negative finite number; got rho={rho!r}.")
    settling_bound(T, theta)  # validates T and theta
    if not (_is_number(r) and 0.0 < r < 1.0):
        raise ValueError(f"`r` must lie in the open interval (0, 1); got r={r!r}.")
    if rho == 0.0:
        return 0.0
    K = (1.0 - theta) * math.pi / (r * T)

    def g(V):
        return K * (V ** (1.0 + 0.5 * r) + V ** (1.0 - 0.5 * r)) - rho

    lo, hi = 0.0, 1.0
    while g(hi) < 0.0:
        lo, hi = hi, 2.0 * hi
    for _ in range(200):  # bisection to full double precision
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if g(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return hi


class Ref47:
    """The [47]-class controller, with the call shape of :class:`pptc.controller.PPTC`.

    Parameters
    ----------
    system : HighOrderSystem
        A strict-feedback system: every p_i must be 1.
    params : Ref47Params
    reference : Reference
        y_d(t) with dy_d/dt.

    Raises
    ------
    ValueError
        When some p_i != 1, the reference is missing, a per-step field has neither 1 nor n
        values, or s2 is below s2_min.
    """

    name = "ref47"

    def __init__(self, system: HighOrderSystem, params: Ref47Params, reference: Reference = None):
        check_system(system)
        if not isinstance(params, Ref47Params):
            raise ValueError(f"`params` must be a Ref47Params; got params={params!r}.")
        bad = [(i + 1, str(p)) for i, p in enumerate(system.p) if p != 1]
        if bad:
            raise ValueError(
                "[47] is for strict-feedback systems: every p_i must be 1; got "
                + ", ".join(f"p_{i}={v}" for i, v in bad) + "."
            )
        check_reference(reference)
        n = system.n
        self.system, self.params, self.reference, self.n = system, params, reference, n
        self.g_lower = resolve_g_lower(params.g_lower, system, "Ref47Params")
        self.constraints = [unconstrained(q=n) for _ in range(n)]
        k = gain_constants(params, n)
        self.k = k
        self.theta0 = _per_step("theta0", params.theta0, n)
        self._ka, self._kb = k["k_a"], k["k_b"]
        self._gam, self._s, self._s2 = k["gamma"], k["s"], k["s2"]
        self._h = tuple(1.0 / (2.0 * ai * ai) for ai in k["a"])  # 1/(2 a_i^2)
        self._r = float(params.r)
        self._p1, self._m1 = 1.0 + self._r, 1.0 - self._r
        self._igl = 1.0 / self.g_lower
        self._fz = params.fuzzy

    # ---- the simulator's interface
    def kappa_terms(self, t: float) -> tuple[float, float]:
        """(1.0, 0.0): [47] has no time-varying gain (the PPTC's kappa, kappa_dot/kappa)."""
        return 1.0, 0.0

    def margins(self, t: float, x) -> list[float]:
        """[1.0] * n: no constraint, never near a boundary."""
        return [1.0] * self.n

    def settling_bound(self, theta: float) -> float:
        """T/theta, see :func:`settling_bound`."""
        return settling_bound(float(self.params.T), theta)

    def residual_bound(self, rho: float, theta: float) -> float:
        """V* of Omega_theta for this controller's T and r, see :func:`residual_bound`."""
        return residual_bound(rho, theta, float(self.params.T), self._r)

    def rho(self, Theta, eps) -> float:
        """rho of (L) for weights with ||W_i||^2 = Theta_i and approximation bounds eps_i.

        Parameters
        ----------
        Theta, eps : sequence of n non-negative floats

        Returns
        -------
        float
            sum_i [a_i^2/2 + eps_i^2/2 + s_i Theta_i^2/(2 gamma_i) + 2 s2_i Theta_i^{2+r}/((2+r) gamma_i)
            + pi/(2T)].
        """
        n, r = self.n, self._r
        Theta, eps = _per_step("Theta", Theta, n), _per_step("eps", eps, n)
        for name, vals in (("Theta", Theta), ("eps", eps)):
            if not all(math.isfinite(v) and v >= 0 for v in vals):
                raise ValueError(f"`{name}` must hold non-negative finite numbers; got {name}={vals!r}.")
        out = 0.0
        for i in range(n):
            a2 = 0.5 / self._h[i]
            out += (0.5 * a2 + 0.5 * eps[i] ** 2 + self._s[i] * Theta[i] ** 2 / (2.0 * self._gam[i])
                    + 2.0 * self._s2[i] * Theta[i] ** (2.0 + r) / ((2.0 + r) * self._gam[i])
                    + math.pi / (2.0 * self.params.T))
        return out

    def law(self, t: float, x, theta, full: bool = False):
        """u = alpha_n and dTheta_hat/dt (a list), or every signal as a dict with ``full=True``.

        Parameters
        ----------
        t : float
        x : sequence of n floats
            Plant state.
        theta : sequence of n floats
            Estimates Theta_hat_i.
        full : bool
            Return the dict of signals the simulator records instead of ``(u, dtheta)``.

        Returns
        -------
        (float, list) or dict
        """
        yd, ydd = self.reference(t)
        n, fz, igl = self.n, self._fz, self._igl
        p1, m1 = self._p1, self._m1
        alpha_prev = yd
        dth = [0.0] * n
        Z = []
        z_l, alpha_l = [], []
        for i in range(n):
            xi = float(x[i])
            Z.append(xi)
            zi = xi - alpha_prev
            n2 = fz.norm2(Z + [yd, ydd])
            th = float(theta[i])
            hn = self._h[i] * n2  # N_i / (2 a_i^2)
            if zi == 0.0:
                a_pow = 0.0
            else:
                az = abs(zi)
                a_pow = math.copysign(self._ka[i] * az ** p1 + self._kb[i] * az ** m1, zi)
            alpha = -igl * (a_pow + zi * (0.5 + th * hn))
            tp = 0.0 if th == 0.0 else math.copysign(abs(th) ** p1, th)
            dth[i] = self._gam[i] * zi * zi * hn - self._s[i] * th - self._s2[i] * tp
            alpha_prev = alpha
            if full:
                z_l.append(zi), alpha_l.append(alpha)
        u = alpha_prev
        if not full:
            return u, dth
        return {
            "u": u, "dtheta": dth, "z": z_l, "alpha": alpha_l,
            "chi": [float(x[0]) - yd] + [float(v) for v in list(x)[1:n]],
            "eta": [0.0] * n, "Hm": [1.0] * n, "mu": [1.0] * n, "S": [0.0] * n,
            "yd": yd, "yd_dot": ydd, "kappa": 1.0,
        }

    def describe(self) -> dict:
        """The design as JSON-ready values: parameters, resolved constants, conventions."""
        k = self.k
        design = self.params.as_dict(self.n)
        design["g_lower"] = self.g_lower
        return {
            "controller": self.name,
            "design": design,
            "constants": {
                "K": k["K"], "k_a": list(k["k_a"]), "k_b": list(k["k_b"]),
                "s_min": k["s_min"], "s2_min": list(k["s2_min"]),
            },
            "lyapunov": "dV/dt <= -(pi/(r T)) (V^(1+r/2) + V^(1-r/2)) + rho",
            "chi": "(e_1, x_2, ..., x_n): the PPTC's chi with every Hm_i = 1 (no mapping)",
            "constraints": "none ([47] is unconstrained)",
        }
