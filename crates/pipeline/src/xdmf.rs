//! XDMF sidecars that VTK's `vtkXdmfReader` (ParaView) reads.
//!
//! - `<hash>.xmf`, written with every simulation: the fields `u, v, w, q1,
//!   q2` of every frame on the flat `(z, s)` plane (`2DCoRectMesh`), read
//!   straight from `/fields/*` of the result through hyperslabs whose
//!   result is `nz × ns` — a 2D topology's shape (`1 × nz × ns` made VTK
//!   read every field wrong).
//! - `<hash>.view.h5` + `<hash>.view.xmf`, written on demand by `cargo
//!   xtask paraview`: the shell as a curvilinear surface (`3DSMesh`, one
//!   point thick) on the undeformed cylinder of radius `R`, the seam closed
//!   by repeating the first column, with the `displacement` to the
//!   deformed shell (radius `R − w`, angle `(s + v)/R`, height `z + u`) as
//!   a vector, so that ParaView's Warp By Vector draws the deformed shell at
//!   scale 1 and exaggerates it at larger scales (`w` is a few percent of
//!   `R`, invisible at scale 1 on a whole cylinder); with `w`, the director
//!   angle `ψ` and the director as a 3D vector `|Q|√2 (cos ψ e_z + sin ψ
//!   e_θ)` (float32). The director is headless, so `ψ` is only defined
//!   modulo 180°; `psi_deg` is wrapped into the half-turn centred on the
//!   frame's mean director angle, so that a uniform director reads one
//!   value instead of jumping between +90° and −90° from point to point.

use anyhow::Result;
use model::Field;
use results::simulation::Run;
use std::path::PathBuf;
use store::Store;

/// XDMF of `/fields/*`, one uniform grid per saved frame.
pub(crate) fn fields_xdmf(h5_name: &str, g: model::Grid, times: &[f64]) -> String {
    let (nz, ns, n) = (g.nz, g.ns, times.len());
    let mut x = String::from(
        "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n <Domain>\n  <Grid Name=\"frames\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
    );
    for (k, t) in times.iter().enumerate() {
        x.push_str(&format!(
            "   <Grid Name=\"frame {k}\" GridType=\"Uniform\">\n    <Time Value=\"{t}\"/>\n"
        ));
        x.push_str(&format!(
            "    <Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"{nz} {ns}\"/>\n"
        ));
        x.push_str(&format!(
            "    <Geometry GeometryType=\"ORIGIN_DXDY\">\n     <DataItem Dimensions=\"2\" Format=\"XML\">0 0</DataItem>\n     <DataItem Dimensions=\"2\" Format=\"XML\">{} {}</DataItem>\n    </Geometry>\n",
            g.dz(),
            g.ds()
        ));
        for f in Field::ALL {
            x.push_str(&format!(
                "    <Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem ItemType=\"HyperSlab\" Dimensions=\"{nz} {ns}\" Type=\"HyperSlab\">\n      <DataItem Dimensions=\"3 3\" Format=\"XML\">{k} 0 0 1 1 1 1 {nz} {ns}</DataItem>\n      <DataItem Dimensions=\"{n} {nz} {ns}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{h5_name}:/fields/{name}</DataItem>\n     </DataItem>\n    </Attribute>\n",
                name = f.name()
            ));
        }
        x.push_str("   </Grid>\n");
    }
    x.push_str("  </Grid>\n </Domain>\n</Xdmf>\n");
    x
}

/// Writes `<hash>.xmf` for a simulation just committed (by this process).
pub(crate) fn write_fields_xdmf(store: &Store, hash: &str) -> Result<PathBuf> {
    let r = store.open_unverified(hash)?;
    let path = store.xdmf_path(hash);
    // A rename replaces a planted link itself; nothing is written through it.
    durable::write(&path, sidecar_of(hash, &r)?.as_bytes())?;
    Ok(path)
}

/// The sidecar as the result gives it: from the result alone (its grid and
/// times), so it can be checked and rewritten without the manifest.
fn sidecar_of(hash: &str, r: &store::ResultReader) -> Result<String> {
    let run = Run::open(r)?;
    Ok(fields_xdmf(&format!("{hash}.h5"), run.grid(), run.times()))
}

/// Makes the `<hash>.xmf` sidecar of a cached simulation what its
/// (verified) result gives: a sidecar deleted, pointed at another result
/// or edited is rewritten, so nothing that links it (the gallery,
/// ParaView) serves another run's data. `Some(what was done)`, or `None`
/// when it was right (or the result has no fields: not a simulation).
pub fn ensure_fields_xdmf(store: &Store, hash: &str) -> Result<Option<String>> {
    let r = store.open_result(hash)?;
    if r.attr_str("kind").ok().as_deref() != Some(results::simulation::KIND) {
        return Ok(None);
    }
    let want = sidecar_of(hash, &r)?;
    let path = store.xdmf_path(hash);
    let found = match std::fs::symlink_metadata(&path) {
        Ok(m) if m.file_type().is_symlink() => Some("a symbolic link"),
        Ok(_) => match durable::read_text_capped(&path, (want.len() as u64).saturating_mul(2) + 4096) {
            Ok(text) if text == want => return Ok(None),
            _ => Some("stale"),
        },
        Err(_) => None,
    };
    durable::write(&path, want.as_bytes())?;
    Ok(Some(match found {
        None => "XDMF sidecar missing; rewritten".into(),
        Some(what) => format!("XDMF sidecar {what}; rewritten"),
    }))
}

/// The points, displacement, `w`, `ψ` and director of frame `k` on the
/// closed mesh `nz × (ns + 1)`, row-major.
struct ViewFrame {
    xyz: Vec<f32>,
    displacement: Vec<f32>,
    w: Vec<f32>,
    psi_deg: Vec<f32>,
    director: Vec<f32>,
}

fn view_frame(run: &Run, k: usize, nz: usize, ns: usize, lz: f64, r: f64) -> Result<ViewFrame> {
    let get = |f: Field| run.frame(f, k as isize);
    let (u, v, w, q1, q2) = (
        get(Field::U)?,
        get(Field::V)?,
        get(Field::W)?,
        get(Field::Q1)?,
        get(Field::Q2)?,
    );
    let (dz, ds) = (lz / nz as f64, 2.0 * std::f64::consts::PI * r / ns as f64);
    let m = ns + 1;
    let centre = analysis::orientation::mean_director_angle(&q1, &q2);
    let mut out = ViewFrame {
        xyz: Vec::with_capacity(nz * m * 3),
        displacement: Vec::with_capacity(nz * m * 3),
        w: Vec::with_capacity(nz * m),
        psi_deg: Vec::with_capacity(nz * m),
        director: Vec::with_capacity(nz * m * 3),
    };
    for i in 0..nz {
        for jj in 0..m {
            // The seam: column ns is column 0 one turn on.
            let (j, turn) = if jj == ns {
                (0, 2.0 * std::f64::consts::PI)
            } else {
                (jj, 0.0)
            };
            let at = i * ns + j;
            let theta0 = j as f64 * ds / r + turn;
            let reference = [r * theta0.cos(), r * theta0.sin(), i as f64 * dz];
            let theta = (j as f64 * ds + v[at]) / r + turn;
            let rad = r - w[at];
            let deformed = [rad * theta.cos(), rad * theta.sin(), i as f64 * dz + u[at]];
            out.xyz.extend(reference.map(|x| x as f32));
            out.displacement
                .extend([0, 1, 2].map(|c| (deformed[c] - reference[c]) as f32));
            out.w.push(w[at] as f32);
            let psi = 0.5 * q2[at].atan2(q1[at]);
            out.psi_deg
                .push(analysis::orientation::wrap_about(psi, centre).to_degrees() as f32);
            let order = std::f64::consts::SQRT_2 * q1[at].hypot(q2[at]);
            // cos ψ e_z + sin ψ e_θ, e_θ = (−sin θ, cos θ, 0).
            out.director
                .extend([-psi.sin() * theta.sin(), psi.sin() * theta.cos(), psi.cos()].map(|x| (order * x) as f32));
        }
    }
    Ok(out)
}

fn view_xdmf(h5_name: &str, times: &[f64], nz: usize, m: usize) -> String {
    let n = times.len();
    // The shell is a `3DSMesh` of `nz × m × 1` points, not a `2DSMesh`:
    // VTK's XDMF reader cuts an attribute by the structured extent read as
    // (z, y, x) from the attribute's own dimensions, so a vector on a 2D
    // mesh lost its components (tried: 2-D topology with `nz m 3` reads 6
    // of 20 tuples; with `nz m 1 3` "dimensionality mismatch"). `outer` is
    // the shape VTK is told; the hyperslab reads frame `k` of a
    // `[frames, nz, m(, 3)]` dataset.
    let slab = |name: &str, k: usize, comps: Option<usize>, outer: &str| {
        match comps {
        None => format!(
            "<DataItem ItemType=\"HyperSlab\" Dimensions=\"{outer}\" Type=\"HyperSlab\"><DataItem Dimensions=\"3 3\" Format=\"XML\">{k} 0 0 1 1 1 1 {nz} {m}</DataItem><DataItem Dimensions=\"{n} {nz} {m}\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">{h5_name}:/{name}</DataItem></DataItem>"
        ),
        Some(c) => format!(
            "<DataItem ItemType=\"HyperSlab\" Dimensions=\"{outer}\" Type=\"HyperSlab\"><DataItem Dimensions=\"3 4\" Format=\"XML\">{k} 0 0 0 1 1 1 1 1 {nz} {m} {c}</DataItem><DataItem Dimensions=\"{n} {nz} {m} {c}\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">{h5_name}:/{name}</DataItem></DataItem>"
        ),
    }
    };
    let mut x = String::from(
        "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n <Domain>\n  <Grid Name=\"shell\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
    );
    for (k, t) in times.iter().enumerate() {
        x.push_str(&format!(
            "   <Grid Name=\"frame {k}\" GridType=\"Uniform\">\n    <Time Value=\"{t}\"/>\n    <Topology TopologyType=\"3DSMesh\" Dimensions=\"{nz} {m} 1\"/>\n    <Geometry GeometryType=\"XYZ\">{}</Geometry>\n",
            slab("xyz", k, Some(3), &format!("{nz} {m} 3"))
        ));
        for (name, c) in [
            ("w", None),
            ("psi_deg", None),
            ("director", Some(3)),
            ("displacement", Some(3)),
        ] {
            x.push_str(&format!(
                "    <Attribute Name=\"{name}\" AttributeType=\"{}\" Center=\"Node\">{}</Attribute>\n",
                if c.is_some() { "Vector" } else { "Scalar" },
                slab(
                    name,
                    k,
                    c,
                    &match c {
                        None => format!("{nz} {m} 1"),
                        Some(c) => format!("{nz} {m} 1 {c}"),
                    }
                )
            ));
        }
        x.push_str("   </Grid>\n");
    }
    x.push_str("  </Grid>\n </Domain>\n</Xdmf>\n");
    x
}

/// Writes the deformed-shell view of a cached simulation; returns the
/// `.view.xmf` to open in ParaView.
pub fn write_view(store: &Store, hash: &str) -> Result<PathBuf> {
    let res = store.open_result(hash)?;
    let run = Run::open(&res)?;
    let times = run.times().to_vec();
    let g = run.grid();
    let (nz, ns, lz, r) = (g.nz, g.ns, g.lz, g.radius);
    let [h5, xmf] = store.view_paths(hash);
    let m = ns + 1;
    let pending = store::PendingResult::standalone(&h5)?;
    {
        let w = pending.writer();
        let n = times.len();
        let mut xyz = Vec::with_capacity(n * nz * m * 3);
        let mut disp = Vec::with_capacity(n * nz * m * 3);
        let mut wv = Vec::with_capacity(n * nz * m);
        let mut psi = Vec::with_capacity(n * nz * m);
        let mut dir = Vec::with_capacity(n * nz * m * 3);
        for k in 0..n {
            let f = view_frame(&run, k, nz, ns, lz, r)?;
            xyz.extend(f.xyz);
            disp.extend(f.displacement);
            wv.extend(f.w);
            psi.extend(f.psi_deg);
            dir.extend(f.director);
        }
        w.array_nd("xyz", &[n, nz, m, 3], &xyz)?;
        w.array_nd("displacement", &[n, nz, m, 3], &disp)?;
        w.array_nd("w", &[n, nz, m], &wv)?;
        w.array_nd("psi_deg", &[n, nz, m], &psi)?;
        w.array_nd("director", &[n, nz, m, 3], &dir)?;
        w.array_1d("time", &times)?;
        for (path, long_name, units) in [
            (
                "xyz",
                "points of the undeformed cylinder (radius R) on the mesh nz × (ns + 1), seam closed",
                "length",
            ),
            (
                "displacement",
                "displacement from the undeformed cylinder to the deformed shell (radius R − w, angle (s + v)/R, height z + u) in x, y, z: Warp By Vector at scale 1 draws the deformed shell",
                "length",
            ),
            ("w", "radial displacement w, positive inward", "length"),
            (
                "psi_deg",
                "director angle ψ from the cylinder axis, modulo 180° wrapped into the half-turn centred on the frame's mean director angle",
                "degree",
            ),
            ("director", "director √2|Q| (cos ψ e_z + sin ψ e_θ) in x, y, z", "1"),
            ("time", "simulated time of the frame", "time"),
        ] {
            w.describe(path, long_name, units)?;
        }
        w.attr_str("/", "units_convention", results::UNITS_CONVENTION)?;
    }
    let mut prov = crate::fixture::provenance_of(&res, store.root())?;
    prov.experiment_id = format!("{} (ParaView view)", prov.experiment_id);
    pending.commit(&prov)?;
    durable::write(&xmf, view_xdmf(&format!("{hash}.view.h5"), &times, nz, m).as_bytes())?;
    Ok(xmf)
}
