"""A controller of the [20] class: the nonlinear-mapping scheme for full-state constraints.

The paper (Section IV, after Fig. 5) says that under full-state constraints its own scheme
"degenerates to the results in [20]"; the two differences it names are that [20] has no
prescribed-time scaling (its settling time depends on the control parameters) and that it
needs the initial state inside the constraints. We build [20] exactly as that degenerate case,
and say so: it is the PPTC law (24)-(26) with

* no stretching: every constrained state is constrained on [0, inf), S_i = 1 (Remark 9(1));
* no scaling: kappa = 1, kappa_dot/kappa = 0, so kbar_i = c_i in (25)-(26);
* the same NMF (17)-(19), fuzzy basis, adaptive law and design constants otherwise.

It is not [20]'s stochastic fixed-time design in full (the paper does not restate it); it is
the comparison the paper itself draws. An initial state outside the constraints gives status
``infeasible`` from the simulator's initial check, as for any run.

So the verdicts on these runs (Figs. 6 and 11: "[20] works from inside", "[20] does not work
from outside") hold by construction and say nothing about [20]'s own design. That design
cannot be built from the paper: it says [20] is NMF-based and fixed-time (Introduction), that
its barrier is (17) with S_i = 1 (Remark 9(1)), and takes Assumption 2 and Lemma 4 from it, but
gives none of [20]'s control or adaptive laws, its fixed-time Lyapunov condition (exponents and
constants), the stochastic terms of its plant or its gains (``pptc.comparisons.REF20_MISSING``).
With kappa = 1 the law meets V' <= -c V + rho: exponential, not fixed-time.
"""
from __future__ import annotations

import numpy as np

from ..constraints import full_state
from ..controller import PPTC, check_constraints, check_system

__all__ = ["Ref20"]


class Ref20(PPTC):
    """[20] as the degenerate PPTC: full-state constraints, no prescribed-time scaling."""

    name = "ref20"

    def __init__(self, system, params, constraints=None, reference=None):
        check_system(system)
        cons = check_constraints(constraints, system.n)
        # on [0, inf) S_i = 1 whatever sigma is: keep one sigma (a per-gap tuple has k + 1 entries)
        cons = [c if not c.active else full_state(c.lower, c.upper, float(np.ravel(c.sigma)[0]), c.q) for c in cons]
        super().__init__(system, params, cons, reference)

    def kappa_terms(self, t: float) -> tuple[float, float]:
        """No scaling function: kappa = 1 and kappa_dot/kappa = 0, so kbar_i = c_i."""
        return 1.0, 0.0

    def describe(self) -> dict:
        d = super().describe()
        d["controller"] = self.name
        d["note"] = "PPTC law with S_i = 1 on [0, inf) and kbar_i = c_i (no kappa): the paper's degenerate case"
        return d
