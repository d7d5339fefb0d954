//! `tofu simplify MESH (--function FILE | --hks T) [--keep 1] [-k 40] -o OUT.txt [--render FILE.png]`.

use super::describe_diagram;
use crate::error::CliError;
use crate::files::{diagram_csv, write_atomic, write_matrix};
use crate::shape::{FunctionArgs, Shape};
use clap::Args as ClapArgs;
use std::path::PathBuf;
use tofu_topo::optimize::BasisOptimization;
use tofu_topo::simplify::{simplify, SimplifyOptions};

/// Arguments of `tofu simplify`.
#[derive(ClapArgs)]
pub struct Args {
    /// The mesh (.off, .ply or .obj).
    mesh: PathBuf,
    #[command(flatten)]
    function: FunctionArgs,
    /// Number of most prominent maxima to keep.
    #[arg(long, default_value_t = 1)]
    keep: usize,
    /// Number of eigenfunctions the function is optimised in.
    #[arg(short, default_value_t = 40)]
    k: usize,
    /// Maximum number of L-BFGS iterations.
    #[arg(long, default_value_t = 1000)]
    max_iter: usize,
    /// Output: the simplified function, one value per vertex (.txt or .npy).
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the diagrams before and after as PREFIX_before.csv and PREFIX_after.csv.
    #[arg(long, value_name = "PREFIX")]
    diagrams: Option<PathBuf>,
    /// Also draw the function before and after on the mesh, their diagrams and the energy, as PNG.
    #[arg(long, value_name = "FILE.png")]
    render: Option<PathBuf>,
}

/// Run the simplification and report it.
pub fn run(a: Args) -> Result<(), CliError> {
    let spec = a.function.spec()?;
    if let Some(p) = &a.render {
        super::render::check_png(p)?;
    }
    let mut shape = Shape::load(&a.mesh)?;
    let f = shape.function(&spec, a.function.hks_k)?;
    let mut options = SimplifyOptions {
        keep: a.keep,
        k: a.k,
        ..SimplifyOptions::default()
    };
    options.lbfgs.max_iterations = a.max_iter;
    let graph = shape.graph.clone();
    let basis = shape.basis(a.k.max(a.function.hks_k))?;
    let r = simplify(&graph, basis, &f, &options, |_| true)?;
    write_matrix(&a.output, &r.function, r.function.len(), None)?;
    if let Some(prefix) = &a.diagrams {
        write_diagrams(prefix, &r)?;
    }
    print_report("Pers_k", &r);
    println!("wrote {}", a.output.display());
    if let Some(p) = &a.render {
        super::render::optimization_figure(
            &[
                ("function before", &shape.mesh, &r.function_before),
                ("simplified", &shape.mesh, &r.function),
            ],
            &[("before", &r.diagram_before), ("after", &r.diagram_after)],
            &energy_history(&r),
            p,
        )?;
    }
    Ok(())
}

/// The energy at every iteration of the optimiser's log.
pub fn energy_history(r: &BasisOptimization) -> Vec<f64> {
    r.report.history.iter().map(|h| h.energy).collect()
}

/// Write PREFIX_before.csv and PREFIX_after.csv.
pub fn write_diagrams(prefix: &std::path::Path, r: &BasisOptimization) -> Result<(), CliError> {
    let p = prefix.to_string_lossy();
    write_atomic(
        &PathBuf::from(format!("{p}_before.csv")),
        diagram_csv(&r.diagram_before).as_bytes(),
    )?;
    write_atomic(
        &PathBuf::from(format!("{p}_after.csv")),
        diagram_csv(&r.diagram_after).as_bytes(),
    )
}

/// Print the energy, iterations, time and both diagrams.
pub fn print_report(energy: &str, r: &BasisOptimization) {
    let rep = &r.report;
    println!(
        "energy ({energy}): {:.6e} -> {:.6e}",
        rep.initial_energy, rep.energy
    );
    println!(
        "L-BFGS: {} iterations, {} evaluations, {:.3} s, stopped: {:?}",
        rep.iterations, rep.evaluations, rep.seconds, rep.stop
    );
    println!("diagram before: {}", describe_diagram(&r.diagram_before, 6));
    println!("diagram after:  {}", describe_diagram(&r.diagram_after, 6));
}
