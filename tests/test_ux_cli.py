"""The command line's conventions (issue 24 items 2, 3, 12): nothing checked is never green, a
path no system can open is a usage error, options that contradict each other are refused, the
help's summaries are whole.  Each test runs the command line and reads its exit code and
output."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT, SPEC

from cvtsize.cli import app

README = (ROOT / "README.md").read_text()


def _cli(*args, env=None, cwd=None):
    e = dict(os.environ, CVTSIZE_NO_CACHE="1", **(env or {}))
    e.pop("GITHUB_ACTIONS", None)
    return subprocess.run([sys.executable, "-m", "cvtsize", *args], capture_output=True,
                          text=True, env=e, cwd=cwd)


# --- 2. checking nothing is not green -----------------------------------------------------
def test_2_a_folder_without_a_spec_exits_5_in_every_format(runner, tmp_path):
    empty = tmp_path / "specs-renamed"
    empty.mkdir()
    (empty / "notes.yaml").write_text("title: not a spec\n")
    for fmt in ("text", "json", "junit", "github", "markdown"):
        r = runner.invoke(app, ["check", str(empty), "-f", fmt])
        assert r.exit_code == 5, (fmt, r.output)
        assert str(empty) in r.output and "nothing checked" in r.output   # GitHub: on stdout
    doc = json.loads(runner.invoke(app, ["check", str(empty), "-f", "json"]).stdout)
    assert doc["exit_code"] == 5 and doc["runs"] == [] and doc["errors"][0]["file"] == str(empty)
    gh = runner.invoke(app, ["check", str(empty), "-f", "github"]).stdout
    assert gh.startswith("::error ") and "nothing checked" in gh
    assert runner.invoke(app, ["check", str(empty), "--exit-zero"]).exit_code == 5


def test_2_the_exit_code_is_documented_in_the_readme_and_the_help():
    assert "**5** nothing checked" in README
    r = _cli("check", "-h", env={"COLUMNS": "100"})
    assert "5 nothing checked" in " ".join(r.stdout.split())


def test_2_an_empty_argument_is_a_usage_error_and_reads_no_folder(tmp_path):
    (tmp_path / "cvtsize.yaml").write_text(SPEC.read_text())   # would be found by a scan of "."
    r = _cli("check", "", cwd=tmp_path)
    assert r.returncode == 2 and "empty argument" in r.stderr and r.stdout == ""


def test_2_a_folder_search_does_not_enter_hidden_folders(runner, tmp_path):
    (tmp_path / ".git" / "objects").mkdir(parents=True)
    (tmp_path / ".git" / "objects" / "old.yaml").write_text(SPEC.read_text())
    (tmp_path / "node_modules").mkdir()
    (tmp_path / "node_modules" / "x.yaml").write_text(SPEC.read_text())
    assert runner.invoke(app, ["check", str(tmp_path)]).exit_code == 5


def test_2_the_pre_commit_hook_with_no_spec_among_the_files_passes(runner, tmp_path):
    other = tmp_path / "_config.yml"
    other.write_text("layout: post\ntitle: a Jekyll site\n")
    r = runner.invoke(app, ["check", "--quiet", "--only-specs", str(other)])
    assert r.exit_code == 0, r.output


# --- 3. a path no system can open -----------------------------------------------------------
LONG = "a" * 300 + ".yaml"


@pytest.mark.parametrize("args", [
    ["check", LONG], ["report", LONG], ["simulate", LONG], ["diff", LONG, LONG],
    ["identify", LONG, "--input", "u", "--output", "y"], ["check", str(SPEC), "-o", LONG],
    ["init", LONG], ["schema", "-o", LONG], ["excite", "-o", LONG],
    ["report", str(SPEC), "-o", LONG],
])
def test_3_a_file_name_too_long_is_exit_2_not_3(runner, tmp_path, args):
    args = [str(tmp_path / a) if a == LONG else a for a in args]
    r = runner.invoke(app, args)
    assert r.exit_code == 2, r.output
    assert "internal error" not in r.output and "Traceback" not in r.output
    assert "too long" in r.stderr


def test_3_a_tiny_number_in_a_spec_field_is_not_an_internal_error(runner, variant):
    """``1e-308`` anywhere a number goes (issue 24 item 3): 0, 1 or 2, never 3."""
    import re

    text = SPEC.read_text()
    fields = sorted({m.group(1) for m in re.finditer(r"^\s+(\w+): [0-9.]+ ?[a-zA-Z/%^*]*\s", text,
                                                     re.M)})
    assert len(fields) > 20
    for name in fields[::2]:          # every other field (tests/fuzz.py REGRESSIONS keeps four)
        line = next(ln for ln in text.splitlines() if re.match(rf"^\s+{name}: [0-9.]", ln))
        value = line.split(":", 1)[1].split("#")[0].strip()
        unit = value.split(" ", 1)[1] if " " in value else ""
        spec = variant(line, line.replace(value, f"1e-308 {unit}".strip(), 1), name=f"{name}.yaml")
        r = runner.invoke(app, ["check", str(spec), "-q"])
        assert r.exit_code in (0, 1, 2), (name, r.output[-400:])


# --- 12. conventions ------------------------------------------------------------------------
def test_12_quiet_and_verbose_together_are_refused(runner):
    r = runner.invoke(app, ["check", str(SPEC), "-q", "-v"])
    assert r.exit_code == 2 and "-q" in r.stderr and "-v" in r.stderr and r.stdout == ""


def test_12_the_command_summaries_are_whole_sentences():
    r = _cli("-h", env={"COLUMNS": "80"})
    commands = r.stdout[r.stdout.index("Commands:"):].splitlines()[1:]
    entries, cur = [], ""
    for ln in commands:
        if ln.startswith("  ") and not ln.startswith("    "):
            if cur:
                entries.append(cur)
            cur = ln.strip()
        else:
            cur += " " + ln.strip()
    entries.append(cur)
    assert len(entries) >= 8
    for e in entries:
        summary = e.split(None, 1)[1]
        assert summary.endswith(".") and not summary.endswith("...") and "(eq." not in \
            summary.replace("(eq. 2.23 / 3.30)", ""), e
        assert summary.count("(") == summary.count(")"), e
