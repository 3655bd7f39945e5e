"""Helpers of the study tests: cheap base specs cut from the reference spec, study files."""
from __future__ import annotations

import textwrap
from pathlib import Path

from conftest import REFERENCE


def base_spec(folder: Path, upto: str = "\nhydraulics:", name: str = "base.yaml") -> Path:
    """The reference spec up to the section ``upto`` (default: kinematics, geometry and
    clamping only, ~0.1 s a design); ``"\\ncontrol:"`` keeps the hydraulics."""
    text = REFERENCE.read_text()
    out = folder / name
    out.write_text(text[:text.index(upto)] + "\n")
    return out


def study_file(folder: Path, body: str, spec: str = "base.yaml", name: str = "study.yaml") -> Path:
    """A study file ``spec: <spec>`` followed by ``body`` (dedented)."""
    out = folder / name
    out.write_text(f"spec: {spec}\n" + textwrap.dedent(body).lstrip("\n"))
    return out


def line_of(path: Path, fragment: str) -> int:
    """The 1-based line of the first line of ``path`` containing ``fragment``."""
    for i, line in enumerate(path.read_text().splitlines(), 1):
        if fragment in line:
            return i
    raise AssertionError(f"{fragment!r} not in {path}")
