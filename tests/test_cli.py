"""The command line never shows a traceback for bad input (issue 13 item 14): every
unusable file or flag is one line on stderr that names it, and exit code 2; ^C is
``glosa-core: interrupted`` and exit code 130; ``--version`` prints the version."""

from __future__ import annotations

import importlib.metadata
import io
import json
import os
import signal
import subprocess
import sys
from importlib.resources import files
from pathlib import Path
from typing import Final

import pytest

import glosa_core
from glosa_core._command import (
    EXIT_BROKEN_PIPE,
    EXIT_INTERRUPTED,
    EXIT_USAGE,
    CliError,
    run_command,
)
from glosa_core.cli import main
from glosa_core.errors import GlosaError
from glosa_core.readers import read_message
from glosa_core.replay import ReplayInputError, read_drive

REPO: Final = Path(__file__).resolve().parents[1]
T0: Final = 1733852000.0  # 2024-12-10T17:33:20Z
FIX: Final = f"{T0},40.0049,-83.0424,10.0,90"  # at the example intersection, eastbound
HEADER: Final = "time,lat,lon,speed,heading"


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    env["PYTHONPATH"] = str(REPO / "src")
    return env


def _error_line(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """Run ``glosa-core ARGS``: it must exit with 2 and write exactly one line on
    stderr (returned), nothing on stdout."""
    code = main(list(args))
    captured = capsys.readouterr()
    assert code == EXIT_USAGE, captured
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err
    assert captured.out == ""
    return lines[0]


@pytest.fixture
def map_file(tmp_path: Path) -> Path:
    path = tmp_path / "map.json"
    path.write_bytes(files("glosa_core").joinpath("data/example_map.jer.json").read_bytes())
    return path


@pytest.fixture
def spat_file(tmp_path: Path) -> Path:
    mark = round((T0 + 20.0) % 3600.0 * 10.0)
    doc = {
        "messageId": 19,
        "value": {
            "intersections": [{
                "id": {"id": 1001}, "revision": 1, "status": "0000",
                "timeStamp": round((T0 % 60.0) * 1000.0),
                "states": [{"signalGroup": 2, "state-time-speed": [{
                    "eventState": "protected-Movement-Allowed",
                    "timing": {"minEndTime": mark, "maxEndTime": mark},
                }]}],
            }]
        },
    }  # fmt: skip
    path = tmp_path / "spat.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


def _drive(tmp_path: Path, body: str | bytes, name: str = "drive.csv") -> Path:
    path = tmp_path / name
    data = body if isinstance(body, bytes) else body.encode("utf-8")
    path.write_bytes(data)
    return path


def _replay(
    map_file: Path, spat_file: Path, drive: Path, *more: str, spat_time: str = str(T0)
) -> list[str]:
    return [
        "replay", "--map", str(map_file), "--spat", str(spat_file), "--drive", str(drive),
        f"--spat-time={spat_time}", *more,
    ]  # fmt: skip


# --- replay: the output --------------------------------------------------------------


def test_replay_runs_and_writes_out(tmp_path: Path, map_file: Path, spat_file: Path) -> None:
    """The baseline the error cases below depart from: this drive replays."""
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    out = tmp_path / "out.json"
    assert main(_replay(map_file, spat_file, drive, "--format", "json", "--out", str(out))) == 0
    (fix,) = json.loads(out.read_text(encoding="utf-8"))["fixes"]
    assert fix["heading_deg"] == 90.0


def test_replay_out_in_a_missing_directory_is_one_line_naming_out(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    out = tmp_path / "missing" / "out.csv"
    line = _error_line(capsys, *_replay(map_file, spat_file, drive, "--out", str(out)))
    assert line == f"glosa-core replay: --out {out}: No such file or directory"


def test_replay_out_onto_a_directory_is_one_line_naming_out(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    line = _error_line(capsys, *_replay(map_file, spat_file, drive, "--out", str(tmp_path)))
    assert line == f"glosa-core replay: --out {tmp_path}: Is a directory"


def test_replay_leaves_an_existing_out_untouched_when_an_input_is_unusable(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Inputs are read and checked before --out is opened: a bad drive loses nothing."""
    out = tmp_path / "out.csv"
    out.write_text("previous run\n", encoding="utf-8")
    drive = _drive(tmp_path, f"{HEADER}\n{T0},40.0,-83.0,fast,90\n")
    line = _error_line(capsys, *_replay(map_file, spat_file, drive, "--out", str(out)))
    assert f"--drive {drive} line 2: speed 'fast'" in line
    assert out.read_text(encoding="utf-8") == "previous run\n"


# --- replay: the drive CSV -----------------------------------------------------------


def test_drive_csv_with_a_non_utf8_byte_names_the_file_and_line(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n{T0 + 1},40.0\xff,-83.0,1,90\n".encode("latin-1"))
    line = _error_line(capsys, *_replay(map_file, spat_file, drive))
    assert line == f"glosa-core replay: --drive {drive} line 3: byte 0xff is not UTF-8 text"


@pytest.mark.parametrize(
    "time",
    [
        "1e300",
        "-1e12",
        "nan",
        "32503680000",  # 3000-01-01T00:00:00Z, the first second refused
        "0000-01-01T00:00:00Z",
        "10000-01-01T00:00:00Z",
        "0001-01-01T00:00:00+01:00",  # before 1970, and out of range for the offset
        "9999-12-31T23:59:59Z",
    ],
)
def test_drive_time_outside_the_years_1970_to_2999_names_the_line(
    time: str,
    tmp_path: Path,
    map_file: Path,
    spat_file: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{time},40.0,-83.0,1,90\n")
    line = _error_line(capsys, *_replay(map_file, spat_file, drive))
    assert line.startswith(f"glosa-core replay: --drive {drive} line 2: time {time!r}: ")


def test_spat_time_outside_the_years_1970_to_2999_names_the_flag(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    line = _error_line(capsys, *_replay(map_file, spat_file, drive, spat_time="-1e12"))
    assert line.startswith("glosa-core replay: --spat-time: time '-1e12': outside the years")


def test_short_csv_row_names_the_missing_columns(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{T0},40.0,-83.0\n")
    line = _error_line(capsys, *_replay(map_file, spat_file, drive))
    assert line == f"glosa-core replay: --drive {drive} line 2: 3 cells, no speed, heading"


def test_heading_inf_is_reported_as_inf_not_nan(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{T0},40.0,-83.0,1,inf\n")
    line = _error_line(capsys, *_replay(map_file, spat_file, drive))
    assert line.endswith("line 2: heading must be degrees in [0, 360], got inf")


@pytest.mark.parametrize("heading", ["400", "-1", "360.5", "nan"])
def test_heading_outside_0_to_360_is_refused_not_wrapped(
    heading: str,
    tmp_path: Path,
    map_file: Path,
    spat_file: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{T0},40.0,-83.0,1,{heading}\n")
    line = _error_line(capsys, *_replay(map_file, spat_file, drive))
    assert line.endswith(f"line 2: heading must be degrees in [0, 360], got {float(heading)!r}")


def test_heading_360_reads_as_north() -> None:
    (row,) = read_drive(f"{HEADER}\n{T0},40.0,-83.0,1,360\n")
    assert row.fix.heading_deg == 0.0


def test_drive_cell_that_is_not_a_number_names_its_column() -> None:
    with pytest.raises(ReplayInputError, match=r"^d\.csv line 2: lat '': not a number$"):
        read_drive(f"{HEADER}\n{T0},,-83.0,1,90\n", source="d.csv")


def test_drive_value_out_of_range_names_the_column_not_the_parameter() -> None:
    with pytest.raises(ReplayInputError, match=r"line 2: lat must be .*got 91\.0$"):
        read_drive(f"{HEADER}\n{T0},91,-83.0,1,90\n", source="d.csv")


def test_drive_csv_field_past_the_csv_size_limit_names_the_line(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f'{HEADER}\n{FIX}\n{T0},"{"x" * 200_000}",1,1,1\n')
    line = _error_line(capsys, *_replay(map_file, spat_file, drive))
    assert line.startswith(f"glosa-core replay: --drive {drive} line 3: field larger")


def test_replay_config_flags_are_named_not_the_parameters(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    for flag, value in [
        ("--max-spat-age-s", "-1"),
        ("--yellow-s", "nan"),
        ("--lane-acquire-fixes", "0"),
    ]:
        line = _error_line(capsys, *_replay(map_file, spat_file, drive, flag, value))
        assert line.startswith(f"glosa-core replay: {flag} must be "), line


# --- replay: the MAP and SPaT files --------------------------------------------------


@pytest.mark.parametrize("encoding", ["utf-16", "utf-7", "x-foo", "utf-32", "big5", "base64"])
def test_map_file_with_an_unusable_encoding_is_one_line_naming_the_file(
    encoding: str,
    tmp_path: Path,
    spat_file: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    data = f'<?xml version="1.0" encoding="{encoding}"?><MapData/>'.encode("ascii")
    with pytest.raises(GlosaError):  # the readers refuse it (issue 13 item 3)
        read_message(data)
    bad = tmp_path / "map.xml"
    bad.write_bytes(data)
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    line = _error_line(capsys, *_replay(bad, spat_file, drive))
    assert line.startswith(f"glosa-core replay: --map {bad}: (document): ")


def test_decode_error_names_which_of_map_and_spat_failed(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"messageId": 19, "value": ', encoding="utf-8")
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    line = _error_line(capsys, *_replay(map_file, bad, drive))
    assert line.startswith(f"glosa-core replay: --spat {bad}: ")
    line = _error_line(capsys, *_replay(bad, spat_file, drive))
    assert line.startswith(f"glosa-core replay: --map {bad}: ")


def test_missing_input_file_is_one_line_naming_its_flag(
    tmp_path: Path, map_file: Path, spat_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "missing.json"
    drive = _drive(tmp_path, f"{HEADER}\n{FIX}\n")
    for flag, args in [
        ("--map", _replay(missing, spat_file, drive)),
        ("--spat", _replay(map_file, missing, drive)),
        ("--drive", _replay(map_file, spat_file, missing)),
    ]:
        line = _error_line(capsys, *args)
        assert line == f"glosa-core replay: {flag} {missing}: No such file or directory"


# --- demo ------------------------------------------------------------------------------


def test_demo_plot_onto_an_existing_file_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    existing = tmp_path / "figures"
    existing.write_text("not a directory", encoding="utf-8")
    line = _error_line(capsys, "demo", "--scenario", "rlvw1", "--plot", str(existing))
    assert line == f"glosa-core demo: --plot {existing}: a file, expected a directory"


def test_demo_plot_checks_for_matplotlib_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # makes "import matplotlib" fail
    line = _error_line(capsys, "demo", "--plot", str(tmp_path / "figures"))
    assert line == "glosa-core demo: --plot needs matplotlib: pip install 'glosa-core[plot]'"
    assert not (tmp_path / "figures").exists()


@pytest.mark.parametrize("value", ["-1", "nan", "inf", "1e308"])
def test_demo_gps_noise_names_the_flag_not_the_parameter(
    value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _error_line(capsys, "demo", "--gps-noise-m", value)
    assert line.startswith("glosa-core demo: --gps-noise-m must be "), line
    assert "position_m" not in line


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf"])
def test_demo_every_s_must_be_finite_and_positive(
    value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _error_line(capsys, "demo", "--every-s", value)
    assert line == f"glosa-core demo: --every-s must be a finite number > 0, got {float(value)!r}"


# --- sumo-eval -------------------------------------------------------------------------


@pytest.fixture
def no_sumo_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any flag check that comes too late fails the test instead of running SUMO."""

    def ran(*_args: object, **_kw: object) -> object:
        raise AssertionError("sumo-eval ran before refusing its flags")

    monkeypatch.setattr("glosa_core.sumo.cli.write_scenario", ran)
    monkeypatch.setattr("glosa_core.sumo.cli.run_mode", ran)


@pytest.mark.usefixtures("no_sumo_run")
def test_sumo_eval_json_into_a_missing_directory_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "missing" / "eval.json"
    line = _error_line(capsys, "sumo-eval", "--json", str(target))
    assert line == f"glosa-core sumo-eval: --json {target}: no directory {target.parent}"
    line = _error_line(capsys, "sumo-eval", "--json", str(tmp_path))
    assert line == f"glosa-core sumo-eval: --json {tmp_path}: is a directory"


@pytest.mark.usefixtures("no_sumo_run")
@pytest.mark.parametrize(
    ("flag", "value"),
    [
        ("--vehicles", "0"),
        ("--seeds", "-1"),
        ("--range-m", "nan"),
        ("--step-length", "9"),
    ],
)
def test_sumo_eval_flags_are_named_and_refused_before_the_run(
    flag: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _error_line(capsys, "sumo-eval", flag, value)
    assert line.startswith(f"glosa-core sumo-eval: {flag} must be "), line


@pytest.mark.usefixtures("no_sumo_run")
def test_sumo_eval_workdir_onto_a_file_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    existing = tmp_path / "work"
    existing.write_text("", encoding="utf-8")
    line = _error_line(capsys, "sumo-eval", "--workdir", str(existing))
    assert line == f"glosa-core sumo-eval: --workdir {existing}: File exists"


# --- vectors ---------------------------------------------------------------------------


def test_vectors_export_onto_a_file_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    existing = tmp_path / "vectors"
    existing.write_text("", encoding="utf-8")
    line = _error_line(capsys, "vectors", "export", str(existing))
    assert line == f"glosa-core vectors: {existing}: File exists"


def test_vectors_run_reference_into_a_missing_directory_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "missing" / "results.json"
    line = _error_line(capsys, "vectors", "run-reference", str(target))
    assert line == f"glosa-core vectors: results file {target}: no directory {target.parent}"


def test_vectors_missing_vectors_directory_names_the_flag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "missing"
    line = _error_line(capsys, "vectors", "run-reference", str(tmp_path / "r.json"), "--vectors",
                       str(missing))  # fmt: skip
    assert line.startswith(f"glosa-core vectors: --vectors {missing}: ")


def test_vectors_bad_json_names_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    results = tmp_path / "results.json"
    results.write_text('{"format": ', encoding="utf-8")
    line = _error_line(capsys, "vectors", "check", str(results))
    assert line.startswith(f"glosa-core vectors: {results} must be a JSON document, got ")
    missing = tmp_path / "missing.json"
    line = _error_line(capsys, "vectors", "check", str(missing))
    assert line == f"glosa-core vectors: {missing}: No such file or directory"


def _exported(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> Path:
    directory = tmp_path / "vectors"
    assert main(["vectors", "export", str(directory), "--date", "2026-12-12"]) == 0
    capsys.readouterr()
    return directory


def test_vectors_bad_json_in_a_vector_file_names_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    directory = _exported(tmp_path, capsys)
    broken = directory / "rlvw.v1.json"
    broken.write_text("[1", encoding="utf-8")
    line = _error_line(capsys, "vectors", "check", str(tmp_path / "r.json"), "--vectors",
                       str(directory))  # fmt: skip
    assert line.startswith(f"glosa-core vectors: --vectors {directory}: {broken} must be a JSON")


def test_vectors_run_reference_on_an_unknown_lane_filter_gives_invalid_input_not_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An unknown enumeration value in a case is an input the reference refuses: the
    case's result is ``invalid-input`` (as a port reports it), the run goes on."""
    directory = _exported(tmp_path, capsys)
    path = directory / "lanematch.v1.json"
    doc = json.loads(path.read_text(encoding="utf-8"))
    case = next(c for c in doc["cases"] if "lane_filter" in c["inputs"])
    case["inputs"]["lane_filter"] = "bogus"
    path.write_text(json.dumps(doc), encoding="utf-8")
    out = tmp_path / "r.json"
    assert main(["vectors", "run-reference", str(out), "--vectors", str(directory)]) == 0
    assert capsys.readouterr().err == ""
    results = json.loads(out.read_text(encoding="utf-8"))["results"]
    assert results[case["id"]] == {"error": "invalid-input"}


# --- the handler, ^C, a closed pipe, --version ---------------------------------------


def test_interrupt_in_a_command_prints_one_line_and_exits_130(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def interrupted(*_args: object, **_kw: object) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr("glosa_core.demo.run_demo", interrupted)
    assert main(["demo"]) == EXIT_INTERRUPTED == 130
    assert capsys.readouterr().err == "glosa-core: interrupted\n"


def test_sigint_to_a_running_demo_prints_interrupted_and_exits_130() -> None:
    """^C for real: SIGINT to ``python -m glosa_core demo --realtime`` once it prints. The
    child resets SIGINT to Python's handler, which a parent started in the background
    (SIGINT ignored) would otherwise pass down as ignored."""
    start = (
        "import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler);"
        " sys.argv = ['glosa_core', 'demo', '--realtime', '--scenario', 'rlvw1'];"
        " runpy.run_module('glosa_core', run_name='__main__', alter_sys=True)"
    )
    with subprocess.Popen(
        [sys.executable, "-c", start],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(),
    ) as child:  # fmt: skip
        assert child.stdout is not None
        first = child.stdout.readline()  # the demo is running (paced at 10 Hz)
        assert first.startswith("=== RLVW 1")
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
    assert (child.returncode, err) == (130, "glosa-core: interrupted\n")


def test_closed_stdout_pipe_ends_quietly() -> None:
    """``glosa-core demo --format json | head -c 100``: no traceback, exit 1."""
    with subprocess.Popen(
        [sys.executable, "-m", "glosa_core", "demo", "--format", "json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env(),
    ) as child:  # fmt: skip
        assert child.stdout is not None
        assert child.stderr is not None
        assert child.stdout.read(100)  # the JSON (660 kB) is far larger than a pipe
        child.stdout.close()
        err = child.stderr.read()
        child.wait(timeout=60)
    assert (child.returncode, err) == (EXIT_BROKEN_PIPE, b"")


def test_os_error_from_a_command_is_one_line_naming_the_file() -> None:
    def body() -> int:
        raise PermissionError(13, "Permission denied", "/x/out.csv")

    err = io.StringIO()
    assert run_command("glosa-core replay", body, err=err) == EXIT_USAGE
    assert err.getvalue() == "glosa-core replay: /x/out.csv: Permission denied\n"


def test_multi_line_error_message_is_printed_as_one_line() -> None:
    def body() -> int:
        raise CliError("first\nsecond")

    err = io.StringIO()
    assert run_command("glosa-core demo", body, err=err) == EXIT_USAGE
    assert err.getvalue() == "glosa-core demo: first second\n"


def test_unexpected_exception_keeps_its_traceback() -> None:
    """A bug is not an input problem: it is not turned into an exit code."""

    def body() -> int:
        raise RuntimeError("bug")

    with pytest.raises(RuntimeError, match="bug"):
        run_command("glosa-core demo", body, err=io.StringIO())


def test_version_prints_the_installed_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out == f"glosa-core {importlib.metadata.version('glosa-core')}\n"


def test_version_falls_back_to_the_package_version_when_not_installed(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def not_installed(name: str) -> str:
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", not_installed)
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out == f"glosa-core {glosa_core.__version__}\n"
