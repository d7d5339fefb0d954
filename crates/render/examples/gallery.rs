//! Writes a few pictures to look at: `cargo run -p tofu-render --example gallery -- OUT_DIR [MESH]`.
//! With a mesh (e.g. a FAUST scan) it draws that mesh; otherwise a bumpy sphere.

use std::path::PathBuf;
use tofu_render::texture::{checkered_coordinates, pull_back_colors};
use tofu_render::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "gallery".into()));
    std::fs::create_dir_all(&out)?;
    let mesh = match args.next() {
        Some(p) => tofu_geometry::io::read_mesh(std::path::Path::new(&p))?,
        None => tofu_geometry::shapes::bumpy_sphere(4, 6, 1),
    };
    let f: Vec<f64> = mesh.vertices().iter().map(|p| p[1]).collect();
    let opts = RenderOptions {
        width: 1200,
        height: 600,
        views: vec![View::FRONT, View::SIDE, View::BACK, View::TOP],
        ..Default::default()
    };
    render_function(&mesh, &f, ColorMap::Viridis, ValueRange::Auto, &opts)?
        .write_png(&out.join("height.png"))?;
    let g: Vec<f64> = mesh.vertices().iter().map(|p| p[0]).collect();
    render_function(&mesh, &g, ColorMap::Diverging, ValueRange::Symmetric, &opts)?
        .write_png(&out.join("signed.png"))?;
    let tex = checkered_coordinates(&mesh, 12, 0.55)?;
    let n = mesh.n_vertices();
    let p2p: Vec<usize> = (0..n).collect();
    let pulled = pull_back_colors(&tex, &p2p)?;
    let o2 = RenderOptions {
        width: 600,
        height: 600,
        views: vec![View::new(30.0, 15.0)?],
        wireframe: None,
        ..Default::default()
    };
    render(&mesh, &pulled, &o2)?.write_png(&out.join("texture.png"))?;
    let d = tofu_persistence::Diagram {
        points: vec![],
        filtration: Default::default(),
    };
    let _ = d;
    let a = DiagramSeries::from_coordinates(
        "before",
        &[
            [1.0, 0.2],
            [0.8, 0.5],
            [0.7, 0.65],
            [0.6, f64::NEG_INFINITY],
        ],
    );
    let b = DiagramSeries::from_coordinates("after", &[[0.95, 0.3], [0.6, 0.58]]);
    DiagramPlot::new(vec![a, b])
        .with_title("Persistence diagrams")
        .write(&out.join("diagram.png"))?;
    let th: Vec<f64> = (0..=50).map(|i| i as f64 * 0.005).collect();
    let c1: Vec<f64> = th.iter().map(|t| (t / 0.05).min(1.0)).collect();
    let c2: Vec<f64> = th
        .iter()
        .map(|t| (1.0 - (-t / 0.04f64).exp()).min(1.0))
        .collect();
    ErrorCurvePlot::new(vec![
        CurveSeries::new("ZoomOut (mean 0.031)", th.clone(), c1),
        CurveSeries::new("ours (mean 0.025)", th, c2),
    ])
    .with_title("Cumulative geodesic error")
    .write(&out.join("curves.png"))?;
    let e: Vec<f64> = (0..60)
        .map(|i| 10.0 * (-(i as f64) / 8.0).exp() + 1e-3)
        .collect();
    EnergyPlot::new(vec![EnergySeries::new("Pers_k", e)])
        .log()
        .with_title("L-BFGS")
        .write(&out.join("energy.png"))?;
    Ok(())
}
