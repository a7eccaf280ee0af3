//! Publication figures with plotters: every figure is one drawing routine
//! drawn as SVG in two styles (paper, annotated), rasterised to PNG and
//! converted to PDF, both carrying the experiment id and the
//! content hashes of the results they show. This crate draws only the data
//! it is handed and knows no manifest or result file; the files it touches
//! are the figures it writes (read back whole to tell whether they are
//! current, [`output::up_to_date`]).

mod colorcet;
pub mod colormap;
pub mod cylinder;
pub mod heatmap;
pub mod movie;
pub mod output;
pub mod pen;
pub mod polar_map;
mod raster3d;
pub mod series;
pub mod spectra;
pub mod state_diagram;
pub mod style;

pub use output::{save, Drawing, FigureError, FigureMeta};
pub use pen::{Pen, Style};
