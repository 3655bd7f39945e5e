"""``--format junit``: JUnit XML, a suite per spec × stage and a case per check."""
from __future__ import annotations

NAME = "junit"
ORDER = 3
HELP = "JUnit XML (GitLab, Jenkins)"
SPEC_ERRORS_ON_STDERR = True


def write_outcomes(doc, opts, out) -> None:
    from .. import ci
    from ..safe_text import for_stream, xml_ascii

    out.write(for_stream(ci.junit(doc.body, doc.strict), out, xml_ascii))


def reads_results(opts) -> bool:
    return False   # checks and the stages' names and times only


RENDERS = {"outcomes": write_outcomes}
