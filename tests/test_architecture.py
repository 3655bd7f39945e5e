"""docs/architecture.md's worked examples are true: each is one new file.

The code blocks of the document (each headed by the file it would be) are written as new
modules of their packages, found by the packages' own discovery, and a spec runs with them:
the κ model and the shift model through their registries (and the spec sections they bring)
on the full reference spec, its drive-cycle simulation included (the shift model's kernel
compiled from its file alone), the output format through --format.  The results are checked
against closed forms, not against the tool.
"""
from __future__ import annotations

import importlib
import re
import sys

import numpy as np
import pytest

from conftest import ERROR_LINE, REFERENCE, ROOT, RPM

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


def _spec(variant, base=None):
    """The reference spec (without its simulation, or ``base``) with the examples' models."""
    return variant("kappa_model: fit ", "kappa_model: constant\n  kappa_constant: {value: 1.3}\n  # ",
                   "  sigma_ide:", "  shift_model: proportional\n  proportional: {g: 1.5e-4}\n"
                                   "  sigma_ide:", name="examples.yaml", base=base)


def test_the_kappa_and_shift_model_examples_run_through_the_registries(examples, variant):
    from cvtsize.pipeline import run
    from cvtsize.spec import load_spec

    res = run(load_spec(_spec(variant, base=REFERENCE)))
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
    _the_simulation_integrates_the_example(res.stage("simulation"))


def _the_simulation_integrates_the_example(stage):
    """The WHTC ran through the proportional model's own kernel: wherever the ratio moves
    freely (no flow limit, end stop or invalid model around the sample), its rate from the
    time series (central differences) is g (F_p − κ F_s) with κ = 1.3, the example's law."""
    from cvtsize.sim.records import CHANNELS, F_FLOW, F_INVALID, F_STOP

    sim = stage.result
    assert sim.duration == pytest.approx(1800.0, abs=1.0)
    assert "simulation.defined" not in {c.id for c in stage.checks}
    S, col = sim.series, {c: i for i, c in enumerate(CHANNELS)}
    t, r = S[:, col["time_s"]], S[:, col["ratio"]]
    F_p, F_s = S[:, col["force_primary"]], S[:, col["force_secondary"]]
    free = (S[:, col["flags"]].astype(int) & (F_FLOW | F_STOP | F_INVALID)) == 0
    free = free[:-2] & free[1:-1] & free[2:]
    r_dot = (r[2:] - r[:-2]) / (t[2:] - t[:-2])
    law = 1.5e-4 * (F_p[1:-1] - 1.3 * F_s[1:-1])
    moving = free & (np.abs(law) > 0.1 * np.max(np.abs(law[free])))
    assert moving.sum() > 100
    assert np.median(np.abs(r_dot[moving] / law[moving] - 1)) < 0.01
    assert np.corrcoef(r_dot[free], law[free])[0, 1] > 0.99


def test_a_shift_model_without_a_time_domain_is_a_spec_error_where_simulated(
        examples, variant, runner, monkeypatch):
    """A model with its own Python ``rate`` and no time-domain form still serves the control
    stage; a spec that also simulates it is an error at control.shift_model (exit 2)."""
    from cvtsize.models.shift import REGISTRY

    cls = REGISTRY.get("proportional")
    form = cls.time_domain
    monkeypatch.setattr(cls, "rate", lambda self, s: form.rate(self.constants(s.r), s))
    monkeypatch.setattr(cls, "time_domain", None)
    cli = examples
    assert runner.invoke(cli.app, ["check", str(_spec(variant))]).exit_code in (0, 1)
    spec = _spec(variant, base=REFERENCE)
    r = runner.invoke(cli.app, ["check", str(spec)])
    assert r.exit_code == 2, r.output
    m = ERROR_LINE.match(r.stderr.strip().splitlines()[0])
    assert m and m["path"] == "control.shift_model", r.stderr
    assert spec.read_text().splitlines()[int(m["line"]) - 1].strip() == "shift_model: proportional"
    assert "no time-domain form" in m["msg"] and "Traceback" not in r.output


def test_the_format_example_is_a_format(examples, variant):
    from conftest import CliRunner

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
