//! A mesh loaded for a command, with what commands derive from it: its edge graph, its eigenbasis and
//! vertex functions given as files or as heat kernel signatures.

use crate::error::CliError;
use crate::files::read_vector;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tofu_geometry::descriptors::{hks, Scaling};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::laplacian::{cotangent_stiffness, lumped_mass, MassKind};
use tofu_geometry::TriMesh;
use tofu_persistence::Graph;

/// The `--function FILE | --hks T [--hks-k K]` options of the commands that take one function.
#[derive(clap::Args, Debug, Clone)]
pub struct FunctionArgs {
    /// The vertex function: .txt (one value per line) or .npy.
    #[arg(long, conflicts_with = "hks")]
    pub function: Option<PathBuf>,
    /// Use the heat kernel signature at time T (shape scaled to unit area; the paper: 0.01).
    #[arg(long)]
    pub hks: Option<f64>,
    /// Number of eigenpairs for the HKS.
    #[arg(long, default_value_t = 100)]
    pub hks_k: usize,
}

impl FunctionArgs {
    /// The function's file, if it is read from one (an input no output may overwrite).
    pub fn file(&self) -> Option<&Path> {
        self.function.as_deref()
    }

    /// The function these options name (exactly one of `--function`, `--hks` must be given).
    pub fn spec(&self) -> Result<FunctionSpec, CliError> {
        FunctionSpec::from_options(self.function.clone(), self.hks)
    }
}

/// Where a vertex function comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum FunctionSpec {
    /// A `.txt` (one value per line) or `.npy` file.
    File(PathBuf),
    /// The heat kernel signature at time `t` of the shape scaled to unit area.
    Hks(f64),
}

impl FunctionSpec {
    /// Parse `hks:T` or a path; errors quote `s`.
    pub fn parse(s: &str) -> Result<FunctionSpec, CliError> {
        if s.is_empty() {
            return Err(CliError::usage(
                "'': a function is a .txt or .npy file, or hks:T",
            ));
        }
        if let Some(t) = s.strip_prefix("hks:") {
            return Ok(FunctionSpec::Hks(parse_time(t, &format!("'{s}'"))?));
        }
        Ok(FunctionSpec::File(PathBuf::from(s)))
    }

    /// From the `--function FILE` / `--hks T` pair of options (exactly one must be given).
    pub fn from_options(function: Option<PathBuf>, hks: Option<f64>) -> Result<Self, CliError> {
        match (function, hks) {
            (Some(f), None) => Ok(FunctionSpec::File(f)),
            (None, Some(t)) => {
                check_time(t, "--hks")?;
                Ok(FunctionSpec::Hks(t))
            }
            _ => Err(CliError::usage(
                "give exactly one of --function FILE or --hks T",
            )),
        }
    }
}

/// `t` if it is a positive, finite HKS time; else a usage error about `what` (the option or the
/// argument as given).
fn check_time(t: f64, what: &str) -> Result<f64, CliError> {
    if t.is_finite() && t > 0.0 {
        Ok(t)
    } else {
        Err(CliError::usage(format!(
            "{what}: the HKS time must be a positive number, got {t}"
        )))
    }
}

fn parse_time(s: &str, what: &str) -> Result<f64, CliError> {
    let t: f64 = s
        .trim()
        .parse()
        .map_err(|_| CliError::usage(format!("{what}: '{s}' is not a number (HKS time)")))?;
    check_time(t, what)
}

/// Parse the comma-separated list of positive times of `--hks`.
pub fn parse_times(s: &str) -> Result<Vec<f64>, CliError> {
    s.split(',')
        .map(|t| parse_time(t, &format!("--hks '{s}'")))
        .collect()
}

/// The first `k` Laplace-Beltrami eigenpairs of `mesh`, read from `path`, as the option `option`
/// asks ([`laplace_beltrami_basis`]).
///
/// # Errors
/// A message naming the file, and the option for a count of 0 or of at least the number of
/// vertices (the solver finds at most `n - 1`); the solver's own errors (a vertex in no face, ...)
/// prefixed with the file.
pub fn eigenbasis(
    path: &Path,
    mesh: &TriMesh,
    k: usize,
    option: &str,
    options: &EigenOptions,
) -> Result<Eigenbasis, CliError> {
    let n = mesh.n_vertices();
    if k == 0 {
        return Err(CliError::usage(format!(
            "{}: 0 eigenpairs asked for ({option}); at least 1 is needed",
            path.display()
        )));
    }
    if k >= n {
        return Err(CliError::new(format!(
            "{}: {option} {k} is too large: the mesh has {n} vertices, so at most {} eigenpairs",
            path.display(),
            n.saturating_sub(1)
        )));
    }
    laplace_beltrami_basis(mesh, k, options)
        .map_err(|e| CliError::new(format!("{}: {e}", path.display())))
}

/// A mesh with its edge graph and (lazily) its eigenbasis.
pub struct Shape {
    /// Where it was read from.
    pub path: PathBuf,
    /// The mesh.
    pub mesh: TriMesh,
    /// Its edge graph.
    pub graph: Graph,
    basis: Option<Eigenbasis>,
    /// The file the basis was read from ([`Shape::use_basis_file`]): no more eigenpairs than it
    /// holds can be had.
    basis_file: Option<PathBuf>,
}

/// How far from 1 the mass norm of a column of a basis file, and from 0 the mass inner product of
/// neighbouring columns, may be: `tofu basis` writes them orthonormal to about `1e-12`; a basis of
/// another mesh, a scaled one or one for the Voronoi mass is off by far more.
pub const BASIS_FILE_TOLERANCE: f64 = 1e-6;

impl Shape {
    /// Read a mesh (.off / .ply / .obj) and build its edge graph.
    pub fn load(path: &Path) -> Result<Shape, CliError> {
        let mesh = tofu_geometry::io::read_mesh(path)?;
        Shape::from_mesh(path.to_path_buf(), mesh)
    }

    /// Wrap a mesh built in memory.
    pub fn from_mesh(path: PathBuf, mesh: TriMesh) -> Result<Shape, CliError> {
        let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges())?;
        Ok(Shape {
            path,
            mesh,
            graph,
            basis: None,
            basis_file: None,
        })
    }

    /// Use the eigenvectors in `file` — an `n x k` matrix (.npy or .txt) as `tofu basis` writes it,
    /// mass-orthonormal for the barycentric lumped mass `A` of this mesh — instead of computing
    /// them. The eigenvalues are their Rayleigh quotients `phi^T W phi` (cotangent `W`). Checked in
    /// `O(n k)`: the row count, `|phi_j^T A phi_j - 1|` and `|phi_j^T A phi_{j+1}|` at most
    /// [`BASIS_FILE_TOLERANCE`], and ascending eigenvalues (to `1e-9` of the largest).
    ///
    /// # Errors
    /// A message naming the file (and the mesh) when it cannot be read or fails a check.
    pub fn use_basis_file(&mut self, file: &Path) -> Result<(), CliError> {
        let named = |what: String| CliError::new(format!("--basis {}: {what}", file.display()));
        let m = tofu_formats::matrix::read_matrix(file)?;
        let n = self.n();
        if m.rows != n {
            return Err(named(format!(
                "{} rows, but {} has {n} vertices: a basis has one row per vertex",
                m.rows,
                self.path.display()
            )));
        }
        if m.cols == 0 {
            return Err(named("no columns".into()));
        }
        let k = m.cols;
        let mass = lumped_mass(&self.mesh, MassKind::Barycentric);
        let vectors = faer::Mat::from_fn(n, k, |i, j| m.data[i * k + j]);
        drop(m);
        let w = cotangent_stiffness(&self.mesh);
        let mut eigenvalues = Vec::with_capacity(k);
        for j in 0..k {
            let phi = vectors.col(j);
            let norm: f64 = phi.iter().zip(&mass).map(|(p, a)| p * p * a).sum();
            if (norm - 1.0).abs() > BASIS_FILE_TOLERANCE || norm.is_nan() {
                return Err(named(format!(
                    "column {j} has mass norm phi^T A phi = {norm:e}, not 1, on {}: give the \
                     eigenvectors `tofu basis` wrote for this mesh (barycentric mass)",
                    self.path.display()
                )));
            }
            if j + 1 < k {
                let next = vectors.col(j + 1);
                let dot: f64 = phi
                    .iter()
                    .zip(next.iter())
                    .zip(&mass)
                    .map(|((p, q), a)| p * q * a)
                    .sum();
                if dot.abs() > BASIS_FILE_TOLERANCE || dot.is_nan() {
                    return Err(named(format!(
                        "columns {j} and {} are not mass-orthogonal (phi^T A psi = {dot:e}) on {}",
                        j + 1,
                        self.path.display()
                    )));
                }
            }
            let mut wphi = 0.0;
            for c in 0..n {
                let pc = phi[c];
                for (r, x) in w.row_idx_of_col(c).zip(w.val_of_col(c).iter()) {
                    wphi += phi[r] * x * pc;
                }
            }
            eigenvalues.push(wphi);
        }
        let top = eigenvalues.iter().fold(0.0f64, |a, l| a.max(l.abs()));
        if let Some(j) = (1..k).find(|&j| eigenvalues[j] < eigenvalues[j - 1] - 1e-9 * top) {
            return Err(named(format!(
                "the eigenvalues are not ascending: column {j} has phi^T W phi = {:e} below \
                 column {}'s {:e}",
                eigenvalues[j],
                j - 1,
                eigenvalues[j - 1]
            )));
        }
        self.basis = Some(Eigenbasis {
            eigenvalues,
            vectors,
            mass,
        });
        self.basis_file = Some(file.to_path_buf());
        Ok(())
    }

    /// Number of vertices.
    pub fn n(&self) -> usize {
        self.mesh.n_vertices()
    }

    /// At least the first `k` eigenpairs (the option `option` asked for them), computed once: a
    /// larger earlier request is returned whole.
    ///
    /// # Errors
    /// As [`eigenbasis`].
    pub fn basis(&mut self, k: usize, option: &str) -> Result<&Eigenbasis, CliError> {
        let have = self.basis.as_ref().map_or(0, |b| b.k());
        if let (Some(file), true) = (&self.basis_file, have < k) {
            return Err(CliError::new(format!(
                "--basis {}: holds {have} eigenvectors, but {option} {k} needs at least {k}; write them with \
                 `tofu basis {} -k {k}`",
                file.display(),
                self.path.display()
            )));
        }
        if have < k || k == 0 {
            let start = Instant::now();
            let b = eigenbasis(&self.path, &self.mesh, k, option, &EigenOptions::default())?;
            eprintln!(
                "  basis: {k} eigenpairs of {} ({} vertices) in {:.2} s",
                self.path.display(),
                self.n(),
                start.elapsed().as_secs_f64()
            );
            self.basis = Some(b);
        }
        Ok(self.basis.as_ref().expect("computed above"))
    }

    /// The vertex function `spec` (HKS computed with `hks_k` eigenpairs).
    pub fn function(&mut self, spec: &FunctionSpec, hks_k: usize) -> Result<Vec<f64>, CliError> {
        match spec {
            FunctionSpec::File(p) => read_vector(p, Some(self.n())),
            FunctionSpec::Hks(t) => {
                let basis = self.basis(hks_k, "--hks-k")?;
                let m = hks(basis, &[*t], Scaling::UnitArea)?;
                Ok(m.col(0).iter().copied().collect())
            }
        }
    }
}
