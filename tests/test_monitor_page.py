"""``hookload monitor`` as a user runs it: F-4 replayed into a growing file gives the offline
forecast's table byte for byte, and with a synthetic overpull its page, loaded in a real
browser (Debian's Chromium driven by Playwright), shows the broomstick and the alarm, and stays
up with its final state after the replay until the monitor is stopped.  The screenshot is kept
in build/test-artefacts/monitor_page.png."""
from __future__ import annotations

import contextlib
import json
import shutil
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
F4 = ROOT / "scenarios" / "trips" / "F-4.toml"
ARTEFACTS = ROOT / "build" / "test-artefacts"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# Guards against a hang, not limits on speed: on a machine busy with other work Chromium took over
# 30 s to draw the page's first plot, and the monitor's server over 5 s to answer.
PAGE_WAIT_MS = 180_000
REQUEST_TIMEOUT_S = 60


def _hookload(*arguments: str, **options) -> subprocess.Popen:
    return subprocess.Popen([str(Path(sys.executable).with_name("hookload")), *arguments], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, **options)


def test_a_replayed_trip_gives_the_offline_forecast_table_byte_for_byte(tmp_path):
    monitor = _hookload("monitor", str(F4), "--replay-speed", "6000", "--no-page", "--quiet",
                        "--out", str(tmp_path / "live"))
    out, err = monitor.communicate(timeout=180)
    assert monitor.returncode == 0, err
    assert "41 pulls forecast, 0 alarm(s)" in out
    settings = json.loads((tmp_path / "live" / "monitor.json").read_text())["settings"]
    offline = _hookload("forecast", str(F4), *(f"--set={item}" for item in settings), "--no-progress",
                        "--out", str(tmp_path / "offline"))
    _, err = offline.communicate(timeout=180)
    assert offline.returncode == 0, err
    live_table = (tmp_path / "live" / "pulls.csv").read_bytes()
    assert live_table == (tmp_path / "offline" / "forecast.csv").read_bytes()
    assert live_table.count(b"\n") == 42


def _page_address(monitor: subprocess.Popen) -> str:
    """The page's address a monitor prints on its first line."""
    line = monitor.stdout.readline()
    assert line.startswith("page: http://127.0.0.1:"), line + monitor.stderr.read()
    return line.split()[1]


@contextlib.contextmanager
def _browser_page(playwright, url: str, **options):
    """``url`` loaded in headless Chromium (Playwright's page; ``options`` for ``new_page``), the
    browser closed after."""
    with playwright.sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"], timeout=PAGE_WAIT_MS)
        try:
            page = browser.new_page(**options)
            page.set_default_timeout(PAGE_WAIT_MS)
            page.goto(url)
            yield page
        finally:
            browser.close()


def _replayed(monitor: subprocess.Popen) -> tuple[str, dict]:
    """The page's address a replaying monitor prints, and its state once the replay is over (at
    most 180 s, polled)."""
    url = _page_address(monitor)
    deadline = time.time() + 180
    state = _state(url)
    while not state.get("over") and time.time() < deadline and monitor.poll() is None:
        time.sleep(0.5)
        state = _state(url)
    assert state.get("over"), f"the replay did not end: {state.get('status')}"
    return url, state


def _state(url: str) -> dict:
    with urllib.request.urlopen(url + "state", timeout=REQUEST_TIMEOUT_S) as response:
        return json.loads(response.read())


def _page(url: str) -> str:
    with urllib.request.urlopen(url, timeout=REQUEST_TIMEOUT_S) as response:
        return response.read().decode()


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (Debian package chromium; .ci/run installs it)")
def test_the_page_shows_the_broomstick_and_the_overpull_alarm_and_stays_up_after_the_replay(tmp_path):
    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is in the test extra")
    # The tubing's weight as its tubular file gives it (the friction fitted alone): F-4 then fits a
    # cased-hole factor below the published range, which the page must caveat.
    monitor = _hookload("monitor", str(F4), "--replay-speed", "3000", "--port", "0", "--quiet",
                        "--inject", "100@2316", "--set", 'calibration.fit=["cased_hole"]',
                        "--out", str(tmp_path / "live"))
    try:
        url, state = _replayed(monitor)
        said = [monitor.stdout.readline()]   # the alarm, then the end of the replay (the page's words)
        while said[-1] and not said[-1].startswith("replay over"):
            said.append(monitor.stdout.readline())
        assert said[-1].strip() == state["over"], said
        assert len(state["pulls"]) == 41
        assert [e["pull"] for e in state["events"] if e.get("alarm") == "overpull"] == [20]
        outside = [e for e in state["events"] if e["kind"] == "pull" and not e["verdict"].startswith("inside the band")]
        assert outside, "no pull outside its band: the words below are not tried"
        for event in outside:   # above or below, by how much, and the alarm or why none
            side = "above" if event["measured_kN"] > event["predicted_kN"] else "below"
            assert f"{abs(event['beyond_band_kN']):.1f} kN {side} the band" in event["message"], event
            assert "alarm" in event["message"], event
        assert "overpull alarm" in next(e for e in state["events"] if e["kind"] == "pull" and e["pull"] == 20)["message"]
        assert {item["name"].split(" (")[0] for item in state["setup"]} == {"out-of-slips level", "sheave efficiency", "travelling equipment"}
        trace = state["trace"]   # the last 20 min: F-4's string picked up at 22:45 with the block still, no pull
        highest = trace["time_s"][max(range(len(trace["time_s"])), key=lambda i: trace["hook_load_kN"][i] or 0)]
        assert [m["kind"] for m in state["moves"] if m["start_s"] <= highest <= m["end_s"]] == ["hanging, block still"]
        assert "in slips" in {move["kind"] for move in state["moves"]}
        with _browser_page(playwright, url, viewport={"width": 1400, "height": 1000}) as page:
            page.wait_for_selector("#connection.over", timeout=PAGE_WAIT_MS)
            page.wait_for_selector("#broomstick .main-svg", timeout=PAGE_WAIT_MS)
            page.wait_for_selector("#alarms tbody tr.alarm", timeout=PAGE_WAIT_MS)
            assert "overpull on pull 20" in page.inner_text("#alarms tbody")
            points = page.locator("#broomstick .scatterlayer .trace").nth(-2).locator(".point")
            assert points.count() == 41
            assert "replay over" in page.inner_text("#status")
            assert "until the monitor is stopped (Ctrl-C)" in page.inner_text("#status")
            assert "out-of-slips level" in page.inner_text("#setup")
            assert page.locator("#trace .shapelayer path").count() > 0, "no move shaded on the hook-load trace"
            # the friction factor per pull, against depth and time, and no trend alarm on F-4 as it is
            page.wait_for_selector("#friction .main-svg", timeout=PAGE_WAIT_MS)
            assert _friction_points(page) == [41, 41]
            assert state["friction"]["alarm_pull"] is None and page.locator("#friction-alarm").is_hidden()
            fitted = state["factors"][0]
            assert page.locator("#fit-caveat").is_visible() == (not fitted["inside"])
            assert not fitted["inside"], "F-4's cased-hole fit alone (about 0.03) is below 0.10: the caveat is not tried"
            page.click("#fit-caveat summary")
            assert "docs/field/README.md" in page.inner_text("#fit-caveat")
            ARTEFACTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(ARTEFACTS / "monitor_page.png"), full_page=True)
        assert monitor.poll() is None, "the monitor stopped by itself after the replay"
        assert "Trip monitor" in _page(url) and _state(url)["over"] == state["over"]
    finally:
        monitor.send_signal(signal.SIGINT)
        out, err = monitor.communicate(timeout=180)   # a guard against a hang: a loaded machine took over 30 s
    assert monitor.returncode == 0, err
    assert "41 pulls forecast, 1 alarm(s)" in out
    events = [json.loads(line) for line in (tmp_path / "live" / "events.jsonl").read_text().splitlines()]
    assert [e["id"] for e in events if e.get("alarm") == "overpull"] == ["overpull-20"]
    assert [e["alarm"] for e in events if e["kind"] == "alarm"] == ["overpull"]
    # the string taken on the hook and set back without a pull (F-4's 1355 kN at 22:45): a note, not a forecast
    assert [e["from_utc"][11:19] for e in events if e["id"].startswith("move-")] == ["19:41:00", "19:49:20", "22:45:00"]
    assert any("hook load up to 1355 kN; not a pull, so not forecast" in e["message"] for e in events)


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (Debian package chromium; .ci/run installs it)")
def test_the_page_marks_the_hole_depth_of_a_named_restriction_on_the_broomstick(tmp_path):
    """F-9's tubing trip with a ledge injected (tests/restriction_log.py), replayed: the
    restriction alarm's hole depth is drawn across the broomstick with its kind; without a
    restriction alarm, nothing is."""
    from hookload.field.forecast import one_pull_ahead, prepare
    from hookload.field.pulls import find_pulls
    from hookload.field.trip import load_trip
    from restriction_log import LEDGE, log_with

    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is in the test extra")
    trip = load_trip(ROOT / "scenarios" / "trips" / "F-9_tubing.toml")
    pulls, slips = find_pulls(trip)
    log = log_with(trip, one_pull_ahead(prepare(trip, pulls, slips), []), LEDGE, tmp_path / "ledge.csv", tmp_path)
    monitor = _hookload("monitor", str(ROOT / "scenarios" / "trips" / "F-9_tubing.toml"), "--log", str(log),
                        "--replay-speed", "20000", "--port", "0", "--quiet", "--out", str(tmp_path / "live"))
    try:
        url, state = _replayed(monitor)
        [named] = [e for e in state["events"] if e.get("alarm") == "restriction"]
        assert named["kind"] == "ledge" and named["depth_m"] is not None
        with _browser_page(playwright, url, viewport={"width": 1400, "height": 1000}) as page:
            page.wait_for_selector("#connection.over", timeout=PAGE_WAIT_MS)
            page.wait_for_selector("#broomstick .main-svg", timeout=PAGE_WAIT_MS)
            mark = page.locator("#broomstick .annotation-text")
            assert mark.count() == 1 and mark.text_content() == f"likely ledge, {named['depth_m']:.1f} m MD"
            assert page.locator("#broomstick .shapelayer path").count() == 1
    finally:
        monitor.send_signal(signal.SIGINT)
        out, err = monitor.communicate(timeout=180)
    assert monitor.returncode == 0, err


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (Debian package chromium; .ci/run installs it)")
def test_the_page_draws_the_friction_trend_as_pulls_arrive_and_its_alarm_when_the_friction_rises(tmp_path):
    """F-4 with its friction factor raised by half from the seventh pull on (the load the model
    adds, tests/restriction_log.py), followed as its log grows in two halves: the page's friction
    plot has the pulls of the first half, then every pull's factor against depth and time with the
    trend alarm marked, units and a legend; the alarm is raised once, within two pulls of the rise."""
    from hookload.field.forecast import one_pull_ahead, prepare
    from hookload.field.pulls import find_pulls
    from hookload.field.trip import load_trip
    from restriction_log import log_with_friction_rise

    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is in the test extra")
    trip = load_trip(F4)
    data = prepare(trip, *find_pulls(trip))
    risen = log_with_friction_rise(data, one_pull_ahead(data, []), 6, 0.5, ROOT / "data" / "volve" / "F-4" /
                                   "F-4_tripout_20161004T1725.csv", tmp_path / "risen.csv", tmp_path)
    lines = risen.read_text().splitlines(keepends=True)
    half = len(lines) // 2
    log = tmp_path / "growing.csv"
    log.write_text("".join(lines[:half]))
    monitor = _hookload("monitor", str(F4), "--log", str(log), "--follow", "--poll", "0.1", "--port", "0", "--quiet",
                        "--out", str(tmp_path / "live"))
    try:
        url = _page_address(monitor)
        state = _state_when(url, lambda s: f"{half - 1} rows read" in s.get("status", ""))
        first = len(state["pulls"])
        assert 6 < first < 41 and len(state["friction"]["pulls"]) == first
        with _browser_page(playwright, url, viewport={"width": 1400, "height": 1000}) as page:
            page.wait_for_selector("#friction .main-svg", timeout=PAGE_WAIT_MS)
            assert _friction_points(page) == [first, first]
            with log.open("a") as handle:
                handle.write("".join(lines[half:]))
            page.wait_for_function("() => document.querySelector('#friction .subplot.xy .scatterlayer .trace')"
                                   ".querySelectorAll('.point').length === 41", timeout=PAGE_WAIT_MS)
            state = _state_when(url, lambda s: len(s["pulls"]) == 41)
            page.wait_for_function(f"() => Number(document.body.dataset.version) >= {state['version']}",
                                   timeout=PAGE_WAIT_MS)
            trend = state["friction"]
            [raised] = [e for e in state["events"] if e.get("alarm") == "friction_trend"]
            assert 0 <= raised["pull"] - data.pulls[6].number <= 2, raised["message"]
            assert len(trend["pulls"]) == 41 and trend["alarm_pull"] is not None
            assert _friction_points(page) == [41, 41]
            assert page.inner_text("#friction-alarm") == raised["message"]
            assert "friction trend" in page.inner_text("#alarms tbody")
            legend = [t.text_content() for t in page.locator("#friction .legend .legendtext").all()]
            for words in ("factor fitted on the pull, +/- 2 sd", "baseline (first 6 pulls)",
                          "baseline +/- its scatter", f"trend alarm (pull {trend['alarm_pull']})"):
                assert any(entry.startswith(words) for entry in legend), legend
            titles = [t.text_content() for t in page.locator("#friction .g-xtitle, #friction .g-x2title, "
                                                             "#friction .g-ytitle").all()]
            assert titles == ["bit depth at the pull's start (m MD)", "log time of the pull's start (UTC)",
                              "cased hole friction factor (-)"], titles
            ARTEFACTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(ARTEFACTS / "monitor_friction_trend.png"), full_page=True)
    finally:
        monitor.send_signal(signal.SIGINT)
        out, err = monitor.communicate(timeout=180)
    assert monitor.returncode == 0, err
    events = [json.loads(line) for line in (tmp_path / "live" / "events.jsonl").read_text().splitlines()]
    assert [e["id"] for e in events if e.get("alarm") == "friction_trend"] == ["friction_trend"]


def _friction_points(page) -> list[int]:
    """The pulls' factors drawn on the friction plot: against depth, against time."""
    return [page.locator(f"#friction .subplot.{axes} .scatterlayer .trace").first.locator(".point").count()
            for axes in ("xy", "x2y")]


def _state_when(url: str, ready) -> dict:
    """The page's state once ``ready(state)`` (at most 180 s, polled)."""
    deadline = time.time() + 180
    state = _state(url)
    while not ready(state) and time.time() < deadline:
        time.sleep(0.3)
        state = _state(url)
    assert ready(state), f"not reached: {state.get('status')}"
    return state


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (Debian package chromium; .ci/run installs it)")
def test_a_page_without_alarms_says_so_and_a_stopped_monitor_is_told_apart_from_a_lost_one():
    import socket
    import threading

    from hookload.monitor.server import Board, server

    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is in the test extra")
    board = Board()
    board.publish({"trip": "F-4", "status": "replay over at 2016-10-04T22:53:00 UTC (log time)", "over": "over",
                   "pulls": [], "events": [{"kind": "pull", "id": "pull-1", "log_time_utc": "2016-10-04T17:40:00",
                                            "message": "pull 1 from 2573.9 m"}], "settings": [], "setup": []})
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(8)
    page_server = server(board, "127.0.0.1", 0)
    serving = threading.Thread(target=page_server.run, kwargs={"sockets": [sock]}, daemon=True)
    serving.start()
    try:
        with _browser_page(playwright, f"http://127.0.0.1:{sock.getsockname()[1]}/") as page:
            page.wait_for_selector("#connection.over", timeout=PAGE_WAIT_MS)
            assert page.inner_text("#alarms tbody").strip() == "no alarms"
            assert "none needed" in page.inner_text("#setup")
            page_server.should_exit = True
            serving.join(30)
            page.wait_for_selector("#connection.stopped", timeout=PAGE_WAIT_MS)
            assert "final state" in page.inner_text("#connection")
    finally:
        page_server.should_exit = True
        serving.join(30)
        sock.close()


def test_a_followed_log_without_a_hook_load_ends_the_monitor_and_its_page_with_one_line(tmp_path):
    source = (ROOT / "data" / "volve" / "F-9" / "F-9_tripout_20160929T1115.csv").read_text().splitlines()
    columns = source[0].split(",")
    keep = [i for i, name in enumerate(columns) if not name.startswith("hook_load")]
    log = tmp_path / "no_hook_load.csv"
    log.write_text("".join(",".join(line.split(",")[i] for i in keep) + "\n" for line in source[:50]))
    monitor = _hookload("monitor", str(ROOT / "scenarios" / "trips" / "F-9_tubing.toml"), "--follow", "--port", "0",
                        "--log", str(log), "--out", str(tmp_path / "live"))
    out, err = monitor.communicate(timeout=60)
    assert monitor.returncode == 2, out + err
    assert err.strip().splitlines() == [f"error: {log}: has no hook_load; accepted: a log with the channels hook_load, "
                                        "block_position and bit_depth (the trip's log.mnemonics name them)"]
