r"""The paper's notation as data: each symbol, its meaning, where it appears, its name in pptc.

The paper reuses letters (sigma for two constants, S for a function and a friction coefficient,
n for the order and for two design exponents, m for three things, ...). :data:`NOTATION` lists
every symbol the book uses, and :func:`markdown_table` renders it for the Problem page. Every
``pptc`` name in it is checked by the tests and the Problem page through
:func:`pptc.present.notation_check.resolve` (above every floor: the names are the book's flat names,
some on floors above core, which this module does not import), so the table cannot drift from the
code:

* ``"pptc.module.attr"``: an importable attribute (function, class, constant);
* ``"pptc.module.Class.name"``: a class attribute, method or dataclass field;
* ``"pptc.module.func(arg)"``: an argument of a function or method;
* ``"pptc.module.MAPPING['key']"``: a key of a module-level mapping.

``signals`` names keys of the dict that :meth:`pptc.controller.PPTC.law` returns with
``full=True`` (checked by the tests on Example 1's controller).
"""
from __future__ import annotations

import html
from dataclasses import dataclass

__all__ = ["Entry", "NOTATION", "markdown_table"]


@dataclass(frozen=True)
class Entry:
    """One row of the notation table."""

    symbol: str  # LaTeX, without dollars
    meaning: str  # Markdown; may hold $...$
    where: str  # equation numbers, remarks, figures
    pptc: tuple = ()  # names in pptc (see the module docstring for the forms)
    signals: tuple = ()  # keys of PPTC.law(..., full=True)
    clash: str = ""  # what else the paper writes with the same or a similar glyph

    def __post_init__(self):
        if not self.symbol or not self.meaning or not self.where:
            raise ValueError(f"an Entry needs a symbol, a meaning and where it appears; got {self!r}.")
        for k in ("pptc", "signals"):
            v = getattr(self, k)
            if isinstance(v, str) or not all(isinstance(s, str) and s for s in v):
                raise ValueError(f"`{k}` must be a tuple of non-empty strings; got {k}={v!r}.")


E = Entry
NOTATION = (
    # ---- system (1) and constraints (2)
    E(r"x_i,\ \bar x_i", r"state $i$ of (1); $\bar x_i = [x_1, \dots, x_i]^T$", "(1), (2), (16), (48), (49)",
      ("pptc.simulate.SimulationResult.x", "pptc.systems.HighOrderSystem.rhs(x)"),
      clash=r"the printed (19) writes $\chi_i$ where $x_i$ is meant"),
    E(r"n", r"order of (1), the number of states", "(1), (2), (38)-(47)", ("pptc.systems.HighOrderSystem.n",),
      clash=r"also printed as the exponent of (6) (pptc `h`) and half the exponent $2n$ of (15) (pptc `q`)"),
    E(r"u,\ y", r"input and output of (1), $y = x_1$", "(1), (24)", ("pptc.simulate.SimulationResult.u",),
      clash=r"$u = \alpha_n$ (24)"),
    E(r"y_d,\ e_1", r"desired output and tracking error $e_1 = x_1 - y_d$", "(2), (16), Assumption 1",
      ("pptc.simulate.SimulationResult.yd", "pptc.simulate.SimulationResult.e1", "pptc.systems.Reference"),
      signals=("yd", "yd_dot")),
    E(r"f_i,\ g_i", r"unknown continuous functions of (1); $g_i > 0$ (Assumption 2)", "(1), (48), (49)",
      ("pptc.systems.HighOrderSystem.f", "pptc.systems.HighOrderSystem.g"),
      clash=r"$G_i$ of (23) (mapped gain), $\bar f_i$ of (23), $f$ of (3) (the generic system of Definition 1)"),
    E(r"\underline g", r"known lower bound of every $\lvert g_i \rvert$, Assumption 2; not printed for the examples",
      "Assumption 2, (25)", ("pptc.controller.PPTCParams.g_lower", "pptc.systems.HighOrderSystem.g_lower"),
      clash=r"$\underline G_i$ of (25)"),
    E(r"p_i,\ p,\ P_i", r"exponents of (1), $p_i \in R^{\geq 1}_{odd}$; $p = \max_i p_i$; $P_i = p - p_i + 2$",
      "(1), (25)-(47)", ("pptc.systems.HighOrderSystem.p", "pptc.functions.odd_exponent",
                         "pptc.functions.gain_Lambda(p_i)", "pptc.functions.phi(p)", "pptc.functions.gain_Lambda(P_i)",
                         "pptc.functions.adaptive_rate(P_i)"),
      clash=r"$\mathscr P$ of (49) (a plant constant); the $p$ of Lemma 3 (a generic exponent)"),
    E(r"q_1,\ q_2", r"odd positive integers with $p_i = q_1/q_2$; printed $q_1 > q_2$, which excludes the $p_i = 1$ "
      r"both examples use (pptc accepts $q_1 \geq q_2$)", "(1)", ("pptc.functions.odd_exponent(p)",),
      clash=r"pptc's `q` is half the exponent of (15), not this $q$"),
    E(r"L_i(t),\ H_i(t)", r"constraint boundaries, $-L_i < 0 < H_i$", "(2), (17)-(21)",
      ("pptc.constraints.StateConstraint.lower", "pptc.constraints.StateConstraint.upper",
       "pptc.simulate.SimulationResult.L", "pptc.simulate.SimulationResult.H"),
      clash=r"$\mathscr L$ of (49) (inductance); $\mathscr H_i = \hbar_{i1}\hbar_{i2}$ of (22)"),
    E(r"t^i_{s,j},\ t^i_{e,j},\ k^i", r"start and end of the $j$-th constraint interval of state $i$; "
      r"$k^i$ intervals", "(2), (15), Remark 9", ("pptc.constraints.StateConstraint.intervals",)),
    E(r"\mathscr B_x", r"the constraint set (2)", "(2), Theorem",
      ("pptc.simulate.check_initial_state", "pptc.metrics.constraint_margins")),
    # ---- Definition 1, (6), Lemma 1
    E(r"f(x, t),\ m", r"the generic system (3) of Definition 1 and its dimension $m$", "(3)-(5)", (),
      clash=r"$m$ of (17) and $m$ rules of Lemma 2; $f_i$ of (1)"),
    E(r"\epsilon", r"the bound of practical prescribed-time stability (5)", "(5)", (),
      clash=r"$\varepsilon$ of (6); Section IV writes $\epsilon = 0.0001$ for the $\varepsilon$ of (6)"),
    E(r"\kappa(t)", r"the scaling function (STF) (6)", "(6)-(10), (25), (44)-(45)",
      ("pptc.functions.kappa", "pptc.functions.kappa_dot", "pptc.simulate.SimulationResult.kappa"),
      signals=("kappa",), clash=r"$\kappa_1$, $\kappa_2$ of Remark 4; $\bar\kappa_i$ of (25)"),
    E(r"T,\ \varepsilon", r"prescribed time and the small constant of (6), $0 < \varepsilon \ll 1$", "(6), (9)-(10), (45)-(46)",
      ("pptc.controller.PPTCParams.T", "pptc.controller.PPTCParams.eps"),
      clash=r"$T$ of [47]'s condition (Remark 4; pptc.baselines.ref47 `T`); $\epsilon$ of (5)"),
    E(r"n \text{ in (6)}", r"the exponent of $(1 - t/T)$ in (6), printed as the order", "(6)",
      ("pptc.controller.PPTCParams.h", "pptc.functions.kappa(h)"), clash=r"the order $n$ of (1)"),
    E(r"\bar\kappa_i", r"$c_i + \dot\kappa/\kappa$, the time-varying gain of (25)-(26)", "(25), (26), (32)-(44)",
      ("pptc.functions.kappa_log_rate", "pptc.functions.gain_Lambda(kbar)", "pptc.functions.adaptive_rate(kbar)")),
    E(r"\kappa_1(t),\ \kappa_2(t)", r"the time functions of the conditions of [42], [43] and [44], [45]", "Remark 4", (),
      clash=r"$\kappa$ of (6)"),
    E(r"c,\ c_i", r"$c$: the rate in (7); $c = \min_i c_i$ in (44); $c_i$: design constants of $\bar\kappa_i$",
      "(7), (25), (43)-(47)", ("pptc.controller.PPTCParams.c", "pptc.derivations.Lemma1Case.c")),
    E(r"\varrho,\ \rho", r"the constant of (7); the same constant printed $\rho$ in Lemma 1's conclusion and below (43); "
      r"$\varrho_j$ of (32), (37): per-step constants", "(7)-(10), (32), (37), (42)-(46)",
      ("pptc.derivations.Lemma1Case.rho",), clash=r"$\eta$ in Remark 4 is another constant"),
    E(r"V,\ \bar V,\ V_i", r"Lyapunov function; $\bar V = \kappa V$ in the proof of Lemma 1; $V_i$ of step $i$",
      "(7)-(10), (27), (33), (38), (41)-(46)", ("pptc.derivations.Lemma1Case.V",)),
    # ---- (15)-(22)
    E(r"\mathscr S_i(t)", r"the stretching function (15): 1 on the intervals, $e^{\Gamma}$ elsewhere", "(15)-(22), Fig. 1",
      ("pptc.functions.stretch", "pptc.constraints.StateConstraint.S", "pptc.simulate.SimulationResult.S"),
      signals=("S",), clash=r"$S$ of (49), the friction coefficient (pptc.systems.E2['S'])"),
    E(r"\Gamma^i_j(t)", r"exponents of the pieces of (15)", "(15)", ("pptc.derivations.log_stretch",)),
    E(r"\sigma^i_j", r"sharpness of (15) in gap $j$ (Fig. 1: $\sigma^i$ = 0.01, 0.02, 0.03)", "(15), Fig. 1",
      ("pptc.constraints.StateConstraint.sigma", "pptc.functions.stretch(sigma)"),
      clash=r"$\sigma_i$ of (25), the Lemma 4 constant"),
    E(r"2n \text{ in (15)}", r"the exponent of (15), printed as twice the order", "(15)",
      ("pptc.constraints.StateConstraint.q", "pptc.functions.stretch(q)"), clash=r"the order $n$; $q_1, q_2$ of (1)"),
    E(r"\eta_i", r"$\eta_1 = e_1 \mathscr S_1$, $\eta_i = x_i \mathscr S_i$", "(16)-(20)", (), signals=("eta",),
      clash=r"$\eta$ of Remark 4 (a constant of [44], [45])"),
    E(r"\hbar_{i1},\ \hbar_{i2},\ \mathscr N_i,\ \bar{\mathscr N}_i",
      r"the barrier factors (17)-(18) and the branch selector $\mathscr N_i$ (1 for $\eta_i \leq 0$, 0 for $\eta_i > 0$)",
      "(17)-(19)", ("pptc.functions.nmf_product",)),
    E(r"m", r"exponent $2m$ of (17)-(18), $2m > n$; not printed for the examples", "(17)-(22)",
      ("pptc.controller.PPTCParams.m", "pptc.functions.nmf(m)"),
      clash=r"$m$ rules of Lemma 2 (pptc: the length of `FuzzyBasis.levels`); $m$ of (3)"),
    E(r"\chi_i", r"the mapped state (19), $\chi_1 = e_1/(\hbar_{11}\hbar_{12})$, $\chi_i = x_i/(\hbar_{i1}\hbar_{i2})$",
      "(19), (22)-(24)", ("pptc.functions.nmf", "pptc.functions.nmf_inverse", "pptc.simulate.SimulationResult.chi"),
      signals=("chi",), clash=r"$x_i$: the printed (19) reads $\chi_i = \chi_i/(\hbar_{i1}\hbar_{i2})$"),
    E(r"\mathscr H_i", r"$\hbar_{i1}\hbar_{i2} = 1 - (\eta_i/B_i)^{2m}$, $B_i$ the boundary $\mathscr N_i$ selects",
      "(22), (23), (25)", ("pptc.functions.nmf_product", "pptc.simulate.SimulationResult.Hm"), signals=("Hm",),
      clash=r"the boundary $H_i$"),
    E(r"\mu_i,\ \upsilon_i,\ b_{i1},\ b_{i2}", r"$\dot\chi_i = \mu_i \dot\xi_i + \upsilon_i$ ($\xi_1 = e_1$, $\xi_i = x_i$) "
    # erratum: eq22-b12
      r"and its coefficients; $b_{12}$ is garbled in print", "(22), (23), (25)", ("pptc.functions.nmf_mu_upsilon",),
      signals=("mu",), clash=r"$\nu_i$ (nu) of Lemma 4, printed $v_i$ in (25); $\Upsilon_i$ (FLS weights)"),
    # ---- design (23)-(47)
    E(r"z_i,\ \alpha_i", r"$z_1 = \chi_1$, $z_i = \chi_i - \alpha_{i-1}$; virtual controls $\alpha_i = -\Lambda_i z_i$, "
      r"$\alpha_n = u$", "(23)-(47)", ("pptc.simulate.SimulationResult.z", "pptc.simulate.SimulationResult.alpha",
                                       "pptc.functions.adaptive_rate(z)"), signals=("z", "alpha"),
      clash=r"$\alpha$ of Lemma 3 (a generic exponent)"),
    E(r"\Lambda_i", r"the gain of (24)-(25)", "(24), (25), (31)", ("pptc.functions.gain_Lambda",), signals=("Lambda",)),
    E(r"G_i,\ \underline G_i", r"$G_i = \mu_i g_i \mathscr H_{i+1}^{p_i}$ ($G_n = \mu_n g_n$); $\underline G_i$ the same "
      r"with $\underline g$", "(23), (25), (28)-(31)", ("pptc.functions.gain_Lambda(G_lower)",), clash=r"$g_i$ of (1)"),
    E(r"\bar f_i", r"$f_i + \upsilon_i/\mu_i$", "(23)", (), clash=r"$f_i$"),
    E(r"\mathscr F_i(\mathbb Z_i)", r"the unknown lumped functions the fuzzy systems approximate (never computed by the law)",
      "(11), (28)-(40)", (), clash=r"$\mathscr F(\mathbb Z)$ of Lemma 2, the generic function"),
    E(r"\sigma_i,\ \nu_i", r"Lemma 4 constants: $z_i^{P_i} \leq \nu_i + \sigma_i z_i^{p+1}$; $\nu_i$ not printed",
      "(25), (41)-(43), Remark 10", ("pptc.controller.lemma4_sigma", "pptc.controller.lemma4_sigma(nu_i)",
                                     "pptc.functions.gain_Lambda(sigma_i)", "pptc.controller.PPTCParams.nu"),
      clash=r"$\sigma^i_j$ of (15); $\upsilon_i$ of (22); (25) and Remark 10 print $\nu_i$ as $v_i$"),
    E(r"\Theta_i,\ \hat\Theta_i,\ \tilde\Theta_i", r"$\Theta_i = \lVert \Upsilon_i \rVert^2$, its estimate, the error "
      r"$\tilde\Theta_i = \Theta_i - \hat\Theta_i$ (printed $\hat\Theta_i = \Theta_i - \hat\Theta_i$ above (24))",
      "(24)-(46)", ("pptc.simulate.SimulationResult.theta", "pptc.controller.PPTCParams.theta0",
                    "pptc.functions.adaptive_rate(theta_hat)", "pptc.functions.Psi(theta_hat)")),
    E(r"r_i,\ a_i", r"adaptation gain and Young constant of (26), (29)", "(26), (27), (29), Remark 10",
      ("pptc.controller.PPTCParams.r", "pptc.controller.PPTCParams.a", "pptc.functions.adaptive_rate(r)",
       "pptc.functions.adaptive_rate(a)"),
      clash=r"$r \in (0, 1)$ of [46], [47]'s condition (Remark 4; pptc.baselines.ref47 `r`)"),
    E(r"\delta_i", r"Young constants of (29), (35), (40); not printed", "(29)-(43)",
      ("pptc.controller.PPTCParams.delta", "pptc.functions.phi(delta)"), clash=r"$\Delta_i$, the FLS error bounds"),
    E(r"\Delta_i,\ \Delta", r"FLS approximation error and its bound", "(11), (29), (32)", (), clash=r"$\delta_i$"),
    E(r"\Pi(\mathbb Z),\ \Pi_i", r"normalised Gaussian basis of the fuzzy system: in Lemma 2, $\Pi_i$ is rule $i$; "
      r"in (26)-(40), $\Pi_i(\mathbb Z_i)$ is the basis vector of step $i$", "Lemma 2, (11), (26), (29)",
      ("pptc.fuzzy.basis", "pptc.fuzzy.basis_norm2", "pptc.fuzzy.FuzzyBasis.norm2")),
    E(r"\Upsilon,\ \mathbb Z,\ \mathcal Z_i,\ \iota_i", r"FLS weights, input, centre vectors, spreads (Lemma 2); "
      r"$\mathbb Z_1 = [\bar x_1, y_d, \dot y_d]^T$, $\mathbb Z_i$ not printed for $i \geq 2$", "Lemma 2, (11), (28)",
      ("pptc.fuzzy.basis(Z)", "pptc.fuzzy.basis(centres)", "pptc.fuzzy.basis(widths)",
       "pptc.fuzzy.FuzzyBasis.levels", "pptc.fuzzy.FuzzyBasis.width"),
      clash=r"$\upsilon_i$ of (22); $\mathcal Z_i$ (centres) vs $\mathbb Z_i$ (inputs)"),
    E(r"\Psi_i,\ \phi_i,\ \psi_i,\ \Xi_i", r"constants of the bounds (29), (31), (35)-(36): $\Psi_i$ and $\phi_i$ enter the "
      r"law; $\psi_i$ only the proof; $\Xi_i = p_i(2^{p_i - 2} + 2)$ of Lemma 3", "(13), (25), (29)-(36), (40)",
      ("pptc.functions.Psi", "pptc.functions.phi", "pptc.functions.xi_lemma3"),
      clash=r"$\phi, \psi$ of Lemma 3 (generic reals); $\Xi$ of (13)"),
    E(r"\alpha, \beta, \gamma, \phi, \psi", r"generic numbers of Lemmas 3-4", "(12)-(14)", (),
      clash=r"$\alpha_i$ (virtual controls), $\phi_i$, $\psi_i$"),
    # ---- Theorem, remarks, Example 2
    E(r"\mathcal O_1,\ \mathcal O_2,\ \mathcal O_3", r"the three outcomes of the Theorem", "Theorem", ()),
    E(r"\wp", r"$(L_1 + e_1)(H_1 - e_1)$, the factor of [12], [17]-[19]", "Remark 8", ()),
    E(r"E,\ \mathscr P,\ S,\ \mathscr L,\ K_B,\ R", r"constants of the manipulator (49): $E = 10$, $\mathscr P = 1$, "
      r"$S = 1$, $\mathscr L = 0.05$, $K_B = R = 0.5$", "(49)",
      ("pptc.systems.E2['E']", "pptc.systems.E2['P']", "pptc.systems.E2['S']", "pptc.systems.E2['Lm']",
       "pptc.systems.E2['KB']", "pptc.systems.E2['R']"),
      clash=r"$\mathscr S_i$ (15), $P_i$ (25), $L_i$ (2)"),
)
del E

def _short(name: str) -> str:
    """The name relative to pptc as inline HTML code that may wrap after a dot or an opening parenthesis.

    (Sphinx's own inline literal keeps its text on one line, which makes a four-column table
    wider than the page; a raw ``<code>`` with zero-width spaces after the dots wraps.)
    """
    name = name[len("pptc."):] if name.startswith("pptc.") else name
    text = html.escape(name).replace(".", ".\u200b").replace("(", "(\u200b")
    return f'<code class="docutils literal notranslate">{text}</code>'


def _symbols(symbol: str) -> str:
    """``a,\\ b`` as ``$a$, $b$``, so that a list of symbols can wrap between its items."""
    return ", ".join(f"${part.strip()}$" for part in symbol.split(r",\ "))


def markdown_table(entries=NOTATION) -> str:
    """The notation table as MyST Markdown: symbol, meaning (then, under *see also*, the other uses of the glyph), where, pptc names."""
    rows = ["| Symbol | Meaning | Where | In `pptc` |", "|---|---|---|---|"]
    for e in entries:
        names = [_short(n) for n in e.pptc] + [f"law key {_short(s)}" for s in e.signals]
        meaning = e.meaning + (f" (*see also:* {e.clash})" if e.clash else "")
        rows.append(f"| {_symbols(e.symbol)} | {meaning} | {e.where} | {'<br>'.join(names) or 'none'} |")
    return "\n".join(rows)
