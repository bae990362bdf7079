"""The one argument checker of the library: every public constructor and function refuses a bad value
with one kind of message, "`name` must be ...; got name=value." (SciPy's ``_ivp/common.py`` validators).

Imports nothing of pptc: every floor may use it. :mod:`pptc.core.functions` re-exports these names, so
``from pptc.core.functions import real`` keeps working.
"""
from __future__ import annotations

import decimal
import math
import numbers

import numpy as np

INF = math.inf
DERIVATIVE_RTOL = 1e-4  # rate vs central difference of the value, for Custom boundaries and references

__all__ = ["REAL_TYPES", "DERIVATIVE_RTOL", "real", "positive", "finite", "unit_open", "integer", "real_array",
           "show", "finite_sequence", "check_breaks", "check_intervals", "check_sigma", "derivative_mismatch", "check_points"]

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


def unit_open(v, name: str) -> float:
    """``v`` as a float in the open interval (0, 1) (eps of (6), a fraction, a level), else ValueError naming it."""
    x = real(v, name)
    if not (0 < x < 1):
        raise ValueError(f"`{name}` must lie in (0, 1); got {name}={v!r}.")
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


def show(a):
    """A short text of an array argument for an error message: the value, or its offending entries."""
    a = np.asarray(a)
    if a.size <= 6:
        return repr(a.tolist() if a.ndim else float(a))
    return f"an array of shape {a.shape} (min {np.nanmin(a):.6g}, max {np.nanmax(a):.6g}, {int(np.isnan(a).sum())} NaN)"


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


def finite_sequence(v, name: str, allow_empty: bool = True) -> tuple[float, ...]:
    """``v``, a sequence of finite numbers, as a tuple of floats (non-empty unless ``allow_empty``), else ValueError."""
    if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
        raise ValueError(f"`{name}` must be a sequence of finite numbers; got {name}={v!r}.")
    out = tuple(finite(a, name) for a in v)
    if not out and not allow_empty:
        raise ValueError(f"`{name}` must be non-empty; got {name}={v!r}.")
    return out


def check_breaks(breaks, name: str = "breaks") -> tuple[float, ...]:
    """Break points of a piecewise function: increasing times >= 0, as floats, else ValueError naming them."""
    b = finite_sequence(breaks, name)
    if any(v < 0 for v in b) or any(b2 <= b1 for b1, b2 in zip(b, b[1:])):
        raise ValueError(f"`{name}` must be increasing times >= 0; got {name}={breaks!r}.")
    return b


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
