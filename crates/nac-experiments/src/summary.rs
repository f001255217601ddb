//! Summary statistics of finished experiments, and the paper's claims
//! checked against them (for `summary.md`).
