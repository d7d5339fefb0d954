//! The rasteriser held to pixel expectations, image statistics and a brute-force reference.

use proptest::prelude::*;
use tofu_geometry::TriMesh;
use tofu_render::raster::bounding_sphere;
use tofu_render::*;

const WHITE: [u8; 4] = [255, 255, 255, 255];

fn flat(width: u32, height: u32) -> RenderOptions {
    RenderOptions {
        width,
        height,
        supersample: 1,
        ambient: 1.0,
        margin: 0.0,
        framing: Framing::Sphere,
        ..Default::default()
    }
}

/// Screen position (pixel units) of a point for a front view with `flat` options, Sphere framing.
fn front_pixel(mesh: &TriMesh, o: &RenderOptions, p: [f64; 3]) -> (f64, f64) {
    let (c, r) = bounding_sphere(mesh, UpAxis::Y);
    let s = o.width.min(o.height) as f64 / (2.0 * r * (1.0 + o.margin));
    (
        o.width as f64 / 2.0 + s * (p[0] - c[0]),
        o.height as f64 / 2.0 - s * (p[1] - c[1]),
    )
}

#[test]
fn a_triangle_facing_the_camera_covers_its_pixels_in_its_colour() {
    let v = vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]];
    let mesh = TriMesh::new(v.clone(), vec![[0, 1, 2]]).unwrap();
    let o = flat(80, 60);
    let red = [200, 30, 40];
    let im = render(&mesh, &[red; 3], &o).unwrap();
    assert_eq!((im.width(), im.height()), (80, 60));
    let q: Vec<(f64, f64)> = v.iter().map(|&p| front_pixel(&mesh, &o, p)).collect();
    let e = |a: (f64, f64), b: (f64, f64), p: (f64, f64)| {
        (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)
    };
    let area = e(q[0], q[1], q[2]);
    let (mut inside, mut covered) = (0, 0);
    for y in 0..60 {
        for x in 0..80 {
            let p = (x as f64 + 0.5, y as f64 + 0.5);
            let w = [
                e(q[1], q[2], p) / area,
                e(q[2], q[0], p) / area,
                e(q[0], q[1], p) / area,
            ];
            let px = im.get(x, y).unwrap();
            if w.iter().all(|&w| w > 1e-3) {
                inside += 1;
                assert_eq!(px, [red[0], red[1], red[2], 255], "pixel ({x}, {y}) inside");
            } else if w.iter().any(|&w| w < -1e-3) {
                assert_eq!(px, WHITE, "pixel ({x}, {y}) outside");
            }
            if px != WHITE {
                covered += 1;
            }
        }
    }
    // The triangle's area in pixels: half the width times the height of its bounding box.
    let expected = area.abs() / 2.0;
    assert!(
        inside > 0 && (covered as f64 - expected).abs() < 0.03 * expected,
        "{covered} vs {expected}"
    );
    // With shading, the colour is the base colour times ambient + (1 - ambient) |n . l|.
    let shaded = render(
        &mesh,
        &[[200, 200, 200]; 3],
        &RenderOptions {
            ambient: 0.3,
            ..o.clone()
        },
    )
    .unwrap();
    let c = shaded.get(40, 40).unwrap();
    let l = [-0.3f64, 0.45, 1.0];
    let ndotl = 1.0 / (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
    let want = 200.0 * (0.3 + 0.7 * ndotl);
    assert!((c[0] as f64 - want).abs() <= 1.0, "{c:?} vs {want}");
}

#[test]
fn a_sphere_coloured_by_height_is_yellow_on_top_and_purple_below() {
    let mesh = tofu_geometry::shapes::icosphere(4);
    let f: Vec<f64> = mesh.vertices().iter().map(|p| p[1]).collect();
    let o = RenderOptions {
        ambient: 1.0,
        ..flat(100, 100)
    };
    let im = render_function(&mesh, &f, ColorMap::Viridis, ValueRange::Auto, &o).unwrap();
    let column: Vec<u32> = (0..100)
        .filter(|&y| im.get(50, y).unwrap() != WHITE)
        .collect();
    let (top, bottom) = (column[0], *column.last().unwrap());
    assert!(top <= 2 && bottom >= 97, "silhouette rows {top}..{bottom}");
    let dist = |a: [u8; 4], b: Rgb| {
        (0..3)
            .map(|i| (a[i] as i32 - b[i] as i32).abs())
            .max()
            .unwrap()
    };
    assert!(
        dist(im.get(50, top).unwrap(), viridis(1.0)) < 25,
        "{:?}",
        im.get(50, top)
    );
    assert!(
        dist(im.get(50, bottom).unwrap(), viridis(0.0)) < 25,
        "{:?}",
        im.get(50, bottom)
    );
    assert!(dist(im.get(50, 50).unwrap(), viridis(0.5)) < 25);
    // Outside the silhouette: background.
    for (x, y) in [(0, 0), (99, 0), (0, 99), (99, 99), (10, 10)] {
        assert_eq!(im.get(x, y).unwrap(), WHITE);
    }
    let t = render_function(
        &mesh,
        &f,
        ColorMap::Viridis,
        ValueRange::Auto,
        &RenderOptions {
            background: Background::Transparent,
            ..o
        },
    )
    .unwrap();
    assert_eq!(t.get(0, 0).unwrap()[3], 0);
    assert_eq!(t.get(50, 50).unwrap()[3], 255);
}

#[test]
fn the_silhouette_of_a_unit_sphere_has_area_pi_r_squared() {
    let mesh = tofu_geometry::shapes::icosphere(5);
    let (_, r) = bounding_sphere(&mesh, UpAxis::Y);
    assert!((r - 1.0).abs() < 1e-9);
    for view in [View::FRONT, View::TOP, View::new(37.0, -20.0).unwrap()] {
        let o = RenderOptions {
            width: 240,
            height: 200,
            supersample: 2,
            margin: 0.1,
            framing: Framing::Sphere,
            background: Background::Transparent,
            views: vec![view],
            ..Default::default()
        };
        let im = render(&mesh, &vec![[0, 0, 0]; mesh.n_vertices()], &o).unwrap();
        let area: f64 = im.pixels().iter().map(|p| p[3] as f64 / 255.0).sum();
        let s = 200.0 / (2.0 * 1.1);
        let want = std::f64::consts::PI * s * s;
        assert!(
            (area - want).abs() < 0.02 * want,
            "{view:?}: {area} vs {want}"
        );
    }
}

#[test]
fn views_side_by_side_share_the_width_and_are_centred_in_their_panels() {
    let mesh = tofu_geometry::shapes::icosphere(3);
    let o = RenderOptions {
        width: 300,
        height: 90,
        views: vec![View::FRONT, View::SIDE, View::TOP],
        ..Default::default()
    };
    let im = render(&mesh, &vec![[50, 90, 200]; mesh.n_vertices()], &o).unwrap();
    assert_eq!((im.width(), im.height()), (300, 90));
    for k in 0..3 {
        let (x0, x1) = o.panel(k);
        assert_eq!((x0, x1), (100 * k as u32, 100 * (k as u32 + 1)));
        let (mut sx, mut n) = (0.0, 0.0);
        for y in 0..90 {
            for x in x0..x1 {
                if im.get(x, y).unwrap() != WHITE {
                    sx += x as f64 + 0.5;
                    n += 1.0;
                }
            }
        }
        assert!(n > 1000.0, "panel {k} is empty");
        assert!(
            (sx / n - (x0 as f64 + 50.0)).abs() < 1.0,
            "panel {k} centroid {}",
            sx / n
        );
        // Panels do not bleed into each other: the columns at the panel borders are background.
        assert!((0..90).all(|y| im.get(x0, y).unwrap() == WHITE));
    }
}

#[test]
fn the_nearer_triangle_hides_the_farther_one_whatever_the_face_order() {
    let v = vec![
        [-1.0, -1.0, 0.5],
        [1.0, -1.0, 0.5],
        [0.0, 1.0, 0.5],
        [-1.0, -1.0, -0.5],
        [1.0, -1.0, -0.5],
        [0.0, 1.0, -0.5],
    ];
    let colors = [
        [255, 0, 0],
        [255, 0, 0],
        [255, 0, 0],
        [0, 0, 255],
        [0, 0, 255],
        [0, 0, 255],
    ];
    for faces in [vec![[0, 1, 2], [3, 4, 5]], vec![[3, 4, 5], [0, 1, 2]]] {
        let mesh = TriMesh::new(v.clone(), faces).unwrap();
        let front = render(&mesh, &colors, &flat(64, 64)).unwrap();
        assert_eq!(front.get(32, 36).unwrap(), [255, 0, 0, 255]);
        let back = render(
            &mesh,
            &colors,
            &RenderOptions {
                views: vec![View::BACK],
                ..flat(64, 64)
            },
        )
        .unwrap();
        assert_eq!(back.get(32, 36).unwrap(), [0, 0, 255, 255]);
    }
}

#[test]
fn a_z_up_mesh_renders_like_its_y_up_rotation() {
    let m = tofu_geometry::shapes::bumpy_sphere(2, 3, 5);
    let rotated = TriMesh::new(
        m.vertices().iter().map(|p| UpAxis::Z.to_y_up(*p)).collect(),
        m.faces().to_vec(),
    )
    .unwrap();
    let c: Vec<Rgb> = (0..m.n_vertices()).map(|i| qualitative(i % 7)).collect();
    let o = RenderOptions {
        width: 120,
        height: 80,
        views: vec![View::FRONT, View::new(20.0, 30.0).unwrap()],
        ..Default::default()
    };
    let a = render(
        &m,
        &c,
        &RenderOptions {
            up: UpAxis::Z,
            ..o.clone()
        },
    )
    .unwrap();
    let b = render(&rotated, &c, &o).unwrap();
    assert_eq!(a, b);
}

#[test]
fn the_image_does_not_depend_on_the_thread_count() {
    let mesh = tofu_geometry::shapes::bumpy_sphere(3, 5, 2);
    let f: Vec<f64> = mesh.vertices().iter().map(|p| p[0] * p[2]).collect();
    let o = RenderOptions {
        width: 160,
        height: 120,
        views: vec![View::FRONT, View::SIDE],
        ..Default::default()
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                render_function(&mesh, &f, ColorMap::Diverging, ValueRange::Symmetric, &o).unwrap()
            })
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn a_wireframe_draws_dark_lines() {
    let mesh = tofu_geometry::shapes::icosphere(1);
    let c = vec![[240, 240, 240]; mesh.n_vertices()];
    let o = RenderOptions {
        width: 100,
        height: 100,
        ..Default::default()
    };
    let plain = render(&mesh, &c, &o).unwrap();
    let wired = render(
        &mesh,
        &c,
        &RenderOptions {
            wireframe: Some(Wireframe {
                color: [0, 0, 0],
                half_width: 0.6,
            }),
            ..o
        },
    )
    .unwrap();
    let dark = |im: &Image| im.pixels().iter().filter(|p| p[0] < 80).count();
    assert_eq!(dark(&plain), 0);
    assert!(dark(&wired) > 200, "{}", dark(&wired));
}

#[test]
fn bad_input_is_a_typed_error() {
    let mesh = tofu_geometry::shapes::icosphere(1);
    let n = mesh.n_vertices();
    let c = vec![[0, 0, 0]; n];
    let o = RenderOptions::default();
    let msg = |r: Result<Image, RenderError>| r.unwrap_err().to_string();
    assert!(msg(render(&mesh, &c[..n - 1], &o)).contains("colours for a mesh of"));
    assert!(msg(render_function(
        &mesh,
        &vec![0.0; n + 1],
        ColorMap::Viridis,
        ValueRange::Auto,
        &o
    ))
    .contains("values"));
    let mut f = vec![0.0; n];
    f[3] = f64::NAN;
    assert!(msg(render_function(
        &mesh,
        &f,
        ColorMap::Viridis,
        ValueRange::Auto,
        &o
    ))
    .contains("value 3"));
    for bad in [
        RenderOptions {
            width: 0,
            ..o.clone()
        },
        RenderOptions {
            height: 20000,
            ..o.clone()
        },
        RenderOptions {
            views: vec![],
            ..o.clone()
        },
        RenderOptions {
            supersample: 9,
            ..o.clone()
        },
        RenderOptions {
            ambient: 1.5,
            ..o.clone()
        },
        RenderOptions {
            width: 4096,
            height: 4096,
            supersample: 4,
            ..o.clone()
        },
        RenderOptions {
            views: vec![View {
                azimuth: 0.0,
                elevation: 100.0,
            }],
            ..o.clone()
        },
    ] {
        assert!(matches!(
            render(&mesh, &c, &bad),
            Err(RenderError::InvalidInput(_))
        ));
    }
    let no_faces = TriMesh::new(vec![[0.0; 3], [1.0, 0.0, 0.0]], vec![]).unwrap();
    assert!(msg(render(&no_faces, &[[0; 3]; 2], &o)).contains("no faces"));
    let point = TriMesh::new(vec![[1.0; 3]; 3], vec![[0, 1, 2]]).unwrap();
    assert!(msg(render(&point, &[[0; 3]; 3], &o)).contains("coincide"));
}

/// The obvious rasteriser: for each pixel centre, every face, nearest wins (lower index on ties).
fn reference(mesh: &TriMesh, colors: &[Rgb], o: &RenderOptions) -> Vec<Option<[f64; 3]>> {
    let (c, r) = bounding_sphere(mesh, UpAxis::Y);
    let s = o.width.min(o.height) as f64 / (2.0 * r * (1.0 + o.margin));
    let q: Vec<[f64; 3]> = mesh
        .vertices()
        .iter()
        .map(|p| {
            [
                o.width as f64 / 2.0 + s * (p[0] - c[0]),
                o.height as f64 / 2.0 - s * (p[1] - c[1]),
                -(p[2] - c[2]),
            ]
        })
        .collect();
    let mut out = vec![None; (o.width * o.height) as usize];
    for y in 0..o.height {
        for x in 0..o.width {
            let p = (x as f64 + 0.5, y as f64 + 0.5);
            let mut best: Option<(f64, [f64; 3])> = None;
            for f in mesh.faces() {
                let [a, b, cc] = f.map(|i| q[i]);
                let e = |a: [f64; 3], b: [f64; 3]| {
                    (b[0] - a[0]) * (p.1 - a[1]) - (b[1] - a[1]) * (p.0 - a[0])
                };
                let area = (b[0] - a[0]) * (cc[1] - a[1]) - (b[1] - a[1]) * (cc[0] - a[0]);
                if area.abs() < 1e-12 {
                    continue;
                }
                let w = [e(b, cc) / area, e(cc, a) / area, e(a, b) / area];
                if w.iter().any(|&w| w < 0.0) {
                    continue;
                }
                let z = w[0] * a[2] + w[1] * b[2] + w[2] * cc[2];
                if best.is_none_or(|(bz, _)| z < bz) {
                    let col = [0, 1, 2]
                        .map(|d| (0..3).map(|k| w[k] * colors[f[k]][d] as f64).sum::<f64>());
                    best = Some((z, col));
                }
            }
            out[(y * o.width + x) as usize] = best.map(|b| b.1);
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn the_rasteriser_agrees_with_the_brute_force_reference(
        coords in prop::collection::vec(-1.0f64..1.0, 9..40),
        seed in 0u64..1000,
    ) {
        let n = coords.len() / 3;
        let vertices: Vec<[f64; 3]> = (0..n).map(|i| [coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]]).collect();
        let faces: Vec<[usize; 3]> = (0..n / 3).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
        let mesh = TriMesh::new(vertices, faces).unwrap();
        let colors: Vec<Rgb> = (0..n).map(|i| qualitative(i + seed as usize)).collect();
        let o = RenderOptions { margin: 0.05, ..flat(48, 40) };
        let im = render(&mesh, &colors, &o).unwrap();
        let want = reference(&mesh, &colors, &o);
        let mut mismatched = 0;
        for (px, w) in im.pixels().iter().zip(&want) {
            match w {
                None => if *px != WHITE { mismatched += 1 },
                Some(c) => if (0..3).any(|d| (px[d] as f64 - c[d]).abs() > 1.0) { mismatched += 1 },
            }
        }
        // Samples exactly on an edge or at equal depth can differ by rounding: a handful at most.
        prop_assert!(mismatched <= 4, "{} of {} pixels differ", mismatched, want.len());
    }
}

#[test]
fn the_default_framing_fills_tall_panels_without_clipping() {
    let s = tofu_geometry::shapes::icosphere(3);
    // An ellipsoid three times as tall as it is wide, off the origin.
    let tall = TriMesh::new(
        s.vertices()
            .iter()
            .map(|p| [p[0] + 2.0, 3.0 * p[1] - 1.0, p[2]])
            .collect(),
        s.faces().to_vec(),
    )
    .unwrap();
    for views in [
        vec![View::FRONT],
        vec![View::FRONT, View::new(30.0, 40.0).unwrap(), View::TOP],
    ] {
        let n = views.len() as u32;
        let o = RenderOptions {
            width: 150 * n,
            height: 300,
            views,
            ..Default::default()
        };
        let im = render(&tall, &vec![[90, 90, 90]; tall.n_vertices()], &o).unwrap();
        for k in 0..n as usize {
            let (x0, x1) = o.panel(k);
            let border = (x0..x1)
                .flat_map(|x| [(x, 0), (x, 299)])
                .chain((0..300).flat_map(|y| [(x0, y), (x1 - 1, y)]));
            for (x, y) in border {
                assert_eq!(im.get(x, y), Some(WHITE), "panel {k} clipped at ({x}, {y})");
            }
        }
        // The front view spans most of the height (the sphere framing would use a third of it).
        let rows: Vec<u32> = (0..300)
            .filter(|&y| (0..150).any(|x| im.get(x, y) != Some(WHITE)))
            .collect();
        let span = rows.last().unwrap() - rows[0];
        assert!(span as f64 > 0.85 * 300.0, "front view spans {span} rows");
    }
}
