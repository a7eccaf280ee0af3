//! `kind = "simulation"`: a run's saved frames, its series and kymograph
//! lines, and how it went (docs/results.md, "Result files"). A blown-up run's
//! `<hash>.failed.h5` has the same layout with one frame (the last good
//! state) and a [`Failure`]; a test fixture (`cargo xtask fixture`) too,
//! thinned and in `f32`.

use crate::{write_described, write_units_convention, Quantity, Result};
use model::series::{Columns, COLUMNS};
use model::{Field, Fields, Grid, ModelParams};
use store::attrs::RootAttrs;
use store::{ResultReader, ResultWriter, StoreError};

pub const KIND: &str = "simulation";

/// What a run was asked to do, as root attributes.
#[derive(Clone, Debug, PartialEq)]
pub struct RunAttrs {
    pub time: TimeAttrs,
    pub grid: Grid,
    pub model: ModelParams,
}

store::root_attrs! {
    /// The time integration a run was asked for.
    #[derive(Clone, Debug, PartialEq)]
    pub struct TimeAttrs {
        pub scheme: String = "scheme",
        pub dt: f64 = "dt",
        pub t_end: f64 = "t_end",
        pub save_every: f64 = "save_every",
        pub series_every: f64 = "series_every",
        /// Adaptive runs' error tolerance; `None` (no attribute) for fixed steps.
        pub tolerance: Option<f64> = "tolerance",
    }
}

impl RunAttrs {
    pub fn of(sim: &solver::SimSpec) -> RunAttrs {
        RunAttrs {
            time: TimeAttrs {
                scheme: sim.time.scheme.clone(),
                dt: sim.time.dt,
                t_end: sim.time.t_end,
                save_every: sim.time.save_every,
                series_every: sim.time.series_every,
                tolerance: sim.time.tolerance,
            },
            grid: sim.grid,
            model: sim.model,
        }
    }
}

store::root_attrs! {
    /// How a run went.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Outcome {
        pub steps: u64 = "steps",
        pub rejected_steps: u64 = "rejected_steps",
        /// The pressure used (resolved, also for `"balanced"`).
        pub pressure: f64 = "pressure",
        /// The step a resumed run took up from; `None` (no attribute) if never
        /// interrupted.
        pub resumed_from_step: Option<u64> = "resumed_from_step",
    }
}

impl Outcome {
    pub(crate) fn rejected_fraction(&self) -> f64 {
        self.rejected_steps as f64 / (self.steps + self.rejected_steps).max(1) as f64
    }
}

store::root_attrs! {
    /// Why a run stopped (a blow-up), in `<hash>.failed.h5`.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Failure {
        pub error: String = "error",
        pub step: u64 = "failed_step",
        pub time: f64 = "failed_time",
        pub field: String = "failed_field",
        pub i: u64 = "failed_i",
        pub j: u64 = "failed_j",
        pub value: f64 = "failed_value",
    }
}

/// `/fields/<name>`'s meaning (docs/model.md §1).
pub(crate) fn field_quantity(f: Field) -> Quantity {
    let (long_name, units) = match f {
        Field::U => ("axial displacement u", "length"),
        Field::V => ("circumferential displacement v", "length"),
        Field::W => ("radial displacement w, positive inward (radius R − w)", "length"),
        Field::Q1 => ("nematic tensor component q1 = Q_zz", "1"),
        Field::Q2 => ("nematic tensor component q2 = Q_zs", "1"),
    };
    Quantity {
        name: f.name(),
        long_name,
        units,
    }
}

const TIME: Quantity = Quantity {
    name: "time",
    long_name: "simulated time of the saved frame",
    units: "time",
};
const SERIES_TIME: Quantity = Quantity {
    name: "time",
    long_name: "simulated time of the series row",
    units: "time",
};
const Z: Quantity = Quantity {
    name: "z",
    long_name: "axial coordinate z",
    units: "length",
};
const S: Quantity = Quantity {
    name: "s",
    long_name: "arc length s = Rθ around the circumference",
    units: "length",
};

/// `/lines/<name>`'s meaning: `q1_savg`, `w_z0`, … (model::diagnostics::LINES).
pub(crate) fn line_quantity(name: &'static str) -> Option<Quantity> {
    let (field, at) = name.split_once('_')?;
    let units = match field {
        "q1" | "q2" => "1",
        "w" => "length",
        _ => return None,
    };
    let long_name = match (field, at) {
        ("q1", "savg") => "q1 along z, averaged over s",
        ("q2", "savg") => "q2 along z, averaged over s",
        ("w", "savg") => "w along z, averaged over s",
        ("q1", "s0") => "q1 along z on the line s = 0",
        ("q2", "s0") => "q2 along z on the line s = 0",
        ("w", "s0") => "w along z on the line s = 0",
        ("q1", "zavg") => "q1 along s, averaged over z",
        ("q2", "zavg") => "q2 along s, averaged over z",
        ("w", "zavg") => "w along s, averaged over z",
        ("q1", "z0") => "q1 along s on the line z = 0",
        ("q2", "z0") => "q2 along s on the line z = 0",
        ("w", "z0") => "w along s on the line z = 0",
        _ => return None,
    };
    Some(Quantity { name, long_name, units })
}

const MODE_M: Quantity = Quantity {
    name: "m",
    long_name: "axial mode number m (wavevector 2πm/Lz along z)",
    units: "1",
};
const MODE_N: Quantity = Quantity {
    name: "n",
    long_name: "circumferential mode number n (wavevector n/R along s)",
    units: "1",
};
const DIRECTOR_RE: Quantity = Quantity {
    name: "director_re",
    long_name: "real part of the Fourier coefficient of exp(2iψ) = (q1 + i q2)/|Q| at (m, n)",
    units: "1",
};
const DIRECTOR_IM: Quantity = Quantity {
    name: "director_im",
    long_name: "imaginary part of the Fourier coefficient of exp(2iψ) = (q1 + i q2)/|Q| at (m, n)",
    units: "1",
};
const DIRECTOR_POWER: Quantity = Quantity {
    name: "director_power",
    long_name: "mean of |exp(2iψ)|² (fraction of points where Q ≠ 0): the sum of |coefficient|² over all modes",
    units: "1",
};

/// The director's long waves of every series row ([`model::modes`]):
/// `coefficients[row][m][n]` for `m, n` in [`DirectorModes::m`], `n`.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectorModes {
    pub time: Vec<f64>,
    pub m: Vec<i64>,
    pub n: Vec<i64>,
    /// `[rows, m, n]` row-major, `(re, im)`.
    pub coefficients: Vec<(f64, f64)>,
    /// `Σ |ĉ|²` over all modes, per row.
    pub power: Vec<f64>,
}

fn line_axis(name: &str) -> Option<model::diagnostics::LineAxis> {
    model::diagnostics::LINES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, a)| *a)
}

/// Writes a simulation result's datasets and root attributes (provenance
/// comes with [`store::PendingResult::commit`]).
///
/// From format 5 every group that holds data also holds its own
/// coordinates as dimension scales (`/fields/{time,z,s}`,
/// `/series/time`, `/lines/{time,z,s}`, `/modes/{time,m,n}`), so that a
/// netCDF reader opening one group (xarray's `h5netcdf` engine with
/// `group="fields"`) finds every dimension it names: netCDF looks a
/// dimension up in the group and its ancestors only, never in a sibling
/// such as the `/grid` of formats 3–4.
pub struct Writer<'a> {
    w: &'a ResultWriter<'a>,
    grid: Grid,
    /// `/series/time`, kept for the lines' and modes' own time scale.
    series_time: std::cell::RefCell<Option<Vec<f64>>>,
    /// Groups whose coordinates are written already.
    with_axes: std::cell::RefCell<Vec<&'static str>>,
}

impl<'a> Writer<'a> {
    /// The run's attributes and `/fields/z`, `/fields/s` (dimension scales).
    pub fn new(w: &'a ResultWriter<'a>, a: &RunAttrs) -> Result<Writer<'a>> {
        let g = a.grid;
        for (path, values, q) in [("fields/z", g.z(), &Z), ("fields/s", g.s(), &S)] {
            write_described(w, path, &[values.len()], &values, q)?;
            w.set_scale(path, q.name)?;
        }
        write_units_convention(w)?;
        a.time.write_attrs(w)?;
        // The grid is read back from nz, ns, lz and model_R; dz, ds,
        // `adaptive` and the model's scalars are for a person reading the
        // file (the model is read from the hashed resolved_spec).
        for (k, v) in [("lz", g.lz), ("dz", g.dz()), ("ds", g.ds())] {
            w.attr_f64("/", k, v)?;
        }
        w.attr_u64("/", "nz", g.nz as u64)?;
        w.attr_u64("/", "ns", g.ns as u64)?;
        w.attr_bool("/", "adaptive", a.time.tolerance.is_some())?;
        for (k, v) in ModelParams::SCALAR_NAMES.iter().zip(a.model.scalars()) {
            w.attr_f64("/", &format!("model_{k}"), v)?;
        }
        Ok(Writer {
            w,
            grid: g,
            series_time: Default::default(),
            with_axes: Default::default(),
        })
    }

    /// `/fields/time`, the frames' times (a dimension scale). Before [`Frames::finish`].
    pub fn times(&self, times: &[f64]) -> Result<()> {
        write_described(self.w, "fields/time", &[times.len()], times, &TIME)?;
        self.w.set_scale("fields/time", "time")
    }

    /// `/<group>/time` (the series rows' times) and, for the lines, `z`
    /// and `s`: written once per group, after [`Writer::series`].
    fn group_axes(&self, group: &'static str) -> Result<()> {
        if self.with_axes.borrow().contains(&group) {
            return Ok(());
        }
        let time = self.series_time.borrow().clone().ok_or_else(|| {
            self.unknown(format!(
                "/{group} written before /series (its time is the series rows')"
            ))
        })?;
        let path = format!("{group}/time");
        write_described(self.w, &path, &[time.len()], &time, &SERIES_TIME)?;
        self.w.set_scale(&path, "time")?;
        if group == "lines" {
            let g = self.grid;
            for (path, values, q) in [("lines/z", g.z(), &Z), ("lines/s", g.s(), &S)] {
                write_described(self.w, path, &[values.len()], &values, q)?;
                self.w.set_scale(path, q.name)?;
            }
        }
        self.with_axes.borrow_mut().push(group);
        Ok(())
    }

    /// `/fields/*` `[frames, nz, ns]` written frame by frame.
    pub fn frames(&self, frames: usize) -> Result<Frames<'_>> {
        let g = self.grid;
        let writers = Field::ALL
            .iter()
            .map(|f| {
                let path = format!("fields/{}", f.name());
                let fw = self.w.frames(&path, frames, g.nz, g.ns)?;
                let q = field_quantity(*f);
                self.w.describe(&path, q.long_name, q.units)?;
                Ok(fw)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Frames { writer: self, writers })
    }

    /// `/fields/<f>` whole, in the element type of `data` (fixtures: `f32`).
    pub fn field_whole<T: store::H5Type>(&self, f: Field, frames: usize, data: &[T]) -> Result<()> {
        let g = self.grid;
        let path = format!("fields/{}", f.name());
        write_described(self.w, &path, &[frames, g.nz, g.ns], data, &field_quantity(f))?;
        self.attach_field(&path)
    }

    fn attach_field(&self, path: &str) -> Result<()> {
        self.w.attach_scale(path, 0, "fields/time")?;
        self.w.attach_scale(path, 1, "fields/z")?;
        self.w.attach_scale(path, 2, "fields/s")
    }

    /// `/series/<column>` `[rows]`, `/series/time` their dimension scale.
    pub fn series(&self, s: &Columns<Vec<f64>>) -> Result<()> {
        for (q, v) in s.named() {
            write_described(self.w, &format!("series/{}", q.name), &[v.len()], v, q)?;
        }
        self.w.set_scale("series/time", "time")?;
        for q in COLUMNS.iter().filter(|q| q.name != "time") {
            self.w.attach_scale(&format!("series/{}", q.name), 0, "series/time")?;
        }
        *self.series_time.borrow_mut() = Some(s.time.clone());
        Ok(())
    }

    /// `/lines/<name>` `[rows, nz or ns]`, in the element type given.
    /// After [`Writer::series`] (its time is their first scale).
    pub fn line<T: store::H5Type>(&self, name: &'static str, rows: usize, values: &[T]) -> Result<()> {
        let (q, axis) = match (line_quantity(name), line_axis(name)) {
            (Some(q), Some(a)) => (q, a),
            _ => return Err(self.unknown(format!("no kymograph line is called {name:?}"))),
        };
        self.group_axes("lines")?;
        let path = format!("lines/{name}");
        write_described(self.w, &path, &[rows, axis.len(self.grid)], values, &q)?;
        self.w.attach_scale(&path, 0, "lines/time")?;
        let scale = match axis {
            model::diagnostics::LineAxis::Z => "lines/z",
            model::diagnostics::LineAxis::S => "lines/s",
        };
        self.w.attach_scale(&path, 1, scale)
    }

    /// Series and every line from the work directory's rows.
    pub fn series_rows(&self, rows: &[solver::checkpoint::SeriesRow]) -> Result<()> {
        self.series(&Columns::from_rows(rows.iter().map(|r| &r.scalars)))?;
        let offsets = model::diagnostics::line_offsets(self.grid);
        for ((name, axis), at) in model::diagnostics::LINES.iter().zip(offsets) {
            let len = axis.len(self.grid);
            let data: Vec<f64> = rows.iter().flat_map(|r| &r.lines[at..at + len]).copied().collect();
            self.line(name, rows.len(), &data)?;
        }
        self.director_modes(rows)
    }

    fn director_modes(&self, rows: &[solver::checkpoint::SeriesRow]) -> Result<()> {
        use model::modes::MODES_LEN;
        if let Some(r) = rows.iter().find(|r| r.modes.len() != MODES_LEN) {
            return Err(self.unknown(format!(
                "a series row holds {} director-mode values, {MODES_LEN} expected",
                r.modes.len()
            )));
        }
        let coefficients: Vec<(f64, f64)> = rows
            .iter()
            .flat_map(|r| r.modes[..MODES_LEN - 1].chunks_exact(2).map(|c| (c[0], c[1])))
            .collect();
        let power: Vec<f64> = rows.iter().map(|r| r.modes[MODES_LEN - 1]).collect();
        self.modes(&coefficients, &power)
    }

    /// `/modes/director_{re,im}` `[rows, m, n]` and `/modes/director_power`
    /// `[rows]`, with `/modes/m`, `/modes/n` and `/series/time` as scales
    /// (written after the series). `coefficients` is `[rows, m, n]`
    /// row-major, one `(re, im)` per mode of [`model::modes`].
    pub fn modes(&self, coefficients: &[(f64, f64)], power: &[f64]) -> Result<()> {
        use model::modes::{mode_numbers, MODE_SIDE};
        let rows = power.len();
        if coefficients.len() != rows * MODE_SIDE * MODE_SIDE {
            return Err(self.unknown(format!(
                "{} director-mode coefficients for {rows} rows, {} expected",
                coefficients.len(),
                rows * MODE_SIDE * MODE_SIDE
            )));
        }
        self.group_axes("modes")?;
        let numbers = mode_numbers();
        for (path, q) in [("modes/m", &MODE_M), ("modes/n", &MODE_N)] {
            write_described(self.w, path, &[MODE_SIDE], &numbers, q)?;
            self.w.set_scale(path, q.name)?;
        }
        let shape = [rows, MODE_SIDE, MODE_SIDE];
        for (part, q) in [(0, &DIRECTOR_RE), (1, &DIRECTOR_IM)] {
            let data: Vec<f64> = coefficients.iter().map(|c| if part == 0 { c.0 } else { c.1 }).collect();
            let path = format!("modes/{}", q.name);
            write_described(self.w, &path, &shape, &data, q)?;
            self.w.attach_scale(&path, 0, "modes/time")?;
            self.w.attach_scale(&path, 1, "modes/m")?;
            self.w.attach_scale(&path, 2, "modes/n")?;
        }
        write_described(self.w, "modes/director_power", &[rows], power, &DIRECTOR_POWER)?;
        self.w.attach_scale("modes/director_power", 0, "modes/time")
    }

    pub fn outcome(&self, o: &Outcome) -> Result<()> {
        o.write_attrs(self.w)?;
        // For a person reading the file; the reader derives both.
        self.w.attr_f64("/", "rejected_fraction", o.rejected_fraction())?;
        self.w.attr_bool("/", "resumed", o.resumed_from_step.is_some())
    }

    pub fn failure(&self, f: &Failure) -> Result<()> {
        f.write_attrs(self.w)
    }

    /// Root attributes beyond the layout (a fixture's source, say).
    pub fn raw(&self) -> &ResultWriter<'a> {
        self.w
    }

    fn unknown(&self, message: String) -> StoreError {
        StoreError::Format {
            path: "(result being written)".into(),
            message,
        }
    }
}

/// `/fields/*` being written frame by frame.
pub struct Frames<'a> {
    writer: &'a Writer<'a>,
    writers: Vec<store::result::FrameWriter>,
}

impl Frames<'_> {
    pub fn write(&self, k: usize, fields: &Fields) -> Result<()> {
        for (fw, f) in self.writers.iter().zip(Field::ALL) {
            fw.write(k, fields.get(f))?;
        }
        Ok(())
    }

    /// Attaches the dimension scales; [`Writer::times`] must be written.
    pub fn finish(self) -> Result<()> {
        for f in Field::ALL {
            self.writer.attach_field(&format!("fields/{}", f.name()))?;
        }
        Ok(())
    }
}

/// A simulation result opened for reading, any format.
pub struct Run<'a> {
    r: &'a ResultReader,
    pub attrs: RunAttrs,
    times: Vec<f64>,
}

fn format_error(r: &ResultReader, message: String) -> StoreError {
    StoreError::Format {
        path: r.path().to_path_buf(),
        message,
    }
}

/// `[model]` of a run from its `resolved_spec` (the hashed truth).
pub fn model_params(r: &ResultReader) -> Result<ModelParams> {
    let text = r.attr_str("resolved_spec")?;
    let spec: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format_error(r, format!("resolved_spec: {e}")))?;
    let model = spec
        .pointer("/spec/model")
        .cloned()
        .ok_or_else(|| format_error(r, "resolved_spec has no spec.model".into()))?;
    serde_json::from_value(model).map_err(|e| format_error(r, format!("resolved_spec.spec.model: {e}")))
}

impl<'a> Run<'a> {
    pub fn open(r: &'a ResultReader) -> Result<Run<'a>> {
        let kind = r.attr_str("kind")?;
        if kind != KIND {
            return Err(format_error(
                r,
                format!("a {kind} result where a simulation was expected"),
            ));
        }
        let model = model_params(r)?;
        let grid = Grid {
            nz: r.attr_u64("nz")? as usize,
            ns: r.attr_u64("ns")? as usize,
            lz: r.attr_f64("lz")?,
            radius: r.attr_f64("model_R")?,
        };
        let attrs = RunAttrs {
            time: TimeAttrs::read_attrs(r)?,
            grid,
            model,
        };
        Ok(Run {
            r,
            attrs,
            // Formats 1–4 kept the frames' times at the root.
            times: r.array_1d(if r.has_dataset("fields/time") {
                "fields/time"
            } else {
                "time"
            })?,
        })
    }

    pub fn reader(&self) -> &ResultReader {
        self.r
    }

    pub fn grid(&self) -> Grid {
        self.attrs.grid
    }

    /// The saved frames' times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Frame `k` of a field, row-major `nz × ns`; negative `k` counts from
    /// the end, and `k` is clamped to the frames there are.
    pub fn frame(&self, f: Field, k: isize) -> Result<Vec<f64>> {
        let n = self.times.len() as isize;
        let k = if k < 0 { n + k } else { k };
        self.r
            .frame(&format!("fields/{}", f.name()), k.clamp(0, n - 1) as usize)
    }

    /// Every column of the series.
    pub fn series(&self) -> Result<Columns<Vec<f64>>> {
        let mut cols: [Vec<f64>; COLUMNS.len()] = Default::default();
        for (c, q) in cols.iter_mut().zip(&COLUMNS) {
            *c = self.r.array_1d(&format!("series/{}", q.name))?;
        }
        let s = Columns::from_array(cols);
        if let Some(q) = s.named().find(|(_, v)| v.len() != s.len()).map(|(q, _)| q) {
            return Err(format_error(
                self.r,
                format!("/series/{} is not as long as /series/time", q.name),
            ));
        }
        Ok(s)
    }

    /// A kymograph line, `[series rows, nz or ns]` row-major.
    pub fn line(&self, name: &str) -> Result<Vec<f64>> {
        let axis = line_axis(name).ok_or_else(|| format_error(self.r, format!("no line is called {name:?}")))?;
        let (shape, values) = self.r.array(&format!("lines/{name}"))?;
        let rows = self.r.array_1d("series/time")?.len();
        let want = [rows, axis.len(self.grid())];
        if shape != want {
            return Err(format_error(
                self.r,
                format!("/lines/{name}: shape {shape:?}, expected {want:?}"),
            ));
        }
        Ok(values)
    }

    /// The director's long waves; `None` for results written before they
    /// were recorded (formats 1–3).
    pub fn director_modes(&self) -> Result<Option<DirectorModes>> {
        let r = self.r;
        if !r.has_dataset("modes/director_re") {
            return Ok(None);
        }
        let time = r.array_1d("series/time")?;
        let m: Vec<i64> = r.array_1d("modes/m")?.into_iter().map(|x| x as i64).collect();
        let n: Vec<i64> = r.array_1d("modes/n")?.into_iter().map(|x| x as i64).collect();
        let (shape_re, re) = r.array("modes/director_re")?;
        let (shape_im, im) = r.array("modes/director_im")?;
        let power = r.array_1d("modes/director_power")?;
        let want = vec![time.len(), m.len(), n.len()];
        if shape_re != want || shape_im != want || power.len() != time.len() {
            return Err(format_error(
                r,
                format!(
                    "/modes: shapes {shape_re:?}, {shape_im:?}, [{}], expected {want:?}",
                    power.len()
                ),
            ));
        }
        Ok(Some(DirectorModes {
            time,
            m,
            n,
            coefficients: re.into_iter().zip(im).collect(),
            power,
        }))
    }

    pub fn outcome(&self) -> Result<Outcome> {
        Outcome::read_attrs(self.r)
    }

    /// The failure of a `.failed.h5` record; `None` for a finished run.
    pub fn failure(&self) -> Result<Option<Failure>> {
        let r = self.r;
        if !r.has_attr("/", "error") {
            return Ok(None);
        }
        Failure::read_attrs(r).map(Some)
    }
}
