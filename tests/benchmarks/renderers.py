"""The report renderers (issue 22): ``formats.write(doc, fmt, Options(), buf)`` of the reference
spec without its simulation, in markdown and JSON, against the renderers of an older commit in
the same process — and, underneath, tabulate against report/pipetable.py on the same tables and
the older jsonout against this one on the same document.

    python tests/benchmarks/renderers.py [--against REF] [--rounds N]

REF (default: the commit before report/pipetable.py was added, else HEAD) gives the older
report/markdown.py, report/tables.py and report/jsonout.py: their text is loaded from git as
modules, and their functions stand in for this tree's (in every cvtsize module that holds them)
while the older path is timed.  Old and new are timed in alternation, one call each, and each
figure is the median over the rounds (a shared machine's speed drifts).  Every output is
compared byte for byte with the older one.  Prints milliseconds per call and old/new.  Not
collected by pytest.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import statistics
import subprocess
import sys
import time
import types

from timing import ROOT, static_spec

sys.path.insert(0, str(ROOT))     # this tree's cvtsize, whatever is installed

#: the modules whose older text stands in for this tree's
MODULES = ("cvtsize.report.tables", "cvtsize.report.markdown", "cvtsize.report.jsonout")
PIPETABLE = "cvtsize/report/pipetable.py"


def _git(*args) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True,
                          text=True).stdout


def default_ref() -> str:
    added = _git("log", "--diff-filter=A", "--format=%H", "--", PIPETABLE).split()
    return f"{added[-1]}^" if added else "HEAD"


def _old_module(name: str, ref: str) -> types.ModuleType:
    path = name.replace(".", "/") + ".py"
    mod = types.ModuleType(name + "_at_ref")
    mod.__package__ = name.rpartition(".")[0]
    mod.__file__ = f"{ref}:{path}"
    sys.modules[mod.__name__] = mod             # (a dataclass looks its module up)
    exec(compile(_git("show", f"{ref}:{path}"), mod.__file__, "exec"), mod.__dict__)
    return mod


@contextlib.contextmanager
def older(ref: str, cache: dict = {}):
    """Within: every function of MODULES that a cvtsize module holds is the one at ``ref``."""
    import importlib

    new = [importlib.import_module(m) for m in MODULES]
    if ref not in cache:
        cache[ref] = [_old_module(m, ref) for m in MODULES]
    old = cache[ref]
    swap = {}
    for n, o in zip(new, old):
        for name, f in vars(n).items():
            if isinstance(f, types.FunctionType) and isinstance(getattr(o, name, None),
                                                                types.FunctionType):
                swap[id(f)] = (f, getattr(o, name))
    holders = [m for k, m in list(sys.modules.items()) if k.startswith("cvtsize")] + old
    undo = []
    for m in holders:
        for name, v in list(vars(m).items()):
            if id(v) in swap and swap[id(v)][0] is v:
                undo.append((m, name, v))
                setattr(m, name, swap[id(v)][1])
    try:
        yield old
    finally:
        for m, name, v in undo:
            setattr(m, name, v)


def _ms(fn) -> tuple[float, object]:
    """(wall [ms], result) of one call."""
    t0 = time.perf_counter()
    out = fn()
    return (time.perf_counter() - t0) * 1e3, out


def paired(new_fn, old_fn, ref: str, rounds: int) -> tuple[float, float]:
    """(new, old) medians [ms], one call of each in turn; asserts the same output."""
    new_t, old_t = [], []
    for _ in range(rounds):
        t, a = _ms(new_fn)
        new_t.append(t)
        with older(ref):
            t, b = _ms(old_fn)
        old_t.append(t)
        assert a == b, "the output changed"
    return statistics.median(new_t), statistics.median(old_t)


def reference_doc():
    """The check document of the reference spec without its simulation (tests/conftest.py)."""
    from cvtsize.pipeline import run
    from cvtsize.report.document import Document
    from cvtsize.results import Outcome
    from cvtsize.spec import load_spec

    path = static_spec()
    r = run(load_spec(path))
    return Document("check", "outcomes", [Outcome(str(path), r)], 0), r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", metavar="REF", default=None)
    ap.add_argument("--rounds", type=int, default=41)
    a = ap.parse_args()
    ref = a.against or default_ref()
    from tabulate import tabulate

    from cvtsize.report import jsonout, pipetable
    from cvtsize.report.formats import Options, write
    from cvtsize.report.tables import stage_tables

    doc, run = reference_doc()

    def rendered(fmt):
        buf = io.StringIO()
        write(doc, fmt, Options(), buf)
        return buf.getvalue()

    rows = []
    for fmt in ("markdown", "json"):
        rows.append((f"formats.write {fmt}", *paired(lambda: rendered(fmt),
                                                     lambda: rendered(fmt), ref, a.rounds)))
    tables = [t for s in run.stages for t in stage_tables(s)]
    esc = [([str(h).replace("|", "\\|") for h in t.headers],
            [[str(c).replace("|", "\\|") for c in r] for r in t.rows]) for t in tables]
    rows.append((f"{len(tables)} tables: pipetable vs tabulate",
                 *paired(lambda: [pipetable.pipe_table(h, r) for h, r in esc],
                         lambda: [tabulate(r, headers=h, tablefmt="github",
                                           disable_numparse=True) for h, r in esc],
                         ref, a.rounds)))
    rows.append(("jsonout.document", *paired(lambda: jsonout.document(run),
                                             lambda: jsonout.document(run), ref, a.rounds)))
    d = jsonout.document(run)
    rows.append(("jsonout.dumps", *paired(lambda: jsonout.dumps(d), lambda: jsonout.dumps(d),
                                          ref, a.rounds)))
    print(f"against {ref} ({_git('rev-parse', '--short', ref).strip()}), "
          f"median of {a.rounds} rounds, outputs identical")
    print(f"{'':40s} {'new ms':>8s} {'old ms':>8s} {'old/new':>8s}")
    for name, new_ms, old_ms in rows:
        print(f"{name:40s} {new_ms:8.2f} {old_ms:8.2f} {old_ms / new_ms:8.2f}")


if __name__ == "__main__":
    main()
