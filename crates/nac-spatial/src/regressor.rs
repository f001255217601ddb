//! Linear-in-parameters forms of the body dynamics.
//!
//! Every quantity here is linear in the inertial parameters
//! `phi = [m, h, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]`, and these functions
//! return the matrix (or the transposed product) that multiplies `phi`.

use crate::{Force, Mat3, Mat6x10, Motion, Vec3, Vec10};

/// The 6x10 matrix `K(x)` with `I(phi) x = K(x) phi` (the momentum of a body
/// moving with `x`, as a linear function of `phi`).
///
/// With `x = [omega; v]`: the mass column is `[0; v]`, the column of `h_k` is
/// `[e_k x v; -e_k x omega]`, and the inertia columns hold `omega` in the
/// pattern of the symmetric product `bar I omega`.
pub fn inertia_regressor(x: &Motion) -> Mat6x10 {
    let (w, v) = (&x.ang, &x.lin);
    #[rustfmt::skip]
    let k = Mat6x10::from_row_slice(&[
        // m     h_x    h_y    h_z    Ixx  Iyy  Izz  Ixy  Iyz  Izx
        0.0,   0.0,   v.z,  -v.y,   w.x, 0.0, 0.0, w.y, 0.0, w.z,
        0.0,  -v.z,   0.0,   v.x,   0.0, w.y, 0.0, w.x, w.z, 0.0,
        0.0,   v.y,  -v.x,   0.0,   0.0, 0.0, w.z, 0.0, w.y, w.x,
        v.x,   0.0,  -w.z,   w.y,   0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        v.y,   w.z,   0.0,  -w.x,   0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        v.z,  -w.y,   w.x,   0.0,   0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    k
}

/// The gradient with respect to `phi` of the bilinear form `x . I(phi) y`,
/// i.e. `K(y)^T x`:
///
/// $$ x^T\mathcal I y = m\,v_x\!\cdot v_y + h\cdot(v_y\times\omega_x + v_x\times\omega_y)
///    + \omega_x^T \bar I\,\omega_y $$
#[inline]
pub fn bilinear_gradient(x: &Motion, y: &Motion) -> Vec10 {
    let (wx, vx, wy, vy) = (&x.ang, &x.lin, &y.ang, &y.lin);
    let h = vy.cross(wx) + vx.cross(wy);
    Vec10::from([
        vx.dot(vy),
        h.x,
        h.y,
        h.z,
        wx.x * wy.x,
        wx.y * wy.y,
        wx.z * wy.z,
        wx.x * wy.y + wx.y * wy.x,
        wx.y * wy.z + wx.z * wy.y,
        wx.z * wy.x + wx.x * wy.z,
    ])
}

/// The body regressor: the 6x10 matrix `A(a, V, w)` with
///
/// $$ A(a, V, w)\,\phi = \mathcal I(\phi)\,a + B(\mathcal I(\phi), V)\,w $$
///
/// where `B` is the Christoffel-consistent body Coriolis factor
/// ([`crate::Inertia::coriolis_apply`]). With `w = V` it is the Newton-Euler
/// regressor of `I a + V x* (I V)` (Atkeson, An and Hollerbach 1986). In
/// closed form, with `K` from [`inertia_regressor`]:
///
/// $$ A = K(a - \tfrac12 V\times w) + \tfrac12\,V\times^* K(w) + \tfrac12\,w\times^* K(V) $$
pub fn body_regressor(a: &Motion, v: &Motion, w: &Motion) -> Mat6x10 {
    let cols = body_regressor_columns(a, v, w);
    Mat6x10::from_fn(|r, c| if r < 3 { cols[c].ang[r] } else { cols[c].lin[r - 3] })
}

/// Column `k` of `K(x)` ([`inertia_regressor`]) as a force vector.
#[inline(always)]
fn inertia_regressor_column(x: &Motion, k: usize) -> Force {
    let (w, l) = (&x.ang, &x.lin);
    let z = Vec3::zeros();
    match k {
        0 => Force::new(z, *l),
        1 => Force::new(Vec3::new(0.0, -l.z, l.y), Vec3::new(0.0, w.z, -w.y)),
        2 => Force::new(Vec3::new(l.z, 0.0, -l.x), Vec3::new(-w.z, 0.0, w.x)),
        3 => Force::new(Vec3::new(-l.y, l.x, 0.0), Vec3::new(w.y, -w.x, 0.0)),
        4 => Force::new(Vec3::new(w.x, 0.0, 0.0), z),
        5 => Force::new(Vec3::new(0.0, w.y, 0.0), z),
        6 => Force::new(Vec3::new(0.0, 0.0, w.z), z),
        7 => Force::new(Vec3::new(w.y, w.x, 0.0), z),
        8 => Force::new(Vec3::new(0.0, w.z, w.y), z),
        _ => Force::new(Vec3::new(w.z, 0.0, w.x), z),
    }
}

/// The 10 columns of the body regressor [`body_regressor`] as force
/// vectors, `A e_k = I(e_k) a + B(I(e_k), V) w`: the form the multibody
/// regressor propagates. Same closed form as [`body_regressor`].
#[inline]
pub fn body_regressor_columns(a: &Motion, v: &Motion, w: &Motion) -> [Force; 10] {
    let a_eff = *a - v.cross(w) * 0.5;
    std::array::from_fn(|k| {
        inertia_regressor_column(&a_eff, k)
            + (v.cross_force(&inertia_regressor_column(w, k)) + w.cross_force(&inertia_regressor_column(v, k))) * 0.5
    })
}

/// `A(a, V, w)^T rho` without forming `A` ([`body_regressor`]): the gradient
/// with respect to `phi` of the power `rho . (I a + B(I, V) w)`. Using
/// `rho . (V x* f) = -(V x rho) . f`,
///
/// $$ A^T\rho = G(\rho, a - \tfrac12 V\times w) - \tfrac12 G(V\times\rho, w) - \tfrac12 G(w\times\rho, V) $$
///
/// with `G(x, y)` the [`bilinear_gradient`]. This is the per-link piece of the
/// adaptation signal `b = Y^T r` (paper eq. 9 and 23). It is evaluated
/// through the factored form [`BodyRegressor`], which costs about half as
/// much as the three gradients (the formula above is the test reference).
#[inline]
pub fn body_regressor_transpose_apply(a: &Motion, v: &Motion, w: &Motion, rho: &Motion) -> Vec10 {
    BodyRegressor::new(a, v, w).transpose_apply(rho)
}

/// The body regressor `A(a, V, w)` of [`body_regressor`] in factored form,
/// for projecting one body's regressor on many motion vectors (the
/// multibody regressor projects it on the screw of every joint that
/// supports the body).
///
/// With `V = [omega; nu]`, `w = [sigma; mu]` and
/// `alpha = a_ang - omega x sigma / 2`, the ten columns of `A` are
///
/// - mass: `[0; f_m]`, a pure force, with `f_m = a_lin + sigma x nu`;
/// - first moment `h_k`: `[e_k x f_m; M e_k]`, with
///   `M = [alpha] + (sigma omega^T + omega sigma^T) / 2 - (omega . sigma) 1`;
/// - rotational inertia with basis matrix `E` (`I_xx`: `e_x e_x^T`, `I_xy`:
///   `e_x e_y^T + e_y e_x^T`, ...): `[E alpha + (omega x E sigma + sigma x E omega) / 2; 0]`,
///   a pure moment.
///
/// (From the closed form of [`body_regressor`]: the moment of the mass
/// column and the force of the inertia columns cancel, and the moment of the
/// `h` columns collapses by the Jacobi identity.) So for `rho = [u; l]`,
///
/// $$ A^T\rho = \big[\,l\cdot f_m,\ \ f_m\times u + M^T l,\ \ (u\cdot n_k)_{k=1..6}\big], $$
///
/// 36 multiplications once the 21 numbers `f_m`, `M`, `n_k` are formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyRegressor {
    /// `f_m`, the force per unit mass.
    mass: Vec3,
    /// `M^T`, so that the linear parts of the `h` columns pair with `l` as `M^T l`.
    moment_t: Mat3,
    /// The moments `n_k` of the six rotational-inertia columns.
    rot: [Vec3; 6],
}

impl BodyRegressor {
    /// Factors `A(a, V, w)` (type docs).
    #[inline]
    pub fn new(a: &Motion, v: &Motion, w: &Motion) -> Self {
        let (om, nu, sg) = (&v.ang, &v.lin, &w.ang);
        let al = a.ang - om.cross(sg) * 0.5;
        let mass = a.lin + sg.cross(nu);
        // p_ab = (omega_a sigma_b + omega_b sigma_a) / 2.
        let (p00, p11, p22) = (om.x * sg.x, om.y * sg.y, om.z * sg.z);
        let p01 = 0.5 * (om.x * sg.y + om.y * sg.x);
        let p12 = 0.5 * (om.y * sg.z + om.z * sg.y);
        let p20 = 0.5 * (om.z * sg.x + om.x * sg.z);
        let d = p00 + p11 + p22;
        // M^T = sym - [alpha] (the symmetric part of M is p - (omega . sigma) 1).
        #[rustfmt::skip]
        let moment_t = Mat3::new(
            p00 - d,  p01 + al.z, p20 - al.y,
            p01 - al.z, p11 - d,  p12 + al.x,
            p20 + al.y, p12 - al.x, p22 - d,
        );
        let rot = [
            Vec3::new(al.x, p20, -p01),
            Vec3::new(-p12, al.y, p01),
            Vec3::new(p12, -p20, al.z),
            Vec3::new(al.y - p20, al.x + p12, p00 - p11),
            Vec3::new(p11 - p22, al.z - p01, al.y + p20),
            Vec3::new(al.z + p01, p22 - p00, al.x - p12),
        ];
        Self { mass, moment_t, rot }
    }

    /// Column `k` of `A` as a force vector (as [`body_regressor_columns`]).
    ///
    /// # Panics
    /// If `k >= 10`.
    pub fn column(&self, k: usize) -> Force {
        match k {
            0 => Force::new(Vec3::zeros(), self.mass),
            1..=3 => {
                let mut e = Vec3::zeros();
                e[k - 1] = 1.0;
                Force::new(e.cross(&self.mass), self.moment_t.row(k - 1).transpose())
            }
            4..=9 => Force::new(self.rot[k - 4], Vec3::zeros()),
            _ => panic!("BodyRegressor::column: index {k} out of range 0..10"),
        }
    }

    /// The 6x10 matrix `A` (as [`body_regressor`]).
    pub fn matrix(&self) -> Mat6x10 {
        let mut out = Mat6x10::zeros();
        for k in 0..10 {
            let c = self.column(k);
            out.fixed_view_mut::<3, 1>(0, k).copy_from(&c.ang);
            out.fixed_view_mut::<3, 1>(3, k).copy_from(&c.lin);
        }
        out
    }

    /// `A^T rho`, the ten powers `rho . (A e_k)` (type docs); equal to
    /// [`body_regressor_transpose_apply`].
    #[inline]
    pub fn transpose_apply(&self, rho: &Motion) -> Vec10 {
        let (u, l) = (&rho.ang, &rho.lin);
        let h = self.mass.cross(u) + self.moment_t * l;
        let r = &self.rot;
        Vec10::from([
            l.dot(&self.mass),
            h.x,
            h.y,
            h.z,
            u.dot(&r[0]),
            u.dot(&r[1]),
            u.dot(&r[2]),
            u.dot(&r[3]),
            u.dot(&r[4]),
            u.dot(&r[5]),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Inertia;
    use crate::inertia::tests::inertia;
    use crate::vectors::tests::motion;
    use proptest::prelude::*;

    fn force_of(v: nalgebra::Vector6<f64>) -> Force {
        Force::from_vector(&v)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

        #[test]
        fn inertia_regressor_times_phi_is_momentum(i in inertia(), x in motion(3.0)) {
            let lhs = force_of(inertia_regressor(&x) * i.to_phi());
            prop_assert!((lhs - i * x).coord_norm() < 1e-10);
        }

        #[test]
        fn bilinear_gradient_is_exact(i in inertia(), x in motion(3.0), y in motion(3.0)) {
            let lhs = bilinear_gradient(&x, &y).dot(&i.to_phi());
            prop_assert!((lhs - x.dot(&(i * y))).abs() < 1e-9);
        }

        #[test]
        fn body_regressor_times_phi_is_newton_euler(i in inertia(), a in motion(3.0), v in motion(3.0)) {
            // With w = V: I a + V x* (I V), written out directly.
            let direct = i * a + v.cross_force(&(i * v));
            let lhs = force_of(body_regressor(&a, &v, &v) * i.to_phi());
            prop_assert!((lhs - direct).coord_norm() < 1e-9 * (1.0 + direct.coord_norm()));
        }

        #[test]
        fn body_regressor_times_phi_is_slotine_li(i in inertia(), a in motion(3.0), v in motion(3.0), w in motion(3.0)) {
            let direct = i * a + i.coriolis_apply(&v, &w);
            let lhs = force_of(body_regressor(&a, &v, &w) * i.to_phi());
            prop_assert!((lhs - direct).coord_norm() < 1e-9 * (1.0 + direct.coord_norm()));
        }

        #[test]
        fn columns_match_the_matrix_regressor(x in motion(3.0), k in 0usize..10) {
            let col = inertia_regressor(&x).column(k).into_owned();
            prop_assert!((force_of(col) - inertia_regressor_column(&x, k)).coord_norm() < 1e-15);
        }

        #[test]
        fn transpose_apply_matches_bilinear_gradients(a in motion(3.0), v in motion(3.0), w in motion(3.0), rho in motion(3.0)) {
            let a_eff = a - v.cross(&w) * 0.5;
            let expected = bilinear_gradient(&rho, &a_eff)
                - (bilinear_gradient(&v.cross(&rho), &w) + bilinear_gradient(&w.cross(&rho), &v)) * 0.5;
            let lhs = body_regressor_transpose_apply(&a, &v, &w, &rho);
            prop_assert!((lhs - expected).norm() < 1e-11 * (1.0 + expected.norm()));
        }

        #[test]
        fn transpose_apply_matches_matrix(a in motion(3.0), v in motion(3.0), w in motion(3.0), rho in motion(3.0)) {
            let lhs = body_regressor_transpose_apply(&a, &v, &w, &rho);
            let rhs = body_regressor(&a, &v, &w).transpose() * rho.to_vector();
            prop_assert!((lhs - rhs).norm() < 1e-10 * (1.0 + rhs.norm()));
        }

        #[test]
        fn factored_regressor_matches_columns(a in motion(3.0), v in motion(3.0), w in motion(3.0), rho in motion(3.0)) {
            let f = BodyRegressor::new(&a, &v, &w);
            let cols = body_regressor_columns(&a, &v, &w);
            for (k, col) in cols.iter().enumerate() {
                prop_assert!((f.column(k) - *col).coord_norm() < 1e-12 * (1.0 + col.coord_norm()));
            }
            let m = body_regressor(&a, &v, &w);
            prop_assert!((f.matrix() - m).norm() < 1e-12 * (1.0 + m.norm()));
            let expected = body_regressor_transpose_apply(&a, &v, &w, &rho);
            prop_assert!((f.transpose_apply(&rho) - expected).norm() < 1e-11 * (1.0 + expected.norm()));
            let expected = m.transpose() * rho.to_vector();
            prop_assert!((f.transpose_apply(&rho) - expected).norm() < 1e-11 * (1.0 + expected.norm()));
        }

        #[test]
        fn regressor_columns_are_unit_parameter_forces(a in motion(3.0), v in motion(3.0), w in motion(3.0), k in 0usize..10) {
            let mut e = Vec10::zeros();
            e[k] = 1.0;
            let unit = Inertia::from_phi(&e);
            let col = body_regressor(&a, &v, &w).column(k).into_owned();
            let direct = unit * a + unit.coriolis_apply(&v, &w);
            prop_assert!((force_of(col) - direct).coord_norm() < 1e-10 * (1.0 + direct.coord_norm()));
        }
    }
}
