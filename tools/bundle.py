"""Pack the reproduction bundle of a built book: ``_build/html/pptc-book-reproduction.zip``.

Run after the html build (``bash tools/book.sh build``) and after ``python -m pptc reproduce all --out out``::

    python tools/bundle.py [--build _build] [--figures out] [--sweeps DIR] [--out PATH]

The archive holds one folder, ``pptc-book-reproduction-<commit7>/``, with

* ``notebooks/``   every notebook page of ``_toc.yml`` as the build executed it (``_build/jupyter_execute/book``),
                   outputs included, each with its ``.glue.json`` (what myst-nb glued into the text: figures, numbers);
* ``figures/``     every file ``python -m pptc reproduce all`` wrote (JSON record, per-run CSVs, caption, PNG, PDF);
* ``sweeps/``      the sweep pages' tables of this pptc source (``pptc.studies.sweepstudy.book_specs``), each complete;
* ``environment/`` ``pip freeze``, Python, the OS, the CPU, numpy's and scipy's build configuration;
* ``MANIFEST.json`` the commit (and whether the work tree was dirty), the pptc source hash, the build date, the
                   tools' versions, and the size and SHA-256 of every other file;
* ``README.md``    what is in it, and one number followed from a page to its record and CSV.

Nothing is packed from a half: a missing or inconsistent input (no executed notebook of a page, no record of a
figure, a CSV a record names but that is not there, a sweep table missing or incomplete, a build made from
another commit or another pptc source than the work tree's) stops the tool with exit code 1 and a sentence
saying what is missing and which command makes it; the archive is written to a temporary name and renamed
only when complete. Members are in sorted order with the build date as their time stamp, so the same inputs
give the same archive bytes.
"""
from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import importlib.util
import io
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ARCHIVE = "pptc-book-reproduction.zip"
FORMAT = "pptc-book-reproduction 1"
FIGURES = tuple(f"fig{k}" for k in range(1, 13))  # the paper's Figs. 1-12
TOOLS = ("jupyter-book", "sphinx", "myst-nb", "sphinx-book-theme", "nbval", "numpy", "scipy", "matplotlib",
         "control", "ipywidgets", "pptc")


class BundleError(Exception):
    """An input of the bundle is missing or inconsistent: the message says which and how to make it."""


def _load_extension():
    """book/_ext/pptc_book.py, the one home of the provenance (commit, dirty flag, source hash) and the stamp."""
    spec = importlib.util.spec_from_file_location("pptc_book", ROOT / "book" / "_ext" / "pptc_book.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# --------------------------------------------------------------------------- inputs
def toc_pages(root=ROOT) -> list[str]:
    """Every page of ``_toc.yml`` as a name (``"intro"`` for ``book/intro``), in toc order."""
    import yaml

    toc = yaml.safe_load((Path(root) / "_toc.yml").read_text())
    files = [toc["root"]]

    def walk(node):
        if isinstance(node, dict):
            if "file" in node:
                files.append(node["file"])
            for key in ("parts", "chapters", "sections"):
                for child in node.get(key, ()) or ():
                    walk(child)
        elif isinstance(node, list):
            for child in node:
                walk(child)

    walk(toc)
    return [Path(f).with_suffix("").name for f in files]


def toc_notebooks(root=ROOT) -> list[str]:
    """The pages of ``_toc.yml`` that are notebooks (``book/<name>.ipynb``), in toc order."""
    return [name for name in toc_pages(root) if (Path(root) / "book" / f"{name}.ipynb").is_file()]


def notebook_files(build: Path, pages) -> dict[str, Path]:
    """``notebooks/<page>.ipynb`` (and ``.glue.json`` where the page glued something) -> the executed file."""
    folder = build / "jupyter_execute" / "book"
    missing = [p for p in pages if not (folder / f"{p}.ipynb").is_file()]
    if missing:
        raise BundleError(f"no executed notebook of {len(missing)} page(s) of _toc.yml in {folder}: "
                          f"{', '.join(missing)}. Build the book first: bash tools/book.sh build")
    out = {}
    for p in pages:
        out[f"notebooks/{p}.ipynb"] = folder / f"{p}.ipynb"
        glue = folder / f"{p}.glue.json"
        if glue.is_file():
            out[f"notebooks/{p}.glue.json"] = glue
    return out


def figure_files(figures: Path) -> dict[str, Path]:
    """``figures/<name>`` -> every file of the reproduce folder, after checking that each of Figs. 1-12 has its
    JSON record and that every CSV a record names is there."""
    if not figures.is_dir():
        raise BundleError(f"no figure data: {figures} is not a folder. Make it with: "
                          f"python -m pptc reproduce all --out {figures}")
    problems = []
    for fig in FIGURES:
        record = figures / f"{fig}.json"
        if not record.is_file():
            problems.append(f"{record.name} (the record of {fig}) is missing")
            continue
        try:
            data = json.loads(record.read_text())
        except ValueError as err:
            problems.append(f"{record.name} is not JSON ({err})")
            continue
        for run in data.get("runs", ()):
            csv = run.get("csv")
            if csv and not (figures / csv).is_file():
                problems.append(f"{csv} (run {run.get('name')!r} of {fig}) is missing")
    if problems:
        raise BundleError(f"the figure data in {figures} is incomplete: {'; '.join(problems)}. Make it with: "
                          f"python -m pptc reproduce all --out {figures}")
    return {f"figures/{p.name}": p for p in sorted(figures.iterdir())
            if p.is_file() and not p.name.endswith(".tmp") and not p.name.startswith(".")}


def sweep_files(sweeps: Path | None) -> tuple[dict[str, Path], dict]:
    """``sweeps/<table>.csv`` -> the table of every sweep of the book's pages for this pptc source, each complete;
    and the table names by sweep."""
    from pptc.studies import sweepstudy
    from pptc.studies.sweeps import read_table, table_path

    folder = sweepstudy.results_dir() if sweeps is None else Path(sweeps)
    out, names, problems = {}, {}, []
    for name, spec in sweepstudy.book_specs().items():
        path = table_path(spec, folder)
        if not path.is_file():
            problems.append(f"{path.name} ({name}) is missing")
            continue
        table = read_table(path)
        if not table.complete:
            problems.append(f"{path.name} ({name}) holds {len(table.rows)} of {spec.n_points} runs")
            continue
        out[f"sweeps/{path.name}"] = path
        names[name] = path.name
    if problems:
        raise BundleError(f"the sweep tables of this pptc source in {folder} are not all there: "
                          f"{'; '.join(problems)}. Make them with: bash tools/book.sh sweeps "
                          f"(python -m pptc.studies.sweepstudy; PPTC_SWEEP_DIR chooses the folder)")
    return out, names


def build_record(build: Path, ext, root=ROOT) -> dict:
    """The provenance the build wrote (``html/pptc-build.json``), checked against the work tree now: the bundle's
    notebooks come from the build and its figure data from the work tree, so both must be the same code."""
    path = build / "html" / ext.BUILD_RECORD
    if not path.is_file():
        raise BundleError(f"no build record {path}: the site was not built by this book's extension. "
                          f"Build the book first: bash tools/book.sh build")
    built = json.loads(path.read_text())
    now = ext.provenance(root)
    if built.get("pptc_source_hash") != now["pptc_source_hash"]:
        raise BundleError(f"the book in {build} was built from pptc source {str(built.get('pptc_source_hash'))[:12]}, "
                          f"the work tree's is {now['pptc_source_hash'][:12]}: rebuild (bash tools/book.sh build)")
    if built.get("commit") != now["commit"]:
        raise BundleError(f"the book in {build} was built at commit {built.get('commit')}, the work tree is at "
                          f"{now['commit']}: rebuild (bash tools/book.sh build)")
    return dict(built, dirty=bool(built.get("dirty")) or bool(now["dirty"]) if built.get("commit") else None)


# --------------------------------------------------------------------------- environment
def _run(cmd) -> str:
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=True).stdout
    except (OSError, subprocess.SubprocessError) as err:
        raise BundleError(f"`{' '.join(cmd)}` failed: {err}") from err


def cpu_info(cpuinfo_text: str | None = None) -> dict:
    """CPU model and counts: /proc/cpuinfo's ``model name`` and ``processor`` lines, os.cpu_count(), and the
    CPUs this process may run on."""
    if cpuinfo_text is None:
        try:
            cpuinfo_text = Path("/proc/cpuinfo").read_text()
        except OSError:
            cpuinfo_text = ""
    models = re.findall(r"^model name\s*:\s*(.+)$", cpuinfo_text, flags=re.M)
    logical = len(re.findall(r"^processor\s*:", cpuinfo_text, flags=re.M))
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {"model": sorted(set(models)) or [platform.processor() or "unknown"], "processors_in_cpuinfo": logical,
            "os_cpu_count": os.cpu_count(), "usable_by_this_process": usable, "machine": platform.machine()}


def _show_config(module) -> str:
    buf = io.StringIO()
    old, sys.stdout = sys.stdout, buf
    try:
        __import__(module).show_config()
    finally:
        sys.stdout = old
    return buf.getvalue()


def environment_files() -> dict[str, bytes]:
    """``environment/<name>`` -> bytes: pip freeze, platform.json (Python, OS, CPU), os-release, numpy/scipy config."""
    freeze = _run([sys.executable, "-m", "pip", "freeze", "--disable-pip-version-check"])
    try:
        os_release = Path("/etc/os-release").read_text()
    except OSError:
        os_release = "(no /etc/os-release)\n"
    info = {"python": {"version": sys.version, "implementation": platform.python_implementation(),
                       "executable": sys.executable},
            "os": {"platform": platform.platform(), "system": platform.system(), "release": platform.release(),
                   "libc": " ".join(platform.libc_ver())},
            "cpu": cpu_info()}
    return {"environment/pip-freeze.txt": freeze.encode(),
            "environment/platform.json": (json.dumps(info, indent=1) + "\n").encode(),
            "environment/os-release.txt": os_release.encode(),
            "environment/numpy-scipy-config.txt":
                ("numpy.show_config():\n" + _show_config("numpy") + "\nscipy.show_config():\n"
                 + _show_config("scipy")).encode()}


def tool_versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in TOOLS:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


# --------------------------------------------------------------------------- the worked example
def checked_outputs(nb: dict) -> list[tuple[int, str, str]]:
    """``(cell index, source, text output)`` of every checked cell (tools/nbstore.py's notion) of a notebook:
    the stdout streams and text/plain results joined, so that stream chunks split differently compare equal."""
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import nbstore
    finally:
        sys.path.pop(0)
    out = []
    for k, cell in enumerate(nb.get("cells", ())):
        if not nbstore.is_checked(cell):
            continue
        text = []
        for o in cell.get("outputs", ()):
            if o.get("output_type") == "stream" and o.get("name") == "stdout":
                t = o.get("text", "")
            elif o.get("output_type") == "execute_result":
                t = o.get("data", {}).get("text/plain", "")
            else:
                continue
            text.append("".join(t) if isinstance(t, list) else t)
        src = cell.get("source", "")
        out.append((k, "".join(src) if isinstance(src, list) else src, "".join(text)))
    return out


def worked_example(notebook: Path, figures: Path) -> dict:
    """Fig. 3's stop time and max |e_1| after T, followed from the Example 1 page to its record and CSV.

    Everything is read from the files: the lines the checked cell printed, the record's metrics, and the
    same two numbers recomputed here from the run's CSV (its last sample; max |e_1| over t >= T)."""
    import csv

    nb = json.loads(notebook.read_text())
    cells = [(k, src, text) for k, src, text in checked_outputs(nb) if text.startswith("fig3: ")]
    if len(cells) != 1:
        raise BundleError(f"{notebook.name}: expected one checked cell printing 'fig3: ...', found {len(cells)}: "
                          "the README's worked example (tools/bundle.py, worked_example) must follow the page")
    k, src, text = cells[0]
    record = json.loads((figures / "fig3.json").read_text())
    run = next((r for r in record["runs"] if r["name"] == "fig3"), None)
    if run is None:
        raise BundleError("fig3.json has no run 'fig3' for the README's worked example")
    T = float(run["parameters"]["T"])
    with open(figures / run["csv"], newline="") as f:
        rows = list(csv.DictReader(f))
    after = [abs(float(r["e1"])) for r in rows if float(r["t"]) >= T]
    ex = {"cell": k, "first_line": src.split("\n", 1)[0], "second_line": src.split("\n", 2)[1],
          "printed": text.rstrip("\n").split("\n")[:2], "record": "fig3.json", "csv": run["csv"],
          "status": run["status"], "T": T, "t_final": run["metrics"]["t_final"],
          "max_abs_e1_after_T": run["metrics"]["max_abs_e1_after_T"], "csv_rows": len(rows),
          "csv_t_last": float(rows[-1]["t"]), "csv_x2_last": float(rows[-1]["x2"]),
          "csv_hi2_last": float(rows[-1]["hi2"]), "csv_max_abs_e1": max(after)}
    if not (abs(ex["csv_t_last"] - ex["t_final"]) < 1e-9 and abs(ex["csv_max_abs_e1"] - ex["max_abs_e1_after_T"]) < 1e-12):
        raise BundleError(f"figures/{run['csv']} does not give fig3.json's numbers (stop {ex['csv_t_last']} vs "
                          f"{ex['t_final']}, max |e_1| {ex['csv_max_abs_e1']} vs {ex['max_abs_e1_after_T']})")
    from pptc.core.text import fmt

    if fmt(ex["t_final"]) not in ex["printed"][0] or fmt(ex["max_abs_e1_after_T"]) not in ex["printed"][1]:
        raise BundleError(f"the Example 1 page printed {ex['printed']!r}, but figures/fig3.json gives stop time "
                          f"{fmt(ex['t_final'])} and max |e_1| {fmt(ex['max_abs_e1_after_T'])}: the figure data "
                          f"is not from this code (python -m pptc reproduce all --out {figures})")
    return ex


def readme(prov: dict, top: str, counts: dict, ex: dict) -> str:
    commit = prov.get("commit") or "unknown"
    dirty = " (the work tree had uncommitted changes)" if prov.get("dirty") else ""
    return f"""# Reproduction bundle of the pptc book

Built from commit `{commit}`{dirty}, pptc source hash `{prov['pptc_source_hash']}`, on {prov['date']} (UTC):
the same commit and hash as the stamp at the foot of every page of the book this bundle came with.

| folder | what |
|---|---|
| `notebooks/` | the {counts['notebooks']} notebook pages as the build executed them, outputs included; `<page>.glue.json` holds what each page glued into its text (figures, numbers) |
| `figures/` | what `python -m pptc reproduce all --out out` wrote ({counts['figures']} files): per figure of the paper (fig1 ... fig12) a JSON record (every run's status, message, parameters, metrics), one CSV per run `figN__<run>.csv` (every signal at every sample), the caption, PNG and PDF |
| `sweeps/` | the {counts['sweeps']} tables the sweep pages read (CSV; their first lines, `#` and JSON, record the sweep, its hash and the pptc source hash) |
| `environment/` | `pip freeze`, Python, OS and CPU (`platform.json`, `os-release.txt`), numpy's and scipy's build configuration, of the interpreter that packed this bundle (in CI, the one that built the book) |
| `MANIFEST.json` | commit, dirty flag, pptc source hash, build date, tool versions, and the size and SHA-256 of every other file |

Check the files: `python -c "import json,hashlib,pathlib; m=json.load(open('MANIFEST.json')); print(all(hashlib.sha256(pathlib.Path(f['path']).read_bytes()).hexdigest()==f['sha256'] for f in m['files']))"`
(from this folder) prints `True`.

## Checking a number: Fig. 3's stop time and tracking error

The page *Example 1* prints, in a check (a cell whose first line is `{ex['first_line']}`, so CI compares its
output with the one stored in the repository):

```
{ex['printed'][0]}
{ex['printed'][1]}
```

1. **In the notebook**: `notebooks/example1.ipynb`, cell {ex['cell']} (counting from 0), which begins
   `{ex['second_line']}`; its output holds those lines.
2. **In the figure record**: `figures/{ex['record']}`, the run with `"name": "fig3"`: `"status": "{ex['status']}"`,
   `metrics.t_final` = {ex['t_final']!r} s and `metrics.max_abs_e1_after_T` = {ex['max_abs_e1_after_T']!r}
   (`parameters.T` = {ex['T']:g} s).
3. **In the run's CSV**: `figures/{ex['csv']}` ({ex['csv_rows']} samples, one column per signal): its last row is
   t = {ex['csv_t_last']!r} s with x2 = {ex['csv_x2_last']!r} and its upper boundary hi2 = {ex['csv_hi2_last']!r},
   and the largest |e1| over the rows with t >= {ex['T']:g} is {ex['csv_max_abs_e1']!r}:

   ```bash
   python -c "import csv; r=list(csv.DictReader(open('figures/{ex['csv']}'))); print(r[-1]['t'], max(abs(float(x['e1'])) for x in r if float(x['t']) >= {ex['T']:g}))"
   ```
4. **Recomputed from the code**: in a clone of the repository at commit `{commit}`,

   ```bash
   git checkout {commit}
   ./run.sh                                    # set-up, all figures into out/, the book into _build/html
   .venv/bin/python -m pptc reproduce fig3 --out out   # or this figure alone (a few seconds)
   ```

   writes `out/fig3.json` and `out/{ex['csv']}` again. The numbers are the same to the 3 significant digits the
   page prints on any machine; the digits beyond can differ between machines (the book's *Reproducing this book*
   says why and which numbers are known to which precision).

The same path works for every checked number: the page's notebook under `notebooks/`, the figure's record and
CSVs under `figures/`, the sweep tables under `sweeps/` for the sweep pages.
"""


# --------------------------------------------------------------------------- the archive
def manifest(prov: dict, members: dict[str, bytes], sweep_names: dict, pages) -> dict:
    files = [{"path": name, "size": len(data), "sha256": hashlib.sha256(data).hexdigest()}
             for name, data in sorted(members.items())]
    return {"format": FORMAT, "commit": prov.get("commit"), "dirty": prov.get("dirty"),
            "pptc_source_hash": prov["pptc_source_hash"], "build_date_utc": prov["date"],
            "tools": tool_versions(), "pages": list(pages), "sweeps": sweep_names, "files": files}


def _date_time(date: str):
    d = dt.date.fromisoformat(date)
    return (max(d.year, 1980), d.month, d.day, 0, 0, 0)


def write_archive(path: Path, top: str, members: dict[str, bytes], date: str) -> None:
    """The zip at ``path``, written to a temporary name beside it and renamed when complete."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as z:
            for name in sorted(members):
                info = zipfile.ZipInfo(f"{top}/{name}", date_time=_date_time(date))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                z.writestr(info, members[name])
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)  # mkstemp's 0600 would keep a web server from serving it
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def collect(build: Path, figures: Path, sweeps: Path | None, prov: dict, root=ROOT):
    """Every member of the bundle (``name -> bytes``, without the folder on top) and what was counted."""
    pages = toc_notebooks(root)
    if not pages:
        raise BundleError(f"_toc.yml in {root} names no notebook page")
    sources = notebook_files(build, pages)
    sources.update(figure_files(figures))
    tables, sweep_names = sweep_files(sweeps)
    sources.update(tables)
    members = {name: p.read_bytes() for name, p in sources.items()}
    members.update(environment_files())
    counts = {"notebooks": len(pages), "figures": sum(n.startswith("figures/") for n in members),
              "sweeps": len(tables), "environment": sum(n.startswith("environment/") for n in members)}
    ex = worked_example(sources["notebooks/example1.ipynb"], figures) if "example1" in pages else None
    top = f"pptc-book-reproduction-{(prov.get('commit') or 'unknown')[:7]}"
    if ex is not None:
        members["README.md"] = readme(prov, top, counts, ex).encode()
    else:
        raise BundleError("the toc has no page example1: the README's worked example follows a number of it")
    man = manifest(prov, members, sweep_names, pages)
    members["MANIFEST.json"] = (json.dumps(man, indent=1) + "\n").encode()
    return top, members, counts


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default="_build", help="the book's build folder (default: _build)")
    ap.add_argument("--figures", default="out", help="what `python -m pptc reproduce all --out DIR` wrote (default: out)")
    ap.add_argument("--sweeps", default=None, help="the sweep tables (default: $PPTC_SWEEP_DIR, else _sweeps/)")
    ap.add_argument("--out", default=None, help=f"the archive (default: BUILD/html/{ARCHIVE})")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    build, figures = Path(args.build), Path(args.figures)
    out = Path(args.out) if args.out else build / "html" / ARCHIVE
    try:
        if not (build / "html").is_dir():
            raise BundleError(f"no built site: {build / 'html'} is not a folder. Build the book first: "
                              f"bash tools/book.sh build")
        ext = _load_extension()
        prov = build_record(build, ext)
        top, members, counts = collect(build, figures, None if args.sweeps is None else Path(args.sweeps), prov)
        write_archive(out, top, members, prov["date"])
    except BundleError as err:
        print(f"bundle.py: no bundle written: {err}", file=sys.stderr)
        return 1
    parts = {}
    with zipfile.ZipFile(out) as z:
        for info in z.infolist():
            part = info.filename.split("/", 1)[1].split("/")[0]  # below the top folder: a part or a file
            size = parts.setdefault(part, [0, 0, 0])
            size[0] += 1
            size[1] += info.file_size
            size[2] += info.compress_size
    mb = 1e6
    print(f"bundle.py: {out}: {out.stat().st_size / mb:.1f} MB, {len(members)} files in {top}/ "
          f"({counts['notebooks']} notebooks, {counts['figures']} figure files, {counts['sweeps']} sweep tables, "
          f"{counts['environment']} environment files), commit {(prov.get('commit') or 'unknown')[:7]}"
          f"{' + uncommitted changes' if prov.get('dirty') else ''}, pptc source {prov['pptc_source_hash'][:12]}, "
          f"in {time.perf_counter() - start:.1f} s")
    for part, (n, raw, packed) in sorted(parts.items()):
        print(f"    {part:<16} {n:4d} files  {raw / mb:6.1f} MB -> {packed / mb:5.1f} MB compressed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
