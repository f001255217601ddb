"""Bad input raises the documented exceptions with the Rust error's text."""

import numpy as np
import pytest

import nac


def test_missing_urdf_is_an_os_error(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(FileNotFoundError, match="cannot read URDF file .*nope.urdf"):
        nac.Model.from_urdf(missing)
    assert issubclass(FileNotFoundError, OSError)


def test_malformed_urdf_is_a_value_error(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(ValueError, match="cannot parse URDF .*bad.urdf"):
        nac.Model.from_urdf(bad)


INCONSISTENT = """<robot name="r">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0 0 0"/>
    <inertia ixx="1" iyy="1" izz="5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
</robot>"""


def test_inconsistent_link_is_refused_unless_asked(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text(INCONSISTENT)
    with pytest.raises(ValueError, match="link `arm` has physically inconsistent inertia"):
        nac.Model.from_urdf(path)
    model = nac.Model.from_urdf(path, check_consistency=False)
    assert model.nv == 1 and model.consistency_margins()[0] < 0
    # The natural law cannot start from it.
    with pytest.raises(ValueError, match="arm"):
        nac.AdaptiveController(model, "natural")
    nac.AdaptiveController(model, "euclidean")


def test_wrong_length_names_the_argument(wam):
    n = wam.nv
    with pytest.raises(ValueError, match="`qd` has length 6, the model needs 7"):
        nac.rnea(wam, np.zeros(n), np.zeros(n - 1), np.zeros(n))
    with pytest.raises(ValueError, match="`q` has length 8"):
        nac.crba(wam, np.zeros(n + 1))
    with pytest.raises(ValueError, match="`tau` has length 1"):
        nac.aba(wam, np.zeros(n), np.zeros(n), np.zeros(1))
    with pytest.raises(ValueError, match="`Phi` has length 69"):
        wam.params = np.zeros(69)
    with pytest.raises(ValueError, match=r"`q` has shape \[7, 1\]"):
        nac.gravity(wam, np.zeros((n, 1)))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_a_value_error(wam, bad):
    q = np.zeros(wam.nv)
    q[3] = bad
    with pytest.raises(ValueError, match="`q` holds a non-finite value .* at index 3"):
        nac.rnea(wam, q, np.zeros(wam.nv), np.zeros(wam.nv))
    with pytest.raises(ValueError, match="non-finite"):
        wam.params = np.full(wam.n_params, bad)
    ctrl = nac.AdaptiveController(wam, "natural")
    with pytest.raises(ValueError, match="`qd` holds a non-finite value"):
        ctrl.tick(np.zeros(wam.nv), q, 0.0)
    with pytest.raises(ValueError, match="`t`"):
        ctrl.tick(np.zeros(wam.nv), np.zeros(wam.nv), bad)


def test_none_and_complex_arrays_are_type_errors(wam):
    z = np.zeros(wam.nv)
    # NumPy alone would read None as NaN, and complex values as their real parts.
    with pytest.raises(TypeError, match="`q` is None; expected an array of floats"):
        nac.rnea(wam, None, z, z)
    with pytest.raises(TypeError, match="`qd` holds complex values"):
        nac.rnea(wam, z, z + 1j, z)
    with pytest.raises(TypeError, match="`qdd` holds complex values"):
        nac.rnea(wam, z, z, [0.0] * (wam.nv - 1) + [1j])
    # A real array of another dtype is still converted.
    assert np.array_equal(nac.rnea(wam, z.astype(np.float32), z, z), nac.rnea(wam, z, z, z))


def test_negative_integers_are_value_errors_naming_the_argument(wam, tmp_path):
    with pytest.raises(ValueError, match="body index -1 is out of range 0..7"):
        wam.link_params(-1)
    with pytest.raises(ValueError, match="body index -2 is out of range"):
        wam.set_link_params(-2, wam.link_params(0))
    with pytest.raises(ValueError, match="`rounds` is -1; it must be a non-negative integer"):
        nac.AdaptiveController(wam, rounds=-1)
    with pytest.raises(ValueError, match="`record_every` is -5"):
        nac.simulate(wam, nac.AdaptiveController(wam), record_every=-5)
    with pytest.raises(ValueError, match="`threads` is -1"):
        nac.sweep(tmp_path / "x.toml", tmp_path / "out", threads=-1)
    with pytest.raises(ValueError, match="`batch` is -8"):
        nac.sweep(tmp_path / "x.toml", tmp_path / "out", batch=-8)


def test_not_a_number_array(wam):
    with pytest.raises(ValueError, match="`q` cannot be read as a float64 array"):
        nac.gravity(wam, ["a"] * wam.nv)


def test_bad_controller_settings(wam):
    with pytest.raises(ValueError, match="unknown adaptation law `newton`.*natural-retraction"):
        nac.AdaptiveController(wam, "newton")
    with pytest.raises(ValueError, match="gain"):
        nac.AdaptiveController(wam, "natural", -1.0)
    with pytest.raises(ValueError, match="out of range"):
        nac.AdaptiveController(wam, "natural", links=[7])
    with pytest.raises(ValueError, match="`amplitude` has length 2, expected 7"):
        nac.AdaptiveController(wam, "natural", amplitude=[0.1, 0.2])
    with pytest.raises(ValueError, match="unknown integrator"):
        nac.simulate(wam, nac.AdaptiveController(wam), integrator="leapfrog")


def test_unknown_frame(wam):
    with pytest.raises(ValueError, match="no frame `hand`"):
        wam.frame_pose(np.zeros(wam.nv), "hand")


def test_sweep_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        nac.sweep(tmp_path / "missing.toml", tmp_path / "out")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 3\n")
    with pytest.raises(ValueError, match="bad.toml"):
        nac.sweep(bad, tmp_path / "out")


def test_sweep_without_a_current_directory_is_an_os_error(tmp_path, monkeypatch):
    # With no `root`, the robot path is taken from the current directory;
    # one that was removed under the process is a file-system error.
    gone = tmp_path / "gone"
    gone.mkdir()
    monkeypatch.chdir(gone)
    gone.rmdir()
    with pytest.raises(OSError, match="current directory"):
        nac.sweep(tmp_path / "experiment.toml", tmp_path / "out")
