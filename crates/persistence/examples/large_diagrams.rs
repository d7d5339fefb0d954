//! The two large diagrams of the distance benchmark (`bench/distance.py --large`).
//!
//! Usage: `large_diagrams OUT_DIR [SUBDIVISIONS] [KIND]` (default 8: 655,362 vertices; KIND
//! `uniform` (default) or `normal`). Builds the edge graph of the unit icosphere with the
//! construction of `tofu_geometry::shapes::icosphere` (same vertex order: the icosahedron's 12
//! vertices, then the edge midpoints in the order the subdivision creates them), draws two random
//! vertex functions with fixed seeds — i.i.d. uniform in `[0, 1)`, or i.i.d. standard normal
//! (Box-Muller), from ChaCha8 with seed 1 for `a` and seed 2 for `b` — and writes their
//! 0-dimensional super-level diagrams (tofu's default, as
//! `tofu persistence` computes them) as `a.csv`/`b.csv` (the CSV `tofu persistence -o` writes)
//! and `a.npy`/`b.npy` (n x 2 float64 `[birth, death]`, for `bench_distance`). Prints one JSON
//! line with the sizes.

use npyz::WriterBuilder;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::error::Error;
use std::fmt::Write as _;
use std::path::Path;
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::{Diagram, Graph};

/// Edges of the icosphere with `s` subdivisions, and its vertex count (`10 * 4^s + 2`).
fn icosphere_edges(s: usize) -> (usize, Vec<[usize; 2]>) {
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut nv = 12;
    for _ in 0..s {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::with_capacity(f.len() * 3 / 2);
        let mut next = Vec::with_capacity(f.len() * 4);
        let mut midpoint = |a: usize, b: usize| -> usize {
            let key = if a < b { (a, b) } else { (b, a) };
            *mid.entry(key).or_insert_with(|| {
                nv += 1;
                nv - 1
            })
        };
        for &[a, b, c] in &f {
            let ab = midpoint(a, b);
            let bc = midpoint(b, c);
            let ca = midpoint(c, a);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    let mut edges: Vec<[usize; 2]> = f
        .iter()
        .flat_map(|&[a, b, c]| [[a, b], [b, c], [c, a]])
        .map(|[x, y]| if x < y { [x, y] } else { [y, x] })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    (nv, edges)
}

fn write_outputs(dir: &Path, name: &str, d: &Diagram) -> Result<(), Box<dyn Error>> {
    let mut s = String::from("birth,death,birth_vertex,death_vertex\n");
    for p in &d.points {
        writeln!(
            s,
            "{},{},{},{}",
            p.birth, p.death, p.birth_vertex, p.death_vertex
        )?;
    }
    std::fs::write(dir.join(format!("{name}.csv")), s)?;
    let flat: Vec<f64> = d.points.iter().flat_map(|p| [p.birth, p.death]).collect();
    let mut out = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[d.points.len() as u64, 2])
        .writer(std::io::BufWriter::new(std::fs::File::create(
            dir.join(format!("{name}.npy")),
        )?))
        .begin_nd()?;
    out.extend(flat)?;
    out.finish()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = Path::new(
        args.get(1)
            .ok_or("usage: large_diagrams OUT_DIR [SUBDIVISIONS]")?,
    );
    let s: usize = match args.get(2) {
        Some(x) => x.parse()?,
        None => 8,
    };
    let normal = match args.get(3).map(String::as_str) {
        None | Some("uniform") => false,
        Some("normal") => true,
        Some(k) => return Err(format!("KIND must be 'uniform' or 'normal', not '{k}'").into()),
    };
    std::fs::create_dir_all(dir)?;
    let (nv, edges) = icosphere_edges(s);
    let graph = Graph::from_edges(nv, &edges)?;
    let function = |seed: u64| -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..nv)
            .map(|_| {
                if normal {
                    // Box-Muller: u1 in (0, 1], u2 in [0, 1).
                    let u1 = 1.0 - rng.random::<f64>();
                    let u2 = rng.random::<f64>();
                    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
                } else {
                    rng.random::<f64>()
                }
            })
            .collect()
    };
    let (fa, fb) = (function(1), function(2));
    let opts = PersistenceOptions::default();
    let da = persistence(&graph, &fa, opts)?;
    let db = persistence(&graph, &fb, opts)?;
    write_outputs(dir, "a", &da)?;
    write_outputs(dir, "b", &db)?;
    println!(
        "{{\"vertices\": {nv}, \"edges\": {}, \"n_a\": {}, \"n_b\": {}}}",
        edges.len(),
        da.len(),
        db.len()
    );
    Ok(())
}
