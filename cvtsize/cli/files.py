"""What the command line reads and writes, checked at the edge: the spec paths (folders
expanded to the specs in them), the output paths (a folder or an unwritable place is a
usage error, exit 2, and nothing is left behind), atomic writes, and a quiet exit when
the reader of stdout goes away (``| head``).

Functions
---------
is_cvtsize_spec(path)          a YAML file that declares itself a spec (schema modeline, the
                               marker ``# cvtsize-spec``, or ``layout: pto|scvt`` at the top)
expand_specs(paths, only)      → (specs to check, notes of what was skipped)
specs_reading(paths, roots)    → the specs that read a data file among ``paths`` (pre-commit)
write_atomic(path, text)       through a temporary file in the same folder
ensure_writable(path, option)  raise UsageError before any work when ``path`` cannot be written
stdout_closed(code)            exit quietly with ``code`` after a broken pipe
to_devnull(fd)                 a file descriptor pointed at /dev/null (a closed pipe, a worker's
                               stderr after Ctrl-C: cli/runs.py)
umask()                        the process's file-creation mask
"""
from __future__ import annotations

import os
import re
import sys
import tempfile
from pathlib import Path

SPEC_SUFFIXES = (".yaml", ".yml")
_MODELINE = re.compile(r"^#\s*yaml-language-server:\s*\$schema=\S*cvtsize", re.M)
#: the marker a spec without the schema modeline may carry: a comment line of its own
_MARKER = re.compile(r"^#\s*cvtsize-spec\b", re.M)
#: a top-level ``layout:`` naming a layout of cvtsize (not Jekyll's ``layout: post``)
_LAYOUT = re.compile(r"^layout\s*:\s*['\"]?(\w+)['\"]?\s*(?:#.*)?$", re.M)


class UsageError(Exception):
    """A command-line mistake about a path: printed as one line, exit 2."""


def is_cvtsize_spec(path: Path) -> bool:
    """A YAML file that declares itself a cvtsize spec: the schema modeline naming cvtsize
    (what `cvtsize init` writes), the comment marker ``# cvtsize-spec``, or a top-level
    ``layout:`` that names one of cvtsize's layouts (pto, scvt)."""
    from ..pipeline import LAYOUT_STAGES

    try:
        with open(path, "rb") as fh:
            head = fh.read(65536).decode("utf-8", "replace")
    except OSError:
        return False
    if _MODELINE.search(head) or _MARKER.search(head):
        return True
    return any(m.group(1) in LAYOUT_STAGES for m in _LAYOUT.finditer(head))


#: folders a search for specs never enters (besides hidden ones): installed packages and caches
SKIP_DIRS = frozenset({"node_modules", "__pycache__", "site-packages", "venv", "_build"})


def _folder_specs(p: Path) -> list[Path]:
    """The cvtsize specs under folder ``p``, sorted; hidden folders (``.git``, ``.venv``) and
    SKIP_DIRS are not entered at all (a search must not read a repository's history)."""
    found = []
    for root, dirs, files in os.walk(p):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in SKIP_DIRS)
        for f in files:
            path = Path(root) / f
            if path.suffix in SPEC_SUFFIXES and not f.startswith(".") and path.is_file() \
                    and is_cvtsize_spec(path):
                found.append(path)
    return sorted(found)


def expand_specs(paths, only_specs: bool = False):
    """Folders become the cvtsize specs inside them (recursively, sorted, hidden folders
    left out); files that are not YAML are skipped with a note; with ``only_specs`` (the
    pre-commit hook) a YAML file that does not declare itself a spec is skipped too.  An
    empty argument is a usage error (it would name the current folder)."""
    out, notes = [], []
    for raw in paths:
        text = str(raw)
        if not text.strip():
            raise UsageError("SPEC: an empty argument names no file (a variable that is not "
                             "set?); give a spec or a folder, '.' for this one")
        p = Path(raw)
        if text.endswith(("/", os.sep)) and p.is_file():
            raise UsageError(f"{text.rstrip('/')}: SPEC: is a file, not a folder (drop the "
                             "trailing '/')")
        if p.is_dir():
            found = _folder_specs(p)
            if not found:
                notes.append(f"{p}: no cvtsize spec in this folder")
            out += found
            continue
        if p.exists() and not p.is_file():
            raise UsageError(f"{p}: SPEC: not a regular file")
        if p.exists() and p.suffix not in SPEC_SUFFIXES:
            notes.append(f"{p}: skipped: not a YAML file")
            continue
        if only_specs and p.exists() and not is_cvtsize_spec(p):
            continue
        out.append(p)
    return out, notes


def _reads(spec: Path, data: set) -> bool:
    """Whether ``spec`` names one of the files ``data`` (resolved paths): from its validated
    fields (spec.data_files), or — a spec that does not validate — its text naming the file."""
    from ..spec import SpecErrors, data_files, validate_data
    from ..spec.loader import load_yaml

    try:
        raw_data, lines, raw = load_yaml(spec)
    except SpecErrors:
        return False
    try:
        named = data_files(validate_data(raw_data, lines, str(spec)), str(spec))
    except SpecErrors:
        text = raw.decode("utf-8", "replace")
        return any(d.name in text for d in data)
    return any(f.resolve() in data for f in named)


def specs_reading(paths, roots=()) -> list[Path]:
    """The specs that read one of the data files among ``paths`` (a changed FRF or cycle CSV
    in a commit): searched in ``roots`` (``[tool.cvtsize] specs``), or under the current
    folder."""
    data = {Path(p).resolve() for p in paths
            if Path(p).suffix not in SPEC_SUFFIXES and Path(p).is_file()}
    if not data:
        return []
    roots = [Path(s) for s in roots] or [Path(".")]
    candidates = []
    for r in roots:
        candidates += _folder_specs(r) if r.is_dir() else ([r] if r.is_file() else [])
    return [s for s in dict.fromkeys(candidates) if _reads(s, data)]


def ensure_writable(path: Path, option: str = "-o", folder: bool = False) -> None:
    """Fail early (UsageError) when ``path`` is a folder where a file is meant (or a file
    where a folder is meant), or its folder cannot take a new file."""
    path = Path(path)
    if not folder and path.is_dir():
        raise UsageError(f"{path}: {option}: is a folder; give a file name")
    if folder and path.exists() and not path.is_dir():
        raise UsageError(f"{path}: {option}: is a file; give a folder")
    if path.exists() and not folder and not path.is_file():
        raise UsageError(f"{path}: {option}: not a regular file")
    parent = path if folder else path.parent
    probe = parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise UsageError(f"{path}: {option}: cannot write into {probe}")
    try:   # a real write in the folder: /proc and read-only mounts say no only when tried
        parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".cvtsize-probe.", dir=parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise UsageError(f"{path}: {option}: cannot write there ({exc.strerror or exc})") from None


def umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: Path, text: str, option: str = "-o") -> None:
    """Write via a temporary file in the same folder: no partial file is ever left; an
    OSError is a UsageError naming the path."""
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        os.chmod(tmp, 0o666 & ~umask())   # mkstemp made it private; a report is not
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise UsageError(f"{path}: {option}: cannot write ({exc.strerror or exc})") from None
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)


def stdout_closed(code: int):
    """After a BrokenPipeError: point stdout at /dev/null (no second error at exit) and exit
    with ``code`` quietly."""
    try:
        to_devnull(sys.stdout.fileno())
    except ValueError:   # a stream without a file descriptor
        pass
    raise SystemExit(code)


def to_devnull(fd: int) -> None:
    """Point file descriptor ``fd`` at /dev/null (where it cannot be, leave it)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
    except OSError:
        return
    try:
        os.dup2(devnull, fd)
    except OSError:
        pass
    finally:
        os.close(devnull)
