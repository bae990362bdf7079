"""pptc: practical prescribed-time control (PPTC) of state-constrained high-order nonlinear systems.

The package stands in floors, one folder each; a module imports only from its own floor and the floors below
(tests/test_layers.py checks it):

1. ``core/``      the paper's equations: kernels (one per formula), functions, checks, text, fuzzy, constraints,
                  systems, controller, baselines/, notation
2. ``sim/``       running a law: simulate, measures, metrics, interop, plotting (drawing a result)
3. ``paper/``     the paper's cases and arguments: scenarios, errata, feasibility, escape, derivations, analysis,
                  comparisons, records
4. ``studies/``   many runs: paramstudy (with the sensitivity plan), variants, sweeps, sweepstudy, semiglobal
5. ``verdicts/``  the claims registry: claims
6. ``present/``   what the book shows, the only floor that knows the book: claimspage, figures, pages,
                  comparisonplots, paramplots, sweepplots, widgets, report, notation_check
7. ``__main__.py`` the command line, ``python -m pptc``

Equation numbers refer to the paper. The flat names of before the floors (``pptc.claims``,
``pptc.scenarios``, ..., as the book's pages and the README write them) still import: each is the SAME module
object as its floor's (``pptc.claims is pptc.verdicts.claims``), served by :data:`FLAT_NAMES`; the library
itself imports only the floor paths.
"""
import importlib as _importlib
import importlib.abc as _abc
import importlib.util as _util
import sys as _sys

from .core.functions import (Psi, adaptive_rate, gain_Lambda, kappa, kappa_dot, kappa_log_rate, nmf,
                             nmf_inverse, nmf_mu_upsilon, nmf_product, odd_exponent, phi, spow, stretch, xi_lemma3)
from .paper.errata import law_notes as _law_notes
MISPRINTS = _law_notes()  # the law's notes of pptc.paper.errata (the one table of the paper's errata), for the pages
from .core.fuzzy import FuzzyBasis, basis, basis_norm2
from .core.systems import (EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, FunctionReference, HighOrderSystem,
                           PiecewiseReference, Reference, SumOfSines, example1, example2)
from .core.constraints import (Constant, Custom, ExpApproach, Hyperbolic, Sinusoid, StateConstraint,
                               deferred, full_state, funnel, intermittent, unconstrained, PRESETS)
from .core.controller import PPTC, PPTCParams, design_constants, lemma4_sigma
from .sim.simulate import SimulationResult, check_initial_state, simulate
from .sim.metrics import compute_metrics, tracking

__version__ = "0.1.0"

FLOORS = ("core", "sim", "paper", "studies", "verdicts", "present")
"""The floor folders, lowest first: a module may import from its own floor and those before it."""

FLAT_NAMES = {
    **{m: "core" for m in ("functions", "fuzzy", "constraints", "systems", "controller", "notation", "baselines")},
    **{m: "sim" for m in ("simulate", "metrics", "interop", "plotting")},
    **{m: "paper" for m in ("scenarios", "feasibility", "derivations", "analysis", "comparisons", "records")},
    **{m: "studies" for m in ("paramstudy", "sweeps", "sweepstudy", "semiglobal")},
    "claims": "verdicts",
    **{m: "present" for m in ("figures", "pages", "paramplots", "sweepplots", "widgets", "report", "claimspage")},
}
"""{flat name: floor}: ``pptc.<name>`` (and ``pptc.<name>.<sub>``) is ``pptc.<floor>.<name>``, for the book and
the README; ``python -m pptc.<name>`` runs the floor's module."""


class _FlatName(_abc.MetaPathFinder, _abc.Loader):
    """Serves ``pptc.<flat name>[.sub]`` as the module ``pptc.<floor>.<flat name>[.sub]`` itself (no copy)."""

    @staticmethod
    def _real(fullname: str):
        parts = fullname.split(".")
        if len(parts) < 2 or parts[0] != __name__ or parts[1] not in FLAT_NAMES:
            return None
        return ".".join([__name__, FLAT_NAMES[parts[1]]] + parts[1:])

    def find_spec(self, fullname, path=None, target=None):
        real = self._real(fullname)
        if real is None or _util.find_spec(real) is None:
            return None
        return _util.spec_from_loader(fullname, self, is_package=fullname.count(".") == 1 and
                                      _util.find_spec(real).submodule_search_locations is not None)

    def create_module(self, spec):
        return _importlib.import_module(self._real(spec.name))

    def exec_module(self, module):
        pass  # the floor's module is imported (and run) once, under its own name

    def get_code(self, fullname):  # ``python -m pptc.<flat name>``: run the floor's module as __main__
        return compile(f"import runpy; runpy.run_module({self._real(fullname)!r}, run_name='__main__', "
                       "alter_sys=True)", f"<{fullname}: {self._real(fullname)}>", "exec")


# the flat names of the modules imported above are registered now, and are attributes as before the floors
# (``import pptc; pptc.functions.kappa``); ``pptc.simulate`` stays the function, and ``import pptc.simulate``
# finds the module registered and leaves it so
for _name, _floor in FLAT_NAMES.items():
    if f"{__name__}.{_floor}.{_name}" in _sys.modules:
        _sys.modules.setdefault(f"{__name__}.{_name}", _sys.modules[f"{__name__}.{_floor}.{_name}"])
        if _name not in globals():
            globals()[_name] = _sys.modules[f"{__name__}.{_floor}.{_name}"]
del _name, _floor
if not any(isinstance(f, _FlatName) for f in _sys.meta_path):
    _sys.meta_path.insert(0, _FlatName())  # first: it answers only for pptc.<flat name>
