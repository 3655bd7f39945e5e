"""The command line's parser (cli/parse.py) against click's, the independent route: every
command's parameters, as cli/params.py reads them from its signature, declared again as a
click command (click.Option / click.Argument, the types, ranges, choices, repeats and
callbacks), then random argument lists parsed by both.  Both must accept or both refuse, and
an accepted list must give the same values.  Plus the messages and the help that a user
reads."""
from __future__ import annotations

from pathlib import Path

import click
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cvtsize.cli import COMMANDS, run
from cvtsize.cli.params import BadParameter, params_of
from cvtsize.cli.parse import Help, Usage, parse


def _click_type(p):
    if p.choices:
        return click.Choice(list(p.choices))
    if p.item is int:
        return click.IntRange(min=p.decl.min) if p.decl.min is not None else click.INT
    return {float: click.FLOAT, Path: click.Path(path_type=Path)}.get(p.item, click.STRING)


def _callback(p):
    if p.decl.callback is None:
        return None

    def call(ctx, param, value):
        try:
            return p.decl.callback(value)
        except BadParameter as exc:
            raise click.BadParameter(str(exc)) from None
    return call


def _click_param(p):
    d = p.decl
    if d.kind == "argument":
        extra = {} if d.default in (None, ...) else {"default": d.default}
        return click.Argument([p.name], nargs=-1 if p.multiple else 1, type=_click_type(p),
                              required=p.required, **extra)
    decls = list(d.decls) + [p.name]
    if p.arity == 0:
        return click.Option(decls, is_flag=True, type=click.BOOL, default=d.default)
    default = getattr(d.default, "value", d.default)
    extra = {} if d.default is ... else {"default": default}
    return click.Option(decls, type=_click_type(p), nargs=p.arity, multiple=p.multiple,
                        required=p.required, callback=_callback(p), **extra)


def _by_click(params, words):
    """(click's values, None) or (None, click's usage error)."""
    cmd = click.Command("x", params=[_click_param(p) for p in params],
                        callback=lambda **kw: kw, add_help_option=False)
    try:
        return cmd.main(args=list(words), standalone_mode=False), None
    except click.UsageError as exc:
        return None, exc.format_message()


def _ours(params, words):
    try:
        return parse(params, words), None
    except Usage as exc:
        return None, str(exc)


def _which(message):
    """What an error is about, in either parser's wording (click 8.5 words some messages
    otherwise than the click typer carried): its kind and the word or parameter it names."""
    import re

    if message is None:
        return None
    for kind, pattern in (("no such", r"No such option:? '?([^\s'.]+)"),
                          ("invalid", r"Invalid value for ('[^']+'(?: / '[^']+')?)"),
                          ("missing", r"Missing (option '[^']+'|argument)"),
                          ("option", r"Option '([^']+)' (?:requires|does not)"),
                          ("extra", r"Got unexpected extra (argument)")):
        m = re.match(pattern, message)
        if m:
            return kind, m.group(1)
    return "?", message


def _same(p, ours, theirs) -> bool:
    """One value from each parser: click gives repeats as a tuple, a choice as its string,
    a flag pair not given as False."""
    if p.choices:
        ours = [o.value for o in ours] if isinstance(ours, list) else getattr(ours, "value", ours)
    if isinstance(theirs, tuple) and p.multiple:
        theirs = list(theirs) if theirs else (None if p.decl.kind == "argument" and
                                              p.decl.default is None else [])
        if p.decl.kind == "option" and not theirs:
            theirs = list(p.decl.default) if p.decl.default is not ... else []
    if p.arity == 0 and p.decl.default is None and theirs is False and ours is None:
        return True
    return ours == theirs


def _phrases(params) -> list:
    """What a user types, a phrase at a time: every option name and secondary, alone, with
    one value or two, or joined to a value; values good and bad; positional words; ``--``."""
    values = ["1", "0", "-1", "2.5", "x", "json", "text", "auto", "never", "pink", "pto",
              "new-failures", "a.yaml", "-q", "--"]
    phrases = [(w,) for w in ["--", "-", "", "a.yaml", "b.yaml", "-1", "x", "--bogus", "-Z"]]
    for p in params:
        for o in p.opts + p.secondary:
            phrases.append((o,))
            if p.arity == 0:
                phrases.append((f"{o}=1",) if o.startswith("--") else (o + "Z",))
                continue
            phrases += [(o, v) for v in values] + [(o, v, w) for v in values[:4] for w in values[3:7]]
            phrases.append((f"{o}=json",) if o.startswith("--") else (o + "json",))
    shorts = [o[1] for p in params for o in p.opts + p.secondary if len(o) == 2]
    phrases += [("-" + a + b,) for a in shorts for b in shorts]
    return phrases


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c.__name__)
@settings(max_examples=100, deadline=None, derandomize=True)
@given(data=st.data())
def test_the_parser_reads_what_click_reads(command, data):
    """Random argument lists over each command's own words: the same refusals, each about
    the same word or parameter (click's order: the options as given, what is missing, the
    words left over), and the same values (click 8 parses them as the command line did under
    typer)."""
    params = params_of(command)
    phrases = data.draw(st.lists(st.sampled_from(_phrases(params)), max_size=6))
    words = [w for phrase in phrases for w in phrase]
    (ours, our_error), (theirs, their_error) = _ours(params, words), _by_click(params, words)
    assert _which(our_error) == _which(their_error), (words, our_error, their_error)
    if ours is not None:
        for p in params:
            assert _same(p, ours[p.name], theirs[p.name]), (words, p.name, ours[p.name],
                                                            theirs[p.name])


@pytest.mark.parametrize("name, words", [
    ("check", ["a.yaml", "--ignore", "x.*", "b.yaml", "--ignore=y", "-qj2", "--no-strict"]),
    ("check", ["-fjson", "--strict", "--no-strict", "--color", "never", "--", "-q"]),
    ("excite", ["-o", "e.csv", "--input", "u", "--input", "v", "--band", "2", "50",
                "--no-orthogonal", "--range", "-1", "1"]),
    ("identify", ["d.csv", "--input", "u", "--output", "y1", "--output", "y2",
                  "--slip-lines", "3", "9", "--period", "-2.5"]),
    ("diff", ["a.yaml", "b.yaml", "--fail-on", "new-failures", "--rel-tol", "1e-3"]),
    ("init", ["--layout", "scvt"]),
    ("excite", ["-o", "e.csv", "--band=1", "2", "--range=-1", "1"]),   # an attached first value
    ("identify", ["d.csv", "--input=u", "--output", "y", "--slip-lines=3", "4"]),
    ("sweep", ["s.yaml", "--max-rows", "0", "--workers", "3", "--resume"]),
])
def test_repeats_pairs_and_flags_are_read_as_click_reads_them(name, words):
    params = params_of(next(c for c in COMMANDS if c.__name__ == name))
    (ours, error), (theirs, their_error) = _ours(params, words), _by_click(params, words)
    assert error is None and their_error is None, (error, their_error)
    for p in params:
        assert _same(p, ours[p.name], theirs[p.name]), (p.name, ours[p.name], theirs[p.name])


def test_help_anywhere_but_as_a_value_shows_the_help():
    params = params_of(COMMANDS[0])
    for words in (["-h"], ["a.yaml", "--help", "-q"], ["-q", "-h"], ["-qh"], ["-hv"]):
        with pytest.raises(Help):
            parse(params, words)
    assert parse(params, ["-o", "-h"])["output"] == Path("-h")          # a value: not help
    assert parse(params, ["--", "-h"])["specs"] == ["-h"]               # after --: a word
    with pytest.raises(Usage, match="No such option: --bogus"):         # wrong before -h
        parse(params, ["--bogus", "-h"])


@pytest.mark.parametrize("argv, message", [
    (["check", "-j", "0", "x"], "Error: Invalid value for '--jobs' / '-j': 0 is not in the range x>=1."),
    (["check", "--color", "pink", "x"], "Error: Invalid value for '--color': 'pink' is not one of "
                                        "'auto', 'always', 'never'."),
    (["check", "-f", "nope", "x"], "Error: Invalid value for '--format' / '-f': 'nope' is not one "
                                   "of 'text', 'json', 'markdown', 'junit', 'github'."),
    (["check", "--form", "json"], "Error: No such option: --form (Possible options: --color, "
                                  "--format)"),
    (["report"], "Error: Missing argument 'SPEC...'."),
    (["excite", "-o", "e.csv", "--band", "1"], "Error: Option '--band' requires 2 arguments."),
    (["identify", "d.csv", "--input", "u"], "Error: Missing option '--output'."),
    (["diff", "a", "b", "c"], "Error: Got unexpected extra argument (c)"),
    (["check", "--quiet=1"], "Error: Option '--quiet' does not take a value."),
    (["check", "--help=1"], "Error: Option '--help' does not take a value."),
    (["chek"], "Error: No such command 'chek'. Did you mean 'check', 'schema'?"),
    # click's order: the options as given, then what is missing, then the words left over
    (["check", "-j", "0", "--color", "pink", "x"], "Error: Invalid value for '--jobs' / '-j': "
                                                   "0 is not in the range x>=1."),
    (["check", "--color", "pink", "-j", "0", "x"], "Error: Invalid value for '--color': 'pink' "
                                                   "is not one of 'auto', 'always', 'never'."),
    (["report", "-j", "0"], "Error: Invalid value for '--jobs' / '-j': 0 is not in the range "
                            "x>=1."),
    (["excite", "x"], "Error: Missing option '--output' / '-o'."),
    (["init", "a", "b", "--layout", "pink"], "Error: Invalid value for '--layout': 'pink' is "
                                             "not one of 'pto', 'scvt'."),
    (["diff", "a", "b", "c", "d"], "Error: Got unexpected extra arguments (c d)"),
    # the words typed are shown, their control characters escaped
    (["check", "--form\x1b[31m"], "Error: No such option: --form\\x1b[31m (Possible options: "
                                   "--format)"),
    (["--vers"], "Error: No such option: --vers (Possible options: --version)"),
    (["--version=1"], "Error: Option '--version' does not take a value."),
    (["--version", "--bogus"], "Error: No such option: --bogus"),
    (["-hv"], "Error: No such option: -v"),
    (["--"], "Error: Missing command."),
])
def test_a_usage_error_names_the_word_and_exits_2(argv, message, capsys):
    assert run(argv, "cvtsize") == 2
    err = capsys.readouterr().err
    group = argv[0] == "chek" or argv[0].startswith("-")
    name = "cvtsize" if group else f"cvtsize {argv[0]}"
    assert err.startswith(f"Usage: {name} ") and f"Try '{name} -h' for help." in err
    assert err.rstrip().endswith(message), err


def test_the_help_lists_every_option_with_its_metavar_default_and_range(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "100")
    for command in COMMANDS:
        assert run([command.__name__, "-h"], "cvtsize") == 0
        text = capsys.readouterr().out
        assert text.startswith(f"Usage: cvtsize {command.__name__} [OPTIONS]")
        assert all(len(line) <= 98 for line in text.splitlines()), command.__name__
        flat = " ".join(text.split())
        for p in params_of(command):
            for o in p.opts + p.secondary:
                assert o in text, (command.__name__, o)
            if p.decl.min is not None:
                assert f"[x>={p.decl.min}]" in flat, (command.__name__, p.name)
    run(["excite", "-h"], "cvtsize")
    flat = " ".join(capsys.readouterr().out.split())
    assert "--band LO HI Excited band [Hz]. [default: 1.0, 100.0]" in flat
    assert "--orthogonal / --no-orthogonal" in flat and "[default: orthogonal]" in flat
    assert "-o, --output FILE Excitation CSV to write" in flat and "[required]" in flat


def test_a_group_option_ends_at_the_command_and_dash_dash_before_it_is_skipped(capsys):
    assert run(["--", "check", "-h"], "cvtsize") == 0
    assert capsys.readouterr().out.startswith("Usage: cvtsize check ")
    assert run(["check", "--version"], "cvtsize") == 2      # the command's, not the group's
    assert "No such option: --version" in capsys.readouterr().err


def test_ctrl_c_is_exit_130_without_a_traceback(monkeypatch, capsys):
    def schema():   # the command's name, interrupted
        raise KeyboardInterrupt

    monkeypatch.setattr("cvtsize.cli.COMMANDS", (schema,))
    assert run(["schema"], "cvtsize") == 130
    assert "Traceback" not in capsys.readouterr().err


def test_a_check_worker_interrupted_ends_without_its_traceback():
    """Ctrl-C reaches every process of a `check -j N` (the terminal signals the process
    group): a worker set up as cli/runs.py sets them up (``_quiet``) ends on it, waiting for
    work or not, and prints no traceback."""
    import subprocess
    import sys

    code = ("import multiprocessing as mp, os, signal\n"
            "from cvtsize.cli.runs import _quiet\n"
            "def idle(conn):\n    _quiet()\n    conn.send('ready')\n    conn.recv()\n"
            "ctx = mp.get_context('fork')\n"
            "here, there = ctx.Pipe()\n"
            "p = ctx.Process(target=idle, args=(there,))\n"
            "p.start()\n"
            "assert here.recv() == 'ready'\n"
            "os.kill(p.pid, signal.SIGINT)\n"
            "p.join(30)\n"
            "print('ended' if p.exitcode is not None else 'alive')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.stdout.strip() == "ended" and "Traceback" not in r.stderr, r.stdout + r.stderr


@pytest.mark.parametrize("annotation, item, arity, multiple", [
    ("Optional[int]", int, 1, False), ("int | None", int, 1, False),
    ("Path | None", Path, 1, False), ("Optional[list[str]]", str, 1, True),
    ("list[Path] | None", Path, 1, True), ("tuple[float, float]", float, 2, False),
    ("List[str]", str, 1, True), ("bool", bool, 0, False),
])
def test_a_declared_type_is_read_whether_written_optional_or_with_a_bar(annotation, item, arity,
                                                                         multiple):
    from typing import List, Optional  # noqa: F401 - the annotations name them

    from cvtsize.cli.params import Option

    ns = {"Option": Option, "Path": Path, "Optional": Optional, "List": List}
    exec(f"def cmd(x: {annotation} = Option(None, '--x')):\n    pass", ns)   # noqa: S102
    (p,) = params_of(ns["cmd"])
    assert (p.item, p.arity, p.multiple) == (item, arity, multiple)


def test_an_undeclarable_type_is_an_error_where_the_command_is_declared():
    from cvtsize.cli.params import Option

    def cmd(x: dict = Option(None, "--x")):
        pass

    with pytest.raises(TypeError, match="declare str, int, float, Path"):
        params_of(cmd)


def test_help_and_version_act_in_the_order_given(capsys):
    assert run(["-h", "--version"], "cvtsize") == 0
    assert capsys.readouterr().out.startswith("Usage: cvtsize ")
    assert run(["--version", "-h"], "cvtsize") == 0
    assert capsys.readouterr().out.startswith("cvtsize ")


def test_no_command_prints_the_help_as_a_usage_error_and_version_and_help_exit_0(capsys):
    assert run([], "cvtsize") == 2
    assert "Commands:" in capsys.readouterr().err
    assert run(["--version", "check"], "cvtsize") == 0
    assert capsys.readouterr().out.startswith("cvtsize ")
    assert run(["-h"], "cvtsize") == 0
    out = capsys.readouterr().out
    assert all(f"  {c.__name__} " in out for c in COMMANDS)


def test_a_message_to_a_pipe_carries_no_ansi_escape(capsys):
    """echo, as click.echo: a spec path or a value the user wrote may hold an escape
    sequence; a stream that is no terminal gets the text without it."""
    from cvtsize.cli.params import echo

    echo("x\x1b[2J\x1b[31m.yaml: <document>: file not found", err=True)
    assert capsys.readouterr().err == "x.yaml: <document>: file not found\n"
