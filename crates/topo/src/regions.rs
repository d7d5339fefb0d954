//! Regions of a shape for the continuity energies: sampled seed vertices, their geodesic Voronoi
//! cells, the cells' indicator functions and those indicators' coefficients in a reduced basis.
//!
//! For seeds `s_0..s_{n-1}` on a mesh with heat-method geodesics `d`, cell `r` is
//! `Omega_r = { v : argmin_i d(s_i, v) = r }` (ties to the smaller index, as
//! [`tofu_geometry::geodesic::voronoi_regions`]), its indicator `1_{Omega_r}` (length `n_vertices`)
//! and its coefficients `a_r = Phi[:, :k]^T A 1_{Omega_r}` (`k` numbers; column `r` of
//! [`Regions::coefficients`], `k x n`). These are the `Omega_r` and `(Phi_M)^+ Omega_r` of the
//! paper's Eq. 10-11.
//!
//! # Connected cells
//! The continuity energies assume each `Omega_r` is connected: an indicator of a disconnected set
//! has several prominent maxima whatever the map. Exact geodesic Voronoi cells are connected (every
//! vertex of a cell is joined to its seed by a shortest path that stays in the cell); heat-method
//! cells almost are: on bumpy and perturbed spheres no vertex is ever cut off, but on a coarse torus
//! (40 x 16 vertices, 15 cells) two vertices of one cell were separated from their seed by another
//! cell (`tests/refine_energy.rs`). So [`geodesic_regions`] repairs the cells: it keeps, of each
//! cell, the connected component (in the mesh's edge graph restricted to the cell) that contains
//! the seed ([`keep_seed_components`]), then gives every vertex so cut off to an adjacent cell
//! ([`attach_stranded`]), which keeps that cell connected. The number of such vertices is
//! [`Regions::stranded`]. After the repair every cell is connected and, on a connected mesh, the
//! cells partition the vertices.
//!
//! # Cost
//! One heat-method distance field per seed (in parallel), a
//! breadth-first search `O(n + edges)`, and `2 n k` flops for the coefficients.

use crate::TopoError;
use faer::Mat;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tofu_geometry::eigen::Eigenbasis;
use tofu_geometry::geodesic::{farthest_point_sampling, voronoi_regions, HeatGeodesics};
use tofu_persistence::Graph;

/// Label of a vertex that belongs to no region (see [`keep_seed_components`]).
pub const NO_REGION: usize = usize::MAX;

/// How the seed vertices of the regions are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// `n` distinct vertices uniformly at random (`rand::seq::index::sample` on a ChaCha8 stream
    /// seeded with `seed`): the same seed gives the same vertices on every machine.
    Random {
        /// Seed of the ChaCha8 generator.
        seed: u64,
    },
    /// Greedy farthest-point sampling by heat-method distance
    /// ([`tofu_geometry::geodesic::farthest_point_sampling`]) starting at vertex `first`.
    Farthest {
        /// The first sample.
        first: usize,
    },
}

/// Regions on one shape: seeds, labels and the indicator coefficients (module doc).
#[derive(Debug, Clone)]
pub struct Regions {
    /// The seed vertex of each region (`n` entries, distinct).
    pub seeds: Vec<usize>,
    /// `labels[v]` = the region of vertex `v` (index into `seeds`), or [`NO_REGION`] (only in a
    /// connected component of the mesh without any seed).
    pub labels: Vec<usize>,
    /// `k x n`: column `r` is `a_r = Phi[:, :k]^T A 1_{Omega_r}`.
    pub coefficients: Mat<f64>,
    /// Number of vertices that the Voronoi labelling cut off from their cell's seed and that were
    /// given to an adjacent cell instead (module doc; usually 0).
    pub stranded: usize,
}

impl Regions {
    /// Number of regions `n`.
    pub fn len(&self) -> usize {
        self.seeds.len()
    }

    /// `true` if there are no regions (never the case for a value built by [`geodesic_regions`]).
    pub fn is_empty(&self) -> bool {
        self.seeds.is_empty()
    }

    /// The indicator `1_{Omega_r}` of region `r` (length `n_vertices`, values 0 or 1). Cost `O(n)`.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `r >= len()`.
    pub fn indicator(&self, r: usize) -> Result<Vec<f64>, TopoError> {
        if r >= self.len() {
            return Err(TopoError::InvalidArgument(format!(
                "region {r} requested, there are {}",
                self.len()
            )));
        }
        Ok(self
            .labels
            .iter()
            .map(|&l| if l == r { 1.0 } else { 0.0 })
            .collect())
    }
}

/// `n` seed vertices of a mesh with `geo.n_vertices()` vertices, drawn as `sampling` says.
///
/// # Errors
/// [`TopoError::InvalidArgument`] if `n` is 0 or exceeds the number of vertices; the geometry
/// error of farthest-point sampling (`first` not a vertex).
pub fn sample_seeds(
    geo: &HeatGeodesics,
    n: usize,
    sampling: Sampling,
) -> Result<Vec<usize>, TopoError> {
    let nv = geo.n_vertices();
    if n == 0 || n > nv {
        return Err(TopoError::InvalidArgument(format!(
            "{n} regions requested on a mesh of {nv} vertices (need 1..={nv})"
        )));
    }
    match sampling {
        Sampling::Random { seed } => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            Ok(rand::seq::index::sample(&mut rng, nv, n).into_vec())
        }
        Sampling::Farthest { first } => Ok(farthest_point_sampling(geo, n, first)?),
    }
}

/// Keep, of each cell of `labels` (values in `0..seeds.len()` or [`NO_REGION`]), only the
/// connected component of `graph` restricted to the cell that holds the cell's seed; every other
/// vertex gets [`NO_REGION`]. Returns the number of vertices so removed. Cost `O(n + edges)`.
///
/// # Errors
/// [`TopoError::InvalidArgument`] if `labels` does not have one entry per graph vertex, a label is
/// out of range, or a seed is not a vertex or not labelled with its own index.
pub fn keep_seed_components(
    graph: &Graph,
    seeds: &[usize],
    labels: &mut [usize],
) -> Result<usize, TopoError> {
    let n = graph.n_vertices();
    if labels.len() != n {
        return Err(TopoError::InvalidArgument(format!(
            "{} labels for a graph of {n} vertices",
            labels.len()
        )));
    }
    if let Some((v, &l)) = labels
        .iter()
        .enumerate()
        .find(|(_, &l)| l != NO_REGION && l >= seeds.len())
    {
        return Err(TopoError::InvalidArgument(format!(
            "vertex {v} has label {l} but there are {} regions",
            seeds.len()
        )));
    }
    for (r, &s) in seeds.iter().enumerate() {
        if s >= n || labels[s] != r {
            return Err(TopoError::InvalidArgument(format!(
                "seed {r} (vertex {s}) is not a vertex labelled {r}"
            )));
        }
    }
    let mut reached = vec![false; n];
    let mut stack = Vec::new();
    for (r, &s) in seeds.iter().enumerate() {
        reached[s] = true;
        stack.push(s);
        while let Some(v) = stack.pop() {
            for &w in graph.neighbors(v) {
                let w = w as usize;
                if !reached[w] && labels[w] == r {
                    reached[w] = true;
                    stack.push(w);
                }
            }
        }
    }
    let mut removed = 0;
    for (l, &ok) in labels.iter_mut().zip(&reached) {
        if !ok && *l != NO_REGION {
            *l = NO_REGION;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Give every vertex labelled [`NO_REGION`] to an adjacent labelled cell: in passes over the
/// vertices in index order, a vertex with a labelled neighbour takes the smallest label among its
/// neighbours (labels as of the start of the pass), until a pass changes nothing. Each vertex joins
/// a cell it touches, so connected cells stay connected. Vertices of a component without any label
/// keep [`NO_REGION`]. Returns the number of vertices labelled. Cost `O((n + edges) p)` for `p`
/// passes (the largest hop distance of a stranded vertex to its cell, 1 or 2 in practice).
///
/// # Errors
/// [`TopoError::InvalidArgument`] if `labels` does not have one entry per graph vertex.
pub fn attach_stranded(graph: &Graph, labels: &mut [usize]) -> Result<usize, TopoError> {
    if labels.len() != graph.n_vertices() {
        return Err(TopoError::InvalidArgument(format!(
            "{} labels for a graph of {} vertices",
            labels.len(),
            graph.n_vertices()
        )));
    }
    let mut attached = 0;
    loop {
        let changes: Vec<(usize, usize)> = (0..labels.len())
            .filter(|&v| labels[v] == NO_REGION)
            .filter_map(|v| {
                graph
                    .neighbors(v)
                    .iter()
                    .map(|&w| labels[w as usize])
                    .filter(|&l| l != NO_REGION)
                    .min()
                    .map(|l| (v, l))
            })
            .collect();
        if changes.is_empty() {
            return Ok(attached);
        }
        attached += changes.len();
        for (v, l) in changes {
            labels[v] = l;
        }
    }
}

/// The coefficients `a_r = Phi[:, :k]^T A 1_{Omega_r}` of the cells of `labels` (`k x n_regions`;
/// vertices labelled [`NO_REGION`] count in no cell). Cost `O(n k)`.
///
/// # Errors
/// [`TopoError::InvalidArgument`] if `labels` does not have one entry per basis vertex, a label
/// is out of range, or `k` is 0 or exceeds the basis.
pub fn indicator_coefficients(
    basis: &Eigenbasis,
    k: usize,
    labels: &[usize],
    n_regions: usize,
) -> Result<Mat<f64>, TopoError> {
    let n = basis.n();
    if k == 0 || k > basis.k() {
        return Err(TopoError::InvalidArgument(format!(
            "k = {k} must be in 1..={} (the basis size)",
            basis.k()
        )));
    }
    if labels.len() != n || basis.mass.len() != n {
        return Err(TopoError::InvalidArgument(format!(
            "{} labels and {} masses for a basis on {n} vertices",
            labels.len(),
            basis.mass.len()
        )));
    }
    let mut a = Mat::<f64>::zeros(k, n_regions);
    for j in 0..k {
        let col = basis.vectors.col(j);
        for (v, &l) in labels.iter().enumerate() {
            if l == NO_REGION {
                continue;
            }
            if l >= n_regions {
                return Err(TopoError::InvalidArgument(format!(
                    "vertex {v} has label {l} but there are {n_regions} regions"
                )));
            }
            a[(j, l)] += basis.mass[v] * col[v];
        }
    }
    Ok(a)
}

/// `n` regions on a shape: seeds drawn by `sampling` ([`sample_seeds`]), their geodesic Voronoi
/// cells ([`voronoi_regions`]) each cut to its seed's connected component
/// ([`keep_seed_components`]) with the cut-off vertices given to adjacent cells
/// ([`attach_stranded`]), and the indicator coefficients in the first `k` basis functions
/// ([`indicator_coefficients`]). `geo`, `graph` and `basis` must belong to the same mesh; build
/// `geo` once per shape (its factorisations are the expensive part).
///
/// # Errors
/// Those of the functions above; [`TopoError::InvalidArgument`] if `geo`, `graph` and `basis`
/// have different vertex counts.
pub fn geodesic_regions(
    geo: &HeatGeodesics,
    graph: &Graph,
    basis: &Eigenbasis,
    k: usize,
    n: usize,
    sampling: Sampling,
) -> Result<Regions, TopoError> {
    let nv = geo.n_vertices();
    if graph.n_vertices() != nv || basis.n() != nv {
        return Err(TopoError::InvalidArgument(format!(
            "geodesics on {nv} vertices, graph on {}, basis on {}: not the same mesh",
            graph.n_vertices(),
            basis.n()
        )));
    }
    let seeds = sample_seeds(geo, n, sampling)?;
    let mut labels = voronoi_regions(geo, &seeds)?;
    let stranded = keep_seed_components(graph, &seeds, &mut labels)?;
    if stranded > 0 {
        attach_stranded(graph, &mut labels)?;
    }
    let coefficients = indicator_coefficients(basis, k, &labels, n)?;
    Ok(Regions {
        seeds,
        labels,
        coefficients,
        stranded,
    })
}
