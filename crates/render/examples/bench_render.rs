//! Time the rasteriser: `cargo run --release -p tofu-render --example bench_render -- [MESH] [REPEATS]`
//! (a bumpy sphere of 10k vertices without a mesh). Prints one JSON line per configuration:
//! image size, views, supersampling, faces, seconds (median of the repeats).

use std::time::Instant;
use tofu_render::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mesh = match args.next() {
        Some(p) if p != "-" => tofu_geometry::io::read_mesh(std::path::Path::new(&p))?,
        _ => tofu_geometry::shapes::bumpy_sphere(5, 6, 1),
    };
    let repeats: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(5);
    let f: Vec<f64> = mesh.vertices().iter().map(|p| p[1]).collect();
    let colors = colorize(&f, ColorMap::Viridis, ValueRange::Auto)?;
    let configs: [(u32, u32, usize, u32); 4] = [
        (600, 600, 1, 1),
        (600, 600, 1, 2),
        (1800, 600, 4, 2),
        (2400, 1200, 4, 2),
    ];
    for (w, h, nv, ss) in configs {
        let views = [View::FRONT, View::SIDE, View::BACK, View::TOP][..nv].to_vec();
        let o = RenderOptions {
            width: w,
            height: h,
            views,
            supersample: ss,
            ..Default::default()
        };
        let mut t: Vec<f64> = (0..repeats.max(1))
            .map(|_| {
                let start = Instant::now();
                let im = render(&mesh, &colors, &o).expect("renders");
                std::hint::black_box(im);
                start.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        let samples = w as u64 * h as u64 * (ss as u64).pow(2);
        println!(
            "{{\"width\": {w}, \"height\": {h}, \"views\": {nv}, \"supersample\": {ss}, \"faces\": {}, \"samples\": {samples}, \"threads\": {}, \"seconds\": {:.4}}}",
            mesh.n_faces(),
            rayon::current_num_threads(),
            t[t.len() / 2]
        );
    }
    Ok(())
}
