"""``--format github``: GitHub Actions workflow commands (annotations on the spec lines)."""
from __future__ import annotations

NAME = "github"
ORDER = 4
HELP = "GitHub Actions annotations"
SPEC_ERRORS_ON_STDERR = False   # spec errors are annotations too


def write_outcomes(doc, opts, out) -> None:
    from .. import ci

    out.write(ci.github(doc.body, doc.strict))


def reads_results(opts) -> bool:
    return False   # checks only


RENDERS = {"outcomes": write_outcomes}
