"""``--format json``: every command's document in the one JSON envelope (report.document).

check: one spec's document, or for several ``{"runs": [...], "exit_code"}``; each run carries
its own ``exit_code`` and ``errors`` (``[{file, line, path, message}]``), and a spec that
could not be read is a document too (its errors also on stderr).  simulate, identify, diff:
the command's payload.  Then the envelope: ``strict``, ``errors``, ``exit_code`` (the
process's), ``command``, ``version``."""
from __future__ import annotations

NAME = "json"
ORDER = 1
HELP = "JSON document(s)"
SPEC_ERRORS_ON_STDERR = True


def _run_doc(o, strict):
    from .. import jsonout
    from ..document import error_record

    if o.run is not None:
        d = jsonout.document(o.run, strict)
    else:
        d = {"spec": {"path": str(o.path)}, "passed": False, "strict": strict, "checks": [],
             "results": {}}
    d["errors"] = [error_record(e) for e in o.errors]
    d["exit_code"] = o.code
    return d


def _dump(doc, out) -> None:
    """The one place JSON is written: ASCII escapes (the same document) where the stream's
    encoding cannot hold the text (report/safe_text.py)."""
    from ..jsonout import dumps
    from ..safe_text import for_stream, json_ascii

    out.write(for_stream(dumps(doc), out, json_ascii))


def write_outcomes(doc, opts, out) -> None:
    from ..document import envelope

    runs = [_run_doc(o, doc.strict) for o in doc.body]
    payload = runs[0] if len(runs) == 1 else {"runs": runs, "exit_code": doc.exit_code}
    _dump(envelope(doc, payload), out)


def write_tables(doc, opts, out) -> None:
    from ..document import envelope

    _dump(envelope(doc, doc.payload or {}), out)


RENDERS = {"outcomes": write_outcomes, "tables": write_tables}
