//! Sufficient statistics of the torque equations, for identification whose
//! cost does not grow with the number of samples (a sliding window, an
//! indirect adaptive controller).
//!
//! The data term of the objective depends on the samples only through
//!
//! $$ S_{AA} = \sum_k w_k A_k^T A_k, \qquad S_{Ay} = \sum_k w_k A_k^T y_k, \qquad
//!    S_{yy} = \sum_k w_k\, y_k^T y_k, \qquad S_w = \sum_k w_k, $$
//!
//! where `A_k` (`n x 10 L`) and `y_k` are the equations of sample `k` (the
//! rows of a [`crate::Dataset`], or a filtered regressor `W_k` restricted to
//! the identified links' columns and the torque it explains) and `w_k > 0`
//! their weight. With all `w_k = 1` the mean data term is
//!
//! $$ \frac{1}{2 S_w}\sum_k |A_k x - y_k|^2
//!    = \frac{1}{2 S_w}\left(x^T S_{AA} x - 2 S_{Ay}^T x + S_{yy}\right), $$
//!
//! exactly the data term of [`crate::Objective::new`] (which divides by the
//! number of samples), so [`crate::identify_from_statistics`] has the same
//! minimiser as [`crate::identify`] on the same samples. Exponential
//! forgetting with time constant `T` is `S <- beta S` before each new
//! sample, `beta = exp(-h / T)` for samples every `h` seconds; the weights
//! are then `beta^(age)` and `S_w` tends to `1 / (1 - beta) ~ T / h`, the
//! effective number of samples in the window.

use crate::IdentifyError;
use crate::dataset::Dataset;

/// The statistics `S_AA`, `S_Ay`, `S_yy`, `S_w` (module docs) for `cols`
/// unknowns; updating them allocates nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Statistics {
    cols: usize,
    /// `S_AA`, column-major, `cols x cols`.
    aa: Vec<f64>,
    ay: Vec<f64>,
    yy: f64,
    weight: f64,
}

impl Statistics {
    /// Empty statistics for `cols` unknowns (`10` per identified link).
    pub fn new(cols: usize) -> Self {
        Self { cols, aa: vec![0.0; cols * cols], ay: vec![0.0; cols], yy: 0.0, weight: 0.0 }
    }

    /// The statistics of every sample of `dataset`, each of weight 1.
    pub fn from_dataset(dataset: &Dataset) -> Self {
        let cols = dataset.cols();
        let mut s = Self::new(cols);
        let (a, y) = (dataset.matrix(), dataset.rhs());
        for c in 0..cols {
            for r in 0..cols {
                let mut x = 0.0;
                for row in 0..dataset.rows() {
                    x += a[(row, r)] * a[(row, c)];
                }
                s.aa[c * cols + r] = x;
            }
            s.ay[c] = (0..dataset.rows()).map(|row| a[(row, c)] * y[(row, 0)]).sum();
        }
        s.yy = (0..dataset.rows()).map(|row| y[(row, 0)] * y[(row, 0)]).sum();
        s.weight = (dataset.rows() / dataset.joints().max(1)) as f64;
        s
    }

    /// The number of unknowns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// `S_w`, the total weight (the number of samples without forgetting).
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// `S_AA` (column-major).
    pub fn aa(&self) -> &[f64] {
        &self.aa
    }

    /// `S_Ay`.
    pub fn ay(&self) -> &[f64] {
        &self.ay
    }

    /// `S_yy`.
    pub fn yy(&self) -> f64 {
        self.yy
    }

    /// Forgets all samples.
    pub fn clear(&mut self) {
        self.aa.fill(0.0);
        self.ay.fill(0.0);
        self.yy = 0.0;
        self.weight = 0.0;
    }

    /// Multiplies every statistic by `factor` (exponential forgetting:
    /// `factor = exp(-h / T)`).
    ///
    /// # Errors
    /// [`IdentifyError::InvalidSetting`] unless `0 <= factor <= 1`.
    pub fn forget(&mut self, factor: f64) -> Result<(), IdentifyError> {
        if !(0.0..=1.0).contains(&factor) {
            return Err(IdentifyError::InvalidSetting {
                what: "forgetting factor",
                value: factor,
                why: "must be in [0, 1]",
            });
        }
        self.aa.iter_mut().for_each(|x| *x *= factor);
        self.ay.iter_mut().for_each(|x| *x *= factor);
        self.yy *= factor;
        self.weight *= factor;
        Ok(())
    }

    /// Adds one sample of weight `weight`: the `rows x cols` matrix `a`
    /// (column-major, `a.len() = rows * cols`) and the `rows` values `y` it
    /// should reproduce. `O(rows cols^2)`, no allocation.
    ///
    /// # Errors
    /// [`IdentifyError::InvalidSetting`] for inconsistent lengths, a weight
    /// that is not finite and positive, or a value that is not finite.
    pub fn add(&mut self, a: &[f64], y: &[f64], weight: f64) -> Result<(), IdentifyError> {
        let rows = y.len();
        if a.len() != rows * self.cols {
            return Err(IdentifyError::InvalidSetting {
                what: "sample matrix length",
                value: a.len() as f64,
                why: "must be rows x cols, rows = y.len()",
            });
        }
        if !(weight.is_finite() && weight > 0.0) {
            return Err(IdentifyError::InvalidSetting {
                what: "sample weight",
                value: weight,
                why: "must be finite and positive",
            });
        }
        if let Some(bad) = a.iter().chain(y).find(|x| !x.is_finite()) {
            return Err(IdentifyError::InvalidSetting {
                what: "sample value",
                value: *bad,
                why: "every entry of the equations must be finite",
            });
        }
        let cols = self.cols;
        for c in 0..cols {
            let ac = &a[c * rows..(c + 1) * rows];
            // S_AA is symmetric: fill the lower triangle, then mirror it above.
            for r in c..cols {
                let ar = &a[r * rows..(r + 1) * rows];
                let x: f64 = ac.iter().zip(ar).map(|(p, q)| p * q).sum();
                self.aa[c * cols + r] += weight * x;
            }
            self.ay[c] += weight * ac.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
        }
        for c in 0..cols {
            for r in 0..c {
                self.aa[c * cols + r] = self.aa[r * cols + c];
            }
        }
        self.yy += weight * y.iter().map(|v| v * v).sum::<f64>();
        self.weight += weight;
        Ok(())
    }
}
