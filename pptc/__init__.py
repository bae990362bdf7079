"""pptc: practical prescribed-time control (PPTC) of state-constrained high-order nonlinear systems.

Flow, one way: functions (pure math) -> fuzzy, systems, constraints -> controller -> simulate
-> metrics, scenarios -> plotting, command line. Equation numbers refer to the paper.
"""
from .functions import (MISPRINTS, Psi, adaptive_rate, gain_Lambda, kappa, kappa_dot, kappa_log_rate, nmf,
                        nmf_inverse, nmf_mu_upsilon, nmf_product, odd_exponent, phi, spow, stretch, xi_lemma3)
from .fuzzy import FuzzyBasis, basis, basis_norm2
from .systems import (EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, FunctionReference, HighOrderSystem,
                      PiecewiseReference, Reference, SumOfSines, example1, example2)
from .constraints import (Constant, Custom, ExpApproach, Hyperbolic, Sinusoid, StateConstraint,
                          deferred, full_state, funnel, intermittent, unconstrained, PRESETS)
from .controller import PPTC, PPTCParams, design_constants, lemma4_sigma
from .simulate import SimulationResult, check_initial_state, simulate
from .metrics import compute_metrics, tracking

__version__ = "0.1.0"
