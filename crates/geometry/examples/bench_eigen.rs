//! Benchmark of the Laplace-Beltrami basis: assembly of the cotangent stiffness and lumped mass,
//! then factorisation + block Lanczos for each requested k. Prints one JSON object on stdout.
//!
//! ```text
//! bench_eigen (--vertices V.npy --faces F.npy | --mesh shape.{off,ply,obj} | --icosphere S)
//!             [--subdivide N] [--cap Z] [--write-mesh OUT.ply] [--k 100,200,300] [--shift SIGMA]
//!             [--export DIR] [--orderings] [--no-solve]
//! ```
//! `--subdivide N` splits every triangle into four (edge midpoints, no smoothing) N times, to
//! make large meshes from a real one. `--cap Z` then keeps the faces whose three vertices have
//! `z >= Z` (a spherical cap of an icosphere: `--icosphere 9 --cap 0.2` keeps about 40 % of
//! 2.6M vertices), dropping the vertices no face uses. `--write-mesh OUT.ply` writes the resulting
//! mesh (binary PLY) and exits, so that `tofu basis` can be timed on it. `--orderings` factors
//! `W - sigma A` with faer's AMD and with [`nested_dissection`] and prints, for each, the
//! ordering, symbolic and numeric times, the factor's stored entries, and the time of solving 8
//! right-hand sides in groups of 1, 2, 4 and 8 columns (each group one sequential call), instead of
//! the eigensolver runs. `--no-solve` stops after the export (and `--orderings`): `bench/eigen.py
//! --large` times `tofu basis` itself and checks its output against the exported matrices. `--export DIR` writes `W_rows.npy`, `W_cols.npy`, `W_vals.npy`
//! (COO triplets of W, int64/float64), `mass.npy` and `eigenvalues_k{K}.npy` so that a peer can
//! solve the very same problem (see `bench/eigen.py`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tofu_geometry::eigen::ordering::{inverse_permutation, nested_dissection};
use tofu_geometry::eigen::{relative_residuals, smallest_generalized_eigenpairs, EigenOptions};
use tofu_geometry::laplacian::{cotangent_stiffness, lumped_mass, MassKind};
use tofu_geometry::shapes::icosphere;
use tofu_geometry::TriMesh;

type BoxError = Box<dyn std::error::Error>;

fn read_npy_f64(path: &Path) -> Result<(Vec<u64>, Vec<f64>), BoxError> {
    let bytes = std::fs::read(path)?;
    let npy = npyz::NpyFile::new(&bytes[..])?;
    let shape = npy.shape().to_vec();
    Ok((shape, npy.into_vec::<f64>()?))
}

fn read_npy_i64(path: &Path) -> Result<(Vec<u64>, Vec<i64>), BoxError> {
    let bytes = std::fs::read(path)?;
    let npy = npyz::NpyFile::new(&bytes[..])?;
    let shape = npy.shape().to_vec();
    Ok((shape, npy.into_vec::<i64>()?))
}

fn mesh_from_npy(v: &Path, f: &Path) -> Result<TriMesh, BoxError> {
    let (vs, vd) = read_npy_f64(v)?;
    let (fs, fd) = read_npy_i64(f)?;
    if vs.len() != 2 || vs[1] != 3 || fs.len() != 2 || fs[1] != 3 {
        return Err(
            format!("expected n x 3 vertices and m x 3 faces, got {vs:?} and {fs:?}").into(),
        );
    }
    let vertices = vd.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let faces = fd
        .chunks(3)
        .map(|c| [c[0] as usize, c[1] as usize, c[2] as usize])
        .collect();
    Ok(TriMesh::new(vertices, faces)?)
}

fn subdivide(mesh: &TriMesh) -> TriMesh {
    let mut v = mesh.vertices().to_vec();
    let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
    let mut f = Vec::with_capacity(4 * mesh.n_faces());
    let mut midpoint = |a: usize, b: usize, v: &mut Vec<[f64; 3]>| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (p, q) = (v[a], v[b]);
            v.push([
                0.5 * (p[0] + q[0]),
                0.5 * (p[1] + q[1]),
                0.5 * (p[2] + q[2]),
            ]);
            v.len() - 1
        })
    };
    for &[a, b, c] in mesh.faces() {
        let ab = midpoint(a, b, &mut v);
        let bc = midpoint(b, c, &mut v);
        let ca = midpoint(c, a, &mut v);
        f.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
    }
    TriMesh::new(v, f).expect("subdivision keeps indices valid")
}

/// The faces whose three vertices have `z >= z0`, with the unused vertices dropped.
fn cap(mesh: &TriMesh, z0: f64) -> Result<TriMesh, BoxError> {
    let v = mesh.vertices();
    let mut new_index = vec![usize::MAX; v.len()];
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for f in mesh.faces() {
        if f.iter().all(|&i| v[i][2] >= z0) {
            let mut g = [0; 3];
            for (gi, &i) in g.iter_mut().zip(f) {
                if new_index[i] == usize::MAX {
                    new_index[i] = vertices.len();
                    vertices.push(v[i]);
                }
                *gi = new_index[i];
            }
            faces.push(g);
        }
    }
    Ok(TriMesh::new(vertices, faces)?)
}

/// Factor `W - sigma A` (lower triangle) with AMD and nested dissection; time solves.
fn orderings(
    w: &faer::sparse::SparseColMat<usize, f64>,
    mass: &[f64],
    sigma: f64,
) -> Result<serde_json::Value, BoxError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymmetricOrdering};
    use faer::sparse::{SparseColMat, Triplet};
    use faer::{Conj, Mat, Par, Side};
    let n = w.nrows();
    let mut trip = Vec::new();
    for (j, &mj) in mass.iter().enumerate() {
        trip.push(Triplet::new(j, j, -sigma * mj));
        for (i, v) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter()) {
            if i >= j {
                trip.push(Triplet::new(i, j, *v));
            }
        }
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)?;
    let rhs = Mat::from_fn(n, 8, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
    let mut out = Vec::new();
    for name in ["amd", "nested_dissection"] {
        let t = Instant::now();
        let (fwd, inv);
        let ord = if name == "amd" {
            SymmetricOrdering::Amd
        } else {
            fwd = nested_dissection(m.symbolic());
            inv = inverse_permutation(&fwd);
            SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(&fwd, &inv, n))
        };
        let t_order = t.elapsed().as_secs_f64();
        let symbolic =
            factorize_symbolic_cholesky(m.symbolic(), Side::Lower, ord, Default::default())?;
        let t_symbolic = t.elapsed().as_secs_f64() - t_order;
        let t = Instant::now();
        let mut values = vec![0.0; symbolic.len_val()];
        let mut buf = MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        symbolic.factorize_numeric_llt(
            &mut values,
            m.as_ref(),
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        )?;
        let t_numeric = t.elapsed().as_secs_f64();
        let llt = LltRef::new(&symbolic, &values);
        let mut solves = Vec::new();
        let mut reference: Option<Mat<f64>> = None;
        for group in [1usize, 2, 4, 8] {
            let mut x = rhs.clone();
            let t = Instant::now();
            for c in (0..8).step_by(group) {
                let mut b = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(group, Par::Seq));
                llt.solve_in_place_with_conj(
                    Conj::No,
                    x.as_mut().subcols_mut(c, group),
                    Par::Seq,
                    MemStack::new(&mut b),
                );
            }
            let secs = t.elapsed().as_secs_f64();
            let diff = reference
                .as_ref()
                .map(|r| (r - &x).norm_max() / r.norm_max());
            reference.get_or_insert(x);
            solves.push(
                serde_json::json!({"group": group, "solve_8_s": secs, "rel_diff_vs_group1": diff}),
            );
        }
        out.push(serde_json::json!({
            "ordering": name,
            "order_s": t_order,
            "symbolic_s": t_symbolic,
            "numeric_s": t_numeric,
            "factor_entries": symbolic.len_val(),
            "factor_entries_per_vertex": symbolic.len_val() as f64 / n as f64,
            "solves": solves,
        }));
    }
    Ok(serde_json::Value::Array(out))
}

fn main() -> Result<(), BoxError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let mut mesh = if let (Some(v), Some(f)) = (get("--vertices"), get("--faces")) {
        mesh_from_npy(Path::new(&v), Path::new(&f))?
    } else if let Some(p) = get("--mesh") {
        tofu_geometry::io::read_mesh(Path::new(&p))?
    } else if let Some(s) = get("--icosphere") {
        icosphere(s.parse()?)
    } else {
        return Err("give --vertices V.npy --faces F.npy, --mesh PATH or --icosphere S".into());
    };
    let subdivisions: usize = get("--subdivide")
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(0);
    for _ in 0..subdivisions {
        mesh = subdivide(&mesh);
    }
    if let Some(z) = get("--cap") {
        mesh = cap(&mesh, z.parse()?)?;
    }
    if let Some(p) = get("--write-mesh") {
        tofu_geometry::io::write_ply(
            Path::new(&p),
            &mesh,
            &Default::default(),
            tofu_geometry::io::PlyFormat::BinaryLittleEndian,
        )?;
        println!(
            "{}",
            serde_json::json!({"n": mesh.n_vertices(), "faces": mesh.n_faces(), "mesh": p})
        );
        return Ok(());
    }
    let ks: Vec<usize> = get("--k")
        .unwrap_or_else(|| "100".into())
        .split(',')
        .map(|s| s.trim().parse())
        .collect::<Result<_, _>>()?;
    let shift: Option<f64> = get("--shift").map(|s| s.parse()).transpose()?;
    let export = get("--export").map(PathBuf::from);

    let t = Instant::now();
    let w = cotangent_stiffness(&mesh);
    let mass = lumped_mass(&mesh, MassKind::Barycentric);
    let assembly = t.elapsed().as_secs_f64();

    if let Some(dir) = &export {
        std::fs::create_dir_all(dir)?;
        let (mut r, mut c, mut x) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..w.ncols() {
            for (i, v) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter()) {
                r.push(i as i64);
                c.push(j as i64);
                x.push(*v);
            }
        }
        npyz::to_file_1d(dir.join("W_rows.npy"), r)?;
        npyz::to_file_1d(dir.join("W_cols.npy"), c)?;
        npyz::to_file_1d(dir.join("W_vals.npy"), x)?;
        npyz::to_file_1d(dir.join("mass.npy"), mass.clone())?;
    }

    let area: f64 = mass.iter().sum();
    let sigma = shift.unwrap_or(-1e-2 * 4.0 * std::f64::consts::PI / area);
    let ordering_stats = if args.iter().any(|a| a == "--orderings") {
        orderings(&w, &mass, sigma)?
    } else {
        serde_json::Value::Null
    };
    if args.iter().any(|a| a == "--no-solve") || !ordering_stats.is_null() {
        let out = serde_json::json!({
            "n": mesh.n_vertices(),
            "faces": mesh.n_faces(),
            "area": area,
            "sigma": sigma,
            "assembly_s": assembly,
            "orderings": ordering_stats,
        });
        println!("{out}");
        return Ok(());
    }
    let options = EigenOptions {
        shift,
        ..EigenOptions::default()
    };
    let mut runs = Vec::new();
    for &k in &ks {
        let t = Instant::now();
        let (values, vectors) = smallest_generalized_eigenpairs(&w, &mass, k, &options)?;
        let solve = t.elapsed().as_secs_f64();
        let res = relative_residuals(&w, &mass, &values, &vectors);
        let max_res = res.iter().copied().fold(0.0f64, f64::max);
        if let Some(dir) = &export {
            npyz::to_file_1d(dir.join(format!("eigenvalues_k{k}.npy")), values.clone())?;
        }
        runs.push(serde_json::json!({
            "k": k,
            "eigen_s": solve,
            "max_relative_residual": max_res,
            "lambda_1": values.get(1).copied(),
            "lambda_k": values.last().copied(),
        }));
    }
    let out = serde_json::json!({
        "n": mesh.n_vertices(),
        "faces": mesh.n_faces(),
        "area": mass.iter().sum::<f64>(),
        "threads": rayon::current_num_threads(),
        "assembly_s": assembly,
        "runs": runs,
    });
    println!("{out}");
    Ok(())
}
