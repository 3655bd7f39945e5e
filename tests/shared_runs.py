"""Pipeline runs the tests share: `cvtsize.pipeline.run` on the same inputs within one test
process is run once, and every later call gets a copy of that run.

The tests run the pipeline ~550 times on ~210 distinct inputs: the reference spec alone
~150 times (its check in every format, its report, its diff), at ~60 ms each (with its
drive cycle ~1.3 s).  Within one xdist worker ~220 calls are copies, ~16 s of CPU a suite
(measured).  The memo is a test fixture shared by input, as a session fixture is: what it
gives a test is exactly what the pipeline returned for that input.

* The key is everything a run reads: the LoadedSpec as loaded (path, the validated spec's
  class name and every value — after a command's own changes such as ``simulate --cycle`` —,
  the line map, the text, the YAML data, the hash), the path it resolves to, the current
  folder, the bytes of every file the spec names (``spec.data_files``), the ``ignore``
  patterns, today's date (a waiver expires), every ``CVTSIZE_*`` variable and the κ and
  shift model registries (names and version).  Anything that cannot be keyed (pickled) runs
  fresh.
* A copy, not the object: each call unpickles the stored run, so a test that changes what
  it got changes nothing for the next (the stored bytes are taken before the first caller
  sees the run).
* Fresh where it matters: inside ``fresh()`` (the determinism tests: two runs of one spec
  must each be a run), and in a test whose ``monkeypatch`` has patched anything but
  environment variables or the current folder (an attribute, a dict's item, sys.path: what
  the pipeline calls may be patched; tests/conftest.py hands the fixture over) the pipeline
  runs every time.  A run that raises is not stored.
* Never across a fork: a forked child (``check -j``'s workers, a study's pool, the long fuzz
  profile's) runs every run fresh — a parallel run compared with a serial one, or a case
  timed again, is a run of its own.
* Bounded: the ``LIMIT`` most recently used runs are kept.

Turn it off for a whole session with ``CVTSIZE_TEST_FRESH_RUNS=1``.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import pickle
from collections import OrderedDict

LIMIT = 48
_stored: OrderedDict = OrderedDict()
_fresh = [0]        # depth of fresh() contexts
counts = {"hits": 0, "runs": 0}


#: the monkeypatch fixture of the running test (tests/conftest.py), if it uses one
patcher = [None]


def _patched() -> bool:
    """Whether the test's monkeypatch changed anything but environment variables and the
    current folder (both in the key): an attribute, a dict's item, sys.path — or whether
    that cannot be told (a pytest whose MonkeyPatch keeps its undo lists elsewhere)."""
    mp = patcher[0]
    if mp is None:
        return False
    try:
        return bool(mp._setattr or mp._savesyspath is not None
                    or any(d is not os.environ for d, _, _ in mp._setitem))
    except (AttributeError, TypeError, ValueError):
        return True


@contextlib.contextmanager
def fresh():
    """Every pipeline run within runs anew (and stores nothing)."""
    _fresh[0] += 1
    try:
        yield
    finally:
        _fresh[0] -= 1


def _digest(path) -> str | None:
    try:
        with open(path, "rb") as fh:
            return hashlib.sha256(fh.read()).hexdigest()
    except OSError:
        return None


def key(loaded, ignore) -> str | None:
    """The key of a run's inputs, or None when they cannot be keyed."""
    from cvtsize.models import kappa, shift
    from cvtsize.spec import data_files
    from cvtsize.waivers import today

    try:
        files = [(str(f), _digest(f)) for f in data_files(loaded.spec, loaded.path)]
        env = sorted((k, v) for k, v in os.environ.items() if k.startswith("CVTSIZE_"))
        spec = loaded.spec     # a class built from the registries (not picklable): its values
        models = [(r.names(), r.version) for r in (kappa.REGISTRY, shift.REGISTRY)]
        inputs = (loaded.path, type(spec).__qualname__, spec.model_dump(), loaded.lines,
                  loaded.sha256, loaded.text, loaded.data, os.path.realpath(loaded.path),
                  os.getcwd(), files, tuple(ignore), today().isoformat(), env, models)
        return hashlib.sha256(pickle.dumps(inputs, protocol=pickle.HIGHEST_PROTOCOL)).hexdigest()
    except Exception:  # noqa: BLE001 - an input that cannot be keyed is run fresh
        return None


def install() -> None:
    """Put the memo in front of cvtsize.pipeline.run (its callers import it at call time)."""
    import cvtsize.pipeline as pipeline

    if getattr(pipeline.run, "shared_runs", False) or os.environ.get("CVTSIZE_TEST_FRESH_RUNS"):
        return
    real = pipeline.run

    @functools.wraps(real)
    def run(loaded, ignore=()):
        k = None if _fresh[0] or _patched() else key(loaded, ignore)
        if k is not None and k in _stored:
            _stored.move_to_end(k)
            counts["hits"] += 1
            return pickle.loads(_stored[k])
        result = real(loaded, ignore)
        counts["runs"] += 1
        if k is not None:
            try:
                _stored[k] = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:  # noqa: BLE001 - a run that cannot be copied is not shared
                return result
            while len(_stored) > LIMIT:
                _stored.popitem(last=False)
        return result

    run.shared_runs = True
    pipeline.run = run
    os.register_at_fork(after_in_child=_forked)


def _forked() -> None:
    """A forked child (``check -j``'s workers, a study's pool, the long fuzz profile's) runs
    every run fresh: what it runs is what its parent compares with or times."""
    _stored.clear()
    _fresh[0] += 1
