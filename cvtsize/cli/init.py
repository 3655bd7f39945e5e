"""``cvtsize init [PATH]``: a commented starter spec (or a bundled design) and the schema
next to it; never overwrites."""
from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Optional

from .common import EXIT_SPEC, guard
from .params import Argument, Exit, Option, echo


class Layout(str, Enum):
    pto = "pto"
    scvt = "scvt"


SCHEMA_FILE = "cvtsize.schema.json"


EXAMPLES = ("cs-pto", "cs-pto-thesis-gains", "scvt-truck")


def init(
    path: Path = Argument(Path("cvtsize.yaml"), metavar="[PATH]",
                          help="Spec file to create (default cvtsize.yaml)."),
    layout: Layout = Option(Layout.pto, "--layout", metavar="LAYOUT", help="pto or scvt."),
    example: Optional[str] = Option(None, "--example", metavar="NAME",
                                    help="Write a bundled design instead of a starter: "
                                         + ", ".join(EXAMPLES) + "."),
):
    """Write a commented starter spec that passes `cvtsize check --strict`, or with --example
    one of the bundled designs (the thesis's reference CS-PTO, …); never overwrites."""

    def go():
        from importlib import resources

        from .files import write_atomic
        from .schema import schema_text

        if example is not None:
            if example not in EXAMPLES:
                echo(f"cvtsize init: --example: unknown {example!r} (known: "
                           f"{', '.join(EXAMPLES)})", err=True)
                raise Exit(EXIT_SPEC)
            text = resources.files("cvtsize").joinpath(f"examples/{example}.yaml").read_text("utf-8")
        else:
            starter = resources.files("cvtsize").joinpath(f"starters/{layout.value}.yaml")
            if not starter.is_file():
                echo(f"{path}: --layout: layout '{layout.value}' has no starter spec in "
                           f"this version of cvtsize", err=True)
                raise Exit(EXIT_SPEC)
            text = (starter.read_text("utf-8").replace("{schema}", SCHEMA_FILE)
                    .replace("{name}", str(path)))
        if path.exists():
            echo(f"{path}: init: file exists; not overwritten", err=True)
            raise Exit(EXIT_SPEC)
        _write_new(path, text)
        echo(f"wrote {path}")
        schema_path = path.parent / SCHEMA_FILE
        if not schema_path.exists():
            write_atomic(schema_path, schema_text())
            echo(f"wrote {schema_path} (editor completion; `cvtsize schema` regenerates it)")

    guard(go)


def _write_new(path: Path, text: str) -> None:
    """Create ``path`` exclusively: an existing file (even one created meanwhile) is kept."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with open(path, "x", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    except FileExistsError:
        echo(f"{path}: init: file exists; not overwritten", err=True)
        raise Exit(EXIT_SPEC) from None
