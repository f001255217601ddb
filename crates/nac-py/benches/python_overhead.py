"""Per-call time of nac's dynamics from Python, and of Pinocchio's if its
Python package (`pin`) is importable, on the bundled WAM.

    python crates/nac-py/benches/python_overhead.py [--repeat 7] [--number 20000]

Prints the best of `repeat` timeit runs of `number` calls each, in
microseconds per call. Compare with the Rust per-call times of
`cargo bench -p nac-multibody --bench dynamics` to get the Python overhead.
"""

import argparse
import pathlib
import timeit

import numpy as np

import nac

ROOT = pathlib.Path(__file__).resolve().parents[3]
WAM = ROOT / "assets" / "robots" / "wam7.urdf"


def best_us(stmt, repeat, number):
    return min(timeit.repeat(stmt, repeat=repeat, number=number)) / number * 1e6


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--number", type=int, default=20000)
    args = ap.parse_args()
    model = nac.Model.from_urdf(WAM)
    n = model.nv
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, n) for _ in range(3))
    rows = [
        ("nac.rnea", lambda: nac.rnea(model, q, qd, qdd)),
        ("nac.aba", lambda: nac.aba(model, q, qd, qdd)),
        ("nac.crba", lambda: nac.crba(model, q)),
        ("nac.regressor", lambda: nac.regressor(model, q, qd, qdd)),
        ("nac.coriolis_matrix", lambda: nac.coriolis_matrix(model, q, qd)),
        ("nac.gravity", lambda: nac.gravity(model, q)),
    ]
    # A tiny gain: the same work per tick, but thousands of ticks at one
    # state off the trajectory do not drive the estimate out of range.
    ctrl = nac.AdaptiveController(model.copy(), "natural", 1e-9)
    rows.append(("AdaptiveController.tick (natural)", lambda: ctrl.tick(q, qd, 0.1)))
    try:
        import pinocchio as pin

        pm = pin.buildModelFromUrdf(str(WAM))
        pd = pm.createData()
        assert pm.nv == n
        rows += [
            ("pin.rnea", lambda: pin.rnea(pm, pd, q, qd, qdd)),
            ("pin.aba", lambda: pin.aba(pm, pd, q, qd, qdd)),
            ("pin.crba", lambda: pin.crba(pm, pd, q)),
            ("pin.computeJointTorqueRegressor", lambda: pin.computeJointTorqueRegressor(pm, pd, q, qd, qdd)),
        ]
        # The same robot: the same torques (Pinocchio's default gravity is
        # also 9.81 along -z).
        np.testing.assert_allclose(pin.rnea(pm, pd, q, qd, qdd), nac.rnea(model, q, qd, qdd), rtol=1e-9, atol=1e-9)
        print(f"# pinocchio {pin.__version__}: rnea agrees with nac.rnea")
    except ImportError:
        print("# pinocchio not importable: nac only")
    for name, f in rows:
        print(f"{name:40s} {best_us(f, args.repeat, args.number):8.3f} us")


if __name__ == "__main__":
    main()
