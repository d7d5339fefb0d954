"""Procedural shapes for tests and demos: icosphere, bumpy_sphere, perturbed, and body_pair (two
posed bodies with their ground-truth correspondence)."""

from ._native import body_pair, bumpy_sphere, icosphere, perturbed

__all__ = ["body_pair", "bumpy_sphere", "icosphere", "perturbed"]
