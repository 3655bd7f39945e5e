"""cvtsize in CI and review (issue 6): formats, many specs, diff, schema, init, report."""
from __future__ import annotations

import json
import subprocess
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from cvtsize.cli import app

from conftest import REFERENCE, ROOT, SPEC

BUNDLED = sorted((ROOT / "specs").glob("*.yaml"))


@pytest.fixture
def one_failure(variant):
    """The reference spec with a variator rated below the 30 kW load: exactly one check fails."""
    return variant("rated_power: 40 kW", "rated_power: 25 kW", name="one-failure.yaml")


def _line_of(path: Path, text: str) -> int:
    return next(i for i, ln in enumerate(path.read_text().splitlines(), 1) if text in ln)


# --- junit -------------------------------------------------------------------------------
def test_junit_parses_and_counts_match(runner, one_failure):
    r = runner.invoke(app, ["check", str(one_failure), "--format", "junit"])
    assert r.exit_code == 1
    root = ET.fromstring(r.stdout)
    doc = json.loads(runner.invoke(app, ["check", str(one_failure), "-f", "json"]).stdout)
    cases = root.findall(".//testcase")
    assert len(cases) == len(doc["checks"]) == int(root.get("tests"))
    failures = root.findall(".//failure")
    assert len(failures) == 1 == int(root.get("failures"))
    f = failures[0]
    assert "30 kW against the limit 25 kW" in f.get("message")
    assert "exceeds its rating" in f.get("message")          # says what failed
    # grouped by stage: a suite per stage, each counting its own cases and failures
    suites = root.findall("testsuite")
    assert [s.get("name").split("::")[1] for s in suites] == \
        ["plausibility", "kinematics", "geometry", "clamping", "control", "hydraulics"]
    for s in suites:
        assert int(s.get("tests")) == len(s.findall("testcase"))
        assert int(s.get("failures")) == len(s.findall(".//failure"))


def test_junit_reports_a_bad_spec_as_an_error(runner, variant):
    """A spec that cannot be read is the case spec.valid of its own suite with an <error>
    (issue 24 item 11: it was a <failure> with errors="0"), type SpecError, its errors in the
    text."""
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    r = runner.invoke(app, ["check", str(bad), str(SPEC), "-f", "junit"])
    assert r.exit_code == 2
    root = ET.fromstring(r.stdout)
    suite = next(s for s in root.findall("testsuite") if s.get("name") == f"{bad}::spec")
    f = suite.find("testcase/error")
    assert suite.find("testcase/failure") is None
    assert suite.get("errors") == "1" and suite.get("failures") == "0"
    assert int(root.get("errors")) == 1
    assert f.get("type") == "SpecError" and "clamping.c_s" in f.text
    assert "clamping.c_s" in f.get("message")      # the first error, not "1 SpecError(s)"
    assert any(s.get("name") == f"{SPEC}::clamping" for s in root.findall("testsuite"))


# --- github ------------------------------------------------------------------------------
def test_github_annotates_the_failed_check_at_its_input_line(runner, one_failure):
    r = runner.invoke(app, ["check", str(one_failure), "--format", "github"])
    assert r.exit_code == 1
    errors = [ln for ln in r.stdout.splitlines() if ln.startswith("::error ")]
    assert len(errors) == 1
    line = _line_of(one_failure, "rated_power: 25 kW")
    assert errors[0].startswith(f"::error file={one_failure},line={line},"
                                "title=cvtsize clamping.rated_power::")
    warnings = [ln for ln in r.stdout.splitlines() if ln.startswith("::warning ")]
    doc = json.loads(runner.invoke(app, ["check", str(one_failure), "-f", "json"]).stdout)
    expected = [c for c in doc["checks"] if not c["passed"] and c["severity"] == "warning"]
    families = list(dict.fromkeys(".".join(c["id"].split(".")[:2]) for c in expected))
    # one annotation per family (issue 24 item 8: GitHub shows 10 per step), each at the line
    # of the input its first check depends on most
    assert len(warnings) == len(families) and any("kappa_range" in w for w in warnings)
    for fam, w in zip(families, warnings):
        mine = [c for c in expected if ".".join(c["id"].split(".")[:2]) == fam]
        first, n = mine[0], len(mine)
        title = f"cvtsize {first['id']}" if n == 1 else f"cvtsize {fam} ({n} checks)"
        assert w.startswith(f"::warning file={one_failure},line={first['spec_line']},"
                            f"title={title}::"), w


def test_github_escapes_properties_and_messages(reference_run):
    from cvtsize.results import Outcome
    from cvtsize.report.ci import github

    c = replace(reference_run.checks[0], passed=False, severity="error", id="a:b,c",
                message="50 % of 2: a, b\nnext line\r")
    run = replace(reference_run, stages=[replace(reference_run.stages[0], checks=[c])])
    out = github([Outcome("dir,x/spec:1.yaml", run, [], 1)])
    line = out.splitlines()[0]
    assert line.startswith("::error file=dir%2Cx/spec%3A1.yaml,line=")
    assert "title=cvtsize a%3Ab%2Cc::" in line
    message = line.split("::", 2)[2]
    assert message.endswith("50 %25 of 2: a, b%0Anext line%0D")   # data: %, CR, LF only
    assert "\n" not in line and "\r" not in line


def test_github_spec_errors_at_their_own_line(runner, variant):
    bad = variant("    idle: 550 rpm", "    idle: 550 rpm\n    idel: 560 rpm")
    r = runner.invoke(app, ["check", str(bad), "-f", "github"])
    assert r.exit_code == 2
    line = _line_of(bad, "idel:")
    assert f"::error file={bad},line={line},title=cvtsize spec error%3A engine.speeds.idel::" \
        in r.stdout


def test_github_is_chosen_when_github_actions_is_set(runner, one_failure, monkeypatch):
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    r = runner.invoke(app, ["check", str(one_failure)])
    assert r.exit_code == 1 and r.stdout.startswith("::")
    r = runner.invoke(app, ["check", str(one_failure), "-f", "json"])   # an explicit choice wins
    assert json.loads(r.stdout)["passed"] is False


# --- markdown, exit-zero, NO_COLOR -------------------------------------------------------
def test_markdown_has_the_summary(runner, one_failure):
    r = runner.invoke(app, ["check", str(one_failure), "-f", "markdown"])
    assert r.exit_code == 1
    n = len(json.loads(runner.invoke(app, ["check", str(one_failure), "-f", "json"]).stdout)["checks"])
    assert "## Summary" in r.stdout and f"**FAILED** — 1 of {n} checks failed" in r.stdout
    assert "`clamping.rated_power`" in r.stdout


def test_exit_zero_reports_but_passes(runner, one_failure, variant):
    r = runner.invoke(app, ["check", str(one_failure), "--exit-zero"])
    assert r.exit_code == 0 and "FAILED" in r.stdout
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    assert runner.invoke(app, ["check", str(bad), "--exit-zero"]).exit_code == 2


def _colours(text: str) -> set[str]:
    """Foreground/background colour parameters of the ANSI SGR sequences in ``text``."""
    import re

    out = set()
    for params in re.findall(r"\x1b\[([0-9;]*)m", text):
        out |= {p for p in params.split(";") if p.isdigit() and (30 <= int(p) <= 49 or
                                                              90 <= int(p) <= 107)}
    return out


def test_no_color_is_honoured(runner, monkeypatch):
    monkeypatch.setenv("FORCE_COLOR", "1")   # as a CI log that renders colour would
    monkeypatch.delenv("NO_COLOR", raising=False)
    assert _colours(runner.invoke(app, ["check", str(SPEC)]).stdout)   # warnings in yellow
    monkeypatch.setenv("NO_COLOR", "1")   # https://no-color.org: no colour (bold may stay)
    assert not _colours(runner.invoke(app, ["check", str(SPEC)]).stdout)


# --- many specs --------------------------------------------------------------------------
def test_many_specs_one_bad_the_others_still_checked(runner, variant, one_failure):
    bad = variant("c_s: 0.3 ", "c_s: oops ", name="bad.yaml")
    r = runner.invoke(app, ["check", str(SPEC), str(bad), str(one_failure)])
    assert r.exit_code == 2   # the worst code
    assert "clamping.c_s" in r.stderr
    summary = r.stdout[r.stdout.index("Summary"):].splitlines()
    for name, verdict in ((SPEC.name, "PASSED"), ("bad.yaml", "SPEC-ERROR"),
                          ("one-failure.yaml", "FAILED")):
        i = next(i for i, ln in enumerate(summary) if name in ln)
        assert summary[i].startswith(verdict) or summary[i - 1].startswith(verdict)  # long path: wrapped
    doc = json.loads(runner.invoke(app, ["check", str(SPEC), str(bad), "-f", "json"]).stdout)
    assert [d["exit_code"] for d in doc["runs"]] == [0, 2] and doc["exit_code"] == 2
    assert doc["runs"][0]["passed"] is True


def test_many_specs_worst_failure_is_1(runner, one_failure):
    assert runner.invoke(app, ["check", str(SPEC), str(one_failure)]).exit_code == 1


# --- diff --------------------------------------------------------------------------------
def test_diff_of_a_spec_with_itself_is_empty(runner):
    r = runner.invoke(app, ["diff", str(SPEC), str(SPEC)])
    assert r.exit_code == 0 and r.stdout == ""
    r = runner.invoke(app, ["diff", str(SPEC), str(SPEC), "-f", "markdown", "--exit-code"])
    assert r.exit_code == 0 and r.stdout == ""


def test_diff_shows_a_changed_idle_speed(runner, variant):
    new = variant("idle: 550 rpm", "idle: 600 rpm")
    r = runner.invoke(app, ["diff", str(SPEC), str(new), "-f", "markdown", "--exit-code"])
    assert r.exit_code == 1
    md = r.stdout
    inputs = md[md.index("### Inputs changed"):md.index("### Results moved")]
    assert "| engine.speeds.idle | 550 rpm | 600 rpm |" in inputs.replace("  ", "")
    assert inputs.count("\n|") == 3   # header, rule, the one changed input
    results = md[md.index("### Results moved"):]
    row = next(ln for ln in results.splitlines()
               if "kinematics.bands[idle].primary_speed " in ln)
    cells = [c.strip() for c in row.strip("|").split("|")]
    # eq. 2.1 through the belt ratio 2.4: 550 → 1320 rpm, 600 → 1440 rpm
    assert cells[1:4] == ["1320", "1440", "120"] and cells[5] == "rpm"
    assert "kinematics.coverage_required" in results


def test_diff_flips_checks(runner, one_failure):
    r = runner.invoke(app, ["diff", str(SPEC), str(one_failure), "-f", "markdown"])
    assert r.exit_code == 0
    flipped = r.stdout[r.stdout.index("### Checks flipped"):]
    row = next(ln for ln in flipped.splitlines() if "clamping.rated_power" in ln)
    assert "| pass" in row and "| FAIL" in row


def test_diff_against_a_git_revision(runner, tmp_path, monkeypatch):
    repo = tmp_path / "repo"
    repo.mkdir()
    spec = repo / "spec.yaml"
    spec.write_text(SPEC.read_text())

    def git(*args):
        subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True)

    git("init", "-q")
    git("-c", "user.email=t@t", "-c", "user.name=t", "add", "spec.yaml")
    git("-c", "user.email=t@t", "-c", "user.name=t", "commit", "-qm", "spec")
    assert runner.invoke(app, ["diff", "--base", "HEAD", str(spec)]).stdout == ""
    spec.write_text(SPEC.read_text().replace("idle: 550 rpm", "idle: 600 rpm"))
    r = runner.invoke(app, ["diff", "--base", "HEAD", str(spec), "-f", "markdown"])
    assert r.exit_code == 0 and "engine.speeds.idle" in r.stdout and "HEAD:" in r.stdout
    r = runner.invoke(app, ["diff", "--base", "no-such-ref", str(spec)])
    assert r.exit_code == 2 and "--base no-such-ref" in r.stderr


# --- schema ------------------------------------------------------------------------------
def _schema(runner):
    r = runner.invoke(app, ["schema"])
    assert r.exit_code == 0
    return json.loads(r.stdout)


def test_schema_validates_the_bundled_specs(runner):
    import jsonschema

    schema = _schema(runner)
    # yaml-language-server validates with draft-07 (redhat-developer/yaml-language-server#856)
    assert schema["$schema"] == "http://json-schema.org/draft-07/schema#"
    jsonschema.Draft7Validator.check_schema(schema)
    validator = jsonschema.Draft7Validator(schema)
    assert BUNDLED
    for spec in BUNDLED:
        errors = [e.message for e in validator.iter_errors(yaml.safe_load(spec.read_text()))]
        assert not errors, (spec.name, errors)
        first = spec.read_text().splitlines()[0]
        assert first == "# yaml-language-server: $schema=cvtsize.schema.json", spec.name
    committed = json.loads((ROOT / "specs" / "cvtsize.schema.json").read_text())
    assert committed == schema, "specs/cvtsize.schema.json is stale: run `cvtsize schema -o` it"


def test_schema_carries_units_ranges_and_rejects_bad_values(runner):
    import jsonschema

    schema = _schema(runner)
    variator = schema["definitions"]["VariatorSpec"]["properties"]
    mu = variator["traction_coefficient"]
    assert mu["x-unit"] == "-" and "description" in mu
    assert mu["anyOf"][0]["exclusiveMinimum"] == 0
    assert variator["half_sheave_angle"]["x-unit"] == "deg"
    data = yaml.safe_load(SPEC.read_text())
    data["variator"]["traction_coefficient"] = -0.1
    data["engine"]["speeds"]["idel"] = 500
    messages = [e.message for e in jsonschema.Draft7Validator(schema).iter_errors(data)]
    assert any("idel" in m for m in messages) and len(messages) == 2
    # descriptions survive the draft-07 rewrite of $ref (siblings of $ref are ignored there)
    hydraulics = schema["definitions"]["PtoSpec"]["properties"]["hydraulics"]
    assert "$ref" not in hydraulics or len(hydraulics) == 1


# --- init --------------------------------------------------------------------------------
@pytest.mark.parametrize("layout", ["pto", "scvt"])
def test_init_writes_a_spec_that_passes_and_never_overwrites(runner, tmp_path, layout):
    target = tmp_path / "new" / f"{layout}.yaml"
    r = runner.invoke(app, ["init", str(target), "--layout", layout])
    assert r.exit_code == 0, r.output
    text = target.read_text()
    assert text.startswith("# yaml-language-server: $schema=cvtsize.schema.json")
    assert (tmp_path / "new" / "cvtsize.schema.json").is_file()
    assert sum(1 for ln in text.splitlines() if "#" in ln) > 20   # a commented starter
    assert runner.invoke(app, ["check", str(target)]).exit_code == 0
    target.write_text(text + "# my edit\n")
    r = runner.invoke(app, ["init", str(target)])
    assert r.exit_code == 2 and "not overwritten" in r.stderr
    assert target.read_text().endswith("# my edit\n")


# --- report ------------------------------------------------------------------------------
def test_report_is_reviewable(reference_report):
    out = reference_report
    md = out.read_text()
    for section in ("## Summary", "## Model-validity warnings", "## Checks",
                    "## Defaults and assumptions"):
        assert section in md
    import re

    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert images and all(not Path(p).is_absolute() for p in images)
    for p in images:
        assert (out.parent / p).is_file(), p
    # an ASSUMPTION from the spec with its line, and a default cvtsize filled in
    line = _line_of(REFERENCE, "half_sheave_angle: 11 deg")
    row = next(ln for ln in md.splitlines() if "variator.half_sheave_angle" in ln
               and "assumption" in ln)
    assert f"| {line} " in row and "11 deg" in row
    assert any("| default" in ln and "drive.initial_belt.efficiency" in ln
               for ln in md.splitlines())
    import hashlib

    from cvtsize import __version__

    footer = md.rstrip().splitlines()[-1]
    assert __version__ in footer and hashlib.sha256(REFERENCE.read_bytes()).hexdigest() in footer


def test_report_to_stdout_draws_nothing(runner, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["report", str(SPEC)])
    assert r.exit_code == 0 and "![" not in r.stdout and list(tmp_path.iterdir()) == []


# --- integration -------------------------------------------------------------------------
def test_readme_documents_every_command():
    from cvtsize.cli import COMMANDS

    readme = (ROOT / "README.md").read_text()
    names = [c.__name__ for c in COMMANDS]
    for name in names:
        assert f"cvtsize {name}" in readme, name
    assert "actions/upload-artifact" in readme and "--format github" in readme


def test_diff_keeps_rows_with_the_same_label_apart(runner, tmp_path):
    """Shift-model rows repeat per evaluation point: every one must be compared."""
    from conftest import ROOT

    truck = ROOT / "specs" / "scvt-truck.yaml"
    new = tmp_path / "t.yaml"
    new.write_text(truck.read_text().replace("force_offset: 2 kN", "force_offset: 3 kN"))
    md = runner.invoke(app, ["diff", str(truck), str(new), "-f", "markdown"]).stdout
    rates = [ln for ln in md.splitlines() if ".ratio_rate " in ln and "shift_models[" in ln]
    assert len(rates) == 12   # 4 models × 3 points, none hidden behind a shared key


#: what the start-up path of `check` without a simulation never imports (README
#: "Performance"): the simulation's and the report's libraries, and what cvtsize keeps off it
#: — pydantic's plugin loader with importlib.metadata (cli/startup.py), numpy.ma (which
#: np.unique imports: physics/grids.py), the terminal renderer's rich for JSON, and pydantic:
#: a good spec is validated by the sections' own engine (cvtsize/section/)
NOT_ON_THE_CHECK_PATH = ("numba", "scipy", "matplotlib", "pint", "jinja2", "tabulate",
                         "importlib.metadata", "pydantic.plugin._loader", "numpy.ma", "rich",
                         "typer", "click",   # the command line is its own (cli/params.py)
                         "pydantic", "pydantic_core", "annotated_types", "cvtsize.section.twin",
                         # the simulation stage beyond what the pipeline reads of it (its
                         # name, needs, applies): its runs, plants, checks and result records
                         "cvtsize.sim", "cvtsize.stages.simulation.runs",
                         "cvtsize.stages.simulation.result", "cvtsize.stages.simulation.checks",
                         "cvtsize.stages.simulation.corners",
                         "cvtsize.stages.simulation.envelope")


def test_a_check_without_a_simulation_imports_no_heavy_module():
    """The start-up path of `check` (README "Performance"): none of NOT_ON_THE_CHECK_PATH
    for a spec without a simulation section, in JSON."""
    import subprocess
    import sys

    from conftest import SPEC

    code = ("import sys\nfrom cvtsize.cli import run\n"   # what `cvtsize` runs, then ends
            f"run(['check', {str(SPEC)!r}, '--format', 'json'])\n"
            f"heavy = {NOT_ON_THE_CHECK_PATH!r}\n"
            "loader = sys.modules.get('pydantic.plugin._loader')\n"
            "real = [m for m in heavy if m in sys.modules and m != 'pydantic.plugin._loader']\n"
            "stub = getattr(loader, 'get_plugins', None).__module__ == 'cvtsize.cli.startup'\n"
            "real += ['pydantic.plugin._loader'] if loader is not None and not stub else []\n"
            "print(','.join(real), file=sys.stderr)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.startswith("{"), r.stderr
    assert r.stderr.strip().splitlines()[-1:] in ([], [""]), r.stderr


def _heavy_modules(code: str) -> set[str]:
    """The heavy modules a Python process running ``code`` imported (printed to stderr last)."""
    import subprocess
    import sys

    code += ("\nimport sys\nprint(','.join(m for m in sys.modules if m.split('.')[0] in "
             "('numba', 'scipy', 'matplotlib', 'pint', 'jinja2', 'tabulate', 'cffi')), "
             "file=sys.stderr)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return r, set(filter(None, r.stderr.strip().splitlines()[-1].split(",")))


def test_a_check_with_a_simulation_imports_no_scipy():
    """The reference spec with its WHTC: numba is imported (the kernel runs), scipy is not —
    not even the top-level package numba itself probes on import (a process importing numba
    alone loads it: the probe is real, the kernel keeps it from finding scipy) — and neither
    is cffi, which numba's typing context probes when it is refreshed (~0.1 s: sim/run.py
    ``_PROBED``; cffi is installed, pymoo's).  The kernel comes from numba's cache (loaded here
    first) without numba's lowering registries, which only a compilation needs (sim/kernel.py
    ``_lean_loads``)."""
    from conftest import REFERENCE
    from cvtsize.models.shift import REGISTRY
    from cvtsize.sim import run

    ide = REGISTRY.get("ide")
    run.preload(ide.time_domain, ide.name, 1)     # in numba's cache from here on
    r, loaded = _heavy_modules(
        "from cvtsize.cli import run\n"
        f"run(['check', {str(REFERENCE)!r}, '--format', 'json'])\n")
    assert json.loads(r.stdout)["results"]["simulation"]["duration"] > 1000, r.stderr
    _, numba_alone = _heavy_modules("import numba")
    assert "numba" in loaded and "scipy" in numba_alone
    assert not {m for m in loaded if m.split(".")[0] in ("scipy", "cffi")}, sorted(loaded)
    assert not {"numba.np.arraymath", "numba.np.linalg", "numba.typed.dictimpl",
                "numba.np.arrayobj"} & loaded, sorted(loaded)
    import cffi  # noqa: F401  - installed: the probe would find it


def test_the_lean_kernel_load_falls_back_to_numbas_own(monkeypatch):
    """sim/kernel._lean_loads on stand-ins of numba's cache: where the cache lacks the
    internals the lean load uses (another release) it keeps numba's own ``load_overload``;
    a hit whose every outside call has an address is handed out without numba's load; a miss,
    a lean load that raises, and a hit calling a function nothing defines (which would crash
    at the call) go to numba's own load."""
    import contextlib
    from types import SimpleNamespace

    import llvmlite.binding as ll
    from cvtsize.sim import kernel
    from numba.core.runtime import nrt

    monkeypatch.setattr(nrt.rtsys, "initialize", lambda ctx: None)
    bare = SimpleNamespace(_cache=SimpleNamespace(load_overload="numba's"))
    kernel._lean_loads(bare)
    assert bare._cache.load_overload == "numba's"

    engine = SimpleNamespace(is_symbol_defined=lambda name: name == "in_the_session")

    def hit(ir):
        lib = SimpleNamespace(_shared_module=ll.parse_assembly(ir), _codegen=SimpleNamespace(
            _engine=engine))
        return lambda sig, ctx: SimpleNamespace(library=lib)

    def fails(sig, ctx):
        raise RuntimeError("what only numba's refresh provides")

    linked = "declare i8* @malloc(i64)\ndeclare void @in_the_session()\n" \
             "declare double @llvm.fabs.f64(double)"
    for own, by_numba in ((lambda sig, ctx: None, True), (fails, True),
                          (hit(linked), False), (hit("declare void @nowhere_xyz()"), True)):
        calls = []
        cache = SimpleNamespace(_load_overload=own,
                                _guard_against_spurious_io_errors=contextlib.nullcontext,
                                load_overload=lambda sig, ctx: calls.append(sig) or "numba's")
        kernel._lean_loads(SimpleNamespace(_cache=cache))
        got = cache.load_overload("sig", SimpleNamespace())
        assert (got == "numba's") == by_numba and calls == (["sig"] if by_numba else [])


def test_the_installed_package_has_every_module_and_data_file():
    """What `pip install .` put in site-packages holds every module of the source tree and the
    data it reads (a sub-package without __init__.py would be left out by find_packages).
    Run from outside the repository, so the installed copy is the one found."""
    import subprocess
    import sys
    import tempfile

    from conftest import ROOT

    src = ROOT / "cvtsize"
    mods = sorted(".".join(("cvtsize",) + p.relative_to(src).with_suffix("").parts)
                  .removesuffix(".__init__") for p in src.rglob("*.py"))
    data = sorted(str(p.relative_to(src)) for d in ("data", "templates", "starters")
                  for p in (src / d).iterdir() if p.is_file())
    code = ("import importlib.util, sys, pathlib, cvtsize\n"
            "root = pathlib.Path(cvtsize.__file__).parent\n"
            "missing = [m for m in sys.argv[1].split(',') if importlib.util.find_spec(m) is None]\n"
            "missing += [d for d in sys.argv[2].split(',') if not (root / d).is_file()]\n"
            "print(root); print(','.join(missing))\n")
    with tempfile.TemporaryDirectory() as cwd:
        r = subprocess.run([sys.executable, "-c", code, ",".join(mods), ",".join(data)],
                           capture_output=True, text=True, cwd=cwd)
    assert r.returncode == 0, r.stderr
    where, missing = (r.stdout.splitlines() + [""])[:2]
    assert not missing, f"not in the installed package at {where}: {missing}"


def test_the_process_ends_at_once_with_its_whole_output_and_its_code(runner, variant):
    """`cvtsize` ends its process without the interpreter's teardown (cli.entry, as mypy's
    hard_exit): what it wrote still arrives whole — a JSON document larger than a pipe's
    buffer, byte for byte the one the command writes in process — with the command's exit
    code, 0, 1 (a failing design) and 2 (a usage error, its message on stderr)."""
    import subprocess
    import sys

    from conftest import SPEC
    from cvtsize.cli import app

    failing = variant("coverage_margin: 0.2", "coverage_margin: 0.9")   # coverage fails

    def real(*args):
        return subprocess.run([sys.executable, "-m", "cvtsize", *args], capture_output=True,
                              cwd=ROOT, timeout=120)

    for spec, code in ((SPEC, 0), (failing, 1)):
        r = real("check", str(spec), "-f", "json")
        here = runner.invoke(app, ["check", str(spec), "-f", "json"])
        assert (r.returncode, here.exit_code) == (code, code), r.stderr
        assert len(r.stdout) > 65536 and r.stdout == here.stdout_bytes
    r = real("check", str(SPEC), "--format", "nonsense")
    assert r.returncode == 2 and b"nonsense" in r.stderr and not r.stdout
