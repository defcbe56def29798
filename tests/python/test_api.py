"""The rest of the interface: errors, statuses, options, localizers, dynamics, the GIL."""

import threading
import time

import numpy as np
import pytest

import proprio


def test_library_errors_carry_the_message():
    with pytest.raises(proprio.Error, match="iiwa14, panda"):
        proprio.RobotModel.load("nosuchrobot")
    assert issubclass(proprio.Error, RuntimeError)


def test_a_urdf_with_a_missing_mesh_loads_and_says_so(tmp_path, monkeypatch):
    inertial = ('<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" '
                'iyz="0" izz="0.01"/></inertial>')
    (tmp_path / "arm.urdf").write_text(
        f'<robot name="arm"><link name="base">{inertial}</link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit effort="10" velocity="1" lower="-1" upper="1"/></joint>'
        f'<link name="l1">{inertial}<collision><geometry>'
        '<mesh filename="package://arm_description/meshes/l1.stl"/></geometry></collision>'
        '</link></robot>')
    model = proprio.RobotModel.load(str(tmp_path / "arm.urdf"))
    assert model.dof == 1
    assert len(model.notes) == 1 and "l1.stl' not found" in model.notes[0]
    # A package named in ROS_PACKAGE_PATH itself: its mesh is found (an empty STL: no vertices).
    package = tmp_path / "ws" / "arm_description"
    (package / "meshes").mkdir(parents=True)
    (package / "meshes" / "l1.stl").write_bytes(b"\0" * 84)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(package))
    model = proprio.RobotModel.load(str(tmp_path / "arm.urdf"))
    assert "does not read as an STL file" in model.notes[0]
    assert proprio.RobotModel.load("iiwa14").notes == []


def test_options_are_checked(iiwa):
    with pytest.raises(TypeError, match="no option 'treshold'"):
        proprio.CollisionMonitor(iiwa, treshold=1.0)
    with pytest.raises(proprio.Error, match="estimator"):
        proprio.CollisionMonitor(iiwa, estimator="kalman")
    with pytest.raises(proprio.Error, match="3 thresholds given"):
        proprio.CollisionMonitor(iiwa, thresholds=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="at most 12 joints"):
        proprio.MonitorOptions(thresholds=np.ones(13))
    options = proprio.MonitorOptions(observer_gain=80.0, adaptive=True)
    monitor = proprio.CollisionMonitor(iiwa, options, release_ratio=0.5)
    assert monitor.options.observer_gain == 80.0 and monitor.options.release_ratio == 0.5
    assert monitor.options.adaptive is True
    np.testing.assert_array_equal(monitor.options.thresholds, iiwa.default_thresholds)


def test_the_adaptive_offset_is_what_the_detector_removed(iiwa):
    """The robot's estimate passed through, a constant offset on joint 2: after the warm-up the
    output's offset is that offset and the thresholds are the floor; without adaptive
    thresholds there is no offset."""
    monitor = proprio.CollisionMonitor(iiwa, estimator="robot", adaptive=True)
    q, z = np.zeros(7), np.zeros(7)
    ext = np.zeros(7)
    ext[1] = 0.7
    for k in range(4000):
        out = monitor.update(k * 0.001, q, z, z, ext)
    assert out.ok and not out.in_collision
    np.testing.assert_allclose(out.offset, ext, atol=1e-9)
    np.testing.assert_allclose(out.thresholds, 0.005 * iiwa.torque_limit, rtol=1e-9)
    plain = proprio.CollisionMonitor(iiwa, estimator="robot", adaptive=False)
    assert plain.update(0.0, q, z, z, ext).offset is None


def test_a_reaction_holds_the_adaptive_thresholds_at_the_fixed_ones(iiwa):
    """set_reacting(True) after a sample: the adaptive thresholds are bounded by the fixed ones
    (a reaction moves the arm otherwise than they were learned on); without it they are the
    learned floor."""
    q, z = np.zeros(7), np.zeros(7)
    monitors = [proprio.CollisionMonitor(iiwa, estimator="robot", adaptive=True) for _ in "ab"]
    for k in range(4000):
        for m in monitors:
            out = m.update(k * 0.001, q, z, z, z)
    monitors[0].set_reacting(True)
    held = monitors[0].update(4.0, q, z, z, z)
    free = monitors[1].update(4.0, q, z, z, z)
    np.testing.assert_array_equal(held.thresholds, iiwa.default_thresholds)
    np.testing.assert_allclose(free.thresholds, 0.005 * iiwa.torque_limit, rtol=1e-9)
    assert out.ok


def test_bad_samples_get_a_status_and_leave_the_state(iiwa):
    monitor = proprio.CollisionMonitor(iiwa)
    q, z = np.zeros(7), np.zeros(7)
    S = proprio.Status
    assert monitor.update(0.0, q, z, z).status in (S.OK, S.WARMING_UP)
    nan = z.copy()
    nan[3] = np.nan
    out = monitor.update(0.001, q, z, nan)
    assert out.status == S.NON_FINITE and not out.ok and out.status_text == "non-finite value"
    assert monitor.update(0.0, q, z, z).status == S.NON_INCREASING_TIME
    # The rejected sample at 1 ms did not enter the state: 0.5 ms is after the last accepted.
    assert monitor.update(0.0005, q, z, z).ok
    with pytest.raises(ValueError, match=r"q: expected shape"):
        monitor.update(0.003, np.zeros(6), z, z)
    result = monitor.run(np.array([0.003, 0.004]), np.zeros((2, 7)), None, np.full((2, 7), 1e308))
    assert list(result.status) == [int(S.IMPLAUSIBLE)] * 2 and result.rejected == 2


def _peak_contacts(rec, dyn):
    """Each labelled event's strongest single-contact sample over 10 N: its index, the true link,
    point, exact joint torque J(p)^T F and force magnitude."""
    truth = rec.truth
    force = np.linalg.norm(np.nan_to_num(truth["force"]), axis=1)
    for e in sorted(set(truth["event"][truth["event"] > 0])):
        idx = np.where((truth["event"] == e) & (truth["n_contacts"] == 1) & (force > 10.0))[0]
        if len(idx) == 0:
            continue
        i = idx[np.argmax(force[idx])]
        link, point = int(truth["link"][i]), truth["point"][i]
        tau = dyn.point_jacobian(rec.q[i], link, point, frame="world").T @ truth["force"][i]
        yield i, link, point, tau, force[i]


def test_surface_localizer_on_the_simulators_contacts(mixed_dir, iiwa):
    """The labelled contact's own torque J(p)^T F in, its link and point out."""
    rec = proprio.Recording.load(mixed_dir)
    dyn = proprio.Dynamics(iiwa)
    loc = proprio.SurfaceLocalizer(iiwa)
    right, errors = 0, []
    for i, link, point, tau, _ in _peak_contacts(rec, dyn):
        est = loc.estimate(rec.q[i], tau)
        assert est.valid
        assert 0.0 <= est.point_sd < 1.0  # the posterior's spread, m
        fitted = dyn.point_jacobian(rec.q[i], est.link, est.point, frame="world").T @ est.force
        assert np.linalg.norm(fitted - tau) <= est.residual * np.linalg.norm(tau) + 1e-9
        p = est.link_probabilities
        assert p.shape == (7,) and abs(p.sum() - 1.0) < 1e-9
        right += est.link == link
        errors.append(np.linalg.norm(est.point - point))
    assert len(errors) >= 3
    assert right >= 0.6 * len(errors) and np.median(errors) < 0.05
    residual, s = loc.link_fits(rec.q[0], np.ones(7))
    assert residual.shape == (7,) and s.shape == (7,)
    for bad in (-0.3, float("nan")):
        with pytest.raises(ValueError, match="friction"):
            loc.link_fits(rec.q[0], np.ones(7), bad)


def test_the_force_prior_shrinks_the_force_by_its_scale(mixed_dir, iiwa):
    """surface.force_scale_n reaches the fit: without a prior the exact torque's force comes
    back; a prior far below the contact's force shrinks it."""
    rec = proprio.Recording.load(mixed_dir)
    dyn = proprio.Dynamics(iiwa)
    assert proprio.LocalizerOptions().surface.force_scale_n == 100.0
    none = proprio.SurfaceLocalizer(
        iiwa, proprio.LocalizerOptions(surface=proprio.SurfaceLocalizerOptions(force_scale_n=0.0)))
    opts = proprio.LocalizerOptions()
    opts.surface.force_scale_n = 0.1  # a nested field set in place reaches the localizer too
    tight = proprio.SurfaceLocalizer(iiwa, opts)
    free, shrunk = [], []
    for i, _, _, tau, force in _peak_contacts(rec, dyn):
        free.append(np.linalg.norm(none.estimate(rec.q[i], tau).force) / force)
        shrunk.append(np.linalg.norm(tight.estimate(rec.q[i], tau).force) / force)
    assert len(free) >= 3
    assert 0.8 < np.median(free) < 1.25
    assert np.median(shrunk) < 0.5


def test_bad_options_are_refused_by_name(iiwa):
    """A NaN or negative option is refused when the localizer is built or the simulation starts,
    naming the field, and a bad noise for set_joint_noise leaves the localizer as it was."""
    for field, value in [("duration_s", float("inf")), ("speed_scale", 0.0),
                         ("torque_noise", float("nan"))]:
        with pytest.raises(proprio.Error, match=field):
            proprio.simulate(iiwa, **{field: value})
    for part, cls, field, value in [
            ("surface", proprio.SurfaceLocalizerOptions, "force_scale_n", float("nan")),
            ("noise", proprio.TorqueNoiseOptions, "relative", -0.1),
            ("surface", proprio.SurfaceLocalizerOptions, "grid_spacing_m", 0.0)]:
        with pytest.raises(proprio.Error, match=f"{part}.{field}"):
            proprio.SurfaceLocalizer(iiwa, proprio.LocalizerOptions(**{part: cls(**{field: value})}))
    with pytest.raises(proprio.Error, match="surface.force_scale_n"):
        proprio.PaperLocalizer(
            iiwa, proprio.LocalizerOptions(surface=proprio.SurfaceLocalizerOptions(force_scale_n=-1.0)))
    rec = proprio.simulate(iiwa, scenario="free", duration_s=0.5, seed=3)
    for horizon in (0.3, float("nan")):
        with pytest.raises(proprio.Error, match="class_horizon_s"):
            proprio.run_learned(rec, options=proprio.LearnedOptions(class_horizon_s=horizon))
    loc = proprio.SurfaceLocalizer(iiwa)
    q = np.array([0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1])
    tau = np.array([4.0, -6.0, 2.0, 5.0, -1.0, 0.5, 0.1])
    before = loc.estimate(q, tau)
    with pytest.raises(proprio.Error, match="sigma_nm"):
        loc.set_joint_noise([0.1, 0.1, float("nan"), 0.1, 0.1, 0.1, 0.1])
    after = loc.estimate(q, tau)
    assert after.link == before.link
    np.testing.assert_array_equal(after.point, before.point)


def test_dynamics_against_numerical_derivatives(iiwa):
    dyn = proprio.Dynamics(iiwa)
    rng = np.random.default_rng(3)
    q = rng.uniform(-1, 1, 7)
    M = dyn.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    np.testing.assert_allclose(dyn.bias(q, np.zeros(7)), dyn.gravity(q), atol=1e-10)
    p_link = np.array([0.02, -0.01, 0.05])
    J = dyn.point_jacobian(q, 5, p_link)
    h = 1e-6
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = h
        pp, Rp = dyn.link_pose(q + dq, 5)
        pm, Rm = dyn.link_pose(q - dq, 5)
        numeric = ((pp + Rp @ p_link) - (pm + Rm @ p_link)) / (2 * h)
        np.testing.assert_allclose(J[:, j], numeric, atol=1e-7)


def test_event_localizer_beside_the_monitor(mixed_dir, iiwa):
    rec = proprio.Recording.load(mixed_dir)
    monitor = proprio.CollisionMonitor(iiwa)
    loc = proprio.EventLocalizer(iiwa, monitor.options.thresholds, rise_observer_gain=40.0)
    finals = []
    for i in range(len(rec)):
        out = monitor.update(rec.t[i], rec.q[i], rec.dq[i], rec.tau[i])
        if loc.update(rec.t[i], rec.q[i], rec.dq[i], rec.tau[i], out) and out.transition == "ended":
            finals.append(loc.estimate)
    assert finals and all(1 <= e.link <= 7 for e in finals if e.valid)
    assert loc.joint_noise is not None and loc.joint_noise.shape == (7,)
    # Each event's rise, streamed, is the one `proprio.localize` measures on the whole recording.
    offline = {round(e.t, 9): e.rise_s for e in proprio.localize(rec).estimates}
    rises = [(offline[round(e.t, 9)], e.rise_s) for e in finals if round(e.t, 9) in offline]
    assert len(rises) >= 3 and sum(np.isfinite(b) for _, b in rises) >= 3
    for a, b in rises:
        assert (np.isnan(a) and np.isnan(b)) or abs(a - b) < 1e-9


def test_event_localizer_streams_the_contact_tracker(mixed_dir, iiwa):
    """method="track": the tracker gets each event's samples as they come; with the offline
    run's noise, the final estimate of an event the offline tracker calls one contact is the
    offline one."""
    rec = proprio.Recording.load(mixed_dir)
    offline = proprio.localize(rec, method="track")
    lo = proprio.LocalizerOptions(noise=proprio.TorqueNoiseOptions(joint_nm=offline.joint_noise))
    monitor = proprio.CollisionMonitor(iiwa)
    loc = proprio.EventLocalizer(iiwa, monitor.options.thresholds, method="track",
                                 measure_noise=False, localizer=lo)
    finals = []
    for i in range(len(rec)):
        out = monitor.update(rec.t[i], rec.q[i], rec.dq[i], rec.tau[i])
        if loc.update(rec.t[i], rec.q[i], rec.dq[i], rec.tau[i], out) and out.transition == "ended":
            finals.append(loc.estimate)
    by_t = {round(e.t, 9): e for e in offline.estimates}
    single = [(by_t[round(e.t, 9)], e) for e in finals
              if round(e.t, 9) in by_t and not by_t[round(e.t, 9)].contacts]
    assert len(single) >= 3
    for a, b in single:
        assert a.link == b.link
        assert np.allclose(a.point, b.point, atol=1e-9)


def test_long_calls_release_the_gil(mixed_dir):
    rec = proprio.Recording.load(mixed_dir)
    ticks = []
    done = threading.Event()

    def work():
        for _ in range(3):
            proprio.detect(rec)
        done.set()

    thread = threading.Thread(target=work)
    start = time.perf_counter()
    thread.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
    thread.join()
    elapsed = time.perf_counter() - start
    # While the C++ loop runs, this thread keeps running Python: thousands of ticks, spread
    # over the whole call (with the GIL held there would be a handful, all at the ends).
    assert elapsed > 0.05 and len(ticks) > 1000
    gaps = np.diff(ticks)
    assert gaps.max() < 0.5 * elapsed


def test_learned_models_classify_the_events(mixed_dir):
    rec = proprio.Recording.load(mixed_dir)
    learned = proprio.run_learned(rec)
    assert learned.contact.shape == (len(rec),) and learned.contact.any()
    assert learned.classes
    for c in learned.classes:
        assert c["hardness"] in ("hard", "soft") and c["event"] >= 1
    with pytest.raises(proprio.Error):
        proprio.run_learned(rec, models_dir="/nonexistent")


def test_reaction_beside_the_monitor(mixed_dir, iiwa):
    """A stop from each collision's announcement, holding the pose it had then; the policy."""
    rec = proprio.Recording.load(mixed_dir)
    monitor = proprio.CollisionMonitor(iiwa)
    reaction = proprio.Reaction(iiwa, strategy="stop", hold_s=0.2)
    assert reaction.options.policy == ["intent=intended:none"]
    starts, held = [], []
    for i in range(len(rec)):
        out = monitor.update(rec.t[i], rec.q[i], rec.dq[i], rec.tau[i])
        cmd = reaction.update(rec.t[i], rec.q[i], rec.dq[i], rec.tau[i], out)
        if out.transition == "started":
            starts.append(i)
            assert cmd.state == "reacting" and cmd.mode == "hold" and cmd.blend == 1.0
            np.testing.assert_array_equal(cmd.q_ref, rec.q[i])
        elif cmd.state == "reacting":
            held.append(cmd.q_ref)
    assert starts and held
    assert reaction.strategy == "stop"
    # The policy on classes, and its rules checked.
    r = proprio.Reaction(iiwa, strategy="reflex", policy=["hardness=soft:admittance", "*:stop"])
    assert r.choose(hardness="soft", intent="accidental") == "admittance"
    assert r.choose(hardness="hard") == "stop"
    assert proprio.Reaction(iiwa, strategy="reflex").choose(intent="intended") == "none"
    with pytest.raises(proprio.Error, match="reaction rule 'hardness=squishy:stop'"):
        proprio.Reaction(iiwa, policy=["hardness=squishy:stop"])
    # A class word no rule can match is refused, not passed to the default strategy.
    with pytest.raises(ValueError, match="hardness: 'hard', 'soft' or None, got 'squishy'"):
        r.classify(1, hardness="squishy")
    with pytest.raises(ValueError, match="intent"):
        r.choose(intent="deliberate")
    with pytest.raises(proprio.Error, match="reaction strategy"):
        proprio.ReactionOptions(strategy="dodge")
    with pytest.raises(ValueError, match="nominal_q"):
        r.update(0.0, np.zeros(7), None, np.zeros(7), out, nominal_q=np.zeros(3))


def test_two_levels_in_python(mixed_dir, iiwa):
    rec = proprio.Recording.load(mixed_dir)
    one = proprio.detect(rec)
    two = proprio.detect(rec, collision_ratio=4.0)
    assert len(one.events) == len(two.events) > 0
    assert all(e.collision for e in one.events)
    assert all(e.collision == (e.peak_ratio > 4.0) for e in two.events)
    assert any(not e.collision for e in two.events) or all(e.peak_ratio > 4.0 for e in two.events)
    levels = [j.get("level") for j in two.events_json()]
    assert levels == ["collision" if e.collision else "contact" for e in two.events]


def test_the_pipeline_gives_what_its_stages_give_alone(mixed_dir, iiwa):
    """CollisionPipeline: the monitor's events and the event localizer's estimates, wired as the
    ROS node wires them; with a reaction its command, and the rise's hardness per event."""
    rec = proprio.Recording.load(mixed_dir)
    p = proprio.CollisionPipeline(iiwa, reaction=proprio.ReactionOptions(strategy="reflex"))
    assert p.method == "threshold+surface" and p.notes == []
    mon = proprio.CollisionMonitor(iiwa)
    loc = proprio.EventLocalizer(iiwa, mon.options.thresholds,
                                 rise_observer_gain=p.monitor_options.observer_gain)
    starts = estimates = reacting = hardness = 0
    for i in range(len(rec)):
        t, q, dq, tau = rec.t[i], rec.q[i], rec.dq[i], rec.tau[i]
        out = p.update(t, q, dq, tau)
        m = mon.update(t, q, dq, tau)
        assert out["monitor"].transition == m.transition
        if m.transition == "started":
            starts += 1
        estimated = loc.update(t, q, dq, tau, m)
        if out["estimated"] != estimated:
            break  # a reaction changes nothing in a recording: the two must agree
        if estimated:
            estimates += 1
            assert out["estimate"].link == loc.estimate.link
        reacting += out["reacting"]
        hardness += out["classified"] and out["classes"]["hardness_from"] == "rise"
        if out["reaction"] is not None:
            assert out["reacting"] == (out["reaction"].mode != "nominal")
        if starts >= 3 and i > 12000:
            break
    assert starts >= 2 and estimates > starts and reacting > 0 and hardness > 0
    with pytest.raises(proprio.Error, match="localization"):
        proprio.CollisionPipeline(iiwa, localization="sometimes")


def test_a_model_that_does_not_fit_is_said(panda_dir, iiwa):
    """A Panda recording run as the iiwa 14 (both 7 joints): detect warns naming the robot and
    the joints; the Panda's own model fits."""
    rec = proprio.Recording.load(panda_dir)
    fit = proprio.check_model_fit(rec, iiwa)
    assert fit["judged"] and not fit["fits"]
    assert "iiwa14 model does not fit" in fit["warning"] and "joint" in fit["warning"]
    assert fit["median_ratio"].max() > 1.0
    with pytest.warns(UserWarning, match="iiwa14 model does not fit"):
        proprio.detect(rec, iiwa)
    own = proprio.check_model_fit(rec)
    assert own["judged"] and own["fits"] and own["warning"] == ""


def test_two_pushes_give_both_contacts_in_the_truth(iiwa):
    rec = proprio.simulate(iiwa, scenario="two_push", duration_s=15.0, seed=2)
    truth = rec.truth
    both = truth["link_2"] > 0
    assert both.sum() > 500
    # The stronger contact in the main columns, the other (its own id, another link) as contact 2.
    assert (truth["link_2"][both] != truth["link"][both]).all()
    assert set(truth["contact_id"][both]) | set(truth["contact_id_2"][both]) == {1, 2}
    assert (truth["contact_id"][both] != truth["contact_id_2"][both]).all()
    f1 = np.linalg.norm(truth["force"][both], axis=1)
    f2 = np.linalg.norm(truth["force_2"][both], axis=1)
    assert (f2 <= f1 + 1e-9).all()
    assert np.isnan(truth["point_2"][~both]).all()
