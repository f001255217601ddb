"""Every dynamics function of nac against the Rust crates' results on the
WAM, and against identities that do not use those results."""

import re
import sys
import tracemalloc

import numpy as np
import pytest

import nac

FUNCS = {
    "rnea": lambda m, s: nac.rnea(m, s["q"], s["qd"], s["qdd"]),
    "gravity": lambda m, s: nac.gravity(m, s["q"]),
    "nonlinear_effects": lambda m, s: nac.nonlinear_effects(m, s["q"], s["qd"]),
    "crba": lambda m, s: nac.crba(m, s["q"]),
    "aba": lambda m, s: nac.aba(m, s["q"], s["qd"], s["tau_in"]),
    "coriolis_matrix": lambda m, s: nac.coriolis_matrix(m, s["q"], s["qd"]),
    "regressor": lambda m, s: nac.regressor(m, s["q"], s["qd"], s["qdd"]),
    "slotine_li_regressor": lambda m, s: nac.slotine_li_regressor(m, s["q"], s["qd"], s["v"], s["a"]),
    "slotine_li": lambda m, s: nac.slotine_li_with_adjoint(m, s["q"], s["qd"], s["v"], s["a"], s["r"])[0],
    "b": lambda m, s: nac.slotine_li_with_adjoint(m, s["q"], s["qd"], s["v"], s["a"], s["r"])[1],
    "kinetic_energy": lambda m, s: nac.kinetic_energy(m, s["q"], s["qd"]),
    "potential_energy": lambda m, s: nac.potential_energy(m, s["q"]),
}


def state(s):
    return {k: np.asarray(v, dtype=np.float64) for k, v in s.items()}


@pytest.mark.parametrize("name", sorted(FUNCS))
def test_matches_rust(wam, reference, name):
    np.testing.assert_array_equal(wam.params, np.asarray(reference["params"]))
    for raw in reference["states"]:
        s = state(raw)
        got = FUNCS[name](wam, s)
        want = np.asarray(raw[name], dtype=np.float64)
        # Same code, same inputs: the same bits (the JSON round-trips every
        # f64 exactly, and Rust never reorders or fuses float operations).
        np.testing.assert_array_equal(got, want, err_msg=name)


def test_shapes_and_dtypes(wam):
    n = wam.nv
    assert n == 7 and wam.n_params == 70
    q, qd, qdd = np.full(n, 0.1), np.full(n, 0.2), np.full(n, 0.3)
    outputs = {
        "rnea": (nac.rnea(wam, q, qd, qdd), (n,)),
        "gravity": (nac.gravity(wam, q), (n,)),
        "nle": (nac.nonlinear_effects(wam, q, qd), (n,)),
        "crba": (nac.crba(wam, q), (n, n)),
        "aba": (nac.aba(wam, q, qd, qdd), (n,)),
        "coriolis": (nac.coriolis_matrix(wam, q, qd), (n, n)),
        "regressor": (nac.regressor(wam, q, qd, qdd), (n, 10 * n)),
        "sl_regressor": (nac.slotine_li_regressor(wam, q, qd, qd, qdd), (n, 10 * n)),
        "sl": (nac.slotine_li(wam, q, qd, qd, qdd), (n,)),
        "params": (wam.params, (10 * n,)),
        "joint_params": (wam.joint_params, (n, 3)),
        "pose": (wam.frame_pose(q, wam.body_names[-1]), (4, 4)),
        "jacobian": (wam.frame_jacobian(q, wam.body_names[-1]), (6, n)),
    }
    tau, b = nac.slotine_li_with_adjoint(wam, q, qd, qd, qdd, qd)
    outputs["sl_adj_tau"] = (tau, (n,))
    outputs["sl_adj_b"] = (b, (10 * n,))
    for name, (x, shape) in outputs.items():
        assert isinstance(x, np.ndarray), name
        assert x.dtype == np.float64, name
        assert x.shape == shape, name
        assert x.flags["C_CONTIGUOUS"], name
    assert isinstance(nac.kinetic_energy(wam, q, qd), float)


def test_inputs_of_other_kinds_are_converted(wam):
    n = wam.nv
    q = np.linspace(-1, 1, n)
    want = nac.gravity(wam, q)
    # A list, float32, and a strided view all read as the same numbers.
    np.testing.assert_array_equal(nac.gravity(wam, list(q)), want)
    np.testing.assert_allclose(nac.gravity(wam, q.astype(np.float32)), nac.gravity(wam, q.astype(np.float32).astype(np.float64)))
    wide = np.zeros(2 * n)
    wide[::2] = q
    np.testing.assert_array_equal(nac.gravity(wam, wide[::2]), want)


def peak_rss_rise(f):
    """How far `f()` raised this process's peak resident memory (Linux: the
    peak is reset through /proc/self/clear_refs first), or None where that
    cannot be measured. Unlike `tracemalloc`, this also sees buffers that
    Rust allocates."""
    def read(key):
        with open("/proc/self/status") as status:
            return int(re.search(rf"^{key}:\s+(\d+) kB", status.read(), re.M).group(1)) * 1024

    try:
        with open("/proc/self/clear_refs", "w") as clear:
            clear.write("5")
        before = read("VmHWM")
    except OSError:
        if sys.platform.startswith("linux"):
            # Without it a copy made in Rust would go unseen: do not pass
            # on half a measurement.
            pytest.skip("cannot reset the peak resident memory (/proc/self/clear_refs)")
        f()
        return None
    f()
    return read("VmHWM") - before


def peak_allocation(f):
    """The most that `f()` allocated at once, by the larger of two measures:
    the peak traced by `tracemalloc` (NumPy reports its array buffers
    there) and, where available, the rise of the peak resident memory."""
    tracemalloc.start()
    try:
        rss = peak_rss_rise(f)
        traced = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return max(traced, rss or 0)


def test_c_contiguous_float64_inputs_are_read_without_a_copy(wam):
    # A 32 MB input (ones, so that its pages are resident) with a NaN in its
    # last entry: every input is checked for finite entries before its
    # length, so the error naming that index shows the binding read all of
    # it. Read in place, that costs next to nothing; a conversion (float32,
    # a strided view, Fortran order) allocates a float64 copy of the whole
    # array, and so would any copy of a C-contiguous float64 input.
    size = 1 << 22
    nbytes = 8 * size

    def nan_at_end(x):
        x[-1] = np.nan
        return x

    def gravity_peak(q):
        def call():
            with pytest.raises(ValueError, match=f"`q` holds a non-finite value .* at index {size - 1}"):
                nac.gravity(wam, q)

        return peak_allocation(call)

    def joint_params_peak(psi):
        def call():
            with pytest.raises(ValueError, match="`joint_params` holds a non-finite value"):
                wam.joint_params = psi

        return peak_allocation(call)

    read_only = nan_at_end(np.ones(size))
    read_only.flags.writeable = False
    in_place = {
        "C-contiguous": gravity_peak(nan_at_end(np.ones(size))),
        "read-only": gravity_peak(read_only),
        "C-order matrix": joint_params_peak(nan_at_end(np.ones((size // 3, 3)))),
    }
    copied = {
        "float32": gravity_peak(nan_at_end(np.ones(size, dtype=np.float32))),
        "strided": gravity_peak(nan_at_end(np.ones(2 * size)[::2])),
        "Fortran-order matrix": joint_params_peak(np.asfortranarray(nan_at_end(np.ones((size // 3, 3))))),
    }
    for kind, peak in in_place.items():
        assert peak < nbytes // 10, (kind, peak)
    for kind, peak in copied.items():
        assert peak >= 0.99 * nbytes, (kind, peak)


def test_outputs_do_not_alias_the_work_buffers(wam):
    q = np.zeros(wam.nv)
    g0 = nac.gravity(wam, q)
    g0_copy = g0.copy()
    nac.gravity(wam, np.ones(wam.nv))
    np.testing.assert_array_equal(g0, g0_copy)


def random_states(n, count, seed=7):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-1.5, 1.5, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)


def test_regressor_times_params_is_rnea(wam):
    for q, qd, qdd in random_states(wam.nv, 5):
        tau = nac.rnea(wam, q, qd, qdd)
        np.testing.assert_allclose(nac.regressor(wam, q, qd, qdd) @ wam.params, tau, rtol=1e-10, atol=1e-9)


def test_slotine_li_regressor_identities(wam):
    p = wam.params
    for q, qd, a in random_states(wam.nv, 4, seed=3):
        v = np.roll(qd, 1) * 0.7
        y = nac.slotine_li_regressor(wam, q, qd, v, a)
        np.testing.assert_allclose(y @ p, nac.slotine_li(wam, q, qd, v, a), rtol=1e-10, atol=1e-9)
        # M a + C v + g from the separate algorithms.
        m, c, g = nac.crba(wam, q), nac.coriolis_matrix(wam, q, qd), nac.gravity(wam, q)
        np.testing.assert_allclose(y @ p, m @ a + c @ v + g, rtol=1e-10, atol=1e-9)
        # b = Y^T r without forming Y.
        r = np.sin(q)
        _, b = nac.slotine_li_with_adjoint(wam, q, qd, v, a, r)
        np.testing.assert_allclose(b, y.T @ r, rtol=1e-10, atol=1e-9)


def test_crba_symmetric_and_consistent_with_rnea(wam):
    for q, qd, qdd in random_states(wam.nv, 5, seed=11):
        m = nac.crba(wam, q)
        np.testing.assert_array_equal(m, m.T)
        assert np.all(np.linalg.eigvalsh(m) > 0)
        h = nac.nonlinear_effects(wam, q, qd)
        np.testing.assert_allclose(m @ qdd + h, nac.rnea(wam, q, qd, qdd), rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(nac.coriolis_matrix(wam, q, qd) @ qd + nac.gravity(wam, q), h, rtol=1e-10, atol=1e-9)


def test_aba_inverts_rnea(wam):
    for q, qd, qdd in random_states(wam.nv, 5, seed=5):
        tau = nac.rnea(wam, q, qd, qdd)
        np.testing.assert_allclose(nac.aba(wam, q, qd, tau), qdd, rtol=1e-9, atol=1e-9)


def test_plant_aba_agrees_with_aba_and_follows_the_model(wam):
    # The plant's kernel (other operation order, fused multiply-adds, its own
    # sines) agrees with the reference ABA to rounding, also after the
    # parameters and gravity change.
    model = wam
    for step, (q, qd, tau) in enumerate(random_states(model.nv, 6, seed=21)):
        if step == 2:
            model.params = model.params * 1.5
        if step == 4:
            model.gravity = np.array([0.0, 3.0, -9.81])
        want = nac.aba(model, q, qd, tau)
        got = nac.plant_aba(model, q, qd, tau)
        assert got.shape == want.shape and got.dtype == np.float64
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))
    with pytest.raises(ValueError, match="`tau` has length 1"):
        nac.plant_aba(model, np.zeros(model.nv), np.zeros(model.nv), np.zeros(1))
    bad = model.params.copy()
    bad[-10:] *= -1.0
    model.params = bad
    with pytest.raises(ValueError, match="articulated inertia"):
        nac.plant_aba(model, np.zeros(model.nv), np.zeros(model.nv), np.zeros(model.nv))


def test_mdot_minus_2c_is_skew(wam):
    # Mdot along the motion by central differences of crba.
    for q, qd, _ in random_states(wam.nv, 3, seed=13):
        eps = 1e-6
        mdot = (nac.crba(wam, q + eps * qd) - nac.crba(wam, q - eps * qd)) / (2 * eps)
        s = mdot - 2 * nac.coriolis_matrix(wam, q, qd)
        np.testing.assert_allclose(s + s.T, 0, atol=1e-6 * max(1.0, np.abs(mdot).max()))


def test_energy_balance(wam):
    # dE/dt = qd . tau with tau = rnea(q, qd, qdd): checked by a centred
    # difference along a smooth path.
    q0, qd0, qdd0 = next(random_states(wam.nv, 1, seed=17))
    path_q = lambda t: q0 + t * qd0 + 0.5 * t * t * qdd0
    path_qd = lambda t: qd0 + t * qdd0
    h = 1e-5
    e = lambda t: nac.energy(wam, path_q(t), path_qd(t))
    de = (e(h) - e(-h)) / (2 * h)
    power = qd0 @ nac.rnea(wam, q0, qd0, qdd0)
    assert de == pytest.approx(power, rel=1e-6, abs=1e-6)


def test_params_round_trip_and_change_the_dynamics(wam):
    q, qd, qdd = next(random_states(wam.nv, 1))
    p = wam.params
    tau = nac.rnea(wam, q, qd, qdd)
    wam.params = 2 * p
    np.testing.assert_array_equal(wam.params, 2 * p)
    # Dynamics are linear in the parameters (no armature on the WAM).
    np.testing.assert_allclose(nac.rnea(wam, q, qd, qdd), 2 * tau, rtol=1e-12, atol=1e-10)
    wam.set_link_params(0, p[:10])
    np.testing.assert_array_equal(wam.link_params(0), p[:10])


def test_copy_is_independent(wam):
    other = wam.copy()
    other.params = other.params * 1.5
    assert not np.array_equal(other.params, wam.params)


def test_model_metadata(wam):
    assert len(wam.joint_names) == wam.nv
    assert len(wam.body_names) == wam.nv
    assert wam.parents[0] is None and wam.parents[1] == 0
    np.testing.assert_array_equal(wam.gravity, [0, 0, -9.81])
    assert np.all(wam.consistency_margins() > 0)
    pose = wam.frame_pose(np.zeros(wam.nv), wam.body_names[0])
    np.testing.assert_allclose(pose[3], [0, 0, 0, 1])
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)


def test_jacobian_matches_finite_difference_of_the_pose(wam):
    q, qd, _ = next(random_states(wam.nv, 1, seed=23))
    frame = wam.body_names[-1]
    j = wam.frame_jacobian(q, frame)
    h = 1e-6
    t_plus, t_minus = wam.frame_pose(q + h * qd, frame), wam.frame_pose(q - h * qd, frame)
    tdot = (t_plus - t_minus) / (2 * h)
    t = wam.frame_pose(q, frame)
    # In base coordinates: Tdot T^-1 = [[omega^, v], [0, 0]], v the velocity
    # of the body point at the base origin.
    xi = tdot @ np.linalg.inv(t)
    omega = np.array([xi[2, 1], xi[0, 2], xi[1, 0]])
    v = xi[:3, 3]
    np.testing.assert_allclose(j @ qd, np.concatenate([omega, v]), atol=1e-7)
