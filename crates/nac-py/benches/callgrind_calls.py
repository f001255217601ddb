"""Instruction counts per call, for `valgrind --tool=callgrind` (repeatable
on a loaded machine, unlike wall-clock time).

    valgrind --tool=callgrind --callgrind-out-file=/dev/null \\
        python crates/nac-py/benches/callgrind_calls.py FUNC N

runs N calls of FUNC (`nac.rnea`, `nac.aba`, `nac.crba`, `pin.rnea`, ...)
on the WAM after the same set-up for every FUNC; the difference of the
totals for two values of N, divided by their difference, is the cost of
one call including the Python-side overhead (docs/benchmarks.md has the
loop that does this).
"""

import pathlib
import sys

import numpy as np

import nac

ROOT = pathlib.Path(__file__).resolve().parents[3]
WAM = str(ROOT / "assets" / "robots" / "wam7.urdf")


def calls(name):
    model = nac.Model.from_urdf(WAM)
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, model.nv) for _ in range(3))
    if name.startswith("pin."):
        import pinocchio as pin

        pm = pin.buildModelFromUrdf(WAM)
        pd = pm.createData()
        table = {
            "pin.rnea": lambda: pin.rnea(pm, pd, q, qd, qdd),
            "pin.aba": lambda: pin.aba(pm, pd, q, qd, qdd),
            "pin.crba": lambda: pin.crba(pm, pd, q),
        }
    else:
        table = {
            "nac.rnea": lambda: nac.rnea(model, q, qd, qdd),
            "nac.aba": lambda: nac.aba(model, q, qd, qdd),
            "nac.crba": lambda: nac.crba(model, q),
            "nac.regressor": lambda: nac.regressor(model, q, qd, qdd),
        }
    return table[name]


def main():
    name, n = sys.argv[1], int(sys.argv[2])
    f = calls(name)
    f()
    for _ in range(n):
        f()


if __name__ == "__main__":
    main()
