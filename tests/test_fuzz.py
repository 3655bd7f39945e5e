"""The fuzz suite (issue 15), property of tests/fuzz.py: every mutant of the bundled specs
exits 0, 1 or 2 (never 3), with no traceback or warning on stderr, renders in every format
with the same exit code, and a failed report leaves nothing.

* the fast profile, in every run: ``CASES`` hypothesis cases (derandomized: the same cases
  every run) and one fixed case per mutation class;
* the long profile, behind the marker ``fuzz_long`` (deselected by default):
  ``python -m pytest -m fuzz_long`` runs tests/fuzz_long.py's campaign
  (``CVTSIZE_FUZZ_LONG_CASES``, default 5000 cases on 2 processes), which also reports the
  slow cases. No test here asserts a wall time.
"""
from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings

import fuzz

CASES = int(os.environ.get("CVTSIZE_FUZZ_CASES", "6"))
LONG_CASES = int(os.environ.get("CVTSIZE_FUZZ_LONG_CASES", "5000"))


@settings(max_examples=CASES, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(fuzz.mutants())
def test_a_mutant_never_crashes_or_leaks(tmp_path_factory, case):
    from conftest import CliRunner

    base, cls, seed = case
    fuzz.check_case(CliRunner(), tmp_path_factory.mktemp("fuzz"), base, cls, seed,
                    report=seed % 4 == 0)


@pytest.mark.parametrize("cls", sorted(fuzz.CLASSES))
def test_every_mutation_class_once(runner, tmp_path, cls):
    """One fixed mutant per class and base family, so every class runs in every test run."""
    base = {"anchors and aliases": "cs-pto", "encoding": "scvt-truck"}.get(cls, "cs-pto")
    fuzz.check_case(runner, tmp_path, base, cls, seed=sum(map(ord, cls)))


@pytest.mark.parametrize("name", [r[0] for r in fuzz.REGRESSIONS])
def test_every_regression_of_issue_24(runner, tmp_path, name):
    """The exit-3 and absurd-value cases of issue 24 (items 1-3), each kept as a fixed case."""
    fuzz.check_regression(runner, tmp_path, name)


@pytest.mark.parametrize("name", fuzz.ARG_REGRESSIONS)
def test_every_command_line_regression_of_issue_24(runner, tmp_path, name):
    fuzz.check_arg_regression(runner, tmp_path, name)


@pytest.mark.fuzz_long
def test_the_long_profile(capsys):
    import fuzz_long

    code = fuzz_long.main(["--cases", str(LONG_CASES), "--jobs", str(os.cpu_count() or 2)])
    out = capsys.readouterr().out
    print(out)
    assert code == 0, out
