//! Cheap transforms across a revolute joint about the `z` axis of its frame
//! whose fixed placement rotation is a quarter turn about `x`, or none:
//! URDF `<axis xyz="0 0 +-1"/>` behind `rpy="a 0 0"` with `a` a multiple of
//! `pi/2`, the modified Denavit-Hartenberg layout of every joint of the
//! bundled WAM and Panda.
//!
//! The pose of body `i` in its parent is `X = X_p X_J(theta)`: the joint's
//! rotation `R_J = rot_z(theta)` (`theta = sign q`, `S = sign e_z`), then the
//! fixed placement `(P, t)` with `P = rot_x(n pi / 2)`. The transforms the
//! articulated-body algorithm needs split into
//!
//! - a rotation by `theta` in the `(x, y)` plane: 4 multiply-adds per
//!   3-vector, 18 per symmetric 3x3 block and 24 per general block, instead
//!   of 9, 45 and 54 for a general rotation;
//! - the quarter turn `P` in the `(y, z)` plane, which only swaps and
//!   negates numbers;
//! - the translation by `t`, skipped where `t = 0` (three of the WAM's six
//!   inner joints).
//!
//! Every index is a constant, so the lane vectors stay in registers, and
//! the turn is one `match` of four arms that rename entries. (Any joint
//! axis and any quarter turn would be as cheap to run, but with the case as
//! a compile-time parameter, one copy of the code per case in every kernel
//! instantiation, the thirty cases multiplied the crate's build time
//! several times over.)
//!
//! A placement entry within `4 eps` of the quarter turn's `0` or `+-1`
//! counts as that value (`cos(pi/2)` is `6.1e-17` in doubles), which moves
//! the mechanism by at most `9e-16` in a rotation entry: below the rounding
//! of the products it replaces. The scalar algorithms keep the placement as
//! given; the kernel's agreement with them is tested to `1e-12` relative.

use super::lane::{Lane, M3, V3};
use super::spatial::{BArticulated, BForce, BMotion, BSym};
use crate::{Joint, JointKind};
use nac_spatial::Vec3;

/// How far from `0` or `+-1` a placement entry may be to count as one.
const SNAP: f64 = 4.0 * f64::EPSILON;

/// A revolute joint about `+-z` behind a quarter turn about `x` (see the
/// module docs), its translation in every lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxialJoint<const K: usize> {
    /// `S = sign e_z`.
    pub(crate) sign: f64,
    /// `n`: `P = rot_x(n pi / 2)`, `0` to `3`.
    turn: u8,
    /// The placement's translation, and whether it is not zero.
    trans: V3<K>,
    translates: bool,
}

impl<const K: usize> AxialJoint<K> {
    /// The joint's split form, or `None` if it is not a revolute joint about
    /// `+-z` behind a quarter turn about `x` (then the kernels use the
    /// general transform).
    pub(crate) fn new(joint: &Joint) -> Option<Self> {
        let (Some(2), sign) = joint.alignment() else { return None };
        if joint.kind != JointKind::Revolute {
            return None;
        }
        let rot = &joint.placement.rot;
        let turn = (0..4u8).find(|&n| {
            let (c, s) = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][usize::from(n)];
            let q = [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]];
            (0..3).all(|r| (0..3).all(|col| (rot[(r, col)] - q[r][col]).abs() <= SNAP))
        })?;
        let t = joint.placement.trans;
        Some(Self { sign, turn, trans: V3::splat(&t), translates: t != Vec3::zeros() })
    }

    /// `Se3::inv_act_motion` for the pose `X_p X_J`: `X_J^-1 (X_p^-1 m)`,
    /// with `X_p^-1 m = [P^T w; P^T (v - t x w)]`.
    #[inline(always)]
    pub(crate) fn inv_act_motion(&self, sc: &(Lane<K>, Lane<K>), m: &BMotion<K>) -> BMotion<K> {
        let lin = if self.translates { m.lin - self.trans.cross(&m.ang) } else { m.lin };
        BMotion { ang: rotate_back(&self.turn_back(&m.ang), sc), lin: rotate_back(&self.turn_back(&lin), sc) }
    }

    /// `Se3::act_force` for the pose `X_p X_J`: with `f' = P R_J f`,
    /// `[P R_J n + t x f'; f']`.
    #[inline(always)]
    pub(crate) fn act_force(&self, sc: &(Lane<K>, Lane<K>), f: &BForce<K>) -> BForce<K> {
        let lin = self.turn(&rotate(&f.lin, sc));
        let ang = self.turn(&rotate(&f.ang, sc));
        let ang = if self.translates { ang + self.trans.cross(&lin) } else { ang };
        BForce { ang, lin }
    }

    /// `X^* I X^-1` for the pose `X_p X_J`: each block rotated by `R_J` and
    /// turned by `P` ([`AxialJoint::transform_sym_block`],
    /// [`AxialJoint::transform_general_block`]), then
    /// [`BArticulated::translated`] by `t`. (ABA's inward pass composes the
    /// same pieces block by block.)
    #[inline(always)]
    pub(crate) fn transform_articulated(&self, sc: &(Lane<K>, Lane<K>), ia: &BArticulated<K>) -> BArticulated<K> {
        let moved = BArticulated {
            a: self.transform_sym_block(sc, &ia.a),
            b: self.transform_general_block(sc, &ia.b),
            c: self.transform_sym_block(sc, &ia.c),
        };
        if self.translates { moved.translated(&self.trans) } else { moved }
    }

    /// A symmetric block (`A` or `C`) of an articulated inertia rotated and
    /// turned: `P R_J S R_J^T P^T`.
    #[inline(always)]
    pub(crate) fn transform_sym_block(&self, sc: &(Lane<K>, Lane<K>), m: &BSym<K>) -> BSym<K> {
        BSym::from_full(&self.turn_full(&rotate_sym(&m.full(), sc)))
    }

    /// The `B` block of an articulated inertia rotated and turned.
    #[inline(always)]
    pub(crate) fn transform_general_block(&self, sc: &(Lane<K>, Lane<K>), m: &M3<K>) -> M3<K> {
        M3 { m: self.turn_full(&rotate_full(&m.m, sc)) }
    }

    /// The placement's translation, if it is not zero (then the blocks'
    /// translations mix them).
    #[inline(always)]
    pub(crate) fn translation(&self) -> Option<&V3<K>> {
        self.translates.then_some(&self.trans)
    }

    /// `P v`: `(v_y, v_z)` becomes `(-v_z, v_y)`, `(-v_y, -v_z)`, `(v_z, -v_y)`
    /// for `n = 1, 2, 3`.
    #[inline(always)]
    fn turn(&self, v: &V3<K>) -> V3<K> {
        let (x, y, z) = (v.x, v.y, v.z);
        match self.turn {
            0 => *v,
            1 => V3 { x, y: -z, z: y },
            2 => V3 { x, y: -y, z: -z },
            _ => V3 { x, y: z, z: -y },
        }
    }

    /// `P^T v`, the turn by `-n pi / 2`.
    #[inline(always)]
    fn turn_back(&self, v: &V3<K>) -> V3<K> {
        let (x, y, z) = (v.x, v.y, v.z);
        match self.turn {
            0 => *v,
            1 => V3 { x, y: z, z: -y },
            2 => V3 { x, y: -y, z: -z },
            _ => V3 { x, y: -z, z: y },
        }
    }

    /// `P M P^T`: with `P` swapping and negating `y` and `z`, entry `(a, b)`
    /// is `+-M(a', b')`.
    #[inline(always)]
    fn turn_full(&self, m: &[[Lane<K>; 3]; 3]) -> [[Lane<K>; 3]; 3] {
        let [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]] = *m;
        match self.turn {
            0 => *m,
            // P = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]: P M P^T.
            1 => [[xx, -xz, xy], [-zx, zz, -zy], [yx, -yz, yy]],
            2 => [[xx, -xy, -xz], [-yx, yy, yz], [-zx, zy, zz]],
            // P = [[1, 0, 0], [0, 0, 1], [0, -1, 0]].
            _ => [[xx, xz, -xy], [zx, zz, -zy], [-yx, -yz, yy]],
        }
    }
}

/// `rot_z(theta) v`: `v_x' = c v_x - s v_y`, `v_y' = s v_x + c v_y`.
#[inline(always)]
fn rotate<const K: usize>(v: &V3<K>, &(s, c): &(Lane<K>, Lane<K>)) -> V3<K> {
    V3 { x: c.mul_add(v.x, -(s * v.y)), y: s.mul_add(v.x, c * v.y), z: v.z }
}

/// `rot_z(theta)^T v`: `v_x' = c v_x + s v_y`, `v_y' = c v_y - s v_x`.
#[inline(always)]
fn rotate_back<const K: usize>(v: &V3<K>, &(s, c): &(Lane<K>, Lane<K>)) -> V3<K> {
    V3 { x: c.mul_add(v.x, s * v.y), y: c.mul_add(v.y, -(s * v.x)), z: v.z }
}

/// `R M R^T` for `R = rot_z(theta)` and a general `M`: rows `x`, `y` of
/// `T = R M` mixed, then columns `x`, `y` of `T R^T`.
#[inline(always)]
fn rotate_full<const K: usize>(m: &[[Lane<K>; 3]; 3], &(s, c): &(Lane<K>, Lane<K>)) -> [[Lane<K>; 3]; 3] {
    let mut t = *m;
    for col in 0..3 {
        let (mx, my) = (m[0][col], m[1][col]);
        t[0][col] = c.mul_add(mx, -(s * my));
        t[1][col] = s.mul_add(mx, c * my);
    }
    for row in &mut t {
        let (tx, ty) = (row[0], row[1]);
        row[0] = c.mul_add(tx, -(s * ty));
        row[1] = s.mul_add(tx, c * ty);
    }
    t
}

/// `R S R^T` for `R = rot_z(theta)` and a symmetric `S` (given in full; the
/// result is filled in full, symmetric): the entries of `T = R S` that the
/// six distinct entries of `T R^T` need.
#[inline(always)]
fn rotate_sym<const K: usize>(m: &[[Lane<K>; 3]; 3], &(s, c): &(Lane<K>, Lane<K>)) -> [[Lane<K>; 3]; 3] {
    let t_xx = c.mul_add(m[0][0], -(s * m[1][0]));
    let t_xy = c.mul_add(m[0][1], -(s * m[1][1]));
    let t_yx = s.mul_add(m[0][0], c * m[1][0]);
    let t_yy = s.mul_add(m[0][1], c * m[1][1]);
    let xx = c.mul_add(t_xx, -(s * t_xy));
    let yy = s.mul_add(t_yx, c * t_yy);
    let xy = s.mul_add(t_xx, c * t_xy);
    let xz = c.mul_add(m[0][2], -(s * m[1][2]));
    let yz = s.mul_add(m[0][2], c * m[1][2]);
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, m[2][2]]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::JointLimits;
    use crate::batch::spatial::BSe3;
    use nac_spatial::{Se3, rotation_from_rpy};

    fn joint(roll: f64, axis: Vec3, trans: Vec3) -> Joint {
        let placement = Se3::new(rotation_from_rpy(&Vec3::new(roll, 0.0, 0.0)), trans);
        Joint::new("j", JointKind::Revolute, axis, placement, JointLimits::NONE).unwrap()
    }

    /// A deterministic spread of numbers in about [-1, 1].
    fn lane(k: usize) -> Lane<2> {
        Lane([(0.7 * k as f64 + 0.3).sin(), (1.3 * k as f64 - 0.2).cos()])
    }

    fn v3(k: usize) -> V3<2> {
        V3 { x: lane(k), y: lane(k + 1), z: lane(k + 2) }
    }

    fn close(a: &[Lane<2>], b: &[Lane<2>]) {
        for (x, y) in a.iter().zip(b) {
            for l in 0..2 {
                assert!((x.0[l] - y.0[l]).abs() < 1e-14, "{} against {}", x.0[l], y.0[l]);
            }
        }
    }

    /// A spatial vector's six lane values.
    fn flat(ang: &V3<2>, lin: &V3<2>) -> Vec<Lane<2>> {
        vec![ang.x, ang.y, ang.z, lin.x, lin.y, lin.z]
    }

    fn flat_art(a: &BArticulated<2>) -> Vec<Lane<2>> {
        let sym = |s: &BSym<2>| vec![s.xx, s.yy, s.zz, s.xy, s.yz, s.zx];
        let mut out = sym(&a.a);
        out.extend(a.b.m.iter().flatten().copied());
        out.extend(sym(&a.c));
        out
    }

    #[test]
    fn the_split_transforms_are_the_general_ones() {
        let quarter = std::f64::consts::FRAC_PI_2;
        let mut cases = 0;
        for n in 0..4 {
            for sign in [1.0, -1.0] {
                for trans in [Vec3::zeros(), Vec3::new(0.045, -0.3, 0.55)] {
                    let j =
                        joint(n as f64 * quarter - if n == 3 { 4.0 * quarter } else { 0.0 }, Vec3::z() * sign, trans);
                    let ax = AxialJoint::<2>::new(&j).expect("a quarter turn about x behind a z joint");
                    assert_eq!((ax.turn, ax.sign), (n as u8, sign));
                    for q in [-2.9, -0.4, 0.0, 1.1, 3.0] {
                        let x = j.transform(q);
                        let general = BSe3 { rot: M3::splat(&x.rot), trans: V3::splat(&x.trans) };
                        let sc = (Lane::splat((sign * q).sin()), Lane::splat((sign * q).cos()));
                        let m = BMotion { ang: v3(1), lin: v3(4) };
                        let got = ax.inv_act_motion(&sc, &m);
                        let want = general.inv_act_motion(&m);
                        close(&flat(&got.ang, &got.lin), &flat(&want.ang, &want.lin));
                        let f = BForce { ang: v3(7), lin: v3(10) };
                        let got = ax.act_force(&sc, &f);
                        let want = general.act_force(&f);
                        close(&flat(&got.ang, &got.lin), &flat(&want.ang, &want.lin));
                        let sym = |k: usize| BSym {
                            xx: lane(k),
                            yy: lane(k + 1),
                            zz: lane(k + 2),
                            xy: lane(k + 3),
                            yz: lane(k + 4),
                            zx: lane(k + 5),
                        };
                        let b = M3 { m: std::array::from_fn(|r| std::array::from_fn(|c| lane(20 + 3 * r + c))) };
                        let ia = BArticulated { a: sym(13), b, c: sym(30) };
                        close(&flat_art(&ax.transform_articulated(&sc, &ia)), &flat_art(&ia.transformed(&general)));
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 80);
    }

    #[test]
    fn only_z_joints_behind_quarter_turns_about_x_are_split() {
        let quarter = std::f64::consts::FRAC_PI_2;
        let t = Vec3::new(0.1, 0.0, 0.0);
        assert!(AxialJoint::<1>::new(&joint(-quarter, Vec3::z(), t)).is_some());
        // A turn that is not a quarter, an imprecise quarter (UR5's 1.57079632679), other axes.
        assert!(AxialJoint::<1>::new(&joint(0.3, Vec3::z(), t)).is_none());
        // UR5's 1.57079632679, whose cosine is 4.9e-12.
        let ur5_quarter = std::f64::consts::FRAC_PI_2 - 4.9e-12;
        assert!(AxialJoint::<1>::new(&joint(ur5_quarter, Vec3::z(), t)).is_none());
        assert!(AxialJoint::<1>::new(&joint(quarter, Vec3::x(), t)).is_none());
        assert!(AxialJoint::<1>::new(&joint(0.0, Vec3::new(0.0, 0.6, 0.8), t)).is_none());
        let pitched = Se3::new(rotation_from_rpy(&Vec3::new(0.0, quarter, 0.0)), t);
        let j = Joint::new("j", JointKind::Revolute, Vec3::z(), pitched, JointLimits::NONE).unwrap();
        assert!(AxialJoint::<1>::new(&j).is_none());
        let slide = Joint::new("j", JointKind::Prismatic, Vec3::z(), Se3::identity(), JointLimits::NONE).unwrap();
        assert!(AxialJoint::<1>::new(&slide).is_none());
        // No translation is flagged as such.
        assert!(!AxialJoint::<1>::new(&joint(quarter, Vec3::z(), Vec3::zeros())).unwrap().translates);
    }
}
