//! The series' deformation orientation and kymograph lines on fields with a
//! known answer.

use model::diagnostics::{axial_lines, deformation_texture, summary, AXIAL_LINES};
use model::initial::{Initial, Mode};
use model::Grid;
use std::f64::consts::PI;

fn stripes(grid: Grid, modes: &[(f64, i64, i64)]) -> model::Fields {
    Initial {
        director_deg: 30.0,
        q0: std::f64::consts::FRAC_1_SQRT_2,
        modes: modes
            .iter()
            .map(|&(amplitude, m, n)| Mode {
                field: "w".into(),
                amplitude,
                m,
                n,
                phase: 0.4,
            })
            .collect(),
        noise: None,
    }
    .build(grid)
}

#[test]
fn structure_tensor_angle_is_the_discrete_wavevector_angle() {
    let grid = Grid::new(48, 96, 120.0, 100.0);
    for (m, n) in [(3, 5), (2, -7), (4, 0), (0, 9)] {
        let t = deformation_texture(&stripes(grid, &[(0.1, m, n)]));
        // Central differences see sin(k·d)/d, not k.
        let gz = (2.0 * PI * m as f64 / grid.lz * grid.dz()).sin() / grid.dz();
        let gs = (n as f64 / grid.radius * grid.ds()).sin() / grid.ds();
        let expected = gs.atan2(gz);
        let expected = expected - PI * (expected / PI).round();
        let d = (t.phi - expected).rem_euclid(PI);
        assert!(d.min(PI - d) < 1e-10, "({m}, {n}): {} vs {}", t.phi, expected);
        assert!((t.anisotropy - 1.0).abs() < 1e-10, "({m}, {n}): {}", t.anisotropy);
    }
}

#[test]
fn mirror_modes_have_the_bisector_angle_and_reduced_anisotropy() {
    let grid = Grid::new(48, 96, 120.0, 100.0);
    let t = deformation_texture(&stripes(grid, &[(0.1, 3, 5), (0.1, 3, -5)]));
    assert!(t.phi.abs() < 1e-10, "{}", t.phi);
    let gz = (2.0 * PI * 3.0 / grid.lz * grid.dz()).sin() / grid.dz();
    let gs = (5.0 / grid.radius * grid.ds()).sin() / grid.ds();
    let expected = ((gz * gz - gs * gs) / (gz * gz + gs * gs)).abs();
    assert!(
        (t.anisotropy - expected).abs() < 1e-10,
        "{} vs {expected}",
        t.anisotropy
    );
    let flat = deformation_texture(&stripes(grid, &[]));
    assert_eq!(flat.anisotropy, 0.0);
}

#[test]
fn axial_lines_average_over_s_and_sample_s_zero() {
    let grid = Grid::new(8, 16, 10.0, 100.0);
    // An axial mode survives the s-average; a circumferential one does not.
    let f = stripes(grid, &[(0.2, 1, 0), (0.1, 0, 3)]);
    let lines = axial_lines(&f);
    assert_eq!(lines.len(), AXIAL_LINES.len() * grid.nz);
    let s = summary(&f);
    for i in 0..grid.nz {
        let z = i as f64 * grid.dz();
        let axial = 0.2 * (2.0 * PI * z / grid.lz + 0.4).cos();
        assert!((lines[2 * grid.nz + i] - axial).abs() < 1e-12, "w_savg");
        assert!(
            (lines[5 * grid.nz + i] - (axial + 0.1 * 0.4f64.cos())).abs() < 1e-12,
            "w_s0"
        );
        assert!((lines[i] - s.q1_mean).abs() < 1e-15 && (lines[grid.nz + i] - s.q2_mean).abs() < 1e-15);
    }
}
