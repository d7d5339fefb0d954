//! `tofu descriptor MESH (--hks T1,T2,... | --wks N) [-k K] -o OUT.npy`.

use crate::error::CliError;
use crate::files::{outputs, put_matrix};
use crate::shape::{eigenbasis, parse_times};
use clap::Args as ClapArgs;
use std::path::PathBuf;
use tofu_geometry::descriptors::{hks, wks, Scaling};
use tofu_geometry::eigen::EigenOptions;

/// Arguments of `tofu descriptor`.
#[derive(ClapArgs)]
pub struct Args {
    /// The mesh (.off, .ply or .obj).
    mesh: PathBuf,
    /// Heat kernel signature at these comma-separated times (of the shape scaled to unit area).
    #[arg(long, conflicts_with = "wks")]
    hks: Option<String>,
    /// Wave kernel signature at this many energies (Aubry et al. 2011, sigma factor 7).
    #[arg(long)]
    wks: Option<usize>,
    /// Number of eigenpairs the descriptor is computed from.
    #[arg(short, default_value_t = 100)]
    k: usize,
    /// Use the mesh's own scale for the HKS instead of scaling it to unit area.
    #[arg(long)]
    no_scaling: bool,
    /// Output: n x T matrix (.npy or .txt).
    #[arg(short, long)]
    output: PathBuf,
}

/// Compute and write the descriptor.
pub fn run(a: Args) -> Result<(), CliError> {
    let mut out = outputs([a.mesh.as_path()], [a.output.as_path()])?;
    let mesh = tofu_geometry::io::read_mesh(&a.mesh)?;
    let times = match (&a.hks, a.wks) {
        (Some(t), None) => Some(parse_times(t)?),
        (None, Some(0)) => return Err(CliError::usage("--wks needs at least 1 energy")),
        (None, Some(_)) => None,
        _ => {
            return Err(CliError::usage(
                "give exactly one of --hks T1,T2,... or --wks N",
            ))
        }
    };
    if a.wks.is_some() && a.k < 3 {
        // The WKS spans the log-spectrum from the first to the last nonzero eigenvalue.
        return Err(CliError::usage(format!(
            "-k {}: the WKS needs at least 3 eigenpairs (two distinct nonzero eigenvalues)",
            a.k
        )));
    }
    let basis = eigenbasis(&a.mesh, &mesh, a.k, "-k", &EigenOptions::default())?;
    let in_file =
        |e: tofu_geometry::GeometryError| CliError::new(format!("{}: {e}", a.mesh.display()));
    let m = match (times, a.wks) {
        (Some(t), _) => {
            let s = if a.no_scaling {
                Scaling::AsIs
            } else {
                Scaling::UnitArea
            };
            hks(&basis, &t, s).map_err(in_file)?
        }
        (None, Some(e)) => wks(&basis, e, 7.0).map_err(in_file)?,
        _ => unreachable!("checked above"),
    };
    let (n, c) = (m.nrows(), m.ncols());
    let mut rows = vec![0.0; n * c];
    for j in 0..c {
        for i in 0..n {
            rows[i * c + j] = m[(i, j)];
        }
    }
    put_matrix(&mut out, &a.output, &rows, n, Some(c))?;
    out.commit()?;
    println!("wrote {} ({n} x {c})", a.output.display());
    Ok(())
}
