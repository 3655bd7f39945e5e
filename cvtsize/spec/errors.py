"""Spec errors: one line each, ``file:line: dotted.path: message``."""
from __future__ import annotations

from ..records import dataclass


@dataclass(frozen=True, order=True)
class SpecError:
    file: str
    line: int
    path: str
    message: str

    def __str__(self) -> str:
        """``file:line: path: message``; an error about the whole file (line 0: it cannot
        be read, it is too large …) names the file alone: ``file: path: message``."""
        if self.line <= 0:
            return f"{self.file}: {self.path}: {self.message}"
        return f"{self.file}:{self.line}: {self.path}: {self.message}"


class SpecErrors(Exception):
    """One or more errors in a spec; the CLI prints them and exits 2."""

    def __init__(self, errors):
        self.errors = sorted(errors, key=lambda e: (e.line, e.path))
        super().__init__("\n".join(str(e) for e in self.errors))


class SpecProblem(Exception):
    """A stage finding that the spec cannot be run as written (a derived size beyond its
    limit …): ``path`` (tuple) and ``message``; pipeline.run turns it into a SpecError at
    the path's line (exit 2)."""

    def __init__(self, path, message):
        self.path, self.message = tuple(path), message
        super().__init__(message)
