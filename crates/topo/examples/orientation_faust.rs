//! Does the orientation score ([`tofu_fmaps::orientation`]) tell FAUST's ground-truth maps from
//! their left-right mirror images? For the first pairs of `pairs_100.txt`: the ground truth
//! (FAUST's registrations share their vertices: the identity) and its mirror image through the
//! template's symmetry (as `paper_73`), both also through a 50 x 50 functional map and back, and the
//! ground truth with local jitter, scored at `k = 50` with the operators of the bench's matching
//! descriptors (20 WKS + 20 wave-kernel-map columns of template vertex 4661 from 128 eigenpairs),
//! raw or first projected on the `k` basis functions (smoothed). With `MAP=FILE` (a `p2p_21` as
//! `tofu match TARGET SOURCE` writes it) that map is scored too, with how many of its vertices lie
//! within 0.1 sqrt(area) of the ground truth and of the mirror image.
//!
//! Measured (first 3 pairs, raw descriptors, `k = 50`): ground truth +0.69 to +0.79, mirror image
//! -0.39 to -0.44. But the maps that fail on FAUST are mostly *partial* swaps that keep the global
//! orientation: ZoomOut's map of 016 -> 051 (error 0.33) scores +0.68, with 4597 of its 6890
//! vertices near the ground truth and 4058 near the mirror image (the torso is near both).
//!
//! Run: `cargo run --release -p tofu-topo --example orientation_faust -- [DATA] [N] [PAIRS]`
//! (DATA defaults to `../shared/data`, N to 5 pairs of PAIRS, `DATA/faust/pairs_100.txt`).

#[path = "support/faust.rs"]
mod faust;

use faer::Mat;
use faust::{faust_symmetry, Res};
use tofu_fmaps::convert::fmap_12_from_p2p_21;
use tofu_fmaps::descriptors::{matching_descriptors, DescriptorOptions};
use tofu_fmaps::orientation::{orientation_operators, orientation_score};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::io::read_mesh;

/// `Phi_k Phi_k^T A D`: the descriptors projected on the first `k` basis functions.
fn smoothed(b: &Eigenbasis, d: &Mat<f64>, k: usize) -> Mat<f64> {
    let phi = b.vectors.as_ref().subcols(0, k);
    let weighted = Mat::from_fn(d.nrows(), d.ncols(), |i, j| b.mass[i] * d[(i, j)]);
    let coef = phi.transpose() * &weighted;
    phi * &coef
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let data = std::path::PathBuf::from(args.get(1).map_or("../shared/data", String::as_str));
    let n_pairs: usize = args.get(2).map_or(Ok(5), |s| s.parse())?;
    let faust = data.join("faust");
    if !faust.exists() {
        println!("{} is absent: nothing to do", faust.display());
        return Ok(());
    }
    let pairs_file = args
        .get(3)
        .map_or(faust.join("pairs_100.txt"), std::path::PathBuf::from);
    let pairs: Vec<(String, String)> = std::fs::read_to_string(pairs_file)?
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .take(n_pairs)
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w[0].to_string(), w[1].to_string())
        })
        .collect();
    let template = read_mesh(&faust.join("tr_reg_000.ply"))?;
    let sym = faust_symmetry(&data, &template)?;
    let options = DescriptorOptions::default();
    println!("pair  k  descriptors  ground-truth  mirror  (projected through 50 x 50: ground truth, mirror)  jitter");
    for (source, target) in pairs {
        // Shape 1 is the target, shape 2 the source (the bench's convention).
        let m1 = read_mesh(&faust.join(format!("{target}.ply")))?;
        let m2 = read_mesh(&faust.join(format!("{source}.ply")))?;
        let eo = EigenOptions::default();
        let (b1, b2) = (
            laplace_beltrami_basis(&m1, 128, &eo)?,
            laplace_beltrami_basis(&m2, 128, &eo)?,
        );
        let d1 = matching_descriptors(&b1, &[4661], &options)?;
        let d2 = matching_descriptors(&b2, &[4661], &options)?;
        let gt: Vec<usize> = (0..m2.n_vertices()).collect();
        let mirror: Vec<usize> = gt.iter().map(|&x| sym[x]).collect();
        // The ground truth through a 50 x 50 functional map and back (a smooth, slightly wrong map).
        let c50 = fmap_12_from_p2p_21(&gt, &b1, &b2, 50, 50)?;
        let projected = tofu_fmaps::convert::p2p_21_from_fmap_12(c50.as_ref(), &b1, &b2)?;
        let c50m = fmap_12_from_p2p_21(&mirror, &b1, &b2, 50, 50)?;
        let projected_m = tofu_fmaps::convert::p2p_21_from_fmap_12(c50m.as_ref(), &b1, &b2)?;
        // Every vertex sent to a neighbour's image (local jitter).
        let edges = m2.edges();
        let mut jitter = gt.clone();
        for (i, e) in edges.iter().enumerate() {
            if i % 3 == 0 {
                jitter[e[0]] = gt[e[1]];
            }
        }
        for k in [50] {
            for (name, e1, e2) in [
                ("raw", d1.clone(), d2.clone()),
                ("smoothed", smoothed(&b1, &d1, k), smoothed(&b2, &d2, k)),
                (
                    "wks-smoothed",
                    smoothed(&b1, &d1, k).subcols(0, 20).to_owned(),
                    smoothed(&b2, &d2, k).subcols(0, 20).to_owned(),
                ),
            ] {
                let o1 = orientation_operators(&m1, &b1, k, e1.as_ref())?;
                let o2 = orientation_operators(&m2, &b2, k, e2.as_ref())?;
                let score = |p: &[usize]| -> Res<f64> {
                    let c = fmap_12_from_p2p_21(p, &b1, &b2, k, k)?;
                    Ok(orientation_score(c.as_ref(), &o1, &o2)?)
                };
                if let Ok(path) = std::env::var("MAP") {
                    let m: Vec<usize> = std::fs::read_to_string(path)?
                        .split_whitespace()
                        .map(|t| t.parse())
                        .collect::<Result<_, _>>()?;
                    let wrong = m.iter().zip(&gt).filter(|(a, b)| a != b).count();
                    let mirrored = m.iter().zip(&mirror).filter(|(a, b)| a == b).count();
                    let p = m1.vertices();
                    let lim = 0.1 * m1.area().sqrt();
                    let near = |a: &[usize]| {
                        m.iter()
                            .zip(a)
                            .filter(|(&x, &y)| {
                                (0..3)
                                    .map(|d| (p[x][d] - p[y][d]).powi(2))
                                    .sum::<f64>()
                                    .sqrt()
                                    < lim
                            })
                            .count()
                    };
                    println!(
                        "MAP {:+.3} ({wrong} not the ground truth, {mirrored} its mirror; near gt {} near mirror {})",
                        score(&m)?,
                        near(&gt),
                        near(&mirror)
                    );
                }
                println!(
                    "{source}->{target} {k:3} {name:12} {:+.3} {:+.3}  projected {:+.3} {:+.3} jitter {:+.3}",
                    score(&gt)?,
                    score(&mirror)?,
                    score(&projected)?,
                    score(&projected_m)?,
                    score(&jitter)?
                );
            }
        }
    }
    Ok(())
}
