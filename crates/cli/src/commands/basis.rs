//! `tofu basis MESH -k K -o BASIS.npy [--eigenvalues EVALS.npy]`.

use crate::error::CliError;
use crate::files::{outputs, put_matrix};
use crate::shape::eigenbasis;
use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;
use tofu_geometry::eigen::{relative_residuals, EigenOptions};
use tofu_geometry::laplacian::{cotangent_stiffness, MassKind};

/// Arguments of `tofu basis`.
#[derive(ClapArgs)]
pub struct Args {
    /// The mesh (.off, .ply or .obj).
    mesh: PathBuf,
    /// Number of eigenpairs.
    #[arg(short, default_value_t = 100)]
    k: usize,
    /// Output: the n x k mass-orthonormal eigenvectors (.npy or .txt).
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the k eigenvalues, ascending (.npy or .txt).
    #[arg(long)]
    eigenvalues: Option<PathBuf>,
    /// Lumped mass: barycentric (default) or voronoi (mixed Voronoi areas).
    #[arg(long, default_value = "barycentric")]
    mass: String,
}

/// Compute and write the basis.
pub fn run(a: Args) -> Result<(), CliError> {
    let mut out = outputs(
        [a.mesh.as_path()],
        [Some(&a.output), a.eigenvalues.as_ref()]
            .into_iter()
            .flatten()
            .map(|p| p.as_path()),
    )?;
    let mesh = tofu_geometry::io::read_mesh(&a.mesh)?;
    let mass = match a.mass.as_str() {
        "barycentric" => MassKind::Barycentric,
        "voronoi" => MassKind::VoronoiMixed,
        m => {
            return Err(CliError::usage(format!(
                "--mass must be barycentric or voronoi, not '{m}'"
            )))
        }
    };
    let options = EigenOptions {
        mass,
        ..EigenOptions::default()
    };
    let start = Instant::now();
    let basis = eigenbasis(&a.mesh, &mesh, a.k, "-k", &options)?;
    let seconds = start.elapsed().as_secs_f64();
    let w = cotangent_stiffness(&mesh);
    let res = relative_residuals(&w, &basis.mass, &basis.eigenvalues, &basis.vectors);
    let max_res = res.iter().cloned().fold(0.0, f64::max);
    let (n, k) = (basis.n(), basis.k());
    let mut rows = vec![0.0; n * k];
    for j in 0..k {
        for (i, v) in basis.vectors.col(j).iter().enumerate() {
            rows[i * k + j] = *v;
        }
    }
    put_matrix(&mut out, &a.output, &rows, n, Some(k))?;
    if let Some(p) = &a.eigenvalues {
        put_matrix(&mut out, p, &basis.eigenvalues, k, None)?;
    }
    out.commit()?;
    println!(
        "{k} eigenpairs of {n} vertices in {seconds:.3} s; eigenvalues {:.6e} .. {:.6e}; max relative residual {max_res:.2e}",
        basis.eigenvalues[0],
        basis.eigenvalues[k - 1]
    );
    println!("wrote {}", a.output.display());
    Ok(())
}
