//! A run's XDMF sidecars read by VTK's own
//! `vtkXdmfReader` (ParaView's), every frame and field compared with the
//! HDF5 file read by h5py, bit-exact (`tests/xdmf/check_with_vtk.py`); and
//! the deformed-shell view of `cargo xtask paraview`. `make test` installs
//! Python's `vtk`, `h5py` and `numpy` into `target/test-python`; without them this test prints why
//! and skips.

use workspace_tests::scratch;

const SIM: &str = r#"
[experiment]
id = "tiny"

[model]
zeta = -0.04
lambda = 0.01
pressure = 0.0

[grid]
nz = 24
ns = 40
lz = 48.0

[time]
scheme = "fd2-euler"
dt = 0.2
t_end = 400.0
save_every = 100.0

[initial]
director_deg = 45.0
noise = { fields = ["w", "q1"], amplitude = 1e-2, seed = 3 }
"#;

#[test]
fn vtk_reads_every_frame_and_field_of_the_sidecars() {
    let s = scratch![];
    std::fs::write(s.manifest("tiny.toml"), SIM).unwrap();
    let out = s.cli(&["run", s.manifest("tiny.toml").to_str().unwrap()]).ok();
    let h5 = std::path::PathBuf::from(out.stdout.trim());
    let xmf = h5.with_extension("xmf");
    let view = std::path::PathBuf::from(s.cli(&["paraview", "tiny"]).ok().stdout.trim());
    assert!(view.to_string_lossy().ends_with(".view.xmf"), "{view:?}");
    let Some(said) =
        workspace_tests::run_test_python("xdmf/check_with_vtk.py", &[&xmf, &h5, &view], "vtk, h5py, numpy")
    else {
        return;
    };
    assert!(said.contains("bit-exact") && said.contains("view:"), "{said}");
}
