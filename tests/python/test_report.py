"""`proprio report` in a real headless browser (Debian's chromium): the page loads offline
without a console error, its plots and 3-D views hold what the recordings hold, and a
screenshot of it is not blank."""

import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from conftest import run_cli


def chromium():
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if not path:
        pytest.skip("chromium is not installed (scripts/install-deps.sh installs it): "
                    "the report's browser tests are skipped")
    return path


def browse(page, tmp_path, *args):
    """Runs headless chromium on the page; returns (stdout, stderr)."""
    p = subprocess.run([chromium(), "--headless", "--no-sandbox", "--disable-gpu",
                        "--user-data-dir=" + str(tmp_path / "profile"), "--enable-logging=stderr",
                        "--v=0", *args, "file://" + str(page)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout, p.stderr


def console_problems(stderr):
    return [line for line in stderr.splitlines()
            if "CONSOLE" in line and re.search(r"Uncaught|Refused|Error", line)]


def detected_events(d):
    out, _ = run_cli("detect", "--data", d)
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def truth_events(d):
    with open(os.path.join(d, "samples.csv")) as f:
        header = f.readline().strip().split(",")
        col = header.index("event")
        return len({int(line.split(",")[col]) for line in f} - {0})


@pytest.fixture(scope="module")
def report(tmp_path_factory, mixed_dir, panda_dir):
    out = tmp_path_factory.mktemp("report") / "report.html"
    run_cli("report", "--data", mixed_dir, "--out", out)
    return out


def test_the_page_is_self_contained(report):
    html = report.read_text()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", html)
    assert "https://" not in html
    assert "Content-Security-Policy" in html and "default-src 'none'" in html


def test_the_page_draws_what_the_recording_holds(report, tmp_path, mixed_dir):
    dom, stderr = browse(report, tmp_path, "--dump-dom")
    assert console_problems(stderr) == []
    body = re.search(r"<body([^>]*)>", dom).group(1)
    assert 'data-ready="1"' in body and 'data-errors="0"' in body
    assert 'data-recordings="1"' in body
    events = detected_events(mixed_dir)
    section = re.search(r'<section class="recording"([^>]*)>', dom).group(1)
    assert 'data-events="%d"' % len(events) in section
    assert 'data-traces="7"' in section
    assert len(re.findall(r'<polyline class="trace"', dom)) == 7
    assert len(re.findall(r'<polyline class="band"', dom)) == 2 * 7
    # The whole recording in view: each event shaded on every joint's panel, each true contact
    # once on the truth strip.
    assert len(re.findall(r'<rect[^>]*class="event"', dom)) == 7 * len(events)
    assert len(re.findall(r'<rect[^>]*class="truth"', dom)) == truth_events(mixed_dir)
    views = re.findall(r'<canvas class="scene"[^>]*data-drawn="(\d+)"', dom)
    assert len(views) == min(len(events), 60) and all(int(v) > 5 for v in views)
    for table in ("summary-detection", "summary-localization", "summary-classes", "summary-paper"):
        assert 'class="%s"' % table in dom
    # Each estimate's rise and what it says.
    assert re.search(r"rise \d+ ms \((hard|soft) by the rise\)", dom)


def test_a_screenshot_is_not_blank(report, tmp_path):
    shot = tmp_path / "shot.png"
    _, stderr = browse(report, tmp_path, "--hide-scrollbars", "--window-size=1280,2400",
                       "--screenshot=" + str(shot))
    assert console_problems(stderr) == []
    from PIL import Image
    image = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert image.shape[0] >= 2000 and image.shape[1] >= 1200
    assert image.std() > 20.0  # text, plots and views, not one colour
    colours = len(np.unique(image.reshape(-1, 3)[::7], axis=0))
    assert colours > 100


def test_several_recordings_give_per_scenario_tables_and_events_can_come_from_a_file(
        tmp_path, mixed_dir, panda_dir):
    # Events from `proprio localize` (point, force) shown instead of detecting.
    events, _ = run_cli("localize", "--data", mixed_dir)
    (tmp_path / "ev.jsonl").write_text(events)
    out = tmp_path / "from_file.html"
    run_cli("report", "--data", mixed_dir, "--events", tmp_path / "ev.jsonl", "--out", out)
    dom, stderr = browse(out, tmp_path, "--dump-dom")
    assert console_problems(stderr) == [] and 'data-errors="0"' in dom
    n = len([line for line in events.splitlines() if line.strip()])
    assert 'data-events="%d"' % n in dom
    # Two scenarios of one robot: a row per scenario and one for all.
    run_cli("simulate", "--scenario", "hard_static", "--duration", 15, "--seed", 3,
            "--out", tmp_path / "hs")
    two = tmp_path / "two.html"
    run_cli("report", "--data", mixed_dir, tmp_path / "hs", "--out", two)
    dom, stderr = browse(two, tmp_path, "--dump-dom")
    assert console_problems(stderr) == [] and 'data-recordings="2"' in dom
    detection = re.search(r'<table class="summary-detection">(.*?)</table>', dom).group(1)
    groups = re.findall(r'<tr><td class="l">([^<]+)</td>', detection)
    assert groups == ["hard_static", "mixed", "all"]
    # Another robot in the same report is refused, and nothing is written.
    p = subprocess.run([os.environ["PROPRIO_CLI"], "report", "--data", mixed_dir, panda_dir,
                        "--out", str(tmp_path / "mixed_robots.html")], capture_output=True,
                       text=True)
    assert p.returncode != 0 and "one robot per report" in p.stderr
    assert not (tmp_path / "mixed_robots.html").exists()


def test_bad_events_are_named_and_nothing_is_written(tmp_path, mixed_dir):
    (tmp_path / "bad.jsonl").write_text('{"t_start": 1.0, "t_end": 2.0}\n{"t_start": "x"}\n')
    out = tmp_path / "r.html"
    p = subprocess.run([os.environ["PROPRIO_CLI"], "report", "--data", mixed_dir, "--events",
                        str(tmp_path / "bad.jsonl"), "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode != 0
    assert "bad.jsonl:2: 't_start' is not a number" in p.stderr
    assert not out.exists()
    # A negative rise on an event with a point.
    (tmp_path / "rise.jsonl").write_text(
        '{"t_start": 1.0, "t_end": 2.0, "point": [0, 0, 1], "force": [1, 0, 0], "rise_s": -0.1}\n')
    p = subprocess.run([os.environ["PROPRIO_CLI"], "report", "--data", mixed_dir, "--events",
                        str(tmp_path / "rise.jsonl"), "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "rise.jsonl:1: 'rise_s' -0.1 is negative" in p.stderr
    assert not out.exists()


def test_demo_writes_a_report_and_prints_its_path(tmp_path):
    out = tmp_path / "demo.html"
    stdout, _ = run_cli("demo", "--duration", 15, "--report", out)
    assert "report: wrote %s" % out in stdout
    dom, stderr = browse(out, tmp_path, "--dump-dom")
    assert console_problems(stderr) == [] and 'data-ready="1"' in dom
