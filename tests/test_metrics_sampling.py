"""The sampled metrics resolve the initial transient: refining the start further changes nothing."""
import warnings

import pytest

from pptc.sim.metrics import compute_metrics
from pptc.paper.scenarios import RUNS
from pptc.sim.simulate import sample_grid, simulate


def test_sample_grid_is_uniform_dt_plus_geometric_refinement():
    g = sample_grid(2.0, 0.01, 4)
    assert g[0] == 0.0 and g[-1] == 2.0
    assert (g[1:] - g[:-1]).max() <= 0.01 + 1e-12
    assert (g[g <= 1e-4][1:] - g[g <= 1e-4][:-1]).max() <= 1e-6 + 1e-15


@pytest.mark.parametrize("name", ["fig9-unconstrained", "fig9-ref47-g1", "fig4-unconstrained", "fig4-ref47-g1"])
def test_energy_and_peak_input_converge_in_the_sampling(name):
    run = RUNS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = compute_metrics(simulate(run.build(), run.x0, run.t_final, dense_levels=4))
        b = compute_metrics(simulate(run.build(), run.x0, run.t_final, dense_levels=5))
        coarse = compute_metrics(simulate(run.build(), run.x0, run.t_final, dense_levels=0))
    # measured, levels 4 against 5: the energies 7.05e-5 apart (fig9-ref47-g1; its sampling, the same at rtol
    # 1e-9 to 1.1e-6; the others 6e-6 at most), rel 1e-3 is 14 times that (was 0.01); the peaks on [0, 0.01] s
    # 5e-12 apart, while the solver moves a peak by up to 1.1e-7 relative (fig9-ref47-g1, rtol 1e-10 to
    # 1.1e-6): rel 1e-5 (was 0.01)
    assert a["energy"] == pytest.approx(b["energy"], rel=1e-3)
    assert a["peak_abs_u_0_01"] == pytest.approx(b["peak_abs_u_0_01"], rel=1e-5)
    # the uniform 0.01 s grid alone would overstate the energy of the Example 2 runs many times (measured 11.0
    # and 72.4 times)
    if name.startswith("fig9"):
        assert coarse["energy"] > 5 * a["energy"]
