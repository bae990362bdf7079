"""One home for building a changed run: :func:`variant` and the one boundary scaler :func:`scale_boundary`.

Every study that varies a run goes through here: the parameter studies and the sensitivity plan
(:mod:`pptc.studies.paramstudy`), each point of a sweep (:meth:`pptc.studies.sweeps.SweepSpec.point_run`)
and the what-if widget (:func:`pptc.present.widgets.build_run`). A module of its own because
:mod:`~pptc.studies.paramstudy` imports :mod:`~pptc.studies.sweeps` (its rule for worker processes), so
the builder the sweeps use must sit below both.

Imports core/ and paper/ only (tests/test_layers.py checks it).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..core.constraints import Constant, Custom, ExpApproach, Hyperbolic, Sinusoid, unconstrained
from ..core.functions import real
from ..core.fuzzy import FuzzyBasis
from ..paper.scenarios import Run

__all__ = ["PARAM_KEYS", "OTHER_KEYS", "variant", "scale_boundary", "show"]

PARAM_KEYS = ("T", "eps", "c", "a", "r", "delta", "nu", "m", "g_lower", "theta0", "h")
OTHER_KEYS = ("free", "sigma", "fuzzy_width", "fuzzy_rules", "bound_scale", "x0", "t_final", "controller",
              "ref47_c")


def scale_boundary(b, k: float):
    """Boundary ``b`` times ``k > 0``: the same kind with scaled offset and amplitude when it is one of
    pptc's own kinds (Constant, Sinusoid, ExpApproach, Hyperbolic), a :class:`Custom` otherwise.

    ``b`` itself for ``k = 1`` or ``b = None`` (a state without boundaries).
    """
    k = real(k, "k")
    if not (math.isfinite(k) and k > 0):
        raise ValueError(f"a boundary scale must be positive and finite; got k={k!r}.")
    if b is None or k == 1.0:
        return b
    kind = type(b)
    if kind is Constant:
        return Constant(k * b.c)
    if kind in (Sinusoid, ExpApproach, Hyperbolic):
        return replace(b, offset=k * b.offset, amp=k * b.amp)
    return Custom(lambda t: k * b(t)[0], lambda t: k * b(t)[1], label=f"{k:g} x ({b.describe()})")


def variant(run: Run, **changes) -> Run:
    """``run`` with the named values changed (the changes are applied in a fixed order).

    Keys: the :class:`pptc.controller.PPTCParams` fields (T, eps, c, a, r, delta, nu, m, g_lower,
    theta0, h; for a [47] run, g_lower goes to its ``baseline``), ``free=True`` (every constraint
    removed), ``sigma`` (every stretching sigma of (15)), ``fuzzy_width``, ``fuzzy_rules`` (that
    many centre levels evenly on [-3, 3]), ``bound_scale`` (every active boundary times k),
    ``x0``, ``t_final``, ``controller`` ('pptc', 'ref20', 'ref47') and ``ref47_c`` ([47]'s gain c).
    The variant is named ``"<run> [<changes>]"``.
    """
    bad = sorted(set(changes) - set(PARAM_KEYS) - set(OTHER_KEYS))
    if bad:
        raise ValueError(f"unknown change {bad[0]!r}; the keys are {', '.join(PARAM_KEYS + OTHER_KEYS)}.")
    r = run
    if changes.get("free"):
        r = replace(r, constraints=tuple(unconstrained(c.q) for c in r.constraints))
    if "controller" in changes:
        r = replace(r, controller=changes["controller"])
    p = r.params
    base = dict(r.baseline)
    for k in PARAM_KEYS:
        if k not in changes:
            continue
        if k == "g_lower" and r.controller == "ref47":
            base["g_lower"] = float(changes[k])
        elif k == "m" and p.m is None and changes[k] == p.resolved_m(r.system.n):
            continue  # the default m already: the same run
        else:
            p = replace(p, **{k: changes[k]})
    if "ref47_c" in changes:
        base["c"] = float(changes["ref47_c"])
    if "fuzzy_width" in changes:
        p = replace(p, fuzzy=replace(p.fuzzy, width=float(changes["fuzzy_width"])))
    if "fuzzy_rules" in changes:
        lv = tuple(float(v) for v in np.linspace(-3.0, 3.0, int(changes["fuzzy_rules"])))
        p = replace(p, fuzzy=FuzzyBasis(levels=lv, width=p.fuzzy.width))
    r = replace(r, params=p, baseline=tuple(base.items()))
    if "sigma" in changes:
        r = replace(r, constraints=tuple(replace(c, sigma=changes["sigma"]) if c.active else c
                                         for c in r.constraints))
    if "bound_scale" in changes:
        k = float(changes["bound_scale"])
        r = replace(r, constraints=tuple(
            replace(c, lower=scale_boundary(c.lower, k), upper=scale_boundary(c.upper, k)) if c.active else c
            for c in r.constraints))
    if "x0" in changes:
        r = replace(r, x0=tuple(float(v) for v in changes["x0"]))
    if "t_final" in changes:
        r = replace(r, t_final=float(changes["t_final"]))
    label = ", ".join(f"{k} = {show(v)}" for k, v in changes.items())
    return replace(r, name=f"{run.name} [{label}]" if label else run.name)


def show(v) -> str:
    """A changed value as a run's name shows it: ``0.1``, ``[25, 5]``, ``True``, ``ref47``."""
    if isinstance(v, tuple):
        return "[" + ", ".join(f"{x:g}" for x in v) + "]"
    if isinstance(v, bool):
        return str(v)
    return f"{v:g}" if isinstance(v, (int, float)) else str(v)
