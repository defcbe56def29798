"""The same figures from Python as from the CLI on the same recording."""

import json

import numpy as np
import pytest

import proprio


def read_trace(path, dof):
    data = np.genfromtxt(path, delimiter=",", names=True)
    tau = np.column_stack([data["tau_ext%d" % j] for j in range(1, dof + 1)])
    return data["t"], tau, data["in_collision"].astype(bool), data["link"].astype(int)


def jsonl(text):
    return [json.loads(line) for line in text.splitlines() if line.strip()]


@pytest.mark.parametrize("which,extra", [("mixed", []), ("panda", ["--estimator", "robot"])])
def test_detect_matches_the_cli(which, extra, cli, tmp_path, mixed_dir, panda_dir):
    d = {"mixed": mixed_dir, "panda": panda_dir}[which]
    events_file, trace_file = tmp_path / "events.jsonl", tmp_path / "trace.csv"
    cli("detect", "--data", d, "--events", events_file, "--trace", trace_file,
        "--trace-digits", 17, *extra)
    rec = proprio.Recording.load(d)
    kw = {"estimator": "robot"} if extra else {}
    result = proprio.detect(rec, **kw)
    assert len(result.events) > 0
    assert result.events_json() == jsonl(events_file.read_text())
    t, tau, in_collision, link = read_trace(trace_file, rec.meta["joints"])
    np.testing.assert_allclose(t, rec.t, rtol=0, atol=5e-7)  # the trace writes t with %.6f
    assert np.max(np.abs(result.tau_ext - tau)) <= 1e-12
    np.testing.assert_array_equal(result.in_collision, in_collision)
    np.testing.assert_array_equal(result.link, link)


def test_monitor_run_on_arrays_equals_detect(mixed_dir, iiwa):
    rec = proprio.Recording.load(mixed_dir)
    offline = proprio.detect(rec)
    monitor = proprio.CollisionMonitor(iiwa)
    streamed = monitor.run(np.array(rec.t), np.array(rec.q), np.array(rec.dq),
                           np.array(rec.tau))
    assert streamed.events_json() == offline.events_json()
    np.testing.assert_array_equal(streamed.tau_ext, offline.tau_ext)
    # ... and sample by sample through update(), the state carried between calls.
    single = proprio.CollisionMonitor(iiwa)
    started = []
    for i in range(len(rec)):
        out = single.update(rec.t[i], rec.q[i], rec.dq[i], rec.tau[i])
        if out.transition == "started":
            started.append(out.event.t_start)
        if i == 5000:
            np.testing.assert_array_equal(out.tau_ext, offline.tau_ext[i])
    assert started == [e.t_start for e in offline.events]


def test_localize_matches_the_cli(cli, mixed_dir):
    stdout, _ = cli("localize", "--data", mixed_dir)
    rec = proprio.Recording.load(mixed_dir)
    result = proprio.localize(rec)
    assert result.events_json() == jsonl(stdout)
    assert any(e.valid for e in result.estimates)
    assert 0.0 <= result.figures["link_accuracy"] <= 1.0
    assert 0.0 <= result.figures["point_within_2sd"] <= 1.0


def test_localize_track_matches_the_cli(cli, mixed_dir):
    stdout, _ = cli("localize", "--method", "track", "--data", mixed_dir)
    rec = proprio.Recording.load(mixed_dir)
    result = proprio.localize(rec, method="track")
    assert result.events_json() == jsonl(stdout)
    valid = [e for e in result.estimates if e.valid]
    assert valid
    for e in valid:
        assert e.link_set and all(1 <= k <= 7 for k in e.link_set)
        assert np.all(np.isfinite(e.point_link))


def test_localize_track_reports_two_contacts(cli, tmp_path, iiwa):
    rec = proprio.simulate(iiwa, scenario="two_push", duration_s=40, seed=6)
    rec.save(str(tmp_path / "two"))
    stdout, _ = cli("localize", "--method", "track", "--data", tmp_path / "two")
    result = proprio.localize(rec, method="track")
    assert result.events_json() == jsonl(stdout)
    several = [e for e in result.estimates if e.contacts]
    assert several
    for e in several:
        assert [c["id"] for c in e.contacts] == [1, 2]
        assert e.contacts[0]["t_start"] <= e.contacts[1]["t_start"]
        assert np.all(np.isfinite(e.contacts[1]["point"])) == e.separable
    assert all(not e.contacts for e in result.estimates if e.valid and e not in several)


def test_simulate_writes_what_the_cli_writes(cli, tmp_path, iiwa):
    cli("simulate", "--scenario", "hard_dynamic", "--duration", 4, "--seed", 21,
        "--out", tmp_path / "cli")
    rec = proprio.simulate(iiwa, scenario="hard_dynamic", duration_s=4, seed=21)
    rec.save(str(tmp_path / "py"))
    for name in ("samples.csv", "meta.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()


def test_randomized_simulation_records_what_it_drew(iiwa):
    rec = proprio.simulate(iiwa, scenario="free", duration_s=2, seed=4, randomize=True)
    drawn = rec.meta["randomization"]
    assert "mass_error" in drawn and drawn["torque_noise"] > 0.0
