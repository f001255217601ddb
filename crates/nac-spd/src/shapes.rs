//! Uniform solid shapes as inertial parameters.

use crate::{SpdError, Vec10, inertial_params, transform_params};
use nac_spatial::{Mat4, Se3};

/// A uniform solid body, centred at its frame's origin with its symmetry
/// axes along the frame's axes. Its parameters follow from the second moment
/// `Sigma` (the top-left block of the pseudo-inertia, paper eq. 10), which
/// for these shapes is diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A solid sphere: `Sigma = m r^2 / 5 * 1`.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A solid ellipsoid with semi-axes `(a, b, c)` along x, y, z:
    /// `Sigma = m / 5 * diag(a^2, b^2, c^2)`.
    Ellipsoid {
        /// Semi-axes (m).
        semi_axes: [f64; 3],
    },
    /// A solid box with side lengths `(l_x, l_y, l_z)`:
    /// `Sigma = m / 12 * diag(l_x^2, l_y^2, l_z^2)`.
    Box {
        /// Side lengths (m).
        sides: [f64; 3],
    },
    /// A solid cylinder along z:
    /// `Sigma = diag(m r^2 / 4, m r^2 / 4, m l^2 / 12)`.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m).
        length: f64,
    },
    /// A point mass, the limit of every shape as its size goes to zero:
    /// `Sigma = 0`. Its pseudo-inertia is singular (rank one), so it is not
    /// strictly physically consistent and cannot start the natural law.
    PointMass,
}

fn check(what: &'static str, value: f64) -> Result<f64, SpdError> {
    if value.is_finite() && value > 0.0 { Ok(value) } else { Err(SpdError::InvalidArgument { what, value }) }
}

impl Shape {
    /// The parameters `phi` of this shape with mass `mass`, about its centre,
    /// in its own axes.
    ///
    /// # Errors
    /// [`SpdError::InvalidArgument`] if the mass or a dimension is not finite
    /// and positive.
    pub fn params(&self, mass: f64) -> Result<Vec10, SpdError> {
        let m = check("mass", mass)?;
        let diag = match *self {
            Shape::Sphere { radius } => {
                let r = check("sphere radius", radius)?;
                [m * r * r / 5.0; 3]
            }
            Shape::Ellipsoid { semi_axes: [a, b, c] } => {
                let (a, b, c) = (check("semi-axis a", a)?, check("semi-axis b", b)?, check("semi-axis c", c)?);
                [m * a * a / 5.0, m * b * b / 5.0, m * c * c / 5.0]
            }
            Shape::Box { sides: [x, y, z] } => {
                let (x, y, z) = (check("box side x", x)?, check("box side y", y)?, check("box side z", z)?);
                [m * x * x / 12.0, m * y * y / 12.0, m * z * z / 12.0]
            }
            Shape::Cylinder { radius, length } => {
                let r = check("cylinder radius", radius)?;
                let l = check("cylinder length", length)?;
                [m * r * r / 4.0, m * r * r / 4.0, m * l * l / 12.0]
            }
            Shape::PointMass => [0.0; 3],
        };
        let mut p = Mat4::zeros();
        p[(0, 0)] = diag[0];
        p[(1, 1)] = diag[1];
        p[(2, 2)] = diag[2];
        p[(3, 3)] = m;
        Ok(inertial_params(&p))
    }

    /// The parameters of this shape placed at `pose` (the pose of the shape's
    /// frame in the frame the parameters are wanted in): `T P T^T`.
    ///
    /// # Errors
    /// As [`Shape::params`].
    pub fn params_at(&self, mass: f64, pose: &Se3) -> Result<Vec10, SpdError> {
        Ok(transform_params(pose, &self.params(mass)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{consistency, triangle_inequalities};
    use approx::assert_relative_eq;
    use nac_spatial::{Inertia, Vec3};

    fn moments(phi: &Vec10) -> [f64; 3] {
        let i = Inertia::from_phi(phi).rot;
        // Symmetric shapes in their own axes have no products of inertia.
        assert_eq!([i[(0, 1)], i[(1, 2)], i[(0, 2)]], [0.0; 3]);
        [i[(0, 0)], i[(1, 1)], i[(2, 2)]]
    }

    #[test]
    fn textbook_moments_of_inertia() {
        // Sphere: 2/5 m r^2.
        let s = Shape::Sphere { radius: 0.1 }.params(3.0).unwrap();
        for j in moments(&s) {
            assert_relative_eq!(j, 0.4 * 3.0 * 0.01, epsilon = 1e-15);
        }
        // Ellipsoid: m (b^2 + c^2) / 5, ...
        let e = Shape::Ellipsoid { semi_axes: [0.1, 0.2, 0.3] }.params(2.0).unwrap();
        let [a, b, c] = moments(&e);
        assert_relative_eq!(a, 2.0 * (0.04 + 0.09) / 5.0, epsilon = 1e-15);
        assert_relative_eq!(b, 2.0 * (0.01 + 0.09) / 5.0, epsilon = 1e-15);
        assert_relative_eq!(c, 2.0 * (0.01 + 0.04) / 5.0, epsilon = 1e-15);
        // Box: m (l_y^2 + l_z^2) / 12, ...
        let bx = Shape::Box { sides: [0.1, 0.2, 0.3] }.params(1.2).unwrap();
        assert_relative_eq!(moments(&bx)[0], 1.2 * (0.04 + 0.09) / 12.0, epsilon = 1e-15);
        // Cylinder: I_zz = m r^2 / 2, I_xx = m (3 r^2 + l^2) / 12.
        let cy = Shape::Cylinder { radius: 0.05, length: 0.4 }.params(2.0).unwrap();
        let [x, _, z] = moments(&cy);
        assert_relative_eq!(z, 2.0 * 0.0025 / 2.0, epsilon = 1e-15);
        assert_relative_eq!(x, 2.0 * (3.0 * 0.0025 + 0.16) / 12.0, epsilon = 1e-15);
        for phi in [s, e, bx, cy] {
            assert!(consistency(&phi).is_consistent());
            assert!(triangle_inequalities(&phi).is_satisfied());
        }
    }

    #[test]
    fn point_mass_is_on_the_boundary() {
        let p = Shape::PointMass.params(1.0).unwrap();
        assert_eq!(consistency(&p).relative(), 0.0);
        let q = Shape::PointMass.params_at(1.0, &Se3::from_translation(Vec3::new(0.1, 0.2, 0.3))).unwrap();
        assert!(consistency(&q).relative().abs() < 1e-12);
    }

    #[test]
    fn placed_shapes_move_their_centre_of_mass() {
        let pose = Se3::from_xyz_rpy(Vec3::new(0.05, 0.04, -0.07), Vec3::new(0.3, 0.2, 0.1));
        let phi = Shape::Ellipsoid { semi_axes: [0.1375, 0.2165, 0.1082] }.params_at(3.0, &pose).unwrap();
        let body = Inertia::from_phi(&phi);
        assert_relative_eq!(body.com(), pose.trans, epsilon = 1e-15);
        assert_relative_eq!(body.mass, 3.0);
    }

    #[test]
    fn invalid_dimensions_are_named() {
        let err = Shape::Sphere { radius: -0.1 }.params(1.0).unwrap_err();
        assert!(err.to_string().contains("sphere radius"), "{err}");
        let err = Shape::Box { sides: [0.1, f64::NAN, 0.1] }.params(1.0).unwrap_err();
        assert!(err.to_string().contains("box side y"), "{err}");
        let err = Shape::PointMass.params(0.0).unwrap_err();
        assert!(err.to_string().contains("mass"), "{err}");
    }
}
