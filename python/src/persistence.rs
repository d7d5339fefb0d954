//! 0-dimensional persistence of a vertex function: `persistence`.

use crate::convert::{
    expect_vector, f64_array, index_array, rows_to_array, shape_str, value_error, DiagramArrays,
    Input,
};
use pyo3::prelude::*;
use tofu_persistence::filtration::{persistence as persistence_lib, PersistenceOptions};
use tofu_persistence::{Diagram, Essential, Filtration, Graph};

/// The essential convention named `essential`: `"min"` (the paper's, `tofu persistence`'s
/// default) or `"inf"` (gudhi's, `tofu persistence --infinite`).
pub fn essential_kind(essential: &str) -> PyResult<Essential> {
    match essential {
        "min" => Ok(Essential::Paired),
        "inf" => Ok(Essential::Infinite),
        e => Err(value_error(format!(
            "essential must be 'min' (paired with the component's last vertex) or 'inf' \
             (infinite death), not '{e}'"
        ))),
    }
}

/// The faces (`width` 3) or edges (`width` 2) `F_or_edges` of the graph argument, checked for
/// its shape; `(0,)` (an empty list) is no edge.
pub fn cells<'py>(obj: &Bound<'py, PyAny>) -> PyResult<(Input<'py, i64>, usize)> {
    let c = index_array(obj, "F_or_edges")?;
    let width = match c.shape() {
        [_, w @ (2 | 3)] => *w,
        [0] => 2,
        s => {
            return Err(value_error(format!(
                "F_or_edges: expected faces of shape (m, 3) or edges of shape (e, 2), got shape {}",
                shape_str(s)
            )))
        }
    };
    Ok((c, width))
}

/// The edge graph on `n` vertices of `cells` (row-major, `width` 3: faces, each giving its three
/// edges; 2: edges), every index checked against `n`. Cost `O(n + E log E)`.
pub fn graph_from_cells(cells: &[i64], width: usize, n: usize) -> Result<Graph, String> {
    let what = if width == 3 { "face" } else { "edge" };
    if let Some(i) = cells.iter().position(|&x| x < 0 || x as u64 >= n as u64) {
        return Err(format!(
            "F_or_edges[{}, {}] = {}: {what} {} refers to a vertex outside 0..{n} (f has {n} \
             values)",
            i / width,
            i % width,
            cells[i],
            i / width
        ));
    }
    let mut edges = Vec::with_capacity(cells.len());
    for cell in cells.chunks_exact(width) {
        if width == 3 {
            let [a, b, c] = [cell[0] as usize, cell[1] as usize, cell[2] as usize];
            edges.extend([[a, b], [b, c], [c, a]]);
        } else {
            edges.push([cell[0] as usize, cell[1] as usize]);
        }
    }
    Graph::from_edges(n, &edges).map_err(|e| e.to_string())
}

/// `(diagram (p, 2) float64 [birth, death], vertices (p, 2) int64 [birth_vertex, death_vertex])`.
pub fn diagram_to_arrays<'py>(py: Python<'py>, d: &Diagram) -> PyResult<DiagramArrays<'py>> {
    let p = d.len();
    let xy = d.points.iter().flat_map(|q| [q.birth, q.death]).collect();
    let vs = d
        .points
        .iter()
        .flat_map(|q| [q.birth_vertex as i64, q.death_vertex as i64])
        .collect();
    Ok((rows_to_array(py, xy, p, 2)?, rows_to_array(py, vs, p, 2)?))
}

/// The 0-dimensional persistence diagram of a vertex function on a mesh or a graph.
///
/// The conventions of `tofu persistence` (the paper's Algorithm 1): the super-level filtration by
/// default (points are local maxima, birth >= death), the sub-level one with sublevel=True (local
/// minima, birth <= death). Ties are broken by vertex index (a vertex u enters before v when
/// f(u) > f(v), or f(u) == f(v) and u < v), so diagram and pairing are deterministic. Each point
/// carries the vertex whose value is its birth and the one whose value is its death. Points are
/// sorted most persistent first (ties by birth vertex); zero-persistence points are kept, so there
/// is one point per local maximum (minimum) of the tie-broken order.
///
/// Args:
///     F_or_edges: faces, integer array of shape (m, 3) (the edges of the triangles are used), or
///         edges of shape (e, 2), 0-based; duplicates and self-loops are ignored.
///     f: one real value per vertex, shape (n,); n is the number of vertices.
///     sublevel: sweep sub-level sets (minima) instead of super-level sets (maxima).
///     essential: the class of each connected component that never dies: "min" pairs it with the
///         component's last vertex in the order, its global minimum (maximum for sub-level), so
///         every point is finite (the paper's convention and `tofu persistence`'s default);
///         "inf" gives it an infinite death, -inf (super-level) or +inf (sub-level), gudhi's
///         convention (`tofu persistence --infinite`); its death vertex is still that vertex.
///
/// Returns:
///     (diagram, vertices): diagram float64 of shape (p, 2), rows [birth, death]; vertices int64
///     of shape (p, 2), rows [birth_vertex, death_vertex].
///
/// Raises:
///     ValueError: wrong shapes or dtypes, an index outside 0..n, a NaN or infinite value of f.
///
/// Cost O(n + e alpha(n) + p log p) for continuous data; the GIL is released.
#[pyfunction]
#[pyo3(signature = (F_or_edges, f, sublevel = false, essential = "min"))]
#[allow(non_snake_case)]
pub fn persistence<'py>(
    py: Python<'py>,
    F_or_edges: &Bound<'py, PyAny>,
    f: &Bound<'py, PyAny>,
    sublevel: bool,
    essential: &str,
) -> PyResult<DiagramArrays<'py>> {
    let options = PersistenceOptions {
        filtration: if sublevel {
            Filtration::Sublevel
        } else {
            Filtration::Superlevel
        },
        essential: essential_kind(essential)?,
    };
    let values = f64_array(f, "f")?;
    let n = expect_vector(&values, "f")?;
    let (c, width) = cells(F_or_edges)?;
    let (vals, cs) = (values.as_slice(), c.as_slice());
    let d = py
        .detach(|| {
            let graph = graph_from_cells(cs, width, n)?;
            persistence_lib(&graph, vals, options).map_err(|e| e.to_string())
        })
        .map_err(value_error)?;
    diagram_to_arrays(py, &d)
}
