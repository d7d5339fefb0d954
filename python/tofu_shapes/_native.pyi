"""Type stubs of the extension module `tofu_shapes._native` (re-exported by `tofu_shapes`).

Shapes are given as (rows, columns); n is the number of vertices of a mesh, m of faces.
Arguments documented as arrays accept anything numpy.asarray accepts; a C-contiguous float64
(int64 for indices) array is read in place, other dtypes and layouts are converted once.
"""

from os import PathLike
from typing import Literal, Optional, Tuple, Union, overload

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
