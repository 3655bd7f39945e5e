"""Output for CI systems: JUnit XML and GitHub Actions workflow commands.

Functions
---------
junit(items, strict)        → JUnit XML: a <testsuite> per spec × stage, a <testcase> per check
github(items, strict)       → ``::error`` / ``::warning`` / ``::notice`` (waived) lines, one per
                              failed check or spec error
gh_escape_data(s)           → message escaped as GitHub requires (%, \\r, \\n)
gh_escape_property(s)       → property value escaped (also : and ,)

``items`` is a list of pipeline.Outcome (path, run or None, spec errors, exit
code) — one per spec on the command line, so that a bad spec is reported next
to the good ones.
"""
from __future__ import annotations


def _detail(c) -> str:
    from .tables import check_value

    v = check_value(c)
    return f"{v}: {c.message}" if v else c.message


def _case(suite, c, path, stage, strict):
    import xml.etree.ElementTree as ET

    case = ET.SubElement(suite, "testcase", name=c.id, classname=f"{path}.{stage.name}",
                         time="0")
    where = f"{path}:{c.spec_line}" if c.spec_line else str(path)
    if c.passed:
        return 0, 0
    if c.waived:
        ET.SubElement(case, "skipped", type="waived",
                      message=f"waived: {c.waiver['reason']}").text = f"{where}: {_detail(c)}"
        return 0, 1
    if c.severity == "error" or strict:
        f = ET.SubElement(case, "failure", type=c.severity, message=_detail(c))
        f.text = f"{where}: {c.id} ({c.spec_path}): {_detail(c)}"
        return 1, 0
    out = ET.SubElement(case, "system-out")   # a model-validity warning: reported, not failed
    out.text = f"warning at {where}: {_detail(c)}"
    return 0, 0


def _spec_error_suite(root, it):
    """A spec that could not be read: one suite, one case ``spec.valid`` with an <error> (the
    run did not happen: an error, not a failed check), its errors in the text."""
    import xml.etree.ElementTree as ET

    kind = "SpecError" if it.code == 2 else "InternalError"
    suite = ET.SubElement(root, "testsuite", name=f"{it.path}::spec", tests="1", failures="0",
                          errors="1", skipped="0", time="0.000", file=str(it.path))
    case = ET.SubElement(suite, "testcase", name="spec.valid", classname=f"{it.path}.spec",
                         time="0")
    first = it.errors[0] if it.errors else None
    msg = (f"{len(it.errors)} {kind}(s); first: {first}" if first else kind)
    err = ET.SubElement(case, "error", type=kind, message=msg)
    err.text = "\n".join(str(e) for e in it.errors)


def junit(items, strict: bool = False) -> str:
    """JUnit XML valid against the Surefire/JUnit-10 schema pytest tests its own output with:
    a <testsuite> per spec × stage (with ``time``, ``file``), a <testcase> per check; failed
    checks are <failure>, waived ones <skipped> with the reason, warnings <system-out>; a spec
    that could not be run is an <error> (``errors`` counts it), as pytest writes a test that
    could not run."""
    import xml.etree.ElementTree as ET

    root = ET.Element("testsuites", name="cvtsize")
    totals = {"tests": 0, "failures": 0, "errors": 0}
    total_time = 0.0
    for it in items:
        if it.run is None:
            _spec_error_suite(root, it)
            totals["tests"] += 1
            totals["errors"] += 1
            continue
        for stage in it.run.stages:
            secs = getattr(stage, "seconds", 0.0)
            total_time += secs
            suite = ET.SubElement(root, "testsuite", name=f"{it.path}::{stage.name}",
                                  tests=str(len(stage.checks)), failures="0", errors="0",
                                  skipped="0", time=f"{secs:.3f}", file=str(it.path))
            n_fail = n_skip = 0
            for c in stage.checks:
                f, k = _case(suite, c, it.path, stage, strict)
                n_fail, n_skip = n_fail + f, n_skip + k
            suite.set("failures", str(n_fail))
            suite.set("skipped", str(n_skip))
            totals["tests"] += len(stage.checks)
            totals["failures"] += n_fail
    for k, v in totals.items():
        root.set(k, str(v))
    root.set("time", f"{total_time:.3f}")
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


def spec_error_command(e) -> str:
    """``::error`` for one spec error at its own file and line."""
    return _command("error", e.file, e.line, f"cvtsize spec error: {e.path}", e.message)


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
            if c.waived:
                out.append(_command("notice", path, c.spec_line, f"cvtsize {c.id} (waived)",
                                    f"waived: {c.waiver['reason']} — {_detail(c)}"))
                continue
            kind = "error" if (c.severity == "error" or strict) else "warning"
            out.append(_command(kind, path, c.spec_line, f"cvtsize {c.id}", _detail(c)))
        failed = run.failed(strict)
        verdict = "FAILED" if failed else "PASSED"
        out.append(f"{path}: {verdict} ({len(run.checks)} checks, {len(failed)} failed, "
                   f"{len(run.waived())} waived)")
    return "\n".join(out) + ("\n" if out else "")
