"""Recordings: views without copies, round trips, and errors that name the file and place."""

import gc
import shutil

import numpy as np
import pytest

import proprio


def test_sample_arrays_are_views_of_the_recording(mixed_dir, tmp_path):
    rec = proprio.Recording.load(mixed_dir)
    n = rec.meta["joints"]
    assert rec.q.shape == (len(rec), n) and rec.t.shape == (len(rec),)
    for a in (rec.t, rec.q, rec.dq, rec.tau, rec.traj):
        assert not a.flags.owndata  # memory of the C++ recording, not a copy
    assert np.shares_memory(rec.q, rec.tau) is False
    # Writing through a view changes the recording itself: what save() writes.
    rec.tau[7, 2] = 123.25
    rec.q[7, 0] = -0.5
    rec.save(str(tmp_path / "edited"))
    again = proprio.Recording.load(str(tmp_path / "edited"))
    assert again.tau[7, 2] == 123.25 and again.q[7, 0] == -0.5
    assert again.tau[8, 2] == rec.tau[8, 2]


def test_a_view_keeps_its_recording_alive(mixed_dir):
    rec = proprio.Recording.load(mixed_dir)
    expected = float(np.sum(rec.q))
    q = rec.q
    del rec
    gc.collect()
    assert float(np.sum(q)) == expected


def test_from_arrays_round_trip(tmp_path, iiwa):
    t = np.arange(500) * 1e-3
    q = np.tile(np.linspace(-0.5, 0.5, 7), (500, 1))
    tau = np.random.default_rng(1).normal(size=(500, 7))
    meta = {"robot": "iiwa14", "joints": 7, "rate_hz": 1000.0, "source": "robot"}
    rec = proprio.Recording.from_arrays(meta, t, q, tau)
    assert rec.dq is None and rec.truth is None
    rec.save(str(tmp_path / "r"))
    back = proprio.Recording.load(str(tmp_path / "r"))
    np.testing.assert_array_equal(back.q, q)
    np.testing.assert_allclose(back.tau, tau, rtol=1e-15, atol=0)
    assert back.meta["source"] == "robot"


def test_ground_truth_as_arrays(mixed_dir):
    rec = proprio.Recording.load(mixed_dir)
    truth = rec.truth
    assert truth["contact"].dtype == bool and truth["contact"].any()
    contact = truth["contact"]
    assert np.all(truth["link"][contact] >= 1)
    assert np.all(np.isnan(truth["point"][~contact]))
    assert set(truth["hardness"]) <= {"", "hard", "soft"}


def test_a_bad_value_is_named_with_file_line_and_column(mixed_dir, tmp_path):
    bad = tmp_path / "bad"
    shutil.copytree(mixed_dir, bad)
    lines = (bad / "samples.csv").read_text().splitlines()
    fields = lines[3].split(",")
    fields[2] = "abc"
    lines[3] = ",".join(fields)
    (bad / "samples.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(proprio.Error) as e:
        proprio.Recording.load(str(bad))
    assert "samples.csv:4:3" in str(e.value) and "abc" in str(e.value)
    with pytest.raises(proprio.Error, match="meta.json"):
        proprio.Recording.load(str(tmp_path / "missing"))


def test_from_arrays_refuses_wrong_shapes_and_time(iiwa):
    meta = {"robot": "iiwa14", "joints": 7, "rate_hz": 1000.0, "source": "robot"}
    t = np.arange(10) * 1e-3
    with pytest.raises(ValueError, match=r"q: expected shape \(10, 7\), got \(10, 6\)"):
        proprio.Recording.from_arrays(meta, t, np.zeros((10, 6)), np.zeros((10, 7)))
    with pytest.raises(ValueError, match="strictly increase"):
        proprio.Recording.from_arrays(meta, t[::-1].copy(), np.zeros((10, 7)), np.zeros((10, 7)))
    with pytest.raises(proprio.Error):
        proprio.Recording.from_arrays(dict(meta, joints=0), t, np.zeros((10, 7)),
                                      np.zeros((10, 7)))
