"""The fuzz suite's fast profile (issue 15): hypothesis draws mutants of the bundled specs
across every mutation class of tests/fuzz.py and checks the property there (exit 0/1/2,
never 3; no traceback or warning on stderr; ≤ 2 s; every format renders; a failed report
leaves nothing). The examples are derandomized: the same cases every run. The long
profile is tests/fuzz_long.py (README, "Hostile input")."""
from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings

import fuzz

CASES = int(os.environ.get("CVTSIZE_FUZZ_CASES", "14"))


@settings(max_examples=CASES, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(fuzz.mutants())
def test_a_mutant_never_crashes_hangs_or_leaks(tmp_path_factory, case):
    from typer.testing import CliRunner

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
