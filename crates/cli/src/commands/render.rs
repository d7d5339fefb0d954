//! `tofu render MESH [--function FILE [--diverging]] [--map FILE --texture-from MESH2] [--view V ...]
//! [--width W --height H] -o FILE.png`, and the figures the other commands draw (`--plot`,
//! `--render`).

use super::eval::read_vertex_map;
use crate::error::CliError;
use crate::files::read_vector;
use clap::Args as ClapArgs;
use std::path::{Path, PathBuf};
use tofu_geometry::TriMesh;
use tofu_persistence::Diagram;
use tofu_render::texture::{
    checkerboard_xyz, checkered_coordinates, coordinate_colors, CHECKER_COLORS,
};
use tofu_render::{
    colorize, Background, ColorMap, DiagramPlot, DiagramSeries, EnergyPlot, EnergySeries, Image,
    PlotFormat, RenderError, RenderOptions, UpAxis, ValueRange, View, Wireframe,
};

/// Arguments of `tofu render`.
#[derive(ClapArgs)]
pub struct Args {
    /// The mesh to draw (.off, .ply or .obj). With --map, the source of the map.
    mesh: PathBuf,
    /// Colour by this vertex function: .txt (one value per line) or .npy.
    #[arg(long, conflicts_with = "map")]
    function: Option<PathBuf>,
    /// Diverging colour map, symmetric about 0 (for signed functions) instead of viridis.
    #[arg(long, requires = "function")]
    diverging: bool,
    /// Colour range LO,HI (default: the function's range, or symmetric with --diverging).
    #[arg(long, value_name = "LO,HI", requires = "function")]
    range: Option<String>,
    /// A point-to-point map: one line per vertex of MESH, the vertex of --texture-from it goes to.
    #[arg(long, requires = "texture_from")]
    map: Option<PathBuf>,
    /// The mesh the map goes to; it carries the texture, pulled back to MESH through --map.
    #[arg(long, requires = "map")]
    texture_from: Option<PathBuf>,
    /// Texture on --texture-from: checker-xyz (coordinate colours, every other cube darker),
    /// xyz (coordinate colours) or checker (grey checkerboard).
    #[arg(long, default_value = "checker-xyz")]
    texture: String,
    /// Number of checkerboard cubes along the longest side of the textured mesh.
    #[arg(long, default_value_t = 10)]
    squares: usize,
    /// The map file is 1-based (MATLAB, .vts).
    #[arg(long)]
    one_based: bool,
    /// Views, left to right: front, side, back, top or AZIMUTH,ELEVATION in degrees.
    #[arg(long = "view", num_args = 1.., default_value = "front")]
    views: Vec<String>,
    /// The mesh's up axis: x, y or z.
    #[arg(long, default_value = "y")]
    up: String,
    /// Image width in pixels (default 450 per view; with --map twice that, and rounded down to
    /// an even number: the two shapes get half each).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels.
    #[arg(long, default_value_t = 600)]
    height: u32,
    /// Transparent background instead of white.
    #[arg(long)]
    transparent: bool,
    /// Draw the mesh's edges as thin dark lines.
    #[arg(long)]
    wireframe: bool,
    /// Anti-aliasing: samples per pixel along each axis (1 to 4).
    #[arg(long, default_value_t = 2)]
    supersample: u32,
    /// Add a colour bar (70 pixels) under the picture, labelled with the function's file name.
    #[arg(long, requires = "function")]
    colorbar: bool,
    /// Output PNG.
    #[arg(short, long)]
    output: PathBuf,
}

/// The CLI's error for a rendering error.
pub fn render_err(e: RenderError) -> CliError {
    CliError::new(e.to_string())
}

/// Check that `path` names a `.png`, before any work is done.
pub fn check_png(path: &Path) -> Result<(), CliError> {
    match PlotFormat::from_path(path).map_err(render_err)? {
        PlotFormat::Png => Ok(()),
        PlotFormat::Svg => Err(CliError::new(format!(
            "{}: this picture is written as .png",
            path.display()
        ))),
    }
}

/// Check that `path` names a `.png` or `.svg` plot, before any work is done.
pub fn check_plot(path: &Path) -> Result<(), CliError> {
    PlotFormat::from_path(path).map(|_| ()).map_err(render_err)
}

fn parse_up(s: &str) -> Result<UpAxis, CliError> {
    match s.to_ascii_lowercase().as_str() {
        "x" => Ok(UpAxis::X),
        "y" => Ok(UpAxis::Y),
        "z" => Ok(UpAxis::Z),
        _ => Err(CliError::new(format!("--up must be x, y or z, not '{s}'"))),
    }
}

fn parse_range(s: &str) -> Result<ValueRange, CliError> {
    let bad = || CliError::new(format!("--range '{s}': expected LO,HI with LO < HI"));
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(bad());
    }
    Ok(ValueRange::Given(a, b))
}

fn texture(mesh: &TriMesh, name: &str, squares: usize) -> Result<Vec<[u8; 3]>, CliError> {
    match name {
        "checker-xyz" => checkered_coordinates(mesh, squares, 0.55).map_err(render_err),
        "xyz" => Ok(coordinate_colors(mesh)),
        "checker" => checkerboard_xyz(mesh, squares, CHECKER_COLORS).map_err(render_err),
        t => Err(CliError::new(format!(
            "--texture must be checker-xyz, xyz or checker, not '{t}'"
        ))),
    }
}

/// Draw the picture and write it.
pub fn run(a: Args) -> Result<(), CliError> {
    check_png(&a.output)?;
    let views = a
        .views
        .iter()
        .map(|v| View::parse(v).map_err(|e| CliError::new(format!("--view: {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let up = parse_up(&a.up)?;
    let range = a.range.as_deref().map(parse_range).transpose()?;
    let mesh = tofu_geometry::io::read_mesh(&a.mesh)?;
    let per_shape = 450 * views.len() as u32;
    let options = |width: u32| RenderOptions {
        width,
        height: a.height,
        views: views.clone(),
        up,
        supersample: a.supersample,
        wireframe: a.wireframe.then_some(Wireframe {
            color: [40, 40, 40],
            half_width: 0.5,
        }),
        background: if a.transparent {
            Background::Transparent
        } else {
            Background::White
        },
        ..Default::default()
    };
    let image = match (&a.map, &a.texture_from) {
        (Some(map), Some(target)) => {
            let mesh2 = tofu_geometry::io::read_mesh(target)?;
            let p2p = read_vertex_map(map, mesh.n_vertices(), mesh2.n_vertices(), a.one_based)?;
            let colors2 = texture(&mesh2, &a.texture, a.squares)?;
            let total = a.width.unwrap_or(2 * per_shape);
            if a.height <= 36 {
                return Err(CliError::new(format!(
                    "--height {} leaves no room under the 36-pixel titles",
                    a.height
                )));
            }
            let name = |p: &Path| {
                p.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            };
            let mut o = options((total / 2).max(1));
            o.height = a.height - 36;
            let target_title = format!("texture on {}", name(target));
            let source_title = format!("pulled back to {} through the map", name(&a.mesh));
            tofu_render::texture_transfer_row(
                (&target_title, &mesh2, &colors2),
                &mesh,
                &[(&source_title, &p2p)],
                &o,
            )
            .map_err(render_err)?
        }
        _ => {
            let o = options(a.width.unwrap_or(per_shape));
            let mut bar = None;
            let colors = match &a.function {
                Some(f) => {
                    let values = read_vector(f, Some(mesh.n_vertices()))?;
                    let map = if a.diverging {
                        ColorMap::Diverging
                    } else {
                        ColorMap::Viridis
                    };
                    let range = range.unwrap_or(if a.diverging {
                        ValueRange::Symmetric
                    } else {
                        ValueRange::Auto
                    });
                    let (lo, hi) = range
                        .resolve(&values)
                        .map_err(|e| CliError::new(format!("{}: {e}", f.display())))?;
                    if a.colorbar {
                        let label = f
                            .file_name()
                            .map(|n| n.to_string_lossy().into_owned())
                            .unwrap_or_default();
                        bar = Some(
                            tofu_render::colorbar(map, lo, hi, &label, o.width.max(160), 70)
                                .map_err(render_err)?,
                        );
                    }
                    colorize(&values, map, ValueRange::Given(lo, hi)).map_err(render_err)?
                }
                None => vec![[200, 200, 200]; mesh.n_vertices()],
            };
            let im = tofu_render::render(&mesh, &colors, &o).map_err(render_err)?;
            match bar {
                Some(bar) => {
                    let bg = if a.transparent { [0; 4] } else { [255; 4] };
                    Image::vstack(&[im, bar], bg).map_err(render_err)?
                }
                None => im,
            }
        }
    };
    image.write_png(&a.output).map_err(render_err)?;
    println!(
        "wrote {} ({} x {})",
        a.output.display(),
        image.width(),
        image.height()
    );
    Ok(())
}

/// The figure of `simplify --render` and `align --render`: each `(title, mesh, function)` panel
/// rendered (front and side views) with one colour range over all of them, then the diagrams
/// overlaid, then the energy against iteration (log scale if it spans more than a factor 30);
/// written as one PNG.
pub fn optimization_figure(
    panels: &[(&str, &TriMesh, &[f64])],
    diagrams: &[(&str, &Diagram)],
    energies: &[f64],
    path: &Path,
) -> Result<(), CliError> {
    let height = 480;
    let options = RenderOptions {
        width: 520,
        height: height - 70,
        views: vec![View::FRONT, View::new(60.0, 20.0).map_err(render_err)?],
        ..Default::default()
    };
    let row = tofu_render::function_row(
        panels,
        ColorMap::Viridis,
        ValueRange::Auto,
        &options,
        Some("function value"),
    )
    .map_err(render_err)?;
    let mut images = vec![row];
    let series: Vec<DiagramSeries> = diagrams
        .iter()
        .map(|(label, d)| DiagramSeries::from_diagram(*label, d))
        .collect();
    let mut dp = DiagramPlot::new(series).with_title("persistence diagrams");
    dp.width = height + 36;
    dp.height = height + 36;
    images.push(dp.to_image().map_err(render_err)?);
    // A log axis only when the energy falls by more than a factor 30 (below that, a log axis has
    // at most one labelled tick).
    let positive = energies.iter().copied().filter(|&e| e > 0.0);
    let (lo, hi) = positive.fold((f64::INFINITY, 0.0f64), |(l, h), e| (l.min(e), h.max(e)));
    let log = hi > 0.0 && hi / lo > 30.0;
    let mut ep = EnergyPlot::new(vec![EnergySeries::new("energy", energies.to_vec())])
        .with_title("energy against L-BFGS iteration");
    ep.log_y = log;
    ep.width = 520;
    ep.height = height + 36;
    images.push(ep.to_image().map_err(render_err)?);
    let figure = Image::hstack(&images, [255; 4]).map_err(render_err)?;
    figure.write_png(path).map_err(render_err)?;
    println!("wrote {}", path.display());
    Ok(())
}
