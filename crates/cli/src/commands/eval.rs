//! `tofu eval SOURCE TARGET --map FILE [--gt identity|FILE] [--curve OUT.csv] [--plot FILE.png|svg]`.

use crate::error::CliError;
use crate::files::outputs;
use clap::Args as ClapArgs;
use std::path::{Path, PathBuf};
use tofu_fmaps::eval::{cumulative_curve, default_thresholds, geodesic_errors, mean};
use tofu_geometry::geodesic::{ExactGeodesics, HeatGeodesics};
use tofu_pipeline::Geodesics;

/// Arguments of `tofu eval`.
#[derive(ClapArgs)]
pub struct Args {
    /// The source mesh.
    source: PathBuf,
    /// The target mesh (errors are geodesic distances on it).
    target: PathBuf,
    /// The map: one line per SOURCE vertex, the TARGET vertex it goes to (0-based).
    #[arg(long)]
    map: PathBuf,
    /// Ground truth: `identity` (same vertex index) or a file in the format of --map.
    #[arg(long, default_value = "identity")]
    gt: String,
    /// The map and ground-truth files are 1-based (MATLAB, .vts).
    #[arg(long)]
    one_based: bool,
    /// Write the cumulative error curve (threshold,fraction) as CSV.
    #[arg(long)]
    curve: Option<PathBuf>,
    /// Draw the cumulative error curve (thresholds 0 to 0.25) as a PNG or SVG plot.
    #[arg(long, value_name = "FILE.png|svg")]
    plot: Option<PathBuf>,
    /// Geodesic distances: exact (polyhedral, the protocol's) or heat (the heat method).
    #[arg(long, default_value = "exact")]
    geodesics: Geodesics,
}

/// Read one vertex index per line, checking the count and the range.
pub fn read_vertex_map(
    path: &Path,
    len: usize,
    n_target: usize,
    one_based: bool,
) -> Result<Vec<usize>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::new(format!("{}: {e}", path.display())))?;
    let mut out = Vec::with_capacity(len);
    for (i, line) in text.lines().enumerate() {
        let t = line.split('#').next().unwrap_or("").trim();
        if t.is_empty() {
            continue;
        }
        let v: i64 = t.parse().map_err(|_| {
            CliError::new(format!(
                "{}: line {}: '{t}' is not a vertex index",
                path.display(),
                i + 1
            ))
        })?;
        // i64::MIN has no predecessor: it is out of range like every negative index.
        let v = if one_based { v.saturating_sub(1) } else { v };
        if v < 0 || v as usize >= n_target {
            return Err(CliError::new(format!(
                "{}: line {}: vertex {t} is out of range (the target has {n_target} vertices{})",
                path.display(),
                i + 1,
                if one_based { ", 1-based" } else { ", 0-based" }
            )));
        }
        out.push(v as usize);
    }
    if out.len() != len {
        return Err(CliError::new(format!(
            "{}: {} entries, but the source has {len} vertices",
            path.display(),
            out.len()
        )));
    }
    Ok(out)
}

/// Evaluate the map and print its mean error.
pub fn run(a: Args) -> Result<(), CliError> {
    if let Some(p) = &a.plot {
        super::render::check_plot(p)?;
    }
    if a.gt.is_empty() {
        return Err(CliError::usage(
            "--gt is empty: give identity or a map file",
        ));
    }
    let gt_file = (a.gt != "identity").then(|| Path::new(&a.gt));
    let inputs = [a.source.as_path(), a.target.as_path(), a.map.as_path()]
        .into_iter()
        .chain(gt_file);
    let mut out = outputs(inputs, a.curve.iter().chain(&a.plot).map(|p| p.as_path()))?;
    let s = tofu_geometry::io::read_mesh(&a.source)?;
    let t = tofu_geometry::io::read_mesh(&a.target)?;
    let (ns, nt) = (s.n_vertices(), t.n_vertices());
    let map = read_vertex_map(&a.map, ns, nt, a.one_based)?;
    let gt = if a.gt == "identity" {
        if ns != nt {
            return Err(CliError::new(format!(
                "--gt identity needs meshes with the same number of vertices ({ns} and {nt})"
            )));
        }
        (0..ns).collect()
    } else {
        read_vertex_map(Path::new(&a.gt), ns, nt, a.one_based)?
    };
    let errors = match a.geodesics {
        Geodesics::Exact => geodesic_errors(&ExactGeodesics::new(&t)?, t.area(), &map, &gt)?,
        Geodesics::Heat => geodesic_errors(&HeatGeodesics::new(&t)?, t.area(), &map, &gt)?,
    };
    if let Some(p) = &a.curve {
        let th = default_thresholds();
        let c = cumulative_curve(&errors, &th);
        let mut s = String::from("threshold,fraction\n");
        for (x, y) in th.iter().zip(&c) {
            s.push_str(&format!("{x},{y}\n"));
        }
        out.put(p, s.into_bytes())?;
    }
    println!("mean error: {}", mean(&errors));
    if let Some(p) = &a.plot {
        let th = default_thresholds();
        let c = cumulative_curve(&errors, &th);
        let name = a
            .map
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "map".into());
        let label = format!("{name} (mean {:.4})", mean(&errors));
        tofu_render::ErrorCurvePlot::new(vec![tofu_render::CurveSeries::new(label, th, c)])
            .with_title("cumulative geodesic error")
            .write(&out.temp_path(p)?)
            .map_err(super::render::render_err)?;
    }
    out.commit()?;
    for p in a.curve.iter().chain(&a.plot) {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
