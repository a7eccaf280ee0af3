//! Two-dimensional complex FFTs through rustfft (rows, then columns).

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

/// Forward 2D DFT of a real `[rows, cols]` array, unnormalised.
pub(crate) fn forward_2d(rows: usize, cols: usize, data: &[f64]) -> Vec<Complex64> {
    assert_eq!(data.len(), rows * cols, "array of {rows}×{cols} expected");
    let mut planner = FftPlanner::new();
    let mut x: Vec<Complex64> = data.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    let row_fft = planner.plan_fft_forward(cols);
    for r in x.chunks_exact_mut(cols) {
        row_fft.process(r);
    }
    let col_fft = planner.plan_fft_forward(rows);
    let mut col = vec![Complex64::new(0.0, 0.0); rows];
    for c in 0..cols {
        for r in 0..rows {
            col[r] = x[r * cols + c];
        }
        col_fft.process(&mut col);
        for r in 0..rows {
            x[r * cols + c] = col[r];
        }
    }
    x
}

/// Forward 1D DFT, unnormalised, of every row of `n` values (one plan).
pub(crate) fn forward_rows(n: usize, data: &[Complex64]) -> Vec<Vec<Complex64>> {
    let fft = FftPlanner::new().plan_fft_forward(n);
    data.chunks_exact(n)
        .map(|row| {
            let mut x = row.to_vec();
            fft.process(&mut x);
            x
        })
        .collect()
}

/// The signed frequency index of DFT bin `k` of `n`: `0, 1, …, −1`.
pub(crate) fn signed_index(k: usize, n: usize) -> i64 {
    if k <= n / 2 {
        k as i64
    } else {
        k as i64 - n as i64
    }
}
