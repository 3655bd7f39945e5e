"""``--format github``: GitHub Actions workflow commands (annotations on the spec lines)."""
from __future__ import annotations

NAME = "github"
ORDER = 4
HELP = "GitHub Actions annotations"
SPEC_ERRORS_ON_STDERR = False   # spec errors are annotations too


def write(outcomes, opts, out) -> None:
    strict = opts.strict
    from .. import ci

    out.write(ci.github(outcomes, strict))
