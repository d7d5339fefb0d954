//! Persistence diagrams, several overlaid (the paper's Figs. 2, 3, 6).
//!
//! Birth on x, death on y. Super-level diagrams (tofu's default) have `birth >= death`, so their points
//! lie below the diagonal; the other half-plane, where no point can be, is shaded, and the diagonal is
//! drawn. Essential points (a component's class that never dies) are triangles outlined in black;
//! infinite deaths (gudhi's convention) are drawn on the plot's lower (super-level) or upper
//! (sub-level) edge. Each diagram has its colour from the qualitative palette and a legend entry.

use crate::colormap::{qualitative, Rgb};
use crate::plot::{padded, plot_err, plot_outputs, rgb};
use crate::RenderError;
use plotters::coord::Shift;
use plotters::prelude::*;
use tofu_persistence::Diagram;

/// One diagram to draw: `(birth, death)` points, which are essential, a legend label and a colour.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramSeries {
    /// Legend label.
    pub label: String,
    /// `(birth, death)` of each point; births finite, deaths finite or infinite.
    pub points: Vec<[f64; 2]>,
    /// Whether each point is essential (same length as `points`).
    pub essential: Vec<bool>,
    /// Marker colour; `None` takes the series' index in the qualitative palette.
    pub color: Option<Rgb>,
}

impl DiagramSeries {
    /// A series from a diagram (its points, their essential flags).
    pub fn from_diagram(label: impl Into<String>, diagram: &Diagram) -> DiagramSeries {
        DiagramSeries {
            label: label.into(),
            points: diagram.coordinates(),
            essential: diagram.points.iter().map(|p| p.essential).collect(),
            color: None,
        }
    }

    /// A series from `(birth, death)` coordinates; a point with an infinite death is essential.
    pub fn from_coordinates(label: impl Into<String>, points: &[[f64; 2]]) -> DiagramSeries {
        DiagramSeries {
            label: label.into(),
            points: points.to_vec(),
            essential: points.iter().map(|p| p[1].is_infinite()).collect(),
            color: None,
        }
    }
}

/// Largest marker radius of a [`DiagramPlot`] (pixels).
pub const MAX_POINT_RADIUS: u32 = 64;

/// A persistence-diagram plot of one or more diagrams.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramPlot {
    /// The diagrams, drawn in order (later ones on top).
    pub series: Vec<DiagramSeries>,
    /// Title above the plot.
    pub title: Option<String>,
    /// Width in pixels (default 520).
    pub width: u32,
    /// Height in pixels (default 520).
    pub height: u32,
    /// Radius of a point marker in pixels, 1 to [`MAX_POINT_RADIUS`] (default 4; 0 is drawn as 1).
    pub point_radius: u32,
}

impl DiagramPlot {
    /// A 520 x 520 plot of these diagrams without a title.
    pub fn new(series: Vec<DiagramSeries>) -> DiagramPlot {
        DiagramPlot {
            series,
            title: None,
            width: 520,
            height: 520,
            point_radius: 4,
        }
    }

    /// The same plot with a title.
    pub fn with_title(mut self, title: impl Into<String>) -> DiagramPlot {
        self.title = Some(title.into());
        self
    }

    /// The axis range `[lo, hi]` (both axes) and whether the diagrams are super-level (most points
    /// with `birth >= death`).
    fn layout(&self) -> Result<((f64, f64), bool), RenderError> {
        if self.point_radius > MAX_POINT_RADIUS {
            return Err(RenderError::invalid(format!(
                "diagram point radius {} is above the limit of {MAX_POINT_RADIUS} pixels",
                self.point_radius
            )));
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut above, mut below) = (0usize, 0usize);
        for s in &self.series {
            if s.essential.len() != s.points.len() {
                return Err(RenderError::invalid(format!(
                    "diagram '{}': {} essential flags for {} points",
                    s.label,
                    s.essential.len(),
                    s.points.len()
                )));
            }
            for (i, &[b, d]) in s.points.iter().enumerate() {
                if !b.is_finite() || d.is_nan() {
                    return Err(RenderError::invalid(format!(
                        "diagram '{}': point {i} ({b}, {d}) needs a finite birth and a non-NaN death",
                        s.label
                    )));
                }
                lo = lo.min(b);
                hi = hi.max(b);
                if d.is_finite() {
                    lo = lo.min(d);
                    hi = hi.max(d);
                    if b >= d {
                        below += 1;
                    } else {
                        above += 1;
                    }
                } else if d < 0.0 {
                    below += 1;
                } else {
                    above += 1;
                }
            }
        }
        if lo > hi {
            (lo, hi) = (0.0, 1.0);
        }
        let (lo, hi) = padded(lo, hi, 0.08);
        crate::plot::check_range(lo, hi, "persistence diagram")?;
        Ok(((lo, hi), below >= above))
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        let ((lo, hi), superlevel) = self.layout()?;
        root.fill(&WHITE).map_err(plot_err)?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(60);
        if let Some(t) = &self.title {
            builder.caption(t, ("sans-serif", 19));
        }
        let mut chart = builder
            .build_cartesian_2d(lo..hi, lo..hi)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("birth")
            .y_desc("death")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(220, 220, 220))
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| format_tick(*v))
            .draw()
            .map_err(plot_err)?;
        // The half-plane where no point of this filtration can lie, and the diagonal.
        let corner = if superlevel { (lo, hi) } else { (hi, lo) };
        chart
            .draw_series(std::iter::once(Polygon::new(
                vec![(lo, lo), corner, (hi, hi)],
                RGBColor(242, 242, 242).filled(),
            )))
            .map_err(plot_err)?;
        chart
            .draw_series(LineSeries::new(
                vec![(lo, lo), (hi, hi)],
                RGBColor(90, 90, 90).stroke_width(1),
            ))
            .map_err(plot_err)?;
        let r = self.point_radius.max(1);
        let inf_y = |d: f64| if d > 0.0 { hi } else { lo };
        let mut any_essential = false;
        for (k, s) in self.series.iter().enumerate() {
            let c = rgb(s.color.unwrap_or(qualitative(k)));
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .zip(&s.essential)
                .filter(|(_, e)| !**e)
                .map(|(p, _)| (p[0], if p[1].is_finite() { p[1] } else { inf_y(p[1]) }))
                .collect();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, r, c.mix(0.85).filled())))
                .map_err(plot_err)?
                .label(format!("{} ({} points)", s.label, s.points.len()))
                .legend(move |(x, y)| Circle::new((x, y), r, c.filled()));
            let ess: Vec<(f64, f64)> = s
                .points
                .iter()
                .zip(&s.essential)
                .filter(|(_, e)| **e)
                .map(|(p, _)| (p[0], if p[1].is_finite() { p[1] } else { inf_y(p[1]) }))
                .collect();
            any_essential |= !ess.is_empty();
            let size = r as i32 + 3;
            // A black triangle under a slightly smaller one of the series' colour: an outline.
            chart
                .draw_series(
                    ess.iter()
                        .map(|&p| TriangleMarker::new(p, size + 2, BLACK.filled())),
                )
                .map_err(plot_err)?;
            chart
                .draw_series(
                    ess.iter()
                        .map(|&p| TriangleMarker::new(p, size, c.filled())),
                )
                .map_err(plot_err)?;
        }
        if any_essential {
            let size = r as i32 + 3;
            chart
                .draw_series(std::iter::empty::<TriangleMarker<(f64, f64), i32>>())
                .map_err(plot_err)?
                .label("essential")
                .legend(move |(x, y)| TriangleMarker::new((x, y), size, BLACK.filled()));
        }
        chart
            .configure_series_labels()
            .position(if superlevel {
                SeriesLabelPosition::UpperLeft
            } else {
                SeriesLabelPosition::LowerRight
            })
            .margin(10)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
        Ok(())
    }
}

plot_outputs!(DiagramPlot);

/// A tick label with about three significant digits, no trailing zeros.
pub(crate) fn format_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        // `1e-7` for a power of ten (log axes), `2.5e-7` otherwise.
        let short = format!("{v:.0e}");
        let long = format!("{v:.1e}");
        let back: f64 = short.parse().unwrap_or(f64::NAN);
        return if ((back - v) / v).abs() < 1e-6 {
            short
        } else {
            long
        };
    }
    let digits = (3 - a.log10().floor() as i32 - 1).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks() {
        assert_eq!(format_tick(0.0), "0");
        assert_eq!(format_tick(0.25), "0.25");
        assert_eq!(format_tick(1.5), "1.5");
        assert_eq!(format_tick(120.0), "120");
        assert_eq!(format_tick(-0.125), "-0.125");
        assert_eq!(format_tick(2.0e-5), "2e-5");
        assert_eq!(format_tick(2.5e-5), "2.5e-5");
        assert_eq!(format_tick(1e-11), "1e-11");
    }
}
