"""Golden files (tests/golden/*.json): a curated subset of `cvtsize check SPEC -f json` that a
reviewer reads, compared by the tool's own `cvtsize diff GOLDEN SPEC`.

A golden holds the spec's exit code, every check (id, status, value, limit, unit — not its
message, whose wording is not a result) and the headline results: every number of each stage's
result and of its records, where a record is an entry of a list of at most ``LIST_MAX`` (a
load case, a band, a valve, a loop). Longer lists are per grid point (the control stage's 60
linearizations, the 48 shift points) and number arrays are per grid value: both are left out,
as are text fields. ``null`` is an undefined value and is kept. One check or record per line,
so that a change of behaviour is a diff of a few lines.

Regenerate after a deliberate change of results, in a commit of its own that says why:

    python -m pytest tests/test_golden.py --update-goldens
    # or, for one spec:
    cvtsize check specs/cs-pto.yaml -f json | python tests/goldens.py > tests/golden/cs-pto.json
"""
from __future__ import annotations

import json
import sys

LIST_MAX = 12          # a list of more records is per grid point: left out of a golden
CHECK_FIELDS = ("id", "status", "value", "limit", "unit")
LABELS = ("band", "label", "name", "side")   # kept in a record: the diff names it by them
REGENERATE = "python -m pytest tests/test_golden.py --update-goldens (tests/goldens.py)"


def _number(v) -> bool:
    return v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))


def _headline(obj: dict) -> dict:
    out = {}
    for k, v in obj.items():
        if k in LABELS and isinstance(v, str):
            out[k] = v
        elif _number(v):
            out[k] = v
        elif isinstance(v, dict):
            sub = _headline(v)
            if sub:
                out[k] = sub
        elif (isinstance(v, list) and v and len(v) <= LIST_MAX
              and all(isinstance(x, dict) for x in v)):
            out[k] = [_headline(x) for x in v]
    return out


def reduce(doc: dict) -> dict:
    """The golden of one `check -f json` document."""
    return {
        "golden": REGENERATE,
        "spec": {k: doc["spec"][k] for k in ("path", "name") if k in doc["spec"]},
        "exit_code": doc["exit_code"],
        "checks": [{k: c[k] for k in CHECK_FIELDS} for c in doc["checks"]],
        "results": {stage: _headline(r) for stage, r in doc["results"].items()},
    }


def _flat(v) -> bool:
    """A dict or list of scalars only: written on one line."""
    items = v.values() if isinstance(v, dict) else v
    return all(not isinstance(x, (dict, list)) for x in items)


def _dump(v, indent: int) -> str:
    one = json.dumps(v, ensure_ascii=False, allow_nan=False)
    if not isinstance(v, (dict, list)) or _flat(v) or not v:
        return one
    pad, inner = " " * indent, " " * (indent + 2)
    if isinstance(v, dict):
        body = [f"{inner}{json.dumps(k, ensure_ascii=False)}: {_dump(x, indent + 2)}"
                for k, x in v.items()]
        return "{\n" + ",\n".join(body) + f"\n{pad}}}"
    return "[\n" + ",\n".join(f"{inner}{_dump(x, indent + 2)}" for x in v) + f"\n{pad}]"


def dumps(golden: dict) -> str:
    """JSON, one check or record per line; byte-stable."""
    return _dump(golden, 0) + "\n"


if __name__ == "__main__":
    sys.stdout.write(dumps(reduce(json.load(sys.stdin))))
