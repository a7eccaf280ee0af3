//! Publication figures with plotters: every figure is one drawing routine
//! drawn as SVG in two styles (paper, annotated), rasterised to PNG and
//! converted to PDF, both carrying the experiment id and the
//! content hashes of the results they show. This crate only draws the data
//! it is handed; it reads no files and knows no manifest.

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
