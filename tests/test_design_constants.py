"""The vectorised constants of (25)-(26) in pptc.functions reproduce the law's own Lambda_i and rates."""
import numpy as np
import pytest

from pptc.core import functions as F
from pptc.core.controller import design_constants
from pptc.core.fuzzy import basis_norm2
from pptc.paper.scenarios import RUNS


@pytest.mark.parametrize("name", ["fig3-variant", "fig8"])
def test_functions_constants_match_the_law(name):
    run = RUNS[name]
    ctrl = run.build()
    k = design_constants(run.system.p, run.params)
    rng = np.random.default_rng(7)
    fz = run.params.fuzzy
    for _ in range(25):
        t = rng.uniform(0.0, run.t_final)
        yd, ydd = run.reference(t)
        x = [yd + rng.uniform(-0.05, 0.05)] + rng.uniform(-0.5, 0.5, ctrl.n - 1).tolist()
        th = rng.uniform(0.0, 3.0, ctrl.n).tolist()
        s = ctrl.law(t, x, th, full=True)
        kbar = ctrl.c[0] + float(F.kappa_log_rate(t, run.params.T, run.params.eps, ctrl.h))
        for i in range(ctrl.n):
            n2 = float(basis_norm2(np.array(x[: i + 1] + [yd, ydd]), fz.centres(i + 3), np.full(len(fz.levels), fz.width)))
            psi = F.Psi(th[i], n2, ctrl.a[i])
            ph = F.phi(psi, k["p"], ctrl.pf[i], ctrl.params.delta)
            Gl = s["mu"][i] * run.params.g_lower * (s["Hm"][i + 1] ** ctrl.pf[i] if i + 1 < ctrl.n else 1.0)
            lam = F.gain_Lambda(kbar, k["sigma"][i], k["P"][i], ph, Gl, ctrl.pf[i])
            assert float(lam) == pytest.approx(s["Lambda"][i], rel=1e-12)
            rate = F.adaptive_rate(s["z"][i], n2, th[i], kbar, ctrl.r[i], ctrl.a[i], k["P"][i])
            assert float(rate) == pytest.approx(s["dtheta"][i], rel=1e-12, abs=1e-12)
        assert F.xi_lemma3(3) == pytest.approx(3 * (2 + 2))  # Xi = p (2^{p-2} + 2)


def test_a_boundary_not_positive_inside_an_active_interval_is_refused():
    import math
    from dataclasses import replace

    from pptc.core.constraints import Custom, intermittent
    from pptc.sim.simulate import simulate

    run = RUNS["fig3-variant"]
    dips = Custom(lambda t: 1.0 - 0.1 * t, lambda t: -0.1, label="1 - 0.1 t")  # 0 at t = 10
    bad = replace(run, constraints=(run.constraints[0], intermittent(dips, dips, [(8.0, math.inf)], 0.01, 2)))
    with pytest.raises(ValueError, match=r"`constraints\[1\]`: the boundary L_2\(t\) must be positive .* L_2\(10\)"):
        simulate(bad.build(), run.x0, 20.0)
