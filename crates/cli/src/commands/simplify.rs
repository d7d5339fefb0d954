//! `tofu simplify MESH (--function FILE | --hks T) [--keep 1] [-k 40] [--basis FILE] -o OUT.txt
//! [--render FILE.png]`.

use super::describe_diagram;
use crate::error::CliError;
use crate::files::{diagram_csv, outputs, put_matrix, Outputs};
use crate::shape::{FunctionArgs, FunctionSpec, Shape};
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
    /// Eigenvectors to optimise in, as `tofu basis MESH -k K -o FILE` writes them (at least -k
    /// columns; the HKS's --hks-k too), instead of computing them: on large meshes the basis is
    /// most of the time.
    #[arg(long, value_name = "FILE")]
    basis: Option<PathBuf>,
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
    let diagrams = a.diagrams.as_deref().map(diagram_paths);
    let declared = [Some(a.output.clone()), a.render.clone()]
        .into_iter()
        .flatten()
        .chain(diagrams.iter().flat_map(|d| d.iter().cloned()))
        .collect::<Vec<_>>();
    let inputs = std::iter::once(a.mesh.as_path())
        .chain(a.function.file())
        .chain(a.basis.as_deref());
    let mut out = outputs(inputs, declared.iter().map(|p| p.as_path()))?;
    let mut shape = Shape::load(&a.mesh)?;
    if let Some(file) = &a.basis {
        shape.use_basis_file(file)?;
    }
    let f = shape.function(&spec, a.function.hks_k)?;
    let mut options = SimplifyOptions {
        keep: a.keep,
        k: a.k,
        ..SimplifyOptions::default()
    };
    options.lbfgs.max_iterations = a.max_iter;
    let graph = shape.graph.clone();
    // The HKS's basis, if larger, is reused (the first k eigenpairs of it).
    let basis = shape.basis(a.k, "-k")?;
    let r = simplify(&graph, basis, &f, &options, |_| true)?;
    let what = match &spec {
        FunctionSpec::File(p) => p.display().to_string(),
        FunctionSpec::Hks(t) => format!("the HKS at --hks {t}"),
    };
    check_finished(&r, &what)?;
    put_matrix(&mut out, &a.output, &r.function, r.function.len(), None)?;
    if let Some(prefix) = &a.diagrams {
        put_diagrams(&mut out, prefix, &r)?;
    }
    print_report("Pers_k", &r);
    if let Some(p) = &a.render {
        super::render::optimization_figure(
            &[
                ("function before", &shape.mesh, &r.function_before),
                ("simplified", &shape.mesh, &r.function),
            ],
            &[("before", &r.diagram_before), ("after", &r.diagram_after)],
            &energy_history(&r),
            &out.temp_path(p)?,
        )
        .map_err(|e| CliError::new(format!("--render {}: {e}", p.display())))?;
    }
    out.commit()?;
    println!("wrote {}", a.output.display());
    Ok(())
}

/// An optimisation that ended on a non-finite energy produced no usable function: an error
/// naming `what` was optimised, with nothing written.
pub fn check_finished(r: &BasisOptimization, what: &str) -> Result<(), CliError> {
    if matches!(r.report.stop, tofu_optim::StopReason::NonFiniteEnergy)
        || !r.report.energy.is_finite()
        || r.function.iter().any(|v| !v.is_finite())
    {
        return Err(CliError::new(format!(
            "{what}: the optimisation reached a non-finite energy (from {:e}); the function's \
             values are too large for it — rescale the function",
            r.report.initial_energy
        )));
    }
    Ok(())
}

/// The energy at every iteration of the optimiser's log.
pub fn energy_history(r: &BasisOptimization) -> Vec<f64> {
    r.report.history.iter().map(|h| h.energy).collect()
}

/// The files of `--diagrams PREFIX`: PREFIX_before.csv and PREFIX_after.csv.
pub fn diagram_paths(prefix: &std::path::Path) -> [PathBuf; 2] {
    let p = prefix.to_string_lossy();
    [
        PathBuf::from(format!("{p}_before.csv")),
        PathBuf::from(format!("{p}_after.csv")),
    ]
}

/// Stage PREFIX_before.csv and PREFIX_after.csv.
pub fn put_diagrams(
    out: &mut Outputs,
    prefix: &std::path::Path,
    r: &BasisOptimization,
) -> Result<(), CliError> {
    let [before, after] = diagram_paths(prefix);
    out.put(&before, diagram_csv(&r.diagram_before).into_bytes())?;
    Ok(out.put(&after, diagram_csv(&r.diagram_after).into_bytes())?)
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
