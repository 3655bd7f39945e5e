"""Shared helpers: the reference spec, spec variants, the CLI runner."""
from __future__ import annotations

import math
import os
import re
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner as _ClickRunner

import shared_runs

# the tests run `check` hundreds of times on specs they write and patch: no result cache
# (it would also land in the repository as .cvtsize_cache/); tests/test_cache.py turns it on
os.environ.setdefault("CVTSIZE_NO_CACHE", "1")
# several specs one after another (pytest-xdist already runs a worker per core, and a process
# with threads — numba's, the test session's — starts its check workers by spawn, each
# importing everything again); tests/test_cache.py runs -j 2 explicitly
os.environ.setdefault("CVTSIZE_JOBS", "1")
# one BLAS thread a process: the xdist workers already fill the cores, and OpenBLAS's threads
# start at every numpy import (each worker, each `cvtsize` subprocess) and spin on after each
# call they share (~0.1 s of CPU each time; the suite's matrices are small)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# bytecode: where PYTHONDONTWRITEBYTECODE is set (this machine's default), every test worker,
# every `cvtsize` subprocess and every rewrite of a test module would compile its modules
# from source again (~0.35 s of CPU per subprocess): the suite writes and reuses __pycache__
# (git ignores it) — the workers xdist starts, and their subprocesses, inherit this
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "specs" / "cs-pto.yaml"   # the reference spec, with its WHTC simulation


def _without_simulation(path: Path) -> Path:
    """The reference spec without its simulation section: what the tests of the other stages
    run (the simulation has its own tests; it costs ~2 s a run)."""
    import tempfile

    text = path.read_text()
    cut = text.index("\nsimulation:")
    out = Path(tempfile.mkdtemp(prefix="cvtsize-tests-")) / path.name
    out.write_text(text[:cut] + "\n")
    return out


SPEC = _without_simulation(REFERENCE)
RPM = 2 * math.pi / 60
ERROR_LINE = re.compile(r"^(?P<file>[^:\n]+):(?P<line>\d+): (?P<path>[^:\n]+): (?P<msg>.+)$")


class _Command:
    """cvtsize's command line (``app(argv) → exit code``, cli/__init__.py) as click's test
    runner invokes a command: its ``main`` ends with SystemExit(code)."""

    name = "cvtsize"

    def __init__(self, app):
        self.app = app

    def main(self, args=(), prog_name=None, **_):
        sys.exit(self.app(list(args), prog_name or "cvtsize"))


class CliRunner(_ClickRunner):
    """click's CliRunner (stdout and stderr captured apart, the charset, the environment, the
    exit code, an exception that escaped) on cvtsize's command line."""

    def invoke(self, app, args=None, **kwargs):
        return super().invoke(_Command(app), args, **kwargs)


@pytest.fixture(autouse=True)
def _shared_runs(request):
    """A test that uses monkeypatch may patch what the pipeline calls: shared_runs looks at
    what it patched before it shares a run."""
    if "monkeypatch" not in request.fixturenames:
        yield
        return
    shared_runs.patcher[0] = request.getfixturevalue("monkeypatch")
    try:
        yield
    finally:
        shared_runs.patcher[0] = None


@pytest.fixture
def runner():
    return CliRunner()


@pytest.fixture
def variant(tmp_path):
    """Write a copy of the reference spec with text replacements: variant(old, new, ...)."""

    def make(*pairs, name="variant.yaml", base=None):
        text = (base or SPEC).read_text()
        for old, new in zip(pairs[::2], pairs[1::2]):
            assert old in text, f"{old!r} not in the reference spec"
            text = text.replace(old, new, 1)
        p = tmp_path / name
        p.write_text(text)
        return p

    return make


@pytest.fixture(scope="session")
def reference_run():
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    return run(load_spec(SPEC))


@pytest.fixture(scope="session")
def reference_report(tmp_path_factory):
    """`cvtsize report specs/cs-pto.yaml -o <tmp>/report.md` — the reference spec with its
    drive-cycle simulation — with its figures and data files, run once for the session: the
    path of the report (its figures are in report_files/ next to it)."""
    out = tmp_path_factory.mktemp("reference-report") / "report.md"
    r = CliRunner().invoke(__import__("cvtsize.cli", fromlist=["app"]).app,
                           ["report", str(REFERENCE), "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


@pytest.fixture(scope="session")
def reference_document():
    """`cvtsize check specs/cs-pto.yaml -f json` (with the simulation), run once for the
    session: the parsed document the report's tables are read against."""
    import json

    r = CliRunner().invoke(__import__("cvtsize.cli", fromlist=["app"]).app,
                           ["check", str(REFERENCE), "-f", "json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def pytest_addoption(parser):
    parser.addoption("--update-goldens", action="store_true", default=False,
                     help="rewrite tests/golden/ from the current outputs (a behaviour change, "
                          "committed on its own with the reason)")


#: the reference spec's shift model: its simulation kernel, which most simulating tests run
_WARM = ("from cvtsize.models.shift import REGISTRY\nfrom cvtsize.sim import run\n"
         "m = next(c for c in REGISTRY if c.name == 'ide')\nrun.preload(m.time_domain, m.name, 1)\n")


def pytest_configure(config):
    """With xdist workers: the reference model's simulation kernel is loaded — on a cold
    numba cache (a new clone, CI) compiled, ~15 s — by one process of its own from the start,
    while the workers collect; a worker that needs the kernel meanwhile waits for it
    (sim/kernel.py compiles a model's kernel one process at a time) instead of compiling it
    a second time on the other core.  In a process that runs tests (a worker, or ``-n 0``):
    the pipeline runs the tests repeat on the same inputs are run once (a copy for each later
    call; tests/shared_runs.py says what the key holds and where runs stay fresh)."""
    import subprocess

    if hasattr(config, "workerinput") or not config.getoption("numprocesses", None):
        shared_runs.install()
        return
    config._cvtsize_warm = subprocess.Popen([sys.executable, "-c", _WARM], cwd=ROOT,
                                            stdout=subprocess.DEVNULL,
                                            stderr=subprocess.DEVNULL)


def pytest_unconfigure(config):
    """The warm process is stopped.  An xdist worker, whose results the controller has by now
    (xdist sends them at the session's end, before this), ends its process without the
    interpreter's teardown once its exit handlers start, as `cvtsize` does (cli.exit_now):
    the controller waits for each worker's process to end, and that teardown took ~2 s at the
    end of every run.  The exit handlers registered before this one are skipped (logging's
    shutdown, multiprocessing's joining of leftover children, weakref finalizers, dask's
    closing of clusters); the suite's tests leave nothing for them — every pool and cluster
    is closed by its test — and xdist reads no worker's exit status.  Under coverage
    (COVERAGE_PROCESS_START, pytest-cov), which writes its data at exit, workers end as usual."""
    warm = getattr(config, "_cvtsize_warm", None)
    if warm is not None and warm.poll() is None:
        warm.kill()
        warm.wait()
    covered = os.environ.get("COVERAGE_PROCESS_START") or config.pluginmanager.hasplugin(
        "_cov")
    if hasattr(config, "workerinput") and not covered:
        import atexit

        from cvtsize.cli import exit_now

        atexit.register(exit_now, 0)


#: session fixtures that cost seconds (the reference spec's report with its figures, its JSON
#: with the whole time-domain verdict): the tests that read them run on one xdist worker
SHARED = {"reference_report", "reference_document"}


#: modules whose tests run no simulation kernel, in two groups of more tests than any other
#: group: xdist hands out the largest groups first, so each worker starts with ~15 s of
#: kernel-free work while the warm process (pytest_configure) compiles the reference model's
#: kernel on a cold cache (CI) — instead of waiting for it in its first simulating test
WARMUP = {**dict.fromkeys(("test_batch_numerics", "test_jsonout", "test_code_shape",
                           "test_ident_claims"), "kernel-free-1"),
          **dict.fromkeys(("test_pipetable", "test_identification", "test_records",
                           "test_startup", "test_gainsets", "test_control_stacked",
                           "test_units"), "kernel-free-2")}


def pytest_collection_modifyitems(config, items):
    """xdist groups (``--dist loadgroup``), so that an expensive fixture is built once, not
    once per worker: the tests using a SHARED fixture form one group, and the tests of a
    module that use one of its module-scoped fixtures form the module's group; the other
    tests of a WARMUP module form its group."""
    for item in items:
        names = set(getattr(item, "fixturenames", ()))
        if SHARED & names:
            item.add_marker(pytest.mark.xdist_group("reference"))
            continue
        defs = getattr(getattr(item, "_fixtureinfo", None), "name2fixturedefs", {})
        if any(d[-1].scope == "module" for n, d in defs.items() if n in names and d):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
        elif item.module.__name__ in WARMUP:
            item.add_marker(pytest.mark.xdist_group(WARMUP[item.module.__name__]))


def brentq(f, a, b, **kwargs):
    """scipy.optimize.brentq, imported at its first call: a test module importing scipy at the
    top costs every xdist worker ~0.4 s of its collection (scipy.signal ~0.9 s)."""
    from scipy.optimize import brentq as root

    return root(f, a, b, **kwargs)


def partials(f, x0, rel=1e-4) -> list:
    """∂f/∂x_k at x0 for every k: central differences with a step of ``rel``·|x_k|,
    Richardson-extrapolated ((4 D(h/2) − D(h))/3: error O(h⁴)) — the independent route the
    closed-form linearizations (eq. 2.19's M1 … M5) are judged against."""
    out = []
    for k in range(len(x0)):
        def d(h):
            up, dn = list(x0), list(x0)
            up[k] += h
            dn[k] -= h
            return (f(up) - f(dn)) / (2 * h)
        h = rel * abs(x0[k])
        out.append((4 * d(h / 2) - d(h)) / 3)
    return out


def write_valve_frf(path, gain, points=4000):
    """A measured valve FRF CSV: the reference spec's parametric valve (``gain``, a 5 Hz pole,
    a 2 ms delay) at ``points`` log-spaced frequencies, 1e-6 … 2e4 Hz."""
    import numpy as np

    f = np.geomspace(1e-6, 2e4, points)
    s = 2j * np.pi * f
    h = gain / (s / (2 * np.pi * 5) + 1) * np.exp(-s * 2e-3)
    rows = ["frequency_hz,magnitude_db,phase_deg"] + [
        f"{a:.12g},{m:.12g},{p:.12g}" for a, m, p in
        zip(f, 20 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h))))]
    path.write_text("\n".join(rows) + "\n")


def excite(runner, tmp_path, *args, name="exc"):
    """`cvtsize excite -o <tmp>/<name>.csv ARGS`: (the CSV, its description file, the
    description, the CSV's columns)."""
    import json

    import numpy as np
    from cvtsize.cli import app

    out = tmp_path / f"{name}.csv"
    r = runner.invoke(app, ["excite", "-o", str(out), *args])
    assert r.exit_code == 0, r.output
    desc = json.loads((tmp_path / f"{name}.json").read_text())
    data = np.genfromtxt(out, delimiter=",", names=True)
    return out, tmp_path / f"{name}.json", desc, data


def write_data(path, t, cols):
    """A measured-data CSV as a rig log writes it: time_s and the named columns ``cols``."""
    import numpy as np

    names = list(cols)
    rows = np.column_stack([t] + [cols[c] for c in names])
    with open(path, "w") as f:
        f.write("time_s," + ",".join(names) + "\n")
        np.savetxt(f, rows, fmt=["%.9g"] + ["%.12g"] * len(names), delimiter=",")
    return path


def drawn(result, stem: str):
    """The figure ``stem`` of a result's presenter, drawn as the report draws it (Agg,
    constrained layout, its size) and rendered once, so that its artists, tick labels and
    layout are what the PNG shows; the caller reads it (and may close it)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from cvtsize.report import presenters

    plot = next(p for p in presenters.plots(result) if p.stem == stem)
    fig = plt.figure(figsize=plot.size, layout="constrained")
    plot.draw(fig)
    fig.canvas.draw()
    return fig


def md_table(markdown: str, title: str) -> list[dict]:
    """The rows of the markdown table under heading ``### title`` as {header: cell} dicts."""
    lines = markdown.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("### ") and title in ln)
    block = []
    for ln in lines[start + 1:]:
        if ln.startswith("### ") or (block and not ln.startswith("|")):
            break
        if ln.startswith("|"):
            block.append(ln)
    cells = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in block]
    head, body = cells[0], cells[2:]
    return [dict(zip(head, r)) for r in body]
