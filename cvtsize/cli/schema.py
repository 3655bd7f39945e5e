"""``cvtsize schema``: the spec's JSON Schema (draft-07, as yaml-language-server reads it);
``--study``: the study file's."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from .common import EXIT_PASS, guard, write_output
from .params import Option


def schema_text() -> str:
    """The schema as `cvtsize schema` prints it (and `cvtsize init` writes it)."""
    import json

    from ..spec.schema import json_schema

    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def study_schema_text() -> str:
    """The study file's schema as `cvtsize schema --study` prints it."""
    import json

    from ..study.model import json_schema

    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def schema(
    output: Optional[Path] = Option(None, "--output", "-o", metavar="FILE",
                                    help="File to write (default: stdout)."),
    study: bool = Option(False, "--study", help="The study file's schema instead "
                                                "(cvtsize sweep / size)."),
):
    """Print the spec's JSON Schema (draft-07, as yaml-language-server reads it)."""

    def go():
        text = study_schema_text() if study else schema_text()
        if output is not None:
            from .files import ensure_writable

            ensure_writable(output)
        from ..report.safe_text import for_stream, json_ascii

        write_output(output, lambda out: out.write(for_stream(text, out, json_ascii)), EXIT_PASS)

    guard(go)
