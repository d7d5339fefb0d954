//! Persistence diagrams: points with the vertices that create and destroy them.

/// Which sub- or super-level sets of the function are swept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Filtration {
    /// Super-level sets `f^{-1}[alpha, inf)` as alpha decreases: points are local maxima,
    /// `birth >= death`. The paper's (and tofu's) default.
    #[default]
    Superlevel,
    /// Sub-level sets `f^{-1}(-inf, alpha]` as alpha increases: points are local minima,
    /// `birth <= death`.
    Sublevel,
}

/// How the essential class of each connected component (the one that never dies) is reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Essential {
    /// The paper's convention: the essential class of a component dies at the component's global
    /// minimum (super-level) or maximum (sub-level), at that vertex. Every point is finite.
    #[default]
    Paired,
    /// gudhi's convention: the essential class has death `-inf` (super-level) or `+inf` (sub-level).
    /// `death_vertex` still names the component's extreme vertex.
    Infinite,
}

/// One point of a 0-dimensional diagram: `(birth, death, birth_vertex, death_vertex)`.
///
/// `birth = f(birth_vertex)` is the value of the local extremum that creates the component;
/// `death = f(death_vertex)` is the value of the vertex at which it merges into an older component
/// (for an essential point, the component's opposite extreme, or an infinity — see [`Essential`]).
/// These two vertices are the map `pi` of the paper's Eq. 4: `d birth / d f = e_{birth_vertex}`,
/// `d death / d f = e_{death_vertex}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersistencePoint {
    /// Value at which the class is born.
    pub birth: f64,
    /// Value at which the class dies (may be infinite for an essential class, see [`Essential`]).
    pub death: f64,
    /// Vertex whose value is the birth.
    pub birth_vertex: usize,
    /// Vertex whose value is the death (for an essential class: its component's other extreme).
    pub death_vertex: usize,
    /// Whether this is the essential class of a connected component.
    pub essential: bool,
}

impl PersistencePoint {
    /// `|birth - death|` (infinite for an infinite essential class). The paper's persistence is half of
    /// this, the L-infinity distance to the diagonal.
    pub fn persistence(&self) -> f64 {
        (self.birth - self.death).abs()
    }
}

/// A 0-dimensional persistence diagram with the filtration it came from.
///
/// Points are stored most persistent first (ties broken by birth vertex), as every function of this
/// crate returns them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Diagram {
    /// The points, most persistent first.
    pub points: Vec<PersistencePoint>,
    /// The filtration that produced them.
    pub filtration: Filtration,
}

impl Diagram {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the diagram has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The `(birth, death)` coordinates of every point, in order, as the distances take them.
    pub fn coordinates(&self) -> Vec<[f64; 2]> {
        self.points.iter().map(|p| [p.birth, p.death]).collect()
    }

    /// Sort the points most persistent first; ties by birth vertex, so the order is deterministic.
    pub fn sort_by_persistence(&mut self) {
        self.points.sort_by(|a, b| {
            b.persistence()
                .total_cmp(&a.persistence())
                .then(a.birth_vertex.cmp(&b.birth_vertex))
        });
    }
}
