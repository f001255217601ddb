//! Plain least squares on the same data: the baseline the geometric method
//! is compared with.

use crate::dataset::Dataset;
use crate::objective::block;
use nac_spd::{Vec10, consistency};

/// The result of [`least_squares`].
#[derive(Clone, Debug, PartialEq)]
pub struct LeastSquares {
    /// One `phi` per identified link.
    pub params: Vec<Vec10>,
    /// Numerical rank of `A` (singular values above `1e-10` of the largest).
    pub rank: usize,
    /// Smallest relative eigenvalue of each `f(phi)` (negative: inconsistent).
    pub margins: Vec<f64>,
}

/// The minimum-norm solution of `argmin |A x - y|^2`, by the thin SVD of
/// `A` (faer), singular values below `1e-10` of the largest treated as zero:
/// the directions the data do not determine are set to zero, not by any
/// prior (column-pivoted QR, as `nac_control::fit_least_squares` uses,
/// breaks down on rank-deficient data; the SVD gives the same fit).
pub fn least_squares(dataset: &Dataset) -> LeastSquares {
    let a = dataset.matrix();
    let cols = a.ncols();
    let Ok(svd) = a.thin_svd() else {
        let params = vec![Vec10::from_element(f64::NAN); cols / 10];
        return LeastSquares { margins: vec![f64::NAN; cols / 10], params, rank: 0 };
    };
    let s = svd.S().column_vector();
    let smax = (0..s.nrows()).map(|i| s[i]).fold(0.0, f64::max);
    let uty = svd.U().transpose() * dataset.rhs();
    let mut coef = vec![0.0; s.nrows()];
    let mut rank = 0;
    for i in 0..s.nrows() {
        if s[i] > 1e-10 * smax {
            coef[i] = uty[(i, 0)] / s[i];
            rank += 1;
        }
    }
    let v = svd.V();
    let xv: Vec<f64> = (0..cols).map(|r| (0..coef.len()).map(|i| v[(r, i)] * coef[i]).sum()).collect();
    let params: Vec<Vec10> = (0..cols / 10).map(|i| block(&xv, i)).collect();
    let margins = params.iter().map(|p| consistency(p).relative()).collect();
    LeastSquares { params, rank, margins }
}
