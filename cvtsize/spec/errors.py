"""Spec errors: one line each, ``file:line: dotted.path: message``."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class SpecError:
    file: str
    line: int
    path: str
    message: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.path}: {self.message}"


class SpecErrors(Exception):
    """One or more errors in a spec; the CLI prints them and exits 2."""

    def __init__(self, errors):
        self.errors = sorted(errors, key=lambda e: (e.line, e.path))
        super().__init__("\n".join(str(e) for e in self.errors))
