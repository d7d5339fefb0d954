//! One stage of the pipeline on one mesh (or pair), for the scale table of `bench/scale.py`, which
//! runs every stage as its own process (so that the peak memory it reports belongs to one stage)
//! beside the peer tools. Prints one JSON object on stdout with the stage's compute time in
//! seconds (file reading and writing excluded) and what the script needs to check the result.
//!
//! ```text
//! bench_scale basis       MESH DIR K            eigenpairs; writes DIR/{vectors,eigenvalues,mass}.npy
//!                                               and W as COO triplets DIR/W_{rows,cols,vals}.npy
//! bench_scale persistence MESH F.npy            0-dim super-level diagram of F (graph build apart)
//! bench_scale descriptors MESH DIR              pyFM-protocol WKS + wave kernel maps of 5 landmarks
//! bench_scale geodesics   MESH                  heat method: set-up, then one source (vertex 0)
//! bench_scale simplify    MESH DIR F.npy K      topological simplification of F in K eigenfunctions
//! bench_scale zoomout     MESH1 DIR1 MESH2 DIR2 OUT   initial map (5 landmarks), ZoomOut 50 -> 100;
//!                                               writes OUT/{fmap0,p2p}.npy
//! bench_scale topo        MESH1 DIR1 MESH2 DIR2 the paper's topological refinement (default settings)
//! ```
//! Bases are read from the `basis` stage's files and scaled to unit area as the pipeline does.
//! The pair of meshes must have the same connectivity (vertex `i` of one corresponds to vertex `i`
//! of the other), which gives the landmarks and the ground truth.

use std::error::Error;
use std::path::Path;
use std::time::Instant;
use tofu_fmaps::descriptors::matching_descriptors;
use tofu_fmaps::zoomout::{zoomout_refine, ZoomOutOptions};
use tofu_formats::matrix::{npy_bytes, read_matrix, read_vector};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::geodesic::HeatGeodesics;
use tofu_geometry::laplacian::cotangent_stiffness;
use tofu_geometry::TriMesh;
use tofu_persistence::filtration::{PersistenceOptions, PersistenceWorkspace};
use tofu_persistence::Graph;
use tofu_pipeline::{initial_map, Landmarks, Method, PipelineOptions, PreparedShape, Topo};

type Res<T> = Result<T, Box<dyn Error>>;

fn mesh(path: &str) -> Res<TriMesh> {
    Ok(tofu_geometry::io::read_mesh(Path::new(path))?)
}

fn write_npy(path: &Path, data: &[f64], rows: usize, cols: Option<usize>) -> Res<()> {
    Ok(std::fs::write(path, npy_bytes(data, rows, cols))?)
}

/// The basis written by the `basis` stage, scaled to unit area.
fn load_basis(dir: &str) -> Res<Eigenbasis> {
    let d = Path::new(dir);
    let v = read_matrix(&d.join("vectors.npy"))?;
    let eigenvalues = read_vector(&d.join("eigenvalues.npy"), Some(v.cols))?;
    let mass = read_vector(&d.join("mass.npy"), Some(v.rows))?;
    let vectors = faer::Mat::from_fn(v.rows, v.cols, |i, j| v.data[i * v.cols + j]);
    Ok(Eigenbasis {
        eigenvalues,
        vectors,
        mass,
    }
    .unit_area()?)
}

fn prepared(name: &str, mesh: TriMesh, basis: Eigenbasis) -> Res<PreparedShape> {
    let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges())?;
    Ok(PreparedShape {
        name: name.into(),
        mesh,
        graph,
        basis,
        geodesics: None,
        exact: None,
        basis_seconds: 0.0,
    })
}

/// Five landmarks spread over the vertex numbering (the same vertices on both shapes of a pair).
fn landmarks(n: usize) -> Vec<usize> {
    (0..5).map(|i| i * (n / 5) + n / 10).collect()
}

fn basis(a: &[String]) -> Res<String> {
    let m = mesh(&a[0])?;
    let k: usize = a[2].parse()?;
    let dir = Path::new(&a[1]);
    // W for the peer first, freed before the solve, so that the peak is the solver's.
    {
        let w = cotangent_stiffness(&m);
        let (mut r, mut c, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..w.ncols() {
            for (i, x) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter()) {
                r.push(i as f64);
                c.push(j as f64);
                v.push(*x);
            }
        }
        write_npy(&dir.join("W_rows.npy"), &r, r.len(), None)?;
        write_npy(&dir.join("W_cols.npy"), &c, c.len(), None)?;
        write_npy(&dir.join("W_vals.npy"), &v, v.len(), None)?;
    }
    let start = Instant::now();
    let b = laplace_beltrami_basis(&m, k, &EigenOptions::default())?;
    let seconds = start.elapsed().as_secs_f64();
    let (n, k) = (b.n(), b.k());
    let Eigenbasis {
        eigenvalues,
        vectors,
        mass,
    } = b;
    let mut rows = vec![0.0; n * k];
    for j in 0..k {
        for (i, x) in vectors.col(j).iter().enumerate() {
            rows[i * k + j] = *x;
        }
    }
    drop(vectors);
    write_npy(&dir.join("vectors.npy"), &rows, n, Some(k))?;
    write_npy(&dir.join("eigenvalues.npy"), &eigenvalues, k, None)?;
    write_npy(&dir.join("mass.npy"), &mass, n, None)?;
    Ok(format!(
        "{{\"seconds\": {seconds}, \"n\": {n}, \"k\": {k}, \"lambda_max\": {}}}",
        eigenvalues[k - 1]
    ))
}

fn persistence(a: &[String]) -> Res<String> {
    let m = mesh(&a[0])?;
    let f = read_vector(Path::new(&a[1]), Some(m.n_vertices()))?;
    let start = Instant::now();
    let g = Graph::from_edges(m.n_vertices(), &m.edges())?;
    let graph_seconds = start.elapsed().as_secs_f64();
    let mut ws = PersistenceWorkspace::new();
    let mut times = Vec::new();
    let mut points = 0;
    for _ in 0..5 {
        let start = Instant::now();
        let d = ws.compute(&g, &f, PersistenceOptions::default())?;
        times.push(start.elapsed().as_secs_f64());
        points = d.points.len();
    }
    times.sort_by(f64::total_cmp);
    Ok(format!(
        "{{\"seconds\": {}, \"min_seconds\": {}, \"graph_seconds\": {graph_seconds}, \"points\": {points}}}",
        times[2], times[0]
    ))
}

fn descriptors(a: &[String]) -> Res<String> {
    let m = mesh(&a[0])?;
    let b = load_basis(&a[1])?;
    let lm = landmarks(m.n_vertices());
    let options = PipelineOptions::default().descriptors;
    let start = Instant::now();
    let d = matching_descriptors(&b, &lm, &options)?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(format!(
        "{{\"seconds\": {seconds}, \"columns\": {}}}",
        d.ncols()
    ))
}

fn geodesics(a: &[String]) -> Res<String> {
    let m = mesh(&a[0])?;
    let start = Instant::now();
    let h = HeatGeodesics::new(&m)?;
    let setup = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let d = h.distance_from(0)?;
    let query = start.elapsed().as_secs_f64();
    let far = d.iter().cloned().fold(0.0, f64::max);
    Ok(format!(
        "{{\"seconds\": {}, \"setup_seconds\": {setup}, \"query_seconds\": {query}, \"max_distance\": {far}}}",
        setup + query
    ))
}

fn simplify(a: &[String]) -> Res<String> {
    let m = mesh(&a[0])?;
    let b = load_basis(&a[1])?;
    let f = read_vector(Path::new(&a[2]), Some(m.n_vertices()))?;
    let k: usize = a[3].parse()?;
    let g = Graph::from_edges(m.n_vertices(), &m.edges())?;
    let options = tofu_topo::simplify::SimplifyOptions {
        k,
        ..Default::default()
    };
    let start = Instant::now();
    let r = tofu_topo::simplify::simplify(&g, &b, &f, &options, |_| true)?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(format!(
        "{{\"seconds\": {seconds}, \"iterations\": {}, \"evaluations\": {}, \"points_before\": {}, \"points_after\": {}}}",
        r.report.iterations,
        r.report.evaluations,
        r.diagram_before.points.len(),
        r.diagram_after.points.len()
    ))
}

fn pair(a: &[String]) -> Res<(PreparedShape, PreparedShape)> {
    let s1 = prepared("shape1", mesh(&a[0])?, load_basis(&a[1])?)?;
    let s2 = prepared("shape2", mesh(&a[2])?, load_basis(&a[3])?)?;
    Ok((s1, s2))
}

/// Fraction of the vertices of shape 2 mapped to their own index (the ground truth of the pair).
fn exact_fraction(p2p: &[usize]) -> f64 {
    p2p.iter().enumerate().filter(|(i, j)| i == *j).count() as f64 / p2p.len() as f64
}

fn zoomout(a: &[String]) -> Res<String> {
    let (s1, s2) = pair(a)?;
    let out = Path::new(&a[4]);
    let options = PipelineOptions::default();
    let lm = landmarks(s1.mesh.n_vertices());
    let start = Instant::now();
    let init = initial_map(&s1, &s2, Landmarks::Given(&lm, &lm), &options)?;
    let init_seconds = start.elapsed().as_secs_f64();
    let c0 = &init.init_fmap_12;
    let start = Instant::now();
    let z = zoomout_refine(
        c0.as_ref(),
        &s1.basis,
        &s2.basis,
        &ZoomOutOptions::from_to(options.k, options.zoomout_to),
    )?;
    let seconds = start.elapsed().as_secs_f64();
    let c0_rows: Vec<f64> = (0..c0.nrows())
        .flat_map(|i| (0..c0.ncols()).map(move |j| c0[(i, j)]))
        .collect();
    write_npy(
        &out.join("fmap0.npy"),
        &c0_rows,
        c0.nrows(),
        Some(c0.ncols()),
    )?;
    let p2p: Vec<f64> = z.p2p_21.iter().map(|&j| j as f64).collect();
    write_npy(&out.join("p2p.npy"), &p2p, p2p.len(), None)?;
    Ok(format!(
        "{{\"seconds\": {seconds}, \"init_seconds\": {init_seconds}, \"exact_init\": {}, \"exact\": {}}}",
        exact_fraction(&init.init_p2p_21),
        exact_fraction(&z.p2p_21)
    ))
}

fn topo(a: &[String]) -> Res<String> {
    let (s1, s2) = pair(a)?;
    let start = Instant::now();
    let (s1, s2) = (s1.with_geodesics()?, s2.with_geodesics()?);
    let geodesic_seconds = start.elapsed().as_secs_f64();
    let options = PipelineOptions::default();
    let lm = landmarks(s1.mesh.n_vertices());
    let init = initial_map(&s1, &s2, Landmarks::Given(&lm, &lm), &options)?;
    let method = Topo::new("topo".into(), Default::default())?;
    let start = Instant::now();
    let r = method.run(&init)?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(format!(
        "{{\"seconds\": {seconds}, \"geodesic_seconds\": {geodesic_seconds}, \"exact_init\": {}, \"exact\": {}}}",
        exact_fraction(&init.init_p2p_21),
        exact_fraction(&r.p2p_21)
    ))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let need = |k: usize| {
        if args.len() < k + 1 {
            eprintln!("usage: see the module docs of crates/pipeline/examples/bench_scale.rs");
            std::process::exit(2);
        }
    };
    need(1);
    let rest = &args[1..];
    type Stage = fn(&[String]) -> Res<String>;
    let (count, stage): (usize, Stage) = match args[0].as_str() {
        "basis" => (3, basis),
        "persistence" => (2, persistence),
        "descriptors" => (2, descriptors),
        "geodesics" => (1, geodesics),
        "simplify" => (4, simplify),
        "zoomout" => (5, zoomout),
        "topo" => (4, topo),
        s => {
            eprintln!("unknown stage '{s}'");
            std::process::exit(2);
        }
    };
    need(count);
    let r = stage(rest);
    match r {
        Ok(json) => println!("{json}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
