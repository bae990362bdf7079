"""Every bad input refused clearly: a ValueError whose message names the argument and shows the
value (issue 6, section 2); every real number type users pass accepted."""
from __future__ import annotations

import math
import re
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

import pptc
from pptc import (EXAMPLE1_REFERENCE, PPTC, Constant, Custom, ExpApproach, FunctionReference, FuzzyBasis,
                  HighOrderSystem, Hyperbolic, PiecewiseReference, PPTCParams, Sinusoid, StateConstraint,
                  SumOfSines, deferred, example1, full_state, funnel, intermittent, simulate, unconstrained)
from pptc.core import functions as F
from pptc.core.baselines import Ref47, Ref47Params
from pptc.sim.simulate import MAX_DENSE_LEVELS, MAX_SAMPLES, METHODS, sample_grid, validate_x0

EX1 = example1()


def _ctrl(**kw):
    return PPTC(EX1, PPTCParams(g_lower=0.1, **kw), None, EXAMPLE1_REFERENCE)


# --------------------------------------------------------------------------- number types
@pytest.mark.parametrize("v, shown", [
    (True, "True"), (False, "False"), ("4", "'4'"), (None, "None"), (2 + 1j, r"\(2\+1j\)"), ([4.0], r"\[4\.0\]"),
    (np.bool_(True), "np.True_"), (np.complex128(1j), "np.complex128"), (b"4", "b'4'"),
])
def test_T_refuses_what_is_not_a_real_number(v, shown):
    with pytest.raises(ValueError, match=rf"`T` must be a real number .*; got T={shown}"):
        PPTCParams(T=v)


@pytest.mark.parametrize("v", [np.int64(4), np.int32(4), np.float32(4.0), np.float64(4.0), Fraction(4), Decimal("4"),
                               4, 4.0, np.array(4.0)])
def test_every_real_number_type_is_accepted_and_stored_as_float(v):
    p = PPTCParams(T=v, eps=np.float32(1e-4), c=Fraction(25), g_lower=Decimal("0.5"), m=np.int64(2), h=np.int64(2))
    assert p.T == 4.0 and type(p.T) is float
    assert type(p.eps) is float and type(p.c) is float and type(p.g_lower) is float
    assert p.m == 2 and type(p.m) is int and type(p.h) is int
    assert PPTC(EX1, p, None, EXAMPLE1_REFERENCE).params.T == 4.0


@pytest.mark.parametrize("p, ok", [(np.int64(3), True), (Fraction(3), True), (np.float64(3.0), True), ("5/3", True),
                                   (Decimal("3"), True), (np.float32(3.0), True), (True, False), (np.int64(2), False)])
def test_exponents_of_every_type(p, ok):
    if ok:
        assert F.odd_exponent(p) in (3, Fraction(5, 3))
    else:
        with pytest.raises(ValueError, match=rf"`p` must .*; got p={re.escape(repr(p))}\."):
            F.odd_exponent(p)


def test_bool_is_not_an_exponent_or_an_order():
    with pytest.raises(ValueError, match=r"`p\[1\]` .*got p\[1\]=True\."):
        HighOrderSystem(f=EX1.f, g=EX1.g, p=(1, True))
    with pytest.raises(ValueError, match=r"`q` must be a positive integer; got q=True\."):
        StateConstraint(Constant(1.0), Constant(1.0), ((1, 2),), q=True)
    with pytest.raises(ValueError, match=r"`m` must be a positive integer; got m=True\."):
        PPTCParams(m=True)


# --------------------------------------------------------------------------- sequences where a tuple is due
def test_bare_callable_where_a_tuple_is_expected():
    with pytest.raises(ValueError, match=r"`f` must be a sequence of callables f_i\(x\), one per state \(write "
                                         r"f=\(f_1,\) for n = 1\); got a single callable f=<function"):
        HighOrderSystem(f=lambda x: 0.0, g=(lambda x: 1.0,), p=(1,))
    with pytest.raises(ValueError, match=r"`g` must be a sequence .*got a single callable g="):
        HighOrderSystem(f=(lambda x: 0.0,), g=lambda x: 1.0, p=(1,))
    with pytest.raises(ValueError, match=r"`p` must be a sequence of exponents p_i.*got p=1\."):
        HighOrderSystem(f=(lambda x: 0.0,), g=(lambda x: 1.0,), p=1)
    with pytest.raises(ValueError, match=r"`constraints` must be a sequence of 2 StateConstraint .*single"):
        PPTC(EX1, PPTCParams(g_lower=0.1), full_state(Constant(1.0), Constant(1.0)), EXAMPLE1_REFERENCE)


@pytest.mark.parametrize("g_lower, match", [
    (-1.0, r"`g_lower` \(the known lower bound of \|g_i\|, Assumption 2\) must be positive and finite, or None when "
           r"unknown; got g_lower=-1\.0\."),
    (math.nan, r"got g_lower=nan\."), (math.inf, r"got g_lower=inf\."), (0, r"got g_lower=0\."),
    (True, r"`g_lower` must be a real number .*got g_lower=True"),
])
def test_system_g_lower_validated(g_lower, match):
    with pytest.raises(ValueError, match=match):
        HighOrderSystem(f=EX1.f, g=EX1.g, p=(1, 3), g_lower=g_lower)


# --------------------------------------------------------------------------- boundaries, constraints, references
@pytest.mark.parametrize("make, match", [
    (lambda: Constant("1"), r"`c` must be a real number .*got c='1'"),
    (lambda: Sinusoid(2.0, True), r"`amp` must be a real number .*got amp=True"),
    (lambda: ExpApproach(1.0, 0.5, None), r"`base` must be a real number .*got base=None"),
    (lambda: Hyperbolic(0.1, 1j), r"`amp` must be a real number .*got amp=1j"),
    (lambda: Custom(2.0, math.cos), r"`value` must be a callable of t; got value=2\.0\."),
    (lambda: Custom(math.sin, math.cos, label=5), r"`label` must be a string; got label=5\."),
    (lambda: StateConstraint(2.0, Constant(1.0), ((0, 1),)), r"`lower` must be a Boundary .*got lower=2\.0\."),
    (lambda: StateConstraint(Constant(1.0), Constant(1.0), ((0, 1),), sigma=(0.1, 0.1, 0.1)),
     r"`sigma` must be one number or 2 numbers .*got sigma=\(0\.1, 0\.1, 0\.1\)\."),
    (lambda: deferred(Constant(1.0), Constant(1.0), "1"), r"`t0` must be a real number .*got t0='1'"),
    (lambda: funnel(Constant(1.0), Constant(1.0), -1.0), r"`t0` of a funnel must be finite and >= 0; got t0=-1\.0\."),
    (lambda: SumOfSines((1.0,), ("a",)), r"`freqs` must be a real number .*got freqs='a'"),
    (lambda: SumOfSines((1.0,), (1.0,), phases=(0.0, 1.0)), r"`phases` must hold one phase per sine \(1\); got "
                                                            r"phases=\(0\.0, 1\.0\)\."),
    (lambda: SumOfSines((1.0,), (1.0,), breaks=(3.0, 1.0)), r"`breaks` must be increasing times >= 0; got "
                                                            r"breaks=\(3\.0, 1\.0\)\."),
    (lambda: FunctionReference(math.sin, 1.0), r"`derivative` must be a callable of t; got derivative=1\.0\."),
    (lambda: PiecewiseReference((EXAMPLE1_REFERENCE, "x"), (1.0,)), r"`pieces\[1\]` must be a reference .*got 'x'\."),
    (lambda: PPTC(EX1, PPTCParams(g_lower=0.1), None, 3.0), r"`reference` must be a pptc\.Reference .*got "
                                                            r"reference=3\.0\."),
    (lambda: PPTC("sys", PPTCParams(), None, EXAMPLE1_REFERENCE), r"`system` must be a pptc\.HighOrderSystem; got "
                                                                  r"system='sys'\."),
    (lambda: PPTC(EX1, {"T": 4}, None, EXAMPLE1_REFERENCE), r"`params` must be a PPTCParams; got params=\{'T': 4\}\."),
])
def test_constructors_refuse_by_name(make, match):
    with pytest.raises(ValueError, match=match):
        make()


@pytest.mark.parametrize("width, match", [
    (0.0, r"`width` must be positive and finite; got width=0\.0\."),
    (math.nan, r"`width` must be positive and finite; got width=nan\."),
    (1e-300, r"`width` must lie in \[1e-150, 1e\+150\] .*got width=1e-300\."),
    ((1.0, 2.0), r"`width` must be one number or one per rule \(7\); got width=\(1\.0, 2\.0\)\."),
    ((1.0,) * 6 + (-1.0,), r"`width` must be positive and finite; got width=\(1\.0, .*-1\.0\)\."),
    ("2", r"`width` must hold real numbers .*got width='2'\."),
])
def test_fuzzy_width_refused(width, match):
    with pytest.raises(ValueError, match=match):
        FuzzyBasis(width=width)


# --------------------------------------------------------------------------- public helpers
@pytest.mark.parametrize("call, match", [
    (lambda: F.stretch(1.0, [(5, 6), (2, 3)]), r"`intervals` must be ordered and disjoint; intervals\[1\]=\(2, 3\)"),
    (lambda: F.stretch(1.0, [(2, 5), (4, 6)]), r"`intervals` must be ordered and disjoint; intervals\[1\]=\(4, 6\)"),
    (lambda: F.stretch(1.0, [(3, 2)]), r"`intervals\[0\]` has t_e < t_s; got \(3, 2\)\."),
    (lambda: F.stretch(1.0, [(2, 3)], sigma=(0.1, 0.1, 0.1)), r"`sigma` must be one number or 2 numbers"),
    (lambda: F.stretch(1.0, [(2, 3)], q=True), r"`q` \(the exponent 2q of \(15\)\) must be a positive integer; got "
                                               r"q=True\."),
    (lambda: F.stretch("a", [(2, 3)]), r"`t` must hold real numbers .*got t='a'|`t` must hold real numbers"),
    (lambda: F.nmf_inverse(0.5, -1.0, 1.0, 1.0), r"`S` \(the stretching function \(15\)\) must lie in \[0, 1\]; got "
                                                 r"S=-1\.0\."),
    (lambda: F.nmf_inverse(0.5, 1.0, 1.0, 0.0), r"`H` \(a boundary of \(2\)\) must be positive where S > 0 .*got "
                                                r"H=0\.0\."),
    (lambda: F.nmf_inverse(0.5, 1.0, 0.0, 1.0), r"`L` \(a boundary of \(2\)\) must be positive where S > 0"),
    (lambda: F.nmf_inverse(math.nan, 1.0, 1.0, 1.0), r"`chi` must not be NaN; got chi=nan\."),
    (lambda: F.nmf(0.5, 1.0, -1.0, 1.0), r"`L` \(a boundary of \(2\)\) .*got L=-1\.0\."),
    (lambda: F.nmf_product(0.5, 2.0, 1.0, 1.0), r"`S` .*got S=2\.0\."),
    (lambda: F.nmf(0.5, 1.0, 1.0, 1.0, m=0), r"`m` \(the NMF exponent 2m of \(17\)\) must be a positive integer; got "
                                            r"m=0\."),
    (lambda: pptc.basis(np.zeros(2), np.zeros((3, 2)), 0.0), r"`widths` must be positive and finite; got widths=0\.0"),
    (lambda: pptc.basis(np.zeros(2), np.zeros((3, 2)), math.nan), r"`widths` must be positive and finite"),
    (lambda: pptc.basis_norm2(np.zeros(3), np.zeros((3, 2)), 1.0), r"`Z` must have d = 2 entries along its last axis"),
    (lambda: F.kappa(1.0, True, 1e-4), r"`T` must be a real number .*got T=True"),
    (lambda: F.kappa(1.0, 4.0, 1e-4, h=0), r"`h` \(the exponent of \(6\)\) must be a positive integer; got h=0\."),
    (lambda: F.kappa_dot(1.0, 4.0, "x"), r"`eps` must be a real number .*got eps='x'"),
    (lambda: F.Psi(0.1, 0.5, -1.0), r"`a` must be positive and finite; got a=-1\.0\."),
    (lambda: pptc.lemma4_sigma(3, 3, 0.0), r"`nu_i` must be positive and finite; got nu_i=0\.0\."),
])
def test_public_helpers_refuse_by_name(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_helpers_accept_what_they_did_before():
    S = F.stretch(np.linspace(0, 8, 9), [(np.int64(2), 3), (5, None)], Fraction(1, 100), np.int64(2))
    assert np.all((S >= 0) & (S <= 1))
    # a zero boundary where S = 0 is no bound at all (Example 1's H_2(0) = 0 before x_2's interval)
    assert F.nmf(0.5, 0.0, 1.0, 0.0) == 0.5
    assert F.nmf_inverse(np.inf, 0.5, 1.0, 1.0) == pytest.approx(2.0)


# --------------------------------------------------------------------------- simulate's options
@pytest.mark.parametrize("kw, match", [
    (dict(method="RK99"), r"`method` must be one of LSODA, Radau, BDF, RK45, RK23, DOP853; got method='RK99'\."),
    (dict(method="radau"), r"got method='radau'\."),
    (dict(escape_limit=-1.0), r"`escape_limit` must be positive and finite; got escape_limit=-1\.0\."),
    (dict(escape_limit=math.nan), r"`escape_limit` must be positive and finite; got escape_limit=nan\."),
    (dict(rtol=math.nan), r"`rtol` must lie in \(0, 1\); got rtol=nan\."),
    (dict(rtol=0.0), r"`rtol` must lie in \(0, 1\); got rtol=0\.0\."),
    (dict(atol=-1e-8), r"`atol` must be positive and finite; got atol=-1e-08\."),
    (dict(dense_levels=400), rf"`dense_levels` must be an integer in 0\.\.{MAX_DENSE_LEVELS}; got dense_levels=400\."),
    (dict(dense_levels=-1), r"`dense_levels` must be an integer in 0\.\.8; got dense_levels=-1\."),
    (dict(dense_levels=True), r"`dense_levels` must be an integer in 0\.\.8; got dense_levels=True\."),
    (dict(max_step=0.0), r"`max_step` must be positive \(inf for no limit\); got max_step=0\.0\."),
    (dict(max_step=math.nan), r"`max_step` must be positive .*got max_step=nan\."),
    (dict(near_boundary=1.5), r"`near_boundary` \(a mapping margin Hm_i\) must lie in \(0, 1\); got near_boundary=1\.5"),
    (dict(boundary_tol=-1e-9), r"`boundary_tol` \(a mapping margin Hm_i\) must lie in \[0, 1\); got "
                               r"boundary_tol=-1e-09\."),
    (dict(max_nfev=0), r"`max_nfev` must be a positive integer; got max_nfev=0\."),
    (dict(max_nfev=1.5), r"`max_nfev` must be a positive integer; got max_nfev=1\.5\."),
    (dict(stall_nfev=None), r"`stall_nfev` must be a positive integer; got stall_nfev=None\."),
    (dict(dt="0.01"), r"`dt` must be a real number .*got dt='0\.01'"),
])
def test_simulate_options_validated(kw, match):
    with pytest.raises(ValueError, match=match):
        simulate(_ctrl(), (0.5, 0.0), 1.0, **kw)


def test_t_final_refused_before_allocating():
    with pytest.raises(ValueError, match=rf"`t_final` / `dt` gives 100000000000405 output samples, more than "
                                         rf"MAX_SAMPLES = {MAX_SAMPLES}; got t_final=1000000000000\.0, dt=0\.01"):
        simulate(_ctrl(), (0.5, 0.0), 1e12)
    with pytest.raises(ValueError, match=r"`t_final` must be a real number .*got t_final=True"):
        simulate(_ctrl(), (0.5, 0.0), True)
    with pytest.raises(ValueError, match=r"`dense_levels` must be an integer in 0\.\.8; got dense_levels=400\."):
        sample_grid(1.0, 0.01, 400)


def test_every_method_name_is_a_solver():
    assert METHODS == ("LSODA", "Radau", "BDF", "RK45", "RK23", "DOP853")
    res = simulate(_ctrl(), (0.5, 0.0), 0.3, method="RK23")
    assert res.status == "ok"


@pytest.mark.parametrize("x0, match", [
    (("0.5", 0.0), r"`x0` must hold real numbers, one per state; got x0\[0\]='0\.5' \(a str\) in x0=\('0\.5', 0\.0\)\."),
    ((None, 0.0), r"got x0\[0\]=None \(a NoneType\) in x0=\(None, 0\.0\)\."),
    ((0.5, True), r"got x0\[1\]=True \(a bool\)"),
    ((0.5, 1j), r"got x0\[1\]=1j \(a complex\)"),
    ("05", r"got x0\[0\]='05' \(a str\) in x0='05'\."),
    (None, r"got x0\[0\]=None \(a NoneType\) in x0=None\."),
    ((1e300, 0.0), r"`x0` must lie within escape_limit = 1e\+06 in magnitude .*got x0=\[1e\+300, 0\.0\]\."),
])
def test_x0_refused_with_the_real_value(x0, match):
    with pytest.raises(ValueError, match=match):
        simulate(_ctrl(), x0, 1.0)


def test_x0_of_every_real_type():
    np.testing.assert_array_equal(validate_x0([Fraction(1, 2), np.float32(0.25), Decimal("1"), np.int64(2)], 4),
                                  [0.5, 0.25, 1.0, 2.0])
    np.testing.assert_array_equal(validate_x0(np.array([[1], [2]]), 2), [1.0, 2.0])


# --------------------------------------------------------------------------- g_lower: one source of truth
def test_g_lower_defaults_to_the_systems_and_may_not_exceed_it():
    assert PPTCParams().g_lower is None
    assert PPTC(EX1, PPTCParams(), None, EXAMPLE1_REFERENCE).g_lower == 1.0  # example1's known bound
    assert PPTC(EX1, PPTCParams(g_lower=0.1), None, EXAMPLE1_REFERENCE).g_lower == 0.1  # Example 1's scenarios
    own = HighOrderSystem(f=EX1.f, g=EX1.g, p=(1, 3), name="mine")
    assert PPTC(own, PPTCParams(g_lower=0.5), None, EXAMPLE1_REFERENCE).g_lower == 0.5
    with pytest.raises(ValueError, match=r"`g_lower` is None in PPTCParams and the system 'mine' gives no known lower "
                                         r"bound of \|g_i\|"):
        PPTC(own, PPTCParams(), None, EXAMPLE1_REFERENCE)
    with pytest.raises(ValueError, match=r"`g_lower` = 2\.0 of PPTCParams exceeds the known lower bound of \|g_i\| of the "
                                         r"system .*\(HighOrderSystem\.g_lower = 1\.0\); Assumption 2 needs g_lower <= "
                                         r"inf \|g_i\|\."):
        PPTC(EX1, PPTCParams(g_lower=2.0), None, EXAMPLE1_REFERENCE)
    with pytest.raises(ValueError, match=r"`g_lower` = 3\.0 of Ref47Params exceeds"):
        Ref47(example1(1, 1), Ref47Params(T=4.0, g_lower=3.0), EXAMPLE1_REFERENCE)
    assert Ref47(example1(1, 1), Ref47Params(T=4.0), EXAMPLE1_REFERENCE).g_lower == 1.0


def test_design_constants_that_overflow_are_refused():
    with pytest.raises(ValueError, match=r"constants of \(25\) and \(29\) .*`delta`=1e-300"):
        PPTC(EX1, PPTCParams(g_lower=0.1, delta=1e-300), None, EXAMPLE1_REFERENCE)


def test_q_none_cannot_be_evaluated_outside_a_controller():
    c = intermittent(Constant(1.0), Constant(1.0), [(1, 2)])
    with pytest.raises(ValueError, match=r"this StateConstraint has q=None .*call \.resolved\(n\) or pass q"):
        c.S(1.5)
    assert c.resolved(3).q == 3 and c.resolved(3).S(0.5)[0] == pytest.approx(math.exp(-(0.5**6) / 0.01))
    assert unconstrained().S(3.0) == (0.0, 0.0)  # no interval: S = 0 whatever q
