"""pptc.notation: the notation table cannot drift from the code (pptc.present.notation_check resolves its names)."""
from __future__ import annotations

import pytest

from pptc.core import notation as N
from pptc.present.notation_check import resolve
from pptc.paper.scenarios import get_run


@pytest.mark.parametrize("name", sorted({n for e in N.NOTATION for n in e.pptc}))
def test_every_pptc_name_exists(name):
    assert resolve(name) in ("attribute", "field", "argument", "key")


def test_every_signal_is_a_key_of_the_law():
    ctrl = get_run("fig3-variant").build()
    out = ctrl.law(0.0, [5.0, 4.2], [0.1, 0.1], full=True)
    for e in N.NOTATION:
        for s in e.signals:
            assert s in out, (e.symbol, s)


@pytest.mark.parametrize("name, kind", [
    ("pptc.functions.kappa", "attribute"),
    ("pptc.simulate.SimulationResult.x", "field"),
    ("pptc.functions.stretch(sigma)", "argument"),
    ("pptc.systems.E2['S']", "key"),
])
def test_resolve_kinds(name, kind):
    assert resolve(name) == kind


@pytest.mark.parametrize("name", [
    "pptc.functions.no_such_function",
    "pptc.simulate.SimulationResult.no_such_field",
    "pptc.functions.stretch(no_such_argument)",
    "pptc.systems.E2['no_such_key']",
    "pptc.no_such_module.x",
    "pptc.scenarios.SIGMA(x)",  # not callable
])
def test_resolve_refuses_what_does_not_exist(name):
    with pytest.raises(LookupError):
        resolve(name)


def test_resolve_needs_a_pptc_name():
    with pytest.raises(ValueError, match=r"`name` must be a string starting with 'pptc.'; got name='numpy.sin'"):
        resolve("numpy.sin")


def test_entry_validation():
    with pytest.raises(ValueError, match="`pptc` must be a tuple of non-empty strings"):
        N.Entry("x", "a state", "(1)", "pptc.simulate.SimulationResult.x")


def test_table_has_a_row_per_entry_and_balanced_math():
    md = N.markdown_table()
    rows = md.splitlines()
    assert len(rows) == 2 + len(N.NOTATION)
    for r in rows[2:]:
        assert r.count("$") % 2 == 0, r
        assert r.count("|") == 5, r  # no stray pipe inside a cell


def test_the_reused_symbols_are_all_in_the_table():
    symbols = " ".join(e.symbol for e in N.NOTATION)
    for s in [r"\sigma^i_j", r"\sigma_i", r"\mathscr S_i", r"\mathscr P", r"P_i", r"\Pi", r"L_i(t)", r"\mathscr L",
              r"\kappa_1", r"\kappa_2", r"\varrho", r"\rho", r"\nu_i", r"\Xi", r"\psi_i", r"\Psi_i", r"\phi_i",
              r"G_i", r"g_i", r"\chi_i", r"x_i", r"\upsilon_i", r"\mathscr H_i", r"\epsilon", r"\varepsilon"]:
        assert s in symbols, s
    clashes = " ".join(e.clash for e in N.NOTATION)
    assert "friction" in clashes and "inductance" in clashes and "rules of Lemma 2" in clashes


def test_the_core_table_imports_nothing_to_check_its_names():
    # the names are checked from the presentation layer; core/notation.py only holds and renders the table
    import ast
    import inspect as _inspect

    tree = ast.parse(_inspect.getsource(N))
    imported = {a.name for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
                for a in node.names} | {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert "importlib" not in imported and not hasattr(N, "resolve"), imported
