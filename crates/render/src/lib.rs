//! # tofu-render
//!
//! Pictures of functions on surfaces, persistence diagrams and error curves, and self-contained HTML
//! reports — everything headless, on the CPU, with no system fonts.
//!
//! - [`raster`]: a z-buffered, Gouraud-shaded, supersampled software rasteriser of a
//!   [`tofu_geometry::TriMesh`] coloured per vertex, with orthographic [`camera`]s given by azimuth
//!   and elevation and several views side by side; PNG output through [`Image`].
//! - [`colormap`]: viridis, a diverging map, a qualitative palette.
//! - [`texture`]: checkerboards and coordinate colours, and pulling colours back through a
//!   point-to-point map (texture transfer).
//! - [`plot`]: persistence diagrams, cumulative geodesic-error curves, energy against iteration, as
//!   PNG or SVG.
//! - [`report`]: one self-contained HTML file with captions, embedded images, tables and text.
//! - [`figure`]: rows of titled panels with one shared colour scale, and texture-transfer rows.
//!
//! ```
//! use tofu_render::{render_function, ColorMap, RenderOptions, ValueRange, View};
//! let mesh = tofu_geometry::shapes::icosphere(2);
//! let f: Vec<f64> = mesh.vertices().iter().map(|p| p[1]).collect();
//! let options = RenderOptions { width: 200, height: 100, views: vec![View::FRONT, View::SIDE], ..Default::default() };
//! let image = render_function(&mesh, &f, ColorMap::Viridis, ValueRange::Auto, &options).unwrap();
//! assert_eq!((image.width(), image.height()), (200, 100));
//! let png: Vec<u8> = image.to_png().unwrap();
//! assert!(png.starts_with(b"\x89PNG"));
//! ```
#![deny(missing_docs)]

pub mod camera;
pub mod colormap;
mod error;
pub mod figure;
pub mod image;
pub mod io;
pub mod plot;
pub mod raster;
pub mod report;
mod scale;
pub mod texture;

pub use camera::{UpAxis, View};
pub use colormap::{
    colorize, diverging, qualitative, unit_position, viridis, ColorMap, Rgb, ValueRange,
};
pub use error::RenderError;
pub use figure::{function_row, texture_transfer_row};
pub use image::Image;
pub use plot::{
    colorbar, linear_ticks, titled, AxisTicks, CurveSeries, DiagramPlot, DiagramSeries, EnergyPlot,
    EnergySeries, ErrorCurvePlot, PlotFormat,
};
pub use raster::{render, render_function, Background, Framing, RenderOptions, Wireframe};
pub use report::{Report, Section};
