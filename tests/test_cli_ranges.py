"""Every numeric option of every subcommand is range-checked where it is parsed (issue 14)."""

import argparse

import pytest

from planner.cli import SUBCOMMANDS, build_parser, main
from planner.cli.ranges import number


def numeric_options():
    """(subcommand, option string, its number type) of every option whose value is a number."""
    found = []
    for name in SUBCOMMANDS:
        parser = build_parser(name)
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[name]
        for action in sub._actions:
            if action.type in (int, float) or isinstance(action.type, number):
                found.append((name, action.option_strings[0], action.type, action.nargs))
    return found


OPTIONS = numeric_options()


def test_no_numeric_option_reads_a_bare_int_or_float():
    bare = [(name, option) for name, option, kind, _ in OPTIONS if kind in (int, float)]
    assert not bare, bare
    assert len(OPTIONS) >= 30


def other_typed_options():
    """(subcommand, option) of every option read by a type of its own (a number or a word, a seed, addresses)."""
    found = []
    for name in SUBCOMMANDS:
        parser = build_parser(name)
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[name]
        found += [(name, action.option_strings[0]) for action in sub._actions
                  if action.type not in (None, str) and not isinstance(action.type, number)
                  and getattr(action.type, "__name__", "") not in ("Path", "label", "scheduler_address")]
    # label: a name (tests/test_probe6_plans.py); scheduler_address: a host name may be any word, 'inf' or '0x10'
    # (tests/test_probe10_api_cli.py)
    return found


@pytest.mark.parametrize("name, option", other_typed_options())
def test_an_option_of_its_own_type_refuses_what_a_number_option_refuses(name, option, capsys):
    """The third probe's case: --label-margin read inf, --min-cut-mm fullwidth digits, through types that
    were no range-checked number."""
    for value in ("1_2", "\uff11\uff12", "inf", "nan", "0x10"):
        with pytest.raises(SystemExit):
            build_parser(name).parse_args([name, f"{option}={value}"])
        last = capsys.readouterr().err.strip().splitlines()[-1]
        assert last.startswith(f"carve {name}: error: argument {option}"), (value, last)


def _outside(kind: number) -> list:
    values = ["1_2", "\uff11\uff12", "nan", "inf", "-inf", "", "0x10", str(kind.high * 2 + 1)]
    values.append(str(kind.low) if kind.above else str(kind.low - 1))
    return values


@pytest.mark.parametrize("name, option, kind, nargs", OPTIONS, ids=[f"{n} {o}" for n, o, _, _ in OPTIONS])
def test_a_value_outside_the_range_is_refused_naming_the_option(name, option, kind, nargs, capsys):
    for value in _outside(kind):
        if nargs is None:
            argv = [name, f"{option}={value}"]
        elif value.startswith("-") and value != str(kind.low - 1):
            continue   # argparse reads "-inf" after an option of several values as another option
        else:
            argv = [name, option, *[str(kind.low)] * (nargs - 1), value]
        with pytest.raises(SystemExit) as stopped:
            build_parser(name).parse_args(argv)
        assert stopped.value.code == 2
        last = capsys.readouterr().err.strip().splitlines()[-1]
        assert last.startswith(f"carve {name}: error: argument {option}") and kind.wanted in last, (value, last)
    inside = kind.high if kind.kind is int else (kind.low + kind.high) / 2
    assert kind(str(inside)) == inside


def test_carve_plan_refuses_negative_workers_before_reading_anything(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--target", str(tmp_path / "missing.png"), "--out", str(tmp_path / "plan.json"), "--workers", "-3"])
    assert capsys.readouterr().err.strip().splitlines() == [   # one line: the usage is left to --help
        "carve plan: error: argument --workers: -3 is out of range; it must be an integer in [1, 256] "
        "(see carve plan --help)"]
    assert not (tmp_path / "plan.json").exists()


@pytest.mark.parametrize("argv", [["target", "pattern:flutes", "--pixel-mm", "2"],
                                  ["plan", "--target", "pattern:flutes", "--planner", "boolean", "--pixel-mm", "2"]])
def test_an_output_under_a_file_names_the_file_not_a_missing_folder(tmp_path, capsys, argv):
    (tmp_path / "taken").write_text("")
    out = tmp_path / "taken" / ("p.npy" if argv[0] == "target" else "p.json")
    assert main(argv + ["--out", str(out)]) == 1
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.endswith(f"{tmp_path / 'taken'} is a file, not a folder"), last
