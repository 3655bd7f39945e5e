"""``--format json``: one document per spec (several specs: ``{"runs": [...], "exit_code"}``)."""
from __future__ import annotations

NAME = "json"
ORDER = 1
HELP = "JSON document(s)"
SPEC_ERRORS_ON_STDERR = True


def write(outcomes, strict: bool, out) -> None:
    import json

    from .. import jsonout

    runs = [o for o in outcomes if o.run is not None]
    if len(outcomes) == 1:
        if runs:
            out.write(jsonout.render(runs[0].run, strict))
        return
    docs = [jsonout.document(o.run, strict) if o.run is not None else
            {"spec": {"path": o.path}, "errors": [str(e) for e in o.errors]}
            for o in outcomes]
    for d, o in zip(docs, outcomes):
        d["exit_code"] = o.code
    out.write(json.dumps({"runs": docs, "exit_code": max(o.code for o in outcomes)},
                         indent=2, ensure_ascii=False, allow_nan=False) + "\n")
