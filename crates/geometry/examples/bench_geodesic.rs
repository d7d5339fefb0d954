//! Benchmark of the heat-method geodesics (driven by `bench/geodesic.py`).
//!
//! `cargo run --release -p tofu-geometry --example bench_geodesic -- MESH OUT_DIR N_COMPARE REPS`
//!
//! Reads MESH with `tofu_geometry::io::read_mesh`, then times (wall clock, median of REPS runs):
//! * `factor`: `HeatGeodesics::new` (assembly of W and A, both Cholesky factorisations);
//! * `one_source`: `distance_from(s)` for the first N_COMPARE sources `s = i * n / N_COMPARE`,
//!   the median over sources and repetitions;
//! * `all_vertices`: `distances_between` of the pairs `(x, (x * 7919 + 13) % n)` for every vertex
//!   `x`, i.e. the all-vertex evaluation of a map with n distinct sources, in parallel (rayon's
//!   default thread count);
//! * `all_vertices_1thread`: the same on a one-thread pool.
//!
//! Writes `OUT_DIR/vertices.f64` (`n x 3`, little-endian) and `OUT_DIR/distances.f64`
//! (`N_COMPARE x n`: the fields of the compared sources) so the script can check vertex order and
//! compare distances; prints one JSON object on stdout.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tofu_geometry::geodesic::HeatGeodesics;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn write_f64(path: &Path, values: impl Iterator<Item = f64>) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    for x in values {
        out.write_all(&x.to_le_bytes())?;
    }
    out.flush()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        return Err("usage: bench_geodesic MESH OUT_DIR N_COMPARE REPS".into());
    }
    let mesh = tofu_geometry::io::read_mesh(Path::new(&args[1]))?;
    let out_dir = PathBuf::from(&args[2]);
    let n_compare: usize = args[3].parse()?;
    let reps: usize = args[4].parse()?;
    let n = mesh.n_vertices();

    let mut factor = Vec::new();
    let mut geo = HeatGeodesics::new(&mesh)?;
    for _ in 0..reps {
        let t = Instant::now();
        geo = HeatGeodesics::new(&mesh)?;
        factor.push(t.elapsed().as_secs_f64());
    }

    let sources: Vec<usize> = (0..n_compare).map(|i| i * n / n_compare).collect();
    let mut one = Vec::new();
    let mut fields = Vec::new();
    for r in 0..reps {
        for &s in &sources {
            let t = Instant::now();
            let d = geo.distance_from(s)?;
            one.push(t.elapsed().as_secs_f64());
            if r == 0 {
                fields.push(d);
            }
        }
    }

    let pairs: Vec<(usize, usize)> = (0..n).map(|x| (x, (x * 7919 + 13) % n)).collect();
    let mut all = Vec::new();
    let mut checksum = 0.0;
    for _ in 0..reps.min(3) {
        let t = Instant::now();
        let d = geo.distances_between(&pairs)?;
        all.push(t.elapsed().as_secs_f64());
        checksum = d.iter().sum::<f64>();
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let t = Instant::now();
    let single = pool.install(|| geo.distances_between(&pairs))?;
    let all_1 = t.elapsed().as_secs_f64();
    let checksum_1: f64 = single.iter().sum();

    write_f64(
        &out_dir.join("vertices.f64"),
        mesh.vertices().iter().flat_map(|p| p.iter().copied()),
    )?;
    write_f64(
        &out_dir.join("distances.f64"),
        fields.iter().flat_map(|f| f.iter().copied()),
    )?;
    println!(
        "{}",
        serde_json::json!({
            "n_vertices": n,
            "n_faces": mesh.n_faces(),
            "threads": rayon::current_num_threads(),
            "sources": sources,
            "factor_s": median(factor),
            "one_source_s": median(one),
            "all_vertices_s": median(all),
            "all_vertices_1thread_s": all_1,
            "all_vertices_pairs": pairs.len(),
            "checksum_parallel": checksum,
            "checksum_1thread": checksum_1,
        })
    );
    Ok(())
}
