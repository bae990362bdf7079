"""One named, frozen scenario per simulation run behind Figs. 3-12, plus Figs. 1-2.

Every run carries every number the paper prints and every choice it leaves out. A run is
``as_printed`` when it uses the printed data unchanged (choices only where nothing is
printed); a variant lists each change against its as-printed twin in ``changes``.

Choices common to all runs (the paper gives none of them; :mod:`pptc.paramstudy` measures them):

* NMF exponent m = n//2 + 1 (the smallest with 2m > n): m = 2 for n = 2 and n = 3;
* delta_i = 1, nu_i = 1;
* g_lower of (25): the largest value on the ladder 1, 0.5, 0.2, 0.1, 0.05 for which the example's
  unconstrained run ends ok with max |e_1| after T at most 5% of max |y_d| (the rule is
  :func:`pptc.paramstudy.choose_g_lower`; a test re-derives it): 0.1 for Example 1, 0.5 for
  Example 2. Any value in (0, inf g_i] = (0, 1] satisfies Assumption 2; smaller is more gain;
* the fuzzy basis: 7 rules with centres at -3..3 on the diagonal, spreads 2, input
  Z_i = [x_1..x_i, y_d, dy_d/dt];
* the exponent of (6) and the half-exponent q of (15) are the order n, as printed;
* stretching sigma_j = 0.01 for every gap (Fig. 1 shows 0.01-0.03);
* solver: LSODA, rtol 1e-6, atol 1e-8, output every 0.01 s; restarts at T, every interval end
  and every kink of y_d.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..core.constraints import (Constant, ExpApproach, Hyperbolic, Sinusoid, deferred,
                          full_state, funnel, intermittent, unconstrained)
from ..core import baselines
from ..core.controller import PPTC, PPTCParams
from ..sim.simulate import SimulationResult, simulate
from ..core.systems import (EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, HighOrderSystem, Reference, SumOfSines,
                      example1, example2)

__all__ = ["Run", "Figure", "FIGURES", "RUNS", "get_run", "COMMON_CHOICES", "CONTROLLERS"]

INF = math.inf
SIGMA = 0.01  # stretching sigma of (15): chosen
REL_TOL = 0.05  # settling tolerance and tracking criterion: 5% of max |y_d|

COMMON_CHOICES = (
    "m = n//2 + 1 (smallest integer with 2m > n; not printed)",
    "delta_i = 1 and nu_i = 1 (not printed)",
    "g_lower in (25) by the rule of pptc.paramstudy.choose_g_lower: 0.1 (Example 1), 0.5 (Example 2) (not printed)",
    "settling tolerance 5% of max |y_d| (not printed)",
    "fuzzy basis: 7 rules, centres -3..3 on the diagonal, spreads 2; Z_i = [x_1..x_i, y_d, dy_d/dt] (not printed)",
    "exponent of (6) and half-exponent of (15) equal to the order n (printed as n)",
    "stretching sigma_j = 0.01 for every gap (not printed for Figs. 3-12)",
    "solver LSODA, rtol 1e-6, atol 1e-8, samples every 0.01 s",
)


def _build_pptc(run):
    return PPTC(run.system, run.params, run.constraints, run.reference)


CONTROLLERS = {"pptc": _build_pptc, "ref47": lambda run: baselines.build("ref47", run),
               "ref20": lambda run: baselines.build("ref20", run)}


@dataclass(frozen=True)
class Run:
    """One simulation run of a figure."""

    name: str
    figure: str
    label: str  # legend text
    system: HighOrderSystem
    reference: Reference
    constraints: tuple  # one StateConstraint per state
    params: PPTCParams
    x0: tuple
    t_final: float
    controller: str = "pptc"
    as_printed: bool = True
    changes: tuple = ()  # each change against the as-printed run (variants only)
    choices: tuple = ()  # values the paper leaves out, chosen here (besides COMMON_CHOICES)
    printed_twin: str | None = None  # name of the as-printed run a variant modifies
    baseline: tuple = ()  # (name, value) design values of a comparison controller, e.g. (("c", 1.0),)

    def __post_init__(self):
        if self.controller not in CONTROLLERS:
            raise ValueError(f"`controller` must be one of {sorted(CONTROLLERS)}; got controller={self.controller!r}.")
        if len(self.constraints) != self.system.n or len(self.x0) != self.system.n:
            raise ValueError(f"run {self.name!r}: constraints and x0 need {self.system.n} entries.")
        if not self.as_printed and not self.changes:
            raise ValueError(f"run {self.name!r} is a variant and must list its `changes`.")

    @property
    def tolerance(self) -> float:
        """Settling tolerance: 5% of max |y_d| on the horizon (sampled every 0.01 s)."""
        t = np.arange(0.0, self.t_final + 0.005, 0.01)
        yd, _ = self.reference.values(t)
        return REL_TOL * float(np.max(np.abs(yd)))

    def build(self):
        """The controller object for this run."""
        return CONTROLLERS[self.controller](self)

    def simulate(self, **kw) -> SimulationResult:
        """Simulate this run with its own controller."""
        res = simulate(self.build(), self.x0, self.t_final, **kw)
        res.run, res.tolerance = self.name, self.tolerance  # T and the intervals: simulate() wrote them
        return res

    def parameters(self) -> dict:
        """Every value used, for the JSON record."""
        n = self.system.n
        return {
            "system": self.system.as_dict(),
            "reference": self.reference.describe(),
            "x0": list(self.x0),
            "t_final": self.t_final,
            "T": self.params.T,
            "eps": self.params.eps,
            "design": self.params.as_dict(n),
            "delta": self.params.delta,
            "nu": self.params.nu,
            "m": self.params.resolved_m(n),
            "g_lower": self.params.g_lower,
            "fuzzy_centres": self.params.fuzzy.as_dict(),
            "sigma": [c.as_dict()["sigma"] for c in self.constraints],
            "intervals": [c.as_dict()["intervals"] for c in self.constraints],
            "constraints": [c.as_dict() for c in self.constraints],
            "choices": list(COMMON_CHOICES) + list(self.choices),
            "baseline": dict(self.baseline),
        }


@dataclass(frozen=True)
class Figure:
    """A figure of the paper: its runs and which state its middle panel shows."""

    name: str
    title: str
    runs: tuple = ()
    panel_state: int = 2  # 1-based state shown with its bounds in the middle panel
    kind: str = "simulation"  # or "stretching" (Fig. 1), "diagram" (Fig. 2)
    notes: tuple = ()


# --------------------------------------------------------------------------- Example 1 data (Section IV)
EX1 = example1()
EX1_LIN = example1(1, 1)  # Fig. 4: p_1 = p_2 = 1
G_LOWER_EX1 = 0.1  # g_lower: see COMMON_CHOICES
PAR1 = PPTCParams(T=4.0, eps=1e-4, c=25.0, a=1.0, r=50.0, theta0=0.1, g_lower=G_LOWER_EX1)
L1_INT, H1_INT = Sinusoid(1.25, -0.1), Sinusoid(1.25, 0.1)  # L_1 = 1.25 - 0.1 sin t, H_1 = 1.25 + 0.1 sin t
# erratum: fig5-L2
L2, H2 = Sinusoid(1.0, 0.2, 1.0, 5.0), ExpApproach(1.0, 1.0, 2.0, 0.3)  # L_2 = 1 + 0.2 sin(5+t), H_2 = 1 - 2^{-0.3t}
L1_FS, H1_FS = Sinusoid(2.5, -0.1), Sinusoid(2.5, 0.1)  # Fig. 5: 2.5 -/+ 0.1 sin t
FUNNEL = Hyperbolic(0.15, 3.5, 1.0)  # Fig. 7: 0.15 + 3.5/(t+1)
YD_FIG4 = SumOfSines((0.5,), (1.0,))  # Fig. 4: y_d = 0.5 sin t


def x2_box(k: float, amp: float = 1.0, k_upper: float | None = None):
    """Variant boundaries of x_2: L_2 = k(1 + 0.2 sin(5+t)), H_2 = k_u(1 - amp 2^(-0.3t)).

    k = k_u = 1, amp = 1 is the printed pair; k_u defaults to k. Each variant uses the
    smallest k on :data:`pptc.paramstudy.BOX_LADDER` with which its run ends ok
    (:func:`pptc.paramstudy.box_ladder` measures it; the tests check that the chosen rung works
    and the rung below does not).
    """
    ku = k if k_upper is None else k_upper
    return Sinusoid(k, 0.2 * k, 1.0, 5.0), ExpApproach(ku, amp * ku, 2.0, 0.3)


def _box_change(k, amp=1.0, k_upper=None):
    ku = k if k_upper is None else k_upper
    h = f"{ku:g}(1 - {amp:g}*2^(-0.3t))" if amp != 1 else f"{ku:g}(1 - 2^(-0.3t))"
    return f"L_2 = {k:g}(1 + 0.2 sin(5+t)), H_2 = {h}"


EXACT_X2 = ("as printed, tracking y_d exactly needs x_2 = dy_d/dt - y_d e^(-0.5 y_d) up to 6.46 while H_2 <= 1, "
            "and x_1 escapes downwards below -0.70 whenever x_2 < 1 (pptc.feasibility)")
H2_ZERO = "as printed H_2(0) = 0 while x_2 is constrained at t = 0, which no x_2(0) >= 0 satisfies"
K_FIG3, K_FIG4, K_FIG5 = 8.0, 1.5, 40.0  # smallest working rung of each variant, see x2_box
AMP_VAR = 0.9  # H_2(0) = 0.1 k > 0 in the variants that need it

fig3_printed = Run(
    "fig3", "fig3", "proposed, as printed", EX1, EXAMPLE1_REFERENCE,
    (intermittent(L1_INT, H1_INT, [(8, 18), (32, 42)], SIGMA, 2), intermittent(L2, H2, [(8, INF)], SIGMA, 2)),
    PAR1, (5.0, 4.2), 50.0,
    choices=("horizon 50 s (not printed)",),
)
fig3_variant = replace(
    fig3_printed, name="fig3-variant", label=f"proposed, variant: x_2 box {K_FIG3:g}x wider", as_printed=False,
    constraints=(fig3_printed.constraints[0], intermittent(*x2_box(K_FIG3), [(8, INF)], SIGMA, 2)),
    changes=(f"{_box_change(K_FIG3)}: {EXACT_X2}",), printed_twin="fig3",
)

# Fig. 4: p1 = p2 = 1, x1 on [1, inf), x2 on [0, inf) (t_s,k^2 = 0), y_d = 0.5 sin t, L1 = H1 = 0.1, x0 = [1, 1.2].
# L_2, H_2 are not restated: Example 1's (so H_2(0) = 0 while x_2's constraint is active at t = 0).
_fig4_cons = (intermittent(Constant(0.1), Constant(0.1), [(1, INF)], SIGMA, 2), full_state(L2, H2, SIGMA, 2))
# erratum: fig4-x0
fig4_printed = Run("fig4", "fig4", "proposed, as printed", EX1_LIN, YD_FIG4, _fig4_cons, PAR1, (1.0, 1.2), 20.0,
                   choices=("L_2, H_2 of Example 1 (not restated for Fig. 4)", "horizon 20 s (not printed)"))
fig4_variant = replace(
    fig4_printed, name="fig4-variant", as_printed=False,
    label=f"proposed, variant: x_2 constrained from t = 1, box {K_FIG4:g}x, H_2(0) = {0.1 * K_FIG4:g}",
    constraints=(_fig4_cons[0], intermittent(*x2_box(K_FIG4, AMP_VAR), [(1, INF)], SIGMA, 2)),
    changes=("x_2 constrained on [1, inf) instead of [0, inf) (deferred start, Remark 9(3)): "
             "x_2(0) = 1.2 exceeds H_2(t) < 1 for every t",
             f"{_box_change(K_FIG4, AMP_VAR)}: {H2_ZERO} (S_2(0) = e^-100 > 0 even when deferred), and as printed "
             "tracking y_d exactly needs x_2 = 0.636 > H_2 = 0.62 near t = 4.7"),
    printed_twin="fig4",
)
fig4_free = replace(fig4_printed, name="fig4-unconstrained", label="proposed, variant: no constraints", as_printed=False,
                    constraints=(unconstrained(2), unconstrained(2)), printed_twin="fig4",
                    changes=("no constraint on either state, so that the comparison with the unconstrained [47] "
                             "isolates the control laws",))
# [47]'s design values are not printed either. Two tunings, both stated: (a) the PPTC's own g_lower
# with the smallest gain c on 1, 2, 3, 4, 5, 6, 8 that tracks within 5% of max |y_d| after T;
# (b) g_lower = 1 (the true inf g_i) with the smallest c that does so on both examples (c = 6).
REF47_CHOICE = ("[47] is unconstrained, as in [47]; r = 0.5, gamma_i = 50, a_i = 1, Theta_hat_i(0) = 0.1, "
                "leakages at the minimum of the proof (pptc.baselines.ref47)")
fig4_ref47 = replace(fig4_printed, name="fig4-ref47", controller="ref47",
                     label="[47], our design of its class, gains chosen: c = 1, g_lower = 0.1",
                     constraints=(unconstrained(2), unconstrained(2)), baseline=(("c", 1.0),),
                     choices=fig4_printed.choices + (REF47_CHOICE, "[47]: g_lower = 0.1 (the PPTC's), c = 1 (smallest "
                                                     "that tracks within 5% of max |y_d|)"))
fig4_ref47_g1 = replace(fig4_ref47, name="fig4-ref47-g1",
                        label="[47], our design of its class, gains chosen: c = 6, g_lower = 1",
                        baseline=(("c", 6.0), ("g_lower", 1.0)),
                        choices=fig4_printed.choices + (REF47_CHOICE, "[47]: g_lower = 1, c = 6"))

# Fig. 5: full-state constraints; x0 not printed: Fig. 6 case 1, which the text calls inside the constraints.
_fig5_cons = (full_state(L1_FS, H1_FS, SIGMA, 2), full_state(L2, H2, SIGMA, 2))
fig5_printed = Run("fig5", "fig5", "proposed, as printed, x0 chosen", EX1, EXAMPLE1_REFERENCE, _fig5_cons, PAR1, (0.5, 0.4), 50.0,
                   choices=("x0 = [0.5, 0.4] (Fig. 6 case 1; not printed for Fig. 5)", "horizon 50 s (not printed)"))
# Variant boxes of Figs. 5-6. Box A holds the initial transient of a full-state run (lower side:
# alpha_1 asks for x_2 near -37 at t = 0; upper side: x_2 overshoots to about +20 and later tracks
# y_d, which needs up to 6.46), so it needs k = 40; it contains both cases' x_2(0) (H_2(0) = 4).
# Box B is Fig. 3's variant box (k = 8) with H_2(0) = 0.8, between case 1's x_2(0) = 0.4 and
# case 2's 1.2: case 2 starts outside it, as the text says of the printed constraints.
_box_a = full_state(*x2_box(K_FIG5, AMP_VAR), SIGMA, 2)
_box_b = x2_box(K_FIG3, AMP_VAR)
_fig5_var_cons = (_fig5_cons[0], _box_a)
_BOX_A_CHANGE = (f"{_box_change(K_FIG5, AMP_VAR)} (box A): {H2_ZERO}; {EXACT_X2}; and at t = 0 the virtual "
                 "control asks for x_2 near -(kbar_1/4 + phi_1) z_1/(mu_1 g_lower) = -37 for case 1, which a "
                 "smaller box cannot hold (x_2 then reaches -L_2 within microseconds)")
_BOX_B_CHANGE = (f"{_box_change(K_FIG3, AMP_VAR)} (box B): {H2_ZERO}; {EXACT_X2}; H_2(0) = 0.8 keeps case 2's "
                 "x_2(0) = 1.2 outside, as the printed H_2 < 1 does")
_FIG5_CHANGES = (_BOX_A_CHANGE,)
fig5_variant = replace(fig5_printed, name="fig5-variant", as_printed=False,
                       label=f"proposed, variant: x_2 box {K_FIG5:g}x wider; x0 chosen",
                       constraints=_fig5_var_cons, changes=_FIG5_CHANGES, printed_twin="fig5")

# Fig. 6: against [20]; case 1 x0 = [0.5, 0.4], case 2 x0 = [1.4, 1.2]; Fig. 5's constraints.
fig6_runs = []
_DEFER = ("both constraints deferred to [1, inf) (Remark 9(3)): the setting of the scheme that admits an initial "
          "state outside the constraints; the paper does not say which setting its Fig. 6 case 2 used")
for case, x0 in ((1, (0.5, 0.4)), (2, (1.4, 1.2))):
    pr = Run(f"fig6-case{case}", "fig6", f"proposed, case {case}, as printed", EX1, EXAMPLE1_REFERENCE, _fig5_cons,
             PAR1, x0, 50.0, choices=("Fig. 5's constraints", "horizon 50 s (not printed)"))
    ref = replace(pr, name=f"fig6-case{case}-ref20", label=f"[20], case {case}, as printed", controller="ref20")
    fig6_runs += [pr, ref]
    for who, twin in (("pptc", pr), ("ref20", ref)):
        tag = "" if who == "pptc" else "-ref20"
        lab = "proposed" if who == "pptc" else "[20]"
        fig6_runs.append(replace(twin, name=f"fig6-case{case}{tag}-boxA",
                                 label=f"{lab}, case {case}, variant: x_2 box {K_FIG5:g}x wider",
                                 as_printed=False, constraints=_fig5_var_cons, changes=(_BOX_A_CHANGE,),
                                 printed_twin=twin.name))
    fig6_runs.append(replace(pr, name="fig6-case2-ref20-boxB" if case == 2 else "fig6-case1-ref20-boxB",
                             label=f"[20], case {case}, variant: x_2 box {K_FIG3:g}x, H_2(0) = {0.1 * K_FIG3:g}",
                             controller="ref20", as_printed=False,
                             constraints=(_fig5_cons[0], full_state(*_box_b, SIGMA, 2)), changes=(_BOX_B_CHANGE,),
                             printed_twin=ref.name))
    if case == 2:
        fig6_runs.append(replace(
            pr, name="fig6-case2-deferred-boxB",
            label=f"proposed, case 2, variant: x_2 box {K_FIG3:g}x, H_2(0) = {0.1 * K_FIG3:g}, constraints from t = 1",
            as_printed=False, constraints=(deferred(L1_FS, H1_FS, 1.0, SIGMA, 2), deferred(*_box_b, 1.0, SIGMA, 2)),
            changes=(_BOX_B_CHANGE, _DEFER), printed_twin=pr.name))

# Fig. 7: funnel on e_1 from t = 0 (upper) and from t = 2 with four initial states (lower); x_2 free (t_e^2 = 0).
_fun0 = (funnel(FUNNEL, FUNNEL, 0.0, SIGMA, 2), unconstrained(2))
fig7_upper = Run("fig7-upper", "fig7", "funnel from t = 0, as printed, x0 = [3, 2] chosen",
                 EX1, EXAMPLE1_REFERENCE, _fun0, PAR1, (3.0, 2.0), 20.0,
                 choices=("x0 = [3, 2] (not printed; e_1(0) = 3 inside the funnel 3.65)", "horizon 20 s (not printed)",
                          "x_2 unconstrained as no interval (Remark 9(2) prints t_e = 0, which with (15) gives S_2(0) = 1)"))
_fun2 = (funnel(FUNNEL, FUNNEL, 2.0, SIGMA, 2), unconstrained(2))
fig7_cases = tuple(
    Run(f"fig7-case{k}", "fig7", f"funnel from t = 2, case {k}: x0 = [{x0[0]:g}, {x0[1]:g}], as printed",
        EX1, EXAMPLE1_REFERENCE, _fun2, PAR1, x0, 20.0,
        choices=("horizon 20 s (not printed)",))
    for k, x0 in enumerate(((7.5, 5.2), (5.5, 5.2), (-5.5, -5.2), (-7.5, -5.2)), start=1)
)

# --------------------------------------------------------------------------- Example 2 data
EX2 = example2()
G_LOWER_EX2 = 0.5  # g_lower: see COMMON_CHOICES
PAR2 = PPTCParams(T=3.0, eps=1e-4, c=25.0, a=1.0, r=50.0, theta0=0.1, g_lower=G_LOWER_EX2)
X0_EX2 = (1.1, 1.2, 1.1)
TW = (2 * math.pi, 6 * math.pi)
# Example 2 prints no boundary at all: chosen, constant, wide enough for tracking y_d (see feasibility).
# On [2 pi, 6 pi], y_d = 0.5 sin t; at 6 pi it switches to sin t, so x_2 ~ dy_d/dt reaches 1 and x_3 needs
# a jump there: the x_2 and x_3 bounds leave room for that. The full-state x_3 bound holds the initial
# transient (x_3 bound 100 is reached within 2 ms with g_lower = 0.5; 300 is not).
EX2_INT_BOUNDS = ((0.5, 0.5), (1.5, 1.5), (20.0, 20.0))
EX2_FS_BOUNDS = ((1.5, 1.5), (3.0, 3.0), (300.0, 300.0))
_ex2_choice_int = "boundaries not printed for Example 2: L_i = H_i = 0.5, 1.5, 20 for e_1, x_2, x_3 (chosen)"
_ex2_choice_fs = "boundaries not printed for Example 2: L_i = H_i = 1.5, 3, 300 for e_1, x_2, x_3 (chosen; contain x0)"
_ex2_int = tuple(intermittent(Constant(lo), Constant(hi), [TW], SIGMA, 3) for lo, hi in EX2_INT_BOUNDS)
_ex2_fs = tuple(full_state(Constant(lo), Constant(hi), SIGMA, 3) for lo, hi in EX2_FS_BOUNDS)

fig8 = Run("fig8", "fig8", "proposed, as printed, boundaries chosen", EX2, EXAMPLE2_REFERENCE, _ex2_int, PAR2, X0_EX2, 25.0,
           choices=(_ex2_choice_int, "horizon 25 s (y_d is printed on [0, 25])"))
fig9 = replace(fig8, name="fig9", figure="fig9", label="proposed, constrained as in Fig. 8, boundaries chosen",
               choices=fig8.choices + ("Fig. 8's constraints for the proposed scheme",))
fig9_free = replace(fig8, name="fig9-unconstrained", figure="fig9", label="proposed, variant: no constraints",
                    as_printed=False, constraints=tuple(unconstrained(3) for _ in range(3)), printed_twin="fig9",
                    changes=("no constraint on any state, so that the comparison with the unconstrained [47] "
                             "isolates the control laws",))
fig9_ref47 = replace(fig8, name="fig9-ref47", figure="fig9", controller="ref47",
                     label="[47], our design of its class, gains chosen: c = 3, g_lower = 0.5",
                     constraints=tuple(unconstrained(3) for _ in range(3)), baseline=(("c", 3.0),),
                     choices=fig8.choices + (REF47_CHOICE, "[47]: g_lower = 0.5 (the PPTC's), c = 3 (smallest that "
                                             "tracks within 5% of max |y_d|)"))
fig9_ref47_g1 = replace(fig9_ref47, name="fig9-ref47-g1",
                        label="[47], our design of its class, gains chosen: c = 6, g_lower = 1",
                        baseline=(("c", 6.0), ("g_lower", 1.0)),
                        choices=fig8.choices + (REF47_CHOICE, "[47]: g_lower = 1, c = 6"))
fig10 = Run("fig10", "fig10", "proposed, as printed, boundaries chosen", EX2, EXAMPLE2_REFERENCE, _ex2_fs, PAR2, X0_EX2, 25.0,
            choices=(_ex2_choice_fs, "horizon 25 s"))
X0_EX2_OUT = (1.8, 1.2, 1.1)  # e_1(0) = 1.8 > H_1 = 1.5
fig11_runs = (
    replace(fig10, name="fig11-inside", figure="fig11", label="proposed, inside, as printed, boundaries chosen"),
    replace(fig10, name="fig11-outside", figure="fig11", label="proposed, outside, as printed, x0 chosen", x0=X0_EX2_OUT,
            choices=fig10.choices + ("outside initial state x0 = [1.8, 1.2, 1.1] (not printed)",)),
    replace(fig10, name="fig11-outside-variant", figure="fig11",
            label="proposed, outside, variant: constraints from t = 1; x0 chosen",
            x0=X0_EX2_OUT, as_printed=False, printed_twin="fig11-outside",
            constraints=tuple(deferred(Constant(lo), Constant(hi), 1.0, SIGMA, 3) for lo, hi in EX2_FS_BOUNDS),
            changes=("constraints deferred to [1, inf) (Remark 9(3)): the only setting of the scheme that admits an "
                     "initial state outside the constraints",),
            choices=fig10.choices + ("outside initial state x0 = [1.8, 1.2, 1.1] (not printed)",)),
    replace(fig10, name="fig11-inside-ref20", figure="fig11", label="[20], inside, boundaries chosen", controller="ref20"),
    replace(fig10, name="fig11-outside-ref20", figure="fig11", label="[20], outside, x0 chosen", controller="ref20", x0=X0_EX2_OUT,
            choices=fig10.choices + ("outside initial state x0 = [1.8, 1.2, 1.1] (not printed)",)),
)
fig12 = Run("fig12", "fig12", "proposed, as printed, funnel chosen", EX2, EXAMPLE2_REFERENCE,
            (funnel(FUNNEL, FUNNEL, 0.0, SIGMA, 3), unconstrained(3), unconstrained(3)), PAR2, X0_EX2, 25.0,
            choices=("funnel of Fig. 7, 0.15 + 3.5/(t+1), on e_1 (not printed for Example 2)", "horizon 25 s"))

FIGURES = {
    "fig1": Figure("fig1", "Fig. 1: the stretching function S_i(t), sigma = 0.01, 0.02, 0.03, intervals [2,3], [5,6]",
                   kind="stretching", notes=("q = 2 (exponent 2n = 4, n = 2): not printed for Fig. 1",)),
    "fig2": Figure("fig2", "Fig. 2: block diagram of the proposed algorithm", kind="diagram"),
    "fig3": Figure("fig3", "Fig. 3: Example 1 under intermittent state constraints", (fig3_printed, fig3_variant)),
    "fig4": Figure("fig4", "Fig. 4: Example 1 (p1 = p2 = 1) compared with [47]", (fig4_printed, fig4_variant, fig4_free, fig4_ref47, fig4_ref47_g1)),
    "fig5": Figure("fig5", "Fig. 5: Example 1 under full-state constraints", (fig5_printed, fig5_variant)),
    "fig6": Figure("fig6", "Fig. 6: Example 1 compared with [20], two initial states", tuple(fig6_runs)),
    "fig7": Figure("fig7", "Fig. 7: Example 1 under funnel constraints", (fig7_upper,) + fig7_cases, panel_state=1),
    "fig8": Figure("fig8", "Fig. 8: Example 2 under intermittent state constraints", (fig8,)),
    "fig9": Figure("fig9", "Fig. 9: Example 2 compared with [47]", (fig9, fig9_free, fig9_ref47, fig9_ref47_g1)),
    "fig10": Figure("fig10", "Fig. 10: Example 2 under full-state constraints", (fig10,)),
    "fig11": Figure("fig11", "Fig. 11: Example 2 compared with [20]", fig11_runs),
    "fig12": Figure("fig12", "Fig. 12: Example 2 under funnel constraints", (fig12,), panel_state=1),
}

RUNS = {r.name: r for f in FIGURES.values() for r in f.runs}

# Fig. 1's own data
FIG1_SIGMAS = (0.01, 0.02, 0.03)
FIG1_INTERVALS = ((2.0, 3.0), (5.0, 6.0))
FIG1_Q = 2
FIG1_T = (0.0, 8.0)


def get_run(name: str) -> Run:
    """The run called ``name``; ValueError listing the names otherwise."""
    try:
        return RUNS[name]
    except KeyError:
        raise ValueError(f"`name` must be one of {sorted(RUNS)}; got name={name!r}.") from None
