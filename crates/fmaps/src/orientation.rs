//! Orientation: the descriptor operators of Ren, Poulenard, Wonka and Ovsjanikov 2018 ("Continuous
//! and orientation-preserving correspondences via functional maps"), which tell a map from its
//! mirror image — what no symmetric descriptor (WKS, HKS) and no continuity energy can do.
//!
//! # The operator
//! For a function `f` on a surface with unit normal `n`, `O_f(g) = <n x grad f, grad g>` is a
//! derivation along the level lines of `f`, turned by +90 degrees in the tangent plane. A map that
//! preserves the orientation and carries `f1` to `f2` satisfies `C O_{f1} = O_{f2} C`; one that
//! reverses it (a left-right flip of a body) satisfies `C O_{f1} = -O_{f2} C`, because `n x .`
//! turns the other way. In the first `k` eigenfunctions `phi_a` (mass-orthonormal), with `f` and
//! `g` piecewise linear, the operator is
//!
//! ```text
//! O_f[a, b] = int phi_a <n x grad f, grad phi_b> dA
//!           = 1/6 sum_t (sum_{j in t} phi_a(v_j)) sum_{i in t} (f(v_{i-1}) - f(v_{i+1})) phi_b(v_i),
//! ```
//!
//! the sum over faces `t = (v_0, v_1, v_2)` in their stored (counter-clockwise) order, indices mod
//! 3. The face's area cancels: on a face, `n x grad f = -(sum_i f_i e_i) / (2 A)` with `e_i` the
//! edge opposite `v_i`, `grad phi_i = n x e_i / (2 A)`, and `n . (e_i x e_{i+1}) = 2 A`; so the
//! operator depends on the connectivity, the face orientation and the function values only, and a
//! degenerate face is harmless. On a closed surface it is close to skew-symmetric
//! (`int g <n x grad f, grad h> = -int h <n x grad f, grad g>`, since `n x grad f` is
//! divergence-free), exactly so when `f` is constant.
//!
//! # The score
//! For a map `C = fmap_12` (`k2 x k1`) and operators `O1_j`, `O2_j` of corresponding descriptors,
//! `P_j = C O1_j`, `Q_j = O2_j C`:
//!
//! ```text
//! s(C) = 2 sum_j w_j <P_j, Q_j>_F / sum_j w_j (||P_j||_F^2 + ||Q_j||_F^2)   in [-1, 1],
//! ```
//!
//! `+1` when `C` commutes with every operator (orientation preserved), `-1` when it anti-commutes
//! (reversed), near 0 when unrelated; `w_j = 2 / (||O1_j||_F^2 + ||O2_j||_F^2)` so that each descriptor
//! counts alike whatever its scale. It is `(r- - r+) / (r- + r+) = 1 - 2 r+ / (r+ + r-)` with
//! `r+- = sum_j w_j ||P_j -+ Q_j||^2`, i.e. it compares the fit of the map with the fit of its
//! mirror image.
//!
//! The operators carry low frequencies to higher ones, so a small basis cuts part of `O_f g` off
//! and weakens the score: on the 1,682-vertex mannequin (WKS descriptors) the ground truth scores
//! 0.95 and its mirror image -0.94 at `k = 30`, but only 0.25 and -0.27 at `k = 15`
//! (`tests/orientation.rs`), and a non-square `10 x 12` map of the ground truth even scores
//! slightly negative. Score square maps at `k >= 30`.
//!
//! Written by hand: neither faer nor any Rust crate has these operators; pyFM computes them per
//! face from explicit gradients (`get_orientation_op`), which this closed form avoids.

use crate::FmapError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;
use tofu_geometry::eigen::Eigenbasis;
use tofu_geometry::mesh::TriMesh;

/// The orientation operators `O_f` (`k x k`, module doc) of every column `f` of `descriptors`
/// (`n x d`, `n` the mesh's vertices) in the first `k` functions of `basis`. Cost
/// `d (9 n_faces k + 2 n k^2)` flops, parallel over the descriptors (rayon); memory `2 n k` numbers
/// per thread and `d k^2` for the result.
///
/// # Errors
/// [`FmapError::Dimension`] if the basis or the descriptors do not have the mesh's vertices;
/// [`FmapError::InvalidArgument`] if `k` is 0 or exceeds the basis, or a descriptor value is not
/// finite.
pub fn orientation_operators(
    mesh: &TriMesh,
    basis: &Eigenbasis,
    k: usize,
    descriptors: MatRef<'_, f64>,
) -> Result<Vec<Mat<f64>>, FmapError> {
    let n = mesh.n_vertices();
    if basis.n() != n || descriptors.nrows() != n {
        return Err(FmapError::Dimension(format!(
            "orientation operators: the mesh has {n} vertices, the basis {} and the descriptors {}",
            basis.n(),
            descriptors.nrows()
        )));
    }
    if k == 0 || k > basis.k() {
        return Err(FmapError::InvalidArgument(format!(
            "orientation operators: k = {k} must be in 1..={}",
            basis.k()
        )));
    }
    for j in 0..descriptors.ncols() {
        if let Some(i) = descriptors.col(j).iter().position(|v| !v.is_finite()) {
            return Err(FmapError::InvalidArgument(format!(
                "orientation operators: descriptor {j} is {} at vertex {i}",
                descriptors[(i, j)]
            )));
        }
    }
    // Phi^T, k x n: one column of k coefficients per vertex, contiguous for the per-face sums.
    let phi_t = basis.vectors.as_ref().subcols(0, k).transpose().to_owned();
    let faces = mesh.faces();
    Ok((0..descriptors.ncols())
        .into_par_iter()
        .map(|j| {
            let f = descriptors.col(j);
            // Y^T (k x n): column v = sum over the faces t of v of s(t) = 1/6 sum_i (f_{i-1} -
            // f_{i+1}) Phi[v_i, :]; then O_f = Phi^T Y = phi_t Y.
            let mut y_t = Mat::<f64>::zeros(k, n);
            let mut q = vec![0.0; k];
            for t in faces {
                q.iter_mut().for_each(|x| *x = 0.0);
                for i in 0..3 {
                    let w = (f[t[(i + 2) % 3]] - f[t[(i + 1) % 3]]) / 6.0;
                    if w != 0.0 {
                        let col = phi_t.col(t[i]);
                        for (x, &p) in q.iter_mut().zip(col.iter()) {
                            *x += w * p;
                        }
                    }
                }
                for &v in t {
                    let col = y_t.col_mut(v);
                    for (x, &p) in col.iter_mut().zip(&q) {
                        *x += p;
                    }
                }
            }
            let mut op = Mat::zeros(k, k);
            matmul(
                op.as_mut(),
                Accum::Replace,
                phi_t.as_ref(),
                y_t.as_ref().transpose(),
                1.0,
                Par::Seq,
            );
            op
        })
        .collect())
}

/// The orientation score `s(C)` in `[-1, 1]` of `fmap_12` (`k2 x k1`) against operators of the same
/// descriptors on both shapes (module doc): `+1` orientation-preserving, `-1` reversing. Operators
/// larger than the map are used through their leading `k1 x k1` / `k2 x k2` blocks (the operators
/// of a truncated basis). A descriptor whose operators are both zero is skipped. Cost
/// `4 d k1 k2 (k1 + k2)` flops.
///
/// # Errors
/// [`FmapError::Dimension`] if the two lists differ in length or an operator is not square or
/// smaller than the map; [`FmapError::InvalidArgument`] if no descriptor has a non-zero operator.
pub fn orientation_score(
    fmap_12: MatRef<'_, f64>,
    ops1: &[Mat<f64>],
    ops2: &[Mat<f64>],
) -> Result<f64, FmapError> {
    let (k2, k1) = (fmap_12.nrows(), fmap_12.ncols());
    if ops1.len() != ops2.len() {
        return Err(FmapError::Dimension(format!(
            "orientation score: {} operators on shape 1 and {} on shape 2",
            ops1.len(),
            ops2.len()
        )));
    }
    for (side, ops, k) in [(1, ops1, k1), (2, ops2, k2)] {
        if let Some((j, o)) = ops
            .iter()
            .enumerate()
            .find(|(_, o)| o.nrows() != o.ncols() || o.nrows() < k)
        {
            return Err(FmapError::Dimension(format!(
                "orientation score: operator {j} of shape {side} is {} x {}, the map needs {k} x {k}",
                o.nrows(),
                o.ncols()
            )));
        }
    }
    let (mut num, mut den) = (0.0, 0.0);
    let mut p = Mat::<f64>::zeros(k2, k1);
    let mut q = Mat::<f64>::zeros(k2, k1);
    for (o1, o2) in ops1.iter().zip(ops2) {
        let (o1, o2) = (
            o1.as_ref().submatrix(0, 0, k1, k1),
            o2.as_ref().submatrix(0, 0, k2, k2),
        );
        let scale = o1.squared_norm_l2() + o2.squared_norm_l2();
        if scale == 0.0 {
            continue;
        }
        let w = 2.0 / scale;
        matmul(p.as_mut(), Accum::Replace, fmap_12, o1, 1.0, Par::Seq);
        matmul(q.as_mut(), Accum::Replace, o2, fmap_12, 1.0, Par::Seq);
        let mut dot = 0.0;
        for jj in 0..k1 {
            for (a, b) in p.col(jj).iter().zip(q.col(jj).iter()) {
                dot += a * b;
            }
        }
        num += w * 2.0 * dot;
        den += w * (p.squared_norm_l2() + q.squared_norm_l2());
    }
    if den == 0.0 {
        return Err(FmapError::InvalidArgument(
            "orientation score: every operator is zero (constant descriptors?) or the map is zero"
                .into(),
        ));
    }
    Ok(num / den)
}
