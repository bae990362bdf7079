"""Constraint boundaries L_i(t), H_i(t) of (2), constraint intervals, and the Remark 9 presets.

A :class:`StateConstraint` holds, for one state (e_1 for i = 1, x_i for i >= 2), the two
boundary functions, the ordered list of constraint intervals [t_s,j, t_e,j] and the stretching
parameters sigma_j of (15). It evaluates S_i and dS_i/dt fast for scalar t (the simulator's
right-hand side) and, through :func:`pptc.functions.stretch`, for arrays.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .functions import pair_values, stretch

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


def _finite(name, v):
    if not (isinstance(v, (int, float)) and math.isfinite(v)):
        raise ValueError(f"`{name}` must be a finite number; got {name}={v!r}.")


@dataclass(frozen=True)
class Constant(Boundary):
    """b(t) = c, c > 0."""

    c: float

    def __post_init__(self):
        _finite("c", self.c)
        if self.c <= 0:
            raise ValueError(f"a constraint boundary must be positive; got c={self.c!r}.")

    def __call__(self, t):
        return self.c, 0.0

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
        for k in ("offset", "amp", "freq", "phase"):
            _finite(k, getattr(self, k))
        if abs(self.amp) >= self.offset:
            raise ValueError(
                f"a sinusoidal boundary must stay positive (|amp| < offset); "
                f"got offset={self.offset!r}, amp={self.amp!r}."
            )

    def __call__(self, t):
        a = self.freq * t + self.phase
        return self.offset + self.amp * math.sin(a), self.amp * self.freq * math.cos(a)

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
        for k in ("offset", "amp", "base", "rate"):
            _finite(k, getattr(self, k))
        if self.offset <= 0 or self.base <= 1 or self.rate <= 0 or self.amp > self.offset:
            raise ValueError(
                "an ExpApproach boundary needs offset > 0, amp <= offset, base > 1 and rate > 0; "
                f"got offset={self.offset!r}, amp={self.amp!r}, base={self.base!r}, rate={self.rate!r}."
            )

    def __call__(self, t):
        e = self.amp * self.base ** (-self.rate * t)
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
        for k in ("offset", "amp", "shift"):
            _finite(k, getattr(self, k))
        if self.offset <= 0 or self.amp < 0 or self.shift <= 0:
            raise ValueError(
                "a Hyperbolic boundary needs offset > 0, amp >= 0 and shift > 0; "
                f"got offset={self.offset!r}, amp={self.amp!r}, shift={self.shift!r}."
            )

    def __call__(self, t):
        d = t + self.shift
        return self.offset + self.amp / d, -self.amp / (d * d)

    def describe(self):
        return f"{self.offset:g} + {self.amp:g}/(t + {self.shift:g})"


@dataclass(frozen=True)
class Custom(Boundary):
    """A user boundary: ``value(t)`` and ``rate(t)`` callables on floats."""

    value: Callable[[float], float]
    rate: Callable[[float], float]
    label: str = "custom"

    def __call__(self, t):
        return float(self.value(t)), float(self.rate(t))

    def describe(self):
        return self.label

    def as_dict(self):
        return {"kind": "Custom", "formula": self.label}


# --------------------------------------------------------------------------- constraint of one state
def _check_intervals(intervals) -> tuple[tuple[float, float], ...]:
    out = []
    prev_end = 0.0
    for j, iv in enumerate(intervals):
        try:
            ts, te = (float(v) if v is not None else INF for v in iv)
        except (TypeError, ValueError):
            raise ValueError(f"`intervals[{j}]` must be a pair (t_s, t_e); got {iv!r}.") from None
        if not (math.isfinite(ts) and ts >= 0) or math.isnan(te):
            raise ValueError(f"`intervals[{j}]` needs a finite t_s >= 0; got {iv!r}.")
        if te < ts:
            raise ValueError(f"`intervals[{j}]` has t_e < t_s; got {iv!r}.")
        if j and ts < prev_end:
            raise ValueError(
                f"`intervals` must be ordered and disjoint; intervals[{j}]={iv!r} starts before "
                f"the previous one ends at {prev_end!r}."
            )
        if j and not math.isfinite(prev_end):
            raise ValueError(f"`intervals[{j}]` follows an interval that never ends; got {intervals!r}.")
        prev_end = te
        out.append((ts, te))
    return tuple(out)


@dataclass(frozen=True)
class StateConstraint:
    """Intermittent constraint on one state: -L(t) < xi < H(t) for t in each interval (2).

    ``xi`` is e_1 = x_1 - y_d for the first state and x_i for the others. ``sigma`` is sigma_j
    of (15), one value for every gap or k+1 values; ``q`` is half the exponent of (15) (printed
    2n, so q = n by default: the scenario sets it to the system order).
    """

    lower: Boundary | None = None  # L_i(t) of (2)
    upper: Boundary | None = None  # H_i(t) of (2)
    intervals: tuple = ()  # [(t_s,j, t_e,j), ...] of (2); inf allowed for t_e
    sigma: float | tuple = 0.01  # sigma_j^i of (15): chosen, the paper gives only Fig. 1's values
    q: int = 2  # exponent 2q of (15), printed 2n
    _breaks: tuple = field(init=False, repr=False, compare=False)
    _pieces: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        ivs = _check_intervals(self.intervals)
        object.__setattr__(self, "intervals", ivs)
        if ivs and (self.lower is None or self.upper is None):
            raise ValueError("a constraint with intervals needs both `lower` (L_i) and `upper` (H_i) boundaries.")
        sig = np.broadcast_to(np.asarray(self.sigma, dtype=float), (len(ivs) + 1,))
        for s in sig:
            if not (math.isfinite(s) and s > 0):
                raise ValueError(f"`sigma` must be positive and finite; got sigma={self.sigma!r}.")
        if isinstance(self.q, bool) or int(self.q) != self.q or self.q < 1:
            raise ValueError(f"`q` must be a positive integer; got q={self.q!r}.")
        # piecewise description for the fast scalar evaluation: (start, kind, a, b, sigma)
        e = 2 * int(self.q)
        pieces, breaks = [], []
        if ivs:
            ts1 = ivs[0][0]
            if ts1 > 0:
                breaks.append(0.0)
                pieces.append(("before", ts1, 0.0, sig[0]))
            for j, (ts, te) in enumerate(ivs):
                breaks.append(ts)
                pieces.append(("one", 0.0, 0.0, 1.0))
                if math.isfinite(te):
                    breaks.append(te)
                    if j + 1 < len(ivs):
                        ts2 = ivs[j + 1][0]
                        pieces.append(("gap", 0.5 * (te + ts2), 0.5 * (te - ts2), sig[j + 1]))
                    else:
                        pieces.append(("after", te, 0.0, sig[-1]))
        object.__setattr__(self, "_breaks", tuple(breaks))
        object.__setattr__(self, "_pieces", tuple(pieces))
        object.__setattr__(self, "_e", e)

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
        if not self._pieces:
            return 0.0, 0.0
        k = bisect.bisect_right(self._breaks, t) - 1
        if k < 0:
            k = 0
        kind, a, b, sg = self._pieces[k]
        e = self._e
        if kind == "one":
            return 1.0, 0.0
        if kind == "before":
            d = t - a
            g, dg = -(d**e) / sg, -e * d ** (e - 1) / sg
        elif kind == "gap":
            d = t - a
            g, dg = (d**e - b**e) / sg, e * d ** (e - 1) / sg
        else:  # after
            d = a - t
            g, dg = -(d**e) / sg, e * d ** (e - 1) / sg
        if g < -745.0:  # exp underflows to 0 in double precision
            return 0.0, 0.0
        s = math.exp(g)
        return s, s * dg

    def S_array(self, t, derivative: bool = False):
        """Vectorised S_i (and dS_i/dt) through :func:`pptc.functions.stretch`."""
        if not self.intervals:
            z = np.zeros(np.shape(t))
            return (z, z.copy()) if derivative else z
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
            "q": int(self.q),
        }


# --------------------------------------------------------------------------- Remark 9 presets
def intermittent(lower, upper, intervals, sigma=0.01, q=2) -> StateConstraint:
    """Constraint on several intervals, unconstrained between them (Remark 1)."""
    return StateConstraint(lower, upper, tuple(intervals), sigma, q)


def full_state(lower, upper, sigma=0.01, q=2) -> StateConstraint:
    """Remark 9(1): one interval [0, inf), S_i = 1: the conventional constraint of [20]."""
    return StateConstraint(lower, upper, ((0.0, INF),), sigma, q)


def deferred(lower, upper, t0: float, sigma=0.01, q=2) -> StateConstraint:
    """Remark 9(3): no constraint on [0, t0), constrained on [t0, inf)."""
    if not (math.isfinite(t0) and t0 > 0):
        raise ValueError(f"`t0` of a deferred constraint must be positive and finite; got t0={t0!r}.")
    return StateConstraint(lower, upper, ((float(t0), INF),), sigma, q)


def funnel(lower, upper, t0: float = 0.0, sigma=0.01, q=2) -> StateConstraint:
    """Remark 9(4): e_1 kept in a performance funnel from t0 on (t0 > 0: any initial error)."""
    return StateConstraint(lower, upper, ((float(t0), INF),), sigma, q)


def unconstrained(q=2) -> StateConstraint:
    """Remark 9(2): no constraint. Implemented as no interval at all (S_i = 0).

    The paper writes this as ``t_e,k = 0``; read literally with (15) that gives S_i(0) = 1, a
    constraint at the single instant t = 0, which the remark's words ("does not encounter
    state constraints") exclude. We follow the words.
    """
    return StateConstraint(None, None, (), 0.01, q)


PRESETS = {
    "intermittent": intermittent,
    "full-state": full_state,
    "deferred": deferred,
    "funnel": funnel,
    "none": unconstrained,
}
