//! A tour of the crate that writes pictures and a self-contained report to look at:
//! `cargo run -p tofu-render --example gallery -- OUT_DIR [MESH]`.
//! With a mesh (e.g. a FAUST scan, `+y` up) it draws that mesh; otherwise a bumpy sphere.

use std::path::{Path, PathBuf};
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::{Filtration, Graph};
use tofu_render::texture::{checkered_coordinates, pull_back_colors};
use tofu_render::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "gallery".into()));
    std::fs::create_dir_all(&out)?;
    let mesh = match args.next() {
        Some(p) => tofu_geometry::io::read_mesh(Path::new(&p))?,
        None => tofu_geometry::shapes::bumpy_sphere(4, 6, 1),
    };
    let n = mesh.n_vertices();
    let views = vec![View::FRONT, View::SIDE, View::BACK, View::new(30.0, 20.0)?];
    let opts = RenderOptions {
        width: 1200,
        height: 500,
        views,
        ..Default::default()
    };

    // A function (height) and a signed one (x), four views each.
    let height: Vec<f64> = mesh.vertices().iter().map(|p| p[1]).collect();
    let x: Vec<f64> = mesh.vertices().iter().map(|p| p[0]).collect();
    let im_h = render_function(&mesh, &height, ColorMap::Viridis, ValueRange::Auto, &opts)?;
    let (lo, hi) = ValueRange::Auto.resolve(&height)?;
    let im_h = Image::vstack(
        &[
            im_h,
            colorbar(ColorMap::Viridis, lo, hi, "height", 1200, 70)?,
        ],
        [255; 4],
    )?;
    im_h.write_png(&out.join("height.png"))?;
    let im_x = render_function(&mesh, &x, ColorMap::Diverging, ValueRange::Symmetric, &opts)?;
    im_x.write_png(&out.join("signed.png"))?;

    // Texture transfer through the identity map (a real map would come from `tofu match`).
    let tex = checkered_coordinates(&mesh, 12, 0.55)?;
    let p2p: Vec<usize> = (0..n).collect();
    let pulled = pull_back_colors(&tex, &p2p)?;
    let o2 = RenderOptions {
        width: 500,
        height: 500,
        views: vec![View::new(30.0, 15.0)?],
        ..Default::default()
    };
    let im_t = Image::hstack(
        &[
            titled(&render(&mesh, &tex, &o2)?, "texture on the target")?,
            titled(&render(&mesh, &pulled, &o2)?, "pulled back to the source")?,
        ],
        [255; 4],
    )?;
    im_t.write_png(&out.join("texture.png"))?;

    // Diagrams of the height function, super- and sub-level.
    let graph = Graph::from_edges(n, &mesh.edges())?;
    let sup = persistence(&graph, &height, PersistenceOptions::default())?;
    let sub = persistence(
        &graph,
        &height.iter().map(|v| -v).collect::<Vec<_>>(),
        PersistenceOptions {
            filtration: Filtration::Superlevel,
            ..Default::default()
        },
    )?;
    let dplot = DiagramPlot::new(vec![
        DiagramSeries::from_diagram("height", &sup),
        DiagramSeries::from_diagram("-height", &sub),
    ])
    .with_title("super-level diagrams");
    dplot.write(&out.join("diagram.png"))?;
    dplot.write(&out.join("diagram.svg"))?;

    // Error curves and an energy trace (synthetic, to show the plots).
    let th: Vec<f64> = (0..=50).map(|i| i as f64 * 0.005).collect();
    let c1: Vec<f64> = th.iter().map(|t| (t / 0.05).min(1.0)).collect();
    let c2: Vec<f64> = th.iter().map(|t| 1.0 - (-t / 0.04f64).exp()).collect();
    let curves = ErrorCurvePlot::new(vec![
        CurveSeries::new("linear ramp", th.clone(), c1),
        CurveSeries::new("exponential", th, c2),
    ])
    .with_title("cumulative geodesic error");
    curves.write(&out.join("curves.png"))?;
    let e: Vec<f64> = (0..60)
        .map(|i| 10.0 * (-(i as f64) / 8.0).exp() + 1e-3)
        .collect();
    let energy = EnergyPlot::new(vec![EnergySeries::new("energy", e)])
        .log()
        .with_title("energy against iteration");
    energy.write(&out.join("energy.png"))?;

    let report = Report::new("tofu-render gallery")
        .intro(format!("A mesh of {n} vertices drawn by the software rasteriser, and the plots."))
        .section(
            Section::new("A function", "Height (y) in viridis: yellow at the top, purple at the bottom; front, side, back and a 30/20 degree view.")
                .image("height", &im_h)?,
        )
        .section(
            Section::new("A signed function", "x in the diverging map, symmetric about 0: blue on one side, red on the other, white in the middle.")
                .image("x", &im_x)?,
        )
        .section(
            Section::new("Texture transfer", "A checkered coordinate texture on the target and its pull-back through the identity map: the same pattern twice.")
                .image("texture", &im_t)?,
        )
        .section(
            Section::new("Persistence diagrams", "Super-level diagrams of the height and its negation, as SVG; triangles are essential classes.")
                .svg(dplot.to_svg()?)
                .key_values([
                    ("points (height)", sup.len().to_string()),
                    ("points (-height)", sub.len().to_string()),
                ]),
        )
        .section(
            Section::new("Plots", "Cumulative error curves and an energy trace on a log axis.")
                .image("curves", &curves.to_image()?)?
                .image("energy", &energy.to_image()?)?
                .pre("tofu render MESH --function F.txt -o F.png"),
        );
    report.write(&out.join("report.html"))?;
    println!("wrote {}", out.join("report.html").display());
    Ok(())
}
