"""CI, hooks and configuration (issue 24 items 8, 9, 12): the GitHub step's annotation limit,
a PR comment's length, a pre-commit hook that checks specs and the specs a changed data file
feeds, and ``[tool.cvtsize]`` found from the current folder up.  Each test runs the command
line and reads what it wrote."""
from __future__ import annotations

import json
import re

import pytest
import yaml

from conftest import ROOT, SPEC, write_valve_frf

from cvtsize.cli import app

SPECS = ROOT / "specs"
HOOKS = {h["id"]: h for h in yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())}


@pytest.fixture(scope="module")
def cached(tmp_path_factory):
    """Runs of the bundled specs through one result cache (each spec runs once for the
    module; tests/test_cache.py tests the cache itself)."""
    from conftest import CliRunner

    env = {"CVTSIZE_NO_CACHE": None, "CVTSIZE_CACHE_DIR": str(tmp_path_factory.mktemp("cache")),
           "GITHUB_ACTIONS": None}
    return lambda *args: CliRunner(env=env).invoke(app, list(args))


def _annotations(out: str, kind: str) -> list[str]:
    return [ln for ln in out.splitlines() if ln.startswith(f"::{kind} ")]


# --- 8. GitHub: at most 10 annotations of a kind per step, errors first ---------------------------
def test_8_the_repositorys_specs_stay_within_githubs_ten_per_step(cached):
    r = cached("check", str(SPECS), "-f", "github")
    assert r.exit_code == 0, r.stdout
    for kind in ("error", "warning", "notice"):
        assert len(_annotations(r.stdout, kind)) <= 10, kind
    doc = json.loads(cached("check", str(SPECS), "-f", "json").stdout)
    flagged = {c["id"] for run in doc["runs"] for c in run["checks"] if c["status"] != "pass"}
    text = r.stdout
    for cid in flagged:                         # every finding still named (grouped, or counted)
        fam = ".".join(cid.split(".")[:2])
        assert cid in text or fam in text, cid


def test_8_many_failures_are_grouped_errors_first(runner, variant):
    spec = variant("max_pressure: 60 bar ", "max_pressure: 5 bar ",
                   "required_safety_factor: 1.2", "required_safety_factor: 2.5",
                   "rated_power: 40 kW", "rated_power: 5 kW", name="many.yaml")
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    failed = [c for c in doc["checks"] if c["status"] == "FAIL"]
    assert len(failed) > 10                      # the case the limit is about
    out = runner.invoke(app, ["check", str(spec), "-f", "github"]).stdout
    errors, warnings = _annotations(out, "error"), _annotations(out, "warning")
    assert 1 <= len(errors) <= 10 and len(warnings) <= 10
    lines = out.splitlines()
    assert lines.index(errors[-1]) < min((lines.index(w) for w in warnings), default=10 ** 9)
    named = " ".join(errors)
    for c in failed:                             # each failed check named or its family counted
        assert c["id"] in named or ".".join(c["id"].split(".")[:2]) in named, c["id"]


# --- 8. a PR comment: --summary under 65 536 characters ---------------------------------------------
def test_8_the_summary_fits_a_pr_comment_and_the_full_report_does_not(cached):
    full = cached("check", str(SPECS), "-f", "markdown").stdout
    summary = cached("check", str(SPECS), "-f", "markdown", "--summary")
    assert summary.exit_code == 0
    assert len(full) > 65_536 > 60_000 >= len(summary.stdout)   # the 120 kB, and now
    for p in sorted(SPECS.glob("*.yaml")):
        assert f"specs/{p.name}" in summary.stdout or str(p) in summary.stdout
    assert "## PASSED" in summary.stdout and "![" not in summary.stdout


def test_8_the_summary_leaves_out_what_would_pass_its_budget(runner, variant, monkeypatch):
    from cvtsize.report import summary_md

    many = variant("max_pressure: 60 bar ", "max_pressure: 5 bar ",
                   "required_safety_factor: 1.2", "required_safety_factor: 2.5", name="many.yaml")
    one = runner.invoke(app, ["check", str(many), "-f", "markdown", "--summary"]).stdout
    assert "## FAILED" in one and "**what would pass:**" in one
    monkeypatch.setattr(summary_md, "BUDGET", len(one) + 2500)   # room for the table and one
    r = runner.invoke(app, ["check", str(many), str(SPEC), str(many), "-f", "markdown",
                            "--summary", "-j", "1"])
    assert r.exit_code == 1 and len(r.stdout) <= len(one) + 2500
    assert "## FAILED" in r.stdout and "more specs are not shown" in r.stdout
    monkeypatch.setattr(summary_md, "BUDGET", 3000)                # one spec, over budget:
    r = runner.invoke(app, ["check", str(many), "-f", "markdown", "--summary"])   # short lists
    assert len(r.stdout) <= 3000 and "more (`cvtsize check` shows every one)" in r.stdout


# --- 9. the pre-commit hook ---------------------------------------------------------------------
def _hook(runner, files, strict=False):
    entry = HOOKS["cvtsize-check-strict" if strict else "cvtsize-check"]["entry"].split()[1:]
    return runner.invoke(app, entry + [str(f) for f in files])


def test_9_the_hook_takes_csv_files_and_skips_yaml_that_is_no_spec(runner, tmp_path):
    assert HOOKS["cvtsize-check"]["types_or"] == ["yaml", "csv"]
    jekyll = tmp_path / "_config.yml"
    jekyll.write_text("layout: post\ntitle: my site\n")       # a top-level layout: key
    workflow = tmp_path / "ci.yml"
    workflow.write_text("on: push\nlayout: default\n")
    r = _hook(runner, [jekyll, workflow])
    assert r.exit_code == 0 and r.stdout == "", r.output
    marked = tmp_path / "design.yaml"                           # no modeline, the marker
    marked.write_text("# cvtsize-spec\n" + "\n".join(SPEC.read_text().splitlines()[1:]) + "\n")
    r = _hook(runner, [jekyll, marked])
    assert r.exit_code == 0 and "PASSED" in r.stdout and "_config" not in r.output


def test_9_a_changed_data_file_checks_the_specs_that_read_it(runner, tmp_path, monkeypatch):
    repo = tmp_path / "repo"
    (repo / "specs" / "data").mkdir(parents=True)
    text = SPEC.read_text()
    for old, new in (("      gain: 1e5 N\n", "      frf_file: data/valve.csv\n"),
                     ("      poles: [5 Hz]\n", ""), ("      delay: 2 ms\n", "")):
        text = text.replace(old, new, 1)
    (repo / "specs" / "measured.yaml").write_text(text)
    (repo / "specs" / "other.yaml").write_text(SPEC.read_text())   # reads no data file
    csv = repo / "specs" / "data" / "valve.csv"
    write_valve_frf(csv, 1e5, points=400)
    monkeypatch.chdir(repo)
    r = _hook(runner, [csv.relative_to(repo)])
    assert r.exit_code == 0, r.output
    assert "measured.yaml" in r.stdout and "other.yaml" not in r.stdout
    csv.write_text("frequency_hz,magnitude_db,phase_deg\n1,oops,0\n")   # a broken data file
    r = _hook(runner, [csv.relative_to(repo)])
    assert r.exit_code == 2 and "valve.csv" in r.stderr
    (repo / "notes.csv").write_text("a,b\n1,2\n")                   # read by no spec
    assert _hook(runner, [repo / "notes.csv"]).exit_code == 0


# --- 12. [tool.cvtsize] in pyproject.toml -------------------------------------------------------
def _project(tmp_path, toml: str):
    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "truck.yaml").write_text((SPECS / "scvt-truck.yaml").read_text())
    failing = SPEC.read_text().replace("rated_power: 40 kW", "rated_power: 25 kW", 1)
    (tmp_path / "specs" / "pto.yaml").write_text(failing)
    (tmp_path / "pyproject.toml").write_text("[project]\nname = 'x'\n\n" + toml)
    (tmp_path / "deep" / "er").mkdir(parents=True)
    return tmp_path / "deep" / "er"


def test_12_a_bare_check_reads_tool_cvtsize_from_up_the_tree(runner, tmp_path, monkeypatch):
    sub = _project(tmp_path, '[tool.cvtsize]\nspecs = ["specs"]\nignore = ["clamping.rated_power"]'
                             '\nformat = "json"\n')
    monkeypatch.chdir(sub)
    r = runner.invoke(app, ["check"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)                                   # format = "json"
    assert len(doc["runs"]) == 2
    pto = next(d for d in doc["runs"] if d["spec"]["path"].endswith("pto.yaml"))
    c = next(c for c in pto["checks"] if c["id"] == "clamping.rated_power")
    assert c["status"] == "waived" and "pyproject.toml" in c["waiver"]["reason"]
    assert runner.invoke(app, ["check", "-f", "text"]).stdout.startswith("PASSED")   # -f wins


def test_12_strict_from_the_config_and_no_strict_overrides_it(runner, tmp_path, monkeypatch):
    sub = _project(tmp_path, '[tool.cvtsize]\nspecs = ["specs/truck.yaml", "specs/pto.yaml"]\n'
                             'strict = true\nignore = ["clamping.rated_power"]\n')
    monkeypatch.chdir(sub)
    strict = runner.invoke(app, ["check", "-f", "json"])
    assert strict.exit_code == 1 and json.loads(strict.stdout)["strict"] is True   # warnings fail
    loose = runner.invoke(app, ["check", "-f", "json", "--no-strict"])
    assert loose.exit_code == 0 and json.loads(loose.stdout)["strict"] is False


@pytest.mark.parametrize("toml, line, words", [
    ('[tool.cvtsize]\nspecs = ["specs"]\nstrictt = true\n', 6, "did you mean 'strict'"),
    ('[tool.cvtsize]\nspecs = "specs"\n', 5, "must be a list"),
    ('[tool.cvtsize]\nstrict = "yes"\n', 5, "must be true or false"),
    ('[tool.cvtsize]\nspecs = ["specs"]\nignore = ["*"]\n', None, "names no check or family"),
    ('[tool.cvtsize]\nspecs = ["specs"]\nformat = "xml"\n', None, "not one of"),
    ('[tool.cvtsize\nspecs = ["specs"]\n', None, "not valid TOML"),
])
def test_12_a_bad_config_is_a_usage_error_at_its_line(runner, tmp_path, monkeypatch, toml, line,
                                                       words):
    sub = _project(tmp_path, toml)
    monkeypatch.chdir(sub)
    r = runner.invoke(app, ["check"])
    assert r.exit_code == 2 and words in r.stderr and r.stdout == "", r.output
    if line is not None:
        assert re.search(rf"pyproject\.toml:{line}: tool\.cvtsize\.\w+: ", r.stderr), r.stderr


def test_12_without_a_config_a_bare_check_is_a_usage_error(runner, tmp_path, monkeypatch):
    (tmp_path / "pyproject.toml").write_text("[tool.ruff]\nline-length = 100\n")  # another tool's
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["check"])
    assert r.exit_code == 2 and "[tool.cvtsize]" in r.stderr


# --- 12. the bundled specs pass the strict hook out of the box ----------------------------------
def test_12_the_bundled_specs_pass_the_strict_hook(cached):
    """README: the reference spec fails the strict hook no more (it had 10 unwaived warnings):
    each accepted finding is waived in the spec with its reason; what the waivers accept is
    model validity only, and every waiver is used."""
    entry = HOOKS["cvtsize-check-strict"]["entry"].split()[1:]
    specs = sorted(str(p) for p in SPECS.glob("*.yaml"))
    r = cached(*entry, *specs)
    assert r.exit_code == 0, r.output
    doc = json.loads(cached("check", *specs, "-f", "json", "--strict").stdout)
    for run in doc["runs"]:
        assert run["exit_code"] == 0 and run["passed"]
        waived = [c for c in run["checks"] if c["status"] == "waived"]
        text = (ROOT / run["spec"]["path"]).read_text() if not run["spec"]["path"].startswith("/") \
            else open(run["spec"]["path"]).read()
        for c in waived:
            assert c["waiver"]["reason"] and len(c["waiver"]["reason"]) > 40   # a reason, not a word
            if "thesis-gains" not in run["spec"]["path"]:      # that spec shows as-built gains
                assert c["severity"] == "warning", c["id"]
        assert all(c["status"] == "pass" for c in run["checks"] if c["id"].endswith(".used"))
        assert "waive:" in text or not waived
