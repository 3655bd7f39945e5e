"""``--format json``: one document per spec (several specs: ``{"runs": [...], "exit_code"}``).

Every document carries ``exit_code``; a spec that could not be read is a document too, with
``errors``: ``[{file, line, path, message}]`` (also printed on stderr)."""
from __future__ import annotations

NAME = "json"
ORDER = 1
HELP = "JSON document(s)"
SPEC_ERRORS_ON_STDERR = True


def _doc(o, strict):
    from .. import jsonout

    if o.run is not None:
        d = jsonout.document(o.run, strict)
    else:
        d = {"spec": {"path": str(o.path)}, "passed": False, "strict": strict, "checks": [],
             "results": {}}
    d["errors"] = [{"file": e.file, "line": e.line or None, "path": e.path, "message": e.message}
                   for e in o.errors]
    d["exit_code"] = o.code
    return d


def write(outcomes, opts, out) -> None:
    import json

    docs = [_doc(o, opts.strict) for o in outcomes]
    doc = docs[0] if len(docs) == 1 else {"runs": docs,
                                          "exit_code": max(o.code for o in outcomes)}
    out.write(json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
