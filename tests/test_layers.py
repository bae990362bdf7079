"""pptc stands in floors (issue 13): each module imports only from its own floor and the floors below it, and the
floors under the presentation know nothing of the book.

The floors, lowest first (a folder of pptc/ each; pptc/__init__.py and pptc/__main__.py stand on top)::

    core      the paper's equations          imports nothing of pptc outside core/
    sim       running a law                  core
    paper     the paper's cases, arguments   core, sim
    studies   many runs                      core, sim, paper
    verdicts  the claims registry            core, sim, paper, studies
    present   what the book shows            every floor below

Rule 1 (imports): every ``import``/``from ... import`` of a pptc module (at the top or inside a function, relative or
absolute) names a module of the module's own floor or of a floor below; the library writes floor paths
(``pptc.paper.scenarios``), never the flat names kept for the book (``pptc.scenarios``); the package root is
imported only for ``__version__``; ``importlib.import_module`` with a computed name is listed in DYNAMIC.

Rule 2 (the book): no module of core, sim, paper, studies or verdicts names a notebook (".ipynb"), the book's table
of contents ("_toc.yml"), a test file ("tests/", "test_*.py") in a string that is not a docstring, or passes a book
page as ``page=``/``shown_on=``; what does today is in BOOK_KNOWLEDGE, with the reason, for phase 2 to remove.

The checker is tested on fake trees and on a copy of pptc/ with a planted import, so that it can fail.
"""
from __future__ import annotations

import ast
import re
import shutil
from pathlib import Path

import pytest

import pptc

ROOT = Path(__file__).resolve().parents[1]
FLOORS = ("core", "sim", "paper", "studies", "verdicts", "present")
TOP = len(FLOORS)  # pptc/__init__.py, pptc/__main__.py
UNAWARE = FLOORS[:FLOORS.index("present")]  # floors that must not know the book

# Rule 1: imports by computed name, which the ast cannot resolve: {file: why}
DYNAMIC = {
    "pptc/__init__.py": "the finder of the flat names (pptc.FLAT_NAMES) imports pptc.<floor>.<name> for the book",
    "pptc/present/notation_check.py": "resolve() checks the names of the NOTATION table that the problem page "
                                      "prints ('pptc.functions.kappa', 'pptc.scenarios.SIGMA', ...: the book's flat "
                                      "names, imported only when a name is checked)",
}

# Rule 2: modules below present/ that still know the book, {file: why}; phase 2 of issue 13 empties this.
BOOK_KNOWLEDGE = {
}

BOOK_TEXT = re.compile(r"\.ipynb|_toc\.yml|(?<![\w/])tests/|\btest_\w+\.py")
PAGE_KEYWORDS = ("page", "shown_on")


# --------------------------------------------------------------------------- the checker
def floor_of(rel: str) -> int | None:
    """The floor of ``pptc/<floor>/...py`` (TOP for the package's own files), None outside every floor."""
    parts = Path(rel).parts
    if len(parts) == 2:
        return TOP
    return FLOORS.index(parts[1]) if parts[1] in FLOORS else None


def module_name(rel: str) -> str:
    parts = list(Path(rel).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(rel: str, tree: ast.AST):
    """(line, imported module, source text) of every pptc import of the module at ``rel``."""
    mod = module_name(rel)
    package = mod if rel.endswith("__init__.py") else mod.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "pptc" or a.name.startswith("pptc."):
                    yield node.lineno, a.name, ast.unparse(node)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not (target == "pptc" or target.startswith("pptc.")):
                continue
            if node.module is None or target in ("pptc",) + tuple(f"pptc.{f}" for f in FLOORS):
                # ``from .. import x`` / ``from pptc.paper import scenarios``: x may be a module
                for a in node.names:
                    is_module = target != "pptc" or a.name in FLOORS + ("__version__", "__main__") or \
                        a.name in pptc.FLAT_NAMES
                    yield node.lineno, f"{target}.{a.name}" if is_module else target, ast.unparse(node)
            else:
                yield node.lineno, target, ast.unparse(node)


def import_violations(rel: str, tree: ast.AST, floors=FLOORS, flat=None) -> list[str]:
    """Sentences naming module, import and rule, for every import of ``rel`` that breaks rule 1."""
    flat = pptc.FLAT_NAMES if flat is None else flat
    own = floor_of(rel)
    out = []
    for line, target, text in imports(rel, tree):
        parts = target.split(".")
        where = f"{rel}:{line}: `{text}`"
        if len(parts) == 1 or parts[1] == "__init__":
            out.append(f"{where} imports the package root pptc; a module imports the floor that defines the name")
        elif parts[1] == "__version__":
            continue  # the root's metadata, defined before anything is imported
        elif parts[1] in ("__main__",):
            out.append(f"{where} imports the command line, which stands above every floor")
        elif parts[1] in floors:
            t = floors.index(parts[1])
            if own is not None and t > own:
                mine = "the package root" if own == TOP else f"{floors[own]}/"
                allowed = ", ".join(floors[:own + 1]) if own < TOP else "every floor"
                out.append(f"{where} reaches up from {mine} to {parts[1]}/; {mine} may import {allowed}")
        elif parts[1] in flat:
            out.append(f"{where} uses the flat name pptc.{parts[1]} (kept for the book and the README); the library "
                       f"writes pptc.{flat[parts[1]]}.{parts[1]}")
        else:
            out.append(f"{where} imports {target}, which is on no floor")
    return out


def dynamic_imports(tree: ast.AST) -> list[int]:
    """Lines of importlib.import_module/__import__ calls whose name is not a literal."""
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name in ("import_module", "__import__") and not (node.args and isinstance(node.args[0], ast.Constant)):
                lines.append(node.lineno)
    return lines


def _docstrings(tree: ast.AST) -> set:
    """ids of the string constants that are docstrings (of a module, class, function, or after an assignment)."""
    out = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if not isinstance(body, list):
            continue
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and body and \
                isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
            out.add(id(body[0].value))
        for a, b in zip(body, body[1:]):
            if isinstance(a, (ast.Assign, ast.AnnAssign)) and isinstance(b, ast.Expr) and \
                    isinstance(b.value, ast.Constant):
                out.add(id(b.value))
    return out


def book_knowledge(rel: str, tree: ast.AST) -> list[str]:
    """Sentences naming each place where the module at ``rel`` names a notebook, the toc, a test file or a page."""
    docs = _docstrings(tree)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            m = BOOK_TEXT.search(node.value)
            if m:
                out.append(f"{rel}:{node.lineno}: names {m.group(0)!r} in {node.value[:60]!r}")
        elif isinstance(node, ast.keyword) and node.arg in PAGE_KEYWORDS and isinstance(node.value, ast.Constant):
            out.append(f"{rel}:{node.lineno}: passes the book page {node.arg}={node.value.value!r}")
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and \
                node.target.id in PAGE_KEYWORDS and isinstance(node.value, ast.Constant):
            out.append(f"{rel}:{node.lineno}: a field {node.target.id} = {node.value.value!r} names a book page")
    return out


def check_tree(root: Path) -> dict:
    """Rule 1 and rule 2 over every module of ``root``/pptc: {"imports", "dynamic", "book", "outside"}."""
    rep = {"imports": [], "dynamic": {}, "book": {}, "outside": []}
    for f in sorted((root / "pptc").rglob("*.py")):
        if "__pycache__" in f.parts:
            continue
        rel = f.relative_to(root).as_posix()
        if floor_of(rel) is None:
            rep["outside"].append(rel)
            continue
        tree = ast.parse(f.read_text(encoding="utf-8"), rel)
        rep["imports"] += import_violations(rel, tree)
        if dyn := dynamic_imports(tree):
            rep["dynamic"][rel] = dyn
        if Path(rel).parts[1] in UNAWARE and (hits := book_knowledge(rel, tree)):
            rep["book"][rel] = hits
    return rep


@pytest.fixture(scope="module")
def report():
    return check_tree(ROOT)


# --------------------------------------------------------------------------- the library as it is
def test_the_floors_are_the_packages_own():
    assert pptc.FLOORS == FLOORS
    assert sorted(p.name for p in (ROOT / "pptc").iterdir() if p.is_dir() and p.name != "__pycache__") == \
        sorted(FLOORS)
    assert sorted(p.name for p in (ROOT / "pptc").glob("*.py")) == ["__init__.py", "__main__.py"]


def test_every_module_stands_on_a_floor(report):
    assert report["outside"] == []


def test_no_module_imports_from_a_floor_above_its_own(report):
    assert report["imports"] == [], "\n".join(report["imports"])


def test_every_import_by_computed_name_is_listed(report):
    assert set(report["dynamic"]) == set(DYNAMIC), report["dynamic"]


def test_the_floors_below_present_know_no_book_but_the_listed(report):
    extra = {rel: hits for rel, hits in report["book"].items() if rel not in BOOK_KNOWLEDGE}
    assert extra == {}, "\n".join(h for hits in extra.values() for h in hits)
    # an entry whose module no longer knows the book is struck, so the list only shrinks
    stale = sorted(set(BOOK_KNOWLEDGE) - set(report["book"]))
    assert stale == [], f"BOOK_KNOWLEDGE lists {stale}, which know no book now: strike them"


def test_the_flat_names_are_the_floor_modules_themselves():
    import importlib

    for name, floor in pptc.FLAT_NAMES.items():
        assert importlib.import_module(f"pptc.{name}") is importlib.import_module(f"pptc.{floor}.{name}"), name
    assert callable(pptc.simulate) and pptc.simulate is importlib.import_module("pptc.sim.simulate").simulate
    # ``import pptc`` alone gives the attributes it gave before the floors (the book writes pptc.functions.kappa)
    for name in ("functions", "fuzzy", "systems", "constraints", "controller", "metrics"):
        assert getattr(pptc, name) is importlib.import_module(f"pptc.{pptc.FLAT_NAMES[name]}.{name}"), name
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("pptc.no_such_module")


# --------------------------------------------------------------------------- the checker can fail
def _tree(tmp_path, files: dict) -> Path:
    for rel, src in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(src)
    return tmp_path


def test_checker_names_module_import_and_rule(tmp_path):
    root = _tree(tmp_path, {
        "pptc/__init__.py": "", "pptc/core/__init__.py": "", "pptc/sim/__init__.py": "",
        "pptc/present/__init__.py": "", "pptc/paper/__init__.py": "",
        "pptc/core/functions.py": "def f():\n    from ..present.figures import draw\n",
        "pptc/sim/simulate.py": "from ..core.functions import f\nfrom . import metrics\nfrom .. import __version__\n",
        "pptc/sim/metrics.py": "from pptc.scenarios import RUNS\nimport pptc.paper.scenarios\n",
        "pptc/paper/scenarios.py": "from .. import sim\nfrom pptc import PPTC\nimport pptc.nowhere\n",
    })
    rep = check_tree(root)
    msgs = "\n".join(rep["imports"])
    assert "pptc/core/functions.py:2: `from ..present.figures import draw` reaches up from core/ to present/; " \
           "core/ may import core" in msgs
    assert "pptc/sim/metrics.py:1: `from pptc.scenarios import RUNS` uses the flat name pptc.scenarios" in msgs
    assert "pptc/sim/metrics.py:2: `import pptc.paper.scenarios` reaches up from sim/ to paper/; " \
           "sim/ may import core, sim" in msgs
    assert "pptc/paper/scenarios.py:2: `from pptc import PPTC` imports the package root pptc" in msgs
    assert "pptc/paper/scenarios.py:3: `import pptc.nowhere` imports pptc.nowhere, which is on no floor" in msgs
    assert not any("simulate.py" in m for m in rep["imports"])  # below, sideways and __version__ are fine
    assert not any("`from .. import sim`" in m for m in rep["imports"])  # paper may import sim
    assert len(rep["imports"]) == 5, msgs


def test_checker_finds_a_planted_import_in_a_copy_of_the_library(tmp_path):
    shutil.copytree(ROOT / "pptc", tmp_path / "pptc", ignore=shutil.ignore_patterns("__pycache__"))
    assert check_tree(tmp_path)["imports"] == []
    with open(tmp_path / "pptc" / "sim" / "metrics.py", "a") as fh:
        fh.write("\n\ndef _planted():\n    from ..verdicts import claims\n    return claims\n")
    got = check_tree(tmp_path)["imports"]
    assert len(got) == 1 and got[0].startswith("pptc/sim/metrics.py:") and \
        "`from ..verdicts import claims` reaches up from sim/ to verdicts/; sim/ may import core, sim" in got[0], got


def test_checker_finds_book_knowledge_but_not_in_docstrings(tmp_path):
    root = _tree(tmp_path, {
        "pptc/studies/a.py": '"""Read by book/parameters.ipynb and tests/test_a.py."""\n'
                             'X = 1\n"""the table of parameters.ipynb"""\n'
                             'PAGE = "parameters.ipynb"\nT = f"{X}::tests/test_a.py"\n'
                             'def f(**k):\n    return k\nf(shown_on="claims", page="parameters", target="watch")\n',
        "pptc/studies/b.py": "from dataclasses import dataclass\n@dataclass\nclass C:\n    page: str = 'claims'\n",
        "pptc/present/c.py": 'P = "claims.ipynb"\n',
    })
    rep = check_tree(root)
    a = rep["book"]["pptc/studies/a.py"]
    assert [h.split(":")[1] for h in a] == ["4", "5", "8", "8"], a
    assert "names '.ipynb'" in a[0] and "names 'tests/'" in a[1]
    assert any("page='parameters'" in h for h in a) and any("shown_on='claims'" in h for h in a)
    assert rep["book"]["pptc/studies/b.py"] == ["pptc/studies/b.py:4: a field page = 'claims' names a book page"]
    assert "pptc/present/c.py" not in rep["book"]  # the presentation floor may know its book


def test_checker_lists_imports_by_computed_name(tmp_path):
    root = _tree(tmp_path, {"pptc/core/a.py": "import importlib\nimportlib.import_module('json')\n"
                                              "def f(n):\n    return importlib.import_module(f'pptc.{n}')\n"})
    assert check_tree(root)["dynamic"] == {"pptc/core/a.py": [4]}
