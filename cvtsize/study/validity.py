"""Which designs of a batch break a spec rule: what the loader refuses, decided for all designs
at once.

* Field ranges — the physically possible range of every varied value (fields.Bounds, what the
  field's validator enforces), element-wise.  A design with such an error is refused by the
  loader before the cross-field rules run: so here.
* Cross-field rules — spec/consistency.py's rules of the layout run once on the spec with the
  varied values as arrays; each problem holds the designs it holds for (consistency.flag).  A
  rule that reads no varied value is the base's: it holds for none.

The loader lists a design's errors by line (SpecErrors): the *first* path of a refused design
is the problem with the smallest (line, path) among those that hold for it, here as for the
loader.  Messages are the loader's own, for one design on demand (``errors``): they need the
design's values written out, which is work per design.

Functions
---------
refused(loaded, varied, arrays) → (invalid[N], first path[N]) (BatchError: a rule that cannot
                                  take arrays)
errors(loaded, varied, values) → [(path, message)] of one design, as load_spec reports them
"""
from __future__ import annotations

import copy

import numpy as np

from . import batch_paths as P


class BatchError(ValueError):
    """A batch the engine cannot run as asked (a path it cannot vary, a rule that is not
    element-wise over it)."""


def refused(loaded, varied, arrays):
    """(invalid [N] bool, first path [N] object: "" where valid) of the designs ``arrays``
    ({Varied: (N, 1) SI}) on the base ``loaded`` spec."""
    from ..spec.consistency import consistency
    from ..spec.loader import dotted

    n = next(iter(arrays.values())).shape[0]
    field = [(v.path, ~np.asarray(v.bounds.holds(x)).reshape(-1)) for v, x in arrays.items()]
    field_bad = np.logical_or.reduce([m for _, m in field]) if field else np.zeros(n, bool)
    spec = P.apply(loaded.spec, {v.path: x for v, x in arrays.items()})
    try:
        with np.errstate(all="ignore"):
            problems = consistency(spec)
    except (TypeError, ValueError) as exc:     # a rule that is not element-wise
        raise BatchError(f"{', '.join(v.text for v in varied)}: a spec rule cannot judge these "
                         f"over a batch ({type(exc).__name__}: {exc}); vary them one design at "
                         "a time") from None
    rules = [(tuple(p), np.ones(n, bool) if isinstance(m, str) else np.asarray(m, bool) & ~field_bad)
             for p, m in problems]
    first = np.full(n, "", dtype=object)
    for group in (field, rules):
        for path, mask in sorted(group, key=lambda pm: (loaded.line(pm[0]), dotted(pm[0]))):
            take = mask & (first == "")
            first[take] = dotted(path)
    return field_bad | np.logical_or.reduce([m for _, m in rules] or [np.zeros(n, bool)]), first


def design_data(loaded, varied, values):
    """The base spec's YAML data with one design's ``values`` ({Varied: SI float}) written in
    SI (as a user edits the file); keys the file leaves out are added."""
    data = copy.deepcopy(loaded.data)
    for v, x in values.items():
        node, base = data, loaded.spec
        for key, nxt in zip(v.path, v.path[1:] + (None,)):
            base = base[key] if isinstance(key, int) else getattr(base, key)
            if nxt is None:
                node[key] = P.si_text(x, v.kind)
            elif isinstance(node, dict) and key not in node:
                node[key] = ([P.si_text(b, v.kind) for b in base] if isinstance(nxt, int)
                             and not hasattr(base[0], "model_fields") else
                             [{} for _ in base] if isinstance(nxt, int) else {})
                node = node[key]
            else:
                node = node[key]
    return data


def errors(loaded, varied, values) -> list[tuple[str, str]]:
    """(path, message) of every error the loader reports for one design (``values``:
    {Varied: SI float}), in its order; [] if it loads."""
    from ..spec import SpecErrors, validate_data

    try:
        validate_data(design_data(loaded, varied, values), loaded.lines, loaded.path)
    except SpecErrors as exc:
        return [(e.path, e.message) for e in exc.errors]
    return []
