"""tofu for Python: persistence diagrams of functions on triangle meshes and their distances,
Laplace-Beltrami bases and spectral descriptors, functional maps between shapes (shaped like
pyFM's) with ICP, ZoomOut and the topological refinement of Poulenard, Skraba and Ovsjanikov
(SGP 2018), and the paper's function simplification and alignment.

numpy arrays go in and out: a C-contiguous float64 (int64 for indices) argument is read in place,
anything else is converted once; results are new arrays. Indices are 0-based. Long calls release
the GIL. Bad input raises ValueError (OSError for files) with the message the `tofu` command line
prints.

Map direction (pyFM's): a functional map fmap_12 (FM_12) is a (k2, k1) matrix carrying the
coefficients of functions on shape 1 to shape 2; a point map p2p_21 has one entry per vertex of
shape 2, the vertex of shape 1 it is sent to. fmap_12 = pinv(Phi2) Pi_21 Phi1.
"""

from ._native import (
    align,
    bottleneck_distance,
    fmap_12_from_p2p_21,
    FunctionalMapping,
    geodesic_errors,
    hks,
    icp_refine,
    initial_map,
    laplace_beltrami,
    matching_descriptors,
    p2p_21_from_fmap_12,
    persistence,
    read_mesh,
    simplify,
    solve_fmap_12,
    topo_refine,
    TriMesh,
    wasserstein_distance,
    wks,
    write_mesh,
    zoomout_refine,
)
from . import shapes

__all__ = [
    "align",
    "bottleneck_distance",
    "fmap_12_from_p2p_21",
    "FunctionalMapping",
    "geodesic_errors",
    "hks",
    "icp_refine",
    "initial_map",
    "laplace_beltrami",
    "matching_descriptors",
    "p2p_21_from_fmap_12",
    "persistence",
    "read_mesh",
    "simplify",
    "solve_fmap_12",
    "topo_refine",
    "TriMesh",
    "wasserstein_distance",
    "wks",
    "write_mesh",
    "zoomout_refine",
]

__version__ = "0.1.0"
