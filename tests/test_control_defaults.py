"""Named numerical defaults (issue 23): one place (cvtsize/defaults.py), read by the spec rules
and the control stage, shown in the report's defaults table; no copy of the old literals left."""
from __future__ import annotations

import ast
import re

from conftest import ROOT
from cvtsize import defaults

#: the control code and the spec rules that used to carry the literals
CONTROL_CODE = sorted([*(ROOT / "cvtsize" / "stages" / "control").glob("*.py"),
                       *(ROOT / "cvtsize" / "physics" / "control").glob("*.py"),
                       ROOT / "cvtsize" / "spec" / "consistency.py",
                       ROOT / "cvtsize" / "spec" / "model.py"])

#: the literal forms issue 23 found duplicated (and the ones the named defaults replaced)
OLD_LITERALS = [r"\b1e7\b", r"\b1400\b", r"geomspace\(\s*1e-3\s*,\s*1e1", r"/\s*1000\b",
                r"\b10 \* (max|b\.below|x\.below)", r"max_step: float = 0\.25",
                r"delay turns < 0\.25", r"HEADROOM = (1e3|4)\b", r"0\.001/ω_b … 10/ω_b",
                r">= 0\.5\b", r"\* 1\.5\b", r"\b0\.5 / "]


def test_no_old_literal_is_left_in_the_control_code():
    found = [f"{f.relative_to(ROOT)}:{n}: {line.strip()}"
             for f in CONTROL_CODE for n, line in enumerate(f.read_text().splitlines(), 1)
             for pat in OLD_LITERALS if re.search(pat, line)]
    assert not found, found


def test_defaults_import_nothing_and_every_one_is_described():
    tree = ast.parse((ROOT / "cvtsize" / "defaults.py").read_text())
    assert not [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]
    names = {n for n in dir(defaults) if n.isupper() and n != "ABOUT"}
    model = (ROOT / "cvtsize" / "spec" / "model.py").read_text()
    fields = {n for n in names if re.search(rf"\) = \\?\s*{n}\b", model)}  # a spec field's default
    assert names - fields == set(defaults.ABOUT), (names - fields) ^ set(defaults.ABOUT)
    assert not fields & set(defaults.ABOUT)     # the report shows those as the field's default
    assert all(n.startswith(("CONTROL_", "SIM_")) for n in names)      # module-prefixed
    for name, (section, unit, note) in defaults.ABOUT.items():
        assert section and unit and note, name


def test_the_stage_and_the_spec_rule_read_the_named_defaults():
    """Every control default is read outside defaults.py (by name), and the grid's span is one
    function that both the spec rule and the stage call."""
    sim = [*(ROOT / "cvtsize" / "sim").glob("*.py"),
           *(ROOT / "cvtsize" / "stages" / "simulation").glob("*.py")]
    text = {f: f.read_text() for f in CONTROL_CODE + sim + [ROOT / "cvtsize" / "stages" / "build.py"]}
    for name in defaults.ABOUT:
        assert any(name in t for t in text.values()), f"{name} is read nowhere"
    consistency = (ROOT / "cvtsize" / "spec" / "consistency.py").read_text()
    grid = (ROOT / "cvtsize" / "stages" / "control" / "grid.py").read_text()
    for fn in ("grid_start", "past_band"):
        assert fn in consistency and fn in grid


def test_the_report_lists_the_built_in_defaults_with_their_values(reference_run):
    """The report's "Defaults and assumptions" table (report.tables.provenance_table, what the
    markdown renders) has a row per named default, with its value."""
    from cvtsize.report.tables import provenance_table

    table = provenance_table(reference_run)
    rows = [dict(zip(table.headers, r)) for r in table.rows]
    shown = {r["spec path"]: r for r in rows if " · CONTROL_" in r["spec path"]}
    assert set(shown) == {f"control · {n}" for n, (section, _, _) in defaults.ABOUT.items()
                          if section == "control"}
    assert shown["control · CONTROL_COARSE_POINTS"]["value"] == f"{defaults.CONTROL_COARSE_POINTS}"
    assert shown["control · CONTROL_FRF_LOW_PHASE"]["value"] == "30 deg"
    assert shown["control · CONTROL_INTEGRAL_TIMES"]["value"] == "[0.001, 10, 9]"
    assert all(r["kind"] == "default" and "not a spec field" in r["note"] for r in shown.values())


def test_a_spec_without_control_lists_no_control_default(variant):
    from cvtsize.spec import load_spec
    from cvtsize.spec.provenance import built_in

    spec = variant("control:                       # section 2.4",
                   "control_removed_by_test:       # section 2.4")
    text = spec.read_text()
    spec.write_text(text[:text.index("control_removed_by_test:")])   # the last section
    loaded = load_spec(spec)
    assert loaded.spec.control is None and built_in(loaded.spec) == []
    from conftest import SPEC
    ref = load_spec(SPEC).spec
    assert {p.path.split(" · ")[1] for p in built_in(ref)} == {
        n for n, (section, _, _) in defaults.ABOUT.items()
        if section == "control" or (section == "simulation" and ref.simulation is not None)}


def test_the_readme_control_claims():
    """The numbers README's Control section states about floors, FRFs and defaults."""
    import math

    readme = (ROOT / "README.md").read_text()
    (tol,) = re.search(r"its phase is within (\d+)° of 0° \(positive\) or ±180°", readme).groups()
    assert int(tol) == round(math.degrees(defaults.CONTROL_FRF_LOW_PHASE))
    (low,) = re.search(r"an identified\s+−1e5 N valve, lowest line at \+(\d+)°", readme).groups()
    f = 0.49   # tests/test_control_frf.py's lowest line [Hz]: the 5 Hz lag and the 2 ms delay
    assert int(low) == round(180 - math.degrees(math.atan(f / 5) + 2 * math.pi * f * 2e-3))
    (kn,) = re.search(r"with a (\d+) kN secondary spring every\s+point is designed",
                      readme).groups()
    from test_control_floor import SPRING
    assert SPRING.strip() == f"preload: {int(kn) * 1000} N"
