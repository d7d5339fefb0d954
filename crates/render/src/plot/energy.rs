//! Energy against iteration (an optimiser's log), optionally with a logarithmic y axis.

use crate::colormap::{qualitative, Rgb};
use crate::plot::diagram::format_tick;
use crate::plot::{padded, plot_err, plot_outputs, rgb};
use crate::RenderError;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The most decades a logarithmic energy axis spans (plotters' logarithmic key points loop without
/// end over about 300 decades; no plot is readable over more than a few dozen).
pub const MAX_DECADES: f64 = 100.0;

/// One energy trace: the energy after each iteration (index 0 = the initial energy).
#[derive(Debug, Clone, PartialEq)]
pub struct EnergySeries {
    /// Legend label.
    pub label: String,
    /// Energy at iterations `0, 1, ...`.
    pub energies: Vec<f64>,
    /// Line colour; `None` takes the series' index in the qualitative palette.
    pub color: Option<Rgb>,
}

impl EnergySeries {
    /// A trace from energies per iteration.
    pub fn new(label: impl Into<String>, energies: Vec<f64>) -> EnergySeries {
        EnergySeries {
            label: label.into(),
            energies,
            color: None,
        }
    }
}

/// Energy-against-iteration plot of one or more traces.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyPlot {
    /// The traces.
    pub series: Vec<EnergySeries>,
    /// Logarithmic y axis: non-positive energies are left out (they have no logarithm), and the axis
    /// spans at most [`MAX_DECADES`] decades below the largest energy; smaller energies (an energy
    /// that converged to `1e-300`, say) are drawn on the axis' floor.
    pub log_y: bool,
    /// Title above the plot.
    pub title: Option<String>,
    /// Width in pixels (default 600).
    pub width: u32,
    /// Height in pixels (default 400).
    pub height: u32,
}

impl EnergyPlot {
    /// A 600 x 400 plot with a linear y axis.
    pub fn new(series: Vec<EnergySeries>) -> EnergyPlot {
        EnergyPlot {
            series,
            log_y: false,
            title: None,
            width: 600,
            height: 400,
        }
    }

    /// The same plot with a logarithmic y axis.
    pub fn log(mut self) -> EnergyPlot {
        self.log_y = true;
        self
    }

    /// The same plot with a title.
    pub fn with_title(mut self, title: impl Into<String>) -> EnergyPlot {
        self.title = Some(title.into());
        self
    }

    /// The `(iteration, energy)` points of each trace that can be drawn, and the y range.
    #[allow(clippy::type_complexity)]
    fn points(&self) -> Result<(Vec<Vec<(f64, f64)>>, usize, (f64, f64)), RenderError> {
        let mut out = Vec::with_capacity(self.series.len());
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut n_max = 1;
        for s in &self.series {
            if let Some(i) = s.energies.iter().position(|e| !e.is_finite()) {
                return Err(RenderError::invalid(format!(
                    "energy trace '{}': iteration {i} is not finite ({})",
                    s.label, s.energies[i]
                )));
            }
            n_max = n_max.max(s.energies.len().saturating_sub(1));
            let pts: Vec<(f64, f64)> = s
                .energies
                .iter()
                .enumerate()
                .filter(|(_, e)| !self.log_y || **e > 0.0)
                .map(|(i, &e)| (i as f64, e))
                .collect();
            for &(_, e) in &pts {
                lo = lo.min(e);
                hi = hi.max(e);
            }
            out.push(pts);
        }
        if self.log_y && lo <= hi {
            let floor = hi * 10f64.powf(-MAX_DECADES);
            if lo < floor {
                lo = floor;
                for p in out.iter_mut().flatten() {
                    p.1 = p.1.max(floor);
                }
            }
        }
        let range = if lo > hi {
            if self.log_y {
                (0.1, 10.0)
            } else {
                (0.0, 1.0)
            }
        } else if self.log_y {
            let (a, b) = (lo.log10(), hi.log10());
            let (a, b) = if b > a { (a, b) } else { (a - 0.5, a + 0.5) };
            let p = (b - a) * 0.05;
            (10f64.powf(a - p), 10f64.powf(b + p))
        } else {
            padded(lo, hi, 0.05)
        };
        Ok((out, n_max, range))
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        let (pts, n_max, (lo, hi)) = self.points()?;
        crate::plot::check_range(lo, hi, "energy plot")?;
        root.fill(&WHITE).map_err(plot_err)?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70);
        if let Some(t) = &self.title {
            builder.caption(t, ("sans-serif", 19));
        }
        let x = 0.0..n_max as f64;
        if self.log_y {
            let mut chart = builder
                .build_cartesian_2d(x, (lo..hi).log_scale())
                .map_err(plot_err)?;
            self.finish(&mut chart, &pts)
        } else {
            let mut chart = builder.build_cartesian_2d(x, lo..hi).map_err(plot_err)?;
            self.finish(&mut chart, &pts)
        }?;
        root.present().map_err(plot_err)?;
        Ok(())
    }

    fn finish<'a, DB, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
        pts: &[Vec<(f64, f64)>],
    ) -> Result<(), RenderError>
    where
        DB: DrawingBackend + 'a,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        chart
            .configure_mesh()
            .x_desc("iteration")
            .y_desc("energy")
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
        for (k, (s, p)) in self.series.iter().zip(pts).enumerate() {
            let c = rgb(s.color.unwrap_or(qualitative(k)));
            chart
                .draw_series(LineSeries::new(p.clone(), c.stroke_width(2)))
                .map_err(plot_err)?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        if !self.series.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .margin(10)
                .label_font(("sans-serif", 14))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(160, 160, 160))
                .draw()
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

plot_outputs!(EnergyPlot);
