//! The series' deformation orientation and kymograph lines on fields with a
//! known answer.

use model::diagnostics::{deformation_texture, kymograph_lines, line_offsets, lines_len, summary, uniformity, LINES};
use model::initial::{Initial, Mode};
use model::Grid;
use std::f64::consts::PI;

fn stripes(grid: Grid, modes: &[(f64, i64, i64)]) -> model::Fields {
    Initial {
        director_deg: 30.0,
        q0: std::f64::consts::FRAC_1_SQRT_2,
        disorder: None,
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
fn lines_average_over_one_axis_and_sample_the_other_at_zero() {
    let grid = Grid::new(8, 16, 10.0, 100.0);
    // An axial mode survives the s-average, a circumferential one the z-average.
    let f = stripes(grid, &[(0.2, 1, 0), (0.1, 0, 3)]);
    let lines = kymograph_lines(&f);
    assert_eq!(lines.len(), lines_len(grid));
    assert_eq!(lines.len(), 6 * grid.nz + 6 * grid.ns);
    let at = |name: &str| {
        let k = LINES.iter().position(|(n, _)| *n == name).expect("a line");
        line_offsets(grid)[k]
    };
    let s = summary(&f);
    for i in 0..grid.nz {
        let z = i as f64 * grid.dz();
        let axial = 0.2 * (2.0 * PI * z / grid.lz + 0.4).cos();
        assert!((lines[at("w_savg") + i] - axial).abs() < 1e-12, "w_savg");
        assert!(
            (lines[at("w_s0") + i] - (axial + 0.1 * 0.4f64.cos())).abs() < 1e-12,
            "w_s0"
        );
        assert!((lines[at("q1_savg") + i] - s.q1_mean).abs() < 1e-15);
        assert!((lines[at("q2_savg") + i] - s.q2_mean).abs() < 1e-15);
    }
    for j in 0..grid.ns {
        let sj = j as f64 * grid.ds();
        let circ = 0.1 * (3.0 * sj / grid.radius + 0.4).cos();
        assert!((lines[at("w_zavg") + j] - circ).abs() < 1e-12, "w_zavg");
        assert!(
            (lines[at("w_z0") + j] - (circ + 0.2 * 0.4f64.cos())).abs() < 1e-12,
            "w_z0"
        );
        assert!((lines[at("q1_zavg") + j] - s.q1_mean).abs() < 1e-15);
    }
}

#[test]
fn uniformity_is_one_for_a_uniform_director_and_small_for_domains() {
    let grid = Grid::new(16, 32, 16.0, 100.0);
    let mut f = stripes(grid, &[]);
    assert!((uniformity(&f, &summary(&f)) - 1.0).abs() < 1e-14);
    // Two domains at ±45° (q1 = 0, q2 = ±q0): ⟨Q⟩ = 0.
    for i in 0..grid.nz {
        for j in 0..grid.ns {
            f.q1[i * grid.ns + j] = 0.0;
            f.q2[i * grid.ns + j] = if i < grid.nz / 2 { 0.5 } else { -0.5 };
        }
    }
    assert!(uniformity(&f, &summary(&f)).abs() < 1e-14);
    // Three quarters at +45°, one at −45°: |⟨Q⟩| / ⟨|Q|⟩ = ½.
    for i in 0..grid.nz / 4 {
        for j in 0..grid.ns {
            f.q2[i * grid.ns + j] = -0.5;
        }
    }
    for i in grid.nz / 4..grid.nz {
        for j in 0..grid.ns {
            f.q2[i * grid.ns + j] = 0.5;
        }
    }
    assert!((uniformity(&f, &summary(&f)) - 0.5).abs() < 1e-14);
    f.q1.fill(0.0);
    f.q2.fill(0.0);
    assert_eq!(uniformity(&f, &summary(&f)), 0.0);
}
