"""docs/architecture.md's worked examples are true: each is one new file.

The code blocks of the document (each headed by the file it would be) are written as new
modules of their packages, found by the packages' own discovery, and a spec runs with them:
the κ model and the shift model through their registries (and the spec sections they bring),
the output format through --format.  The results are checked against closed forms, not
against the tool.
"""
from __future__ import annotations

import importlib
import re
import sys

import numpy as np
import pytest

from conftest import ROOT, RPM

DOC = ROOT / "docs" / "architecture.md"


def _examples() -> dict[str, str]:
    """'cvtsize/models/kappa/constant.py' → its source, from the document's code blocks."""
    out = {}
    for block in re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S):
        first = block.splitlines()[0]
        m = re.match(r"# (cvtsize/\S+\.py)$", first)
        if m:
            out[m.group(1)] = block
    return out


@pytest.fixture
def examples(tmp_path):
    """Install the document's example files into their packages; remove them afterwards."""
    from cvtsize.models import kappa, shift
    from cvtsize.report import formats
    from cvtsize.spec import model as spec_model

    files = _examples()
    assert len(files) == 3, sorted(files)
    packages = {"cvtsize/models/kappa": kappa, "cvtsize/models/shift": shift,
                "cvtsize/report/formats": formats}
    added, names = [], []
    for path, source in files.items():
        folder, name = path.rsplit("/", 1)
        pkg = packages[folder]
        where = tmp_path / folder.replace("/", "_")
        where.mkdir(exist_ok=True)
        (where / name).write_text(source)
        if str(where) not in pkg.__path__:
            pkg.__path__.append(str(where))
            added.append((pkg, str(where)))
        names.append(f"{pkg.__name__}.{name[:-3]}")
    for mod in names:
        if not mod.startswith("cvtsize.report.formats"):
            importlib.import_module(mod)          # registers the model
    formats._FORMATS = None
    cli = importlib.reload(importlib.import_module("cvtsize.cli"))   # --format choices anew
    yield cli
    for reg, name in ((kappa.REGISTRY, "constant"), (shift.REGISTRY, "proportional")):
        reg.unregister(name)
    for pkg, where in added:
        pkg.__path__.remove(where)
    for mod in names:
        sys.modules.pop(mod, None)
    formats._FORMATS = None
    importlib.reload(cli)
    spec_model.current()


def _spec(variant):
    return variant("kappa_model: fit ", "kappa_model: constant\n  kappa_constant: {value: 1.3}\n  # ",
                   "  sigma_ide:", "  shift_model: proportional\n  proportional: {g: 1.5e-4}\n"
                                   "  sigma_ide:", name="examples.yaml")


def test_the_kappa_and_shift_model_examples_run_through_the_registries(examples, variant):
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    res = run(load_spec(_spec(variant)))
    clamp = res.stage("clamping").result
    assert clamp.kappa_model == "constant"
    for case in clamp.cases:
        up = case.arrangements[0]
        # κ = 1.3 everywhere: the up arrangement puts F_p = κ F_s (eq. 2.13), unless floored
        k = np.where(up.floor_active, up.kappa, 1.3)
        assert np.allclose(up.kappa, k) and np.allclose(up.force_primary / up.force_secondary, up.kappa)
    ctl = res.stage("control").result
    assert ctl.model.startswith("proportional (example)")
    kin = res.stage("kinematics").result
    c = kin.initial_belt_ratio * kin.final_belt_ratio
    designed = [p for p in ctl.points if p.valid]
    assert designed
    for p in designed:
        # steady state: g (F_p − κ F_s) = ṙ* = −r ω̇_e/ω_e  (κ = 1.3 does not depend on Ψ here)
        r_dot = -p.ratio * p.engine_acceleration / p.engine_speed
        assert 1.5e-4 * (p.force_primary - 1.3 * p.force_secondary) == \
            pytest.approx(r_dot, rel=1e-7, abs=1e-12)
        # M4 = ∂ω̇_g/∂F_σ = c ω_e ∂ṙ/∂F_σ (eq. 2.17 with ṙ = g D): g on the primary, −κ g on
        # the secondary, whichever pulley the arrangement gives the speed controller
        on_primary = p.arrangement in ("up", "down, floored")
        expected = c * p.engine_speed * 1.5e-4 * (1.0 if on_primary else -1.3)
        assert p.m4 == pytest.approx(expected, rel=1e-6)
        assert p.m3 == pytest.approx(3000 * RPM / p.engine_speed)


def test_the_format_example_is_a_format(examples, variant):
    from typer.testing import CliRunner

    cli = examples
    spec = _spec(variant)
    r = CliRunner().invoke(cli.app, ["check", str(spec), "--format", "csv"])
    rows = r.stdout.strip().splitlines()
    doc = CliRunner().invoke(cli.app, ["check", str(spec), "--format", "json"]).stdout
    import json

    assert rows[0] == "spec,check,severity,passed,value,limit,unit"
    assert len(rows) - 1 == len(json.loads(doc)["checks"])
    assert r.exit_code in (0, 1)


def test_the_schema_gains_the_example_sections(examples):
    from cvtsize.spec.schema import json_schema

    d = json_schema()["definitions"]
    assert "kappa_constant" in d["ClampingSpec"]["properties"]
    assert "proportional" in d["ControlSpec"]["properties"]
    assert "proportional_gain" in d["ShiftModelParams"]["properties"]
