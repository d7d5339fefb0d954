//! The paper's section 7.3: a strongly perturbed left-right symmetric map refined with E_persist on
//! 80 x 80 functional maps with n = 5, 15, ..., 45 regions, beside the same rounds without the energy
//! (`proj`), from the same start and with the same regions.
//!
//! ```text
//! cargo run --release -p tofu-topo --example paper_73 -- [faust|body] [ITERATIONS] [SEEDS] [PATCHES]
//! ```
//!
//! * `faust` (default): `tr_reg_000` (shape 1) and `tr_reg_001` (shape 2) of `$TOFU_DATA/faust`
//!   (default `../shared/data/faust`). The template's left-right symmetry comes from
//!   `$TOFU_DATA/faust_5k/corres`: sample `k` is template vertex `sampleID[k]`, its mirror on the
//!   remeshed `tr_reg_000` is `tr_reg_000.sym.vts[k]`, which is sample `j` with
//!   `tr_reg_000.vts[j]` equal to it, i.e. template vertex `sampleID[j]`; template vertices without
//!   a sample take the mirror of their nearest sampled vertex (Euclidean, on `tr_reg_000`).
//! * `body`: the built-in mannequin pair (`tofu_geometry::body`, rest -> walking, shuffled), whose
//!   mirror map is exact.
//!
//! The symmetric map is `sym_gt[y] = sym1[gt[y]]` (a continuous map, left sent to right). The start
//! is that map with patches perturbed (the paper: "a strong perturbation of the symmetric
//! correspondence"): `mirrored` — 8 of 30 geodesic Voronoi cells of shape 2 flipped back to the
//! direct map — and `shuffled` — 8 cells sent onto the images of other cells (`PATCHES`, default 8,
//! sets how many of the 30 cells are perturbed). Errors are mean
//! geodesic distances over sqrt(area) at every vertex, against the symmetric map (the map that was
//! perturbed, as in the paper) and against the direct ground truth. `ITERATIONS` (default 30) is the
//! L-BFGS cap per round (the paper does not say); `SEEDS` (default 3) region seeds are run.
//! Prints a table; exits 0 saying so when the data is absent.

use std::path::PathBuf;
use tofu_fmaps::convert::{fmap_12_from_p2p_21, p2p_21_from_fmap_12};
use tofu_fmaps::eval::{geodesic_errors, mean};
use tofu_geometry::body::{body_pair, BodyPairOptions};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions};
use tofu_geometry::geodesic::HeatGeodesics;
use tofu_geometry::io::read_mesh;
use tofu_geometry::TriMesh;
use tofu_persistence::Graph;
use tofu_topo::patches::{perturbed_p2p_21, PatchKind, PatchOptions, PatchShape};
use tofu_topo::refine::{refine_73, RefineOptions, RefinePair, PAPER_73_REGIONS};

#[path = "support/faust.rs"]
mod faust;
use faust::{faust_symmetry, Res};

const K: usize = 80;

struct Pair {
    m1: TriMesh,
    m2: TriMesh,
    gt: Vec<usize>,
    sym1: Vec<usize>,
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map_or("faust", String::as_str);
    let iterations: usize = args.get(1).map_or(Ok(30), |s| s.parse())?;
    let seeds: u64 = args.get(2).map_or(Ok(3), |s| s.parse())?;
    let patches: usize = args.get(3).map_or(Ok(8), |s| s.parse())?;
    let data =
        PathBuf::from(std::env::var("TOFU_DATA").unwrap_or_else(|_| "../shared/data".into()));
    let pair = match which {
        "faust" => {
            let p1 = data.join("faust").join("tr_reg_000.ply");
            let p2 = data.join("faust").join("tr_reg_001.ply");
            if !p1.exists() || !p2.exists() || !data.join("faust_5k").exists() {
                println!(
                    "FAUST data absent under {} (set TOFU_DATA); nothing to run",
                    data.display()
                );
                return Ok(());
            }
            let m1 = read_mesh(&p1)?;
            let m2 = read_mesh(&p2)?;
            let sym1 = faust_symmetry(&data, &m1)?;
            let gt = (0..m2.n_vertices()).collect();
            Pair { m1, m2, gt, sym1 }
        }
        "body" => {
            let b = body_pair(&BodyPairOptions::default())?;
            Pair {
                m1: b.shape1,
                m2: b.shape2,
                gt: b.gt_21,
                sym1: b.sym1,
            }
        }
        other => return Err(format!("unknown pair '{other}' (faust or body)").into()),
    };
    let invol = (0..pair.sym1.len())
        .filter(|&v| pair.sym1[pair.sym1[v]] == v)
        .count() as f64
        / pair.sym1.len() as f64;
    let b1 = laplace_beltrami_basis(&pair.m1, K, &EigenOptions::default())?;
    let b2 = laplace_beltrami_basis(&pair.m2, K, &EigenOptions::default())?;
    let g1 = Graph::from_edges(pair.m1.n_vertices(), &pair.m1.edges())?;
    let g2 = Graph::from_edges(pair.m2.n_vertices(), &pair.m2.edges())?;
    let h1 = HeatGeodesics::new(&pair.m1)?;
    let h2 = HeatGeodesics::new(&pair.m2)?;
    let rp = RefinePair::new(&b1, &g1, &h1, &b2, &g2, &h2, K, K)?;
    let area1 = pair.m1.area();
    let sym_gt: Vec<usize> = pair.gt.iter().map(|&x| pair.sym1[x]).collect();
    let err = |p2p: &[usize], truth: &[usize]| -> Res<f64> {
        Ok(mean(&geodesic_errors(&h1, area1, p2p, truth)?))
    };
    println!(
        "pair {which}: {} and {} vertices, k = {K}, regions {:?}, {iterations} L-BFGS iterations a \
         round, {patches} of 30 cells perturbed; sym1 an involution on {:.1}% of the vertices; the clean symmetric map scores {:.4} \
         against the direct ground truth",
        pair.m1.n_vertices(),
        pair.m2.n_vertices(),
        PAPER_73_REGIONS,
        100.0 * invol,
        err(&sym_gt, &pair.gt)?
    );
    println!(
        "{:<10}{:>6}{:>11}{:>11}{:>11}{:>11}{:>11}{:>11}",
        "start", "seed", "init/sym", "proj/sym", "topo/sym", "init/gt", "proj/gt", "topo/gt"
    );
    for kind in [PatchKind::Mirrored, PatchKind::Shuffled] {
        let mut sums = [0.0f64; 6];
        for seed in 0..seeds {
            // Mirrored patches of the symmetric map: sym1 o sym_gt = the direct map on the cells.
            let start = perturbed_p2p_21(
                &sym_gt,
                &pair.sym1,
                &h2,
                &PatchOptions {
                    patches,
                    kind,
                    shape: PatchShape::Voronoi { cells: 30 },
                    seed: 100 + seed,
                },
            )?;
            let c0 = fmap_12_from_p2p_21(&start.p2p_21, &b1, &b2, K, K)?;
            let init = p2p_21_from_fmap_12(c0.as_ref(), &b1, &b2)?;
            let topo_opts = RefineOptions {
                iterations,
                seed,
                ..RefineOptions::default()
            };
            let topo = refine_73(&rp, c0.as_ref(), &PAPER_73_REGIONS, &topo_opts)?;
            let proj = refine_73(
                &rp,
                c0.as_ref(),
                &PAPER_73_REGIONS,
                &topo_opts.projection_only(),
            )?;
            let row = [
                err(&init, &sym_gt)?,
                err(&proj.p2p_21, &sym_gt)?,
                err(&topo.p2p_21, &sym_gt)?,
                err(&init, &pair.gt)?,
                err(&proj.p2p_21, &pair.gt)?,
                err(&topo.p2p_21, &pair.gt)?,
            ];
            for (s, r) in sums.iter_mut().zip(row) {
                *s += r;
            }
            println!(
                "{:<10}{:>6}{}",
                format!("{kind:?}").to_lowercase(),
                seed,
                row.iter().map(|v| format!("{v:>11.4}")).collect::<String>()
            );
        }
        println!(
            "{:<10}{:>6}{}",
            format!("{kind:?}").to_lowercase(),
            "mean",
            sums.iter()
                .map(|v| format!("{:>11.4}", v / seeds as f64))
                .collect::<String>()
        );
    }
    Ok(())
}
