"""The result cache of ``cvtsize check``, as ruff and mypy keep one: a spec whose inputs did
not change is not run again (a pre-commit hook over unchanged specs costs a start-up).

An entry is one spec's RunResult under a key of everything the run depends on:

* the spec's bytes, the path it was given as (the output names it) and the path it resolves
  to (its data files are found from there);
* every file it names (valve FRF CSVs, a cycle CSV: spec.data_files), by content;
* the code: cvtsize's version and a hash of every file of the package it runs from (an
  edited checkout never serves a stale result), Python's version and the versions of the
  numerical libraries (numpy, scipy, numba, llvmlite, pint, pydantic) as installed;
* the options that change the result: the --ignore patterns, and today's date
  (CVTSIZE_TODAY or the clock) because a waiver expires.

``--strict`` is not in the key: it changes the verdict drawn from the result, not the result.
Only completed runs are stored (exit 0 or 1); a bad spec or an internal error is run again.

Where: $CVTSIZE_CACHE_DIR; else ``.cvtsize_cache/`` in the current folder (with a
``.gitignore`` and a ``CACHEDIR.TAG``); when the current folder cannot be written,
``$XDG_CACHE_HOME/cvtsize`` (``~/.cache/cvtsize``).  ``--no-cache`` or CVTSIZE_NO_CACHE=1
turns it off.  One entry file per spec path and --ignore set (a changed spec replaces its
entry): a JSON header line (the key, the data files and their hashes), the pickled run without
its stage results (what a format that shows only the checks loads: no stage module is
imported) and the pickled run, written through a temporary file and a rename.  An entry that cannot be read, does not match
or holds anything but cvtsize's own classes and numpy arrays is ignored (and
rewritten by the run); a cache that cannot be written is no cache, never an error.

Functions
---------
open_store(enabled)     → Store or None (off, or no folder)
Store.get(spec, ignore, results) → the stored RunResult (results=False: its checks only), or None
Store.pending(spec, loaded, ignore) → what to store after the run (key and data files now)
Store.put(pending, run)
code_hash(root)         → the hash of the package's files (once per process)
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import pickle
import re
import sys
from pathlib import Path

from ..records import dataclass

#: bump when the entry's layout changes: older entries are then simply not found
ENTRY_FORMAT = 1
#: the libraries whose versions enter the key (their results are numbers in the output)
LIBRARIES = ("numpy", "scipy", "numba", "llvmlite", "pint", "pydantic", "pydantic_core")
CACHE_FOLDER = ".cvtsize_cache"
CACHEDIR_TAG = ("Signature: 8a477f597d28d172789f06886806bc55\n"
                "# cvtsize's result cache (https://bford.info/cachedir/)\n")

_CODE: str | None = None


def code_hash(root: Path | None = None) -> str:
    """sha256 over the name and bytes of every file under ``root`` (compiled files left out);
    by default the package cvtsize runs from, hashed once per process."""
    global _CODE
    if root is not None:
        return _tree_hash(Path(root))
    if _CODE is None:
        _CODE = _tree_hash(Path(__file__).resolve().parents[1])
    return _CODE


def _tree_hash(root: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(root.rglob("*")):
        if "__pycache__" in f.parts or not f.is_file():
            continue
        h.update(f.relative_to(root).as_posix().encode() + b"\0")
        h.update(hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()


def _libraries() -> list:
    """The installed distributions of LIBRARIES as their metadata folders name them
    (``numpy-2.4.6.dist-info``): one directory listing per import path, no import."""
    pattern = re.compile(r"^(%s)-([^-]+)\.(dist|egg)-info$" % "|".join(LIBRARIES), re.I)
    found = set()
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        found |= {n for n in names if pattern.match(n)}
    return sorted(found)


def _digest(path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def _flag(name: str) -> bool:
    return os.environ.get(name, "").strip().lower() not in ("", "0", "false", "no")


def _folder() -> Path | None:
    """Where the entries live (see the module's doc)."""
    explicit = os.environ.get("CVTSIZE_CACHE_DIR")
    if explicit:
        return Path(explicit)
    if os.access(".", os.W_OK | os.X_OK):
        return Path(CACHE_FOLDER)
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "cvtsize" if os.path.isabs(xdg) else None


def open_store(enabled: bool = True):
    """The cache, or None when it is turned off (--no-cache, CVTSIZE_NO_CACHE) or has no place."""
    if not enabled or _flag("CVTSIZE_NO_CACHE"):
        return None
    folder = _folder()
    return Store(str(folder)) if folder is not None else None


@dataclass(frozen=True)
class Pending:
    """What a run will store: its entry file, key and data files (hashed before the run)."""

    entry: str
    key: str
    files: tuple


@dataclass(frozen=True)
class Store:
    folder: str

    def _entry(self, spec, ignore) -> Path:
        identity = json.dumps([str(spec), os.path.abspath(spec), list(ignore)])
        return Path(self.folder) / f"{hashlib.sha256(identity.encode()).hexdigest()}.entry"

    def key(self, raw: bytes, spec, ignore) -> str:
        from .. import __version__
        from ..waivers import today

        parts = {"format": ENTRY_FORMAT, "cvtsize": __version__, "code": code_hash(),
                 "python": sys.version, "libraries": _libraries(),
                 "spec": hashlib.sha256(raw).hexdigest(), "path": str(spec),
                 "resolved": os.path.realpath(spec), "ignore": list(ignore),
                 "today": today().isoformat()}
        return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()

    def get(self, spec, ignore=(), results: bool = True):
        """The stored RunResult of ``spec`` if nothing it depends on changed; else None.
        ``results=False``: its checks only (every stage's ``result`` None, no provenance),
        which loads without the stage modules — for a format that reads no more."""
        from ..results import RunResult

        try:
            key = self.key(Path(spec).read_bytes(), spec, ignore)
            with open(self._entry(spec, ignore), "rb") as fh:
                head = json.loads(fh.readline())
                if head.get("key") != key or any(_digest(f) != d for f, d in head["files"]):
                    return None
                if results:
                    fh.seek(int(head["checks_only"]), os.SEEK_CUR)
                run = _Unpickler(fh).load()
        except Exception:  # noqa: BLE001 - a missing or broken entry is a miss
            return None
        return run if isinstance(run, RunResult) else None

    def pending(self, spec, loaded, ignore=()) -> Pending:
        """Call after loading, before running: the key of the bytes that were loaded and the
        data files as they are now."""
        from ..spec import data_files

        raw = loaded.text.encode("utf-8")
        files = tuple((str(f), _digest(f)) for f in data_files(loaded.spec, loaded.path))
        return Pending(str(self._entry(spec, ignore)), self.key(raw, spec, ignore), files)

    def put(self, pending: Pending, run) -> None:
        """Store ``run`` (atomically): its checks alone, then the whole run; a cache that
        cannot be written is left alone."""
        try:
            light = pickle.dumps(_checks_only(run), protocol=pickle.HIGHEST_PROTOCOL)
            body = pickle.dumps(run, protocol=pickle.HIGHEST_PROTOCOL)
            head = json.dumps({"key": pending.key, "files": [list(f) for f in pending.files],
                               "checks_only": len(light)})
            _prepare(Path(self.folder))
            _write_atomic(Path(pending.entry), head.encode() + b"\n" + light + body)
        except Exception:  # noqa: BLE001 - the cache never fails a check
            return


def _checks_only(run):
    """The run without its stages' results and provenance: what the checks alone need."""
    stages = [dataclasses.replace(s, result=None) for s in run.stages]
    return dataclasses.replace(run, stages=stages, provenance=[])


def _prepare(folder: Path) -> None:
    """Create the folder with its .gitignore and CACHEDIR.TAG (a cache is never committed)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in ((".gitignore", "# cvtsize's result cache (cvtsize check --no-cache)\n*\n"),
                       ("CACHEDIR.TAG", CACHEDIR_TAG)):
        if not (folder / name).exists():
            _write_atomic(folder / name, text.encode())


def _write_atomic(path: Path, data: bytes) -> None:
    import tempfile

    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
        tmp = None
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)


#: the numpy and builtin names a stored result may use (arrays, scalars, dtypes)
_ALLOWED = {(m, n) for m in ("numpy", "numpy.core.multiarray", "numpy._core.multiarray",
                             "numpy.core.numeric", "numpy._core.numeric")
            for n in ("dtype", "ndarray", "scalar", "_reconstruct", "_frombuffer")} | {
    ("builtins", "complex"), ("builtins", "set"), ("builtins", "frozenset"),
    ("datetime", "date")}


class _Unpickler(pickle.Unpickler):
    """Builds the classes cvtsize defines (its results and what they hold), numpy arrays and
    the few builtins above; anything else — a function (os.system, eval), a class of another
    library — is refused: an entry is data, never code."""

    def find_class(self, module, name):
        if (module, name) in _ALLOWED:
            return super().find_class(module, name)
        if module.split(".")[0] == "cvtsize":
            obj = super().find_class(module, name)
            if isinstance(obj, type) and obj.__module__.split(".")[0] == "cvtsize":
                return obj
        raise pickle.UnpicklingError(f"{module}.{name}: not a result type")
