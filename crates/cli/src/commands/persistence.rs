//! `tofu persistence MESH (--function FILE | --hks T) [--sublevel] [-o DIAGRAM.csv] [--json]
//! [--plot FILE.png|svg]`.

use crate::error::CliError;
use crate::files::{diagram_csv, outputs};
use crate::shape::{FunctionArgs, Shape};
use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::{Essential, Filtration};

/// Arguments of `tofu persistence`.
#[derive(ClapArgs)]
pub struct Args {
    /// The mesh (.off, .ply or .obj).
    mesh: PathBuf,
    #[command(flatten)]
    function: FunctionArgs,
    /// Sub-level filtration (minima) instead of super-level (maxima).
    #[arg(long)]
    sublevel: bool,
    /// Report each component's essential class with an infinite death (gudhi's convention) instead
    /// of pairing it with the component's global minimum (the paper's).
    #[arg(long)]
    infinite: bool,
    /// Write the diagram as CSV here instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Print JSON instead of CSV.
    #[arg(long)]
    json: bool,
    /// Also draw the diagram (birth on x, death on y) as a PNG or SVG plot.
    #[arg(long, value_name = "FILE.png|svg")]
    plot: Option<PathBuf>,
}

/// Compute and print or write the diagram.
pub fn run(a: Args) -> Result<(), CliError> {
    let spec = a.function.spec()?;
    if let Some(p) = &a.plot {
        super::render::check_plot(p)?;
    }
    let inputs = std::iter::once(a.mesh.as_path()).chain(a.function.file());
    let mut out = outputs(inputs, a.output.iter().chain(&a.plot).map(|p| p.as_path()))?;
    let mut shape = Shape::load(&a.mesh)?;
    let f = shape.function(&spec, a.function.hks_k)?;
    let options = PersistenceOptions {
        filtration: if a.sublevel {
            Filtration::Sublevel
        } else {
            Filtration::Superlevel
        },
        essential: if a.infinite {
            Essential::Infinite
        } else {
            Essential::Paired
        },
    };
    let start = Instant::now();
    let d = persistence(&shape.graph, &f, options)?;
    let seconds = start.elapsed().as_secs_f64();
    let text = if a.json {
        let points: Vec<serde_json::Value> = d
            .points
            .iter()
            .map(|p| {
                serde_json::json!({
                    "birth": finite_or_string(p.birth),
                    "death": finite_or_string(p.death),
                    "birth_vertex": p.birth_vertex,
                    "death_vertex": p.death_vertex,
                    "essential": p.essential,
                })
            })
            .collect();
        let mut s = serde_json::to_string_pretty(&serde_json::json!({
            "filtration": if a.sublevel { "sublevel" } else { "superlevel" },
            "n_vertices": shape.n(),
            "points": points,
        }))?;
        s.push('\n');
        s
    } else {
        diagram_csv(&d)
    };
    match &a.output {
        Some(p) => {
            out.put(p, text.into_bytes())?;
            eprintln!(
                "{} points in {:.3} ms; wrote {}",
                d.len(),
                seconds * 1e3,
                p.display()
            );
        }
        None => print!("{text}"),
    }
    if let Some(p) = &a.plot {
        let name = a
            .mesh
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let label = if a.sublevel {
            "sub-level"
        } else {
            "super-level"
        };
        tofu_render::DiagramPlot::new(vec![tofu_render::DiagramSeries::from_diagram(label, &d)])
            .with_title(format!("persistence diagram of {name}"))
            .write(&out.temp_path(p)?)
            .map_err(super::render::render_err)?;
        eprintln!("wrote {}", p.display());
    }
    out.commit()?;
    Ok(())
}

fn finite_or_string(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else if v > 0.0 {
        serde_json::json!("inf")
    } else {
        serde_json::json!("-inf")
    }
}
