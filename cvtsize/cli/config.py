"""Project configuration: ``[tool.cvtsize]`` in pyproject.toml, found as ruff and pytest find
theirs — the nearest pyproject.toml with that table, from the current folder up.

    [tool.cvtsize]
    specs = ["specs"]             # what a bare `cvtsize check` checks (files or folders)
    ignore = ["control.open_loop"]  # waived for every run, as --ignore (with that reason)
    strict = true                 # as --strict (--no-strict overrides it)
    format = "text"               # the default --format (GITHUB_ACTIONS's github comes after)

Paths in ``specs`` are relative to the pyproject.toml's folder.  A table with an unknown key or
a value of the wrong kind is a usage error at its line (exit 2); a pyproject.toml that is not
valid TOML is one only when it holds a ``[tool.cvtsize]`` table (another tool's file is not
cvtsize's to judge).

Functions
---------
find(start)        → Config (the defaults when no pyproject.toml from ``start`` up has the table)
"""
from __future__ import annotations

import re
from pathlib import Path

from ..records import dataclass
from .files import UsageError

TABLE = "tool.cvtsize"
KEYS = {"specs": "a list of spec files or folders", "ignore": "a list of check ids or patterns",
        "strict": "true or false", "format": "a --format name"}


@dataclass(frozen=True)
class Config:
    path: Path | None = None       # the pyproject.toml it came from
    specs: tuple = ()              # resolved against the file's folder
    ignore: tuple = ()
    strict: bool | None = None
    format: str | None = None


def _load_toml(text: str):
    try:
        import tomllib
    except ModuleNotFoundError:      # Python 3.10
        import tomli as tomllib
    return tomllib.loads(text), tomllib.TOMLDecodeError


def _line(text: str, key: str) -> int:
    """The line of ``key =`` inside the ``[tool.cvtsize]`` table (its header's line, else)."""
    lines = text.splitlines()
    start = next((i for i, ln in enumerate(lines) if re.match(r"^\s*\[tool\.cvtsize\]", ln)), 0)
    for i in range(start + 1, len(lines)):
        if re.match(r"^\s*\[", lines[i]):
            break
        if re.match(rf"^\s*{re.escape(key)}\s*=", lines[i]):
            return i + 1
    return start + 1


def _read(path: Path) -> dict | None:
    """The ``[tool.cvtsize]`` table of ``path`` (None when it has none)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    if "cvtsize" not in text:
        return None
    try:
        data, _ = _load_toml(text)
    except Exception as exc:  # noqa: BLE001 - tomllib.TOMLDecodeError (or tomli's)
        if re.search(r"^\s*\[\s*tool\.cvtsize\b", text, re.M):
            raise UsageError(f"{path}: {TABLE}: not valid TOML ({exc})") from None
        return None
    table = data.get("tool", {}).get("cvtsize")
    return None if table is None else {"table": table, "text": text}


def _check(path: Path, table, text: str) -> Config:
    if not isinstance(table, dict):
        raise UsageError(f"{path}:{_line(text, 'cvtsize')}: {TABLE}: must be a table")
    for key, value in table.items():
        where = f"{path}:{_line(text, key)}: {TABLE}.{key}"
        if key not in KEYS:
            import difflib

            close = difflib.get_close_matches(key, list(KEYS), n=1)
            raise UsageError(f"{where}: unknown key" + (f" (did you mean '{close[0]}'?)" if close
                             else f" (allowed: {', '.join(KEYS)})"))
        ok = (isinstance(value, bool) if key == "strict" else isinstance(value, str)
              if key == "format" else isinstance(value, list) and
              all(isinstance(v, str) and v.strip() for v in value))
        if not ok:
            raise UsageError(f"{where}: must be {KEYS[key]}, got {value!r}")
    specs = tuple(_shown(path.parent / s) for s in table.get("specs", []))
    return Config(path, specs, tuple(table.get("ignore", [])), table.get("strict"),
                  table.get("format"))


def _shown(p: Path) -> str:
    """``p`` relative to the current folder when it is below it (as the user would type it)."""
    import os

    try:
        rel = os.path.relpath(p)
    except ValueError:               # another drive (Windows)
        return str(p)
    return rel if not rel.startswith("..") else str(p)


def find(start: Path | None = None) -> Config:
    """The nearest ``[tool.cvtsize]`` from ``start`` (the current folder) up, checked."""
    here = Path(start or Path.cwd()).resolve()
    for folder in (here, *here.parents):
        candidate = folder / "pyproject.toml"
        if candidate.is_file():
            found = _read(candidate)
            if found is not None:
                return _check(candidate, found["table"], found["text"])
    return Config()
