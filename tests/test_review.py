"""Output people can read (issue 14): one test (or more) per finding of the issue, numbered
as there. The judges are the outputs' own contracts — the JUnit schema (tests/data/), the
JSON document, what a terminal of 80 columns shows — never the renderer's own code.
"""
from __future__ import annotations

import json
import os
import re
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import ERROR_LINE, ROOT, SPEC, drawn as _drawn

from cvtsize.cli import app

GAINS = ROOT / "specs" / "cs-pto-thesis-gains.yaml"
TRUCK = ROOT / "specs" / "scvt-truck.yaml"


def _cli(*args, env=None, cwd=None):
    """The real process (terminal width, pipes, environment), not the in-process runner."""
    e = dict(os.environ, **(env or {}))
    e.pop("FORCE_COLOR", None)
    return subprocess.run([sys.executable, "-m", "cvtsize", *args], capture_output=True,
                          text=True, env=e, cwd=cwd)


@pytest.fixture
def one_failure(variant):
    return variant("rated_power: 40 kW", "rated_power: 25 kW", name="one-failure.yaml")


# --- 1. summary first, -q, -v, the real width, nothing broken ------------------------------
def test_1_the_default_fits_one_screen_and_never_breaks_an_id(runner):
    r = _cli("check", str(SPEC), env={"COLUMNS": "80"})
    assert r.returncode == 0
    lines = r.stdout.splitlines()
    assert len(lines) <= 30
    for ln in lines:             # 80 columns, unless one word (a long path) needs more
        assert len(ln) <= 80 or len(max(ln.split(), key=len)) > 80 - 10, ln
    assert lines[0].startswith("PASSED")
    verbose = _cli("check", str(SPEC), "-v", env={"COLUMNS": "60"}).stdout
    doc = json.loads(runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout)
    words = set(verbose.split())
    for c in doc["checks"]:                       # every id whole, on one line
        assert any(c["id"] in w for w in words), c["id"]
    kin = doc["results"]["kinematics"]
    for b in kin["bands"]:                        # numbers whole too
        assert f"{b['primary_speed_rpm']:.0f}" in words


def test_1_quiet_prints_the_verdict_and_the_failures_only(one_failure):
    r = _cli("check", str(one_failure), "-q", env={"COLUMNS": "100"})
    assert r.returncode == 1
    out = r.stdout
    assert out.startswith("FAILED") and "clamping.rated_power" in out
    assert "kappa_range" not in out and "Stages" not in out


# --- 2. a failed check reads as a failure, with its line, value and limit -----------------
FAILING = [
    ("rated_power: 40 kW", "rated_power: 25 kW", "clamping.rated_power"),
    ("max_pressure: 60 bar", "max_pressure: 20 bar", "clamping.pressure.rated.up"),
    ("coverage_margin: 0.2", "coverage_margin: 0.5", "kinematics.coverage"),
    ("max_axial_speed: 12 mm/s", "max_axial_speed: 2 mm/s", "hydraulics.axial_speed"),
]
PASS_WORDS = ("within", "≥ required", "holds", "delivers the demand", "conserved at every", "met ")


@pytest.mark.parametrize("old, new, cid", FAILING)
def test_2_a_failed_check_says_what_failed(runner, variant, old, new, cid):
    spec = variant(old, new)
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    c = next(c for c in doc["checks"] if c["id"] == cid)
    assert c["status"] == "FAIL"
    assert not any(w in c["message"] for w in PASS_WORDS), c["message"]
    # the text's content (the real process's width and pipes are test_1's and test_9's)
    text = runner.invoke(app, ["check", str(spec)], env={"COLUMNS": "100"}).stdout
    assert f"{spec}:{c['spec_line']}" in text and cid in text
    md = runner.invoke(app, ["check", str(spec), "-f", "markdown"]).stdout
    failed_line = next(ln for ln in md.splitlines() if ln.startswith(f"- `{cid}`"))
    assert "against the limit" in failed_line and f"spec line {c['spec_line']}" in failed_line


# --- 3. waivers -------------------------------------------------------------------------
def _with_waiver(variant, pattern, expires):
    spec = variant("rated_power: 40 kW", "rated_power: 25 kW", name="waived.yaml")
    text = spec.read_text() + (f"\nwaive:\n  - check: {pattern}\n    reason: a derated variator, "
                               f"accepted by the design review\n    expires: {expires}\n"
                               "    owner: drivetrain\n")
    spec.write_text(text)
    return spec


def test_3_a_waived_check_is_shown_as_waived_in_every_format(runner, variant):
    spec = _with_waiver(variant, "clamping.rated_*", "2999-01-01")
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    assert doc["exit_code"] == 0 and doc["passed"]
    c = next(c for c in doc["checks"] if c["id"] == "clamping.rated_power")
    assert c["status"] == "waived" and c["waiver"]["reason"].startswith("a derated variator")
    assert c["waiver"]["owner"] == "drivetrain" and c["waiver"]["expires"] == "2999-01-01"
    text = runner.invoke(app, ["check", str(spec)], env={"COLUMNS": "100"}).stdout
    assert "Waived (1)" in text and "reason: a derated variator" in text
    md = runner.invoke(app, ["check", str(spec), "-f", "markdown"]).stdout
    assert "**a derated variator, accepted by the design review**" in md
    root = ET.fromstring(runner.invoke(app, ["check", str(spec), "-f", "junit"]).stdout)
    case = next(tc for tc in root.iter("testcase") if tc.get("name") == "clamping.rated_power")
    assert case.find("skipped").get("message").startswith("waived: a derated variator")
    gh = runner.invoke(app, ["check", str(spec), "-f", "github"]).stdout
    assert any(ln.startswith("::notice ") and "clamping.rated_power" in ln for ln in gh.splitlines())
    used = next(c for c in doc["checks"] if c["id"] == "waive.0.used")
    assert used["passed"]


def test_3_an_expired_waiver_fails_and_an_unused_one_warns(runner, variant):
    spec = _with_waiver(variant, "clamping.rated_power", "2001-01-01")
    doc = json.loads(runner.invoke(app, ["check", str(spec), "-f", "json"]).stdout)
    assert doc["exit_code"] == 1
    ids = {c["id"]: c for c in doc["checks"]}
    assert ids["clamping.rated_power"]["status"] == "FAIL"
    assert ids["waive.0.in_force"]["status"] == "FAIL"
    assert "expired on 2001-01-01" in ids["waive.0.in_force"]["message"]
    assert ids["waive.0.in_force"]["spec_line"] == next(
        i for i, ln in enumerate(spec.read_text().splitlines(), 1) if "- check:" in ln)
    stale = _with_waiver(variant, "no.such.check", "2999-01-01")
    doc = json.loads(runner.invoke(app, ["check", str(stale), "-f", "json"]).stdout)
    ids = {c["id"]: c for c in doc["checks"]}
    assert ids["waive.0.used"]["status"] == "warn" and doc["exit_code"] == 1  # the failure stays


def test_3_today_can_be_pinned_and_ignore_waives_for_one_run(runner, variant, monkeypatch):
    spec = _with_waiver(variant, "clamping.rated_power", "2030-06-30")
    monkeypatch.setenv("CVTSIZE_TODAY", "2030-07-01")
    assert runner.invoke(app, ["check", str(spec)]).exit_code == 1
    monkeypatch.setenv("CVTSIZE_TODAY", "2030-06-30")
    assert runner.invoke(app, ["check", str(spec)]).exit_code == 0
    plain = variant("rated_power: 40 kW", "rated_power: 25 kW", name="plain.yaml")
    r = runner.invoke(app, ["check", str(plain), "--ignore", "clamping.rated_power", "-f", "json"])
    c = next(c for c in json.loads(r.stdout)["checks"] if c["id"] == "clamping.rated_power")
    assert r.exit_code == 0 and c["waiver"]["source"] == "--ignore"


def test_3_the_starters_pass_strict_out_of_the_box(runner, tmp_path):
    for layout in ("pto", "scvt"):
        path = tmp_path / layout / "cvtsize.yaml"
        assert runner.invoke(app, ["init", str(path), "--layout", layout]).exit_code == 0
        r = runner.invoke(app, ["check", str(path), "--strict"])
        assert r.exit_code == 0, r.output


# --- 4. diff ----------------------------------------------------------------------------
def test_4_diff_hides_float_noise_and_puts_flipped_checks_first(runner, variant):
    idle = variant("    idle: 550 rpm", "    idle: 700 rpm", name="idle.yaml")
    r = runner.invoke(app, ["diff", str(SPEC), str(idle), "-f", "markdown"])
    md = r.stdout
    for m in re.finditer(r"^\| (\S+) +\| (\S+) +\| (\S+) +\|", md, re.M):
        old, new = m.group(2), m.group(3)
        if re.fullmatch(r"-?[\d.e+-]+", old) and re.fullmatch(r"-?[\d.e+-]+", new):
            a, b = float(old), float(new)
            assert abs(a - b) > 1e-9 or a == b, m.group(0)
    failing = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    md = runner.invoke(app, ["diff", str(SPEC), str(failing), "-f", "markdown"]).stdout
    titles = re.findall(r"^### (.+)$", md, re.M)
    assert titles[0].startswith("Checks flipped")


def test_4_compact_fits_a_github_comment_and_says_what_it_left_out(runner):
    full = runner.invoke(app, ["diff", str(SPEC), str(GAINS), "-f", "markdown"]).stdout
    compact = runner.invoke(app, ["diff", str(SPEC), str(GAINS), "-f", "markdown", "--compact"]).stdout
    assert len(compact) < 60_000 < 65_536
    assert len(compact) < len(full)
    assert "more rows" in compact
    from cvtsize import diff as d

    budget = d.BUDGET
    try:
        d.BUDGET = 4000
        tiny = runner.invoke(app, ["diff", str(SPEC), str(GAINS), "-f", "markdown",
                                   "--compact"]).stdout
    finally:
        d.BUDGET = budget
    assert len(tiny) < 4000 and "more tables" in tiny


def test_4_fail_on_new_failures_only(runner, variant):
    failing = variant("rated_power: 40 kW", "rated_power: 25 kW", name="fail.yaml")
    moved = variant("    idle: 550 rpm", "    idle: 560 rpm", name="moved.yaml")
    f = ["diff", str(SPEC)]
    assert runner.invoke(app, f + [str(failing), "--fail-on", "new-failures"]).exit_code == 1
    assert runner.invoke(app, f + [str(moved), "--fail-on", "new-failures"]).exit_code == 0
    assert runner.invoke(app, f + [str(moved), "--fail-on", "any-change"]).exit_code == 1
    assert runner.invoke(app, ["diff", str(failing), str(SPEC), "--fail-on",
                               "new-failures"]).exit_code == 0     # a failure fixed


# --- 5. hooks -----------------------------------------------------------------------------
def test_5_the_hook_checks_every_declared_spec_quietly_in_one_run(runner, tmp_path):
    import yaml

    hooks = {h["id"]: h for h in yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())}
    hook = hooks["cvtsize-check"]
    assert hook["require_serial"] is True and hook["types_or"] == ["yaml", "csv"]
    assert runner.invoke(app, ["init", str(tmp_path / "cvtsize.yaml")]).exit_code == 0
    (tmp_path / "deploy").mkdir()
    (tmp_path / "deploy" / "workflow.yml").write_text("on: push\njobs: {}\n")   # not a spec
    (tmp_path / "elsewhere").mkdir()
    other = tmp_path / "elsewhere" / "truck.yaml"
    other.write_text(TRUCK.read_text())
    files = [str(tmp_path / "cvtsize.yaml"), str(tmp_path / "deploy" / "workflow.yml"), str(other)]
    args = hook["entry"].split()[1:] + files
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    assert "workflow.yml" not in r.output
    assert r.stdout.startswith("PASSED  2 specs: 2 passed")   # one run, the verdict first
    assert r.stdout.count("PASSED") == 5          # it, two specs and their two summary lines
    assert len(r.stdout.splitlines()) < 20
    strict = hooks["cvtsize-check-strict"]["entry"].split()[1:] + files
    assert runner.invoke(app, strict).exit_code == 0


# --- 6. output paths -------------------------------------------------------------------------
@pytest.mark.parametrize("args", [["report", str(SPEC)], ["check", str(SPEC)], ["schema"]])
def test_6_an_output_path_that_is_a_folder_is_a_usage_error(runner, tmp_path, args):
    target = tmp_path / "rep"
    target.mkdir()
    r = runner.invoke(app, args + ["-o", str(target)])
    assert r.exit_code == 2 and "is a folder" in r.stderr and "Traceback" not in r.output
    assert list(tmp_path.iterdir()) == [target] and not list(target.iterdir())


def test_6_an_unwritable_output_is_a_usage_error():
    r = _cli("schema", "-o", "/proc/x.json")
    assert r.returncode == 2 and r.stderr.startswith("/proc/x.json: -o: cannot write")


# --- 7. JSON ------------------------------------------------------------------------------
def test_7_json_has_the_exit_code_and_a_bad_spec_is_a_document(runner, variant):
    doc = json.loads(runner.invoke(app, ["check", str(SPEC), "-f", "json"]).stdout)
    assert doc["exit_code"] == 0 and doc["errors"] == []
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    r = runner.invoke(app, ["check", str(bad), "-f", "json"])
    assert r.exit_code == 2
    doc = json.loads(r.stdout)
    assert doc["exit_code"] == 2 and doc["passed"] is False
    e = doc["errors"][0]
    assert set(e) == {"file", "line", "path", "message"}
    assert e["path"] == "clamping.c_s" and e["line"] == next(
        i for i, ln in enumerate(bad.read_text().splitlines(), 1) if "c_s: oops" in ln)


# --- 8. JUnit -----------------------------------------------------------------------------
def _junit_schema():
    xmlschema = pytest.importorskip("xmlschema")
    return xmlschema.XMLSchema(str(ROOT / "tests" / "data" / "junit-10.xsd"))


@pytest.mark.parametrize("which", ["pass", "fail", "bad", "waived", "strict"])
def test_8_junit_validates_against_the_schema(runner, variant, which):
    schema = _junit_schema()
    specs = {"pass": [str(SPEC)], "strict": [str(SPEC), "--strict"],
             "fail": [str(variant("rated_power: 40 kW", "rated_power: 25 kW"))],
             "bad": [str(variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")), str(SPEC)],
             "waived": [str(GAINS)]}[which]
    xml = runner.invoke(app, ["check", *specs, "-f", "junit"]).stdout
    errors = list(schema.iter_errors(xml))
    assert not errors, errors[:3]
    root = ET.fromstring(xml)
    assert root.get("time") is not None
    assert all(s.get("time") is not None for s in root.iter("testsuite"))
    if which == "bad":
        f = root.find(".//testcase[@name='spec.valid']/error")
        assert f.get("type") == "SpecError" and "clamping.c_s" in f.get("message")


# --- 9. the command line ----------------------------------------------------------------
HELPED = ["check", "report", "diff", "simulate", "identify", "excite", "init", "schema"]


@pytest.fixture(scope="module")
def helps():
    """Every command's `-h` as a real process prints it (stdout a pipe, COLUMNS=100): one
    process runs the console entry point once per command, each help between markers, with
    its exit code."""
    marker = "=== cvtsize-help {} ==="
    code = ("import sys\nfrom cvtsize.cli import run\n"     # what `cvtsize` runs
            f"for c in {HELPED!r}:\n"
            f"    print({marker!r}.format(c), flush=True)\n"
            "    sys.argv = ['cvtsize', c, '-h']\n"
            "    code = run([c, '-h'])\n"
            "    print('=== exit', code, flush=True)\n")
    e = dict(os.environ, COLUMNS="100")
    e.pop("FORCE_COLOR", None)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=e).stdout
    parts = {}
    for c in HELPED:
        body = out.split(marker.format(c) + "\n", 1)[1]
        text, rest = body.split("=== exit ", 1)
        parts[c] = (int(rest.split()[0] if rest.split()[0] != "None" else 0), text)
    return parts


@pytest.mark.parametrize("command", HELPED)
def test_9_help_reads_like_ruff_and_pytest(helps, command):
    code, text = helps[command]
    assert code == 0 and text.startswith("Usage: cvtsize " + command), text[:200]
    for bad in ("<bool>", "<list[", "{specs}", "{spec}", "{data}", "<Path>", "<path>", "<float",
                "<int>", "<str>", ">..."):
        assert bad not in text, (bad, text)
    if command == "check":
        assert "3 an internal error" in text and "-o, --output FILE" in text
        assert "--color WHEN" in text


def test_9_folders_expand_and_other_files_are_skipped(runner, tmp_path):
    r = runner.invoke(app, ["check", str(ROOT / "specs")])
    assert r.exit_code == 0
    assert r.stdout.count("PASSED") >= 3 + 1      # three specs and the summary
    # a shell glob's files (the reference spec, checked just above, left out: its drive cycle)
    files = [p for p in sorted((ROOT / "specs").iterdir()) if p.name != "cs-pto.yaml"]
    r = runner.invoke(app, ["check", *map(str, files)])
    assert r.exit_code == 0 and "cvtsize.schema.json: skipped: not a YAML file" in r.stderr
    r = runner.invoke(app, ["check", f"{SPEC}/"])
    assert r.exit_code == 2 and "is a file, not a folder" in r.stderr


def test_9_colour_on_request_and_never(runner):
    always = _cli("check", str(SPEC), "--color", "always").stdout
    never = _cli("check", str(SPEC), "--color", "never", env={"FORCE_COLOR": "1"}).stdout
    assert "\x1b[" in always and "\x1b[" not in never


def test_9_a_closed_pipe_ends_quietly_with_the_runs_code():
    p = subprocess.Popen([sys.executable, "-m", "cvtsize", "check", str(SPEC), "-v"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         env=dict(os.environ, COLUMNS="80"))
    p.stdout.readline()
    p.stdout.close()                              # the reader goes away, as `| head -1`
    err = p.stderr.read().decode()
    assert p.wait() == 0 and "Traceback" not in err and "BrokenPipe" not in err


def test_9_writers_say_what_they_wrote_and_report_takes_several_specs(runner, tmp_path):
    r = runner.invoke(app, ["schema", "-o", str(tmp_path / "s.json")])
    assert r.exit_code == 0 and f"wrote {tmp_path / 's.json'}" in r.stderr
    r = runner.invoke(app, ["report", str(SPEC), str(TRUCK), "-o", str(tmp_path / "rep"),
                            "--no-plots"])
    assert r.exit_code == 0
    assert sorted(p.name for p in (tmp_path / "rep").iterdir()) == [f"{SPEC.stem}.md",
                                                                    "scvt-truck.md"]
    assert f"wrote {tmp_path / 'rep' / 'scvt-truck.md'}" in r.stderr


# --- 10. unit hints ------------------------------------------------------------------------
@pytest.mark.parametrize("old, new, hint", [
    ("rated_power: 40 kW", "rated_power: 40 KW", "did you mean 'kW'?"),
    ("rated_power: 40 kW", "rated_power: 40 kw", "did you mean 'kW'?"),
    ("max_pressure: 60 bar", "max_pressure: 6 Mpa", "did you mean 'MPa'?"),
    ("c_s: 0.3 ", "c_s: 0.3e ", "malformed number"),
    ("    idle: 550 rpm", "    idle: 550 bar", "an angular speed needs"),
    ("    idle: 550 rpm", "    idle: 550 rpm dB", "two units side by side"),
])
def test_10_a_bad_unit_gets_a_hint(runner, variant, old, new, hint):
    spec = variant(old, new)
    r = runner.invoke(app, ["check", str(spec)])
    assert r.exit_code == 2
    m = ERROR_LINE.match(r.stderr.strip().splitlines()[0])
    assert m and hint in m["msg"], r.stderr


def test_10_newton_metre_written_as_nm():
    from cvtsize.units import UnitError, parse_quantity

    with pytest.raises(UnitError, match=r"did you mean 'N\*m'"):
        parse_quantity("120 Nm", "torque")


# --- 11. the report -------------------------------------------------------------------------
def test_11_multi_line_assumptions_and_searched_defaults_in_full(runner):
    from conftest import md_table

    md = runner.invoke(app, ["report", str(SPEC), "--no-plots"]).stdout
    rows = md_table(md.replace("## Defaults and assumptions", "### Defaults and assumptions"),
                    "Defaults and assumptions")
    valve = next(r for r in rows if r["spec path"] == "control.valve[0].name")
    assert valve["note"].endswith("read as a 15 ms delay, leaves no gain feasible)")
    ti = next(r for r in rows if r["spec path"] == "control.inner.integral_times")
    assert ti["value"] != "[]" and "nine" in ti["value"]


def test_11_init_example_writes_the_reference_design(runner, tmp_path):
    for name in ("cs-pto", "cs-pto-thesis-gains", "scvt-truck"):
        assert (ROOT / "cvtsize" / "examples" / f"{name}.yaml").read_bytes() == \
            (ROOT / "specs" / f"{name}.yaml").read_bytes()
    out = tmp_path / "ref.yaml"
    assert runner.invoke(app, ["init", "--example", "cs-pto", str(out)]).exit_code == 0
    assert out.read_bytes() == (ROOT / "specs" / "cs-pto.yaml").read_bytes()
    r = runner.invoke(app, ["init", "--example", "nope", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "known: cs-pto" in r.stderr


def test_11_the_template_variables_are_documented(reference_run):
    from cvtsize.report.markdown import template_context

    doc = (ROOT / "docs" / "templates.md").read_text()
    ctx = template_context(reference_run)
    for key in ctx:
        assert f"| `{key}` |" in doc, key
    for key in ctx["summary"]:
        assert f"`{key}`" in doc, key
    for key in ctx["stages"][0]:
        assert f"| `{key}` |" in doc, key


# --- 12. figures -----------------------------------------------------------------------------
def _png_size(path):
    head = path.read_bytes()[:33]
    return struct.unpack(">II", head[16:24])


@pytest.fixture(scope="module")
def figures(tmp_path_factory, reference_report):
    from conftest import CliRunner

    out = tmp_path_factory.mktemp("figs")
    for spec in (TRUCK,):       # and the reference spec's, from the session's report
        r = CliRunner().invoke(app, ["report", str(spec), "-o", str(out / f"{spec.stem}.md")])
        assert r.exit_code == 0, r.output
    return sorted(out.rglob("*.png")) + sorted(reference_report.parent.rglob("*.png"))


def test_12_every_figure_is_review_sized(figures):
    assert len(figures) >= 8
    for f in figures:
        w, h = _png_size(f)
        assert w >= 1200, (f.name, w)


def test_12_sensitivity_curves_grouped_by_speed_in_discrete_colours(reference_run):
    """Issue 24 item 13 replaced the colour bar of 4 speeds with a discrete colour per speed
    (tests/test_ux_figures.py reads the rest)."""
    fig = _drawn(reference_run.stage("control").result, "control-sv")
    assert not any(ax.get_label() == "<colorbar>" for ax in fig.axes)
    legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    assert sum(len(lg.get_texts()) for lg in legends) <= 8        # not 24 curve labels
    assert all(t.get_fontsize() >= 8 for lg in legends for t in lg.get_texts())


def test_12_forces_show_f_min_and_the_pressure_limit(reference_run):
    fig = _drawn(reference_run.stage("clamping").result, "clamping-forces")
    res = reference_run.stage("clamping").result
    cap = res.actuator("primary").piston_area * res.max_pressure / 1e3
    ys = [line.get_ydata() for ax in fig.axes for line in ax.get_lines()]
    # the limit: A p_max plus the centrifugal and spring forces (> A p_max, issue 24 item 13)
    assert any(len(y) == len(res.ratio) and np.all(np.asarray(y) > cap) and
               np.all(np.asarray(y) < cap * 1.1) for y in ys)
    fmin = res.cases[0].force_min / 1e3
    assert any(len(y) == len(fmin) and abs(y[0] - fmin[0]) < 1e-9 for y in ys)


def test_12_no_curve_hides_under_the_required_line(reference_run):
    fig = _drawn(reference_run.stage("clamping").result, "clamping-safety")
    names = {c.name for c in reference_run.stage("clamping").result.cases}
    for ax in [a for a in fig.axes if a.get_lines()]:
        req = next(line for line in ax.get_lines() if line.get_label().startswith("required"))
        curves = [line for line in ax.get_lines() if line.get_label() in names]
        assert curves and all(line.get_color() != req.get_color() for line in curves)
        assert all(line.get_marker() not in (None, "", "None") for line in curves)
        assert req.get_zorder() < min(line.get_zorder() for line in curves)


def test_12_series_axes_read_in_plain_numbers_with_the_required_line(runner):
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    res = run(load_spec(TRUCK)).stage("series").result
    fig = _drawn(res, "series-ratio")
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert labels and not any("10^" in s or "×10" in s or "\\times" in s for s in labels)
    fig = _drawn(res, "series-safety")
    for ax in fig.axes:
        assert any(line.get_label().startswith("required") for line in ax.get_lines())


def test_12_the_speed_map_shows_what_is_needed_over_what_runs(reference_run, variant):
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    fig = _drawn(reference_run.stage("kinematics").result, "kinematics-speed-map")
    lines = {line.get_label(): (i, line) for i, line in enumerate(fig.axes[0].get_lines())}
    need_i, need = next(v for k, v in lines.items() if k.startswith("ratio needed"))
    run_i, ran = next(v for k, v in lines.items() if k.startswith("variator ratio"))
    assert need_i > run_i                                                     # drawn on top
    assert ran.get_linewidth() > need.get_linewidth()                         # wide under it
    margin = run(load_spec(variant("ratio_margin: 0 ", "ratio_margin: 0.02 ")))
    fig = _drawn(margin.stage("kinematics").result, "kinematics-speed-map")
    assert any("ratio margin" in line.get_label() for line in fig.axes[0].get_lines())


# --- done when ---------------------------------------------------------------------------
def test_the_repositorys_own_specs_are_green_in_the_github_format(runner):
    r = runner.invoke(app, ["check", str(ROOT / "specs"), "-f", "github"])
    assert r.exit_code == 0, r.stdout
    notices = [ln for ln in r.stdout.splitlines() if ln.startswith("::notice ")]
    assert notices and all(("cs-pto-thesis-gains.yaml" in n or "cs-pto.yaml" in n) and
                           "waived: " in n for n in notices)
    assert not any(ln.startswith("::error ") for ln in r.stdout.splitlines())
