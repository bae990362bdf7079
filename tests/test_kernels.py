"""One kernel per formula (issue 13): the checked public functions, the scalar law and the vectorised law all
evaluate kappa (6), Gamma of (15) and the mapping (17)-(19), (22) through pptc.core.kernels, and agree with it;
the formulas are written nowhere else in pptc/."""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from pptc.core import functions as F
from pptc.core import kernels as K
from pptc.core.constraints import Constant, Sinusoid, StateConstraint
from pptc.paper import derivations as D
from pptc.paper.scenarios import get_run

PPTC_DIR = Path(__file__).resolve().parents[1] / "pptc"
RTOL = 1e-15


def _close(a, b, rtol=RTOL):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    np.testing.assert_array_equal(np.isfinite(a), np.isfinite(b))
    fin = np.isfinite(a)
    np.testing.assert_array_equal(a[~fin], b[~fin])
    np.testing.assert_allclose(a[fin], b[fin], rtol=rtol, atol=0)


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(20261223)


# --------------------------------------------------------------------------- kappa (6)
@pytest.mark.parametrize("h", [1, 2, 3, 4])
def test_kappa_public_scalar_and_vectorised_agree_with_the_kernel(rng, h):
    T, eps = float(rng.uniform(0.5, 6)), float(10 ** rng.uniform(-6, -1))
    t = np.r_[rng.uniform(-1, 2 * T, 400), [0.0, T, np.nextafter(T, 0), 2 * T]]
    scalar = np.array([K.kappa_terms(float(s), T, eps, h) for s in t])
    k_many, kdot_many, lr_many = K.kappa_many(t, T, eps, h)
    _close(k_many, scalar[:, 0])
    _close(lr_many, scalar[:, 1])
    _close(F.kappa(t, T, eps, h), scalar[:, 0])
    _close(F.kappa_log_rate(t, T, eps, h), scalar[:, 1])
    _close(F.kappa_dot(t, T, eps, h), scalar[:, 0] * scalar[:, 1], rtol=4e-16 * 8)  # kappa * (kappa_dot/kappa)
    # the law's own (kappa, kappa_dot/kappa) are the kernel's, bit for bit
    ctrl = get_run("fig3-variant").build()
    ctrl._T, ctrl._eps, ctrl.h = T, eps, h
    assert [ctrl.kappa_terms(float(s)) for s in t] == [tuple(r) for r in scalar.tolist()]


def test_kappa_rates_vanish_after_T_also_for_h1():
    k, kd, lr = K.kappa_many(np.array([4.0, 5.0]), 4.0, 1e-4, 1)
    assert k.tolist() == [1e4, 1e4] and kd.tolist() == [0.0, 0.0] and lr.tolist() == [0.0, 0.0]
    assert K.kappa_terms(5.0, 4.0, 1e-4, 1) == (1e4, 0.0)


def test_the_peak_of_kappa_log_rate_has_one_home():
    from pptc.paper import analysis as A

    assert D.kappa_log_rate_peak is F.kappa_log_rate_peak
    for T, eps, h in [(4.0, 1e-4, 2), (3.0, 1e-4, 3), (2.0, 1e-3, 4), (4.0, 1e-4, 1)]:
        tp, peak = F.kappa_log_rate_peak(T, eps, h)
        out = A.kappa_rate_peak(T, eps, h)
        assert (out["t_peak"], out["peak"]) == (tp, peak)
    with pytest.raises(ValueError, match=r"`h` must be a positive integer; got h=0"):
        A.kappa_rate_peak(4.0, 1e-4, 0)


# --------------------------------------------------------------------------- stretching (15)
CASES = [
    (((2.0, 3.0), (5.0, 6.0)), (0.01, 0.02, 0.03), 2),
    (((0.0, 1.5), (1.5, 4.0), (7.0, math.inf)), 0.05, 3),
    (((1.0, 1.0), (2.5, 8.0)), 0.02, 1),
]


@pytest.mark.parametrize("intervals, sigma, q", CASES)
def test_stretch_public_scalar_and_vectorised_agree_with_the_kernel(rng, intervals, sigma, q):
    con = StateConstraint(Constant(1.0), Constant(1.0), intervals, sigma, q)
    t = np.r_[rng.uniform(0, 10, 500), [b for iv in intervals for b in iv if math.isfinite(b)]]
    sig = np.broadcast_to(np.asarray(sigma, dtype=float), (len(intervals) + 1,))
    breaks, pieces = K.stretch_pieces(con.intervals, sig)
    def gamma_scalar(s):  # the piece of (15) that holds at s, on a float
        kind, a, b, sg = pieces[int(np.searchsorted(breaks, s, side="right")) - 1]
        return (0.0, 0.0) if kind == "one" else K.gamma_piece(kind, s, a, b, sg, 2 * q)

    g = np.array([gamma_scalar(float(s)) for s in t])
    G, dG = K.gamma_many(t, breaks, pieces, 2 * q)
    _close(G, g[:, 0])
    _close(dG, g[:, 1])
    S_kernel = np.exp(g[:, 0])
    S_scalar = np.array([con.S(float(s)) for s in t])
    _close(np.where(g[:, 0] < -745.0, 0.0, S_kernel), S_scalar[:, 0])
    _close(np.where(g[:, 0] < -745.0, 0.0, S_kernel * g[:, 1]), S_scalar[:, 1])
    _close(con.S_many(t), S_scalar[:, 0])
    S_pub, dS_pub = F.stretch(t, intervals, sigma, q, derivative=True)
    _close(S_pub, S_kernel)
    _close(dS_pub, S_kernel * g[:, 1])
    _close(D.log_stretch(t, intervals, sigma, q), g[:, 0])


def test_gamma_without_interval_or_at_nan_is_minus_inf():
    G, dG = K.gamma_many(np.array([0.0, 1.0]), (), (), 4)
    assert G.tolist() == [-math.inf, -math.inf] and dG.tolist() == [0.0, 0.0]
    breaks, pieces = K.stretch_pieces(((1.0, 2.0),), (0.01, 0.01))
    G, dG = K.gamma_many(np.array([np.nan]), breaks, pieces, 4)
    assert G.tolist() == [-math.inf] and dG.tolist() == [0.0]


# --------------------------------------------------------------------------- mapping (17)-(19), (22)
@pytest.mark.parametrize("m", [1, 2, 3])
def test_mapping_public_scalar_and_vectorised_agree_with_the_kernel(rng, m):
    N = 400
    xi = rng.normal(0, 1.0, N)
    S = rng.uniform(0.05, 1.0, N)
    L, H = rng.uniform(0.3, 2.0, N), rng.uniform(0.3, 2.0, N)
    eta = xi * S
    B = np.where(eta <= 0.0, L, H)
    with np.errstate(all="ignore"):
        w, hm, mu, chi = K.nmf_map(xi, eta, B, 2 * m)
    np.testing.assert_array_equal(hm, 1.0 - w)
    inside = hm > 0
    assert inside.sum() > N // 4 and (~inside).sum() > 10
    _close(F.nmf_product(xi, S, L, H, m), hm)
    _close(F.nmf(xi, S, L, H, m)[inside], chi[inside])
    assert np.all(np.isinf(F.nmf(xi, S, L, H, m)[~inside]))
    _close(F.nmf_mu_upsilon(xi, S, 0.0, L, 0.0, H, 0.0, m)[0][inside], mu[inside])
    # scalar kernel path on floats: the same numbers, without NumPy
    for k in range(0, N, 7):
        wk, hk, mk, ck = K.nmf_map(float(xi[k]), float(eta[k]), float(B[k]), 2 * m)
        assert type(wk) is float and wk == pytest.approx(w[k], rel=RTOL, abs=0) and hk == 1.0 - wk
        if inside[k]:
            assert mk == pytest.approx(mu[k], rel=RTOL, abs=0) and ck == pytest.approx(chi[k], rel=RTOL, abs=0)


def test_scalar_law_and_law_many_map_through_the_kernel(rng):
    """_map (the scalar law) and law_many against the kernels, on a constrained Example 1 controller."""
    ctrl = get_run("fig3-variant").build()
    cons = [StateConstraint(Sinusoid(1.2, 0.3), Constant(1.1), ((0.0, 2.0), (3.0, 9.0)), 0.02, 2),
            StateConstraint(Constant(0.9), Constant(1.4), ((1.0, math.inf),), 0.02, 2)]
    ctrl.constraints, ctrl._tc = cons, None
    N = 300
    t = np.sort(rng.uniform(0, 10, N))
    X = rng.normal(0, 0.5, (2, N))
    Th = rng.uniform(0, 1, (2, N))
    many = ctrl.law_many(t, X, Th)
    yd, _ = ctrl.reference.values(t)
    twom = 2 * ctrl.m
    for k in range(N):
        ctrl._tc = None
        full = ctrl.law(float(t[k]), X[:, k].tolist(), Th[:, k].tolist(), full=True)
        for i, con in enumerate(cons):
            s = con.S(float(t[k]))[0]
            xi = float(X[0, k] - yd[k]) if i == 0 else float(X[i, k])
            if s == 0.0:
                continue
            L, _, H, _ = con.bounds(float(t[k]))
            e = xi * s
            w, hm, mu, chi = K.nmf_map(xi, e, L if e <= 0.0 else H, twom)
            assert full["Hm"][i] == hm and many["Hm"][i, k] == pytest.approx(hm, rel=RTOL, abs=1e-300)
            if hm > 0:
                assert full["mu"][i] == mu and full["chi"][i] == chi
                assert many["mu"][i, k] == pytest.approx(mu, rel=RTOL) and many["chi"][i, k] == pytest.approx(chi, rel=RTOL)
        assert many["kappa"][k] == full["kappa"] == K.kappa_terms(float(t[k]), ctrl._T, ctrl._eps, ctrl.h)[0]


# --------------------------------------------------------------------------- one definition
FORMULAS = {
    # (the closed-form peak s*^(h-1)/(T eps) of functions.kappa_log_rate_peak is another formula)
    "kappa (6): eps + s^h, h s^(h-1)": (r"\bh\s*\*\s*\w+\s*\*\*\s*\(\s*(self\.)?h\s*-\s*1\s*\)"
                                         r"|eps\s*\+\s*\w+\s*\*\*\s*(self\.)?h\b"),
    "Gamma of (15): d^(e-1)": r"\*\*\s*\(\s*e\s*-\s*1\s*\)",
    "the ratio (eta/B)^(2m) of (17)-(18)": r"\(\s*\w+\s*/\s*B\s*\)\s*\*\*",
    "mu of (22): (Hm + 2m w)/Hm^2": r"\(\s*\w+\s*\+\s*(twom|2\s*\*\s*m)\s*\*\s*w\s*\)\s*/",
    "s = 1 - t/T of (6)": r"1\.0\s*-\s*t\s*/\s*(T|self\._T)\b",
}


def _symbolic_lines(src: str) -> set:
    """Lines of the functions that build sympy expressions (derivations' symbolic side: the paper's formulas
    derived with sympy, to be compared with the kernels, are not numeric copies of them)."""
    import ast

    out = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.FunctionDef) and "sp." in (ast.get_source_segment(src, node) or ""):
            out.update(range(node.lineno, node.end_lineno + 1))
    return out


def _numeric_sources():
    """(file, line, code) of every line of pptc/ outside comments and sympy functions."""
    for path in sorted(PPTC_DIR.rglob("*.py")):
        src = path.read_text()
        skip = _symbolic_lines(src)
        for no, line in enumerate(src.splitlines(), 1):
            if no not in skip:
                yield path.relative_to(PPTC_DIR.parent).as_posix(), no, line.split("#", 1)[0]


@pytest.mark.parametrize("what", sorted(FORMULAS))
def test_each_formula_is_written_once_in_the_kernels(what):
    pattern = re.compile(FORMULAS[what])
    hits = [f"{rel}:{no}" for rel, no, code in _numeric_sources() if pattern.search(code)
            and not code.lstrip().startswith(('"', "'", "``"))]
    assert hits and all(h.startswith("pptc/core/kernels.py:") for h in hits), hits


@pytest.mark.parametrize("what, planted", [
    ("kappa (6): eps + s^h, h s^(h-1)", "        return 1.0 / (self._eps + sh), self.h * s ** (self.h - 1) / (T * d)"),
    ("kappa (6): eps + s^h, h s^(h-1)", "    return np.where(t < T, h * s ** (h - 1) / (T * (eps + s**h)), 0.0)"),
    ("Gamma of (15): d^(e-1)", "            g, dg = -(d**e) / sg, -e * d ** (e - 1) / sg"),
    ("the ratio (eta/B)^(2m) of (17)-(18)", "        Hm = 1.0 - (eta / B) ** (2 * m)"),
    ("mu of (22): (Hm + 2m w)/Hm^2", "                mu.append((hm + twom * w) / (hm * hm)), chi.append(xi / hm)"),
    ("s = 1 - t/T of (6)", "        s = 1.0 - t / self._T"),
])
def test_the_one_definition_check_finds_the_old_copies(what, planted):
    # the lines the kernels replaced (controller.py, functions.py, constraints.py on main): each is caught
    assert re.compile(FORMULAS[what]).search(planted)
