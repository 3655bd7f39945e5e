"""Start-up (issue 22, item 1): what a cold `cvtsize check` keeps off its path must keep the
results the same — np.union1d's grids without numpy.ma (physics/grids.py), pydantic without
its plugin loader (cli/startup.py) — and only the command line turns the plugins off.
The timing is tests/benchmarks/cold_start.py's to measure, not a test's; which modules a
check imports: tests/test_ci.py::test_a_check_without_a_simulation_imports_no_heavy_module.
"""
from __future__ import annotations

import subprocess
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.physics.grids import union

FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
POINTS = st.lists(st.one_of(FLOATS, st.sampled_from([0.5, 1.0, 2.0, np.nan])), max_size=40)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(POINTS, min_size=1, max_size=4))
def test_union_is_np_union1d(points):
    """The same values in the same order as np.union1d (of the first two, then the rest),
    NaNs collapsed into one; distinct and sorted."""
    want = np.array(points[0], dtype=float)
    for p in points[1:]:
        want = np.union1d(want, np.array(p, dtype=float))
    if len(points) == 1:
        want = np.unique(want)
    got = union(*[np.array(p, dtype=float) for p in points])
    assert got.dtype == want.dtype
    assert np.array_equal(got, want, equal_nan=True), (got, want)
    finite = got[~np.isnan(got)]
    assert np.all(np.diff(finite) > 0) and np.isnan(got).sum() <= 1


def test_union_of_a_grid_and_its_anchors():
    """A lattice with anchors on it and between its points: each once, in order."""
    w = np.linspace(1.0, 2.0, 11)
    got = union(w, [1.5, 1.55, 2.0, 0.5])
    assert got.tolist() == [0.5] + w[:6].tolist() + [1.55] + w[6:].tolist()
    assert union([3.0, 1.0], []).tolist() == [1.0, 3.0]


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)


_VALIDATE = ("from pydantic import BaseModel, TypeAdapter\n"
             "class M(BaseModel):\n    x: float\n"
             "assert M(x='2.5').x == 2.5 and TypeAdapter(list[int]).validate_python(['1']) == [1]\n")


def test_without_pydantic_plugins_validation_works_and_the_loader_is_not_imported():
    """After without_pydantic_plugins(), pydantic builds and runs validators, finds no
    plugins, and neither its loader nor importlib.metadata is imported."""
    r = _run("import sys\nfrom cvtsize.cli.startup import without_pydantic_plugins\n"
             "without_pydantic_plugins()\n" + _VALIDATE +
             "from pydantic.plugin._schema_validator import create_schema_validator\n"
             "loader = sys.modules['pydantic.plugin._loader']\n"
             "print(loader.get_plugins() == (), 'importlib.metadata' in sys.modules,\n"
             "      loader.get_plugins.__module__)\n")
    assert r.stdout.split() == ["True", "False", "cvtsize.cli.startup"], r.stderr


def test_the_plugin_stub_hands_any_other_name_to_pydantics_loader():
    """A pydantic that imports more than get_plugins from its loader still gets it (the real
    module, which then loads its plugins as usual)."""
    r = _run("from cvtsize.cli.startup import without_pydantic_plugins\n"
             "without_pydantic_plugins()\n"
             "from pydantic.plugin._loader import PYDANTIC_ENTRY_POINT_GROUP\n"
             "import sys\nprint(PYDANTIC_ENTRY_POINT_GROUP, 'importlib.metadata' in sys.modules)\n")
    assert r.stdout.split() == ["pydantic", "True"], r.stderr


def test_without_pydantic_plugins_is_a_no_op_once_pydantic_has_looked():
    r = _run(_VALIDATE + "import sys\nfrom cvtsize.cli.startup import without_pydantic_plugins\n"
             "real = sys.modules['pydantic.plugin._loader']\nwithout_pydantic_plugins()\n"
             "print(sys.modules['pydantic.plugin._loader'] is real)\n")
    assert r.stdout.split() == ["True"], r.stderr


def test_a_library_user_keeps_pydantic_plugins(tmp_path):
    """Only the command line turns the plugins off: a program that validates a spec through
    the library has pydantic's own loader.  A good spec imports no pydantic at all; a bad one
    is worded by the sections' pydantic twins (cvtsize/section/twin.py)."""
    from conftest import SPEC

    bad = tmp_path / "bad.yaml"
    bad.write_text(SPEC.read_text().replace("max_acceleration:", "max_acceleratio:"))
    r = _run("import sys\nfrom cvtsize.spec import SpecErrors, load_spec\n"
             f"load_spec({str(SPEC)!r})\n"
             "print('pydantic' in sys.modules)\n"
             f"try:\n    load_spec({str(bad)!r})\nexcept SpecErrors as exc:\n"
             "    print(exc.errors[0].message.startswith('unknown key'))\n"
             "print(hasattr(sys.modules['pydantic.plugin._loader'], 'entry_points'))\n")
    assert r.stdout.split() == ["False", "True", "True"], r.stderr
