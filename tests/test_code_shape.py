"""The shape rules of docs/architecture.md: no function in cvtsize/ over 80 lines or over a
cyclomatic complexity of 25 (radon's measure), and no layer importing one above it."""
from __future__ import annotations

import ast
import functools

import pytest

from conftest import ROOT

PACKAGE = ROOT / "cvtsize"
MAX_LINES, MAX_CC = 80, 25


def _sources():
    return sorted(PACKAGE.rglob("*.py"))


@functools.cache
def _tree(f) -> ast.Module:
    """The parsed module (once per file and process: every rule below reads it)."""
    return ast.parse(f.read_text())


@functools.cache
def _nodes(f) -> tuple:
    """Every node of the module (``ast.walk``)."""
    return tuple(ast.walk(_tree(f)))


def test_no_function_is_too_long_or_too_complex():
    from radon.complexity import cc_visit_ast

    too_long, too_complex = [], []
    for f in _sources():
        for node in _nodes(f):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_LINES:
                    too_long.append(f"{f.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
        for block in cc_visit_ast(_tree(f)):
            for b in [block] + list(getattr(block, "methods", [])):
                if b.complexity > MAX_CC:
                    too_complex.append(f"{f.relative_to(ROOT)}:{b.lineno} {b.name} (CC {b.complexity})")
    assert not too_long, too_long
    assert not too_complex, too_complex


def _imports(f):
    """(line, absolute cvtsize module, names) of every import in f, lazy ones inside functions
    included (relative imports resolved)."""
    parts = f.relative_to(ROOT).with_suffix("").parts
    pkg = parts[:-1]
    out = []
    for node in _nodes(f):
        if isinstance(node, ast.ImportFrom):
            if node.level > len(pkg):   # beyond the package: an ImportError when it runs
                mod = "cvtsize.<beyond the package>"
            elif node.level:
                base = pkg[:len(pkg) - node.level + 1]
                mod = ".".join(base + ((node.module,) if node.module else ()))
            else:
                mod = node.module or ""
            out.append((node.lineno, mod, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            out += [(node.lineno, a.name, []) for a in node.names]
    return [(n, m, names) for n, m, names in out if m == "cvtsize" or m.startswith("cvtsize.")]


def _unit(mod: str, names=()) -> str:
    """The layer unit of a module name: its top-level module or package below cvtsize
    (``from cvtsize import x`` → x; ``from . import __version__`` → __init__)."""
    parts = mod.split(".")
    if len(parts) > 1:
        return parts[1]
    subs = [n for n in names if (PACKAGE / n).is_dir() or (PACKAGE / f"{n}.py").is_file()]
    return subs[0] if subs else "__init__"


def _exists(mod: str) -> bool:
    """A cvtsize module or package of that name is in the source tree."""
    rel = ROOT.joinpath(*mod.split("."))
    return rel.with_suffix(".py").is_file() or (rel / "__init__.py").is_file()


def _module(f) -> str:
    parts = f.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


#: what is left of issue 23's upward edges, cycles and private names; the test asserts this is
#: exactly what it finds, so a new violation fails and a fixed one must be struck off here
KNOWN: set = set()


def test_every_unit_of_the_package_is_in_the_layer_table():
    from cvtsize.layers import RANK

    units = {p.stem if p.is_file() else p.name for p in PACKAGE.iterdir()
             if (p.suffix == ".py") or (p.is_dir() and (p / "__init__.py").exists())}
    assert units - set(RANK) == set(), "add these to cvtsize/layers.py: %s" % (units - set(RANK))
    assert set(RANK) - units <= {"study"}, set(RANK) - units


def _violations():
    from cvtsize.layers import RANK

    out = set()
    for f in _sources():
        me = _unit(_module(f))
        for line, mod, names in _imports(f):
            other = _unit(mod, names)
            if other not in RANK or not _exists(mod):
                out.add(f"{f.relative_to(ROOT)}:{line} imports {mod}, which does not exist")
                continue
            if other != me and RANK[other] > RANK[me]:
                out.add(f"{f.relative_to(ROOT)} imports {mod} ({me} is below {other})")
            for n in names:
                if n.startswith("_") and not n.startswith("__") and mod != _module(f):
                    out.add(f"{f.relative_to(ROOT)}:{line} uses {mod}.{n}")
        out |= _private_attributes(f)
    return out


#: names with a leading underscore that their library documents as public
PUBLIC_UNDERSCORED = {"os._exit"}   # docs.python.org/3/library/os.html#os._exit


def _private_attributes(f) -> set:
    """``module._name`` read or written through an imported module (ours or a library's),
    but for PUBLIC_UNDERSCORED."""
    imported = {}
    for node in _nodes(f):
        if isinstance(node, ast.Import):
            for a in node.names:
                imported[(a.asname or a.name).split(".")[0]] = a.name
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            for a in node.names:
                imported[a.asname or a.name] = f"{node.module}.{a.name}"
    out = set()
    for node in _nodes(f):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") \
                and not node.attr.startswith("__"):
            chain, root = [node.attr], node.value
            while isinstance(root, ast.Attribute):
                chain.append(root.attr)
                root = root.value
            if isinstance(root, ast.Name) and root.id in imported:
                path = ".".join([imported[root.id]] + chain[::-1][:-1] + [node.attr])
                if path in PUBLIC_UNDERSCORED:
                    continue
                verb = "patches" if isinstance(node.ctx, ast.Store) else "uses"
                out.add(f"{f.relative_to(ROOT)} {verb} {path}")
    return out


def test_layers_import_only_downwards_and_nothing_private_crosses_a_module():
    found = _violations()
    assert found - KNOWN == set(), sorted(found - KNOWN)
    assert KNOWN - found == set(), f"fixed — strike these off KNOWN: {sorted(KNOWN - found)}"


def test_no_import_cycle_between_modules():
    """Module-level import graph (lazy imports included) has no cycle, except a package's
    __init__ importing its own modules (a registry package loading its members)."""
    graph = {}
    mods = {_module(f) for f in _sources()}
    for f in _sources():
        me = _module(f)
        deps = set()
        for _, mod, names in _imports(f):
            for cand in [f"{mod}.{n}" for n in names] + [mod]:
                if cand in mods:
                    deps.add(cand)
                    break
        is_pkg = f.name == "__init__.py"
        graph[me] = {d for d in deps if d != me and not (is_pkg and d.startswith(me + "."))
                     and not me.startswith(d + ".")}
    seen, stack, cycles = {}, [], []

    def visit(n):
        seen[n] = 1
        stack.append(n)
        for d in sorted(graph.get(n, ())):
            if seen.get(d) == 1:
                cycles.append(stack[stack.index(d):] + [d])
            elif d not in seen:
                visit(d)
        stack.pop()
        seen[n] = 2

    for n in sorted(graph):
        if n not in seen:
            visit(n)
    assert not cycles, cycles


def test_no_module_is_over_500_lines():
    too_big = [f"{f.relative_to(ROOT)} ({n} lines)" for f in _sources()
               if (n := len(f.read_text().splitlines())) > 500]
    big = {s.split(" (")[0] for s in too_big}
    assert big <= KNOWN_BIG, sorted(too_big)
    assert KNOWN_BIG - big == set(), f"split — strike these off KNOWN_BIG: {KNOWN_BIG - big}"


#: modules over 500 lines that issue 23 splits (struck off as they are)
KNOWN_BIG: set = set()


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


def test_the_documented_layer_table_is_the_layer_table():
    """docs/architecture.md's table lists cvtsize/layers.py's units, top first, with the same
    descriptions (a stale document fails here)."""
    import re

    from cvtsize.layers import LAYERS

    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| `([\w_]+)` \| (.+?) \|$", text, flags=re.M)
    assert rows == [(n, h) for n, h in reversed(LAYERS)]



def test_functions_take_at_most_six_positional_parameters():
    """≤ 6 parameters passed by position (self/cls not counted): more is a record's job.
    Keyword-only options are named at every call (``make_check(…, passed=…, unit=…)``) and do not
    count.  The command functions (cli.COMMANDS) are exempt: a command declares each
    command-line option as a parameter (cli/params.py)."""
    from cvtsize.cli import COMMANDS

    commands = {f"cvtsize/cli/{c.__name__}.py:{c.__name__}" for c in COMMANDS}
    found = set()
    for f in _sources():
        rel = f.relative_to(ROOT).as_posix()
        for node in _nodes(f):
            if f"{rel}:{getattr(node, 'name', '')}" in commands:
                continue
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                names = [x.arg for x in a.posonlyargs + a.args]
                if names and names[0] in ("self", "cls"):
                    names = names[1:]
                if len(names) + (1 if a.vararg else 0) > 6:
                    found.add(f"{rel}:{node.name}")
    assert found - KNOWN_PARAMS == set(), sorted(found - KNOWN_PARAMS)
    assert KNOWN_PARAMS - found == set(), f"fixed — strike off KNOWN_PARAMS: {KNOWN_PARAMS - found}"


#: functions with more than 6 positional parameters still allowed (issue 23: none; pass a record)
KNOWN_PARAMS: set = set()
