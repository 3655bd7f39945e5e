"""Presenter of a sizing (results.SizeResult): the optimum, the checks that bind it, the
optimizer's tolerance and the check of the sized spec (or the Pareto set of two
objectives); a figure of every design the optimizer evaluated."""
from __future__ import annotations

import math

import numpy as np

from ...results import SizeResult
from ...units import pretty
from . import register
from ..plots import Plot
from ..tables import Table


def _num(x, spec=".6g") -> str:
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _u(unit) -> str:
    return "" if unit in ("-", "") else pretty(unit)


def _variables(s) -> Table:
    opt = s.get("optimum") or {}
    rows = []
    for v in s["variables"]:
        tol = s["tolerance"][v["name"]]
        where = (f"{_num(v['values'][0])} … {_num(v['values'][1])}" if v["how"] == "bounds"
                 else ", ".join(_num(x) for x in v["values"]))
        rows.append([v["name"], _num(opt.get("inputs", {}).get(v["name"])), _u(v["unit"]),
                     where, "catalogue entry" if tol.get("catalogue") else
                     f"± {_num(tol['abs'], '.3g')}", ", ".join(v["paths"])])
    objective = "; ".join(f"{o['sense']} {o['result']}" for o in s["objectives"])
    note = f"Objective: {objective}. Method: {s['method']}; {s['evaluations']} designs evaluated."
    if s["margin"]:
        note += " Margins required: " + ", ".join(f"{k} ≥ {v:g}" for k, v in s["margin"].items())
    return Table("Optimum" if s.get("optimum") else "Design variables",
                 ["variable", "optimum", "unit", "searched", "tolerance", "spec paths"], rows,
                 note=note)


def _binding(s) -> Table:
    opt = s["optimum"]
    rows = [[c, _num(opt["margins"].get(c), ".3g")] for c in opt["binding"]]
    v = s.get("verified") or {}
    note = ("The checks that fail one tolerance step (or catalogue entry) beyond the optimum "
            "where the objective would improve; margin: relative to the limit. ")
    if v:
        note += ("The sized spec passes every error check" if v["passed"] else
                 "The sized spec FAILS: " + ", ".join(v["failed"])) + \
            f" (stages: {v['stages']})."
    return Table("Binding checks", ["check", "margin at the optimum"], rows, note=note)


def _results(s) -> Table:
    opt = s["optimum"]
    return Table("Results at the optimum", ["result", "value"],
                 [[k, _num(x)] for k, x in opt["results"].items()])


def _pareto(s) -> Table:
    names = [v["name"] for v in s["variables"]]
    keys = [o["result"] for o in s["objectives"]]
    rows = []
    for p in s["pareto_set"]:
        vals = {**p["inputs"], **p["results"]}
        rows.append([_num(vals.get(n)) for n in names] + [_num(vals.get(k)) for k in keys])
    return Table(f"Pareto set ({len(rows)} designs)", names + keys, rows,
                 note=f"Method: {s['method']}; {s['evaluations']} designs evaluated.")


def tables(res) -> list[Table]:
    s = res.summary
    out = [_variables(s)]
    if s.get("optimum"):
        out += [_binding(s), _results(s)]
    elif "pareto_set" in s:
        out.append(_pareto(s))
    else:
        out.append(Table("No feasible design", ["", ""], [["", "every design evaluated fails "
                                                          "an error check"]]))
    return out


def _draw(fig, res) -> None:
    s = res.summary
    pts = res.columns["evaluated"]
    ax = fig.add_subplot(111)
    if len(s["objectives"]) == 2:
        f = np.array([p[2] for p in pts], dtype=float)
        ok = np.array([p[1] for p in pts], dtype=bool)
        sense = [1 if o["sense"] == "minimize" else -1 for o in s["objectives"]]
        ax.scatter(sense[0] * f[~ok, 0], sense[1] * f[~ok, 1], s=10, marker="x", c="0.6",
                   label="fails a check")
        ax.scatter(sense[0] * f[ok, 0], sense[1] * f[ok, 1], s=12, c="#2ca02c", label="passes")
        front = np.array([[p["results"].get(o["result"], np.nan) for o in s["objectives"]]
                          for p in s.get("pareto_set", [])])
        if len(front):
            ax.plot(front[:, 0], front[:, 1], "o-", c="#d62728", label="Pareto set")
        ax.set_xlabel(f"{s['objectives'][0]['result']} ({s['objectives'][0]['sense']})")
        ax.set_ylabel(f"{s['objectives'][1]['result']} ({s['objectives'][1]['sense']})")
    else:
        _draw_one(ax, s, pts)
    ax.legend(fontsize=8)
    ax.set_title("Every design the optimizer evaluated")


def _draw_one(ax, s, pts) -> None:
    from ...units import to_unit

    v = s["variables"][0]
    sense = 1 if s["objectives"][0]["sense"] == "minimize" else -1
    x = np.array([p[0][0] for p in pts], dtype=float)
    x = x if v["unit"] == "-" else to_unit(x, v["unit"])
    f = sense * np.array([p[2][0] for p in pts], dtype=float)
    ok = np.array([p[1] for p in pts], dtype=bool)
    ax.scatter(x[~ok], f[~ok], s=14, marker="x", c="0.5", label="fails a check")
    ax.scatter(x[ok], f[ok], s=14, c="#2ca02c", label="passes")
    opt = s.get("optimum")
    if opt:
        ax.scatter([opt["inputs"][v["name"]]], [opt["objective"][0]], s=80,
                   facecolors="none", edgecolors="#d62728", lw=2, label="optimum", zorder=4)
    ax.set_xlabel(v["name"] + (f" [{pretty(v['unit'])}]" if v["unit"] != "-" else "")
                  + (f" (first of {len(s['variables'])})" if len(s["variables"]) > 1 else ""))
    ax.set_ylabel(f"{s['objectives'][0]['result']}")


def plots(res) -> list[Plot]:
    if not res.columns.get("evaluated"):
        return []
    return [Plot("Designs the optimizer evaluated", "size_designs", lambda fig: _draw(fig, res))]


register(SizeResult, tables=tables, plots=plots)
