"""Comparison controllers, one module each, with the call shape of :class:`pptc.controller.PPTC`.

* :mod:`.ref47`: practical prescribed-time adaptive fuzzy backstepping of the [47] class
  (strict-feedback, unconstrained, V' <= -(pi/(rT))(V^{1+r/2} + V^{1-r/2}) + rho);
* :mod:`.ref20`: the nonlinear-mapping full-state scheme of [20], as the paper's degenerate case.

:func:`build` makes the controller of a scenario run (``run.controller`` names it).
"""
from __future__ import annotations

from .ref20 import Ref20
from .ref47 import Ref47, Ref47Params

__all__ = ["Ref20", "Ref47", "Ref47Params", "build"]


def build(name: str, run):
    """The comparison controller ``name`` ('ref47' or 'ref20') for ``run``."""
    if name == "ref20":
        return Ref20(run.system, run.params, run.constraints, run.reference)
    if name == "ref47":
        # the same T and (unless the run says otherwise) the same g_lower as the PPTC run;
        # the run's ``baseline`` holds [47]'s own design values (the paper prints none)
        kw = {"T": run.params.T, "g_lower": run.params.g_lower, "theta0": run.params.theta0,
              "fuzzy": run.params.fuzzy}
        kw.update(dict(run.baseline))
        return Ref47(run.system, Ref47Params(**kw), run.reference)
    raise ValueError(f"`name` must be 'ref47' or 'ref20'; got name={name!r}.")
