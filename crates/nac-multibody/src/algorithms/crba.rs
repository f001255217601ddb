//! The composite-rigid-body algorithm for the mass matrix (RBDA table 6.2).

use crate::error::{DynamicsError, check_data, check_len};
use crate::{Data, JointKind, Model};
use nac_spatial::{Mat3, Se3, Vec3};
use nalgebra::DMatrix;

/// The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm
/// (RBDA table 6.2). O(n d) with `d` the depth of the tree.
///
/// Everything is in base coordinates (Pinocchio's `WORLD` convention): each
/// body's inertia is moved to the base once, `I^w_i = X_i^* I_i X_i^-1`
/// (on the 10 parameters, as [`nac_spatial::Inertia::transformed`]), the
/// composites `I^c_i = I^w_i + sum_children I^c_child` are plain sums, and
/// with the joint screws `S^w_j` in base coordinates
/// `M_ji = M_ij = S^w_j . (I^c_i S^w_i)` for every `j` supporting `i`: one
/// 6-vector dot product per entry instead of moving a force inwards joint by
/// joint. The joints' armatures are added on the diagonal, `M + diag(Ia)`.
///
/// # Floating point
/// The kernel holds every 3-vector and matrix column in four lanes (the
/// fourth a zero), so that under the AVX2+FMA dispatch
/// (`nac_spd::update::dispatch_four_wide`) a column operation is one
/// instruction, and it accumulates products with fused multiply-adds,
/// `fma(a_2, b_2, fma(a_1, b_1, a_0 b_0))`. The joints' sines and cosines
/// are the batch kernels' vector ones ([`crate::batch::sin_cos`], within one
/// unit in the last place of libm's). On a machine without FMA,
/// `f64::mul_add` is libm's `fma`, correctly rounded in glibc and musl, so
/// the result is the same there too (`docs/dependencies.md` on C runtimes
/// whose `fma` is not). The composites' 3x3 blocks are symmetric only to
/// rounding (each column is formed on its own); `M` is exactly symmetric,
/// each off-diagonal entry being computed once and stored twice. It agrees with the inverse dynamics
/// (`M e_j = RNEA(q, 0, e_j) - RNEA(q, 0, 0)`) to rounding, not bit for
/// bit; so do the poses it leaves for [`Data::body_pose`].
///
/// # Errors
/// [`DynamicsError::Dimension`] if `q` has the wrong length.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>, DynamicsError> {
    check_data(data, model.nv())?;
    check_len("q", q, model.nv())?;
    nac_spd::update::dispatch_four_wide(CrbaOp { model, data: &mut *data, q });
    Ok(&data.mass)
}

/// [`crba`] under the machine's AVX2+FMA dispatch.
struct CrbaOp<'a> {
    model: &'a Model,
    data: &'a mut Data,
    q: &'a [f64],
}

impl pulp::WithSimd for CrbaOp<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = pulp::x86::V3::try_new() {
            return crba_kernel(four::Avx(avx), self.model, self.data, self.q);
        }
        crba_kernel(four::Portable, self.model, self.data, self.q);
    }
}

/// A 3-vector (or matrix column) in four lanes, the fourth zero (in the
/// composite's `[h, m]`, the mass).
type V4 = [f64; 4];

/// Four-lane arithmetic, twice: [`four::Avx`] with AVX2 and FMA registers
/// (one instruction per operation) and [`four::Portable`] on arrays. Both
/// perform the same correctly rounded operations, so they give the same
/// bits (tested).
mod four {
    use super::V4;

    pub(super) trait Four: Copy {
        type V: Copy;
        fn load(self, a: V4) -> Self::V;
        fn store(self, v: Self::V) -> V4;
        fn splat(self, x: f64) -> Self::V;
        /// `a b + c`, one rounding per lane.
        fn madd(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
        /// `a b - c`, one rounding per lane.
        fn msub(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
        fn mul(self, a: Self::V, b: Self::V) -> Self::V;
        fn add(self, a: Self::V, b: Self::V) -> Self::V;
        fn sub(self, a: Self::V, b: Self::V) -> Self::V;
        /// Lanes `[1, 2, 0, 3]`.
        fn yzx(self, a: Self::V) -> Self::V;
        /// Lanes `[2, 0, 1, 3]`.
        fn zxy(self, a: Self::V) -> Self::V;
        /// Lanes 0 to 2 of `a`, lane 3 `x`.
        fn with_last(self, a: Self::V, x: f64) -> Self::V;
    }

    #[derive(Clone, Copy)]
    pub(super) struct Portable;

    impl Four for Portable {
        type V = V4;
        #[inline(always)]
        fn load(self, a: V4) -> V4 {
            a
        }
        #[inline(always)]
        fn store(self, v: V4) -> V4 {
            v
        }
        #[inline(always)]
        fn splat(self, x: f64) -> V4 {
            [x; 4]
        }
        #[inline(always)]
        fn madd(self, a: V4, b: V4, c: V4) -> V4 {
            std::array::from_fn(|l| a[l].mul_add(b[l], c[l]))
        }
        #[inline(always)]
        fn msub(self, a: V4, b: V4, c: V4) -> V4 {
            std::array::from_fn(|l| a[l].mul_add(b[l], -c[l]))
        }
        #[inline(always)]
        fn mul(self, a: V4, b: V4) -> V4 {
            std::array::from_fn(|l| a[l] * b[l])
        }
        #[inline(always)]
        fn add(self, a: V4, b: V4) -> V4 {
            std::array::from_fn(|l| a[l] + b[l])
        }
        #[inline(always)]
        fn sub(self, a: V4, b: V4) -> V4 {
            std::array::from_fn(|l| a[l] - b[l])
        }
        #[inline(always)]
        fn yzx(self, a: V4) -> V4 {
            [a[1], a[2], a[0], a[3]]
        }
        #[inline(always)]
        fn zxy(self, a: V4) -> V4 {
            [a[2], a[0], a[1], a[3]]
        }
        #[inline(always)]
        fn with_last(self, a: V4, x: f64) -> V4 {
            [a[0], a[1], a[2], x]
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[derive(Clone, Copy)]
    pub(super) struct Avx(pub(super) pulp::x86::V3);

    #[cfg(target_arch = "x86_64")]
    impl Four for Avx {
        type V = core::arch::x86_64::__m256d;
        #[inline(always)]
        fn load(self, a: V4) -> Self::V {
            pulp::cast(a)
        }
        #[inline(always)]
        fn store(self, v: Self::V) -> V4 {
            pulp::cast(v)
        }
        #[inline(always)]
        fn splat(self, x: f64) -> Self::V {
            self.0.avx._mm256_set1_pd(x)
        }
        #[inline(always)]
        fn madd(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V {
            self.0.fma._mm256_fmadd_pd(a, b, c)
        }
        #[inline(always)]
        fn msub(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V {
            self.0.fma._mm256_fmsub_pd(a, b, c)
        }
        #[inline(always)]
        fn mul(self, a: Self::V, b: Self::V) -> Self::V {
            self.0.avx._mm256_mul_pd(a, b)
        }
        #[inline(always)]
        fn add(self, a: Self::V, b: Self::V) -> Self::V {
            self.0.avx._mm256_add_pd(a, b)
        }
        #[inline(always)]
        fn sub(self, a: Self::V, b: Self::V) -> Self::V {
            self.0.avx._mm256_sub_pd(a, b)
        }
        #[inline(always)]
        fn yzx(self, a: Self::V) -> Self::V {
            self.0.avx2._mm256_permute4x64_pd::<0b11_00_10_01>(a)
        }
        #[inline(always)]
        fn zxy(self, a: Self::V) -> Self::V {
            self.0.avx2._mm256_permute4x64_pd::<0b11_01_00_10>(a)
        }
        #[inline(always)]
        fn with_last(self, a: Self::V, x: f64) -> Self::V {
            self.0.avx._mm256_blend_pd::<0b1000>(a, self.splat(x))
        }
    }
}

use four::Four;

/// `r v = r_0 v_0 + r_1 v_1 + r_2 v_2`.
#[inline(always)]
fn mat_vec<F: Four>(f: F, r: &[F::V; 3], v: [f64; 3]) -> F::V {
    f.madd(r[2], f.splat(v[2]), f.madd(r[1], f.splat(v[1]), f.mul(r[0], f.splat(v[0]))))
}

/// `a x b = a_yzx b_zxy - a_zxy b_yzx` (lane 3: `a_3 b_3 - a_3 b_3`).
#[inline(always)]
fn cross<F: Four>(f: F, a: F::V, b: F::V) -> F::V {
    f.msub(f.yzx(a), f.zxy(b), f.mul(f.zxy(a), f.yzx(b)))
}

/// The rotation of two columns `(a, b)` by `(s, c)`: `(c a + s b, c b - s a)`.
#[inline(always)]
fn turn<F: Four>(f: F, a: F::V, b: F::V, (s, c): (F::V, F::V)) -> (F::V, F::V) {
    (f.madd(b, s, f.mul(a, c)), f.msub(b, c, f.mul(a, s)))
}

/// Column `y` of `D = t k^T + k t^T`: `t k_y + k t_y`.
#[inline(always)]
fn dyad<F: Four>(f: F, t: F::V, k: F::V, t_y: f64, k_y: f64) -> F::V {
    f.madd(t, f.splat(k_y), f.mul(k, f.splat(t_y)))
}

/// `s . [f_ang; f_lin]` for a screw `s = [w; v]`.
#[inline(always)]
fn screw_dot<F: Four>(f: F, s: &[V4; 2], f_ang: F::V, f_lin: F::V) -> f64 {
    let p = f.store(f.madd(f.load(s[1]), f_lin, f.mul(f.load(s[0]), f_ang)));
    (p[0] + p[1]) + p[2]
}

#[inline(always)]
fn first3(v: V4) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// Columns of an nalgebra matrix.
#[inline(always)]
fn columns(m: &Mat3) -> [[f64; 3]; 3] {
    [[m.m11, m.m21, m.m31], [m.m12, m.m22, m.m32], [m.m13, m.m23, m.m33]]
}

#[inline(always)]
fn vec3(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[inline(always)]
fn crba_kernel<F: Four>(f: F, model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.nv();
    let identity = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0; 4]];
    let unit = [f.load(identity[0]), f.load(identity[1]), f.load(identity[2])];
    // Outward: poses, joint screws and body inertias in base coordinates.
    super::joint_sines_in(model, data, q);
    for i in 0..n {
        let joint = model.joint(i);
        let parent = match model.parent(i) {
            Some(p) => data.crba_pose[p],
            None => identity,
        };
        let rp = [f.load(parent[0]), f.load(parent[1]), f.load(parent[2])];
        let aligned = match (joint.kind, joint.alignment()) {
            (JointKind::Revolute, (Some(k), sign)) => Some((k, sign)),
            _ => None,
        };
        // Rotation and translation of the child frame in the parent: the
        // fixed placement for a revolute joint about a coordinate axis (its
        // rotation follows), otherwise the whole joint transform.
        let local = match aligned {
            Some(_) => joint.placement,
            None => joint.transform(q[i]),
        };
        let x = columns(&local.rot);
        let b = [mat_vec(f, &rp, x[0]), mat_vec(f, &rp, x[1]), mat_vec(f, &rp, x[2])];
        let t = f.add(f.load(parent[3]), mat_vec(f, &rp, vec3(&local.trans)));
        let (r, screw) = match aligned {
            Some((k, sign)) => {
                // R_0 R_k(sigma q): with (a, b) the axes after k in cyclic
                // order, e_a goes to c e_a + s e_b and e_b to c e_b - s e_a.
                let sc = (f.splat(data.sin_q[i]), f.splat(data.cos_q[i]));
                let r = match k {
                    0 => {
                        let (y, z) = turn(f, b[1], b[2], sc);
                        [b[0], y, z]
                    }
                    1 => {
                        let (z, x) = turn(f, b[2], b[0], sc);
                        [x, b[1], z]
                    }
                    _ => {
                        let (x, y) = turn(f, b[0], b[1], sc);
                        [x, y, b[2]]
                    }
                };
                let column = match k {
                    0 => r[0],
                    1 => r[1],
                    _ => r[2],
                };
                let w = f.mul(column, f.splat(sign));
                (r, [w, cross(f, t, w)])
            }
            None => {
                let d = mat_vec(f, &b, vec3(joint.axis()));
                match joint.kind {
                    JointKind::Revolute => (b, [d, cross(f, t, d)]),
                    JointKind::Prismatic => (b, [f.splat(0.0), d]),
                }
            }
        };
        let (ra, ta) = ([f.store(r[0]), f.store(r[1]), f.store(r[2])], f.store(t));
        data.crba_pose[i] = [ra[0], ra[1], ra[2], ta];
        data.crba_screw[i] = [f.store(screw[0]), f.store(screw[1])];
        #[rustfmt::skip]
        let rot = Mat3::new(
            ra[0][0], ra[1][0], ra[2][0],
            ra[0][1], ra[1][1], ra[2][1],
            ra[0][2], ra[1][2], ra[2][2],
        );
        data.x_world[i] = Se3::new(rot, Vec3::new(ta[0], ta[1], ta[2]));
        // The body's inertia in base coordinates, X^* I X^-1 as in
        // `Inertia::transformed`: with g = R h and k = g + m t / 2,
        // bar I' = R bar I R^T + tr(D) 1 - D, D = t k^T + k t^T, h' = g + m t.
        let inertia = model.inertia(i);
        let m = inertia.mass;
        let g = mat_vec(f, &r, vec3(&inertia.h));
        let kv = f.madd(t, f.splat(0.5 * m), g);
        let bar = columns(&inertia.rot);
        let ri = [mat_vec(f, &r, bar[0]), mat_vec(f, &r, bar[1]), mat_vec(f, &r, bar[2])];
        let ka = f.store(kv);
        let trace_d = 2.0 * ta[2].mul_add(ka[2], ta[1].mul_add(ka[1], ta[0] * ka[0]));
        // Column y: (R bar I R^T) e_y = (R bar I) (row y of R), minus D e_y,
        // plus tr(D) e_y.
        let mut composite = [[0.0; 4]; 4];
        for y in 0..3 {
            let rir = mat_vec(f, &ri, [ra[0][y], ra[1][y], ra[2][y]]);
            composite[y] = f.store(f.madd(unit[y], f.splat(trace_d), f.sub(rir, dyad(f, t, kv, ta[y], ka[y]))));
        }
        composite[3] = f.store(f.with_last(f.madd(t, f.splat(m), g), m));
        data.crba_composite[i] = composite;
    }
    // Inward: body i's composite is complete once its descendants (later
    // bodies) have been added; its column of M follows, then it joins its
    // parent's composite.
    let mass = data.mass.as_mut_slice();
    mass.fill(0.0);
    for i in (0..n).rev() {
        let c = data.crba_composite[i];
        let [w, v] = data.crba_screw[i];
        // I s = [bar I w + h x v; m v - h x w].
        let bar = [f.load(c[0]), f.load(c[1]), f.load(c[2])];
        let hm = f.load(c[3]);
        let (wv, vv) = (f.load(w), f.load(v));
        let f_ang = f.add(mat_vec(f, &bar, first3(w)), cross(f, hm, vv));
        let f_lin = f.msub(vv, f.splat(c[3][3]), cross(f, hm, wv));
        mass[i * n + i] = screw_dot(f, &data.crba_screw[i], f_ang, f_lin) + model.armature(i);
        for &j in model.ancestors(i) {
            let mji = screw_dot(f, &data.crba_screw[j], f_ang, f_lin);
            mass[i * n + j] = mji;
            mass[j * n + i] = mji;
        }
        if let Some(p) = model.parent(i) {
            let cp = &mut data.crba_composite[p];
            for (a, b) in cp.iter_mut().zip(c) {
                *a = f.store(f.add(f.load(*a), f.load(b)));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{JointLimits, ModelBuilder};
    use nac_spatial::{Vec10, exp_so3};

    /// Mass 1.5, centre of mass (0.1, -0.05, 0.2), a full rotational inertia
    /// about the origin: consistent.
    const PHI: [f64; 10] = [1.5, 0.15, -0.075, 0.3, 0.2, 0.25, 0.15, 0.01, -0.02, 0.015];

    /// Bodies `spec = (parent, kind, axis)` on rotated, offset placements,
    /// with armature on every joint.
    fn model(name: &str, spec: &[(Option<usize>, JointKind, Vec3)]) -> Model {
        let mut b = ModelBuilder::new(name);
        for (k, &(parent, kind, axis)) in spec.iter().enumerate() {
            let x = k as f64;
            let placement = Se3::new(
                exp_so3(&Vec3::new(0.3 * x - 0.7, 1.1 - 0.2 * x, 0.5 + 0.1 * x)),
                Vec3::new(0.1 * x, -0.2, 0.3 - 0.05 * x),
            );
            b.add_body(
                format!("b{k}"),
                parent,
                format!("j{k}"),
                kind,
                axis,
                placement,
                JointLimits::NONE,
                Vec10::from(PHI),
            )
            .unwrap();
        }
        let mut m = b.build(true).unwrap();
        for j in 0..m.nv() {
            let psi = crate::JointParams { armature: 0.01 * (j + 1) as f64, ..crate::JointParams::ZERO };
            m.set_joint_params(j, psi).unwrap();
        }
        m
    }

    /// Every kind of joint the kernel distinguishes: revolute about each
    /// signed coordinate axis and about a general axis, prismatic (aligned
    /// and tilted); a branched tree, and chains of 1 to 5 bodies (fewer
    /// than the four joints whose sines one vector call computes, and more).
    fn models() -> Vec<Model> {
        use JointKind::{Prismatic, Revolute};
        let tree = [
            (None, Revolute, Vec3::z()),
            (Some(0), Prismatic, Vec3::new(0.3, -0.2, 1.0)),
            (Some(0), Revolute, Vec3::new(1.0, 2.0, -0.5)),
            (Some(1), Revolute, Vec3::x()),
            (Some(2), Prismatic, Vec3::y()),
            (Some(4), Revolute, -Vec3::y()),
            (Some(3), Revolute, -Vec3::z()),
            (Some(6), Revolute, Vec3::y()),
            (Some(0), Revolute, -Vec3::x()),
        ];
        let chain = [Vec3::y(), -Vec3::x(), -Vec3::z(), Vec3::new(0.2, -1.0, 0.4), Vec3::x()];
        let mut out = vec![model("tree", &tree)];
        for n in 1..=chain.len() {
            let spec: Vec<_> =
                (0..n).map(|k| (k.checked_sub(1), if k == 3 { Prismatic } else { Revolute }, chain[k])).collect();
            out.push(model(&format!("chain{n}"), &spec));
        }
        let asset = |name: &str| format!("{}/../../assets/robots/{name}", env!("CARGO_MANIFEST_DIR"));
        for name in ["wam7.urdf", "panda.urdf", "ur5.urdf"] {
            out.push(Model::from_urdf_file(asset(name)).unwrap());
        }
        out
    }

    /// Joint positions: ordinary ones, and ones the vector sines hand to
    /// libm (beyond 1e5 rad, infinite, NaN), signed zeros and quarter turns.
    fn positions(n: usize) -> Vec<Vec<f64>> {
        let mut out: Vec<Vec<f64>> =
            (0..12).map(|s| (0..n).map(|i| (1.7 * (s * n + i) as f64).sin() * 3.0).collect()).collect();
        let special = [0.0, -0.0, std::f64::consts::FRAC_PI_2, -2.5e5, 1e300, f64::INFINITY, f64::NAN, 7.5e5];
        for (s, _) in special.iter().enumerate() {
            out.push((0..n).map(|i| special[(s + i) % special.len()]).collect());
        }
        out
    }

    /// The bits of a buffer, every NaN as one value.
    fn bits(x: impl IntoIterator<Item = f64>) -> Vec<u64> {
        x.into_iter().map(|v| if v.is_nan() { u64::MAX } else { v.to_bits() }).collect()
    }

    fn workspace_bits(d: &Data) -> Vec<u64> {
        let flat = |v: &[[[f64; 4]; 4]]| v.iter().flatten().flatten().copied().collect::<Vec<f64>>();
        let screws: Vec<f64> = d.crba_screw.iter().flatten().flatten().copied().collect();
        let poses: Vec<f64> = (0..d.n).flat_map(|i| d.x_world[i].to_homogeneous().as_slice().to_vec()).collect();
        bits(d.mass.iter().copied().chain(flat(&d.crba_pose)).chain(flat(&d.crba_composite)).chain(screws).chain(poses))
    }

    /// The vector and the portable kernels perform the same correctly
    /// rounded operations, so they agree bit for bit (signed zeros
    /// included), in the mass matrix, the poses and every buffer.
    #[test]
    fn vector_and_portable_kernels_give_the_same_bits() {
        #[cfg(target_arch = "x86_64")]
        let Some(avx) = pulp::x86::V3::try_new() else {
            eprintln!("no AVX2+FMA on this machine: only the portable kernel runs");
            return;
        };
        #[cfg(not(target_arch = "x86_64"))]
        {
            eprintln!("not x86-64: only the portable kernel runs");
            return;
        }
        #[cfg(target_arch = "x86_64")]
        for model in &models() {
            let (mut a, mut b) = (Data::new(model), Data::new(model));
            for q in positions(model.nv()) {
                struct Vector<'a>(four::Avx, &'a Model, &'a mut Data, &'a [f64]);
                impl pulp::NullaryFnOnce for Vector<'_> {
                    type Output = ();
                    #[inline(always)]
                    fn call(self) {
                        crba_kernel(self.0, self.1, self.2, self.3);
                    }
                }
                avx.vectorize(Vector(four::Avx(avx), model, &mut a, &q));
                crba_kernel(four::Portable, model, &mut b, &q);
                assert_eq!(workspace_bits(&a), workspace_bits(&b), "{} at {q:?}", model.name());
            }
        }
    }

    /// Both kernels share the joint rotations and the inertia transform, so
    /// the bit test above cannot see a wrong sign in them: the columns of
    /// `M` must be the inverse dynamics of unit accelerations,
    /// `M e_j = RNEA(q, 0, e_j) - RNEA(q, 0, 0)`, on every model.
    #[test]
    fn columns_are_the_inverse_dynamics_of_unit_accelerations() {
        for model in &models() {
            let n = model.nv();
            let mut data = Data::new(model);
            for q in positions(n).into_iter().filter(|q| q.iter().all(|x| x.abs() < 1e4)) {
                let m = crba(model, &mut data, &q).unwrap().clone();
                let zero = vec![0.0; n];
                let bias = crate::rnea(model, &mut data, &q, &zero, &zero).unwrap().to_vec();
                for j in 0..n {
                    let mut e = zero.clone();
                    e[j] = 1.0;
                    let tau = crate::rnea(model, &mut data, &q, &zero, &e).unwrap();
                    for i in 0..n {
                        let (got, want) = (m[(i, j)], tau[i] - bias[i]);
                        assert!(
                            (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                            "{} M[{i},{j}] {got} {want}",
                            model.name()
                        );
                    }
                }
                assert_eq!(m, m.transpose(), "{}", model.name());
            }
        }
    }
}
