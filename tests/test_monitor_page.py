"""``hookload monitor`` as a user runs it: F-4 replayed into a growing file gives the offline
forecast's table byte for byte, and with a synthetic overpull its page, loaded in a real
browser (Debian's Chromium driven by Playwright), shows the broomstick and the alarm.  The
screenshot is kept in build/test-artefacts/monitor_page.png."""
from __future__ import annotations

import json
import os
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


def _state(url: str) -> dict:
    with urllib.request.urlopen(url + "state", timeout=5) as response:
        return json.loads(response.read())


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (Debian package chromium; .ci/run installs it)")
def test_the_page_shows_the_broomstick_and_the_overpull_alarm_in_a_browser(tmp_path):
    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is in the test extra")
    monitor = _hookload("monitor", str(F4), "--replay-speed", "3000", "--follow", "--port", "0", "--quiet",
                        "--inject", "100@2316", "--out", str(tmp_path / "live"))
    try:
        line = monitor.stdout.readline()
        assert line.startswith("page: http://127.0.0.1:"), line + monitor.stderr.read()
        url = line.split()[1]
        deadline = time.time() + 120
        while time.time() < deadline:
            state = _state(url)
            if len(state.get("pulls", [])) == 41:
                break
            time.sleep(0.5)
        assert [e["pull"] for e in state["events"] if e.get("alarm") == "overpull"] == [20]
        with playwright.sync_playwright() as driver:
            browser = driver.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(url)
            page.wait_for_selector("#connection.live", timeout=20000)
            page.wait_for_selector("#broomstick .main-svg", timeout=20000)
            page.wait_for_selector("#alarms tbody tr.alarm", timeout=20000)
            assert "overpull on pull 20" in page.inner_text("#alarms tbody")
            points = page.locator("#broomstick .scatterlayer .trace").nth(-2).locator(".point")
            assert points.count() == 41
            assert "41 pulls forecast" in page.inner_text("#status")
            ARTEFACTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(ARTEFACTS / "monitor_page.png"), full_page=True)
            browser.close()
    finally:
        monitor.send_signal(signal.SIGINT)
        out, err = monitor.communicate(timeout=180)   # a guard against a hang: a loaded machine took over 30 s
    assert monitor.returncode == 0, err
    assert "41 pulls forecast" in out
    events = [json.loads(line) for line in (tmp_path / "live" / "events.jsonl").read_text().splitlines()]
    assert [e["id"] for e in events if e.get("alarm") == "overpull"] == ["overpull-20"]
    # the replay over, the log stops growing: said once, and nothing else is raised
    assert {e["alarm"] for e in events if e["kind"] == "alarm"} <= {"overpull", "stalled"}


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
