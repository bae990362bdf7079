"""Constraint boundaries L_i(t), H_i(t) of (2), constraint intervals, and the Remark 9 presets.

A :class:`StateConstraint` holds, for one state (e_1 for i = 1, x_i for i >= 2), the two
boundary functions, the ordered list of constraint intervals [t_s,j, t_e,j] and the stretching
parameters sigma_j of (15). It evaluates S_i and dS_i/dt fast for scalar t (the simulator's
right-hand side) and, through :func:`pptc.functions.stretch`, for arrays.

The exponent of (15) is printed 2n, n the order of the system. A constraint built without ``q``
(every preset's default) gets q = n from the controller it is used with
(:meth:`StateConstraint.resolved`), so a fourth-order system gets the exponent 8 of the paper.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from .checks import (DERIVATIVE_RTOL, check_intervals, check_points, check_sigma, derivative_mismatch, finite, integer,
                     real)
from .functions import pair_values, stretch
from .kernels import gamma_many, gamma_piece, stretch_pieces

__all__ = [
    "Boundary",
    "Constant",
    "Sinusoid",
    "ExpApproach",
    "Hyperbolic",
    "Custom",
    "StateConstraint",
    "intermittent",
    "full_state",
    "deferred",
    "funnel",
    "unconstrained",
    "PRESETS",
]

INF = math.inf


# --------------------------------------------------------------------------- boundaries
class Boundary:
    """A differentiable boundary b(t) > 0. ``b(t)`` returns ``(value, rate)`` for a float t."""

    def __call__(self, t: float) -> tuple[float, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def values(self, t):
        """Vectorised value and rate over an array of times."""
        return pair_values(self, t)

    def describe(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def as_dict(self) -> dict:
        d = {"kind": type(self).__name__, "formula": self.describe()}
        d.update({k: v for k, v in self.__dict__.items() if isinstance(v, (int, float))})
        return d


def _finite(obj, *names):
    """Check that every named field is a finite real number and store it as a float."""
    for name in names:
        object.__setattr__(obj, name, finite(getattr(obj, name), name))


@dataclass(frozen=True)
class Constant(Boundary):
    """b(t) = c, c > 0."""

    c: float

    def __post_init__(self):
        _finite(self, "c")
        if self.c <= 0:
            raise ValueError(f"a constraint boundary must be positive; got c={self.c!r}.")

    def __call__(self, t):
        return self.c, 0.0

    def values(self, t):
        t = np.asarray(t, dtype=float)
        return np.full(t.shape, self.c), np.zeros(t.shape)

    def describe(self):
        return f"{self.c:g}"


@dataclass(frozen=True)
class Sinusoid(Boundary):
    """b(t) = offset + amp sin(freq t + phase); positive for all t when |amp| < offset."""

    offset: float
    amp: float
    freq: float = 1.0
    phase: float = 0.0

    def __post_init__(self):
        _finite(self, "offset", "amp", "freq", "phase")
        if abs(self.amp) >= self.offset:
            raise ValueError(
                f"a sinusoidal boundary must stay positive (|amp| < offset); "
                f"got offset={self.offset!r}, amp={self.amp!r}."
            )

    def __call__(self, t):
        a = self.freq * t + self.phase
        return self.offset + self.amp * math.sin(a), self.amp * self.freq * math.cos(a)

    def values(self, t):
        a = self.freq * np.asarray(t, dtype=float) + self.phase
        return self.offset + self.amp * np.sin(a), self.amp * self.freq * np.cos(a)

    def describe(self):
        ph = f" + {self.phase:g}" if self.phase else ""
        fr = "" if self.freq == 1 else f"{self.freq:g}"
        return f"{self.offset:g} + {self.amp:g} sin({fr}t{ph})"


@dataclass(frozen=True)
class ExpApproach(Boundary):
    """b(t) = offset - amp base^(-rate t), as H_2 = 1 - 2^(-0.3t) of Example 1.

    Positive for t > 0 when offset > 0 and amp <= offset; b(0) = offset - amp, which is 0 for
    the printed H_2 (see the feasibility checks of :mod:`pptc.scenarios`).
    """

    offset: float
    amp: float
    base: float = 2.0
    rate: float = 0.3

    def __post_init__(self):
        _finite(self, "offset", "amp", "base", "rate")
        if self.offset <= 0 or self.base <= 1 or self.rate <= 0 or self.amp > self.offset:
            raise ValueError(
                "an ExpApproach boundary needs offset > 0, amp <= offset, base > 1 and rate > 0; "
                f"got offset={self.offset!r}, amp={self.amp!r}, base={self.base!r}, rate={self.rate!r}."
            )

    def __call__(self, t):
        e = self.amp * self.base ** (-self.rate * t)
        return self.offset - e, e * self.rate * math.log(self.base)

    def values(self, t):
        e = self.amp * self.base ** (-self.rate * np.asarray(t, dtype=float))
        return self.offset - e, e * self.rate * math.log(self.base)

    def describe(self):
        a = "" if self.amp == 1 else f"{self.amp:g}*"
        return f"{self.offset:g} - {a}{self.base:g}^(-{self.rate:g}t)"


@dataclass(frozen=True)
class Hyperbolic(Boundary):
    """b(t) = offset + amp/(t + shift), the funnel 0.15 + 3.5/(t+1) of Fig. 7."""

    offset: float
    amp: float
    shift: float = 1.0

    def __post_init__(self):
        _finite(self, "offset", "amp", "shift")
        if self.offset <= 0 or self.amp < 0 or self.shift <= 0:
            raise ValueError(
                "a Hyperbolic boundary needs offset > 0, amp >= 0 and shift > 0; "
                f"got offset={self.offset!r}, amp={self.amp!r}, shift={self.shift!r}."
            )

    def __call__(self, t):
        d = t + self.shift
        return self.offset + self.amp / d, -self.amp / (d * d)

    def values(self, t):
        d = np.asarray(t, dtype=float) + self.shift
        return self.offset + self.amp / d, -self.amp / (d * d)

    def describe(self):
        return f"{self.offset:g} + {self.amp:g}/(t + {self.shift:g})"


@dataclass(frozen=True)
class Custom(Boundary):
    """A user boundary: ``value(t)`` and ``rate(t)`` callables on floats; ``rate`` is d value/dt.

    Checked on first use (:func:`pptc.simulate.simulate` calls :meth:`check` on the run's
    horizon): ``rate`` must agree with central differences of ``value`` at a few points
    (relative tolerance 1e-4, see :func:`pptc.functions.derivative_mismatch`); a NaN or an
    exception from either gives the run a status naming the boundary; a value that is not
    positive where the constraint is active is refused, also between the output samples
    wherever the solver evaluates it.
    """

    value: Callable[[float], float]
    rate: Callable[[float], float]
    label: str = "custom"

    def __post_init__(self):
        for k in ("value", "rate"):
            if not callable(getattr(self, k)):
                raise ValueError(f"`{k}` must be a callable of t; got {k}={getattr(self, k)!r}.")
        if not isinstance(self.label, str):
            raise ValueError(f"`label` must be a string; got label={self.label!r}.")

    def __call__(self, t):
        return float(self.value(t)), float(self.rate(t))

    def check(self, t_final: float = 10.0):
        """None, or a sentence saying where on (0, t_final] ``rate`` is not the derivative of ``value``.

        Exceptions from ``value`` or ``rate`` propagate; a non-finite value or rate is reported as a
        mismatch with the central difference nan.
        """
        bad = derivative_mismatch(self, check_points(t_final), DERIVATIVE_RTOL)
        if bad is None:
            return None
        t, r, fd, h = bad
        return (f"its rate is not the derivative of its value: at t = {t:.6g} s rate(t) = {r!r}, the central "
                f"difference (value(t+h) - value(t-h))/(2h) with h = {h:.3g} is {fd!r}")

    def describe(self):
        return self.label

    def as_dict(self):
        return {"kind": "Custom", "formula": self.label}


# --------------------------------------------------------------------------- constraint of one state
_check_intervals = check_intervals  # kept for old imports


@dataclass(frozen=True)
class StateConstraint:
    """Intermittent constraint on one state: -L(t) < xi < H(t) for t in each interval (2).

    ``xi`` is e_1 = x_1 - y_d for the first state and x_i for the others. ``sigma`` is sigma_j
    of (15), one value for every gap or k+1 values; ``q`` is half the exponent of (15), printed
    2n: the default None means "the order n of the system this constraint is used with", which
    the controller fills in (:meth:`resolved`); an explicit q is kept as given.
    """
    # erratum: eq2

    lower: Boundary | None = None  # L_i(t) of (2)
    upper: Boundary | None = None  # H_i(t) of (2)
    intervals: tuple = ()  # [(t_s,j, t_e,j), ...] of (2); inf allowed for t_e
    sigma: float | tuple = 0.01  # sigma_j^i of (15): chosen, the paper gives only Fig. 1's values
    q: int | None = None  # exponent 2q of (15), printed 2n; None -> the system order n (set by the controller)
    _breaks: tuple = field(init=False, repr=False, compare=False)
    _pieces: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        ivs = check_intervals(self.intervals)
        object.__setattr__(self, "intervals", ivs)
        for k in ("lower", "upper"):
            b = getattr(self, k)
            if b is not None and not isinstance(b, Boundary):
                raise ValueError(f"`{k}` must be a Boundary (Constant, Sinusoid, ExpApproach, Hyperbolic or Custom for "
                                 f"your own callables) or None; got {k}={b!r}.")
        if ivs and (self.lower is None or self.upper is None):
            raise ValueError("a constraint with intervals needs both `lower` (L_i) and `upper` (H_i) boundaries.")
        sig = check_sigma(self.sigma, len(ivs))
        if self.q is not None:
            object.__setattr__(self, "q", integer(self.q, "q"))
        object.__setattr__(self, "_sig", sig)
        if self.q is None:  # resolved by the controller; S_i cannot be evaluated before
            object.__setattr__(self, "_breaks", ())
            object.__setattr__(self, "_pieces", None)
            object.__setattr__(self, "_e", None)
            return
        # piecewise description of (15) for the kernels (pptc.core.kernels.stretch_pieces)
        e = 2 * int(self.q)
        breaks, pieces = stretch_pieces(ivs, sig)
        object.__setattr__(self, "_breaks", breaks)
        object.__setattr__(self, "_pieces", pieces)
        object.__setattr__(self, "_e", e)

    def resolved(self, n: int) -> "StateConstraint":
        """This constraint for a system of order n: q = n when q was left None, else itself."""
        return self if self.q is not None else replace(self, q=integer(n, "n"))

    def _need_q(self):
        raise ValueError("this StateConstraint has q=None (the exponent 2q of (15) defaults to the order n of the "
                         "system it is used with): use it through a controller, or call .resolved(n) or pass q.")

    # ---- queries
    @property
    def active(self) -> bool:
        """True when the state has at least one constraint interval."""
        return bool(self.intervals)

    def is_active(self, t: float) -> bool:
        """True when t lies in a constraint interval [t_s, t_e]."""
        return any(ts <= t <= te for ts, te in self.intervals)

    def ends(self) -> list[float]:
        """Every finite interval end point (where the simulator restarts)."""
        return sorted({v for iv in self.intervals for v in iv if math.isfinite(v)})

    def S(self, t: float) -> tuple[float, float]:
        """S_i(t) and dS_i/dt of (15) for a float t."""
        # erratum: eq22-S
        if not self._pieces:
            if self._pieces is None and self.intervals:
                self._need_q()
            return 0.0, 0.0
        kind, a, b, sg = self._pieces[bisect.bisect_right(self._breaks, t) - 1]
        if kind == "one":  # on an interval
            return 1.0, 0.0
        g, dg = gamma_piece(kind, t, a, b, sg, self._e)
        if g < -745.0:  # exp underflows to 0 in double precision
            return 0.0, 0.0
        s = math.exp(g)
        return s, s * dg

    def S_many(self, t) -> np.ndarray:
        """:meth:`S` (the value only) at every time of a float array, vectorised: the same pieces and the
        same underflow to 0, so that it equals ``[S(t_k)[0] for t_k in t]`` to rounding (the simulator's
        recomputation of the signals uses it; :meth:`S_array` is the reference version of (15))."""
        t = np.asarray(t, dtype=float)
        if not self._pieces:
            if self._pieces is None and self.intervals:
                self._need_q()
            return np.zeros(t.shape)
        g = gamma_many(t, self._breaks, self._pieces, self._e)[0]
        with np.errstate(all="ignore"):
            return np.where(g < -745.0, 0.0, np.exp(g))

    def S_array(self, t, derivative: bool = False):
        """Vectorised S_i (and dS_i/dt) through :func:`pptc.functions.stretch`."""
        if not self.intervals:
            z = np.zeros(np.shape(t))
            return (z, z.copy()) if derivative else z
        if self.q is None:
            self._need_q()
        return stretch(t, self.intervals, self.sigma, self.q, derivative=derivative)

    def bounds(self, t: float) -> tuple[float, float, float, float]:
        """(L, dL/dt, H, dH/dt) at t; (1, 0, 1, 0) for an unconstrained state (never used)."""
        if self.lower is None:
            return 1.0, 0.0, 1.0, 0.0
        L, Ld = self.lower(t)
        H, Hd = self.upper(t)
        return L, Ld, H, Hd

    def as_dict(self) -> dict:
        return {
            "intervals": [[ts, te if math.isfinite(te) else None] for ts, te in self.intervals],
            "lower": self.lower.as_dict() if self.lower is not None else None,
            "upper": self.upper.as_dict() if self.upper is not None else None,
            "sigma": np.asarray(self.sigma, dtype=float).tolist(),
            "q": int(self.q) if self.q is not None else None,
        }


# --------------------------------------------------------------------------- Remark 9 presets
# q=None everywhere: the exponent 2q of (15) is 2n for the system the constraint is used with.
def intermittent(lower, upper, intervals, sigma=0.01, q=None) -> StateConstraint:
    """Constraint on several intervals, unconstrained between them (Remark 1). q=None: q = n."""
    return StateConstraint(lower, upper, tuple(check_intervals(intervals)), sigma, q)


def full_state(lower, upper, sigma=0.01, q=None) -> StateConstraint:
    """Remark 9(1): one interval [0, inf), S_i = 1: the conventional constraint of [20]. q=None: q = n."""
    return StateConstraint(lower, upper, ((0.0, INF),), sigma, q)


def deferred(lower, upper, t0: float, sigma=0.01, q=None) -> StateConstraint:
    """Remark 9(3): no constraint on [0, t0), constrained on [t0, inf). q=None: q = n."""
    t = real(t0, "t0")
    if not (math.isfinite(t) and t > 0):
        raise ValueError(f"`t0` of a deferred constraint must be positive and finite; got t0={t0!r}.")
    return StateConstraint(lower, upper, ((t, INF),), sigma, q)


def funnel(lower, upper, t0: float = 0.0, sigma=0.01, q=None) -> StateConstraint:
    """Remark 9(4): e_1 kept in a performance funnel from t0 on (t0 > 0: any initial error). q=None: q = n."""
    t = real(t0, "t0")
    if not (math.isfinite(t) and t >= 0):
        raise ValueError(f"`t0` of a funnel must be finite and >= 0; got t0={t0!r}.")
    return StateConstraint(lower, upper, ((t, INF),), sigma, q)


def unconstrained(q=None) -> StateConstraint:
    """Remark 9(2): no constraint. Implemented as no interval at all (S_i = 0).

    The paper writes this as ``t_e,k = 0``; read literally with (15) that gives S_i(0) = 1, a
    constraint at the single instant t = 0, which the remark's words ("does not encounter
    state constraints") exclude. We follow the words. (``q`` is irrelevant without intervals.)
    """
    return StateConstraint(None, None, (), 0.01, q)


PRESETS = {
    "intermittent": intermittent,
    "full-state": full_state,
    "deferred": deferred,
    "funnel": funnel,
    "none": unconstrained,
}
