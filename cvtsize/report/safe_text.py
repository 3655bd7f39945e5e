"""Output that every terminal, pipe and CI agent can take (issue 24 item 1).

cvtsize writes κ, ω, ≥, … and box-drawing lines. A stream whose encoding cannot hold them
(``PYTHONIOENCODING=cp1252`` on a Windows agent, ``ascii`` in a bare container) must never
end a run with UnicodeEncodeError:

* JSON and JUnit are written ASCII-safe and lossless when the stream cannot take the text:
  every non-ASCII character as a JSON ``\\uXXXX`` escape or an XML character reference
  ``&#NNNN;`` — the document a parser reads is the same, character for character
  (``json_ascii``, ``xml_ascii``; JSON and XML allow non-ASCII characters only inside
  strings, text and attribute values, where both forms mean the same character).
* Everything else — the terminal text, markdown, GitHub workflow commands, stderr — goes
  through the error handler ``cvtsize-ascii`` (``install(stream)``): what the stream's
  encoding cannot hold is written in a plain spelling (``κ`` → ``kappa``, ``≥`` → ``>=``,
  ``…`` → ``...``; ``transliterate``), never dropped silently and never an exception.

A UTF-8 stream gets every character as it is: nothing changes where nothing needs to.

Functions
---------
install(stream)            the stream's encoding errors handled by ``cvtsize-ascii``
encodable(text, stream)    whether ``stream``'s encoding can write ``text``
transliterate(text)        ``text`` in ASCII (the handler's spelling of each character)
json_ascii(text), xml_ascii(text)   lossless ASCII forms of a JSON / XML document
for_stream(text, stream, escape)    ``text``, or ``escape(text)`` when the stream cannot take it
"""
from __future__ import annotations

import codecs
import unicodedata

HANDLER = "cvtsize-ascii"

#: plain spellings of the characters cvtsize's messages, tables and figures use
SPELLING = {
    "≥": ">=", "≤": "<=", "≠": "!=", "≈": "~", "→": "->", "←": "<-", "↑": "^", "↓": "v",
    "⇒": "=>", "⟺": "<=>", "…": "...", "–": "-", "—": "-", "−": "-", "·": "*", "×": "x",
    "÷": "/", "±": "+/-", "°": " deg", "²": "^2", "³": "^3", "¹": "^1", "⁴": "^4", "⁶": "^6",
    "⁷": "^7", "⁻": "^-", "⁺": "^+", "₀": "0", "ᵀ": "^T", "ᴴ": "^H", "µ": "u", "∞": "inf",
    "∂": "d", "∫": "int", "∈": " in ", "∩": " and ", "∝": " ~ ", "∠": "angle ", "§": "S",
    "✓": "ok", "✗": "X", "ı": "i", "ϕ": "phi",
    # box drawing (rich draws ASCII boxes itself when the encoding is not UTF; this is the
    # fallback for an encoding that has some of them)
    "─": "-", "━": "-", "│": "|", "┃": "|", "┏": "+", "┓": "+", "┗": "+", "┛": "+",
    "┡": "+", "┩": "+", "╇": "+", "┳": "+", "┻": "+", "┼": "+", "╋": "+", "└": "+",
    "┘": "+", "┌": "+", "┐": "+", "├": "+", "┤": "+", "┬": "+", "┴": "+", "═": "=",
}


def _spell(ch: str) -> str:
    """One character in ASCII: the table, a Greek letter by its name (κ → kappa), a letter
    without its accent (ğ → g, ṙ → r), else '?'."""
    if ch in SPELLING:
        return SPELLING[ch]
    name = unicodedata.name(ch, "")
    if name.startswith("GREEK "):
        word = name.split()[-1].lower()
        return word.capitalize() if " CAPITAL " in name else word
    base = "".join(c for c in unicodedata.normalize("NFKD", ch) if ord(c) < 128)
    if base:
        return base
    if unicodedata.combining(ch):
        return ""                     # a lone combining dot (r + ̇): the letter stays
    return "?"


def transliterate(text: str) -> str:
    """``text`` with every non-ASCII character in its plain spelling."""
    return "".join(c if ord(c) < 128 else _spell(c) for c in text)


def _handler(exc):
    if not isinstance(exc, UnicodeEncodeError):
        raise exc
    return transliterate(exc.object[exc.start:exc.end]), exc.end


codecs.register_error(HANDLER, _handler)


def install(stream) -> None:
    """Let ``stream`` write what its encoding cannot hold in plain spelling (a text stream
    that cannot be reconfigured — a test runner's — is left as it is)."""
    reconfigure = getattr(stream, "reconfigure", None)
    if reconfigure is None:
        return
    try:
        reconfigure(errors=HANDLER)
    except (ValueError, OSError, TypeError, AttributeError):
        pass


def _encoding(stream) -> str:
    return getattr(stream, "encoding", None) or "utf-8"


def encodable(text: str, stream) -> bool:
    try:
        text.encode(_encoding(stream))
    except UnicodeEncodeError:
        return False
    except LookupError:
        return text.isascii()
    return True


def json_ascii(text: str) -> str:
    r"""A JSON document in ASCII: each non-ASCII character as ``\uXXXX`` (a UTF-16 pair above
    U+FFFF), as ``json.dumps(ensure_ascii=True)`` writes it."""
    out = []
    for c in text:
        o = ord(c)
        if o < 128:
            out.append(c)
        elif o > 0xFFFF:
            o -= 0x10000
            out.append(f"\\u{0xD800 | (o >> 10):04x}\\u{0xDC00 | (o & 0x3FF):04x}")
        else:
            out.append(f"\\u{o:04x}")
    return "".join(out)


def xml_ascii(text: str) -> str:
    """An XML document in ASCII: each non-ASCII character as a character reference."""
    return "".join(c if ord(c) < 128 else f"&#{ord(c)};" for c in text)


def for_stream(text: str, stream, escape) -> str:
    """``text`` as it is when ``stream`` can write it, else ``escape(text)``."""
    return text if encodable(text, stream) else escape(text)
