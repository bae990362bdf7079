"""Probe pptc's public Python API with bad, odd and hostile inputs; classify how each ends.

    python tools/probe_api.py [--fast] [--jobs N] [--timeout S] [--verbose] [--only TEXT]

Every case runs in a forked child process with a time limit and is classified as one of

* ``refused clearly``: a ValueError whose message names the argument and shows the value (the
  case lists the texts the message must contain);
* ``clear status``: :func:`pptc.simulate` returned a result whose status is not ``ok`` and whose
  message names the culprit (f_2, g_1, the reference y_d, the upper boundary H_1 ...), or an
  ``ok`` result whose ``warnings`` name it (Assumption 2: g_i below the design g_lower), or the
  RuntimeError that :func:`pptc.interop.simulate_iosys` documents, naming it;
* ``unclear``: any other exception, or a refusal or status whose message names neither the
  argument nor the culprit;
* ``silent``: accepted, returning ``ok`` or numbers, where a refusal or a status was due (also an
  ``ok`` result that holds a non-finite number);
* ``hang``: still running at the time limit;

and, for the valid-but-unusual inputs the probe also tries (NumPy scalars, Fractions, ...),
``accepted`` (as it should be) or ``wrongly refused``.

Prints one line per case grouped by class and the count per class; exits 1 if any case is
silent, a hang, unclear or wrongly refused. ``--fast`` keeps every third fault-injection run
(the test suite runs the fast subset).
"""
from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import os
import signal
import sys
import time
import traceback
from collections import Counter
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import pptc  # noqa: E402
from pptc import (EXAMPLE1_REFERENCE, PPTC, Constant, Custom, ExpApproach, FunctionReference, FuzzyBasis,  # noqa: E402
                  HighOrderSystem, Hyperbolic, PiecewiseReference, PPTCParams, Sinusoid, StateConstraint,
                  SumOfSines, deferred, example1, example2, full_state, funnel, intermittent, simulate,
                  unconstrained)
from pptc.core import functions as F  # noqa: E402
from pptc.core.baselines import Ref20, Ref47, Ref47Params  # noqa: E402
from pptc.sim.simulate import FINITE_SIGNALS, SimulationResult  # noqa: E402

CLASSES = ("refused clearly", "clear status", "accepted", "unclear", "silent", "hang", "wrongly refused")
BAD = ("unclear", "silent", "hang", "wrongly refused")
TIMEOUT = 30.0


@dataclass
class Case:
    """``expect``: 'refuse' (ValueError naming ``names`` and showing ``value``), 'status' (a result that is
    not ok, or ok with a warning, naming ``names``; or simulate_iosys's RuntimeError naming them),
    'accept' (no exception; an ok result must be finite)."""

    name: str
    group: str
    fn: object
    expect: str = "refuse"
    names: tuple = ()
    value: str | None = None


CASES: list[Case] = []


def refuse(name, group, fn, names, value=None):
    CASES.append(Case(name, group, fn, "refuse", tuple(names), value))


def status(name, group, fn, names):
    CASES.append(Case(name, group, fn, "status", tuple(names)))


def accept(name, group, fn):
    CASES.append(Case(name, group, fn, "accept"))


# --------------------------------------------------------------------------- building blocks
EX1 = example1()
F1, F2 = EX1.f
G1, G2 = EX1.g
FUN_V = lambda t: 0.15 + 3.5 / (t + 1.0)  # noqa: E731 - the funnel of Fig. 7 as a user would write it
FUN_R = lambda t: -3.5 / (t + 1.0) ** 2  # noqa: E731
X0 = (0.5, 0.0)
T_RUN = 3.0


def system(f=None, g=None, p=(1, 3), g_lower=1.0):
    return HighOrderSystem(f if f is not None else (F1, F2), g if g is not None else (G1, G2), p, g_lower=g_lower)


def controller(f=None, g=None, ref=None, lower=None, upper=None, params=None, g_lower=1.0):
    cons = [funnel(lower or Custom(FUN_V, FUN_R, "funnel"), upper or Custom(FUN_V, FUN_R, "funnel")), unconstrained()]
    return PPTC(system(f, g, g_lower=g_lower), params or PPTCParams(T=1.0, g_lower=0.1), cons,
                ref if ref is not None else EXAMPLE1_REFERENCE)


def run(ctrl=None, x0=X0, t_final=T_RUN, **kw):
    return simulate(ctrl if ctrl is not None else controller(), x0, t_final, **kw)


class UserBug(Exception):
    """An exception type of the user's own."""


RAISES = (ValueError("bad input"), RuntimeError("solver of my own"), KeyError("k"), ZeroDivisionError("div"),
          UserBug("my bug"), OverflowError("too big"), TypeError("wrong type"), AttributeError("no attr"))
RETURNS = (math.nan, math.inf, -math.inf, None, "1.0", 1j, np.array([1.0, 2.0]))


def _fault(kind):
    if isinstance(kind, BaseException):
        def out(*a):
            raise type(kind)(*kind.args)
        return out, type(kind).__name__
    return (lambda *a: kind), f"returns {kind!r}"


def state_fault(base, kind, when):
    """f_i or g_i that fails from its first call (t0) or after its 300th (mid-run)."""
    bad, _ = _fault(kind)
    calls = [0]

    def fn(x):
        calls[0] += 1
        if when == "t0" or calls[0] > 300:
            return bad(x)
        return base(x)
    return fn


def time_fault(base, kind, when):
    """A function of t that fails from t = 0 on (t0) or for t > 1 (mid-run)."""
    bad, _ = _fault(kind)

    def fn(t):
        if when == "t0" or t > 1.0:
            return bad(t)
        return base(t)
    return fn


def _ref_value(t):
    return EXAMPLE1_REFERENCE(t)[0]


def _ref_rate(t):
    return EXAMPLE1_REFERENCE(t)[1]


# --------------------------------------------------------------------------- 1. user functions: status
def _fault_cases(fast):
    targets = [
        ("f_1", lambda k, w: controller(f=(state_fault(F1, k, w), F2))),
        ("f_2", lambda k, w: controller(f=(F1, state_fault(F2, k, w)))),
        ("g_1", lambda k, w: controller(g=(state_fault(G1, k, w), G2))),
        ("g_2", lambda k, w: controller(g=(G1, state_fault(G2, k, w)))),
        ("reference y_d", lambda k, w: controller(ref=FunctionReference(time_fault(_ref_value, k, w), _ref_rate))),
        ("reference y_d", lambda k, w: controller(ref=FunctionReference(_ref_value, time_fault(_ref_rate, k, w)))),
        ("lower boundary L_1", lambda k, w: controller(lower=Custom(time_fault(FUN_V, k, w), FUN_R))),
        ("lower boundary L_1", lambda k, w: controller(lower=Custom(FUN_V, time_fault(FUN_R, k, w)))),
        ("upper boundary H_1", lambda k, w: controller(upper=Custom(time_fault(FUN_V, k, w), FUN_R))),
        ("upper boundary H_1", lambda k, w: controller(upper=Custom(FUN_V, time_fault(FUN_R, k, w)))),
    ]
    labels = ["f_1", "f_2", "g_1", "g_2", "y_d value", "y_d derivative", "L_1 value", "L_1 rate", "H_1 value",
              "H_1 rate"]
    k = 0
    for (culprit, make), label in zip(targets, labels):
        for kind in RAISES + RETURNS:
            _, what = _fault(kind)
            for when in ("t0", "mid"):
                k += 1
                if fast and k % 3:
                    continue
                status(f"{label} {what} ({'at t = 0' if when == 't0' else 'mid-run'})", "user function fault",
                       (lambda make=make, kind=kind, when=when: run(make(kind, when))), (culprit,))


def _assumption2_cases():
    status("g_1 = 0 everywhere", "Assumption 2", lambda: run(controller(g=(lambda x: 0.0, G2), g_lower=None)), ("g_1",))
    status("g_2 = -1 everywhere", "Assumption 2", lambda: run(controller(g=(G1, lambda x: -1.0), g_lower=None)),
           ("g_2",))
    status("g_1 negative for x_1 > 0.8", "Assumption 2",
           lambda: run(controller(g=(lambda x: -1.0 if x[0] > 0.8 else 1.0, G2), g_lower=None)), ("g_1",))
    status("g_2 = 0.05 below the design g_lower 0.1", "Assumption 2",
           lambda: run(controller(g=(G1, lambda x: 0.05), g_lower=None)), ("g_2", "g_lower"))
    status("g_1 dips to 0.01 mid-run", "Assumption 2",
           lambda: run(controller(g=(lambda x: 0.01 if x[0] > 0.8 else 1.0, G2), g_lower=None)), ("g_1",))
    refuse("design g_lower 2 above the system's bound 1", "Assumption 2",
           lambda: controller(params=PPTCParams(T=1.0, g_lower=2.0)), ("g_lower",), "2.0")
    refuse("g_lower unknown on both sides", "Assumption 2",
           lambda: controller(params=PPTCParams(T=1.0), g_lower=None), ("g_lower",), "None")
    refuse("Ref47 g_lower 5 above the system's bound", "Assumption 2",
           lambda: Ref47(example1(1, 1), Ref47Params(T=1.0, g_lower=5.0), EXAMPLE1_REFERENCE), ("g_lower",), "5.0")


def _boundary_data_cases():
    refuse("Custom rate is not the derivative", "boundary data",
           lambda: run(controller(upper=Custom(FUN_V, lambda t: 0.0, "wrong rate"))), ("constraints[0]", "rate"), "0.0")
    refuse("Custom rate with the wrong sign", "boundary data",
           lambda: run(controller(lower=Custom(FUN_V, lambda t: -FUN_R(t), "sign"))), ("constraints[0]", "rate"))
    refuse("Custom rate off by a factor 2", "boundary data",
           lambda: run(controller(lower=Custom(FUN_V, lambda t: 2 * FUN_R(t), "x2"))), ("constraints[0]", "rate"))
    refuse("Custom value negative inside the interval", "boundary data",
           lambda: run(controller(upper=Custom(lambda t: 1.0 - t, lambda t: -1.0))), ("constraints[0]", "H_1"))
    refuse("Custom value zero inside the interval", "boundary data",
           lambda: run(controller(lower=Custom(lambda t: 0.0 if t > 2 else 4.0, lambda t: 0.0))),
           ("constraints[0]", "L_1"))
    refuse("Custom dips below 0 between two 0.01 s samples", "boundary data",
           lambda: run(controller(lower=Custom(lambda t: -1.0 if abs(t - 1.505) < 0.002 else 4.0, lambda t: 0.0))),
           ("constraints[0]", "L_1"))
    refuse("Custom dips below 0 for 0.4 ms (found where the solver evaluates)", "boundary data",
           lambda: run(controller(lower=Custom(lambda t: -1.0 if abs(t - 1.5005) < 0.0002 else 4.0, lambda t: 0.0)),
                       max_step=1e-4, t_final=1.6), ("constraints[0]", "L_1"))
    refuse("reference derivative is not the derivative", "boundary data",
           lambda: run(controller(ref=FunctionReference(math.sin, math.sin))), ("reference", "derivative"))
    refuse("Constant(0)", "boundary data", lambda: Constant(0), ("c",), "0")
    refuse("Sinusoid |amp| >= offset", "boundary data", lambda: Sinusoid(1.0, 1.0), ("amp",), "1.0")
    refuse("ExpApproach base 1", "boundary data", lambda: ExpApproach(1.0, 0.5, 1.0), ("base",), "1.0")
    refuse("Hyperbolic negative amp", "boundary data", lambda: Hyperbolic(0.1, -1.0), ("amp",), "-1.0")
    refuse("Custom value not callable", "boundary data", lambda: Custom(1.0, lambda t: 0.0), ("value",), "1.0")
    refuse("Custom rate not callable", "boundary data", lambda: Custom(math.sin, "cos"), ("rate",), "'cos'")
    refuse("Custom label not a string", "boundary data", lambda: Custom(math.sin, math.cos, 3), ("label",), "3")


# --------------------------------------------------------------------------- 2. numbers of every kind
NOT_NUMBERS = [True, False, "4", None, 2 + 1j, np.complex128(1 + 1j), [1.0], {}, b"4", object(), np.array([1.0, 2.0]),
               np.bool_(True)]


def _short(v):
    return repr(v) if not type(v) is object else "<object"


def _type_cases():
    params_fields = {"T": 4.0, "eps": 1e-4, "c": 25.0, "a": 1.0, "r": 50.0, "delta": 1.0, "nu": 1.0, "g_lower": 0.5,
                     "theta0": 0.1, "m": 2, "h": 2}
    for k in params_fields:
        for v in NOT_NUMBERS:
            if k in ("c", "a", "r", "delta", "nu", "theta0") and isinstance(v, (list, np.ndarray)):
                continue  # a sequence is a per-step value there (checked below)
            if k in ("m", "h", "g_lower") and v is None:
                continue  # None is the documented default
            refuse(f"PPTCParams({k}={_short(v)})", "number types", (lambda k=k, v=v: PPTCParams(**{k: v})), (f"`{k}`",),
                   _short(v)[:12])
    for k, bad in (("T", (0, -1.0, math.inf, math.nan)), ("eps", (0, 1, 1.5, -0.1, math.nan)),
                   ("c", (0.0, -25.0, math.inf)), ("a", (0.0, -1.0, math.nan)), ("r", (0.0, -50.0)),
                   ("delta", (0.0, (1.0, -1.0))), ("nu", (0.0, math.inf)), ("g_lower", (0.0, -1.0, math.nan, math.inf)),
                   ("theta0", (math.nan, math.inf)), ("m", (0, -1, 1.5)), ("h", (0, 2.5, -2)),
                   ("c", ((),)), ("a", (("x", 1.0),)), ("fuzzy", (None, 2.0, "basis"))):
        for v in bad:
            refuse(f"PPTCParams({k}={v!r})", "parameter ranges", (lambda k=k, v=v: PPTCParams(**{k: v})), (f"`{k}`",),
                   repr(v)[:12])
    r47 = {"T": 4.0, "r": 0.5, "g_lower": 1.0, "a": 1.0, "gamma": 50.0, "c": 6.0, "theta0": 0.1}
    for k in r47:
        for v in (True, "1", 1j, math.nan, -1.0):
            kw = {"T": 4.0, k: v}
            refuse(f"Ref47Params({k}={v!r})", "number types", (lambda kw=kw: Ref47Params(**kw)), (f"`{k}`",), repr(v))
    for cls, fields in ((Constant, ("c",)), (Sinusoid, ("offset", "amp", "freq", "phase")),
                        (ExpApproach, ("offset", "amp", "base", "rate")), (Hyperbolic, ("offset", "amp", "shift"))):
        good = {"c": 1.0, "offset": 2.0, "amp": 0.5, "freq": 1.0, "phase": 0.0, "base": 2.0, "rate": 0.3, "shift": 1.0}
        for k in fields:
            for v in (True, "1", None, 1j, math.nan, math.inf, [1.0]):
                kw = {f: good[f] for f in fields}
                kw[k] = v
                refuse(f"{cls.__name__}({k}={v!r})", "number types", (lambda cls=cls, kw=kw: cls(**kw)), (f"`{k}`",),
                       repr(v))
    for v in (True, "2", None, 1j, 0.0, -2.0, math.nan, math.inf, 1e-300, 1e300, (1.0, 0.0), (1.0, 2.0)):
        refuse(f"FuzzyBasis(width={v!r})", "fuzzy basis", (lambda v=v: FuzzyBasis(width=v)), ("`width`",), repr(v))
    for v in ((), (0.0, math.nan), ("a", "b"), 3.0, "abc", (1e200, 0.0), None):
        refuse(f"FuzzyBasis(levels={v!r})", "fuzzy basis", (lambda v=v: FuzzyBasis(levels=v)), ("`levels`",), repr(v))
    refuse("FuzzyBasis.from_denominator(0)", "fuzzy basis", lambda: FuzzyBasis.from_denominator(0.0), ("`w`",), "0.0")
    refuse("FuzzyBasis.from_std(-1)", "fuzzy basis", lambda: FuzzyBasis.from_std(-1.0), ("`s`",), "-1.0")
    for v in (0.0, -1.0, math.nan):
        refuse(f"basis(widths={v!r})", "fuzzy basis", (lambda v=v: pptc.basis(np.zeros(2), np.zeros((3, 2)), v)),
               ("`widths`",), repr(v))
    refuse("basis centres of the wrong width", "fuzzy basis", lambda: pptc.basis(np.zeros(2), np.zeros((3, 4)), 1.0),
           ("`Z`",), "(2,)")
    refuse("basis_norm2 with a string Z", "fuzzy basis", lambda: pptc.basis_norm2(["a", "b"], np.zeros((3, 2)), 1.0),
           ("`Z`",), "'a'")


def _system_cases():
    f, g = (F1, F2), (G1, G2)
    refuse("bare callable for f", "systems", lambda: HighOrderSystem(f=lambda x: 0.0, g=(G1,), p=(1,)), ("`f`",),
           "single callable")
    refuse("bare callable for g", "systems", lambda: HighOrderSystem(f=(F1,), g=lambda x: 1.0, p=(1,)), ("`g`",),
           "single callable")
    refuse("bare number for p", "systems", lambda: HighOrderSystem(f=(F1,), g=(G1,), p=1), ("`p`",), "p=1")
    refuse("f as a string", "systems", lambda: HighOrderSystem(f="f1", g=(G1,), p=(1,)), ("`f`",), "'f1'")
    refuse("f of the wrong length", "systems", lambda: HighOrderSystem(f=(F1,), g=g, p=(1, 3)), ("`f`",), "1, 2, 2")
    refuse("f entry not callable", "systems", lambda: HighOrderSystem(f=(F1, 2.0), g=g, p=(1, 3)), ("`f[1]`",), "2.0")
    refuse("g entry None", "systems", lambda: HighOrderSystem(f=f, g=(G1, None), p=(1, 3)), ("`g[1]`",), "None")
    for v in (True, 2, 0.5, "4/3", "abc", 1j, None, -1, math.nan, 2.5, np.float64(2.0)):
        refuse(f"p = {v!r}", "systems", (lambda v=v: HighOrderSystem(f=f, g=g, p=(1, v))), ("`p[1]`",), repr(v))
    for v in (-1.0, 0.0, math.nan, math.inf, True, "1", 1j):
        refuse(f"system g_lower = {v!r}", "systems", (lambda v=v: HighOrderSystem(f=f, g=g, p=(1, 3), g_lower=v)),
               ("`g_lower`",), repr(v))
    refuse("system name not a string", "systems", lambda: HighOrderSystem(f=f, g=g, p=(1, 3), name=3), ("`name`",), "3")
    status("f_1 takes no argument", "systems",
           lambda: run(PPTC(HighOrderSystem(f=(lambda: 0.0, F2), g=g, p=(1, 3), g_lower=1.0), PPTCParams(g_lower=0.1),
                            None, EXAMPLE1_REFERENCE)), ("f_1",))


def _reference_cases():
    for kw, names, value in (
            (dict(amps=(1.0,), freqs=(1.0, 2.0)), ("`amps`",), "(1.0,)"),
            (dict(amps=(), freqs=()), ("`amps`",), "()"),
            (dict(amps=("a",), freqs=(1.0,)), ("`amps`",), "'a'"),
            (dict(amps=(1.0,), freqs=(math.nan,)), ("`freqs`",), "nan"),
            (dict(amps=(1.0,), freqs=(1.0,), offset="0.5"), ("`offset`",), "'0.5'"),
            (dict(amps=(1.0,), freqs=(1.0,), offset=math.inf), ("`offset`",), "inf"),
            (dict(amps=(1.0,), freqs=(1.0,), phases=(0.0, 1.0)), ("`phases`",), "(0.0, 1.0)"),
            (dict(amps=(1.0,), freqs=(1.0,), phases=(math.nan,)), ("`phases`",), "nan"),
            (dict(amps=(1.0,), freqs=(1.0,), breaks=(2.0, 1.0)), ("`breaks`",), "(2.0, 1.0)"),
            (dict(amps=1.0, freqs=1.0), ("`amps`",), "1.0"),
            (dict(amps=(True,), freqs=(1.0,)), ("`amps`",), "True")):
        refuse(f"SumOfSines({kw})", "references", (lambda kw=kw: SumOfSines(**kw)), names, value)
    refuse("FunctionReference(value=3)", "references", lambda: FunctionReference(3.0, math.cos), ("`value`",), "3.0")
    refuse("FunctionReference(derivative=None)", "references", lambda: FunctionReference(math.sin, None),
           ("`derivative`",), "None")
    refuse("PiecewiseReference piece not callable", "references",
           lambda: PiecewiseReference((EXAMPLE1_REFERENCE, 2.0), (1.0,)), ("`pieces[1]`",), "2.0")
    refuse("PiecewiseReference pieces/breaks mismatch", "references",
           lambda: PiecewiseReference((EXAMPLE1_REFERENCE,), (1.0,)), ("`pieces`",), "(1.0,)")
    refuse("PiecewiseReference decreasing breaks", "references",
           lambda: PiecewiseReference((EXAMPLE1_REFERENCE,) * 3, (2.0, 1.0)), ("`breaks`",), "(2.0, 1.0)")
    refuse("reference not callable", "references", lambda: controller(ref=0.5), ("`reference`",), "0.5")
    refuse("reference missing", "references", lambda: PPTC(system(), PPTCParams(g_lower=0.1), None, None),
           ("`reference`",), None)
    status("reference returns a float, not a pair", "references", lambda: run(controller(ref=lambda t: math.sin(t))),
           ("reference y_d",))
    status("reference returns a triple", "references", lambda: run(controller(ref=lambda t: (0.0, 0.0, 0.0))),
           ("reference y_d",))


def _constraint_cases():
    L0 = Constant(1.0)
    for ivs, names, value in ((((5, 6), (2, 3)), ("`intervals`",), "(2, 3)"), (((2, 5), (4, 6)), ("`intervals`",), "(4, 6)"),
                              (((3, 2),), ("`intervals[0]`",), "(3, 2)"), (((-1, 2),), ("`intervals[0]`",), "(-1, 2)"),
                              (((math.nan, 2),), ("`intervals[0]`",), "(nan, 2)"),
                              (((1, 2, 3),), ("`intervals[0]`",), "(1, 2, 3)"),
                              (((0, math.inf), (5, 6)), ("`intervals",), "(5, 6)"),
                              ((("a", 2),), ("`intervals[0]`",), "('a', 2)"), ((5,), ("`intervals[0]`",), "5"),
                              ("abc", ("`intervals`",), "'abc'"), (3.0, ("`intervals`",), "3.0")):
        refuse(f"StateConstraint(intervals={ivs!r})", "constraints", (lambda ivs=ivs: StateConstraint(L0, L0, ivs)), names,
               value)
        refuse(f"stretch(intervals={ivs!r})", "public functions", (lambda ivs=ivs: F.stretch(1.0, ivs)), names, value)
    for v in (0.0, -0.01, math.nan, (0.01, 0.02, 0.03, 0.04), "0.01", True):
        refuse(f"StateConstraint(sigma={v!r})", "constraints",
               (lambda v=v: StateConstraint(L0, L0, ((1, 2),), sigma=v)), ("`sigma`",), repr(v))
    for v in (0, -2, 1.5, True, "2", math.inf):
        refuse(f"StateConstraint(q={v!r})", "constraints", (lambda v=v: StateConstraint(L0, L0, ((1, 2),), q=v)),
               ("`q`",), repr(v))
    refuse("StateConstraint lower not a Boundary", "constraints", lambda: StateConstraint(1.0, L0, ((1, 2),)),
           ("`lower`",), "1.0")
    refuse("StateConstraint upper a lambda", "constraints", lambda: StateConstraint(L0, lambda t: 1.0, ((1, 2),)),
           ("`upper`",), "lambda")
    refuse("constraint without lower", "constraints", lambda: StateConstraint(None, L0, ((1, 2),)), ("`lower`",), None)
    for v in (0, -1.0, math.inf, math.nan, "1", True):
        refuse(f"deferred(t0={v!r})", "constraints", (lambda v=v: deferred(L0, L0, v)), ("`t0`",), repr(v))
    for v in (-1.0, math.inf, "2"):
        refuse(f"funnel(t0={v!r})", "constraints", (lambda v=v: funnel(L0, L0, v)), ("`t0`",), repr(v))
    refuse("S of a constraint with q unresolved", "constraints", lambda: intermittent(L0, L0, [(1, 2)]).S(1.5),
           ("q=None",), None)
    refuse("one StateConstraint instead of a list", "constraints",
           lambda: PPTC(system(), PPTCParams(g_lower=0.1), full_state(L0, L0), EXAMPLE1_REFERENCE),
           ("`constraints`",), "single StateConstraint")
    refuse("three constraints for n = 2", "constraints",
           lambda: PPTC(system(), PPTCParams(g_lower=0.1), [unconstrained()] * 3, EXAMPLE1_REFERENCE),
           ("`constraints`",), "3")
    refuse("a string among the constraints", "constraints",
           lambda: PPTC(system(), PPTCParams(g_lower=0.1), [unconstrained(), "none"], EXAMPLE1_REFERENCE),
           ("`constraints[1]`",), "'none'")
    refuse("PPTC(system=None)", "controllers", lambda: PPTC(None, PPTCParams(), None, EXAMPLE1_REFERENCE),
           ("`system`",), "None")
    refuse("PPTC(params=dict)", "controllers", lambda: PPTC(system(), {"T": 4.0}, None, EXAMPLE1_REFERENCE),
           ("`params`",), "{'T': 4.0}")
    refuse("PPTC m = 1 for n = 2", "controllers", lambda: PPTC(system(), PPTCParams(m=1, g_lower=0.1), None,
                                                                EXAMPLE1_REFERENCE), ("`m`",), "m=1")
    refuse("PPTC c with 3 entries for n = 2", "controllers",
           lambda: PPTC(system(), PPTCParams(c=(1.0, 2.0, 3.0), g_lower=0.1), None, EXAMPLE1_REFERENCE), ("`c`",),
           "(1.0, 2.0, 3.0)")
    refuse("Ref20 with constraints=None as a string", "controllers",
           lambda: Ref20(system(), PPTCParams(g_lower=0.1), "none", EXAMPLE1_REFERENCE), ("`constraints`",), "'none'")
    refuse("Ref47 on p = (1, 3)", "controllers", lambda: Ref47(example1(), Ref47Params(T=4.0), EXAMPLE1_REFERENCE),
           ("p_2",), "3")
    refuse("Ref47 system None", "controllers", lambda: Ref47(None, Ref47Params(T=4.0), EXAMPLE1_REFERENCE),
           ("`system`",), "None")
    refuse("Ref47 reference not callable", "controllers", lambda: Ref47(example1(1, 1), Ref47Params(T=4.0), 1.0),
           ("`reference`",), "1.0")


def _function_cases():
    for fn in (F.kappa, F.kappa_dot, F.kappa_log_rate):
        for T, eps, h, names, value in ((0.0, 1e-4, 2, ("`T`",), "0.0"), (-4.0, 1e-4, 2, ("`T`",), "-4.0"),
                                        (math.nan, 1e-4, 2, ("`T`",), "nan"), (True, 1e-4, 2, ("`T`",), "True"),
                                        (4.0, 0.0, 2, ("`eps`",), "0.0"), (4.0, 1.0, 2, ("`eps`",), "1.0"),
                                        (4.0, "1e-4", 2, ("`eps`",), "'1e-4'"), (4.0, 1e-4, 0, ("`h`",), "0"),
                                        (4.0, 1e-4, 1.5, ("`h`",), "1.5"), (4.0, 1e-4, True, ("`h`",), "True")):
            refuse(f"{fn.__name__}(T={T!r}, eps={eps!r}, h={h!r})", "public functions",
                   (lambda fn=fn, T=T, eps=eps, h=h: fn(1.0, T, eps, h)), names, value)
        refuse(f"{fn.__name__}(t='a')", "public functions", (lambda fn=fn: fn("a", 4.0, 1e-4)), ("`t`",), "'a'")
    for sig, q, names, value in ((0.0, 2, ("`sigma`",), "0.0"), (-1.0, 2, ("`sigma`",), "-1.0"),
                                 ((0.1, 0.1, 0.1, 0.1), 2, ("`sigma`",), "(0.1, 0.1, 0.1, 0.1)"),
                                 (0.01, 0, ("`q`",), "0"), (0.01, True, ("`q`",), "True"), (0.01, 2.5, ("`q`",), "2.5")):
        refuse(f"stretch(sigma={sig!r}, q={q!r})", "public functions",
               (lambda sig=sig, q=q: F.stretch(1.0, [(2.0, 3.0)], sig, q)), names, value)
    refuse("stretch(derivative='yes')", "public functions", lambda: F.stretch(1.0, [(2.0, 3.0)], derivative="yes"),
           ("`derivative`",), "'yes'")
    for fn, args in ((F.nmf, (0.5,)), (F.nmf_product, (0.5,)), (F.nmf_inverse, (0.5,))):
        for S, L, H, m, names, value in ((-1.0, 1.0, 1.0, 2, ("`S`",), "-1.0"), (1.5, 1.0, 1.0, 2, ("`S`",), "1.5"),
                                         (math.nan, 1.0, 1.0, 2, ("`S`",), "nan"), (1.0, 0.0, 1.0, 2, ("`L`",), "0.0"),
                                         (1.0, 1.0, -1.0, 2, ("`H`",), "-1.0"), (1.0, math.nan, 1.0, 2, ("`L`",), "nan"),
                                         (1.0, 1.0, 1.0, 0, ("`m`",), "0"), (1.0, 1.0, 1.0, 1.5, ("`m`",), "1.5"),
                                         (1.0, "1", 1.0, 2, ("`L`",), "'1'")):
            refuse(f"{fn.__name__}(S={S!r}, L={L!r}, H={H!r}, m={m!r})", "public functions",
                   (lambda fn=fn, a=args, S=S, L=L, H=H, m=m: fn(*a, S, L, H, m)), names, value)
    refuse("nmf_inverse(chi=nan)", "public functions", lambda: F.nmf_inverse(math.nan, 1.0, 1.0, 1.0), ("`chi`",), "nan")
    refuse("nmf_inverse(tol=0)", "public functions", lambda: F.nmf_inverse(0.5, 1.0, 1.0, 1.0, tol=0.0), ("`tol`",), "0.0")
    refuse("nmf_inverse(maxiter=0)", "public functions", lambda: F.nmf_inverse(0.5, 1.0, 1.0, 1.0, maxiter=0),
           ("`maxiter`",), "0")
    refuse("nmf_mu_upsilon(Sdot=nan)", "public functions",
           lambda: F.nmf_mu_upsilon(0.5, 1.0, math.nan, 1.0, 0.0, 1.0, 0.0), ("`Sdot`",), "nan")
    for v in (True, 2, "4/3", 0.5, None, 1j, np.float32(2.0)):
        refuse(f"odd_exponent({v!r})", "public functions", (lambda v=v: F.odd_exponent(v)), ("`p`",), repr(v))
    refuse("spow(p=nan)", "public functions", lambda: F.spow(2.0, math.nan), ("`p`",), "nan")
    refuse("Psi(a=0)", "public functions", lambda: F.Psi(0.1, 0.5, 0.0), ("`a`",), "0.0")
    refuse("phi(p_i=0.5)", "public functions", lambda: F.phi(1.0, 3.0, 0.5, 1.0), ("`p_i`",), "0.5")
    refuse("phi(delta=-1)", "public functions", lambda: F.phi(1.0, 3.0, 1.0, -1.0), ("`delta`",), "-1.0")
    refuse("gain_Lambda(G_lower=0)", "public functions", lambda: F.gain_Lambda(1.0, 1.0, 2.0, 1.0, 0.0, 1.0),
           ("`G_lower`",), "0.0")
    refuse("adaptive_rate(a=-1)", "public functions", lambda: F.adaptive_rate(0.1, 0.5, 0.1, 25.0, 50.0, -1.0, 2.0),
           ("`a`",), "-1.0")
    refuse("xi_lemma3(0.5)", "public functions", lambda: F.xi_lemma3(0.5), ("`p_i`",), "0.5")
    refuse("lemma4_sigma(nu=0)", "public functions", lambda: pptc.lemma4_sigma(3.0, 3.0, 0.0), ("`nu_i`",), "0.0")
    refuse("lemma4_sigma(p_i > p)", "public functions", lambda: pptc.lemma4_sigma(5.0, 3.0, 1.0), ("`p_i`",), "5.0")
    refuse("compute_metrics(None)", "public functions", lambda: pptc.compute_metrics(None), ("`result`",), "None")
    refuse("compute_metrics(tol=-1)", "public functions", lambda: pptc.compute_metrics(_OK_RESULT(), tol=-1.0),
           ("`tol`",), "-1.0")
    refuse("check_initial_state(x0 with a string)", "public functions",
           lambda: pptc.check_initial_state(controller(), ("a", 0.0)), ("`x0`",), "'a'")
    from pptc.sim.simulate import sample_grid
    for kw, names, value in ((dict(t_final=1e12), ("`t_final`",), "1000000000000.0"), (dict(t_final=-1.0), ("`t_final`",), "-1.0"),
                             (dict(t_final=1.0, dense_levels=400), ("`dense_levels`",), "400"),
                             (dict(t_final=1.0, dt=0.0), ("`dt`",), "0.0")):
        refuse(f"sample_grid({kw})", "public functions", (lambda kw=kw: sample_grid(**kw)), names, value)
    from pptc.paper.feasibility import check_run
    refuse("check_run(None)", "public functions", lambda: check_run(None), ("`run`",), "None")
    from pptc.studies.paramstudy import sweep
    from pptc.paper.scenarios import RUNS
    refuse("sensitivity.sweep(parameter='nosuch')", "public functions",
           lambda: sweep(RUNS["fig3-variant"], "nosuch", [1.0]), ("`parameter`",), "'nosuch'")


_CACHE = {}


def _OK_RESULT():
    if "ok" not in _CACHE:
        _CACHE["ok"] = run(t_final=0.5)
    return _CACHE["ok"]


# --------------------------------------------------------------------------- 3. simulate's options and x0
def _simulate_option_cases():
    opts = {
        "t_final": (0.0, -1.0, math.inf, math.nan, 1e12, "3", True, None, 1j),
        "dt": (0.0, -0.01, 0.02, math.nan, "0.01", True),
        "method": ("RK99", "radau", 3, None, ""),
        "rtol": (0.0, -1e-6, math.nan, math.inf, 1.0, "1e-6", True),
        "atol": (0.0, -1e-8, math.nan, math.inf, "1e-8"),
        "boundary_tol": (-1e-9, 1.0, math.nan, "0"),
        "max_step": (0.0, -1.0, math.nan, "inf"),
        "near_boundary": (0.0, 1.0, -0.1, math.nan),
        "escape_limit": (-1.0, 0.0, math.nan, math.inf, "1e6"),
        "max_nfev": (0, -5, 1.5, True, math.inf, "100"),
        "stall_nfev": (0, -1, 2.5, None),
        "dense_levels": (-1, 400, 9, 1.5, True, "4"),
    }
    for k, vals in opts.items():
        for v in vals:
            kw = {"t_final": T_RUN}
            kw[k] = v
            refuse(f"simulate({k}={v!r})", "simulate options",
                   (lambda kw=kw: simulate(controller(), X0, **kw)), (f"`{k}`",), repr(v)[:10])
    refuse("simulate(controller=None)", "simulate options", lambda: simulate(None, X0, 1.0), ("`controller`",), "None")
    refuse("simulate(controller=a system)", "simulate options", lambda: simulate(system(), X0, 1.0),
           ("`controller`",), "HighOrderSystem")
    for x0, value in ((("0.5", 0.0), "'0.5'"), ((None, 0.0), "None"), ((0.5,), "[0.5]"), ((0.5, 0.0, 1.0), "[0.5, 0.0, 1.0]"),
                      ((math.nan, 0.0), "nan"), ((0.0, math.inf), "inf"), ((True, 0.0), "True"), ((1j, 0.0), "1j"),
                      ("05", "'05'"), (None, "None"), (((0.5,), (0.0,), (1.0,)), "[0.5, 0.0, 1.0]"),
                      ((1e300, 0.0), "1e+300"), ((2e6, 0.0), "2000000.0"), (({}, 0.0), "{}")):
        refuse(f"simulate(x0={x0!r})", "x0", (lambda x0=x0: simulate(controller(), x0, 1.0)), ("`x0`",), value)


# --------------------------------------------------------------------------- 4. extremes: a status, never a crash
def _extreme_cases():
    fr = lambda: FuzzyBasis()  # noqa: E731
    status("a_i = 1e-300 (Psi overflows)", "numerical extremes",
           lambda: run(controller(params=PPTCParams(T=1.0, g_lower=0.1, a=1e-300))), ("`a`",))
    status("theta0 = 1e300", "numerical extremes",
           lambda: run(controller(params=PPTCParams(T=1.0, g_lower=0.1, theta0=1e300))), ("`theta0`",))
    status("c = 1e300", "numerical extremes",
           lambda: run(controller(params=PPTCParams(T=1.0, g_lower=0.1, c=1e300))), ("`c`",))
    for name, kw in (("eps = 1e-300", dict(eps=1e-300)), ("T = 1e-9", dict(T=1e-9)), ("r = 1e300", dict(r=1e300)),
                     ("g_lower = 1e-300", dict(g_lower=1e-300)), ("nu = 1e-300", dict(nu=1e-300)),
                     ("fuzzy width 1e-150", dict(fuzzy=FuzzyBasis(width=1e-150)))):
        p = dict(T=1.0, g_lower=0.1)
        p.update(kw)
        # (smaller budgets than the defaults: a failing solve then ends in a second, with the same status)
        CASES.append(Case(f"{name}: a status or ok, finite", "numerical extremes",
                          (lambda p=p: run(PPTC(system(), PPTCParams(**p), None, EXAMPLE1_REFERENCE), (0.5, 0.0), 1.0,
                                           max_nfev=100_000, stall_nfev=5_000)), "any", ()))
    CASES.append(Case("x0 = 1e4 unconstrained: a status or ok, finite", "numerical extremes",
                      lambda: run(PPTC(system(), PPTCParams(g_lower=0.1), None, EXAMPLE1_REFERENCE), (1e4, 0.0), 0.5),
                      "any", ()))
    CASES.append(Case("x0 = -1e5 unconstrained (f_1 overflows)", "numerical extremes",
                      lambda: run(PPTC(system(), PPTCParams(g_lower=0.1), None, EXAMPLE1_REFERENCE), (-1e5, 0.0), 1.0),
                      "any", ()))
    status("f_1 = exp(50 x_1), 7e10 at x0: the solver cannot step", "numerical extremes",
           lambda: run(PPTC(system(f=(lambda x: math.exp(x[0] * 50), F2)), PPTCParams(g_lower=0.1), None,
                            EXAMPLE1_REFERENCE), (0.5, 0.0), 3.0, stall_nfev=5_000), ("f_1 = 7.2e+10",))
    status("delta_i = 1e-300 (phi overflows)", "numerical extremes",
           lambda: run(controller(params=PPTCParams(T=1.0, g_lower=0.1, delta=1e-300))), ("`delta`",))
    status("escape_limit = 1 below the trajectory", "numerical extremes",
           lambda: run(PPTC(system(), PPTCParams(g_lower=0.1), None, EXAMPLE1_REFERENCE), (0.5, 0.0), 3.0,
                       escape_limit=1.0), ("escape_limit",))
    status("max_nfev = 10", "numerical extremes", lambda: run(max_nfev=10), ("max_nfev",))
    status("stall_nfev = 1", "numerical extremes", lambda: run(stall_nfev=1), ("stalled",))
    del fr


# --------------------------------------------------------------------------- 5. interop
def _interop_cases():
    from pptc.sim.interop import closed_loop_iosys, simulate_iosys
    status("simulate_iosys: f_2 turns NaN", "interop",
           lambda: simulate_iosys(controller(f=(F1, lambda x: math.nan if x[0] > 0.8 else F2(x))), X0, 5.0,
                                  max_nfev=20_000), ("f_2",))
    status("simulate_iosys: loop that reaches its boundary (fig3)", "interop",
           lambda: _iosys_run("fig3", 40_000), ("boundary", "max_nfev"))
    status("simulate_iosys: budget of 100 evaluations", "interop",
           lambda: simulate_iosys(controller(), X0, 5.0, max_nfev=100), ("max_nfev",))
    status("simulate_iosys: reference raises mid-run", "interop",
           lambda: simulate_iosys(controller(ref=FunctionReference(time_fault(_ref_value, KeyError("k"), "mid"),
                                                                   _ref_rate)), X0, 3.0, max_nfev=20_000),
           ("reference y_d",))
    for kw, names, value in ((dict(method="RK99"), ("`method`",), "'RK99'"), (dict(rtol=-1.0), ("`rtol`",), "-1.0"),
                             (dict(max_nfev=0), ("`max_nfev`",), "0"), (dict(near_boundary=2.0), ("`near_boundary`",), "2.0"),
                             (dict(t_eval=[0, 1]), ("`t_eval`",), "[0, 1]"), (dict(dt=-1.0), ("`dt`",), "-1.0")):
        refuse(f"simulate_iosys({kw})", "interop", (lambda kw=kw: simulate_iosys(controller(), X0, 1.0, **kw)), names, value)
    refuse("simulate_iosys(x0 with None)", "interop", lambda: simulate_iosys(controller(), (None, 0.0), 1.0),
           ("`x0`",), "None")
    CASES.append(Case("closed_loop_iosys(object())", "interop", lambda: closed_loop_iosys(object()), "refuse-type",
                      ("`controller`",), "object"))


def _iosys_run(name, budget):
    from pptc.sim.interop import simulate_iosys
    from pptc.paper.scenarios import RUNS
    r = RUNS[name]
    return simulate_iosys(r.build(), r.x0, r.t_final, max_nfev=budget)


# --------------------------------------------------------------------------- 6. valid but unusual: accepted
def _accept_cases():
    for v in (np.int64(4), np.float32(4.0), np.float64(4.0), Fraction(4), Decimal("4"), 4, np.array(4.0)):
        accept(f"PPTCParams(T={v!r})", "accepted types", (lambda v=v: PPTCParams(T=v, g_lower=0.5)))
    for v in (np.int64(3), Fraction(3), "3", "5/3", 3.0, Decimal("3"), np.float64(3.0)):
        accept(f"p_2 = {v!r}", "accepted types", (lambda v=v: HighOrderSystem(f=(F1, F2), g=(G1, G2), p=(1, v))))
    accept("x0 as an int array", "accepted types", lambda: run(x0=np.array([0, 0]), t_final=0.5))
    accept("x0 with Fractions and NumPy scalars", "accepted types",
           lambda: run(x0=[Fraction(1, 2), np.float32(0.0)], t_final=0.5))
    accept("t_final as np.int64", "accepted types", lambda: run(t_final=np.int64(1)))
    accept("Constant(np.float32(1.5))", "accepted types", lambda: Constant(np.float32(1.5)))
    accept("Sinusoid of Fractions", "accepted types", lambda: Sinusoid(Fraction(2), Fraction(1, 2)))
    accept("FuzzyBasis per-rule widths", "accepted types", lambda: FuzzyBasis(width=(1.0, 2.0, 3.0, 2.0, 2.0, 1.0, 4.0)))
    accept("FuzzyBasis.from_denominator(4.0)", "accepted types", lambda: FuzzyBasis.from_denominator(4.0))
    accept("FuzzyBasis levels as an array", "accepted types", lambda: FuzzyBasis(levels=np.linspace(-2, 2, 5)))
    accept("SumOfSines with an offset and phases", "accepted types",
           lambda: run(controller(ref=SumOfSines((0.3,), (1.0,), offset=0.5, phases=(0.2,))), t_final=1.0))
    accept("FunctionReference, right derivative", "accepted types",
           lambda: run(controller(ref=FunctionReference(lambda t: 0.5 + 0.3 * math.sin(t),
                                                         lambda t: 0.3 * math.cos(t))), t_final=1.0))
    accept("sigma as np.float32", "accepted types", lambda: intermittent(Constant(1.0), Constant(1.0), [(1, 2)],
                                                                         np.float32(0.02)))
    accept("intervals with NumPy ints and None end", "accepted types",
           lambda: StateConstraint(Constant(1.0), Constant(1.0), ((np.int64(1), np.int64(2)), (3, None))))
    accept("order-4 plant, presets without q (q = 4)", "accepted types", _order4)
    accept("kappa with np.float32 T", "accepted types", lambda: F.kappa(np.linspace(0, 5, 11), np.float32(4.0), 1e-4))
    accept("stretch with Fraction sigma", "accepted types", lambda: F.stretch(1.0, [(2, 3)], Fraction(1, 100)))
    accept("method RK45", "accepted types", lambda: run(method="RK45", t_final=0.5))
    accept("dense_levels = 0", "accepted types", lambda: run(dense_levels=0, t_final=0.5))
    accept("Ref47 with g_lower None (system's bound)", "accepted types",
           lambda: Ref47(example1(1, 1), Ref47Params(T=4.0), EXAMPLE1_REFERENCE))
    accept("Example 2 with its default g_lower (system's 1)", "accepted types",
           lambda: PPTC(example2(), PPTCParams(T=3.0), None, pptc.EXAMPLE2_REFERENCE))


def _order4():
    plant = HighOrderSystem(f=(lambda x: 0.0,) * 4, g=(lambda x: 1.0,) * 4, p=(1, 1, 1, 1), g_lower=1.0)
    fun = Hyperbolic(0.5, 2.0)
    ctrl = PPTC(plant, PPTCParams(T=2.0), [funnel(fun, fun)] + [unconstrained()] * 3, SumOfSines((0.5,), (1.0,)))
    q = ctrl.constraints[0].q
    if q != 4:
        raise AssertionError(f"q resolved to {q}, not 4")
    return q


# --------------------------------------------------------------------------- classification
def _names_in(msg, names):
    return any(n in msg for n in names) if names else True


def _result_finite(res) -> str | None:
    for key in FINITE_SIGNALS:
        a = np.asarray(getattr(res, key), dtype=float)
        if not np.all(np.isfinite(a)):
            return f"ok result with a non-finite {key}"
    m = res.metrics()
    for k, v in m.items():
        if isinstance(v, float) and not math.isfinite(v):
            return f"ok result with a non-finite metric {k}"
    return None


def classify(case: Case) -> tuple[str, str]:
    try:
        out = case.fn()
    except ValueError as exc:
        msg = str(exc)
        if case.expect == "accept":
            return "wrongly refused", msg
        ok = _names_in(msg, case.names) and (case.value is None or case.value in msg)
        if case.expect in ("refuse", "refuse-type"):
            return ("refused clearly" if ok else "unclear"), msg
        return ("refused clearly" if ok and case.names else "unclear"), msg
    except TypeError as exc:
        msg = str(exc)
        ok = case.expect == "refuse-type" and _names_in(msg, case.names) and (case.value is None or case.value in msg)
        return ("refused clearly" if ok else "unclear"), f"TypeError: {msg}"
    except RuntimeError as exc:
        msg = str(exc)
        if case.expect == "status" and msg.startswith("simulate_iosys:") and _names_in(msg, case.names):
            return "clear status", msg
        return "unclear", f"{type(exc).__name__}: {msg}"
    except Exception as exc:  # noqa: BLE001 - any other exception is what the probe looks for
        return "unclear", f"{type(exc).__name__}: {exc} | " + traceback.format_exc(limit=-2).replace("\n", " ")[-300:]
    if isinstance(out, SimulationResult):
        if out.status == "ok":
            bad = _result_finite(out)
            if bad:
                return "silent", bad
            if case.expect == "status" and out.warnings and _names_in(" ".join(out.warnings), case.names):
                return "clear status", "ok with warning: " + out.warnings[0]
            if case.expect in ("accept", "any"):
                return "accepted", out.verdict()
            return "silent", f"ok: {out.verdict()}"
        if not out.message:
            return "unclear", f"status {out.status} without a message"
        if case.expect in ("status", "any", "accept"):
            if _names_in(out.message, case.names):
                return ("clear status" if case.expect != "accept" else "wrongly refused"), f"{out.status}: {out.message}"
            return "unclear", f"{out.status}: {out.message}"
        return "silent", f"a {out.status} result where a refusal was due: {out.message}"
    if case.expect in ("accept", "any"):
        return "accepted", repr(out)[:120]
    return "silent", f"returned {repr(out)[:120]}"


class _Timeout(BaseException):
    """Raised by the alarm in a worker: a BaseException, so that no ``except Exception`` swallows it."""


def _on_alarm(signum, frame):
    raise _Timeout()


def _worker(cases, tasks, conn, timeout):
    """Run cases from ``tasks`` one after the other, each under an alarm of ``timeout`` seconds."""
    signal.signal(signal.SIGALRM, _on_alarm)
    while True:
        k = tasks.get()
        if k is None:
            break
        conn.send(("start", k, None))
        signal.setitimer(signal.ITIMER_REAL, timeout)
        try:
            res = classify(cases[k])
        except _Timeout:
            res = ("hang", f"no answer within {timeout:g} s")
        except BaseException as exc:  # noqa: BLE001
            res = ("unclear", f"probe worker: {exc!r}")
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        conn.send(("done", k, res))
    conn.close()


def run_cases(cases, jobs: int, timeout: float, verbose: bool):
    """Each case under a time limit, in ``jobs`` forked workers. A worker that does not answer
    within the limit plus 15 s (a hang the alarm cannot interrupt) is killed and replaced."""
    ctx = mp.get_context("fork")
    tasks = ctx.Queue()
    for k in range(len(cases)):
        tasks.put(k)
    results = [None] * len(cases)
    workers = []

    def spawn():
        rd, wr = ctx.Pipe(duplex=False)
        p = ctx.Process(target=_worker, args=(cases, tasks, wr, timeout), daemon=True)
        p.start()
        wr.close()
        workers.append({"p": p, "rd": rd, "k": None, "since": time.time()})

    for _ in range(jobs):
        spawn()
    t0 = time.time()
    while any(r is None for r in results):
        time.sleep(0.005)
        for w in list(workers):
            while w["rd"].poll():
                try:
                    what, k, res = w["rd"].recv()
                except EOFError:
                    break
                if what == "start":
                    w["k"], w["since"] = k, time.time()
                else:
                    results[k], w["k"] = res, None
                    if verbose:
                        print(f"[{time.time() - t0:6.1f} s] {res[0]:16s} {cases[k].name}", flush=True)
            stuck = w["k"] is not None and time.time() - w["since"] > timeout + 15.0
            if stuck or (not w["p"].is_alive() and w["k"] is not None):
                if w["p"].is_alive():
                    w["p"].kill()
                w["p"].join(1.0)
                results[w["k"]] = ("hang", f"no answer within {timeout:g} s (worker killed)") if stuck else (
                    "unclear", f"the probe worker died (exit code {w['p'].exitcode})")
                workers.remove(w)
                spawn()
    for _ in workers:
        tasks.put(None)
    for w in workers:
        w["p"].join(2.0)
        if w["p"].is_alive():
            w["p"].kill()
    return results


def build_cases(fast: bool = False):
    CASES.clear()
    _fault_cases(fast)
    _assumption2_cases()
    _boundary_data_cases()
    _type_cases()
    _system_cases()
    _reference_cases()
    _constraint_cases()
    _function_cases()
    _simulate_option_cases()
    _extreme_cases()
    _interop_cases()
    _accept_cases()
    return list(CASES)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fast", action="store_true", help="every third fault-injection run only")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--timeout", type=float, default=TIMEOUT, help="seconds per case (default 30)")
    ap.add_argument("--verbose", action="store_true", help="a line per case as it finishes")
    ap.add_argument("--only", default=None, help="only the cases whose name or group contains this text")
    args = ap.parse_args(argv)
    cases = build_cases(args.fast)
    if args.only:
        cases = [c for c in cases if args.only in c.name or args.only in c.group]
    t0 = time.time()
    results = run_cases(cases, max(1, args.jobs), args.timeout, args.verbose)
    counts = Counter(r[0] for r in results)
    for cls in CLASSES:
        rows = [(c, r) for c, r in zip(cases, results) if r[0] == cls]
        if not rows:
            continue
        print(f"\n== {cls} ({len(rows)})")
        for c, r in rows:
            detail = r[1].replace("\n", " ")
            print(f"  [{c.group}] {c.name}: {detail[:160] if cls not in BAD else detail[:600]}")
    print(f"\n{len(cases)} cases in {time.time() - t0:.1f} s: "
          + ", ".join(f"{cls} {counts.get(cls, 0)}" for cls in CLASSES))
    return 1 if any(counts.get(cls, 0) for cls in BAD) else 0


if __name__ == "__main__":
    sys.exit(main())
