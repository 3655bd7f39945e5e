"""``--format junit``: JUnit XML, a suite per spec × stage and a case per check."""
from __future__ import annotations

NAME = "junit"
ORDER = 3
HELP = "JUnit XML (GitLab, Jenkins)"
SPEC_ERRORS_ON_STDERR = True


def write(outcomes, opts, out) -> None:
    strict = opts.strict
    from .. import ci

    out.write(ci.junit(outcomes, strict))
