"""Output for CI systems: JUnit XML and GitHub Actions workflow commands.

Functions
---------
junit(items, strict)        → JUnit XML: a <testsuite> per spec × stage, a <testcase> per check
github(items, strict)       → ``::error`` / ``::warning`` / ``::notice`` (waived) lines, errors
                              first, at most ANNOTATIONS_PER_KIND of each kind (GitHub shows
                              no more per step): grouped by family, waived ones by waiver
gh_escape_data(s)           → message escaped as GitHub requires (%, \\r, \\n)
gh_escape_property(s)       → property value escaped (also : and ,)

``items`` is a list of pipeline.Outcome (path, run or None, spec errors, exit
code) — one per spec on the command line, so that a bad spec is reported next
to the good ones.
"""
from __future__ import annotations


def _detail(c, run=None) -> str:
    """``value against limit: message`` (and, for a failed check of ``run``, what would pass)."""
    from .hints import hint
    from .tables import check_value

    v = check_value(c)
    text = f"{v}: {c.message}" if v else c.message
    h = hint(c, run) if run is not None and not c.waived else None
    return f"{text} — what would pass: {h}" if h else text


def _case(suite, c, path, stage, strict, run=None):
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
        f = ET.SubElement(case, "failure", type=c.severity, message=_detail(c, run))
        f.text = f"{where}: {c.id} ({c.spec_path}): {_detail(c, run)}"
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
                f, k = _case(suite, c, it.path, stage, strict, it.run)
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


#: annotations of one kind GitHub shows per step (error, warning and notice each); beyond it
#: they are dropped without a word, so cvtsize groups before it gets there
ANNOTATIONS_PER_KIND = 10


def _family(cid: str) -> str:
    return ".".join(cid.split(".")[:2])


def _findings(items, strict):
    """(kind, path, checks) of every annotation, one per failed, warned or waived check; the
    spec errors as (kind, error)."""
    errors, checks = [], {"error": [], "warning": [], "notice": []}
    for it in items:
        errors += [("error", e) for e in it.errors]
        if it.run is None:
            continue
        for c in it.run.checks:
            if c.passed:
                continue
            kind = ("notice" if c.waived else
                    "error" if (c.severity == "error" or strict) else "warning")
            checks[kind].append((it.path, c, it.run))
    return errors, checks


def _grouped(kind, found, limit=ANNOTATIONS_PER_KIND):
    """One annotation per check when they fit the step's limit, else one per family (waived:
    per waiver) of each spec, and the last one counting what is left over."""
    def key(pc):
        path, c = pc[0], pc[1]
        if kind == "notice":
            return (path, c.waiver["pattern"], c.waiver["reason"])
        return (path, _family(c.id))

    if limit <= 0 or not found:
        return []
    groups = [[pc] for pc in found] if len(found) <= limit else None
    if groups is None:
        by: dict = {}
        for pc in found:
            by.setdefault(key(pc), []).append(pc)
        groups = list(by.values())
    out = []
    for g in groups[:limit - (len(groups) > limit)]:
        out.append(_annotation(kind, g))
    rest = groups[len(out):]
    if rest:
        n = sum(len(g) for g in rest)
        path = rest[0][0][0]
        what = {"error": f"{n} more failed checks", "warning": f"{n} more warnings",
                "notice": f"waived: {n} more checks"}[kind]
        out.append(_command(kind, path, 0, f"cvtsize: {n} more ({kind})",
                            f"{what} in {len(rest)} groups: "
                            + ", ".join(sorted({_family(c.id) for g in rest for _, c, _ in g}))
                            + " (cvtsize check shows every one)"))
    return out


def _annotation(kind, group) -> str:
    path, c, run = group[0]
    detail = _detail(c, run if kind == "error" else None)
    if kind == "notice":
        detail = f"waived: {c.waiver['reason']} — {detail}"
    if len(group) == 1:
        title = f"cvtsize {c.id}" + (" (waived)" if kind == "notice" else "")
        return _command(kind, path, c.spec_line, title, detail)
    name = c.waiver["pattern"] if kind == "notice" else _family(c.id)
    ids = ", ".join(x.id for _, x, _ in group)
    title = f"cvtsize {name} ({len(group)} checks{', waived' if kind == 'notice' else ''})"
    return _command(kind, path, c.spec_line, title, f"{detail}\n{len(group)} checks: {ids}")


def github(items, strict: bool = False) -> str:
    """Workflow commands: annotations on the spec line each finding depends on most, errors
    first (spec errors, failed checks), then warnings, then waived checks; each kind within
    GitHub's limit of ANNOTATIONS_PER_KIND per step (grouped by family when there are more:
    warnings always, as one family's checks say the same); then a verdict line per spec."""
    errors, checks = _findings(items, strict)
    out = [spec_error_command(e) for _, e in errors][:ANNOTATIONS_PER_KIND]
    out += _grouped("error", checks["error"], ANNOTATIONS_PER_KIND - len(out))
    out += _family_first("warning", checks["warning"])
    out += _grouped("notice", checks["notice"])
    for it in items:
        if it.run is None:
            continue
        failed = it.run.failed(strict)
        verdict = "FAILED" if failed else "PASSED"
        out.append(f"{it.path}: {verdict} ({len(it.run.checks)} checks, {len(failed)} failed, "
                   f"{len(it.run.waived())} waived)")
    return "\n".join(out) + ("\n" if out else "")


def _family_first(kind, found):
    """Warnings: one annotation per family of each spec (its checks share a message), within
    the step's limit."""
    by: dict = {}
    for pc in found:
        by.setdefault((pc[0], _family(pc[1].id)), []).append(pc)
    if len(by) <= ANNOTATIONS_PER_KIND:
        return [_annotation(kind, g) for g in by.values()]
    return _grouped(kind, found)
