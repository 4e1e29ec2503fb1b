//! Dense linear algebra on lifted trials: the Gram matrix GᵀG of a causal (block
//! lower-triangular) sensitivity, a blocked Cholesky factorisation and the spectral norm.
//!
//! nalgebra's own `Cholesky` works column by column with matrix-vector operations; for the
//! 2000 × 2000 systems of a 1 s / 1 ms trial of two joints its time is dominated by memory
//! traffic. The blocked factorisation here does the same arithmetic in tiles, with nearly
//! all of it in nalgebra's matrix products (matrixmultiply), and the Gram product skips the
//! zero upper part of a causal G. Measured figures are in docs/learning.md.

use crate::error::{ControllerError, Result};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// Tile size of the blocked algorithms (columns per panel).
const TILE: usize = 96;

/// GᵀG for a G whose column c is zero above row `block · ⌊c / block⌋` (a block
/// lower-triangular G with square blocks of size `block`, as a causal lifted system has).
/// Only the lower triangle's tiles are multiplied, over the rows where both are nonzero,
/// the tiles in parallel (rayon); the upper triangle is mirrored.
pub fn causal_gram(g: &DMatrix<f64>, block: usize) -> DMatrix<f64> {
    let (rows, cols) = g.shape();
    let gt = g.transpose();
    let block = block.max(1);
    let pairs: Vec<(usize, usize)> = (0..cols)
        .step_by(TILE)
        .flat_map(|i0| (0..=i0).step_by(TILE).map(move |j0| (i0, j0)))
        .collect();
    // Each tile on its own (the same arithmetic whatever the thread), over all cores.
    let tiles: Vec<DMatrix<f64>> = pairs
        .par_iter()
        .map(|&(i0, j0)| {
            let (bi, bj) = (TILE.min(cols - i0), TILE.min(cols - j0));
            // Rows above the first nonzero row of tile i contribute nothing to (i, j ≤ i).
            let r0 = (block * (i0 / block)).min(rows);
            let mut tile = DMatrix::<f64>::zeros(bi, bj);
            tile.gemm(
                1.0,
                &gt.view((i0, r0), (bi, rows - r0)),
                &g.view((r0, j0), (rows - r0, bj)),
                0.0,
            );
            tile
        })
        .collect();
    drop(gt);
    let mut gram = DMatrix::<f64>::zeros(cols, cols);
    for (&(i0, j0), tile) in pairs.iter().zip(&tiles) {
        gram.view_mut((i0, j0), tile.shape()).copy_from(tile);
    }
    gram.fill_upper_triangle_with_lower_triangle();
    gram
}

/// The lower Cholesky factor L of a symmetric positive definite `a` (A = L Lᵀ), computed in
/// place by a right-looking blocked algorithm (only the lower triangle of `a` is read; the
/// strict upper triangle of the result is zero). Errors if A is not positive definite.
pub fn cholesky(mut a: DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(not_factorable(format!(
            "the matrix is {} × {}, not square",
            n,
            a.ncols()
        )));
    }
    for p in (0..n).step_by(TILE) {
        let b = TILE.min(n - p);
        let diagonal = a.view((p, p), (b, b)).clone_owned();
        let l11 = nalgebra::Cholesky::new(diagonal)
            .ok_or_else(|| {
                not_factorable(format!(
                    "it is not positive definite (pivot block at row {p})"
                ))
            })?
            .unpack();
        a.view_mut((p, p), (b, b)).copy_from(&l11);
        let m = n - p - b;
        if m == 0 {
            break;
        }
        // L21 = A21 L11⁻ᵀ, i.e. L11 L21ᵀ = A21ᵀ.
        let mut l21t = a.view((p + b, p), (m, b)).transpose();
        if !l11.solve_lower_triangular_mut(&mut l21t) {
            return Err(not_factorable(format!(
                "zero pivot in the block at row {p}"
            )));
        }
        let l21 = l21t.transpose();
        a.view_mut((p + b, p), (m, b)).copy_from(&l21);
        // A22 −= L21 L21ᵀ, lower triangle only, one tile column at a time.
        for j0 in (0..m).step_by(TILE) {
            let bj = TILE.min(m - j0);
            let mut tile = a.view_mut((p + b + j0, p + b + j0), (m - j0, bj));
            tile.gemm(
                -1.0,
                &l21.view((j0, 0), (m - j0, b)),
                &l21t.view((0, j0), (b, bj)),
                1.0,
            );
        }
    }
    a.fill_upper_triangle(0.0, 1);
    Ok(a)
}

/// Solves L Lᵀ x = b in place for the lower factor L of [`cholesky`].
pub fn cholesky_solve(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    // Both solves succeed: the factor's diagonal is positive.
    l.solve_lower_triangular_mut(b);
    l.tr_solve_lower_triangular_mut(b);
}

/// The largest eigenvalue of a symmetric positive semi-definite `a` (for a Gram matrix GᵀG,
/// ‖G‖² in the spectral norm), by power iteration from the all-ones vector until two
/// successive estimates agree to 1e-9 (at most 500 iterations). Deterministic.
pub fn largest_eigenvalue(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    if n == 0 {
        return 0.0;
    }
    let mut x = DVector::from_element(n, 1.0 / (n as f64).sqrt());
    let mut y = DVector::zeros(n);
    let mut estimate = 0.0;
    for _ in 0..500 {
        y.gemv(1.0, a, &x, 0.0);
        let next = x.dot(&y);
        let norm = y.norm();
        if norm == 0.0 {
            return 0.0;
        }
        x.copy_from(&y);
        x /= norm;
        if (next - estimate).abs() <= 1e-9 * next.abs() {
            return next;
        }
        estimate = next;
    }
    estimate
}

fn not_factorable(reason: String) -> ControllerError {
    ControllerError::InvalidParameter {
        name: "sensitivity".into(),
        value: "GᵀG + rI".into(),
        reason: format!("cannot be factorised: {reason}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A causal matrix with 2 × 2 blocks and pseudo-random entries.
    fn causal(n_blocks: usize) -> DMatrix<f64> {
        let n = 2 * n_blocks;
        let mut seed = 12345u64;
        DMatrix::from_fn(n, n, |r, c| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            if r / 2 >= c / 2 {
                (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            } else {
                0.0
            }
        })
    }

    #[test]
    fn causal_gram_equals_the_full_product() {
        // 250 blocks: several tiles, a tile edge inside a block, a ragged last tile.
        let g = causal(250);
        let full = g.transpose() * &g;
        let gram = causal_gram(&g, 2);
        let scale = full.amax();
        assert!((&gram - &full).amax() <= 1e-13 * scale * 500.0);
    }

    #[test]
    fn blocked_cholesky_reproduces_the_matrix_and_solves() {
        let g = causal(150);
        let n = g.ncols();
        let a = g.transpose() * &g + DMatrix::identity(n, n) * 1e-3;
        let l = cholesky(a.clone()).unwrap();
        assert!(l.upper_triangle().iter().enumerate().all(|(i, &x)| {
            let (r, c) = (i % n, i / n);
            r >= c || x == 0.0
        }));
        let residual = (&l * l.transpose() - &a).amax();
        assert!(residual <= 1e-12 * a.amax(), "residual {residual}");
        let x_true = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
        let mut b = &a * &x_true;
        cholesky_solve(&l, &mut b);
        // cond(A) ≤ (σmax² + 1e-3) / 1e-3, so the solution is accurate to cond · ε.
        let lambda = largest_eigenvalue(&a);
        let bound = lambda / 1e-3 * f64::EPSILON * 50.0;
        assert!(
            (&b - &x_true).amax() <= bound,
            "{} > {bound}",
            (&b - &x_true).amax()
        );
    }

    #[test]
    fn an_indefinite_matrix_is_refused_by_name() {
        let mut a = DMatrix::identity(200, 200);
        a[(150, 150)] = -1.0;
        let err = cholesky(a).unwrap_err().to_string();
        assert!(
            err.contains("not positive definite") && err.contains("row 96"),
            "{err}"
        );
    }

    #[test]
    fn the_largest_eigenvalue_of_a_diagonal_matrix_is_its_largest_entry() {
        let a = DMatrix::from_diagonal(&DVector::from_fn(50, |i, _| 1.0 + i as f64 * 0.1));
        assert!((largest_eigenvalue(&a) - 5.9).abs() < 1e-6);
    }
}
