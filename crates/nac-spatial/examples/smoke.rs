//! Smoke example: builds a transform and an inertia, and checks that momentum
//! is the same whichever frame it is computed in.

use nac_spatial::{Inertia, Mat3, Motion, Se3, Vec3};

fn main() {
    let body = Inertia::from_mass_com_inertia(
        2.0,
        Vec3::new(0.1, 0.0, 0.05),
        Mat3::from_diagonal(&Vec3::new(0.02, 0.03, 0.01)),
    );
    let x = Se3::from_xyz_rpy(Vec3::new(0.0, 0.2, 0.5), Vec3::new(0.1, -0.4, 1.2));
    let v = Motion::new(Vec3::new(0.3, -1.0, 0.5), Vec3::new(0.2, 0.0, -0.1));
    let a = x.act_force(&(body * v));
    let b = body.transformed(&x) * x.act_motion(&v);
    let err = (a - b).coord_norm();
    println!("momentum in parent frame: {:?}", a.to_vector().as_slice());
    println!("frame-consistency error:  {err:.3e}");
    assert!(err < 1e-12, "spatial algebra is inconsistent");
}
