//! One or more rounds of the paper's 7.4 refinement on a FAUST pair, timed.
//!
//! ```text
//! cargo run --release -p tofu-topo --example bench_refine -- [DATA_DIR] [ROUNDS] [SRC] [DST]
//! ```
//!
//! `DATA_DIR` defaults to `/work/shared/data/faust`, `ROUNDS` to 5, the pair to `tr_reg_000`
//! (shape 1) and `tr_reg_001` (shape 2). The initial map is the descriptor solve of the fmaps crate
//! (WKS + wave kernel map of vertex 4661 from 50 eigenpairs, k = 50, constant column fixed). Prints
//! one JSON object per round (`topo` then `proj`, same regions) and a summary with the time of one
//! dense brute-force-floor nearest-neighbour search (6890 x 6890 x 50) for comparison. Says so and
//! exits 0 when the data is absent.

use std::path::PathBuf;
use std::time::Instant;
use tofu_fmaps::convert::{fmap_12_from_p2p_21, p2p_21_from_fmap_12};
use tofu_fmaps::descriptors::{matching_descriptors, DescriptorOptions};
use tofu_fmaps::eval::{geodesic_errors, mean};
use tofu_fmaps::nearest::nearest_rows;
use tofu_fmaps::solve::{fmap_12_from_descriptors, Descriptors, SolveOptions};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions};
use tofu_geometry::geodesic::HeatGeodesics;
use tofu_geometry::io::read_mesh;
use tofu_persistence::Graph;
use tofu_topo::refine::{refine_74, RefineOptions, RefinePair, Refinement, PAPER_74_REGIONS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(
        args.get(1)
            .map_or("/work/shared/data/faust", |s| s.as_str()),
    );
    let rounds: usize = args.get(2).map_or(Ok(5), |s| s.parse())?;
    let src = args.get(3).map_or("tr_reg_000", |s| s.as_str());
    let dst = args.get(4).map_or("tr_reg_001", |s| s.as_str());
    let p1 = dir.join(format!("{src}.ply"));
    let p2 = dir.join(format!("{dst}.ply"));
    if !p1.exists() || !p2.exists() {
        println!(
            "{{\"skipped\": \"data absent: {} or {}\"}}",
            p1.display(),
            p2.display()
        );
        return Ok(());
    }
    let k = 50;
    let t = Instant::now();
    let m1 = read_mesh(&p1)?;
    let m2 = read_mesh(&p2)?;
    let b1 = laplace_beltrami_basis(&m1, k, &EigenOptions::default())?;
    let b2 = laplace_beltrami_basis(&m2, k, &EigenOptions::default())?;
    let g1 = Graph::from_edges(m1.n_vertices(), &m1.edges())?;
    let g2 = Graph::from_edges(m2.n_vertices(), &m2.edges())?;
    let h1 = HeatGeodesics::new(&m1)?;
    let h2 = HeatGeodesics::new(&m2)?;
    let dopt = DescriptorOptions {
        k,
        ..DescriptorOptions::default()
    };
    let desc = Descriptors {
        d1: matching_descriptors(&b1, &[4661], &dopt)?,
        d2: matching_descriptors(&b2, &[4661], &dopt)?,
    };
    let sopt = SolveOptions {
        k1: k,
        k2: k,
        ..SolveOptions::default()
    };
    let c0 = fmap_12_from_descriptors(&b1, &b2, &desc, &sopt)?;
    let setup = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let pair = RefinePair::new(&b1, &g1, &h1, &b2, &g2, &h2, k, k)?;
    let pair_seconds = t.elapsed().as_secs_f64();
    // FAUST registrations share their vertex order: the ground truth is the identity.
    let gt: Vec<usize> = (0..m2.n_vertices()).collect();
    let err = |p2p: &[usize]| -> Result<f64, Box<dyn std::error::Error>> {
        Ok(mean(&geodesic_errors(&h1, m1.area(), p2p, &gt)?))
    };
    let options = RefineOptions::default();
    let mut results: Vec<(&str, Refinement)> = Vec::new();
    for (name, opts) in [
        ("topo", options.clone()),
        ("proj", options.projection_only()),
    ] {
        let t = Instant::now();
        let r = refine_74(&pair, c0.as_ref(), rounds, PAPER_74_REGIONS, &opts)?;
        let total = t.elapsed().as_secs_f64();
        for l in &r.rounds {
            println!(
                "{{\"method\": \"{name}\", \"round\": {}, \"energy_before\": {:.6e}, \"energy_after\": {:.6e}, \
                 \"energy_after_projection\": {:.6e}, \"iterations\": {}, \"evaluations\": {}, \
                 \"moved_fraction\": {:.4}, \"seconds_regions\": {:.4}, \"seconds_energy\": {:.4}, \
                 \"seconds_optimizer\": {:.4}, \"seconds_conversion\": {:.4}, \"seconds_round\": {:.4}}}",
                l.round,
                l.energy_before,
                l.energy_after,
                l.energy_after_projection,
                l.iterations,
                l.evaluations,
                l.moved_fraction,
                l.seconds_regions,
                l.seconds_energy,
                l.seconds_optimizer,
                l.seconds_conversion,
                l.seconds_regions + l.seconds_energy + l.seconds_optimizer + l.seconds_conversion
            );
        }
        println!(
            "{{\"method\": \"{name}\", \"rounds\": {rounds}, \"seconds_total\": {total:.4}, \
             \"seconds_per_round\": {:.4}}}",
            total / rounds.max(1) as f64
        );
        results.push((name, r));
    }
    // Reference timings: the fmaps crate's conversion and the dense (brute-force floor) search.
    let t = Instant::now();
    let p_init = p2p_21_from_fmap_12(c0.as_ref(), &b1, &b2)?;
    let fmaps_conv = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let _ = fmap_12_from_p2p_21(&p_init, &b1, &b2, k, k)?;
    let fmaps_back = t.elapsed().as_secs_f64();
    let mut emb = faer::Mat::zeros(m1.n_vertices(), k);
    faer::linalg::matmul::matmul(
        emb.as_mut(),
        faer::Accum::Replace,
        b1.vectors.as_ref().subcols(0, k),
        c0.transpose(),
        1.0,
        faer::Par::Seq,
    );
    let t = Instant::now();
    let _ = nearest_rows(emb.as_ref(), b2.vectors.as_ref().subcols(0, k))?;
    let dense = t.elapsed().as_secs_f64();
    let e_init = err(&p_init)?;
    let mut errs = String::new();
    for (name, r) in &results {
        errs.push_str(&format!(", \"error_{name}\": {:.5}", err(&r.p2p_21)?));
    }
    println!(
        "{{\"summary\": true, \"n1\": {}, \"n2\": {}, \"k\": {k}, \"threads\": {}, \"setup_seconds\": {setup:.3}, \
         \"pair_seconds\": {pair_seconds:.4}, \"fmaps_p2p_from_fmap_seconds\": {fmaps_conv:.4}, \
         \"fmaps_fmap_from_p2p_seconds\": {fmaps_back:.4}, \"dense_nearest_seconds\": {dense:.4}, \
         \"error_init\": {e_init:.5}{errs}}}",
        m1.n_vertices(),
        m2.n_vertices(),
        rayon::current_num_threads()
    );
    Ok(())
}
