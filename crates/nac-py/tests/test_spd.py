"""The pseudo-inertia geometry from Python: identities of the map f, its
adjoint, the divergence, metric and distance, and the natural steps."""

import numpy as np
import pytest

import nac


def random_consistent(rng):
    """phi of a random cloud of point masses: consistent by construction."""
    pts = rng.normal(size=(6, 3)) * rng.uniform(0.05, 0.5)
    w = rng.uniform(0.1, 2.0, size=6)
    p = sum(wi * np.outer(np.append(x, 1), np.append(x, 1)) for wi, x in zip(w, pts))
    return nac.inertial_params(p), p


def random_symmetric(rng, scale=1.0):
    a = rng.normal(size=(4, 4)) * scale
    return (a + a.T) / 2


def test_pseudo_inertia_layout_and_inverse():
    phi = np.array([2.0, 0.1, -0.2, 0.3, 0.5, 0.6, 0.7, 0.01, -0.02, 0.03])
    p = nac.pseudo_inertia(phi)
    assert p.shape == (4, 4) and p.dtype == np.float64 and p.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(p, p.T)
    assert p[3, 3] == 2.0
    np.testing.assert_array_equal(p[:3, 3], [0.1, -0.2, 0.3])
    inertia = np.array([[0.5, 0.01, 0.03], [0.01, 0.6, -0.02], [0.03, -0.02, 0.7]])
    np.testing.assert_allclose(p[:3, :3], np.trace(inertia) / 2 * np.eye(3) - inertia, atol=1e-15)
    np.testing.assert_allclose(nac.inertial_params(p), phi, atol=1e-15)


def test_adjoint_defining_property():
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, b = rng.normal(size=10), rng.normal(size=10)
        big_b = nac.adjoint(b)
        assert np.trace(nac.pseudo_inertia(x) @ big_b) == pytest.approx(x @ b, rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(nac.adjoint_inv(big_b), b, atol=1e-12)


def test_consistency_of_point_clouds_and_of_a_negative_mass():
    rng = np.random.default_rng(2)
    phi, _ = random_consistent(rng)
    assert nac.is_consistent(phi)
    lo, hi, rel = nac.consistency(phi)
    assert 0 < lo <= hi and rel == pytest.approx(lo / hi)
    bad = phi.copy()
    bad[0] = -1.0
    assert not nac.is_consistent(bad)
    assert nac.consistency(bad)[2] < 0


def test_divergence_metric_distance():
    rng = np.random.default_rng(3)
    phi, p = random_consistent(rng)
    psi, q = random_consistent(rng)
    d = nac.bregman_divergence(p, q)
    assert d > 0 and nac.bregman_divergence(p, p) == pytest.approx(0, abs=1e-12)
    # Parameters or pseudo-inertias: the same number.
    assert nac.bregman_divergence(phi, psi) == pytest.approx(d, rel=1e-10)
    # Closed form (eq. 18).
    want = np.log(np.linalg.det(q) / np.linalg.det(p)) + np.trace(np.linalg.solve(q, p)) - 4
    assert d == pytest.approx(want, rel=1e-9)
    # Distance from the eigenvalues of P^-1 Q (eq. 14); symmetric.
    lam = np.linalg.eigvals(np.linalg.solve(p, q)).real
    assert nac.distance(p, q) == pytest.approx(np.sqrt(np.sum(np.log(lam) ** 2)), rel=1e-9)
    assert nac.distance(q, p) == pytest.approx(nac.distance(p, q), rel=1e-10)
    # Congruence invariance of the metric: g_{GPG^T}(GXG^T, GYG^T) = g_P(X, Y).
    x, y = random_symmetric(rng), random_symmetric(rng)
    g = rng.normal(size=(4, 4)) + 3 * np.eye(4)
    m = nac.metric(p, x, y)
    assert m == pytest.approx(np.trace(np.linalg.solve(p, x) @ np.linalg.solve(p, y)), rel=1e-9)
    assert nac.metric(g @ p @ g.T, g @ x @ g.T, g @ y @ g.T) == pytest.approx(m, rel=1e-8)


def test_pullback_metric_matches_the_metric():
    rng = np.random.default_rng(4)
    phi, p = random_consistent(rng)
    gm = nac.pullback_metric(phi)
    assert gm.shape == (10, 10)
    np.testing.assert_allclose(gm, gm.T, atol=1e-9 * np.abs(gm).max())
    dx, dy = rng.normal(size=10), rng.normal(size=10)
    want = nac.metric(p, nac.pseudo_inertia(dx), nac.pseudo_inertia(dy))
    assert dx @ gm @ dy == pytest.approx(want, rel=1e-8)


@pytest.mark.parametrize("step", nac.NATURAL_STEPS)
def test_natural_steps_agree_to_first_order(step):
    rng = np.random.default_rng(5)
    _, p = random_consistent(rng)
    b = random_symmetric(rng)
    h = 1e-4
    euler = p - h * p @ b @ p
    got = nac.natural_step(p, b, h, step=step)
    np.testing.assert_allclose(got, got.T, atol=1e-14 * np.abs(got).max())
    assert np.abs(got - euler).max() < 1e3 * h * h * np.abs(p @ b @ p @ np.linalg.solve(p, p @ b @ p)).max() + 1e-15
    np.testing.assert_allclose(nac.natural_gradient(p, b), p @ b @ p, rtol=1e-12, atol=1e-14)


def test_retraction_keeps_p_positive_definite_where_euler_does_not():
    rng = np.random.default_rng(6)
    euler_left = 0
    for _ in range(50):
        _, p = random_consistent(rng)
        b = random_symmetric(rng, 1.0) / np.abs(np.linalg.eigvalsh(p)).max()
        for h in (0.5, 2.0, 5.0, 10.0):
            euler_left += np.linalg.eigvalsh(p - h * p @ b @ p).min() <= 0
            nxt = nac.natural_step(p, b, h, step="retraction")
            assert np.all(np.isfinite(nxt))
            np.testing.assert_array_equal(nxt, nxt.T)
            # Positive-definite: Cholesky succeeds.
            np.linalg.cholesky(nxt)
    # The test is not vacuous: explicit Euler does leave the cone here.
    assert euler_left > 20
    _, p0 = random_consistent(rng)
    with pytest.raises(ValueError, match="not positive-definite"):
        nac.natural_step(p0, -50.0 * np.linalg.inv(p0), 1.0, step="exact-inverse")


def test_exact_inverse_step_is_the_closed_form():
    rng = np.random.default_rng(8)
    _, p = random_consistent(rng)
    b = random_symmetric(rng, 0.1)
    h = 0.01
    want = np.linalg.inv(np.linalg.inv(p) + h * b)
    np.testing.assert_allclose(nac.natural_step(p, b, h, "exact-inverse"), want, rtol=1e-9, atol=1e-12)


def test_bad_spd_inputs():
    rng = np.random.default_rng(9)
    _, p = random_consistent(rng)
    with pytest.raises(ValueError, match="unknown natural step `rk4`"):
        nac.natural_step(p, p, 0.1, step="rk4")
    with pytest.raises(ValueError, match="not symmetric"):
        nac.natural_step(p + np.triu(np.ones((4, 4)), 1), p, 0.1)
    with pytest.raises(ValueError, match=r"shape \[3, 3\]"):
        nac.inertial_params(np.eye(3))
    with pytest.raises(ValueError, match="length 9, expected 10"):
        nac.pseudo_inertia(np.ones(9))
    with pytest.raises(ValueError, match="non-finite"):
        nac.pseudo_inertia(np.full(10, np.nan))
    with pytest.raises(ValueError, match="not positive-definite"):
        nac.bregman_divergence(-p, p)
    with pytest.raises(ValueError, match="`h` is NaN; it must be finite"):
        nac.natural_step(p, p, float("nan"))
