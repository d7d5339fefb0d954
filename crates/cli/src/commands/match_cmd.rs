//! `tofu match MESH1 MESH2 [-k K] [--landmarks FILE] [--refine none|icp|zoomout|topo|proj|topo+zoomout]
//! -o DIR`.

use crate::error::CliError;
use crate::files::Outputs;
use crate::matching_args::MatchingArgs;
use crate::method_spec::method_by_name;
use clap::Args as ClapArgs;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tofu_formats::dataset::read_landmark_pairs;
use tofu_pipeline::{initial_map, Landmarks, PreparedShape};

/// Arguments of `tofu match`.
#[derive(ClapArgs)]
pub struct Args {
    /// Shape 1 (the map's TARGET: `p2p_21` holds vertices of this mesh).
    mesh1: PathBuf,
    /// Shape 2 (the map's SOURCE: `p2p_21` has one entry per vertex of this mesh).
    mesh2: PathBuf,
    /// Corresponding landmarks: a file with one pair `VERTEX1 VERTEX2` (0-based) per line; `auto`
    /// (the default) for the tips of both shapes (the most persistent maxima of their HKS, matched,
    /// the mirror ambiguity settled by the orientation score); `none` for descriptors alone.
    #[arg(long, default_value = "auto")]
    landmarks: String,
    /// Refinement of the initial map: none, icp, zoomout, topo (the paper's 7.4), proj (its
    /// ablation), topo+zoomout; topo methods take settings, e.g. `topo:seed=1:rounds=10`.
    #[arg(long, default_value = "none")]
    refine: String,
    /// Map size, descriptor protocol and solve weights.
    #[command(flatten)]
    matching: MatchingArgs,
    /// Output directory: writes p2p_21.txt and fmap_12.txt.
    #[arg(short, long)]
    output: PathBuf,
}

/// Compute, refine and write the map.
pub fn run(a: Args) -> Result<(), CliError> {
    let method = match a.refine.as_str() {
        "none" => method_by_name("init")?,
        m => method_by_name(m)?,
    };
    let options = a.matching.options()?;
    if a.landmarks.is_empty() {
        return Err(CliError::usage(
            "--landmarks is empty: give a file of vertex pairs, auto or none",
        ));
    }
    if a.output.exists() && !a.output.is_dir() {
        return Err(CliError::new(format!(
            "{}: exists and is not a folder (-o names the output folder)",
            a.output.display()
        )));
    }
    let (p2p_path, fmap_path) = (a.output.join("p2p_21.txt"), a.output.join("fmap_12.txt"));
    let landmark_file = !["auto", "none"].contains(&a.landmarks.as_str());
    let inputs = [a.mesh1.as_path(), a.mesh2.as_path()]
        .into_iter()
        .chain(landmark_file.then(|| Path::new(&a.landmarks)));
    let mut files = Outputs::new();
    for i in inputs {
        files.input(i);
    }
    // The folder (nested ones too) is created only when the map is written.
    files.create_dir(&a.output);
    files.declare(&p2p_path)?;
    files.declare(&fmap_path)?;
    let t = Instant::now();
    let m1 = tofu_geometry::io::read_mesh(&a.mesh1)?;
    let m2 = tofu_geometry::io::read_mesh(&a.mesh2)?;
    let given = match a.landmarks.as_str() {
        "auto" => None,
        "none" => Some((Vec::new(), Vec::new())),
        file => Some(read_landmark_pairs(
            Path::new(file),
            m1.n_vertices(),
            m2.n_vertices(),
        )?),
    };
    eprintln!("read meshes: {:.2} s", t.elapsed().as_secs_f64());
    let mut s1 = PreparedShape::new(a.mesh1.display().to_string(), m1, &options)?;
    let mut s2 = PreparedShape::new(a.mesh2.display().to_string(), m2, &options)?;
    if method.needs_geodesics() {
        s1 = s1.with_geodesics()?;
        s2 = s2.with_geodesics()?;
    }
    eprintln!(
        "bases ({} eigenpairs): {:.2} s + {:.2} s",
        options.basis_size(),
        s1.basis_seconds,
        s2.basis_seconds
    );
    let landmarks = match &given {
        Some((l1, l2)) => Landmarks::Given(l1, l2),
        None => Landmarks::Tips,
    };
    let pair = initial_map(&s1, &s2, landmarks, &options)?;
    eprintln!(
        "descriptors, solve and conversion ({}{}): {:.2} s",
        landmarks.describe(),
        if given.is_none() {
            format!(
                ": {}",
                pair.landmarks1
                    .iter()
                    .zip(&pair.landmarks2)
                    .map(|(a, b)| format!("{a}-{b}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            )
        } else {
            String::new()
        },
        pair.init_seconds
    );
    let t = Instant::now();
    let out = method.run(&pair)?;
    if a.refine != "none" {
        eprintln!("{}: {:.2} s", a.refine, t.elapsed().as_secs_f64());
    }
    let p2p: String = out.p2p_21.iter().map(|v| format!("{v}\n")).collect();
    let c = &out.fmap_12;
    let mut fmap = String::new();
    for i in 0..c.nrows() {
        let row: Vec<String> = (0..c.ncols())
            .map(|j| format!("{:.17e}", c[(i, j)]))
            .collect();
        fmap.push_str(&row.join(" "));
        fmap.push('\n');
    }
    files.put(&p2p_path, p2p.into_bytes())?;
    files.put(&fmap_path, fmap.into_bytes())?;
    files.commit()?;
    println!(
        "wrote {}/p2p_21.txt ({} entries: for each vertex of {}, a vertex of {}) and fmap_12.txt ({} x {})",
        a.output.display(),
        out.p2p_21.len(),
        a.mesh2.display(),
        a.mesh1.display(),
        c.nrows(),
        c.ncols()
    );
    Ok(())
}
