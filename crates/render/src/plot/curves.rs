//! Cumulative geodesic-error curves (the paper's Figs. 5, 7): for each threshold `t`, the fraction of
//! vertices whose geodesic error (normalised by the square root of the target's area) is at most `t`.
//! One line per method, with a legend; higher is better.

use crate::colormap::{qualitative, Rgb};
use crate::plot::diagram::format_tick;
use crate::plot::{plot_err, plot_outputs, rgb};
use crate::RenderError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One curve: `(threshold, fraction)` points in increasing threshold order, a legend label, a colour.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSeries {
    /// Legend label (e.g. the method and its mean error).
    pub label: String,
    /// Thresholds (x), increasing.
    pub thresholds: Vec<f64>,
    /// Fractions of vertices (y) in `[0, 1]`, one per threshold.
    pub fractions: Vec<f64>,
    /// Line colour; `None` takes the series' index in the qualitative palette.
    pub color: Option<Rgb>,
}

impl CurveSeries {
    /// A curve from thresholds and fractions.
    pub fn new(label: impl Into<String>, thresholds: Vec<f64>, fractions: Vec<f64>) -> CurveSeries {
        CurveSeries {
            label: label.into(),
            thresholds,
            fractions,
            color: None,
        }
    }
}

/// Cumulative error curves of several methods in one plot.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorCurvePlot {
    /// The curves.
    pub series: Vec<CurveSeries>,
    /// Largest threshold shown (default 0.25, as in the paper).
    pub x_max: f64,
    /// Title above the plot.
    pub title: Option<String>,
    /// Width in pixels (default 600).
    pub width: u32,
    /// Height in pixels (default 440).
    pub height: u32,
}

impl ErrorCurvePlot {
    /// A 600 x 440 plot of these curves over thresholds `[0, 0.25]`.
    pub fn new(series: Vec<CurveSeries>) -> ErrorCurvePlot {
        ErrorCurvePlot {
            series,
            x_max: 0.25,
            title: None,
            width: 600,
            height: 440,
        }
    }

    /// The same plot with a title.
    pub fn with_title(mut self, title: impl Into<String>) -> ErrorCurvePlot {
        self.title = Some(title.into());
        self
    }

    fn check(&self) -> Result<(), RenderError> {
        if !(self.x_max.is_finite() && self.x_max > 0.0) {
            return Err(RenderError::invalid(format!(
                "the largest threshold must be finite and > 0, not {}",
                self.x_max
            )));
        }
        for s in &self.series {
            if s.thresholds.len() != s.fractions.len() {
                return Err(RenderError::invalid(format!(
                    "curve '{}': {} thresholds but {} fractions",
                    s.label,
                    s.thresholds.len(),
                    s.fractions.len()
                )));
            }
            if let Some(i) = s
                .thresholds
                .iter()
                .zip(&s.fractions)
                .position(|(x, y)| !x.is_finite() || !y.is_finite())
            {
                return Err(RenderError::invalid(format!(
                    "curve '{}': point {i} is not finite",
                    s.label
                )));
            }
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        self.check()?;
        root.fill(&WHITE).map_err(plot_err)?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(56);
        if let Some(t) = &self.title {
            builder.caption(t, ("sans-serif", 19));
        }
        let mut chart = builder
            .build_cartesian_2d(0.0..self.x_max, 0.0..1.02)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("geodesic error threshold")
            .y_desc("fraction of vertices")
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
        for (k, s) in self.series.iter().enumerate() {
            let c = rgb(s.color.unwrap_or(qualitative(k)));
            let pts: Vec<(f64, f64)> = s
                .thresholds
                .iter()
                .zip(&s.fractions)
                .filter(|(x, _)| **x <= self.x_max)
                .map(|(&x, &y)| (x, y.clamp(0.0, 1.0)))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(plot_err)?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        if !self.series.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .margin(10)
                .label_font(("sans-serif", 14))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(160, 160, 160))
                .draw()
                .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
        Ok(())
    }
}

plot_outputs!(ErrorCurvePlot);
