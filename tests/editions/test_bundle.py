"""The reproduction bundle as built (issue 15): it holds what it promises, its notebooks' checked outputs equal the
stored ones, and every page carries the stamp of the commit and pptc source it was built from.

Reads ``$PPTC_BUILD_DIR`` (default ``_build``): ``html/pptc-book-reproduction.zip`` (``python tools/bundle.py``,
after ``bash tools/book.sh build`` and ``python -m pptc reproduce all --out out``) and ``html/book/*.html``.
A missing artifact fails, naming the command that makes it.
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import re
import subprocess
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("bundle", ROOT / "tools" / "bundle.py")
bundle = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bundle)


@pytest.fixture(scope="module")
def archive(bundle_path):
    with zipfile.ZipFile(bundle_path) as z:
        names = z.namelist()
        tops = {n.split("/", 1)[0] for n in names}
        assert len(tops) == 1, f"the bundle must hold one folder on top; it holds {sorted(tops)}"
        (top,) = tops
        members = {n.split("/", 1)[1]: z.read(n) for n in names if not n.endswith("/")}
    return top, members


@pytest.fixture(scope="module")
def manifest(archive):
    return json.loads(archive[1]["MANIFEST.json"])


def _head() -> str:
    done = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    assert done.returncode == 0, f"git rev-parse HEAD failed in {ROOT}: {done.stderr}"
    return done.stdout.strip()


def test_the_bundle_is_of_this_commit_and_this_pptc_source(archive, manifest):
    from pptc.studies.sweeps import source_hash

    top, _ = archive
    assert manifest["format"] == bundle.FORMAT
    assert manifest["commit"] == _head(), (manifest["commit"], _head())
    assert top == f"pptc-book-reproduction-{_head()[:7]}"
    assert manifest["pptc_source_hash"] == source_hash()
    assert isinstance(manifest["dirty"], bool)
    assert re.fullmatch(r"\d{4}-\d\d-\d\d", manifest["build_date_utc"])


def test_the_manifest_lists_every_file_with_its_size_and_sha256(archive, manifest):
    _, members = archive
    listed = {f["path"]: f for f in manifest["files"]}
    assert len(listed) == len(manifest["files"]), "a file is listed twice"
    assert set(listed) == set(members) - {"MANIFEST.json"}
    for name, data in members.items():
        if name == "MANIFEST.json":
            continue
        assert listed[name]["size"] == len(data), name
        assert listed[name]["sha256"] == hashlib.sha256(data).hexdigest(), name


def test_one_executed_notebook_per_notebook_page_of_the_toc(archive):
    _, members = archive
    pages = bundle.toc_notebooks(ROOT)
    got = sorted(n[len("notebooks/"):-len(".ipynb")] for n in members if n.startswith("notebooks/") and n.endswith(".ipynb"))
    assert got == sorted(pages)
    for page in pages:
        nb = json.loads(members[f"notebooks/{page}.ipynb"])
        code = [c for c in nb["cells"] if c["cell_type"] == "code"]
        assert code and all(c.get("execution_count") for c in code), f"{page}: a code cell was not executed"
        assert any(c.get("outputs") for c in code), f"{page}: no outputs"


def test_the_data_of_every_paper_figure(archive):
    _, members = archive
    for fig in bundle.FIGURES:
        record = json.loads(members[f"figures/{fig}.json"])
        assert record["figure"] == fig
        for name in (f"figures/{fig}.png", f"figures/{fig}.pdf", f"figures/{fig}_caption.md"):
            assert members.get(name), f"{name} missing or empty"
        for run in record["runs"]:
            if run.get("csv"):
                rows = members[f"figures/{run['csv']}"].decode().splitlines()
                assert rows[0].startswith("t,") and len(rows) - 1 == run["csv_rows"], (fig, run["name"])
    simulated = [f for f in bundle.FIGURES if json.loads(members[f"figures/{f}.json"])["kind"] == "simulation"]
    assert len(simulated) == 10, simulated  # Figs. 3-12


def test_the_sweep_tables_of_this_pptc_source(archive, manifest):
    from pptc.studies import sweepstudy
    from pptc.studies.sweeps import source_hash, table_path

    _, members = archive
    want = {name: table_path(spec, ".").name for name, spec in sweepstudy.book_specs().items()}
    assert manifest["sweeps"] == want
    have = sorted(n for n in members if n.startswith("sweeps/"))
    assert have == sorted(f"sweeps/{t}" for t in want.values())
    for name, table in want.items():
        lines = members[f"sweeps/{table}"].decode().splitlines()
        meta = json.loads(lines[1].removeprefix("# meta: "))
        assert meta["source_hash"] == source_hash(), f"{table} ({name}) is not of this pptc source"
        rows = [ln for ln in lines if ln and not ln.startswith("#")][1:]  # below the header
        assert len(rows) == meta["spec"]["points"], f"{table} ({name}): {len(rows)} of {meta['spec']['points']} runs"


def test_the_environment(archive):
    _, members = archive
    freeze = members["environment/pip-freeze.txt"].decode()
    assert re.search(r"^numpy==", freeze, flags=re.M) and re.search(r"^scipy==", freeze, flags=re.M)
    info = json.loads(members["environment/platform.json"])
    assert info["python"]["version"] and info["os"]["platform"] and info["cpu"]["os_cpu_count"] >= 1
    assert members["environment/os-release.txt"].strip()
    assert b"numpy.show_config()" in members["environment/numpy-scipy-config.txt"]


def test_the_readme_follows_a_number_that_the_page_printed(archive, manifest):
    _, members = archive
    text = members["README.md"].decode()
    assert manifest["commit"] in text and manifest["pptc_source_hash"] in text
    printed = re.search(r"^The page \*Example 1\* prints.*?```\n(.*?)```", text, flags=re.S | re.M).group(1)
    cell = int(re.search(r"notebooks/example1\.ipynb`, cell (\d+)", text).group(1))
    nb = json.loads(members["notebooks/example1.ipynb"])
    outputs = dict((k, out) for k, _, out in bundle.checked_outputs(nb))
    assert outputs[cell].startswith(printed), (outputs[cell], printed)


def test_the_bundles_checked_outputs_equal_the_stored_ones(archive):
    _, members = archive
    differ = []
    for page in bundle.toc_notebooks(ROOT):
        built = bundle.checked_outputs(json.loads(members[f"notebooks/{page}.ipynb"]))
        stored = bundle.checked_outputs(json.loads((ROOT / "book" / f"{page}.ipynb").read_text()))
        assert [(k, src) for k, src, _ in built] == [(k, src) for k, src, _ in stored], f"{page}: other checked cells"
        differ += [f"{page} cell {k}:\n  built:  {b!r}\n  stored: {s!r}"
                   for (k, _, b), (_, _, s) in zip(built, stored) if b != s]
    assert not differ, "checked outputs differ:\n" + "\n".join(differ)


def test_every_page_carries_the_stamp_and_the_download_links(site_dir, manifest):
    from pptc.studies.sweeps import source_hash

    commit = _head()[:7] + (" + uncommitted changes" if manifest["dirty"] else "")
    want = (f'<p class="pptc-stamp">Built from commit <code>{commit.split()[0]}</code>'
            f'{commit[7:]} (pptc source <code>{source_hash()[:12]}</code>) on {manifest["build_date_utc"]}</p>')
    pages = sorted((site_dir / "book").glob("*.html"))
    assert {p.stem for p in pages} == set(bundle.toc_pages(ROOT)), "the built pages are not the toc's"
    bad = []
    for page in pages:
        html = page.read_text()
        stamps = re.findall(r'<p class="pptc-stamp">.*?</p>', html)
        if stamps != [want]:
            bad.append(f"{page.name}: {stamps}")
        for link in ('href="../pptc-book.pdf"', 'href="../pptc-book-reproduction.zip"'):
            if link not in html:
                bad.append(f"{page.name}: no {link}")
    assert not bad, f"want {want}:\n" + "\n".join(bad)
