"""Type stubs of the extension module `tofu_shapes._native` (re-exported by `tofu_shapes`).

Shapes are given as (rows, columns); n is the number of vertices of a mesh, m of faces.
Arguments documented as arrays accept anything numpy.asarray accepts; a C-contiguous float64
(int64 for indices) array is read in place, other dtypes and layouts are converted once.
"""

from os import PathLike
from typing import Literal, Optional, Tuple, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
StrPath = Union[str, "PathLike[str]"]

# --- meshes and bases ----------------------------------------------------------------------

def read_mesh(path: StrPath) -> Tuple[F64, I64]:
    """Read a PLY (ascii or binary), OFF or OBJ mesh, by extension; polygons are fan-triangulated.

    Returns (V, F): float64 (n, 3) positions and int64 (m, 3) 0-based faces.
    Raises OSError (FileNotFoundError, ...) if the file cannot be read, ValueError for an unknown
    extension or a malformed file (the message names the file and the line or byte).
    """

def write_mesh(path: StrPath, V: ArrayLike, F: ArrayLike) -> None:
    """Write V (n, 3) and F (m, 3) as binary PLY, OFF or OBJ (by extension), atomically.

    Raises OSError if the file cannot be written, ValueError for an unknown extension or an
    invalid mesh (no file is left behind).
    """

def laplace_beltrami(
    V: ArrayLike, F: ArrayLike, k: int, mass: Literal["barycentric", "voronoi"] = "barycentric"
) -> Tuple[F64, F64, F64]:
    """The k smallest eigenpairs of W phi = lambda A phi (cotangent stiffness W, lumped mass A).

    Returns (evals (k,) ascending, evecs (n, k) mass-orthonormal columns, mass (n,)), the mesh
    at its own scale. 1 <= k < n. The GIL is released.
    """

def hks(
    evals: ArrayLike,
    evecs: ArrayLike,
    mass: ArrayLike,
    times: Union[float, ArrayLike],
    unit_area: bool = True,
) -> F64:
    """Heat kernel signature sum_i exp(-lambda_i t) phi_i(x)^2, float64 (n, T).

    evals (k,) ascending, evecs (n, k), mass (n,), times (T,) positive. unit_area=True: of the
    shape scaled to unit area (lambda S, phi sqrt(S), S = sum(mass)), as `tofu descriptor --hks`.
    """

def wks(evals: ArrayLike, evecs: ArrayLike, n_energies: int, sigma_factor: float = 7.0) -> F64:
    """Wave kernel signature (Aubry et al. 2011), float64 (n, n_energies).

    Energies linear in [log lambda_1, log lambda_{k-1}], sigma = sigma_factor (e_max - e_min) /
    n_energies, as `tofu descriptor --wks N`.
    """

# --- persistence and distances --------------------------------------------------------------

def persistence(
    F_or_edges: ArrayLike,
    f: ArrayLike,
    sublevel: bool = False,
    essential: Literal["min", "inf"] = "min",
) -> Tuple[F64, I64]:
    """0-dimensional persistence diagram of f (n,) on the edges of faces (m, 3) or edges (e, 2).

    Super-level sets by default (points are maxima, birth >= death), sub-level with sublevel=True;
    ties broken by vertex index. essential="min": each component's essential class dies at its
    last vertex (global minimum; the paper's), "inf": death -inf / +inf (gudhi's).
    Returns (diagram float64 (p, 2) [birth, death], vertices int64 (p, 2) [birth_vertex,
    death_vertex]), most persistent first. The GIL is released.
    """

@overload
def bottleneck_distance(
    X: ArrayLike, Y: ArrayLike, e: Optional[float] = None, matching: Literal[False] = False
) -> float:
    """Exact bottleneck distance between diagrams X (p, 2) and Y (q, 2): gudhi's
    bottleneck_distance(X, Y, 0). Points with an infinite coordinate are matched only within
    their kind; e is accepted for compatibility (the value is exact). With matching=True also an
    int64 (k, 2) matching [i, j] (-1: the diagonal), None when the distance is infinite.
    """

@overload
def bottleneck_distance(
    X: ArrayLike, Y: ArrayLike, e: Optional[float] = None, *, matching: Literal[True]
) -> Tuple[float, Optional[I64]]: ...

@overload
def wasserstein_distance(
    X: ArrayLike,
    Y: ArrayLike,
    order: float = 2.0,
    internal_p: float = 2.0,
    matching: Literal[False] = False,
    keep_essential_parts: bool = True,
) -> float:
    """p-Wasserstein distance (p = order >= 1) with ground metric L_q (q = internal_p in [1, inf])
    between diagrams X (p, 2) and Y (q, 2): the values and conventions of
    gudhi.wasserstein.wasserstein_distance (whose defaults are order=1, internal_p=inf). With
    matching=True also an int64 (k, 2) matching [i, j] (-1: the diagonal), None when infinite.
    """

@overload
def wasserstein_distance(
    X: ArrayLike,
    Y: ArrayLike,
    order: float = 2.0,
    internal_p: float = 2.0,
    *,
    matching: Literal[True],
    keep_essential_parts: bool = True,
) -> Tuple[float, Optional[I64]]: ...

# --- the paper's function experiments and evaluation ------------------------------------------

class OptimizationResult(TypedDict):
    function: F64
    function_before: F64
    coefficients: F64
    diagram_before: F64
    diagram_after: F64
    initial_energy: float
    energy: float
    energy_history: F64
    iterations: int
    evaluations: int
    stop: str
    seconds: float

class AlignResult(OptimizationResult):
    target: F64
    bottleneck_before: float
    bottleneck_after: float

def simplify(
    V: ArrayLike, F: ArrayLike, f: ArrayLike, keep: int = 1, k: int = 40, max_iter: int = 1000
) -> OptimizationResult:
    """Section 7.1 (`tofu simplify`): f (n,) written in k eigenfunctions, L-BFGS on Pers_keep
    (all but the keep most persistent points of its super-level diagram pushed to the diagonal).
    "function" is the simplified function (n,). The GIL is released.
    """

def align(
    V1: ArrayLike,
    F1: ArrayLike,
    f1: ArrayLike,
    V2: ArrayLike,
    F2: ArrayLike,
    f2: ArrayLike,
    distance: Literal["bottleneck", "w2"] = "bottleneck",
    k: int = 40,
    raw_target: bool = False,
    max_iter: int = 1000,
) -> AlignResult:
    """Section 7.2 (`tofu align`): f2 on shape 2 (in k eigenfunctions) deformed until its diagram
    matches that of f1 on shape 1 (projected on k eigenfunctions unless raw_target), by the
    bottleneck or squared 2-Wasserstein distance. The GIL is released.
    """

def geodesic_errors(
    V: ArrayLike,
    F: ArrayLike,
    p2p: ArrayLike,
    gt: ArrayLike,
    geodesics: Literal["exact", "heat"] = "exact",
) -> F64:
    """Per-vertex errors d_T(p2p[x], gt[x]) / sqrt(area(T)) (s,) of a map (`tofu eval`): V, F the
    TARGET (shape 1), p2p and gt (s,) one target vertex per source vertex (pyFM's p2p_21).
    """

# --- functional maps ------------------------------------------------------------------------------

class TriMesh:
    """A mesh with, once processed, its Laplace-Beltrami basis on the unit-area shape.

    TriMesh(V, F, name=None) from arrays, TriMesh(path) or TriMesh.load(path) from a file.
    process(k) computes k eigenpairs of the shape scaled to unit area (pyFM's area_normalize;
    the coordinates are unchanged). Array properties return new arrays.
    """

    def __init__(self, V: Union[ArrayLike, StrPath], F: Optional[ArrayLike] = None, name: Optional[str] = None) -> None: ...
    @staticmethod
    def load(path: StrPath, name: Optional[str] = None) -> "TriMesh":
        """Read a PLY, OFF or OBJ file."""
    def process(self, k: Optional[int] = None) -> "TriMesh":
        """Compute k eigenpairs (None: 100) of the unit-area shape; returns self."""
    def arrays(self) -> Tuple[F64, I64]:
        """(V (n, 3), F (m, 3))."""
    @property
    def vertices(self) -> F64: ...
    @property
    def faces(self) -> I64: ...
    @property
    def vertlist(self) -> F64: ...
    @property
    def facelist(self) -> I64: ...
    @property
    def n_vertices(self) -> int: ...
    @property
    def n_faces(self) -> int: ...
    @property
    def area(self) -> float: ...
    @property
    def name(self) -> str: ...
    @property
    def eigenvalues(self) -> Optional[F64]: ...
    @property
    def eigenvectors(self) -> Optional[F64]: ...
    @property
    def mass(self) -> Optional[F64]: ...

class FunctionalMapping:
    """pyFM's FunctionalMapping over tofu's pipeline: FM_12 (k2, k1) carries functions on mesh1
    to mesh2, p2p_21 (n2,) sends each vertex of mesh2 to a vertex of mesh1; mesh1 is `tofu
    match`'s TARGET, mesh2 its SOURCE. Defaults are `tofu match`'s. Refinements return a new map.
    """

    def __init__(self, mesh1: TriMesh, mesh2: TriMesh) -> None: ...
    def preprocess(
        self,
        n_ev: Optional[Union[int, Tuple[int, int]]] = None,
        n_descr: int = 100,
        descr_type: Optional[Literal["WKS"]] = "WKS",
        landmarks: Optional[Union[ArrayLike, Literal["auto"]]] = None,
        subsample_step: int = 5,
        k_process: Optional[int] = None,
        k_descr: int = 50,
        sigma_factor: float = 8.0,
        verbose: bool = False,
    ) -> "FunctionalMapping":
        """Bases (k_process eigenpairs) and matching descriptors (WKS + wave kernel maps of the
        landmarks: None, (p,), (p, 2) or "auto" for the tips). Returns self."""
    def add_descriptors(
        self, descr1: ArrayLike, descr2: ArrayLike, normalize: bool = True
    ) -> "FunctionalMapping":
        """Append descriptors (n1, p), (n2, p). Returns self."""
    def fit(
        self,
        K: Optional[Union[int, Tuple[int, int]]] = None,
        w_descr: float = 1.0,
        w_lap: float = 10.0,
        w_dcomm: float = 1.0,
        w_orient: float = 0.3,
        optinit: str = "zeros",
        verbose: bool = False,
    ) -> None:
        """Solve for FM_12 (exactly)."""
    def get_p2p(
        self, FM: Optional[ArrayLike] = None, use_adj: bool = False, n_jobs: Optional[int] = None
    ) -> I64:
        """p2p_21 (n2,) of FM (default FM_12)."""
    def icp_refine(
        self,
        FM: Optional[ArrayLike] = None,
        nit: int = 10,
        tol: Optional[float] = None,
        use_adj: bool = False,
        n_jobs: Optional[int] = None,
        verbose: bool = False,
    ) -> F64:
        """ICP refinement of FM (default FM_12); returns the new map."""
    def zoomout_refine(
        self,
        FM: Optional[ArrayLike] = None,
        nit: Optional[int] = None,
        step: int = 1,
        subsample: None = None,
        verbose: bool = False,
    ) -> F64:
        """ZoomOut of FM (default FM_12), nit iterations (None: up to 100); returns the new map."""
    def topo_refine(self, FM: Optional[ArrayLike] = None, method: str = "topo", **settings: Union[int, float, str]) -> F64:
        """The topological refinement (`tofu match --refine METHOD:KEY=VALUE`); returns the new map."""
    FM_12: Optional[F64]
    @property
    def mesh1(self) -> TriMesh: ...
    @property
    def mesh2(self) -> TriMesh: ...
    @property
    def descr1(self) -> Optional[F64]: ...
    @property
    def descr2(self) -> Optional[F64]: ...
    @property
    def landmarks(self) -> I64: ...
    @property
    def k1(self) -> int: ...
    @property
    def k2(self) -> int: ...
    @property
    def fitted(self) -> bool: ...
    @property
    def has_spectral(self) -> bool: ...

def matching_descriptors(
    mesh: TriMesh,
    landmarks: Optional[ArrayLike] = None,
    k_descr: int = 50,
    n_descr: int = 100,
    subsample_step: int = 5,
    sigma_factor: float = 8.0,
) -> F64:
    """[WKS | WKM(l_1) | ...] (n, c (1 + p)) on pyFM's energy grid, `tofu match`'s protocol."""

def solve_fmap_12(
    mesh1: TriMesh,
    mesh2: TriMesh,
    descr1: ArrayLike,
    descr2: ArrayLike,
    K: Optional[Union[int, Tuple[int, int]]] = None,
    w_descr: float = 1.0,
    w_lap: float = 10.0,
    w_dcomm: float = 1.0,
    w_orient: float = 0.3,
) -> F64:
    """fmap_12 (k2, k1) from descriptors (n1, d), (n2, d): the exact Nogneng-Ovsjanikov solve."""

def initial_map(
    mesh1: TriMesh, mesh2: TriMesh, landmarks: Optional[Union[ArrayLike, Literal["auto"]]] = None
) -> Tuple[F64, I64, I64]:
    """`tofu match`'s initial map: (fmap_12 (50, 50), p2p_21 (n2,), landmarks (L, 2))."""

def p2p_21_from_fmap_12(fmap_12: ArrayLike, mesh1: TriMesh, mesh2: TriMesh, use_adj: bool = False) -> I64:
    """p2p_21 (n2,) of fmap_12 (k2, k1): nearest neighbours in the spectral embedding."""

def fmap_12_from_p2p_21(p2p_21: ArrayLike, mesh1: TriMesh, mesh2: TriMesh, k1: int = 50, k2: int = 50) -> F64:
    """fmap_12 = Phi2^T A2 Phi1[p2p_21] (k2, k1) of p2p_21 (n2,)."""

def icp_refine(fmap_12: ArrayLike, mesh1: TriMesh, mesh2: TriMesh, nit: int = 10) -> Tuple[F64, I64]:
    """ICP refinement: (fmap_12, p2p_21)."""

def zoomout_refine(
    fmap_12: ArrayLike, mesh1: TriMesh, mesh2: TriMesh, nit: Optional[int] = None, step: int = 1
) -> Tuple[F64, I64]:
    """ZoomOut (nit None: up to 100): (fmap_12, p2p_21)."""

def topo_refine(
    fmap_12: ArrayLike,
    mesh1: TriMesh,
    mesh2: TriMesh,
    descr1: Optional[ArrayLike] = None,
    descr2: Optional[ArrayLike] = None,
    method: str = "topo",
    **settings: Union[int, float, str],
) -> Tuple[F64, I64]:
    """The topological refinement with `tofu match --refine` settings: (fmap_12, p2p_21)."""

# --- procedural shapes (tofu_shapes.shapes) -------------------------------------------------------

def icosphere(subdivisions: int) -> Tuple[F64, I64]:
    """The unit icosphere, 10 * 4^s + 2 vertices."""

def bumpy_sphere(subdivisions: int, n_bumps: int, seed: int = 0) -> Tuple[F64, I64]:
    """A unit icosphere with n_bumps smooth bumps of distinct heights."""

def perturbed(V: ArrayLike, F: ArrayLike, amplitude: float, seed: int = 0) -> Tuple[F64, I64]:
    """Every vertex moved by a uniform offset of amplitude x the mean edge length."""

def body_pair(
    seed: int = 0, resolution: Literal["low", "medium", "high"] = "low", random_poses: bool = True, shuffle: bool = True
) -> Tuple[F64, I64, F64, I64, I64]:
    """Two posed bodies and the ground truth gt_21 (n2,): (V1, F1, V2, F2, gt_21)."""

_DEFAULTS: dict
