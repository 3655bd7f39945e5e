"""Which evaluator runs a chunk of designs, and the rows it gives.

A static study runs on the vectorized engine ``study/batch.py`` when it is installed (one
call for the whole chunk: numpy arrays over the designs); otherwise, and for ``stages:
all``, on the per-design evaluator ``study/evaluate.py``.  Both return an Evaluation of the
same shape (evaluate.py's docstring), which ``rows`` turns into one row per design.

overrides(fields_by_var, X)   → {spec path: SI column} (a linked variable sets every path)
evaluate_chunk(base, paths, X, stages) → Evaluation
engine_name(stages)           "batch" | "per-design"
rows(ev, chunk)               → [row dict] (rows.py's columns)
"""
from __future__ import annotations

import numpy as np


def _batch():
    """study/batch.py's evaluate, or None when it is not there."""
    try:
        from .batch import evaluate
    except ImportError:
        return None
    return evaluate


def engine_name(stages: str) -> str:
    return "batch" if stages == "static" and _batch() is not None else "per-design"


def overrides(var_paths, X) -> dict:
    """{spec path: column of X} for variables given as lists of paths (linked: several)."""
    out = {}
    for j, ps in enumerate(var_paths):
        for p in ps:
            out[p] = np.asarray(X[:, j], dtype=float)
    return out


def evaluate_chunk(base, var_paths, X, stages: str = "static"):
    """The Evaluation of the designs ``X`` ([n, d] SI, columns as ``var_paths``)."""
    over = overrides(var_paths, X)
    batch = _batch() if stages == "static" else None
    if batch is not None and over:
        return as_evaluation(batch(base, over, stages="static"), len(X))
    from .evaluate import evaluate, evaluate_design, stack

    if over:
        return evaluate(base, over, stages)
    return stack([evaluate_design(base, [], [], stages) for _ in range(len(X))], stages)


def as_evaluation(res, n: int):
    """The batch engine's result as an evaluate.Evaluation (the same object when it is one)."""
    from .evaluate import CheckArrays, Evaluation

    if isinstance(res, Evaluation):
        return res

    def get(obj, name, default=None):
        return obj.get(name, default) if isinstance(obj, dict) else getattr(obj, name, default)

    checks = {}
    for cid, c in (get(res, "checks") or {}).items():
        value = np.asarray(get(c, "value"), dtype=float)
        checks[cid] = CheckArrays(
            cid, get(c, "stage", cid.split(".")[0]), get(c, "severity", "error"),
            get(c, "unit", "-"), get(c, "spec_path", ""), value,
            np.asarray(get(c, "limit"), dtype=float), np.asarray(get(c, "passed"), dtype=bool),
            np.asarray(get(c, "waived", np.zeros(n, bool)), dtype=bool),
            np.asarray(get(c, "present", np.ones(n, bool)), dtype=bool))
    valid = np.asarray(get(res, "valid", np.ones(n, bool)), dtype=bool)
    return Evaluation(n, checks, dict(get(res, "results") or {}), dict(get(res, "units") or {}),
                      valid, list(get(res, "invalid") or [None] * n),
                      list(get(res, "errors") or [None] * n))
