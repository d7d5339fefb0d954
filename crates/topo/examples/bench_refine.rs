//! One or more rounds of the paper's 7.4 refinement on a FAUST pair, timed.
//!
//! ```text
//! cargo run --release -p tofu-topo --example bench_refine -- [DATA_DIR] [ROUNDS] [SRC] [DST]
//! ```
//!
//! or, over the first `N` pairs of `DATA_DIR/pairs_100.txt`, mean errors of `init` and the listed
//! variants (comma-separated; each a `+`-joined list of modifiers of the 7.4 defaults: `topo`,
//! `proj`, `both`, `target`, `cont`, `w2`, `farthest`, `adjoint`, `data:W`, `prox:W`, `lap:W`,
//! `it:N`, `cw:W` (continuity weight), `guard[:TOL]`, e.g. `proj,topo,both+prox:1`):
//!
//! ```text
//! cargo run --release -p tofu-topo --example bench_refine -- --pairs N [VARIANTS] [ROUNDS] [SEED]
//! ```
//!
//! (the data directory of `--pairs` is `$TOFU_DATA/faust`, `TOFU_DATA` defaulting to `../shared/data`).
//! `DATA_DIR` defaults to `$TOFU_DATA/faust`, `ROUNDS` to 5, the pair to `tr_reg_000`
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
use tofu_topo::continuity::MapEnergy;
use tofu_topo::refine::{
    refine_74, Carrier, Conversion, DataTerm, Guard, RefineOptions, RefinePair, Refinement,
    SeedSampling, PAPER_74_REGIONS,
};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

struct Prepared {
    m1: tofu_geometry::TriMesh,
    b1: tofu_geometry::eigen::Eigenbasis,
    b2: tofu_geometry::eigen::Eigenbasis,
    g1: Graph,
    g2: Graph,
    h1: HeatGeodesics,
    h2: HeatGeodesics,
    desc: Descriptors,
    c0: faer::Mat<f64>,
}

fn prepare(p1: &std::path::Path, p2: &std::path::Path, k: usize) -> Res<Prepared> {
    let m1 = read_mesh(p1)?;
    let m2 = read_mesh(p2)?;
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
    Ok(Prepared {
        m1,
        b1,
        b2,
        g1,
        g2,
        h1,
        h2,
        desc,
        c0,
    })
}

/// Options of a variant name: modifiers joined by `+` applied to the 7.4 defaults, e.g.
/// `both+data:1+it:40` (`topo`, `proj`, `both`, `target`, `cont`, `w2`, `farthest`, `adjoint`,
/// `data:W`, `prox:W`, `lap:W`, `it:N`, `cw:W`, `guard[:TOL]`).
fn variant(name: &str, p: &Prepared, k: usize, seed: u64) -> Res<RefineOptions> {
    let mut o = RefineOptions {
        seed,
        ..RefineOptions::default()
    };
    for m in name.split('+') {
        let arg = m.split_once(':').map(|(_, v)| v);
        match m.split(':').next().unwrap_or("") {
            "topo" => {}
            "proj" => o.iterations = 0,
            "both" => o.carrier = Carrier::Both,
            "target" => o.carrier = Carrier::Target,
            "cont" => o.energy = MapEnergy::Cont,
            "w2" => o.energy = MapEnergy::ContW2,
            "farthest" => o.sampling = SeedSampling::Farthest,
            "adjoint" => o.conversion = Conversion::Adjoint,
            "data" => {
                o.data = Some(DataTerm::from_descriptors(
                    arg.ok_or("data:W")?.parse()?,
                    &p.b1,
                    p.desc.d1.as_ref(),
                    k,
                    &p.b2,
                    p.desc.d2.as_ref(),
                    k,
                )?)
            }
            "guard" => {
                o.guard = Some(Guard {
                    descriptors: DataTerm::from_descriptors(
                        1.0,
                        &p.b1,
                        p.desc.d1.as_ref(),
                        k,
                        &p.b2,
                        p.desc.d2.as_ref(),
                        k,
                    )?,
                    tolerance: arg.map_or(Ok(0.0), str::parse)?,
                })
            }
            "prox" => o.proximity = arg.ok_or("prox:W")?.parse()?,
            "lap" => o.laplacian = arg.ok_or("lap:W")?.parse()?,
            "it" => o.iterations = arg.ok_or("it:N")?.parse()?,
            "cw" => o.continuity_weight = arg.ok_or("cw:W")?.parse()?,
            _ => return Err(format!("unknown variant modifier {m}").into()),
        }
    }
    Ok(o)
}

fn pairs_mode(dir: &std::path::Path, args: &[String]) -> Res<()> {
    let n_pairs: usize = args.first().map_or(Ok(5), |s| s.parse())?;
    let variants: Vec<String> = args
        .get(1)
        .map_or("proj,topo", |s| s.as_str())
        .split(',')
        .map(str::to_string)
        .collect();
    let rounds: usize = args.get(2).map_or(Ok(5), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(0), |s| s.parse())?;
    let list = dir.join("pairs_100.txt");
    if !list.exists() {
        println!("{{\"skipped\": \"data absent: {}\"}}", list.display());
        return Ok(());
    }
    let pairs: Vec<(String, String)> = tofu_formats::dataset::read_pairs(&list)?
        .into_iter()
        .map(|p| (p.source, p.target))
        .take(n_pairs)
        .collect();
    let k = 50;
    let mut sums = vec![0.0; variants.len() + 1];
    for (a, b) in &pairs {
        let p = prepare(
            &dir.join(format!("{a}.ply")),
            &dir.join(format!("{b}.ply")),
            k,
        )?;
        let pair = RefinePair::new(&p.b1, &p.g1, &p.h1, &p.b2, &p.g2, &p.h2, k, k)?;
        let gt: Vec<usize> = (0..p.b2.n()).collect();
        let err = |p2p: &[usize]| -> Res<f64> {
            Ok(mean(&geodesic_errors(&p.h1, p.m1.area(), p2p, &gt)?))
        };
        let mut line = format!("{{\"pair\": \"{a} {b}\"");
        let mut init = None;
        for (i, v) in variants.iter().enumerate() {
            let opts = variant(v, &p, k, seed)?;
            let t = Instant::now();
            let r = refine_74(&pair, p.c0.as_ref(), rounds, PAPER_74_REGIONS, &opts)?;
            let secs = t.elapsed().as_secs_f64();
            if init.is_none() {
                init = Some(err(&r.initial_p2p_21)?);
            }
            let e = err(&r.p2p_21)?;
            sums[i + 1] += e / pairs.len() as f64;
            let moved: f64 =
                r.rounds.iter().map(|l| l.moved_fraction).sum::<f64>() / rounds.max(1) as f64;
            let reduction: f64 = r
                .rounds
                .iter()
                .map(|l| 1.0 - l.energy_after / l.energy_before.max(1e-300))
                .sum::<f64>()
                / rounds.max(1) as f64;
            line.push_str(&format!(
                ", \"{v}\": {e:.5}, \"{v}_seconds\": {secs:.3}, \"{v}_moved\": {moved:.3}, \"{v}_energy_reduction\": {reduction:.3}, \"{v}_energy0\": {:.4e}",
                r.rounds.first().map_or(f64::NAN, |l| l.energy_before)
            ));
            let fallbacks = r.rounds.iter().filter(|l| l.fell_back).count();
            line.push_str(&format!(", \"{v}_fallbacks\": {fallbacks}"));
        }
        let init = init.unwrap_or(f64::NAN);
        sums[0] += init / pairs.len() as f64;
        println!("{line}, \"init\": {init:.5}}}");
    }
    let mut summary = format!(
        "{{\"summary\": true, \"pairs\": {}, \"rounds\": {rounds}, \"seed\": {seed}, \"init\": {:.5}",
        pairs.len(),
        sums[0]
    );
    for (i, v) in variants.iter().enumerate() {
        summary.push_str(&format!(", \"{v}\": {:.5}", sums[i + 1]));
    }
    println!("{summary}}}");
    Ok(())
}

/// `$TOFU_DATA/faust`, `TOFU_DATA` defaulting to `../shared/data`.
fn faust_dir() -> String {
    let data = std::env::var("TOFU_DATA").unwrap_or_else(|_| "../shared/data".into());
    format!("{data}/faust")
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--pairs") {
        let dir = faust_dir();
        return pairs_mode(std::path::Path::new(&dir), &args[2..]);
    }
    let dir = PathBuf::from(args.get(1).map_or(faust_dir(), |s| s.to_string()));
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
    let prep = prepare(&p1, &p2, k)?;
    let Prepared {
        m1,
        b1,
        b2,
        g1,
        g2,
        h1,
        h2,
        c0,
        ..
    } = &prep;
    let setup = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let pair = RefinePair::new(b1, g1, h1, b2, g2, h2, k, k)?;
    let pair_seconds = t.elapsed().as_secs_f64();
    // FAUST registrations share their vertex order: the ground truth is the identity.
    let gt: Vec<usize> = (0..b2.n()).collect();
    let err = |p2p: &[usize]| -> Result<f64, Box<dyn std::error::Error>> {
        Ok(mean(&geodesic_errors(h1, m1.area(), p2p, &gt)?))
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
                 \"energy_after_projection\": {:.6e}, \"norm_before\": {:.4}, \"norm_after\": {:.4}, \"change\": {:.4}, \"iterations\": {}, \"evaluations\": {}, \
                 \"fell_back\": {}, \"moved_fraction\": {:.4}, \"seconds_regions\": {:.4}, \"seconds_energy\": {:.4}, \
                 \"seconds_optimizer\": {:.4}, \"seconds_conversion\": {:.4}, \"seconds_round\": {:.4}}}",
                l.round,
                l.energy_before,
                l.energy_after,
                l.energy_after_projection,
                l.norm_before,
                l.norm_after,
                l.change,
                l.iterations,
                l.evaluations,
                l.fell_back,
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
    let p_init = p2p_21_from_fmap_12(c0.as_ref(), b1, b2)?;
    let fmaps_conv = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let _ = fmap_12_from_p2p_21(&p_init, b1, b2, k, k)?;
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
        b2.n(),
        rayon::current_num_threads()
    );
    Ok(())
}
