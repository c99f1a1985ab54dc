"""The demonstration end to end: each scenario's story from the per-step outputs of the
command line, the displays, the plots, and the replay of a drive on the real 12110 MAP."""

from __future__ import annotations

import argparse
import csv
import io
import itertools
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Final

import pytest

from glosa_core.app import AppConfig
from glosa_core.cli import CliError, main
from glosa_core.demo import run_demo
from glosa_core.files import read_message_file
from glosa_core.geometry import compile_intersection
from glosa_core.mapdata import MapData
from glosa_core.replay import ReplayInputError, parse_time, read_drive
from glosa_core.sim.scenarios import run_scenario, scenario
from tests._samples import require_sample

Row = dict[str, object]
KMH: Final = 3.6
REPO: Final = Path(__file__).resolve().parents[1]
MAP_12110: Final = "jpo-ode__12110_MAP__ode-json-v8.json"


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    env["PYTHONPATH"] = str(REPO / "src")
    return env


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "glosa_core", *args],
        capture_output=True, text=True, env=_env(), timeout=120, check=False,
    )  # fmt: skip


@pytest.fixture(scope="module")
def demo_json() -> dict[str, object]:
    proc = _cli("demo", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert isinstance(doc, dict)
    return doc


def _steps(doc: dict[str, object], name: str) -> list[Row]:
    scenarios = doc["scenarios"]
    assert isinstance(scenarios, list)
    for sc in scenarios:
        if sc["name"] == name:
            steps = sc["steps"]
            assert isinstance(steps, list)
            return steps
    raise AssertionError(f"no scenario {name}")


def _f(row: Row, key: str) -> float:
    value = row[key]
    assert isinstance(value, int | float), (key, value)
    return float(value)


def _before_line(steps: list[Row]) -> list[Row]:
    return [s for s in steps if _f(s, "true_distance_m") > 0.0]


def _held(steps: list[Row]) -> list[Row]:
    """The steps from the first with a held lane: the layer acquires the lane over the
    first ``lane_acquire_fixes`` fixes, which say ``lane-acquiring`` and nothing else."""
    k = next(i for i, s in enumerate(steps) if s["reason"] != "lane-acquiring")
    assert k <= AppConfig().lane_acquire_fixes
    assert all(s["lane_id"] is None for s in steps[:k])
    return steps[k:]


def _crossing(steps: list[Row]) -> Row:
    return next(s for s in steps if _f(s, "true_distance_m") <= 0.0)


def _warning_edges(steps: list[Row]) -> tuple[list[float], list[float]]:
    on, off = [], []
    prev = False
    for s in steps:
        w = bool(s["warning"])
        if w and not prev:
            on.append(_f(s, "t_s"))
        if prev and not w:
            off.append(_f(s, "t_s"))
        prev = w
    return on, off


def _never_stops_once_moving(steps: list[Row]) -> bool:
    speeds = [_f(s, "true_speed_mps") for s in _before_line(steps)]
    first = next(i for i, v in enumerate(speeds) if v >= 2.0)
    return min(speeds[first:]) >= 1.0


def test_demo_json_says_every_story_passed(demo_json: dict[str, object]) -> None:
    assert demo_json["all_passed"] is True
    scenarios = demo_json["scenarios"]
    assert isinstance(scenarios, list)
    assert [s["name"] for s in scenarios] == ["rlvw1", "rlvw2", "rlvw3", "glosa1", "glosa2"]


def test_demo_every_step_before_the_line_is_on_lane_1_signal_group_2(
    demo_json: dict[str, object],
) -> None:
    for name in ("rlvw1", "rlvw2", "rlvw3", "glosa1", "glosa2"):
        steps = _before_line(_held(_steps(demo_json, name)))
        assert {(s["lane_id"], s["signal_group"], s["reason"]) for s in steps} == {(1, 2, "ok")}
        # the displayed distance is the true one (a perfect receiver), to 5 cm
        assert max(abs(_f(s, "distance_m") - _f(s, "true_distance_m")) for s in steps) < 0.05
        # the displayed colour is the light's, except on the one fix after each change
        # (the SPaT used was stamped 40 ms before the fix)
        mismatched = [s for s in steps if s["color"] != s["light"]]
        changes = sum(a["light"] != b["light"] for a, b in itertools.pairwise(steps))
        assert len(mismatched) <= changes


def test_story_rlvw1_warning_on_accelerating_on_red_off_after_slowing_passes_on_green(
    demo_json: dict[str, object],
) -> None:
    steps = _steps(demo_json, "rlvw1")
    before = _before_line(steps)
    assert _f(steps[0], "true_speed_mps") == 0.0
    assert steps[0]["light"] == "red"
    on, off = _warning_edges(before)
    assert 1.5 <= on[0] <= 3.5  # paper: about 2.5 s
    at_on = next(s for s in before if _f(s, "t_s") == on[0])
    assert at_on["light"] == "red"
    assert _f(at_on, "accel_mps2") > 0.0
    assert 5.5 <= off[-1] <= 7.5  # paper: about 6.5 s
    assert any(_f(s, "accel_mps2") < 0 for s in before if on[0] < _f(s, "t_s") < off[-1])
    assert not any(s["warning"] for s in before if _f(s, "t_s") >= off[-1])
    assert _never_stops_once_moving(steps)
    assert _crossing(steps)["light"] == "green"


def test_story_rlvw2_warned_on_green_stops_for_red_crosses_next_green(
    demo_json: dict[str, object],
) -> None:
    steps = _steps(demo_json, "rlvw2")
    before = _before_line(steps)
    assert _f(steps[0], "true_speed_mps") >= 10.0
    assert steps[0]["light"] == "green"
    assert _f(steps[0], "light_remaining_s") <= 5.0
    assert any(s["warning"] and s["light"] == "green" for s in before)
    stopped = [s for s in before if _f(s, "true_speed_mps") == 0.0]
    assert stopped
    assert {s["light"] for s in stopped} <= {"red", "green"}
    assert stopped[0]["light"] == "red"
    cross = _crossing(steps)
    assert cross["light"] == "green"
    assert _f(cross, "t_s") > _f(stopped[-1], "t_s")


def test_story_rlvw3_slow_on_green_warned_then_20_to_24_kmh_crosses_without_stopping(
    demo_json: dict[str, object],
) -> None:
    steps = _steps(demo_json, "rlvw3")
    before = _before_line(steps)
    assert _f(steps[0], "true_speed_mps") == 0.0
    assert steps[0]["light"] == "green"
    on, _ = _warning_edges(before)
    assert 0.25 <= on[0] <= 2.25  # paper: about 1.25 s
    top_kmh = max(_f(s, "true_speed_mps") for s in before) * KMH
    assert 20.0 <= top_kmh <= 24.0
    assert before[-1]["warning"] is False
    assert _never_stops_once_moving(steps)
    assert _crossing(steps)["light"] in ("green", "yellow")


def test_story_glosa1_state_2_then_1_then_4_and_crosses_on_green(
    demo_json: dict[str, object],
) -> None:
    steps = _steps(demo_json, "glosa1")
    before = _before_line(steps)
    assert _held(steps)[0]["approach_state"] == 2
    assert _held(steps)[0]["light"] == "red"
    waiting = next(s for s in before if s["approach_state"] == 1)
    assert 5.0 <= _f(waiting, "t_s") <= 7.0  # paper: about 6 s
    assert _f(waiting, "true_distance_m") <= 30.0
    states = [s["approach_state"] for s in before]
    assert states.index(2) < states.index(1)
    idle_green = [
        s for s in before
        if s["light"] == "green" and _f(s, "true_speed_mps") == 0.0 and s["approach_state"] == 4
    ]  # fmt: skip
    assert idle_green
    assert all(s["time_to_green_s"] is None for s in idle_green)
    assert _f(waiting, "time_to_green_s") > 0.0
    assert _crossing(steps)["light"] == "green"


def test_story_glosa2_minimum_speed_advised_driver_goes_above_crosses_on_green_at_8_s(
    demo_json: dict[str, object],
) -> None:
    steps = _steps(demo_json, "glosa2")
    before = _before_line(steps)
    first = _held(before)[0]
    assert first["light"] == "green"
    assert first["approach_state"] == 3
    assert _f(first, "min_speed_mps") > _f(first, "true_speed_mps")
    above = [
        s for s in before
        if s["min_speed_mps"] is not None and _f(s, "true_speed_mps") >= _f(s, "min_speed_mps")
    ]  # fmt: skip
    assert above
    cross = _crossing(steps)
    assert cross["light"] == "green"
    assert 7.0 <= _f(cross, "t_s") <= 9.0  # paper: about 8 s


def test_demo_text_shows_both_displays_and_the_story_table() -> None:
    proc = _cli("demo")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "phase state" in out  # Figure 3
    assert "approach state" in out  # Figure 5
    assert "1 Waiting for Green" in out
    assert out.count("PASS") >= 20
    assert "FAIL" not in out
    assert "story checks passed" in out


def test_demo_one_scenario_as_csv() -> None:
    proc = _cli("demo", "--scenario", "rlvw2", "--format", "csv")
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.DictReader(io.StringIO(proc.stdout)))
    assert {r["scenario"] for r in rows} == {"rlvw2"}
    assert next(r for r in rows if r["reason"] == "ok")["warning"] == "1"
    assert "PASS" in proc.stderr


def test_demo_writes_png_plots_headless(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib", reason="the plot extra (matplotlib) is not installed")
    proc = _cli("demo", "--scenario", "rlvw1", "--scenario", "glosa1", "--plot", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    for name in ("rlvw1", "glosa1"):
        png = tmp_path / f"{name}.png"
        data = png.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(data) > 10_000


# --- replay on the 12110 MAP -------------------------------------------------------

LANE_12110: Final = 9  # an ingress lane on the south leg, signal group 6
START_12110: Final = 1733852000.0


def _path_points(xy: list[tuple[float, float]], d: float) -> tuple[float, float, float]:
    """Point ``d`` m before node 0 along the node polyline, and the travel heading."""
    for (x0, y0), (x1, y1) in itertools.pairwise(xy):
        seg = math.hypot(x1 - x0, y1 - y0)
        if d <= seg:
            f = d / seg
            heading = math.degrees(math.atan2(x0 - x1, y0 - y1)) % 360.0
            return x0 + f * (x1 - x0), y0 + f * (y1 - y0), heading
        d -= seg
    raise AssertionError("beyond the lane")


def _spat_jer(group: int, end_in_s: float, at_unix_s: float) -> dict[str, object]:
    mark = round((at_unix_s + end_in_s) % 3600.0 * 10.0)  # tenths of a second in the hour
    return {
        "messageId": 19,
        "value": {
            "intersections": [{
                "id": {"id": 12110}, "revision": 1, "status": "0000",
                "timeStamp": round((at_unix_s % 60.0) * 1000.0),
                "states": [{"signalGroup": group, "state-time-speed": [{
                    "eventState": "protected-Movement-Allowed",
                    "timing": {"minEndTime": mark, "maxEndTime": mark},
                }]}],
            }]
        },
    }  # fmt: skip


def test_replay_of_a_drive_on_the_12110_map_gives_lane_and_distances(tmp_path: Path) -> None:
    map_path = require_sample(MAP_12110)
    decoded = read_message_file(map_path)
    assert isinstance(decoded.message, MapData)
    compiled = compile_intersection(decoded.message.intersections[0])
    index = compiled.lane_index(LANE_12110)
    assert index is not None
    xy_m = compiled.placements[index].xy_m
    assert xy_m is not None
    xy = [(float(x), float(y)) for x, y in xy_m]
    distances = [90.0, 70.0, 50.0, 30.0, 15.0, 5.0]
    lines = ["time,lat,lon,speed,heading"]
    for k, d in enumerate(distances):
        e, n, heading = _path_points(xy, d)
        geo = compiled.frame.from_enu(e, n)
        lines.append(f"{START_12110 + k},{geo.lat_deg:.9f},{geo.lon_deg:.9f},10.0,{heading:.2f}")
    drive = tmp_path / "drive.csv"
    drive.write_text("\n".join(lines) + "\n")
    spat = tmp_path / "spat.json"
    spat.write_text(json.dumps(_spat_jer(6, 20.0, START_12110)))
    out = tmp_path / "out.json"
    code = main([
        "replay", "--map", str(map_path), "--spat", str(spat), "--drive", str(drive),
        "--spat-time", str(START_12110), "--max-spat-age-s", "30", "--format", "json",
        "--lane-acquire-fixes", "1",
        "--out", str(out),
    ])  # fmt: skip
    assert code == 0
    fixes = json.loads(out.read_text())["fixes"]
    assert [f["lane_id"] for f in fixes] == [LANE_12110] * len(distances)
    assert [f["intersection_id"] for f in fixes] == [12110] * len(distances)
    assert [f["signal_group"] for f in fixes] == [6] * len(distances)
    assert [f["distance_m"] for f in fixes] == pytest.approx(distances, abs=0.05)
    assert [f["reason"] for f in fixes] == ["ok"] * len(distances)
    # green ends 20 s after the SPaT; the fixes are 0..5 s later
    assert [f["remaining_s"] for f in fixes] == pytest.approx(
        [20.0 - k for k in range(len(distances))], abs=0.06
    )


def test_replay_csv_reports_stale_spat_but_still_lane_and_distance(tmp_path: Path) -> None:
    map_path = require_sample(MAP_12110)
    spat = tmp_path / "spat.json"
    spat.write_text(json.dumps(_spat_jer(6, 20.0, START_12110)))
    decoded = read_message_file(map_path)
    assert isinstance(decoded.message, MapData)
    compiled = compile_intersection(decoded.message.intersections[0])
    xy_m = compiled.placements[compiled.lane_index(LANE_12110) or 0].xy_m
    assert xy_m is not None
    e, n, heading = _path_points([(float(x), float(y)) for x, y in xy_m], 40.0)
    geo = compiled.frame.from_enu(e, n)
    drive = tmp_path / "drive.csv"
    drive.write_text(
        "Time,Lat,Lon,Speed,Heading,extra\n"
        f"{START_12110 + 5.0},{geo.lat_deg},{geo.lon_deg},8.0,{heading},x\n"
    )
    out = tmp_path / "out.csv"
    code = main([
        "replay", "--map", str(map_path), "--spat", str(spat), "--drive", str(drive),
        "--spat-time", str(START_12110), "--out", str(out), "--lane-acquire-fixes", "1",
    ])  # fmt: skip
    assert code == 0
    (row,) = list(csv.DictReader(io.StringIO(out.read_text())))
    assert row["reason"] == "spat-stale"
    assert row["lane_id"] == str(LANE_12110)
    assert float(row["distance_m"]) == pytest.approx(40.0, abs=0.05)


def test_replay_needs_a_receive_time_for_a_spat_without_envelope(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    map_path = require_sample(MAP_12110)
    spat = tmp_path / "spat.json"
    spat.write_text(json.dumps(_spat_jer(6, 20.0, START_12110)))
    drive = tmp_path / "drive.csv"
    drive.write_text("time,lat,lon,speed,heading\n")
    code = main(["replay", "--map", str(map_path), "--spat", str(spat), "--drive", str(drive)])
    assert code == 2
    assert "--spat-time" in capsys.readouterr().err


def test_replay_shows_a_progress_bar_on_long_drives(tmp_path: Path) -> None:
    map_path = require_sample(MAP_12110)
    spat = tmp_path / "spat.json"
    spat.write_text(json.dumps(_spat_jer(6, 20.0, START_12110)))
    drive = tmp_path / "drive.csv"
    rows = [f"{START_12110 + k * 0.1:.1f},39.5952649,-105.0914122,0.0," for k in range(1200)]
    drive.write_text("time,lat,lon,speed,heading\n" + "\n".join(rows) + "\n")
    proc = subprocess.run(
        [sys.executable, "-m", "glosa_core", "replay", "--map", str(map_path), "--spat",
         str(spat), "--drive", str(drive), "--spat-time", str(START_12110)],
        capture_output=True, text=True, env=_env(), timeout=120, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "100% 1200/1200" in proc.stderr
    assert len(proc.stdout.splitlines()) == 1201  # header + one row per fix


def test_read_drive_names_the_bad_line() -> None:
    with pytest.raises(ReplayInputError, match="line 3"):
        read_drive("time,lat,lon,speed,heading\n1,40,-83,1,0\n2,40,-83,fast,0\n")
    with pytest.raises(ReplayInputError, match="heading"):
        read_drive("time,lat,lon,speed\n1,40,-83,1\n")


def test_parse_time_accepts_unix_seconds_and_iso_8601() -> None:
    assert parse_time("1733852080.359") == 1733852080.359
    assert parse_time("2024-12-10T17:34:40.359Z") == pytest.approx(1733852080.359)
    assert parse_time("2024-12-10T17:34:40.359") == pytest.approx(1733852080.359)
    with pytest.raises(ReplayInputError):
        parse_time("yesterday")


def _demo_args(**kw: object) -> argparse.Namespace:
    base: dict[str, object] = {
        "scenario": ["glosa2"], "realtime": False, "format": "text", "plot": None,
        "every_s": 0.5, "gps_noise_m": 0.0, "seed": 1,
    }  # fmt: skip
    base.update(kw)
    return argparse.Namespace(**base)


def test_demo_realtime_paces_every_step_at_10_hz(monkeypatch: pytest.MonkeyPatch) -> None:
    slept: list[float] = []
    monkeypatch.setattr("glosa_core.demo.time.sleep", slept.append)
    out = io.StringIO()
    assert run_demo(_demo_args(realtime=True), out=out, err=io.StringIO()) == 0
    n_steps = len(run_scenario(scenario("glosa2")).steps)
    assert slept == [0.1] * n_steps


def test_demo_every_s_prints_fewer_lines_and_refuses_zero() -> None:
    coarse, fine = io.StringIO(), io.StringIO()
    run_demo(_demo_args(every_s=2.0), out=coarse, err=io.StringIO())
    run_demo(_demo_args(every_s=0.1), out=fine, err=io.StringIO())
    assert len(coarse.getvalue().splitlines()) < len(fine.getvalue().splitlines())
    with pytest.raises(CliError, match="--every-s"):
        run_demo(_demo_args(every_s=0.0), out=io.StringIO(), err=io.StringIO())


def test_sumo_eval_is_reachable_from_the_main_command() -> None:
    """`glosa-core sumo-eval --help` is dispatched to the SUMO evaluation's own parser."""
    proc = _cli("sumo-eval", "--help")
    assert proc.returncode == 0, proc.stderr
    assert "--seeds" in proc.stdout
    assert "sumo-eval" in _cli("--help").stdout
