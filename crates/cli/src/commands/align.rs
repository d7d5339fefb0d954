//! `tofu align MESH1 FUNCTION1 MESH2 FUNCTION2 [--distance bottleneck|w2] [-k 40] -o OUT.txt
//! [--render FILE.png]`.

use super::simplify::print_report;
use crate::error::CliError;
use crate::files::{outputs, put_matrix};
use crate::shape::{FunctionSpec, Shape};
use clap::Args as ClapArgs;
use std::path::PathBuf;
use tofu_persistence::distance::bottleneck;
use tofu_persistence::filtration::PersistenceOptions;
use tofu_topo::align::{align, target_diagram, AlignDistance, AlignOptions};

/// Arguments of `tofu align`.
#[derive(ClapArgs)]
pub struct Args {
    /// The first mesh, whose function's diagram is the fixed target.
    mesh1: PathBuf,
    /// Function on the first mesh: a .txt/.npy file or `hks:T`.
    function1: String,
    /// The second mesh, whose function is optimised.
    mesh2: PathBuf,
    /// Function on the second mesh: a .txt/.npy file or `hks:T`.
    function2: String,
    /// Distance minimised: bottleneck (the paper's) or w2 (squared 2-Wasserstein).
    #[arg(long, default_value = "bottleneck")]
    distance: String,
    /// Number of eigenfunctions (both shapes).
    #[arg(short, default_value_t = 40)]
    k: usize,
    /// Number of eigenpairs for an HKS.
    #[arg(long, default_value_t = 100)]
    hks_k: usize,
    /// Align to the diagram of FUNCTION1 as given, not of its projection on the first k
    /// eigenfunctions of MESH1.
    #[arg(long)]
    raw_target: bool,
    /// Maximum number of L-BFGS iterations.
    #[arg(long, default_value_t = 1000)]
    max_iter: usize,
    /// Output: the optimised function on MESH2, one value per vertex (.txt or .npy).
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the diagrams of FUNCTION2 before and after as PREFIX_before.csv / PREFIX_after.csv
    /// and the target as PREFIX_target.csv.
    #[arg(long, value_name = "PREFIX")]
    diagrams: Option<PathBuf>,
    /// Also draw FUNCTION1 on MESH1 and FUNCTION2 before and after on MESH2, the target diagram with
    /// both of FUNCTION2's, and the energy, as PNG.
    #[arg(long, value_name = "FILE.png")]
    render: Option<PathBuf>,
}

/// Run the alignment and report it.
pub fn run(a: Args) -> Result<(), CliError> {
    let distance = match a.distance.as_str() {
        "bottleneck" => AlignDistance::Bottleneck,
        "w2" => AlignDistance::Wasserstein2,
        d => {
            return Err(CliError::usage(format!(
                "--distance must be bottleneck or w2, not '{d}'"
            )))
        }
    };
    if let Some(p) = &a.render {
        super::render::check_png(p)?;
    }
    let spec1 = FunctionSpec::parse(&a.function1)?;
    let spec2 = FunctionSpec::parse(&a.function2)?;
    let target_csv = a
        .diagrams
        .as_ref()
        .map(|prefix| PathBuf::from(format!("{}_target.csv", prefix.to_string_lossy())));
    let declared = [Some(a.output.clone()), a.render.clone(), target_csv.clone()]
        .into_iter()
        .flatten()
        .chain(
            a.diagrams
                .iter()
                .flat_map(|d| super::simplify::diagram_paths(d)),
        )
        .collect::<Vec<_>>();
    let files = [&spec1, &spec2].into_iter().filter_map(|s| match s {
        FunctionSpec::File(p) => Some(p.as_path()),
        FunctionSpec::Hks(_) => None,
    });
    let inputs = [a.mesh1.as_path(), a.mesh2.as_path()]
        .into_iter()
        .chain(files);
    let mut out = outputs(inputs, declared.iter().map(|p| p.as_path()))?;
    let mut s1 = Shape::load(&a.mesh1)?;
    let mut s2 = Shape::load(&a.mesh2)?;
    let f1 = s1.function(&spec1, a.hks_k)?;
    let f2 = s2.function(&spec2, a.hks_k)?;
    let popts = PersistenceOptions::default();
    let target = if a.raw_target {
        tofu_persistence::filtration::persistence(&s1.graph, &f1, popts)?
    } else {
        let g1 = s1.graph.clone();
        let b1 = s1.basis(a.k, "-k")?;
        target_diagram(&g1, b1, &f1, a.k, popts)?
    };
    let target_xy = target.coordinates();
    let mut options = AlignOptions {
        distance,
        k: a.k,
        ..AlignOptions::default()
    };
    options.lbfgs.max_iterations = a.max_iter;
    let g2 = s2.graph.clone();
    let b2 = s2.basis(a.k, "-k")?;
    let r = align(&g2, b2, &f2, &target_xy, &options, |_| true)?;
    let before = bottleneck(&r.diagram_before.coordinates(), &target_xy)?.distance;
    let after = bottleneck(&r.diagram_after.coordinates(), &target_xy)?.distance;
    super::simplify::check_finished(
        &r,
        &format!("{} aligned to the diagram of {}", a.function2, a.function1),
    )?;
    put_matrix(&mut out, &a.output, &r.function, r.function.len(), None)?;
    if let (Some(prefix), Some(t)) = (&a.diagrams, &target_csv) {
        super::simplify::put_diagrams(&mut out, prefix, &r)?;
        out.put(t, crate::files::diagram_csv(&target).into_bytes())?;
    }
    println!("target diagram: {} points", target.len());
    print_report(&a.distance, &r);
    println!("bottleneck distance to the target: {before:.6e} -> {after:.6e}");
    if let Some(p) = &a.render {
        super::render::optimization_figure(
            &[
                ("target: function 1", &s1.mesh, &f1),
                ("function 2 before", &s2.mesh, &r.function_before),
                ("function 2 aligned", &s2.mesh, &r.function),
            ],
            &[
                ("target", &target),
                ("before", &r.diagram_before),
                ("after", &r.diagram_after),
            ],
            &super::simplify::energy_history(&r),
            &out.temp_path(p)?,
        )
        .map_err(|e| CliError::new(format!("--render {}: {e}", p.display())))?;
    }
    out.commit()?;
    println!("wrote {}", a.output.display());
    Ok(())
}
