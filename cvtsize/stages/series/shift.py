"""The shift models compared on the set (section 4.3–4.4): Ide (eq. 2.14), Shafai (4.14),
CMM (4.16/4.17), new (4.20) — the overall ṙ each predicts at the same forces, and their spread."""
from __future__ import annotations

import numpy as np

from ...models.shift import REGISTRY as SHIFT_MODELS
from ...models.shift import ShiftState
from ...physics import series as ser
from ...units import fmt
from .ratio_map import application
from .result import ShiftModel


def _point_state(spec, g, at, case, pt, offset):
    """Forces, speeds and derivatives at one (engine speed, overall ratio) point."""
    r = at["r"]
    order = np.argsort(r)
    x0 = float(np.interp(pt.ratio, r[order], at["x"][order]))
    p = g.at(np.array([x0]))
    F = {k: float(np.interp(x0, at["x"], getattr(case, k))) for k in
         ("force_primary_a", "force_secondary_a", "force_secondary_b", "kappa_a", "kappa_b")}
    w_pA = pt.engine_speed * application(spec).input_ratio
    rA, rB = float(p["r_A"][0]), float(p["r_B"][0])
    return dict(F_pA=F["force_primary_a"] + offset, F_sA=F["force_secondary_a"],
                F_sB=F["force_secondary_b"], kA=F["kappa_a"], kB=F["kappa_b"], w_pA=w_pA,
                w_sA=w_pA * rA, w_sB=w_pA * rA * rB, rA=rA, rB=rB,
                drA=float(p["dr_A"][0]), drB=float(p["dr_B"][0]), dr=float(p["dr"][0]),
                dRpA=float(p["dR_pA"][0]), dRpB=float(p["dR_pB"][0]),
                tA=2 * np.tan(g.A.beta), tB=2 * np.tan(g.B.beta))


def _states(st, F):
    """A's and B's ShiftState when the intermediate force (F_sA = F_pB) is F."""
    A = ShiftState(st["rA"], st["w_pA"], st["w_sA"], st["F_pA"], F, st["kA"],
                   st["drA"] / (st["tA"] * st["dRpA"]))
    B = ShiftState(st["rB"], st["w_sA"], st["w_sB"], F, st["F_sB"], st["kB"],
                   st["drB"] / (st["tB"] * st["dRpB"]))
    return A, B


def _rates(st, mA, mB):
    """(ṙ_A(F), ṙ_B(F)) of one shift model per variator, F the intermediate force."""
    return (lambda F: mA.rate(_states(st, F)[0]), lambda F: mB.rate(_states(st, F)[1]))


def _coupled(st, ra, rb):
    hi = 10 * max(st["F_pA"], st["F_sB"], st["F_sA"])
    return ser.coupled_rate(ra, rb, (st["drA"], st["drB"], st["dr"]), (1e-6 * hi, hi))


def _calibrated_models(sm, cal):
    """Per variator, every registered shift model with its constants; a constant the spec left
    out is identified so that the model's own rate equals Ide's at ``calibrate_at`` (at Ide's
    intermediate force; every bundled model is linear in its constant)."""
    ide = SHIFT_MODELS.get("ide")
    ides = (ide.from_scvt(sm.A), ide.from_scvt(sm.B))
    _, F_cal, _ = _coupled(cal, *_rates(cal, *ides))
    models, identified = ({}, {}), []
    for cls in SHIFT_MODELS:
        for side, prm, m_ide in (("A", sm.A, ides[0]), ("B", sm.B, ides[1])):
            if cls.constant is None or getattr(prm, cls.constant) is not None:
                models[side == "B"][cls.name] = cls.from_scvt(prm)
                continue
            k = side == "B"
            one = cls.from_scvt(prm, constant=1.0).rate(_states(cal, F_cal)[k])
            ref = m_ide.rate(_states(cal, F_cal)[k])
            models[k][cls.name] = cls.from_scvt(prm, constant=cls.calibrated(prm, ref, one))
            identified.append(f"{cls.name} {side}")
    return models, identified


def shift_models(spec, g, model, at, cases, s_req):
    sm = spec.shift_models
    if sm is None:
        return [], "", float("nan")
    case = next((k for k in cases if k.name == sm.load_case), cases[0])
    cal = _point_state(spec, g, at, case, sm.calibrate_at, sm.force_offset)
    (mA, mB), identified = _calibrated_models(sm, cal)
    out = []
    for pt in sm.evaluate_at:
        st = _point_state(spec, g, at, case, pt, sm.force_offset)
        for cls in SHIFT_MODELS:
            rdot, Fi, xdot = _coupled(st, *_rates(st, mA[cls.name], mB[cls.name]))
            out.append(ShiftModel(cls.label, cls.equation, cls.basis, cls.validity,
                                  float(pt.engine_speed), float(pt.ratio), float(rdot), float(Fi),
                                  float(xdot)))
    spreads = []
    for pt in sm.evaluate_at:
        vals = np.array([m.ratio_rate for m in out if m.ratio == float(pt.ratio)
                         and m.engine_speed == float(pt.engine_speed)])
        spreads.append((vals.max() - vals.min()) / abs(vals.mean()))
    point = (f"{case.name}; primary force +{fmt(sm.force_offset, 'kN')} over its equilibrium, "
             f"secondary held, κ at the steady values; constants "
             + (f"identified from Ide at {fmt(sm.calibrate_at.engine_speed, 'rpm', '.0f')}, "
                f"r = {sm.calibrate_at.ratio:g}: {', '.join(identified)}" if identified else "as given"))
    return out, point, float(max(spreads))
