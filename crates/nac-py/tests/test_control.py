"""The adaptive controller and the simulator from Python: the control law
and the natural step checked by hand, and a closed-loop trial run by
`nac.simulate` (the Rust simulator) against the same trial run in a Python
loop of `AdaptiveController.tick` with the plant stepped through `nac.plant_aba`."""

import math
import threading
import time

import numpy as np
import pytest

import nac


def perturbed(wam, scale=0.1, seed=0):
    """A copy of the WAM with each link's pseudo-inertia moved by a random
    congruence, P -> A P A^T with A near the identity: every parameter
    changes and every link stays physically consistent."""
    rng = np.random.default_rng(seed)
    est = wam.copy()
    phi = wam.params
    new = []
    for i in range(wam.nv):
        a = np.eye(4) + scale * rng.uniform(-1, 1, (4, 4))
        p = nac.pseudo_inertia(phi[10 * i : 10 * i + 10])
        new.append(nac.inertial_params(a @ p @ a.T))
    est.params = np.concatenate(new)
    assert np.all(est.consistency_margins() > 0)
    assert not np.allclose(est.params, phi)
    return est


def test_tick_is_remark_1_and_the_natural_euler_step(wam):
    est = perturbed(wam)
    lam, gain = 10.0, 2.0
    ctrl = nac.AdaptiveController(est, "natural", gain, lambda_=lam)
    rng = np.random.default_rng(1)
    q, qd, t = rng.uniform(-1, 1, wam.nv), rng.uniform(-1, 1, wam.nv), 0.37
    q_d, qd_d, qdd_d = ctrl.desired(t)
    # The reference: q_d = A (cos(2 pi t / T) - 1) with A = 0.8, T = 5.
    np.testing.assert_allclose(q_d, 0.8 * (np.cos(2 * np.pi * t / 5) - 1), rtol=1e-14)
    phi_hat = ctrl.estimate
    np.testing.assert_array_equal(phi_hat, est.params)
    u = ctrl.tick(q, qd, t)
    # Remark 1: u = Y(q, qd, a - lambda r, v) Phi_hat.
    qt = q - q_d
    v = qd_d - lam * qt
    a = qdd_d - lam * (qd - qd_d)
    r = qd - v
    y = nac.slotine_li_regressor(est, q, qd, v, a - lam * r)
    np.testing.assert_allclose(u, y @ phi_hat, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(ctrl.r, r, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(ctrl.tracking_error, qt, rtol=0, atol=0)
    b = y.T @ r
    np.testing.assert_allclose(ctrl.b[: 10 * wam.nv], b, rtol=1e-10, atol=1e-9)
    # The natural law, Euler step, per link: P+ = P - h P B P, h = dt / gamma.
    h = ctrl.dt * gain
    new = ctrl.estimate
    for i in range(wam.nv):
        p = nac.pseudo_inertia(phi_hat[10 * i : 10 * i + 10])
        want = nac.inertial_params(p - h * p @ nac.adjoint(b[10 * i : 10 * i + 10]) @ p)
        np.testing.assert_allclose(new[10 * i : 10 * i + 10], want, rtol=1e-9, atol=1e-12)
    assert ctrl.all_consistent and ctrl.consistent == [True] * wam.nv
    assert ctrl.law == "natural" and ctrl.gain == gain and ctrl.links == list(range(wam.nv))


def test_only_the_listed_links_adapt(wam):
    est = perturbed(wam)
    ctrl = nac.AdaptiveController(est, "euclidean", 1e-3, links=[6])
    before = ctrl.estimate
    ctrl.tick(np.full(wam.nv, 0.1), np.full(wam.nv, 0.5), 0.2)
    after = ctrl.estimate
    np.testing.assert_array_equal(after[:60], before[:60])
    assert not np.array_equal(after[60:], before[60:])
    assert len(ctrl.consistency_margins()) == 1


def python_loop(truth, ctrl, plant_rate=10000.0):
    """The closed loop of nac-control's `simulate` (ideal sensing, no delay,
    semi-implicit Euler), written again in Python on the bindings, stepping
    with the plant's own forward dynamics (`plant_aba`)."""
    n = truth.nv
    control_rate = 1.0 / ctrl.dt
    substeps = round(plant_rate / control_rate)
    dt_plant = (1.0 / control_rate) / substeps
    ticks = round(ctrl.duration / (1.0 / control_rate))
    q, qd, _ = ctrl.desired(0.0)
    deg2_per_rad2 = (180.0 / math.pi) * (180.0 / math.pi)
    total, count, inconsistent, max_torque = 0.0, 0, 0, 0.0
    for k in range(ticks):
        t = k / control_rate
        inconsistent += not ctrl.all_consistent
        u = ctrl.tick(q, qd, t)
        max_torque = max(max_torque, float(np.abs(u).max()))
        err2 = 0.0
        for e in ctrl.tracking_error:
            err2 += e * e
        total += err2 * deg2_per_rad2
        count += n
        for _ in range(substeps):
            qdd = nac.plant_aba(truth, q, qd, u)
            qd = qd + dt_plant * qdd
            q = q + dt_plant * qd
    return {
        "rms_deg": math.sqrt(total / count),
        "frac_inconsistent": inconsistent / ticks,
        "max_torque": max_torque,
        "ticks": ticks,
        "final_divergence": ctrl.divergence_to(truth),
        "final_param_error": ctrl.param_error_norm(truth),
        "q": q,
    }


@pytest.mark.parametrize("law", ["natural", "euclidean", "natural-retraction"])
def test_closed_loop_trial_matches_the_rust_simulator(wam, law):
    est = perturbed(wam, 0.2, seed=3)
    settings = dict(amplitude=0.3, period=1.0, rounds=1)
    rust_ctrl = nac.AdaptiveController(est, law, **settings)
    py_ctrl = nac.AdaptiveController(est, law, **settings)
    out = nac.simulate(wam, rust_ctrl, record_every=100)
    mine = python_loop(wam, py_ctrl)
    assert not out["diverged"] and out["reason"] is None
    assert out["ticks"] == mine["ticks"] == 1000
    # The same floating-point operations in the same order: the same numbers.
    np.testing.assert_array_equal(rust_ctrl.estimate, py_ctrl.estimate)
    for key in ("rms_deg", "frac_inconsistent", "max_torque", "final_divergence", "final_param_error"):
        assert out[key] == pytest.approx(mine[key], rel=1e-13, abs=0), key
    assert out["rms_last_round_deg"] == pytest.approx(out["rms_deg"], rel=1e-13)
    assert out["rounds"][0]["round"] == 1 and out["rounds"][0]["amplitude"] == 0.3
    rec = out["record"]
    assert rec["t"].shape == (10,) and rec["q"].shape == (10, wam.nv)
    assert rec["consistency"].shape == (10, wam.nv)
    assert 0 < out["rms_deg"] < 90 and out["max_torque"] > 0


def test_simulate_reports_divergence(wam):
    est = perturbed(wam)
    ctrl = nac.AdaptiveController(est, "euclidean", 10.0, amplitude=0.8, period=1.0)
    out = nac.simulate(wam, ctrl, max_tracking_error=0.05)
    assert out["diverged"] and "exceeds the bound" in out["reason"]
    assert out["ticks"] < 1000 and math.isfinite(out["rms_deg"])


def test_a_truth_of_another_joint_count_is_a_value_error(wam, wam_path):
    """Measures against a truth model, and simulate, refuse a model of
    another joint count (a smaller one used to panic in Rust, a larger one
    to give a number for the wrong bodies)."""
    ur5 = nac.Model.from_urdf(wam_path.parent / "ur5.urdf")
    for estimate, truth, links in [(wam, ur5, None), (wam, ur5, [5]), (ur5, wam, None)]:
        ctrl = nac.AdaptiveController(estimate, "natural", links=links)
        message = f"the truth model has {truth.nv} joints, the controller's estimate {estimate.nv}"
        for measure in (ctrl.divergence_to, ctrl.param_error_norm):
            with pytest.raises(ValueError, match=message):
                measure(truth)
            assert measure(estimate) == 0.0
        with pytest.raises(ValueError, match=message):
            nac.simulate(truth, ctrl)


SWEEP = """name = "tiny"
seed = 7
robot = "assets/robots/wam7.urdf"
laws = ["natural", "euclidean"]
draws = 2
adapted = "all"

[controller]
kind = "slotine-li"
lambda = 10.0

[trajectory]
period = 0.5
amplitudes = [0.3]

[cases]
kind = "noise"
sigmas = [0.1]
"""


def gil_probe(work):
    """Runs `work()` in a thread while this thread spins in Python, taking a
    time stamp after every spin. Returns `work()`'s result, its wall time,
    and the longest gap between consecutive stamps.

    A spin needs the GIL. While `work` runs in Rust with the GIL released,
    this thread only waits for the GIL when the worker runs Python (before
    and after the call, each switch bounded by `sys.getswitchinterval()`,
    5 ms) or when the OS deschedules it, so the gaps stay small. Had `work`
    held the GIL for its whole call, one gap would last that whole call."""
    box = {}

    def run():
        start = time.perf_counter()
        try:
            box["result"] = work()
        except BaseException as e:  # re-raised in the main thread
            box["error"] = e
        box["wall"] = time.perf_counter() - start

    worker = threading.Thread(target=run)
    last = time.perf_counter()
    longest = 0.0
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
    worker.join()
    if "error" in box:
        raise box["error"]
    return box["result"], box["wall"], longest


def assert_releases_the_gil(work, size, min_seconds=0.3):
    """Probes `work(size)` (see `gil_probe`), doubling `size` until the work
    lasts `min_seconds`, and asserts that this thread never stalled for a
    quarter of it. The work must last long enough for a stall to stand out
    from scheduling noise on a loaded machine (the OS can deschedule this
    thread for tens of milliseconds): a quarter of 0.3 s is 75 ms, far above
    the 5 ms switch interval and far below the stall of a GIL held
    throughout (the whole wall time). Returns the last result and size."""
    for _ in range(8):
        result, wall, longest = gil_probe(lambda: work(size))
        if wall >= min_seconds:
            break
        size *= 2
    assert wall >= min_seconds, f"the work took only {wall:.3f} s"
    assert longest < 0.25 * wall, f"this thread stalled for {longest:.3f} s of {wall:.3f} s"
    return result, size


def test_simulate_releases_the_gil(wam):
    def simulate(rounds):
        return nac.simulate(wam, nac.AdaptiveController(wam, "natural", period=1.0, rounds=rounds))

    # Sized for about 0.5 s on this machine from a five-round run.
    rounds = max(5, math.ceil(5 * 0.5 / simulate(5)["wall_seconds"]))
    out, rounds = assert_releases_the_gil(simulate, rounds)
    assert not out["diverged"] and out["ticks"] == 1000 * rounds


def test_the_truth_model_is_free_while_simulate_runs(wam):
    """simulate steps a copy of `truth`, so another thread can call the
    model's dynamics meanwhile (they borrow it mutably, for its buffers)."""
    q = np.linspace(-1.0, 1.0, wam.nv)
    expected = nac.gravity(wam, q)
    ctrl = nac.AdaptiveController(wam, "natural", period=1.0, rounds=20)
    box = {}
    worker = threading.Thread(target=lambda: box.setdefault("out", nac.simulate(wam, ctrl)))
    worker.start()
    calls = 0
    while worker.is_alive() or calls == 0:
        assert np.array_equal(nac.gravity(wam, q), expected)
        calls += 1
    worker.join()
    assert not box["out"]["diverged"] and calls > 1


def tiny_sweep(tmp_path, draws=2, period=0.5):
    exp = tmp_path / f"tiny-{draws}-{period}.toml"
    exp.write_text(SWEEP.replace("draws = 2", f"draws = {draws}").replace("period = 0.5", f"period = {period}"))
    return exp


def test_sweep_is_deterministic(tmp_path, wam_path):
    root = wam_path.parents[2]
    exp = tiny_sweep(tmp_path)
    one = nac.sweep(exp, tmp_path / "a", threads=1, root=root)
    assert one["total"] == 4 and one["ran"] == 4 and one["skipped"] == 0
    two = nac.sweep(exp, tmp_path / "b", threads=2, batch=1, root=root)
    assert two["ran"] == 4
    a = (tmp_path / "a" / "tiny" / "trials.csv").read_text()
    b = (tmp_path / "b" / "tiny" / "trials.csv").read_text()
    assert a == b and len(a.splitlines()) == 5
    # A second run finds everything done.
    again = nac.sweep(exp, tmp_path / "a", root=root)
    assert again["skipped"] == 4 and again["ran"] == 0


def test_sweep_releases_the_gil(tmp_path, wam_path):
    root = wam_path.parents[2]

    # One rayon worker, so that the sweep and this thread each have a core
    # of a two-core machine; each run in a fresh folder (nothing to resume).
    def sweep(draws, folder=None):
        out = tmp_path / (folder or f"out-{draws}")
        return nac.sweep(tiny_sweep(tmp_path, draws=draws, period=2.0), out, threads=1, root=root)

    # Sized for about 0.5 s on this machine from a four-trial run (in a
    # folder of its own, so that no probe resumes it).
    draws = max(2, math.ceil(2 * 0.5 / sweep(2, "sizing")["wall_seconds"]))
    report, draws = assert_releases_the_gil(sweep, draws)
    assert report["ran"] == 2 * draws
