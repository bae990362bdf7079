"""High-order nonlinear systems (1) and reference signals; Examples 1 (48) and 2 (49).

A system of order n is n pairs of callables ``f_i(x)``, ``g_i(x)`` (each takes the whole
state tuple and may use only x_1..x_i) and exponents ``p_i``:

    dx_i/dt = f_i(x) + g_i(x) x_{i+1}^{p_i},   dx_n/dt = f_n(x) + g_n(x) u^{p_n}.

A user's own fourth-order system::

    sys4 = HighOrderSystem(
        f=(lambda x: 0.1 * x[0], lambda x: -x[0] * x[1], lambda x: math.sin(x[2]), lambda x: -x[3]),
        g=(lambda x: 1.0,) * 4,
        p=(1, 3, 1, "5/3"),
        name="my fourth-order plant")
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence


import numpy as np

from .checks import check_breaks, check_points, derivative_mismatch, finite, finite_sequence, real
from .functions import odd_exponent, pair_values

__all__ = [
    "HighOrderSystem",
    "Reference",
    "SumOfSines",
    "PiecewiseReference",
    "FunctionReference",
    "example1",
    "example2",
    "EXAMPLE1_REFERENCE",
    "EXAMPLE2_REFERENCE",
]


def _spow(x: float, p: float) -> float:
    return math.copysign(abs(x) ** p, x) if x else 0.0


def _sequence(name, v, what):
    """``v`` as a tuple, or ValueError for a bare callable, a string or a non-sequence."""
    if callable(v) and not isinstance(v, (tuple, list)):
        raise ValueError(
            f"`{name}` must be a sequence of {what}, one per state (write {name}=({name}_1,) for n = 1); "
            f"got a single callable {name}={v!r}."
        )
    if isinstance(v, (str, bytes, dict)) or not hasattr(v, "__iter__"):
        raise ValueError(f"`{name}` must be a sequence of {what}, one per state; got {name}={v!r}.")
    return tuple(v)


@dataclass(frozen=True)
class HighOrderSystem:
    """System (1): ``dx_i/dt = f_i(x) + g_i(x) x_{i+1}^{p_i}``, ``dx_n/dt = f_n(x) + g_n(x) u^{p_n}``.

    Parameters
    ----------
    f, g : sequences of n callables
        ``f_i(x)`` and ``g_i(x)``; each takes the whole state (a list of n floats) and returns a
        float. Assumption 2: g_i(x) >= g_lower > 0 (the simulator checks g_i along every run).
    p : sequence of n exponents
        p_i in R_odd^{>=1}: see :func:`pptc.functions.odd_exponent`.
    name : str
    g_lower : float or None
        The known true lower bound inf |g_i| of Assumption 2, if any (positive and finite). It is
        the single source of truth for what the plant guarantees: a controller's design value
        (``PPTCParams.g_lower`` of (25)) defaults to it and may not exceed it.
    """

    f: tuple  # f_i(x), i = 1..n
    g: tuple  # g_i(x) > 0 (Assumption 2)
    p: tuple  # p_i in R_odd^{>=1}
    name: str = "system"
    g_lower: float | None = None  # true inf |g_i|, when known (the controller's design g_lower may not exceed it)
    p_float: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        f = _sequence("f", self.f, "callables f_i(x)")
        g = _sequence("g", self.g, "callables g_i(x)")
        p = _sequence("p", self.p, "exponents p_i") if not isinstance(self.p, (int, float)) else None
        if p is None:
            raise ValueError(f"`p` must be a sequence of exponents p_i, one per state (write p=({self.p!r},) "
                             f"for n = 1); got p={self.p!r}.")
        object.__setattr__(self, "f", f)
        object.__setattr__(self, "g", g)
        object.__setattr__(self, "p", p)
        n = len(self.f)
        if n < 1 or len(self.g) != n or len(self.p) != n:
            raise ValueError(
                f"`f`, `g` and `p` must have one entry per state; got {len(self.f)}, {len(self.g)}, {len(self.p)}."
            )
        if not isinstance(self.name, str):
            raise ValueError(f"`name` must be a string; got name={self.name!r}.")
        if self.g_lower is not None:
            gl = real(self.g_lower, "g_lower")
            if not (math.isfinite(gl) and gl > 0):
                raise ValueError(f"`g_lower` (the known lower bound of |g_i|, Assumption 2) must be positive and "
                                 f"finite, or None when unknown; got g_lower={self.g_lower!r}.")
            object.__setattr__(self, "g_lower", gl)
        for name, seq in (("f", self.f), ("g", self.g)):
            for i, fn in enumerate(seq):
                if not callable(fn):
                    raise ValueError(f"`{name}[{i}]` must be callable; got {fn!r}.")
        ps = tuple(odd_exponent(pi, f"p[{i}]") for i, pi in enumerate(self.p))
        object.__setattr__(self, "f", tuple(self.f))
        object.__setattr__(self, "g", tuple(self.g))
        object.__setattr__(self, "p", ps)
        object.__setattr__(self, "p_float", tuple(float(v) for v in ps))

    @property
    def n(self) -> int:
        return len(self.f)

    def rhs(self, x: Sequence[float], u: float) -> list[float]:
        """dx/dt of (1) at state x (a sequence of floats) and input u."""
        n = self.n
        out = []
        for i in range(n):
            nxt = x[i + 1] if i + 1 < n else u
            out.append(self.f[i](x) + self.g[i](x) * _spow(nxt, self.p_float[i]))
        return out

    def g_values(self, x) -> list[float]:
        return [gi(x) for gi in self.g]

    def as_dict(self) -> dict:
        return {"name": self.name, "n": self.n, "p": [str(v) for v in self.p]}


# --------------------------------------------------------------------------- references
class Reference:
    """A desired output y_d(t) with its derivative (Assumption 1). ``breaks`` lists kinks.

    ``ref(t)`` returns ``(y_d(t), dy_d/dt(t))`` for a float t. Common shapes need no subclass:
    :class:`SumOfSines` (a constant plus sines with phases), :class:`PiecewiseReference` and
    :class:`FunctionReference` (a pair of callables).
    """

    breaks: tuple = ()

    def __call__(self, t: float) -> tuple[float, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def values(self, t):
        return pair_values(self, t)

    def check(self, t_final: float = 10.0):
        """Check numerically on (0, t_final] that the derivative returned is the derivative of the value.

        Central differences at a few points away from ``breaks`` (see
        :func:`pptc.functions.derivative_mismatch` for the tolerance). Returns None, or a sentence
        describing the first mismatch. Exceptions of the reference propagate.
        """
        bad = derivative_mismatch(self, check_points(t_final, self.breaks))
        if bad is None:
            return None
        t, r, fd, h = bad
        return (f"its derivative is not the derivative of its value: at t = {t:.6g} s it returns dy_d/dt = {r!r}, "
                f"the central difference (y_d(t+h) - y_d(t-h))/(2h) with h = {h:.3g} is {fd!r}")


@dataclass(frozen=True)
class SumOfSines(Reference):
    """y_d = offset + sum_k amp_k sin(freq_k t + phase_k): a constant plus sines.

    ``SumOfSines((0.3,), (1.0,), offset=0.5)`` is 0.5 + 0.3 sin t; ``SumOfSines((), (), offset=2.0)`` a
    constant; ``phases`` (one per sine, radians) default to 0, so ``phases=(math.pi / 2,)`` gives a cosine.
    """

    amps: tuple
    freqs: tuple
    breaks: tuple = ()
    offset: float = 0.0
    phases: tuple | None = None

    def __post_init__(self):
        amps, freqs = finite_sequence(self.amps, "amps"), finite_sequence(self.freqs, "freqs")
        if len(amps) != len(freqs) or (not amps and self.offset == 0.0):
            raise ValueError(f"`amps` and `freqs` must be non-empty and of equal length (empty only with an offset: a "
                             f"constant reference); got {self.amps!r}, {self.freqs!r}.")
        object.__setattr__(self, "amps", amps)
        object.__setattr__(self, "freqs", freqs)
        object.__setattr__(self, "offset", finite(self.offset, "offset"))
        object.__setattr__(self, "breaks", check_breaks(self.breaks))
        if self.phases is not None:
            ph = finite_sequence(self.phases, "phases")
            if len(ph) != len(amps):
                raise ValueError(f"`phases` must hold one phase per sine ({len(amps)}); got phases={self.phases!r}.")
            object.__setattr__(self, "phases", ph if any(ph) else None)

    def __call__(self, t):
        y, yd = self.offset, 0.0
        if self.phases is None:
            for a, w in zip(self.amps, self.freqs):
                y += a * math.sin(w * t)
                yd += a * w * math.cos(w * t)
        else:
            for a, w, ph in zip(self.amps, self.freqs, self.phases):
                y += a * math.sin(w * t + ph)
                yd += a * w * math.cos(w * t + ph)
        return y, yd

    def values(self, t):
        """(y_d, dy_d/dt) at every time of an array, vectorised (the same sums as :meth:`__call__`)."""
        t = np.asarray(t, dtype=float)
        y, yd = np.full(t.shape, self.offset), np.zeros(t.shape)
        for k, (a, w) in enumerate(zip(self.amps, self.freqs)):
            arg = w * t + (self.phases[k] if self.phases is not None else 0.0)
            y = y + a * np.sin(arg)
            yd = yd + a * w * np.cos(arg)
        return y, yd

    def describe(self):
        ph = self.phases or (0.0,) * len(self.amps)
        parts = [f"{a:g} sin({w:g}t{f' + {p:g}' if p else ''})" for a, w, p in zip(self.amps, self.freqs, ph)]
        if self.offset:
            parts.insert(0, f"{self.offset:g}")
        return " + ".join(parts)


@dataclass(frozen=True)
class FunctionReference(Reference):
    """A reference from a pair of callables: y_d = ``value(t)``, dy_d/dt = ``derivative(t)``.

    ``FunctionReference(lambda t: 0.5 + 0.3 * math.sin(t), lambda t: 0.3 * math.cos(t), "0.5 + 0.3 sin t")``.
    The simulator checks numerically, before a run, that ``derivative`` is the derivative of
    ``value`` on the run's horizon (:meth:`Reference.check`); ``breaks`` lists the times where
    dy_d/dt jumps (the simulator restarts there and the check leaves them out).
    """

    value: object
    derivative: object
    label: str = "custom reference"
    breaks: tuple = ()

    def __post_init__(self):
        for k in ("value", "derivative"):
            if not callable(getattr(self, k)):
                raise ValueError(f"`{k}` must be a callable of t; got {k}={getattr(self, k)!r}.")
        if not isinstance(self.label, str):
            raise ValueError(f"`label` must be a string; got label={self.label!r}.")
        object.__setattr__(self, "breaks", check_breaks(self.breaks))

    def __call__(self, t):
        return float(self.value(t)), float(self.derivative(t))

    def describe(self):
        return self.label


@dataclass(frozen=True)
class PiecewiseReference(Reference):
    """``pieces[k]`` on [breaks[k-1], breaks[k]); ``len(pieces) == len(breaks) + 1``."""

    pieces: tuple
    breaks: tuple

    def __post_init__(self):
        if isinstance(self.pieces, (str, bytes)) or not hasattr(self.pieces, "__len__"):
            raise ValueError(f"`pieces` must be a sequence of references; got pieces={self.pieces!r}.")
        object.__setattr__(self, "pieces", tuple(self.pieces))
        object.__setattr__(self, "breaks", check_breaks(self.breaks))
        if len(self.pieces) != len(self.breaks) + 1:
            raise ValueError("`pieces` must have one more entry than `breaks`; "
                             f"got {len(self.pieces)} pieces and breaks={self.breaks!r}.")
        for k, pc in enumerate(self.pieces):
            if not callable(pc):
                raise ValueError(f"`pieces[{k}]` must be a reference (a callable t -> (y_d, dy_d/dt)); got {pc!r}.")

    def __call__(self, t):
        k = 0
        for b in self.breaks:
            if t >= b:
                k += 1
        return self.pieces[k](t)

    def values(self, t):
        """(y_d, dy_d/dt) at every time of an array: each piece's own ``values`` where it applies."""
        t = np.asarray(t, dtype=float)
        k = np.searchsorted(np.asarray(self.breaks, dtype=float), t, side="right")  # number of breaks <= t
        y, yd = np.empty(t.shape), np.empty(t.shape)
        for j, pc in enumerate(self.pieces):
            sel = k == j
            if sel.any():
                vals = pc.values(t[sel]) if hasattr(pc, "values") else pair_values(pc, t[sel])
                y[sel], yd[sel] = vals
        return y, yd

    def describe(self):
        parts = [p.describe() if hasattr(p, "describe") else repr(p) for p in self.pieces]
        return "; ".join(f"{p} from t={b:g}" if i else p for i, (p, b) in enumerate(zip(parts, (0.0,) + tuple(self.breaks))))


# --------------------------------------------------------------------------- examples
def example1(p1=1, p2=3) -> HighOrderSystem:
    """Example 1 (48): f_1 = x_1 e^{-0.5 x_1}, f_2 = -3 x_1 - 0.5 x_2, g_1 = g_2 = 1."""
    # erratum: ex1-comma
    return HighOrderSystem(
        f=(lambda x: x[0] * math.exp(-0.5 * x[0]), lambda x: -3.0 * x[0] - 0.5 * x[1]),
        g=(lambda x: 1.0, lambda x: 1.0),
        p=(p1, p2),
        name=f"Example 1 (48), p=({p1}, {p2})",
        g_lower=1.0,
    )


# Example 2 constants, Section IV: E = 10, script-P = 1, S = 1, script-L = 0.05, K_B = R = 0.5
E2 = dict(E=10.0, P=1.0, S=1.0, Lm=0.05, KB=0.5, R=0.5)


def example2() -> HighOrderSystem:
    """Example 2 (49): single-link manipulator with motor dynamics, p_i = 1."""
    # erratum: ex2-P
    E, P, S, Lm, KB, R = (E2[k] for k in ("E", "P", "S", "Lm", "KB", "R"))
    return HighOrderSystem(
        f=(
            lambda x: 0.0,
            lambda x: E / P * math.sin(x[0]) - S / P * x[1] + 0.1 / P * x[0] * math.sin(x[1]),
            lambda x: KB / Lm * x[1] - R / Lm * x[2],
        ),
        g=(lambda x: 1.0, lambda x: 1.0 / P, lambda x: (1.0 + x[0] ** 2) / Lm),
        p=(1, 1, 1),
        name="Example 2 (49), single-link manipulator",
        g_lower=1.0,
    )


EXAMPLE1_REFERENCE = SumOfSines((1.0, 1.5), (0.5, 0.25))
# y_d = 0.5 sin t on (2 pi, 6 pi), sin t elsewhere on [0, 25]: continuous, but dy_d/dt jumps
# at 2 pi (1 -> 0.5) and 6 pi (0.5 -> 1), against Assumption 1. The simulator restarts there.
EXAMPLE2_REFERENCE = PiecewiseReference(
    (SumOfSines((1.0,), (1.0,)), SumOfSines((0.5,), (1.0,)), SumOfSines((1.0,), (1.0,))),
    (2 * math.pi, 6 * math.pi),
)
