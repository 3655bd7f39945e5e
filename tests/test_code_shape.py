"""The shape rules of docs/architecture.md: no function in cvtsize/ over 80 lines or over a
cyclomatic complexity of 25 (radon's measure), and no layer importing one above it."""
from __future__ import annotations

import ast

import pytest

from conftest import ROOT

PACKAGE = ROOT / "cvtsize"
MAX_LINES, MAX_CC = 80, 25


def _sources():
    return sorted(PACKAGE.rglob("*.py"))


def test_no_function_is_too_long_or_too_complex():
    from radon.complexity import cc_visit

    too_long, too_complex = [], []
    for f in _sources():
        text = f.read_text()
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_LINES:
                    too_long.append(f"{f.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
        for block in cc_visit(text):
            for b in [block] + list(getattr(block, "methods", [])):
                if b.complexity > MAX_CC:
                    too_complex.append(f"{f.relative_to(ROOT)}:{b.lineno} {b.name} (CC {b.complexity})")
    assert not too_long, too_long
    assert not too_complex, too_complex


# folder → the cvtsize folders it must not import (docs/architecture.md, "Layers")
FORBIDDEN = {
    "physics": ("stages", "report", "cli", "pipeline", "spec", "models"),
    "models": ("stages", "report", "cli", "pipeline"),
    "stages": ("cli", "pipeline"),
    "spec": ("stages", "report", "cli", "pipeline"),
    "report": ("stages", "cli", "pipeline"),
    "sim": ("stages", "report", "cli", "pipeline"),
    "ident": ("stages", "models", "cli", "pipeline"),
}


def _imports(f):
    """Absolute cvtsize module names imported by f (relative imports resolved)."""
    parts = f.relative_to(ROOT).with_suffix("").parts
    pkg = parts[:-1] if parts[-1] != "__init__" else parts[:-1]
    out = []
    for node in ast.walk(ast.parse(f.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[:len(pkg) - node.level + 1]
                mod = ".".join(base + ((node.module,) if node.module else ()))
            else:
                mod = node.module or ""
            out.append(mod)
        elif isinstance(node, ast.Import):
            out += [a.name for a in node.names]
    return [m for m in out if m.startswith("cvtsize")]


@pytest.mark.parametrize("folder", sorted(FORBIDDEN))
def test_layers_import_only_downwards(folder):
    bad = []
    for f in sorted((PACKAGE / folder).rglob("*.py")):
        for mod in _imports(f):
            top = mod.split(".")[1] if "." in mod else ""
            if top in FORBIDDEN[folder]:
                bad.append(f"{f.relative_to(ROOT)} imports {mod}")
    assert not bad, bad


def test_the_package_stands_alone():
    """Nothing a user gets (package, specs, README, docs) points at files outside the repository."""
    import re

    bad = []
    for f in [*PACKAGE.rglob("*"), *(ROOT / "specs").rglob("*"), *(ROOT / "docs").rglob("*"),
              ROOT / "README.md"]:
        if f.is_file() and f.suffix in (".py", ".yaml", ".md", ".j2", ".json", ".csv", ".tsv"):
            for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
                if re.search(r"\.\./shared|equations\.md", line):
                    bad.append(f"{f.relative_to(ROOT)}:{n}: {line.strip()[:80]}")
    assert not bad, bad
