"""Golden outputs (issue 11's guard): the JSON and markdown of every bundled spec and
starter, byte for byte.

A refactoring commit keeps these green.  A commit that changes behaviour on purpose
regenerates them in its own commit, with the reason in the message:

    python -m pytest tests/test_golden.py --update-goldens
"""
from __future__ import annotations

from pathlib import Path

import pytest

from conftest import ROOT
from cvtsize.cli import app

GOLDEN = ROOT / "tests" / "golden"
SPECS = ["cs-pto", "cs-pto-thesis-gains", "scvt-truck"]
STARTERS = ["pto", "scvt"]


def _outputs(runner, path: str) -> dict[str, str]:
    json_out = runner.invoke(app, ["check", path, "--format", "json"]).stdout
    md_out = runner.invoke(app, ["report", path]).stdout
    return {"json": json_out, "md": md_out}


def _compare(request, name: str, outputs: dict[str, str]):
    update = request.config.getoption("--update-goldens")
    for ext, text in outputs.items():
        assert text, f"{name}.{ext}: no output"
        f = GOLDEN / f"{name}.{ext}"
        if update:
            f.write_text(text, encoding="utf-8")
            continue
        assert f.is_file(), f"{f} missing: run with --update-goldens"
        expected = f.read_text(encoding="utf-8")
        if text != expected:   # show the first differing line, not the whole document
            a, b = expected.splitlines(), text.splitlines()
            i = next((k for k, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
            pytest.fail(f"{name}.{ext} differs from the golden at line {i + 1}:\n"
                        f"  golden: {a[i] if i < len(a) else '<end>'}\n"
                        f"  now:    {b[i] if i < len(b) else '<end>'}")


@pytest.mark.parametrize("name", SPECS)
def test_bundled_spec_outputs_are_golden(request, runner, monkeypatch, name):
    monkeypatch.chdir(ROOT)
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
    _compare(request, name, _outputs(runner, f"specs/{name}.yaml"))


@pytest.mark.parametrize("layout", STARTERS)
def test_starter_outputs_are_golden(request, runner, monkeypatch, tmp_path, layout):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
    spec = f"starter-{layout}.yaml"
    assert runner.invoke(app, ["init", spec, "--layout", layout]).exit_code == 0
    _compare(request, f"starter-{layout}", _outputs(runner, spec))
