//! Build a body pair, check it and write it out.
//!
//! ```text
//! cargo run --release -p tofu-geometry --example body_pair -- [OUT_DIR] [low|medium|high] [--remesh]
//! ```
//!
//! Writes `OUT_DIR/shape1.ply`, `shape2.ply` (with the ground truth `gt_21` as a vertex property of
//! shape 2 and the mirror maps as properties of both), `OUT_DIR/gt_21.txt` (one 0-based index per
//! line), and prints the sizes, the validation reports, the triangle quality and the edge-length
//! distortion between the two poses (without remeshing).

use std::path::PathBuf;
use tofu_geometry::body::{body_pair, BodyPairOptions, Resolution};
use tofu_geometry::io::{write_ply, PlyFormat, VertexAttributes};
use tofu_geometry::validate::validate;
use tofu_geometry::TriMesh;

fn min_angles(m: &TriMesh) -> Vec<f64> {
    let p = m.vertices();
    m.faces()
        .iter()
        .map(|f| {
            let mut best = f64::INFINITY;
            for i in 0..3 {
                let (a, b, c) = (p[f[i]], p[f[(i + 1) % 3]], p[f[(i + 2) % 3]]);
                let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
                let l = (u.iter().map(|x| x * x).sum::<f64>()
                    * v.iter().map(|x| x * x).sum::<f64>())
                .sqrt();
                best = best.min((d / l).clamp(-1.0, 1.0).acos().to_degrees());
            }
            best
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().map(String::as_str).unwrap_or("body_pair_out"));
    let resolution = match args.get(1).map(String::as_str) {
        Some("low") => Resolution::Low,
        Some("high") => Resolution::High,
        _ => Resolution::Medium,
    };
    let remesh = args.iter().any(|a| a == "--remesh");
    let t = std::time::Instant::now();
    let pair = body_pair(&BodyPairOptions {
        resolution,
        remesh,
        ..BodyPairOptions::default()
    })?;
    let elapsed = t.elapsed().as_secs_f64();
    std::fs::create_dir_all(&out)?;
    for (name, m) in [("shape1", &pair.shape1), ("shape2", &pair.shape2)] {
        let r = validate(m);
        let a = min_angles(m);
        let min = a.iter().cloned().fold(f64::INFINITY, f64::min);
        let below = |t: f64| a.iter().filter(|&&x| x < t).count();
        println!(
            "{name}: {} vertices, {} faces; min angle {min:.2} deg, {} faces below 20 deg, {} below 30 deg",
            m.n_vertices(),
            m.n_faces(),
            below(20.0),
            below(30.0)
        );
        println!("  {}", r.to_string().replace('\n', "\n  "));
    }
    if !remesh {
        let (p1, p2) = (pair.shape1.vertices(), pair.shape2.vertices());
        let mut inv = vec![0; pair.gt_21.len()];
        for (i, &j) in pair.gt_21.iter().enumerate() {
            inv[j] = i;
        }
        let mut dist = Vec::new();
        for [a, b] in pair.shape1.edges() {
            let l1 = (0..3)
                .map(|d| (p1[a][d] - p1[b][d]).powi(2))
                .sum::<f64>()
                .sqrt();
            let (c, e) = (inv[a], inv[b]);
            let l2 = (0..3)
                .map(|d| (p2[c][d] - p2[e][d]).powi(2))
                .sum::<f64>()
                .sqrt();
            dist.push((l2 / l1 - 1.0).abs());
        }
        let max = dist.iter().cloned().fold(0.0, f64::max);
        let mean = dist.iter().sum::<f64>() / dist.len() as f64;
        println!("edge-length distortion |l2/l1 - 1|: max {max:.4}, mean {mean:.5}");
    }
    println!("built in {elapsed:.3} s");
    let sym1: Vec<f64> = pair.sym1.iter().map(|&s| s as f64).collect();
    let sym2: Vec<f64> = pair.sym2.iter().map(|&s| s as f64).collect();
    let gt: Vec<f64> = pair.gt_21.iter().map(|&s| s as f64).collect();
    write_ply(
        &out.join("shape1.ply"),
        &pair.shape1,
        &VertexAttributes {
            colors: None,
            scalars: vec![("sym", &sym1)],
        },
        PlyFormat::BinaryLittleEndian,
    )?;
    write_ply(
        &out.join("shape2.ply"),
        &pair.shape2,
        &VertexAttributes {
            colors: None,
            scalars: vec![("sym", &sym2), ("gt_21", &gt)],
        },
        PlyFormat::BinaryLittleEndian,
    )?;
    let text: String = pair.gt_21.iter().map(|g| format!("{g}\n")).collect();
    std::fs::write(out.join("gt_21.txt"), text)?;
    println!("wrote {}", out.display());
    Ok(())
}
