"""What every benchmark script times a whole process with (imported by them: a script's own
folder is first on sys.path when it runs as `python tests/benchmarks/<script>.py`).

Functions
---------
process(cmd, cwd=ROOT, env=None)   → (wall [s], CPU [s], exit code) of one command, its
                                     children's CPU included (user + system, RUSAGE_CHILDREN)
without_bytecode_switch(env=None)  the environment without PYTHONDONTWRITEBYTECODE: an
                                     installed package runs from bytecode, and a timed process
                                     may write and reuse __pycache__ (this machine sets it)
static_spec()                      → the reference spec without its simulation section, in a
                                     temporary folder (tests/conftest.py SPEC, without importing
                                     conftest and its session settings)
worktree(ref)                      a temporary git worktree of commit ``ref`` (a context)
"""
from __future__ import annotations

import contextlib
import os
import resource
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def static_spec() -> Path:
    text = (ROOT / "specs" / "cs-pto.yaml").read_text()
    out = Path(tempfile.mkdtemp(prefix="cvtsize-bench-")) / "cs-pto.yaml"
    out.write_text(text[:text.index("\nsimulation:")] + "\n")
    return out


@contextlib.contextmanager
def worktree(ref: str):
    """The tree of commit ``ref`` checked out into a temporary folder, removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="cvtsize-ref-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(tree), ref], cwd=ROOT,
                       check=True, capture_output=True)
        try:
            yield tree
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           check=False, capture_output=True)


def without_bytecode_switch(env=None) -> dict:
    env = dict(os.environ if env is None else env)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def process(cmd, cwd=ROOT, env=None) -> tuple[float, float, int]:
    """(wall, CPU, exit code) of one command, its output discarded."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    code = subprocess.run(cmd, cwd=cwd, env=env, check=False, stdout=subprocess.DEVNULL,
                          stderr=subprocess.DEVNULL).returncode
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), code
