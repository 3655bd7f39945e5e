"""Output for CI systems: JUnit XML and GitHub Actions workflow commands.

Functions
---------
junit(items, strict)        → JUnit XML: a <testsuite> per spec × stage, a <testcase> per check
github(items, strict)       → ``::error`` / ``::warning`` lines, one per failed check or spec error
gh_escape_data(s)           → message escaped as GitHub requires (%, \\r, \\n)
gh_escape_property(s)       → property value escaped (also : and ,)

``items`` is a list of pipeline.Outcome (path, run or None, spec errors, exit
code) — one per spec on the command line, so that a bad spec is reported next
to the good ones.
"""
from __future__ import annotations


def _detail(c) -> str:
    def num(x):
        return "—" if x is None else f"{x:.6g}"

    unit = "" if c.unit in ("-", "") else f" {c.unit}"
    return f"value {num(c.value)}{unit}, limit {num(c.limit)}{unit}: {c.message}"


def junit(items, strict: bool = False) -> str:
    """Valid JUnit XML (the schema Jenkins, GitLab and GitHub reporters read)."""
    import xml.etree.ElementTree as ET

    root = ET.Element("testsuites", name="cvtsize")
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for it in items:
        path, run, errors = it.path, it.run, it.errors
        if run is None:   # a spec that could not be read: one suite with the errors
            suite = ET.SubElement(root, "testsuite", name=f"{path}::spec", tests="1",
                                  failures="0", errors="1", skipped="0")
            case = ET.SubElement(suite, "testcase", name="spec.valid", classname=f"{path}.spec",
                                 file=str(path))
            kind = "SpecError" if it.code == 2 else "InternalError"
            err = ET.SubElement(case, "error", type=kind, message=f"{len(errors)} {kind}(s)")
            err.text = "\n".join(str(e) for e in errors)
            totals["tests"] += 1
            totals["errors"] += 1
            continue
        for stage in run.stages:
            n_fail = sum(1 for c in stage.checks if not c.passed and c.severity == "error")
            n_warn = sum(1 for c in stage.checks if not c.passed and c.severity == "warning")
            failures = n_fail + (n_warn if strict else 0)
            suite = ET.SubElement(root, "testsuite", name=f"{path}::{stage.name}",
                                  tests=str(len(stage.checks)), failures=str(failures),
                                  errors="0", skipped="0")
            totals["tests"] += len(stage.checks)
            totals["failures"] += failures
            for c in stage.checks:
                case = ET.SubElement(suite, "testcase", name=c.id,
                                     classname=f"{path}.{stage.name}", file=str(path),
                                     line=str(c.spec_line))
                if c.passed:
                    continue
                if c.severity == "error" or strict:
                    f = ET.SubElement(case, "failure", type=c.severity, message=_detail(c))
                    f.text = f"{c.id} ({c.spec_path}, line {c.spec_line}): {_detail(c)}"
                else:   # a model-validity warning: reported, not a failure
                    out = ET.SubElement(case, "system-out")
                    out.text = f"warning: {_detail(c)}"
    for k, v in totals.items():
        root.set(k, str(v))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def gh_escape_data(s: str) -> str:
    return s.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def gh_escape_property(s: str) -> str:
    return gh_escape_data(s).replace(":", "%3A").replace(",", "%2C")


def _command(kind: str, file: str, line: int, title: str, message: str) -> str:
    props = [f"file={gh_escape_property(str(file))}"]
    if line:
        props.append(f"line={int(line)}")
    props.append(f"title={gh_escape_property(title)}")
    return f"::{kind} {','.join(props)}::{gh_escape_data(message)}"


def github(items, strict: bool = False) -> str:
    """Workflow commands: annotations on the spec line each finding depends on most."""
    out = []
    for it in items:
        path, run, errors = it.path, it.run, it.errors
        for e in errors:
            out.append(_command("error", e.file, e.line, f"cvtsize spec error: {e.path}",
                                e.message))
        if run is None:
            continue
        for c in run.checks:
            if c.passed:
                continue
            kind = "error" if (c.severity == "error" or strict) else "warning"
            out.append(_command(kind, path, c.spec_line, f"cvtsize {c.id}", _detail(c)))
        failed = run.failed(strict)
        verdict = "FAILED" if failed else "PASSED"
        out.append(f"{path}: {verdict} ({len(run.checks)} checks, {len(failed)} failed)")
    return "\n".join(out) + ("\n" if out else "")
