//! One-dimensional minimisation on a bracket: Brent's method (golden section
//! with parabolic steps), as in Brent, *Algorithms for Minimization without
//! Derivatives* (1973), ch. 5. Written here because the only crates that offer
//! it bring a whole optimisation framework for twenty lines of arithmetic.

/// Result of a bracketed minimisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Minimum {
    pub x: f64,
    pub f: f64,
    pub evaluations: usize,
}

/// Minimises `f` on `[a, b]` to an absolute tolerance `tol` in `x`
/// (plus the `√ε·|x|` that no method can beat in double precision).
///
/// Finds a local minimum; callers bracket it first (every caller in this
/// crate scans a grid and refines the best cell).
pub(crate) fn brent_minimise(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> Minimum {
    const GOLDEN: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
    let sqrt_eps = f64::EPSILON.sqrt();
    let (mut a, mut b) = if a < b { (a, b) } else { (b, a) };
    let mut x = a + GOLDEN * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    let mut evaluations = 1;
    for _ in 0..500 {
        let m = 0.5 * (a + b);
        let tol1 = sqrt_eps * x.abs() + tol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Parabola through (v, fv), (w, fw), (x, fx).
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if x < m { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else if d > 0.0 {
            x + tol1
        } else {
            x - tol1
        };
        let fu = f(u);
        evaluations += 1;
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Minimum { x, f: fx, evaluations }
}

/// Scans `count` evenly spaced points of `[a, b]` (ends included), then
/// refines the best with Brent inside its neighbouring cells. Robust for
/// functions with one deep minimum and possibly several shallow ones, as long
/// as the grid resolves the basin of the deepest.
pub(crate) fn grid_then_brent(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, count: usize, tol: f64) -> Minimum {
    assert!(count >= 3, "grid_then_brent needs at least 3 points");
    let step = (b - a) / (count - 1) as f64;
    let (mut best_i, mut best_f) = (0, f64::INFINITY);
    for i in 0..count {
        let fx = f(a + step * i as f64);
        if fx < best_f {
            (best_i, best_f) = (i, fx);
        }
    }
    let lo = a + step * best_i.saturating_sub(1) as f64;
    let hi = a + step * (best_i + 1).min(count - 1) as f64;
    let refined = brent_minimise(&mut f, lo, hi, tol);
    let grid_x = a + step * best_i as f64;
    if refined.f <= best_f {
        Minimum {
            evaluations: refined.evaluations + count,
            ..refined
        }
    } else {
        Minimum {
            x: grid_x,
            f: best_f,
            evaluations: refined.evaluations + count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_shifted_quartic_and_a_cosine() {
        let m = brent_minimise(|x| (x - 0.3).powi(2) * (1.0 + (x - 0.3).powi(2)), -2.0, 5.0, 1e-12);
        assert!((m.x - 0.3).abs() < 1e-7, "{m:?}");
        let m = brent_minimise(f64::cos, 2.0, 4.0, 1e-12);
        assert!((m.x - std::f64::consts::PI).abs() < 1e-7, "{m:?}");
        assert!((m.f + 1.0).abs() < 1e-15);
    }

    #[test]
    fn grid_picks_the_deepest_of_two_wells() {
        // Shallow well at −1, deep at 2.
        let f = |x: f64| -(-(x + 1.0).powi(2) * 20.0).exp() - 2.0 * (-(x - 2.0).powi(2) * 20.0).exp();
        let m = grid_then_brent(f, -3.0, 3.0, 61, 1e-12);
        assert!((m.x - 2.0).abs() < 1e-6, "{m:?}");
    }

    #[test]
    fn minimum_at_an_end_of_the_bracket_is_reported_there() {
        let m = grid_then_brent(|x| x, 1.0, 2.0, 11, 1e-12);
        assert!((m.x - 1.0).abs() < 1e-7, "{m:?}");
    }
}
