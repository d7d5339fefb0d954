//! `tofu demo [--out DIR] [--seed S]`: the built-in example, on a procedural shape that ships in
//! the code.
//!
//! A sphere with smooth bumps (one per pseudo-random direction, of different heights) has a heat
//! kernel signature with one prominent maximum per bump. The demo computes its eigenbasis, the HKS at
//! t = 0.01 (unit area), its persistence diagram, and the paper's section-7.1 simplification that
//! keeps a single prominent maximum, and writes coloured PLY files and the diagrams.

use super::describe_diagram;
use crate::colormap::viridis;
use crate::error::CliError;
use crate::files::{diagram_csv, write_atomic, write_matrix};
use crate::shape::{FunctionSpec, Shape};
use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;
use tofu_geometry::io::{write_ply, PlyFormat, VertexAttributes};
use tofu_geometry::shapes::bumpy_sphere;
use tofu_topo::simplify::{simplify, SimplifyOptions};

/// Arguments of `tofu demo`.
#[derive(ClapArgs)]
pub struct Args {
    /// Output directory (created if missing).
    #[arg(long, default_value = "tofu-demo")]
    out: PathBuf,
    /// Seed of the procedural shape.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Icosphere subdivisions of the shape (4: 2562 vertices, 5: 10242).
    #[arg(long, default_value_t = 5)]
    subdivisions: usize,
    /// Number of bumps.
    #[arg(long, default_value_t = 6)]
    bumps: usize,
}

/// Run the demo.
pub fn run(a: Args) -> Result<(), CliError> {
    let start = Instant::now();
    if a.subdivisions > 7 {
        return Err(CliError::new(
            "--subdivisions above 7 makes a mesh of more than 650k vertices; use at most 7",
        ));
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError::new(format!("{}: cannot create ({e})", a.out.display())))?;
    let mesh = bumpy_sphere(a.subdivisions, a.bumps, a.seed);
    println!(
        "tofu demo: a sphere with {} bumps ({} vertices, {} faces), seed {}",
        a.bumps,
        mesh.n_vertices(),
        mesh.n_faces(),
        a.seed
    );
    let mut shape = Shape::from_mesh(PathBuf::from("bumpy-sphere"), mesh)?;
    let f = shape.function(&FunctionSpec::Hks(0.01), 100)?;
    let t0 = Instant::now();
    let before = tofu_persistence::filtration::persistence(&shape.graph, &f, Default::default())?;
    println!(
        "\n1. persistence of the HKS (t = 0.01, unit area) in {:.2} ms: {}",
        t0.elapsed().as_secs_f64() * 1e3,
        describe_diagram(&before, 8)
    );
    let graph = shape.graph.clone();
    let basis = shape.basis(100)?;
    let r = simplify(&graph, basis, &f, &SimplifyOptions::default(), |_| true)?;
    println!("\n2. simplification in k = 40 eigenfunctions, keeping 1 maximum (paper 7.1):");
    super::simplify::print_report("Pers_1", &r);
    let prominent = |d: &tofu_persistence::Diagram| {
        let top = d.points.first().map_or(0.0, |p| p.persistence());
        d.points
            .iter()
            .filter(|p| p.persistence() > 0.05 * top)
            .count()
    };
    println!(
        "   maxima with persistence above 5% of the largest: {} -> {}",
        prominent(&r.diagram_before),
        prominent(&r.diagram_after)
    );

    let out = &a.out;
    write_matrix(&out.join("hks.txt"), &f, f.len(), None)?;
    write_matrix(
        &out.join("simplified.txt"),
        &r.function,
        r.function.len(),
        None,
    )?;
    write_atomic(
        &out.join("diagram_hks.csv"),
        diagram_csv(&before).as_bytes(),
    )?;
    write_atomic(
        &out.join("diagram_projected.csv"),
        diagram_csv(&r.diagram_before).as_bytes(),
    )?;
    write_atomic(
        &out.join("diagram_simplified.csv"),
        diagram_csv(&r.diagram_after).as_bytes(),
    )?;
    for (name, values) in [("hks.ply", &f), ("simplified.ply", &r.function)] {
        let colors = viridis(values);
        let attributes = VertexAttributes {
            colors: Some(&colors),
            scalars: vec![("value", values.as_slice())],
        };
        write_ply(
            &out.join(name),
            &shape.mesh,
            &attributes,
            PlyFormat::BinaryLittleEndian,
        )?;
    }
    println!(
        "\nwrote {}/{{hks,simplified}}.{{txt,ply}} and the three diagrams (CSV) in {:.1} s total",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
