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


from .functions import pair_values, odd_exponent

__all__ = [
    "HighOrderSystem",
    "Reference",
    "SumOfSines",
    "PiecewiseReference",
    "example1",
    "example2",
    "EXAMPLE1_REFERENCE",
    "EXAMPLE2_REFERENCE",
]


def _spow(x: float, p: float) -> float:
    return math.copysign(abs(x) ** p, x) if x else 0.0


@dataclass(frozen=True)
class HighOrderSystem:
    """System (1). ``g_lower`` documents a known lower bound of every |g_i| (Assumption 2), if any."""

    f: tuple  # f_i(x), i = 1..n
    g: tuple  # g_i(x) > 0 (Assumption 2)
    p: tuple  # p_i in R_odd^{>=1}
    name: str = "system"
    g_lower: float | None = None  # true inf |g_i|, when known (the controller's g lower bound is a design choice)
    p_float: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        n = len(self.f)
        if n < 1 or len(self.g) != n or len(self.p) != n:
            raise ValueError(
                f"`f`, `g` and `p` must have one entry per state; got {len(self.f)}, {len(self.g)}, {len(self.p)}."
            )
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
    """A desired output y_d(t) with its derivative (Assumption 1). ``breaks`` lists kinks."""

    breaks: tuple = ()

    def __call__(self, t: float) -> tuple[float, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def values(self, t):
        return pair_values(self, t)


@dataclass(frozen=True)
class SumOfSines(Reference):
    """y_d = sum_k amp_k sin(freq_k t)."""

    amps: tuple
    freqs: tuple
    breaks: tuple = ()

    def __post_init__(self):
        if len(self.amps) != len(self.freqs) or not self.amps:
            raise ValueError(f"`amps` and `freqs` must be non-empty and of equal length; got {self.amps!r}, {self.freqs!r}.")

    def __call__(self, t):
        y = yd = 0.0
        for a, w in zip(self.amps, self.freqs):
            y += a * math.sin(w * t)
            yd += a * w * math.cos(w * t)
        return y, yd

    def describe(self):
        return " + ".join(f"{a:g} sin({w:g}t)" for a, w in zip(self.amps, self.freqs))


@dataclass(frozen=True)
class PiecewiseReference(Reference):
    """``pieces[k]`` on [breaks[k-1], breaks[k]); ``len(pieces) == len(breaks) + 1``."""

    pieces: tuple
    breaks: tuple

    def __post_init__(self):
        if len(self.pieces) != len(self.breaks) + 1:
            raise ValueError("`pieces` must have one more entry than `breaks`.")

    def __call__(self, t):
        k = 0
        for b in self.breaks:
            if t >= b:
                k += 1
        return self.pieces[k](t)

    def describe(self):
        parts = [p.describe() for p in self.pieces]
        return "; ".join(f"{p} from t={b:g}" if i else p for i, (p, b) in enumerate(zip(parts, (0.0,) + tuple(self.breaks))))


# --------------------------------------------------------------------------- examples
def example1(p1=1, p2=3) -> HighOrderSystem:
    """Example 1 (48): f_1 = x_1 e^{-0.5 x_1}, f_2 = -3 x_1 - 0.5 x_2, g_1 = g_2 = 1."""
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
