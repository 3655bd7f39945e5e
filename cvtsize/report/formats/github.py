"""``--format github``: GitHub Actions workflow commands (annotations on the spec lines)."""
from __future__ import annotations

NAME = "github"
ORDER = 4
HELP = "GitHub Actions annotations"
SPEC_ERRORS_ON_STDERR = False   # spec errors are annotations too


def write_outcomes(doc, opts, out) -> None:
    from .. import ci

    if not doc.body:     # nothing was checked: the reason, as an error annotation
        out.write("".join(ci.spec_error_command(e) + "\n" for e in doc.errors))
        return
    out.write(ci.github(doc.body, doc.strict))


def reads_results(opts) -> bool:
    return False   # checks only


RENDERS = {"outcomes": write_outcomes}
