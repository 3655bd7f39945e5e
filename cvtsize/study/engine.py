"""Which evaluator runs a chunk of designs, and the rows it gives.

A static study runs on the vectorized engine ``study/batch.py`` when it is installed (one
call for the whole chunk: numpy arrays over the designs); otherwise, and for ``stages:
all``, on the per-design evaluator ``study/evaluate.py``.  Both return an Evaluation of the
same shape (evaluate.py's docstring), which ``rows`` turns into one row per design.

overrides(fields_by_var, X)   → {spec path: SI column} (a linked variable sets every path)
evaluate_chunk(base, paths, X, stages) → Evaluation
engine_name(stages)           "batch" | "per-design"
rows.from_evaluation(ev, …)   → the chunk's rows, column by column (rows.py, block.py)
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
        from .batch import BatchError

        try:
            return as_evaluation(batch(base, over, stages="static"), len(X))
        except BatchError:     # a path the engine cannot vary (a control rule's): per design
            pass
    from .evaluate import evaluate, evaluate_design, stack

    if over:
        return evaluate(base, over, stages)
    return stack([evaluate_design(base, [], [], stages) for _ in range(len(X))], stages)


#: invalid designs whose messages are asked of the loader (each ~40 ms: one validation of the
#: design); beyond, a row names the rule's path and says how to get the message
INVALID_MESSAGES = 200


def as_evaluation(res, n: int):
    """The batch engine's BatchResult as an evaluate.Evaluation (the same object when it is
    one): its check columns, the study's headline results (headline.from_batch) and, for
    the designs the spec's rules refuse, the loader's path and first message."""
    from .evaluate import Evaluation
    from .headline import from_batch

    if isinstance(res, Evaluation):
        return res
    results, units = from_batch(res)
    return Evaluation(n, dict(res.checks), results, units, np.asarray(res.valid, bool),
                      _invalid(res, n), [None] * n)


def _invalid(res, n: int) -> list:
    """(path, message) per refused design (None: valid): the loader's own first error for the
    first INVALID_MESSAGES of them, the rule's path alone for the rest."""
    out, asked = [None] * n, 0
    for i in np.flatnonzero(~np.asarray(res.valid, bool)):
        if asked < INVALID_MESSAGES:
            errs = res.errors(int(i))
            asked += 1
            if errs:
                out[i] = errs[0]
                continue
        out[i] = (str(res.invalid_path[i]), "breaks a spec rule here (the message: `cvtsize "
                  "check` on this design)")
    return out
