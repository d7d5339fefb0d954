//! Plots: persistence diagrams, cumulative geodesic-error curves, energy against iteration.
//!
//! Drawn with `plotters` into a bitmap (encoded to PNG with the `image` crate) or an SVG string.
//! Text in bitmaps is rasterised with `ab_glyph` from DejaVu Sans embedded in the binary (the
//! `dejavu` crate), never from the machine's fonts: a PNG with labels renders the same on a fresh
//! machine without fontconfig or any font installed. SVG text names the `sans-serif` family and is
//! drawn by the viewer.
//!
//! Every plot is a plain struct of data and options with the same four outputs: `to_image` (RGBA
//! [`Image`]), `to_png`, `to_svg` and `write(path)` (PNG or SVG by the file's extension, written
//! atomically).

pub mod curves;
pub mod diagram;
pub mod energy;
pub mod ticks;

pub use curves::{CurveSeries, ErrorCurvePlot};
pub use diagram::{DiagramPlot, DiagramSeries};
pub use energy::{EnergyPlot, EnergySeries};
pub use ticks::{linear_ticks, AxisTicks};

use crate::colormap::Rgb;
use crate::image::{check_size, Image};
use crate::RenderError;
use plotters::style::RGBColor;
use std::path::Path;
use std::sync::Once;

/// The file format of a plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    /// A PNG bitmap.
    Png,
    /// An SVG document.
    Svg,
}

impl PlotFormat {
    /// The format named by the file's extension (`.png` or `.svg`, any case).
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] naming the file and its extension for any other extension
    /// (or none).
    pub fn from_path(path: &Path) -> Result<PlotFormat, RenderError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        match ext.as_deref().map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(PlotFormat::Png),
            Some("svg") => Ok(PlotFormat::Svg),
            _ => Err(RenderError::invalid(format!(
                "{}: the file name must end in .png or .svg, not {}",
                path.display(),
                match ext {
                    Some(e) => format!("'.{e}'"),
                    None => "in no extension".into(),
                }
            ))),
        }
    }
}

static FONTS: Once = Once::new();

/// Register the embedded DejaVu Sans as plotters' `sans-serif` family (once per process).
pub(crate) fn register_fonts() {
    FONTS.call_once(|| {
        // Registration only fails for bytes that are not a font; these are DejaVu's own files, and a
        // failure would surface as a plot error when text is drawn.
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Bold,
            dejavu::sans::bold(),
        );
    });
}

pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

pub(crate) fn plot_err<E: std::fmt::Display>(e: E) -> RenderError {
    RenderError::Plot(e.to_string())
}

/// Smallest plot accepted (pixels): below it the axes, labels and legend do not fit.
pub const MIN_PLOT_SIZE: (u32, u32) = (160, 120);

fn check_plot_size(width: u32, height: u32) -> Result<(), RenderError> {
    check_size(width, height)?;
    if width < MIN_PLOT_SIZE.0 || height < MIN_PLOT_SIZE.1 {
        return Err(RenderError::invalid(format!(
            "plot size {width} x {height}: a plot needs at least {} x {} pixels",
            MIN_PLOT_SIZE.0, MIN_PLOT_SIZE.1
        )));
    }
    Ok(())
}

/// `Ok` if `[lo, hi]` is a usable axis range (finite, `lo < hi`, and `hi - lo` finite: plotters'
/// key points never end for a width that overflows), else an error naming `what`.
pub(crate) fn check_range(lo: f64, hi: f64, what: &str) -> Result<(), RenderError> {
    if lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite() {
        Ok(())
    } else {
        Err(RenderError::invalid(format!(
            "{what}: the values span [{lo:e}, {hi:e}], which cannot be drawn (too large?)"
        )))
    }
}

/// Draw with `draw` into an RGB bitmap of `width x height` and return it as an opaque [`Image`].
pub(crate) fn bitmap<F>(width: u32, height: u32, draw: F) -> Result<Image, RenderError>
where
    F: FnOnce(
        plotters::drawing::DrawingArea<plotters::backend::BitMapBackend<'_>, plotters::coord::Shift>,
    ) -> Result<(), RenderError>,
{
    check_plot_size(width, height)?;
    raw_bitmap(width, height, draw)
}

/// [`bitmap`] without the minimum plot size.
fn raw_bitmap<F>(width: u32, height: u32, draw: F) -> Result<Image, RenderError>
where
    F: FnOnce(
        plotters::drawing::DrawingArea<plotters::backend::BitMapBackend<'_>, plotters::coord::Shift>,
    ) -> Result<(), RenderError>,
{
    use plotters::prelude::IntoDrawingArea;
    check_size(width, height)?;
    register_fonts();
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = plotters::backend::BitMapBackend::with_buffer(&mut buf, (width, height))
            .into_drawing_area();
        draw(root)?;
    }
    let pixels = buf
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2], 255])
        .collect();
    Image::from_pixels(width, height, pixels)
}

/// Draw with `draw` into an SVG document of `width x height`.
pub(crate) fn svg<F>(width: u32, height: u32, draw: F) -> Result<String, RenderError>
where
    F: FnOnce(
        plotters::drawing::DrawingArea<plotters::backend::SVGBackend<'_>, plotters::coord::Shift>,
    ) -> Result<(), RenderError>,
{
    use plotters::prelude::IntoDrawingArea;
    check_plot_size(width, height)?;
    register_fonts();
    let mut s = String::new();
    {
        let root =
            plotters::backend::SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
        draw(root)?;
    }
    Ok(s)
}

/// Give a plot struct with `width`, `height` fields and a generic `draw` method the four outputs.
macro_rules! plot_outputs {
    ($t:ty) => {
        impl $t {
            /// The plot as an opaque RGBA image of `width x height` pixels.
            ///
            /// # Errors
            /// [`RenderError::InvalidInput`] for bad data or size, [`RenderError::Plot`] if drawing fails.
            pub fn to_image(&self) -> Result<$crate::Image, $crate::RenderError> {
                $crate::plot::bitmap(self.width, self.height, |root| self.draw(root))
            }

            /// The plot as PNG bytes.
            ///
            /// # Errors
            /// As [`Self::to_image`], and [`RenderError::Encode`].
            pub fn to_png(&self) -> Result<Vec<u8>, $crate::RenderError> {
                self.to_image()?.to_png()
            }

            /// The plot as an SVG document.
            ///
            /// # Errors
            /// As [`Self::to_image`].
            pub fn to_svg(&self) -> Result<String, $crate::RenderError> {
                $crate::plot::svg(self.width, self.height, |root| self.draw(root))
            }

            /// Write the plot to `path` as PNG or SVG (by its extension), atomically.
            ///
            /// # Errors
            /// [`RenderError::InvalidInput`] for another extension, as [`Self::to_image`], and
            /// [`RenderError::Io`].
            pub fn write(&self, path: &std::path::Path) -> Result<(), $crate::RenderError> {
                let bytes = match $crate::plot::PlotFormat::from_path(path)? {
                    $crate::plot::PlotFormat::Png => self.to_png()?,
                    $crate::plot::PlotFormat::Svg => self.to_svg()?.into_bytes(),
                };
                $crate::io::write_atomic(path, &bytes)
            }
        }
    };
}
pub(crate) use plot_outputs;

/// Largest font size [`text_image`] accepts (pixels): a glyph is rasterised over its whole box, so
/// the cost grows as the square of the size.
pub const MAX_FONT_SIZE: f64 = 512.0;

/// A `width x height` white image with `text` centred in it, drawn from the embedded font at
/// `font_size` pixels: a title to put above a rendered panel with [`Image::vstack`].
///
/// # Errors
/// [`RenderError::InvalidInput`] for a bad size, [`RenderError::Plot`] if drawing fails.
pub fn text_image(
    text: &str,
    width: u32,
    height: u32,
    font_size: f64,
) -> Result<Image, RenderError> {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    if !(font_size.is_finite() && font_size > 0.0 && font_size <= MAX_FONT_SIZE) {
        return Err(RenderError::invalid(format!(
            "font size {font_size} must be > 0 and at most {MAX_FONT_SIZE} pixels"
        )));
    }
    raw_bitmap(width, height, |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let style = TextStyle::from(("sans-serif", font_size).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        root.draw_text(text, &style, (width as i32 / 2, height as i32 / 2))
            .map_err(plot_err)?;
        root.present().map_err(plot_err)
    })
}

/// `image` with a 36-pixel white strip above it holding `title` (17 px text), centred.
///
/// # Errors
/// As [`text_image`] and [`Image::vstack`].
pub fn titled(image: &Image, title: &str) -> Result<Image, RenderError> {
    let strip = text_image(title, image.width(), 36, 17.0)?;
    Image::vstack(&[strip, image.clone()], [255; 4])
}

/// A horizontal colour bar: the map's colours from `lo` (left) to `hi` (right) with a labelled
/// axis under them, `width x height` pixels (at least 160 x 60), e.g. to put under a rendering with
/// [`Image::vstack`]. The bar is drawn on the unit interval: the colour at horizontal position `t`
/// is `map(t)`, and a tick of value `v` (from [`linear_ticks`], 3 ticks below 300 pixels of width,
/// else 4 or more) sits at `t = (v - lo) / (hi - lo)` computed without overflow, so any finite range
/// works, `[-1e308, 1e308]` included. Cost `O(width x height)`.
///
/// # Errors
/// [`RenderError::InvalidInput`] for a bad size or a range that is not finite with `lo < hi`,
/// [`RenderError::Plot`] if drawing fails.
pub fn colorbar(
    map: crate::ColorMap,
    lo: f64,
    hi: f64,
    label: &str,
    width: u32,
    height: u32,
) -> Result<Image, RenderError> {
    use plotters::prelude::*;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(RenderError::invalid(format!(
            "colour bar: the range [{lo}, {hi}] must be finite with low < high"
        )));
    }
    if width < 160 || height < 60 {
        return Err(RenderError::invalid(format!(
            "colour bar size {width} x {height}: needs at least 160 x 60 pixels"
        )));
    }
    let ticks = linear_ticks(lo, hi, if width < 300 { 3 } else { 4 })?;
    raw_bitmap(width, height, |root| {
        use plotters::style::text_anchor::{HPos, Pos, VPos};
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .margin_left(24)
            .margin_right(24)
            .margin_top(6)
            .x_label_area_size(if label.is_empty() { 22 } else { 40 })
            .build_cartesian_2d(
                UnitAxis {
                    ticks: ticks.positions.clone(),
                },
                0.0..1.0,
            )
            .map_err(plot_err)?;
        // plotters draws the axis, the tick marks and the description; the tick labels are drawn
        // below, moved inwards where a long one would stick out of the image.
        chart
            .configure_mesh()
            .disable_y_axis()
            .disable_mesh()
            .x_desc(label)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .x_label_formatter(&|_| String::new())
            .draw()
            .map_err(plot_err)?;
        let steps = 256;
        chart
            .draw_series((0..steps).map(|i| {
                let a = i as f64 / steps as f64;
                let b = (i + 1) as f64 / steps as f64;
                let c = map.at((i as f64 + 0.5) / steps as f64);
                Rectangle::new([(a, 0.0), (b, 1.0)], rgb(c).filled())
            }))
            .map_err(plot_err)?;
        let style = TextStyle::from(("sans-serif", 13).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Top));
        for (t, text) in ticks.positions.iter().zip(&ticks.labels) {
            let (x, y) = chart.backend_coord(&(*t, 0.0));
            let (w, _) = root.estimate_text_size(text, &style).map_err(plot_err)?;
            let left = (x - w as i32 / 2).clamp(0, (width as i32 - w as i32).max(0));
            root.draw_text(text, &style, (left, y + 8))
                .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)
    })
}

/// The unit interval as a plotters axis with the given key points (the colour bar's).
struct UnitAxis {
    ticks: Vec<f64>,
}

impl plotters::coord::ranged1d::Ranged for UnitAxis {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    /// `t` in `[0, 1]` to pixels, as plotters maps its own f64 ranges.
    fn map(&self, t: &f64, limit: (i32, i32)) -> i32 {
        let length = (limit.1 - limit.0) as f64;
        let t = t.clamp(0.0, 1.0);
        if length >= 0.0 {
            limit.0 + (length * t + 1e-3).floor() as i32
        } else {
            limit.0 + (length * t - 1e-3).ceil() as i32
        }
    }

    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        0.0..1.0
    }
}

/// `[lo, hi]` padded by `pad` of its width (a zero-width range becomes `[v - 0.5, v + 0.5]`).
pub(crate) fn padded(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    if hi > lo {
        let p = (hi - lo) * pad;
        (lo - p, hi + p)
    } else {
        // A constant: a band around it of its own scale (0.5 absolute would vanish at 1e300).
        let h = (lo.abs() * pad).max(0.5);
        (lo - h, lo + h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(
            PlotFormat::from_path(Path::new("a/b.PNG")).unwrap(),
            PlotFormat::Png
        );
        assert_eq!(
            PlotFormat::from_path(Path::new("b.svg")).unwrap(),
            PlotFormat::Svg
        );
        assert!(PlotFormat::from_path(Path::new("b.jpg")).is_err());
        assert!(PlotFormat::from_path(Path::new("b")).is_err());
        assert_eq!(padded(0.0, 1.0, 0.1), (-0.1, 1.1));
        assert_eq!(padded(2.0, 2.0, 0.1), (1.5, 2.5));
        let t = text_image("f before", 200, 30, 18.0).unwrap();
        assert!(t.pixels().iter().filter(|p| p[0] < 128).count() > 20);
        assert_eq!(t.get(2, 2), Some([255; 4]));
        assert!(text_image("x", 10, 10, 0.0).is_err());
        let bar = colorbar(crate::ColorMap::Viridis, -1.0, 2.0, "f", 300, 70).unwrap();
        assert_eq!((bar.width(), bar.height()), (300, 70));
        let row: Vec<[u8; 4]> = (0..300).map(|x| bar.get(x, 10).unwrap()).collect();
        let v0 = crate::viridis(0.0);
        let v1 = crate::viridis(1.0);
        let near = |p: [u8; 4], c: Rgb| (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= 3);
        assert!(
            row.iter().take(40).any(|&p| near(p, v0)),
            "low end on the left"
        );
        assert!(
            row.iter().skip(260).any(|&p| near(p, v1)),
            "high end on the right"
        );
        assert!(colorbar(crate::ColorMap::Viridis, 1.0, 1.0, "", 300, 70).is_err());
        let t = titled(&bar, "title").unwrap();
        assert_eq!((t.width(), t.height()), (300, 106));
    }
}
