"""Issue 21: every bad input or output of ``landing fly`` / ``landing paper`` is refused before any flight, in one line
with exit code 2; first-use polish of the ``landing`` command itself (version, bare command, lazy imports, pipes).

Flights here are the design plant from 800 ft (well under a second) or no flight at all (``--check``).
"""

import json
import os
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import pytest

from landing.cli import COMMANDS, EXIT_BROKEN_PIPE, build_parser, main

LANDING = str(Path(sys.executable).parent / "landing")
ROOT = Path(__file__).resolve().parents[1]
SHORT = ["fly", "--aircraft", "design", "--altitude-ft", "800", "--downrange-ft", "8000"]


def refusal(capsys, argv) -> str:
    """Run ``landing argv`` in-process; it must refuse with exit 2 and one line on stderr, nothing on stdout."""
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (argv, out, err)
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("landing: error: "), err
    return lines[0]


def files_in(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir())


# -- outputs: checked before the flight --------------------------------------------------------------------
def test_out_naming_an_existing_file_is_refused_and_the_file_untouched(tmp_path, capsys):
    f = tmp_path / "report.txt"
    f.write_text("mine")
    line = refusal(capsys, [*SHORT, "--out", str(f)])  # was FileExistsError
    assert f"--out: '{f}' is not allowed" in line and "is not a directory" in line
    assert f.read_text() == "mine" and files_in(tmp_path) == ["report.txt"]


def test_out_below_a_file_is_refused(tmp_path, capsys):
    f = tmp_path / "plain"
    f.write_text("")
    line = refusal(capsys, [*SHORT, "--out", str(f / "sub")])  # was NotADirectoryError
    assert "--out" in line and f"{f} is not a directory" in line
    assert files_in(tmp_path) == ["plain"]


def test_out_that_cannot_be_created_is_refused():
    # /proc takes no new directories, even for root (was FileNotFoundError after the flight started)
    p = subprocess.run([LANDING, *SHORT, "--out", "/proc/nope/out"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.strip().splitlines() == ["landing: error: --out: '/proc/nope/out' is not allowed; expected a "
                                             "directory that exists or can be created, and can be written "
                                             "(/proc/nope: No such file or directory)"]


def test_empty_out_is_refused_instead_of_writing_into_the_current_directory(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    line = refusal(capsys, [*SHORT, "--out", ""])
    assert line.startswith("landing: error: --out: '' is not allowed")
    assert files_in(tmp_path) == []


def test_tlog_naming_a_directory_is_refused_before_flying(tmp_path, capsys):
    d = tmp_path / "logs"
    d.mkdir()
    # was: the whole landing flown, then IsADirectoryError at the rename, the report lost, a .tmp left behind
    line = refusal(capsys, [*SHORT, "--tlog", str(d)])
    assert f"--tlog: '{d}' is not allowed" in line and "is a directory" in line
    assert files_in(tmp_path) == ["logs"] and files_in(d) == []


def test_empty_tlog_is_refused_and_leaves_no_temp_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    line = refusal(capsys, [*SHORT, "--tlog", ""])  # was OSError: Device or resource busy, a .tmp left
    assert line.startswith("landing: error: --tlog: '' is not allowed; expected a file path")
    assert files_in(tmp_path) == []


def test_tlog_where_no_file_can_be_made_is_refused(capsys):
    line = refusal(capsys, [*SHORT, "--tlog", "/proc/x.tlog"])  # was FileNotFoundError
    assert "--tlog: '/proc/x.tlog' is not allowed" in line and "/proc" in line


def test_tlog_onto_a_device_is_refused(capsys):
    # the tlog is renamed onto its path: onto /dev/null that would replace the device node
    line = refusal(capsys, [*SHORT, "--tlog", os.devnull])
    assert "not a regular file" in line


def test_tlog_checks_apply_to_every_command_with_telemetry(tmp_path, capsys):
    for cmd in (["hover", "--potential", "1", "--duration-s", "0.1"], ["agents", "--n", "2", "--t-final-s", "0.1"]):
        line = refusal(capsys, [*cmd, "--tlog", str(tmp_path)])
        assert "--tlog" in line and "is a directory" in line
    assert files_in(tmp_path) == []


def test_a_closed_stdout_ends_quietly_with_the_files_written(tmp_path):
    """``landing fly --out DIR | head``: the reader is gone before the report is printed."""
    out = tmp_path / "out"
    proc = subprocess.Popen([LANDING, *SHORT, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # every write to stdout now fails with EPIPE
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    proc.stderr.close()
    assert err == "" and proc.returncode == EXIT_BROKEN_PIPE  # was a BrokenPipeError traceback
    assert sorted(p.suffix for p in out.iterdir()) == [".csv", ".png"]  # no .tmp: both written whole


# -- numbers -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("option, text, allowed", [
    ("--altitude-ft", "-1e5", ">= 10 and <= 20000"),
    ("--wind-kt", "-inf", ">= 0 and <= 60"),
    ("--heading-deg", "-.5e1", ">= 0 and < 360"),
    ("--airspeed-fps", "-1E+2", ">= 80 and <= 280"),
    ("--alt", "-1e5", ">= 10 and <= 20000"),  # argparse's abbreviation of --altitude-ft
])
def test_negative_numbers_as_separate_words_reach_the_range_check(capsys, option, text, allowed):
    line = refusal(capsys, [*SHORT, option, text])  # was "expected one argument", naming neither value nor range
    assert f"'{text}' is not allowed" in line and allowed in line
    assert ("--altitude-ft" if option == "--alt" else option) in line


def test_a_valid_negative_number_as_a_separate_word_is_taken(capsys):
    assert main([*SHORT, "--field-elevation-ft", "-1.5e2", "--check", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["field_elevation_ft"] == -150.0


def test_an_option_missing_its_value_is_still_refused(capsys):
    line = refusal(capsys, [*SHORT, "--out", "--json"])
    assert "--out" in line and "expected one argument" in line


# -- --check, --verbose ------------------------------------------------------------------------------------
def test_check_validates_without_flying_and_creates_nothing(tmp_path, capsys):
    out, tlog = tmp_path / "a" / "b", tmp_path / "x.tlog"
    assert main([*SHORT, "--check", "--out", str(out), "--tlog", str(tlog)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("checked (not flown)  design  engine-out  law baseline  from 800 ft AGL")
    assert "outcome" not in text and files_in(tmp_path) == []
    # and it refuses what a real run refuses
    refusal(capsys, [*SHORT, "--check", "--altitude-ft", "1e9"])
    refusal(capsys, [*SHORT, "--check", "--mavlink", "udpout:no-such-host.invalid:14550"])


def test_counters_only_with_verbose_or_json(capsys):
    assert main(SHORT) == 0
    plain = capsys.readouterr().out
    assert main([*SHORT, "--verbose"]) == 0
    verbose = capsys.readouterr().out
    assert main([*SHORT, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert "stats" not in plain and "elevator_saturated_s" not in plain
    assert verbose.startswith(plain.rstrip("\n")) and "\nstats           " in verbose
    assert "elevator_saturated_s" in verbose and "elevator_saturated_s" in report


# -- the landing command -----------------------------------------------------------------------------------
def test_version(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"landing {version('impaired-landing')}"


def test_bare_landing_prints_the_usage_once():
    p = subprocess.run([LANDING], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.count("usage: landing") == 1 and "required" not in p.stderr
    assert all(f"    {name}" in p.stderr for name in COMMANDS)


def test_help_imports_no_subcommand_module():
    """``landing --help`` took 0.7 s, mostly importing networkx and scipy for `agents`; now it imports no command."""
    heavy = ("numpy", "scipy", "networkx", "jsbsim", "matplotlib", "distributed", "pymavlink", "multiagent.cli",
             "hover.cli", "landing.fly", "landing.campaign_cli")
    code = ("import sys\nfrom landing.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            f"print('IMPORTED', *[m for m in {heavy!r} if m in sys.modules])")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert "usage: landing" in p.stdout
    assert p.stdout.strip().splitlines()[-1] == "IMPORTED"


def test_the_lazy_help_lists_what_the_modules_register():
    """``landing --help`` comes from COMMANDS without importing the modules; importing them all gives the same text."""
    assert build_parser("").format_help() == build_parser(None).format_help()


def test_an_unknown_command_is_refused_naming_the_commands(capsys):
    line = refusal(capsys, ["fyl"])
    assert "'fyl'" in line and all(name in line for name in COMMANDS)


# -- landing paper -----------------------------------------------------------------------------------------
def test_paper_by_number_beside_roman(tmp_path, capsys):
    from landing.papers import paper_numeral

    assert [paper_numeral(t) for t in ("1", "I", "ii", "6", " V ")] == ["I", "I", "II", "VI", "V"]
    line = refusal(capsys, ["paper", "7", "--out", str(tmp_path)])
    assert "paper: '7' is not allowed" in line and "I, II, III, IV, V, VI" in line
    f = tmp_path / "f"
    f.write_text("")
    line = refusal(capsys, ["paper", "1", "--out", str(f)])  # "1" accepted; the output refused before any work
    assert line.startswith(f"landing: error: --out: '{f}'")


def _refuse_in_a_worker(which):
    from core.errors import InputError, Unreachable
    if which == "input":
        raise InputError("wind_speed_kt", -3.0, "a number in [0, 100]")
    raise Unreachable("runway 61.2 kft away, reach 57.9 kft", (10_000.0, 57_900.0))


@pytest.mark.parametrize("which", ["input", "unreachable"])
def test_a_refusal_raised_in_a_worker_process_reaches_the_caller_whole(which):
    """A worker process's InputError / Unreachable crosses the process boundary (pickled) with its fields and its
    one line; an exception whose __init__ takes more arguments than it gives Exception would instead break the
    whole process pool (BrokenProcessPool), losing the line."""
    from concurrent.futures import ProcessPoolExecutor

    from core.errors import InputError, Unreachable
    with ProcessPoolExecutor(1) as ex, pytest.raises((InputError, Unreachable)) as err:
        ex.submit(_refuse_in_a_worker, which).result()
    if which == "input":
        e = err.value
        assert isinstance(e, InputError) and (e.field, e.value, e.allowed) == ("wind_speed_kt", -3.0,
                                                                              "a number in [0, 100]")
        assert str(e) == "wind_speed_kt: -3.0 is not allowed; expected a number in [0, 100]"
    else:
        assert isinstance(err.value, Unreachable) and err.value.reachable_ft == (10_000.0, 57_900.0)
