//! 4x4 products column by column, in nalgebra's order, with one four-wide
//! register per column where the CPU has AVX2 (under a caller's pulp
//! dispatch, [`crate::update::dispatch_four_wide`]).
//!
//! nalgebra forms a fixed-size product `a b` column by column as
//! `c_j = ((a_0 b_0j + a_1 b_1j) + a_2 b_2j) + a_3 b_3j` (`a_k` the columns
//! of `a`); so do these, so that replacing a nalgebra product by one of them
//! changes no bit (Rust never fuses a multiply and an add on its own, so
//! neither does the instruction set).

use crate::Mat4;

/// A 4x4 matrix as its columns.
pub(crate) type Columns = [[f64; 4]; 4];

/// Column `j` of `m` as one register (`S` has four lanes).
#[inline(always)]
pub(crate) fn column4<S: pulp::Simd>(_simd: S, m: &Columns, j: usize) -> S::f64s {
    S::as_simd_f64s(&m[j]).0[0]
}

/// `a b` with one register per column (`S` has four lanes), in nalgebra's
/// order: column `j` is `((a_0 b_0j + a_1 b_1j) + a_2 b_2j) + a_3 b_3j`.
#[inline(always)]
pub(crate) fn product4<S: pulp::Simd>(simd: S, a: &Columns, b: &Columns) -> Columns {
    let (a0, a1, a2, a3) = (column4(simd, a, 0), column4(simd, a, 1), column4(simd, a, 2), column4(simd, a, 3));
    let mut out = [[0.0; 4]; 4];
    for j in 0..4 {
        let bj = &b[j];
        let c = simd.mul_f64s(a0, simd.splat_f64s(bj[0]));
        let c = simd.add_f64s(simd.mul_f64s(a1, simd.splat_f64s(bj[1])), c);
        let c = simd.add_f64s(simd.mul_f64s(a2, simd.splat_f64s(bj[2])), c);
        let c = simd.add_f64s(simd.mul_f64s(a3, simd.splat_f64s(bj[3])), c);
        S::as_mut_simd_f64s(&mut out[j]).0[0] = c;
    }
    out
}

/// The product of two 4x4 matrices given as column arrays, in nalgebra's
/// order: column `j` is `((a_0 b_0j + a_1 b_1j) + a_2 b_2j) + a_3 b_3j`.
#[inline(always)]
pub(crate) fn mul_columns(a: &Columns, b: &Columns) -> Columns {
    let mut out = [[0.0; 4]; 4];
    for j in 0..4 {
        let bj = &b[j];
        let mut c = [0.0; 4];
        for r in 0..4 {
            c[r] = a[0][r] * bj[0];
        }
        for k in 1..4 {
            for r in 0..4 {
                c[r] += a[k][r] * bj[k];
            }
        }
        out[j] = c;
    }
    out
}

/// `a b` for 4x4 matrices, bit for bit nalgebra's `a * b`: four-wide under
/// `simd` when it has four lanes ([`product4`]), else one number at a time
/// ([`mul_columns`]).
#[inline(always)]
pub(crate) fn product<S: pulp::Simd>(simd: S, a: &Mat4, b: &Mat4) -> Mat4 {
    let (a, b) = (&a.data.0, &b.data.0);
    let c = if S::F64_LANES == 4 { product4(simd, a, b) } else { mul_columns(a, b) };
    Mat4::from_data(nalgebra::ArrayStorage(c))
}

/// [`product`] under its own dispatch ([`crate::update::dispatch_four_wide`]),
/// for callers outside one.
#[inline]
pub(crate) fn product_dispatched(a: &Mat4, b: &Mat4) -> Mat4 {
    crate::update::dispatch_four_wide(Product { a, b })
}

/// [`product`] for pulp's dispatch.
struct Product<'a> {
    a: &'a Mat4,
    b: &'a Mat4,
}

impl pulp::WithSimd for Product<'_> {
    type Output = Mat4;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Mat4 {
        product(simd, self.a, self.b)
    }
}
