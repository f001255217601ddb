//! Bounding ellipsoids: density realisability of a link's parameters on a
//! given region (Wensing, Kim and Slotine 2017).

use nac_spatial::{Mat3, Vec3};
use nac_spd::{Mat4, Vec10, inertial_params, pseudo_inertia};

/// A solid ellipsoid `{r : (r - c)^T R diag(1/a^2) R^T (r - c) <= 1}` in a
/// link's frame: centre `c`, semi-axes `a` along the columns of `R`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundingEllipsoid {
    /// Centre (m).
    pub center: Vec3,
    /// Semi-axes (m), positive.
    pub semi_axes: Vec3,
    /// Orientation: the axes are its columns.
    pub rotation: Mat3,
}

impl BoundingEllipsoid {
    /// The 4x4 matrix `Q` with `[r; 1]^T Q [r; 1] = 1 - (r - c)^T S (r - c)`,
    /// `S = R diag(1/a^2) R^T`: `Q = [[-S, S c], [c^T S, 1 - c^T S c]]`. A
    /// mass distribution inside the ellipsoid has `tr(Q P) >= 0`, the linear
    /// constraint the identification keeps by a log-barrier.
    pub fn q_matrix(&self) -> Mat4 {
        let inv =
            Vec3::new(1.0 / self.semi_axes.x.powi(2), 1.0 / self.semi_axes.y.powi(2), 1.0 / self.semi_axes.z.powi(2));
        let s = self.rotation * Mat3::from_diagonal(&inv) * self.rotation.transpose();
        let sc = s * self.center;
        let mut q = Mat4::zeros();
        q.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-s));
        q.fixed_view_mut::<3, 1>(0, 3).copy_from(&sc);
        q.fixed_view_mut::<1, 3>(3, 0).copy_from(&sc.transpose());
        q[(3, 3)] = 1.0 - self.center.dot(&sc);
        q
    }

    /// `tr(Q f(phi))`: non-negative for a density inside the ellipsoid.
    pub fn margin(&self, phi: &Vec10) -> f64 {
        (self.q_matrix() * pseudo_inertia(phi)).trace()
    }

    /// The ellipsoid of the uniform solid with the same mass, centre of mass
    /// and second moments as `phi` (semi-axes `sqrt(5 lambda_k)`, `lambda_k`
    /// the eigenvalues of the covariance of the mass about its centre),
    /// scaled by `scale`. `None` if `phi` has no positive mass or a
    /// degenerate covariance.
    pub fn equivalent(phi: &Vec10, scale: f64) -> Option<Self> {
        let m = phi[0];
        if !(m > 0.0 && scale > 0.0) {
            return None;
        }
        let p = pseudo_inertia(phi);
        let c = Vec3::new(p[(0, 3)], p[(1, 3)], p[(2, 3)]) / m;
        // Covariance of the mass about its centre: (Sigma - m c c^T) / m.
        let cov = (p.fixed_view::<3, 3>(0, 0) - c * c.transpose() * m) / m;
        let eig = nalgebra::SymmetricEigen::new(cov.into_owned());
        let axes = eig.eigenvalues;
        if axes.iter().any(|&l| l.is_nan() || l <= 0.0) {
            return None;
        }
        let semi_axes = Vec3::new(axes[0], axes[1], axes[2]).map(|l| scale * (5.0 * l).sqrt());
        let rotation = eig.eigenvectors;
        Some(Self { center: c, semi_axes, rotation })
    }
}

/// The parameters of a point mass `m` at `r` (a helper for tests and
/// examples: its `P` is singular, so it is on the boundary of the cone).
pub fn point_mass(m: f64, r: Vec3) -> Vec10 {
    let v = nalgebra::Vector4::new(r.x, r.y, r.z, 1.0);
    inertial_params(&(v * v.transpose() * m))
}
