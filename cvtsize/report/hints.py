"""What would pass: a failed check's value, limit and the spec paths that move it (stub)."""
from __future__ import annotations


def hint(check, run=None) -> str | None:
    return None
