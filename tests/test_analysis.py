"""Tests of pptc.analysis: the pure inequalities (12)-(14), the inequality bookkeeping, and the
backstepping terms along real runs (F_i reproduces dz_i/dt, the chain (28)-(47) holds in its
corrected forms, the printed forms fail where the algebra says they must)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pptc.paper import analysis as A
from pptc.core.functions import kappa_log_rate
from pptc.paper.scenarios import RUNS


# --------------------------------------------------------------------------- Lemmas 3 and 4
def test_lemma3_young_corrected_holds_and_is_sharp():
    out = A.lemma3_check("alpha/beta", n_draws=20000, seed=1)
    assert out["fails"] == 0, out
    # equality of Young's inequality at |psi| = gamma^{1/beta} |phi|
    assert abs(out["at_equality_point_min_rel_margin"]) < 1e-12
    assert abs(out["at_equality_point_max_rel_margin"]) < 1e-12


@pytest.mark.parametrize("form", ["beta", "1/beta"])
def test_lemma3_young_literal_readings_fail(form):
    out = A.lemma3_check(form, n_draws=20000, seed=1)
    assert out["fails"] > 100, out
    assert out["worst_rel_margin"] < -0.5


def test_lemma3_young_fails_exactly_where_the_exponent_is_too_small():
    # gamma^{-beta} < gamma^{-alpha/beta} iff (gamma > 1 and beta^2 > alpha) or (gamma < 1 and beta^2 < alpha):
    # the literal form must hold whenever its coefficient is at least the sharp one
    d = A.lemma3_check("beta", n_draws=5000, seed=3)["worst_draw"]
    a, b, g = d["alpha"], d["beta"], d["gamma"]
    assert g ** (-b) < g ** (-a / b)


@pytest.mark.parametrize("p, sharp", [(3, (4 + math.sqrt(13)) / 2), ("5/3", None), (1, None), ("7/5", None)])
def test_lemma3_xi(p, sharp):
    out = A.lemma3_xi_check(p, n_draws=20000, seed=2)
    assert out["fails"] == 0, out
    assert out["Xi_sharp"] <= out["Xi_printed"]
    assert out["max_ratio_on_draws"] <= out["Xi_sharp"] * (1 + 1e-6)
    if sharp is not None:  # p = 3: sup (3 psi^2 + 3 psi d + d^2)/(d^2 + psi^2), the largest eigenvalue
        assert out["Xi_sharp"] == pytest.approx(sharp, rel=1e-6)


def test_lemma3_xi_printed_values():
    assert A.lemma3_sharp_xi(3)["Xi_printed"] == pytest.approx(12.0)
    assert A.lemma3_sharp_xi("5/3")["Xi_printed"] == pytest.approx(5 / 3 * (2 ** (-1 / 3) + 2))
    with pytest.raises(ValueError, match="odd"):
        A.lemma3_xi_check(2)


def test_lemma4_holds_and_is_sharp():
    out = A.lemma4_check(n_draws=20000, seed=4)
    assert out["fails"] == 0, out
    assert out["at_equality_point_max_abs_rel_margin"] < 1e-12


@pytest.mark.parametrize("bad", [0, -3, 2.5, True])
def test_draws_validated(bad):
    with pytest.raises(ValueError, match="n_draws"):
        A.lemma4_check(n_draws=bad)


def test_lemma3_form_validated():
    with pytest.raises(ValueError, match="`form` must be one of"):
        A.lemma3_check("gamma")


# --------------------------------------------------------------------------- kappa_dot / kappa
@pytest.mark.parametrize("T, eps, h", [(4.0, 1e-4, 2), (3.0, 1e-4, 3), (2.0, 1e-3, 4)])
def test_kappa_rate_peak(T, eps, h):
    out = A.kappa_rate_peak(T, eps, h)
    assert out["peak"] == pytest.approx(out["peak_grid"], rel=1e-6)
    assert out["t_peak"] == pytest.approx(out["t_peak_grid"], abs=T / 1e5)
    assert out["peak"] == pytest.approx(float(kappa_log_rate(out["t_peak"], T, eps, h)), rel=1e-12)
    if h == 2:
        assert out["peak"] == pytest.approx(1 / (T * math.sqrt(eps)))
        # slope of kappa_dot/kappa just before T
        dt = 1e-7
        slope = (kappa_log_rate(T - dt, T, eps, h) - kappa_log_rate(T - 2 * dt, T, eps, h)) / dt
        assert slope == pytest.approx(out["slope_at_T_left"], rel=1e-3)
    assert out["at_T_left"] < 1e-6 * out["peak"]


def test_kappa_rate_peak_h1_jumps():
    out = A.kappa_rate_peak(4.0, 1e-4, 1)
    assert out["peak"] == pytest.approx(1 / (4.0 * 1e-4))
    with pytest.raises(ValueError, match="`h` must be a positive integer"):
        A.kappa_rate_peak(4.0, 1e-4, 0)


# --------------------------------------------------------------------------- the FLS fit
def _basis_samples(N=400, m=5, seed=0):
    g = np.random.default_rng(seed)
    Pi = g.random((N, m))
    return Pi / Pi.sum(axis=1, keepdims=True)


def test_fls_fit_exact_and_ordered():
    Pi = _basis_samples()
    w = np.array([1.0, -2.0, 3.0, 0.5, 4.0])
    F = Pi @ w
    lsq = A.fls_fit(Pi, F, "lsq")
    assert lsq["Delta"] < 1e-10
    assert lsq["Theta"] == pytest.approx(float(w @ w), rel=1e-8)
    F2 = F + np.sin(np.arange(F.size))
    lsq, mm, zero = (A.fls_fit(Pi, F2, k) for k in ("lsq", "minimax", "zero"))
    assert mm["Delta"] <= lsq["Delta"] + 1e-12
    assert zero["Theta"] == 0 and zero["Delta"] == pytest.approx(np.max(np.abs(F2)))
    assert np.allclose(lsq["residual"], F2 - Pi @ lsq["Upsilon"])


def test_fls_fit_validated():
    with pytest.raises(ValueError, match="`method` must be one of"):
        A.fls_fit(np.ones((3, 2)), np.ones(3), "ridge")
    with pytest.raises(ValueError, match="`Pi` must be"):
        A.fls_fit(np.ones(3), np.ones(3))
    with pytest.raises(ValueError, match="finite"):
        A.fls_fit(np.ones((2, 2)), np.array([1.0, np.nan]))


# --------------------------------------------------------------------------- bookkeeping
def test_inequality_row_counts_a_hand_made_case():
    t = np.arange(6.0)
    lhs = np.array([0.0, 1.0, 2.0, 3.0, np.nan, 0.5])
    rhs = np.ones(6)
    row = A.inequality_row("(x)", 1, "hand-made", lhs, rhs, t)
    assert (row["samples"], row["holds"], row["not_evaluable"]) == (5, 3, 1)
    assert row["worst_margin"] == -2.0 and row["t_worst"] == 3.0
    assert row["t_fail_first"] == 2.0
    assert row["verdict"] == "fails at 2 of 5 samples"
    assert row["within_rounding"] == 1  # lhs = rhs at t = 1
    masked = A.inequality_row("(x)", 1, "hand-made", lhs, rhs, t, mask=t < 2)
    assert (masked["samples"], masked["holds"]) == (2, 2) and masked["verdict"] == "holds at every sample"
    eq = A.inequality_row("(x)", 1, "eq", np.ones(3), np.ones(3) * (1 + 1e-7), np.arange(3.0), kind="==", rtol=1e-6)
    assert eq["holds"] == 3
    with pytest.raises(ValueError, match="`kind` must be"):
        A.inequality_row("(x)", 1, "", lhs, rhs, t, kind="<")
    with pytest.raises(ValueError, match="`mask` must have the shape"):
        A.inequality_row("(x)", 1, "", lhs, rhs, t, mask=np.ones(2, bool))


def test_theta_poly_cancels_common_terms_exactly():
    n, N = 2, 4
    th = np.array([0.1, 0.2, 0.3, 0.4])
    big = np.array([1e15, 3e15])
    T = lambda c, key, j=0, k=0: A.ThetaPoly.term(c, n, N, j=j, k=k, key=key)  # noqa: E731
    common = T(th, "a", 1, 1) + T(2.0, "b")
    lhs = common + T(np.array([0.0, 1.0, 2.0, 3.0]), "only-left")
    rhs = common + T(1.5, "only-right")
    row = A.inequality_row("(x)", 1, "", lhs, rhs, np.arange(4.0), Theta=big)
    # exact: margin 1.5 - [0, 1, 2, 3]; evaluating each side first (1e14 + ...) would lose it
    assert row["holds"] == 2 and row["worst_margin"] == -1.5
    M = rhs - lhs
    assert ("a" not in M.terms) and ("b" not in M.terms)
    # values agree with direct evaluation for moderate Theta
    small = np.array([2.0, 3.0])
    assert np.allclose(lhs.value(small), th * 3.0 + 2.0 + np.arange(4.0))
    with pytest.raises(ValueError, match="`Theta` is required"):
        A.inequality_row("(x)", 1, "", lhs, rhs, np.arange(4.0))


def test_printed_lemma4_constant_fails_by_hand():
    # (41) => (42) needs sum kbar_j/P_j (z^{P_j} - sigma_j z^{p+1}) <= C; its sup over z is kbar nu/P,
    # attained at z^2 = 2 nu for Example 1's step 2 (P = 2, p + 1 = 4, sigma = 1/(4 nu))
    nu, kbar, P = 1.0, 25.0, 2.0
    sigma = 1 / (4 * nu)
    z = math.sqrt(2 * nu)
    gap = kbar / P * (z**P - sigma * z**4)
    assert gap == pytest.approx(kbar * nu / P)
    assert gap > nu / sigma  # the printed constant is too small whenever kbar > P / sigma = 8 nu


# --------------------------------------------------------------------------- along runs
@pytest.fixture(scope="module")
def ex1():
    run = RUNS["fig3-variant"]
    res = run.simulate()
    return run, res, A.step_terms(run, res)


@pytest.fixture(scope="module")
def ex2():
    run = RUNS["fig8"]
    res = run.simulate()
    return run, res, A.step_terms(run, res)


@pytest.mark.parametrize("which", ["ex1", "ex2"])
def test_terms_reproduce_the_law(which, request):
    run, res, T = request.getfixturevalue(which)
    assert np.allclose(T["z"], res.z, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(T["Lambda_check"] / T["Lambda"] - 1)) < 1e-12  # gain_Lambda of (25) = the law's
    assert np.max(np.abs(T["mu"] / T["mu_law"] - 1)) < 1e-12  # nmf_mu_upsilon of (22) = the law's mu
    assert np.all(T["G"] >= T["G_lower"])  # g_i >= g_lower: what (30) needs


@pytest.mark.parametrize("name, lo, hi", [("fig3-variant", 5.0, 7.0), ("fig8", 3.5, 5.0)])
def test_F_reproduces_dz_dt(name, lo, hi):
    """(23) with the exact F_i against the sampled z_i of a tightly solved run, differentiated
    independently (central differences of the samples)."""
    from dataclasses import replace

    run = replace(RUNS[name], t_final=hi + 0.5)
    res = run.simulate(rtol=1e-11, atol=1e-13)
    T = A.step_terms(run, res)
    t = T["t"]
    sel = (t > lo) & (t < hi)
    for i in range(T["n"]):
        # F_i - (P_i - 1) z_i/P_i - [G_i psi_i z^{p_i}] - [cross term] + G_i chi_{i+1}^{p_i} is (23)'s dz_i/dt
        zd = T["F"][i] - (T["P"][i] - 1) * T["z"][i] / T["P"][i] + T["G"][i] * np.sign(
            (np.r_[T["chi"][1:], T["u"][None]][i])) * np.abs(np.r_[T["chi"][1:], T["u"][None]][i]) ** T["p_i"][i]
        if i < T["n"] - 1:
            zd -= T["G"][i] * T["psi"][i] * np.sign(T["z"][i]) * np.abs(T["z"][i]) ** T["p_i"][i]
        if i > 0:
            zd -= (T["p_i"][i - 1] + 1) * T["G"][i - 1] * np.sign(T["z"][i]) * np.abs(T["z"][i]) ** T["p_i"][i] / (T["p"] + 1)
        assert np.allclose(zd, T["zdot"][i], rtol=1e-9, atol=1e-9 * np.max(np.abs(zd)))
        # fourth-order central differences on the uniform 0.01 s samples. Measured max |fd - zd|/scale (rtol
        # 1e-11, not scaled by PPTC_TOL_SCALE): 2e-9 and 2.2e-7 (fig3-variant z_1, z_2), 4.6e-7, 8.4e-7 and
        # 5.6e-6 (fig8 z_1..z_3), the differences' truncation error h^4 (the same to 1% at rtol 1e-12 to 1.1e-11;
        # the solver's noise over h takes fig8's z_3 to 2.6e-5 at rtol 1e-10, 1e-2 at 1e-6)
        k = np.nonzero(sel)[0]
        h = t[k[0] + 1] - t[k[0]]
        zz = res.z[i]
        fd = (-zz[k + 2] + 8 * zz[k + 1] - 8 * zz[k - 1] + zz[k - 2]) / (12 * h)
        scale = np.max(np.abs(zd[sel]))
        assert np.max(np.abs(fd - zd[sel])) < 1e-5 * scale, (i, np.max(np.abs(fd - zd[sel])), scale)


@pytest.mark.parametrize("which", ["ex1", "ex2"])
def test_zdot_matches_the_law_differentiated(which, request):
    rows = [r for r in A.inequality_table(terms=request.getfixturevalue(which)[2]) if r["eq"] == "(23)"]
    assert all(r["holds"] == r["samples"] for r in rows), rows


@pytest.mark.parametrize("which", ["ex1", "ex2"])
def test_corrected_chain_holds_printed_forms_fail(which, request):
    run, res, T = request.getfixturevalue(which)
    rows = A.inequality_table(terms=T)
    corrected = [r for r in rows if r["form"] == "corrected"]
    assert all(r["holds"] == r["samples"] and r["samples"] == T["N"] - (0 if r["eq"] not in ("(46)", "(47)")
                                                                         else int(np.sum(T["t"] < T["T"] - 1e-12)))
               for r in corrected), [r for r in corrected if r["holds"] < r["samples"]]
    printed31 = [r for r in rows if r["eq"] in ("(31)", "(36)") and r["form"] == "printed"]
    assert printed31 and all(r["holds"] < r["samples"] for r in printed31)
    assert [r["eq"] for r in rows].count("(28)") == 1


def test_printed_42_step_fails_on_example1(ex1):
    run, res, T = ex1
    rows = A.inequality_table(terms=T)
    step = [r for r in rows if r["eq"] == "(42)" and r["form"] == "printed" and "step" in r["what"]][0]
    # it fails exactly where kbar_2/2 (z_2^2 - z_2^4/4) > sum nu_j/sigma_j = 5
    z2, k2 = T["z"][1], T["kbar"][1]
    expect = int(np.sum(k2 / 2 * (z2**2 - z2**4 / 4) > 5.0 + 1e-9))
    assert step["samples"] - step["holds"] == expect > 0


def test_step_i_rows_exist_for_n3(ex2):
    rows = A.inequality_table(terms=ex2[2])
    eqs = {r["eq"] for r in rows}
    assert {"(34)", "(35)", "(36)", "(37)", "(39)", "(40)"} <= eqs


def test_rho_is_not_constant(ex1):
    T = ex1[2]
    rc = A.rho_along(T)
    assert rc["varies"]
    peak = A.kappa_rate_peak(T["T"], T["eps"], T["h"])
    assert rc["t_sup"] == pytest.approx(peak["t_peak"], abs=0.011)
    # rho = const + sum (c_j + kappa_dot/kappa) Theta_j^2/(2 r_j): sup/inf of that part = (c + peak)/c
    assert rc["theta_part_sup"] / rc["theta_part_inf"] == pytest.approx((25 + peak["peak"]) / 25, rel=1e-3)


def test_lyapunov_chain_and_floors(ex1):
    T = ex1[2]
    ch = A.lyapunov_chain(T)
    rc = A.rho_along(T)
    assert np.allclose(rc["rho"], rc["affine"][0] + rc["affine"][1] * T["lr"], rtol=1e-12)
    assert ch["holds45"] == ch["N"]
    # the comparison bound with rho(t): measured max (V - comparison - 1e-9)/comparison = 1.4e-16 (equality at
    # t = 0) at rtol 1e-9 to 1.1e-6; 1e-6 allows for the solver's error in V
    assert np.all(ch["V"] <= ch["comparison"] * (1 + 1e-6) + 1e-9)
    assert np.all(ch["comparison"] <= ch["bound45"] * (1 + 1e-9))
    fl = A.bound47_floor(T)
    assert fl["bound47_floor_perfect"] <= fl["bound47_floor_basis"] <= ch["bound47"]
    for fit in ("zero", "minimax"):
        assert A.lyapunov_chain(A.refit(T, fit))["bound47"] >= fl["bound47_floor_basis"]


def test_refit_changes_only_the_fit(ex1):
    T = ex1[2]
    Z = A.refit(T, "zero")
    assert np.all(Z["Theta"] == 0) and np.allclose(Z["Delta"], np.max(np.abs(T["F"]), axis=1))
    assert Z["F"] is T["F"] and T["fit"] == "lsq"
    with pytest.raises(ValueError, match="`fit` must be one of"):
        A.refit(T, "ridge")


def test_u_at_T(ex1, ex2):
    r1, res1, _ = ex1
    r2, res2, _ = ex2
    u1, u2 = A.u_at_T(r1, res1), A.u_at_T(r2, res2)
    # h = 2: d(kappa_dot/kappa)/dt jumps at T, so du/dt does; h = 3: it does not
    assert abs(u1["du_dt_jump"]) > 1e-2 * abs(u1["du_dt_left"])
    # measured |jump|/|du/dt at T^-|: 0.615 (fig3-variant), 1.3e-8 to 6e-8 (fig8; the solver's error in the state
    # at T, rtol 1e-9 to 1.1e-6)
    assert abs(u2["du_dt_jump"]) < 1e-4 * abs(u2["du_dt_left"])
    for u in (u1, u2):
        # u is continuous at T: the law at the sample's state at T -+ 1e-9 s. Measured relative difference
        # 3.9e-9 (fig3-variant) and 8.87e-6 (fig8: 2e-9 s times the law's explicit rate du/dt = -1.7e4 /s at
        # fixed state, not a jump), the same to 1e-4 of itself at rtol 1e-9 to 1.1e-6 (no solver error in it)
        assert u["u_T_left"] == pytest.approx(u["u_T_right"], rel=1e-5)
        assert u["fluctuation"] > u["fluctuation_ref"]  # measured 0.063 > 0.0060 and 3.56 > 0.42
        assert u["fluctuation"] < 1e-3 * u["abs_u0"]  # measured 5.5e-5 and 1.6e-4 of |u(0)|


def test_v_jumps_at_the_kinks_of_yd(ex2):
    run, res, T = ex2
    j = A.v_jumps(run, res)
    assert [round(v["t"], 6) for v in j] == [round(2 * math.pi, 6), round(6 * math.pi, 6)]
    assert all(v["max_abs_dz"] > 0 for v in j)


def test_barrier_growth_and_sweep():
    run = RUNS["fig3"]
    res = run.simulate()
    assert res.status == "boundary"
    b = A.barrier_growth(run, res)
    assert b["state"] == 2
    assert np.allclose(b["Lambda"] * b["Hm"], b["Lambda_tilde"])
    assert np.allclose(-b["Lambda_tilde"] * res.z[0], b["request"])
    # z_2 = (x_2 - request)/Hm_2: an identity on the samples, up to the rounding of Hm_2 = 1 - (eta/B)^(2m),
    # 1e-16/Hm_2 <= 1e-10 relative where Hm_2 > 1e-6 (measured 1.4e-14 at most, rtol 1e-9 to 1.1e-6); was
    # rtol 1e-6, atol 1e-9
    ok = b["Hm"] > 1e-6
    np.testing.assert_allclose(res.z[1][ok], ((res.x[1] - b["request"]) / b["Hm"])[ok], rtol=1e-9, atol=0)
    j = int(np.searchsorted(res.t, res.t[-1] - 0.2))
    s = A.barrier_sweep(run.build(), res.t[j], res.x[:, j], res.theta[:, j], 2)
    # the sweep's log-log slopes at a fixed state of the run: measured -1 (to 2e-16), -1.00051, 0.66717 and
    # -0.33381 at rtol 1e-9 to 1.1e-6 alike (to 1e-9): the departures from -1, 2/3, -1/3 are the sweep's finite
    # Hm, not a solver error
    assert s["slopes"]["Lambda_prev"] == pytest.approx(-1.0, abs=1e-6)
    assert s["slopes"]["chi"] == pytest.approx(-1.0, abs=1e-3)
    # Lambda_2 ~ mu_2^{-1/p_2} ~ Hm^{2/p_2}; u = -Lambda_2 z_2 ~ Hm^{2/p_2 - 1} with p_2 = 3
    assert s["slopes"]["Lambda"] == pytest.approx(2 / 3, abs=1e-2)
    assert s["slopes"]["u"] == pytest.approx(-1 / 3, abs=1e-2)
    with pytest.raises(ValueError, match="`state` must be an integer in 2..2"):
        A.barrier_growth(run, res, state=1)


def test_sources_validated():
    with pytest.raises(ValueError, match="must be a pptc.scenarios.Run or a pptc.PPTC"):
        A.step_terms("fig3")
    with pytest.raises(ValueError, match="`result` is required"):
        A.step_terms(RUNS["fig8"].build())
    with pytest.raises(ValueError, match="the analysis is of the proposed law"):
        A.step_terms(RUNS["fig4-ref47"])
    with pytest.raises(ValueError, match="`fit` must be one of"):
        A.step_terms(RUNS["fig8"], fit="ridge")
    with pytest.raises(ValueError, match="`fd_rel` must be"):
        A.step_terms(RUNS["fig8"], fd_rel=0.5)


def test_markdown_tables_escape_pipes():
    row = A.inequality_row("(47)", 1, "|z_1| <= bound", np.zeros(2), np.ones(2), np.arange(2.0))
    md = A.inequality_markdown([row], "caption")
    body = md.splitlines()[-1]
    assert "\\|z_1\\|" in body and body.count(" | ") == 6  # 7 cells, none split by the pipes of |z_1|
    assert body.startswith("| [(47)](eq-47) (1) |")
    # the misprint notes' table moved to pptc.present.claimspage.notes_markdown (tests/test_errata.py)


# --------------------------------------------------------------------------- can a row fail? (issue 12)
def test_min_norm_fit_analytic():
    # rows e_1..e_m (the simplex's vertices) and interior rows, F = c: |c - Pi w| <= d needs w_j >= c - d at the
    # vertices, and w = (c - d) 1 meets every row (Pi w = c - d), so Theta = m (c - d)^2 exactly
    m, c, d = 5, 3.0, 0.5
    Pi = np.vstack([np.eye(m), _basis_samples(N=200, m=m, seed=5)])
    F = np.full(Pi.shape[0], c)
    out = A.fls_fit(Pi, F, "minnorm", delta=d)
    # SLSQP (ftol 1e-12) on the scaled problem: measured Theta/(m (c-d)^2) - 1 = 1.0e-14, Delta/d - 1 = -2.1e-14
    assert out["Theta"] == pytest.approx(m * (c - d) ** 2, rel=1e-9)
    assert out["Delta"] <= d * (1 + 1e-9)
    lsq = A.fls_fit(Pi, F + np.sin(np.arange(F.size)), "lsq")
    mn = A.fls_fit(Pi, F + np.sin(np.arange(F.size)), "minnorm")  # default budget: the lsq fit's Delta
    assert mn["Theta"] <= lsq["Theta"] and mn["Delta"] <= lsq["Delta"] * (1 + 1e-6)
    with pytest.raises(ValueError, match="`delta` must be a positive finite number"):
        A.fls_fit(Pi, F, "minnorm", delta=-1.0)


def test_rows_say_whether_they_can_fail(ex1, ex2):
    for T in (ex1[2], ex2[2]):
        rows = A.inequality_table(terms=T)
        assert all(r["can_fail"] in A.CAN_FAIL and r["can_fail_reason"] for r in rows)
        cls = {(r["eq"], r["step"], r["form"]): r["can_fail"] for r in rows if "step RHS" not in r["what"]}
        assert cls[("(23)", 1, "corrected")] == cls[("(28)", 1, "corrected")] == "identity"
        # in sample, Delta_i is the largest residual on the same samples: the FLS bound cannot fail
        assert cls[("(29)", 1, "corrected")] == "holds by construction"
        assert cls[("(31)", 1, "printed")] == "tests something"
        counts = A.can_fail_counts(rows)
        assert sum(counts[c] for c in A.CAN_FAIL) == len(rows)
    rows1 = A.inequality_table(terms=ex1[2])
    # Example 1: g_i = 1 constant, y_d smooth: no corrected row tests anything in sample
    assert A.can_fail_counts(rows1)["by_form"]["corrected"]["tests something"] == 0
    # Example 2: g_3 = (1 + x_1^2)/L_m varies, so (30) tests g_3 >= g_lower, and so do the sums containing it
    tab2 = A.inequality_table(terms=ex2[2])
    rows2 = {(r["eq"], r["step"], r["form"]): r for r in tab2 if "step RHS" not in r["what"]}
    assert rows2[("(30)", 3, "corrected")]["can_fail"] == "tests something"
    assert rows2[("(41)", "n", "corrected")]["can_fail"] == "tests something"
    # (45): bar rho/c = 1.15e17 exceeds max V_n = V_n(0) = 7.87e16 (measured), so the bound's constant part alone
    # covers V_n, whatever the kinks of y_d do
    r45 = rows2[("(45)", "n", "corrected")]
    assert r45["can_fail"] == "holds by construction" and "never tests the decay" in r45["can_fail_reason"]
    # with Theta = Delta = 0 (a perfect approximator) bar rho/c = sum delta_j / c no longer covers V_n, and across
    # the kinks of y_d (V_n jumps) Lemma 1 does not imply (45): it tests something
    T0 = A._with_weights(ex2[2], [np.zeros_like(w) for w in ex2[2]["Upsilon"]], np.zeros(3),
                         {"run": "fig8", "fit": "zero", "in_sample": True})
    rows0 = {(r["eq"], r["form"]): r for r in A.classify_rows([dict(r) for r in tab2], T0)}
    assert rows0[("(45)", "corrected")]["can_fail"] == "tests something"
    assert "kinks" in rows0[("(45)", "corrected")]["can_fail_reason"]


def test_transfer_validated_and_in_sample_is_identity(ex1, ex2):
    T = ex1[2]
    same = A.transfer(T, A.fitted_constants(T))
    assert same["constants"]["in_sample"] and np.array_equal(same["Delta"], T["Delta"])
    with pytest.raises(ValueError, match="n = 2 steps; run 'fig8' has n = 3"):
        A.transfer(ex2[2], A.fitted_constants(T))
    with pytest.raises(ValueError, match="lacks"):
        A.transfer(T, {"run": "x"})


@pytest.fixture(scope="module")
def ex1_targets():
    return {n: A.step_terms(RUNS[n], RUNS[n].simulate()) for n in ("fig7-upper", "fig7-case4")}


def test_out_of_sample_rows_can_fail(ex1, ex1_targets):
    oos = A.out_of_sample(ex1[2], ex1_targets)
    lsq, mn = oos["fits"]["lsq"], oos["fits"]["minnorm"]
    # the same Delta, a smaller Theta: Theta_1 9.74e4 -> 409, Theta_2 2.55e15 -> 1.18e15 (measured; 7 digits agree
    # at PPTC_TOL_SCALE 1e-3 to 1.2)
    assert np.allclose(mn["Delta"], lsq["Delta"], rtol=1e-9)
    assert mn["Theta"][0] < 1e-2 * lsq["Theta"][0] and mn["Theta"][1] < 0.5 * lsq["Theta"][1]
    for name in ex1_targets:
        rows = oos["runs"]["lsq"][name]["rows"]
        r29 = [r for r in rows if r["eq"] == "(29)"][0]
        # out of sample, the FLS rows can fail: they are classified so, whatever they do
        assert r29["can_fail"] == "tests something"
        # least squares: the residual exceeds Delta_1 on these runs (measured 14.7 and 22.0 times), yet Young's
        # slack from the large Theta_1 covers it at every sample
        assert oos["runs"]["lsq"][name]["residual_over_Delta"][0] > 10
        assert r29["holds"] == r29["samples"]
    # the smallest Theta: (29) fails at 206 of 2371 samples of fig7-upper and 247 of fig7-case4, the same counts
    # at PPTC_TOL_SCALE 1e-3, 1, 1.1 and 1.2 (the margins are far from 0 where the sign changes); allow 2 % for a
    # sample on a sign edge
    fails = {(f, n, eq): (k, N) for f, n, eq, st, k, N in oos["failing"]}
    assert set(fails) == {("minnorm", "fig7-upper", "(29)"), ("minnorm", "fig7-case4", "(29)")}
    assert fails[("minnorm", "fig7-upper", "(29)")][0] == pytest.approx(206, rel=0.02)
    assert fails[("minnorm", "fig7-case4", "(29)")][0] == pytest.approx(247, rel=0.02)
    md = A.out_of_sample_markdown(oos, "minnorm", "cap")
    assert "**" in md and "`fig7-upper`" in md
    with pytest.raises(ValueError, match="`fit` must be one of"):
        A.out_of_sample_markdown(oos, "zero")


def test_o1_circular_step_along_fig3():
    run = RUNS["fig3"]
    o = A.o1_circular_step(run)
    assert o["status"] == "boundary" and o["state"] == 2 and o["verdict"].startswith("Circular")
    assert o["max_abs_z"] <= 5.0 + 1e-9  # |z_1| <= |z_1(0)| = 5 (x_1(0) = 5, y_d(0) = 0)
    lev = o["at_levels"]
    # Lambda_1 ~ Lt_1 / Hm_2 ~ Lt_1 / (2m margin): Lambda_1 margin measured 19.94, 17.35, 17.23 at the first
    # samples below 1e-1, 1e-2, 1e-3 (4 digits alike at PPTC_TOL_SCALE 1e-3 to 1.2), Lt_1/(2m) = 17.2 near the stop
    assert all(17.0 < a["Lambda_times_margin"] < 20.0 for a in lev)
    assert lev[-1]["Lambda"] > 500 * o["Lambda_start"] and lev[-1]["abs_z"] < 0.02  # measured 4.62e4 vs 70.1; 0.0131
    ok = A.o1_circular_step(RUNS["fig3-variant"])
    assert all(a["t"] is None for a in ok["at_levels"]) and ok["min_margin"] > 0.1  # measured 0.106
    with pytest.raises(ValueError, match="`levels` must be"):
        A.o1_circular_step(run, levels=(0.0,))
