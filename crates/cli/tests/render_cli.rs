//! `tofu render` and the pictures of the other commands, end to end on procedural meshes; bad input
//! gives one `error:` line, exit code 1 and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tofu_geometry::shapes::bumpy_sphere;
use tofu_render::Image;

fn tofu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .output()
        .expect("the tofu binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write_mesh(dir: &Path, name: &str, seed: u64) -> PathBuf {
    let p = dir.join(name);
    tofu_geometry::io::write_off(&p, &bumpy_sphere(3, 4, seed)).unwrap();
    p
}

fn write_lines<T: std::fmt::Display>(path: &Path, values: &[T]) {
    let text: String = values.iter().map(|v| format!("{v}\n")).collect();
    std::fs::write(path, text).unwrap();
}

fn png(path: &Path) -> Image {
    Image::from_png(&std::fs::read(path).unwrap()).unwrap()
}

const WHITE: [u8; 4] = [255, 255, 255, 255];

#[test]
fn render_draws_a_function_with_the_requested_size_and_views() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 1);
    let mesh = tofu_geometry::io::read_mesh(&m).unwrap();
    let f = dir.path().join("y.txt");
    write_lines(
        &f,
        &mesh.vertices().iter().map(|p| p[1]).collect::<Vec<_>>(),
    );
    let out = dir.path().join("a.png");
    let o = tofu(&[
        "render",
        s(&m),
        "--function",
        s(&f),
        "--width",
        "200",
        "--height",
        "150",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&out);
    assert_eq!((im.width(), im.height()), (200, 150));
    // Top of the silhouette in the middle column: yellow (high y); bottom: purple.
    let col: Vec<u32> = (0..150)
        .filter(|&y| im.get(100, y).unwrap() != WHITE)
        .collect();
    let (top, bottom) = (
        im.get(100, col[2]).unwrap(),
        im.get(100, col[col.len() - 3]).unwrap(),
    );
    assert!(top[1] > 150 && top[2] < 120, "top {top:?}");
    assert!(
        bottom[0] > bottom[1] && bottom[2] > bottom[1],
        "bottom {bottom:?}"
    );
    assert_eq!(im.get(0, 0), Some(WHITE));

    // Several views side by side, default size 450 per view x 600, and the diverging map.
    let out3 = dir.path().join("b.png");
    let o = tofu(&[
        "render",
        s(&m),
        "--function",
        s(&f),
        "--diverging",
        "--view",
        "front",
        "side",
        "30,20",
        "-o",
        s(&out3),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&out3);
    assert_eq!((im.width(), im.height()), (1350, 600));
    assert!(im.distinct_colors() > 100);
    // A colour bar adds 70 rows under the picture.
    let bar = dir.path().join("bar.png");
    let o = tofu(&[
        "render",
        s(&m),
        "--function",
        s(&f),
        "--colorbar",
        "--width",
        "300",
        "--height",
        "200",
        "-o",
        s(&bar),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&bar);
    assert_eq!((im.width(), im.height()), (300, 270));
    // A wireframe darkens some pixels of the plain grey shape.
    let wire = dir.path().join("w.png");
    let o = tofu(&[
        "render",
        s(&m),
        "--wireframe",
        "--supersample",
        "1",
        "--width",
        "200",
        "--height",
        "200",
        "-o",
        s(&wire),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(png(&wire).pixels().iter().filter(|p| p[0] < 70).count() > 100);
    // No function: a grey shape on white.
    let plain = dir.path().join("c.png");
    let o = tofu(&[
        "render",
        s(&m),
        "--transparent",
        "--width",
        "120",
        "--height",
        "120",
        "-o",
        s(&plain),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&plain);
    assert_eq!(im.get(0, 0).unwrap()[3], 0);
    assert_eq!(im.get(60, 60).unwrap()[3], 255);
}

#[test]
fn a_texture_pulled_back_through_the_true_map_of_a_shuffled_copy_looks_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_mesh(dir.path(), "a.off", 2);
    let mesh = tofu_geometry::io::read_mesh(&a).unwrap();
    let n = mesh.n_vertices();
    // New vertex i of b is old vertex order[i]; the map sends old vertex j to its new index.
    let order: Vec<usize> = (0..n).map(|i| (i * 7 + 3) % n).collect();
    assert!(
        !n.is_multiple_of(7),
        "7 and n coprime: the order is a permutation"
    );
    let b_mesh = mesh.permuted(&order).unwrap();
    let b = dir.path().join("b.off");
    tofu_geometry::io::write_off(&b, &b_mesh).unwrap();
    let mut p2p = vec![0usize; n];
    for (new, &old) in order.iter().enumerate() {
        p2p[old] = new;
    }
    let map = dir.path().join("map.txt");
    write_lines(&map, &p2p);
    let out = dir.path().join("t.png");
    let o = tofu(&[
        "render",
        s(&a),
        "--map",
        s(&map),
        "--texture-from",
        s(&b),
        "--width",
        "400",
        "--height",
        "236",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&out);
    assert_eq!((im.width(), im.height()), (400, 236));
    // Below the 36-pixel title strips, the two halves are the same picture.
    let mut covered = 0;
    for y in 36..236 {
        for x in 0..200 {
            assert_eq!(im.get(x, y), im.get(x + 200, y), "pixel ({x}, {y})");
            covered += (im.get(x, y) != Some(WHITE)) as usize;
        }
    }
    assert!(covered > 10_000);
    // A wrong map (everything to vertex 0) gives a different right half.
    write_lines(&map, &vec![0usize; n]);
    let o = tofu(&[
        "render",
        s(&a),
        "--map",
        s(&map),
        "--texture-from",
        s(&b),
        "--width",
        "400",
        "--height",
        "236",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&out);
    assert!((36..236).any(|y| (0..200).any(|x| im.get(x, y) != im.get(x + 200, y))));
}

fn assert_fails(args: &[&str], out: &Path, mention: &str) {
    let o = tofu(args);
    // 1 for a file that cannot be read or used, 2 for an option's value (a usage error; the
    // split is checked by `render_exit_codes_tell_options_from_files`).
    assert!(
        matches!(o.status.code(), Some(1 | 2)),
        "{args:?}: {}",
        stderr(&o)
    );
    let err = stderr(&o);
    assert!(
        err.starts_with("error: ") && err.trim_end().lines().count() == 1,
        "{args:?}: {err}"
    );
    assert!(
        err.contains(mention),
        "{args:?}: {err} should mention {mention}"
    );
    assert!(!out.exists(), "{args:?} left {}", out.display());
}

#[test]
fn bad_input_is_one_error_line_and_no_picture() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 3);
    let n = tofu_geometry::io::read_mesh(&m).unwrap().n_vertices();
    let out = dir.path().join("out.png");
    let short = dir.path().join("short.txt");
    write_lines(&short, &vec![1.0; n - 1]);
    let far = dir.path().join("far.txt");
    let mut p2p: Vec<usize> = (0..n).collect();
    p2p[5] = n + 10;
    write_lines(&far, &p2p);
    let bad_mesh = dir.path().join("bad.off");
    std::fs::write(&bad_mesh, "OFF\n3 1 0\n0 0 0\n1 0 0\n").unwrap();
    assert_fails(
        &["render", s(&m), "--view", "sideways", "-o", s(&out)],
        &out,
        "'sideways'",
    );
    assert_fails(
        &["render", s(&m), "--view", "0,120", "-o", s(&out)],
        &out,
        "'0,120'",
    );
    assert_fails(
        &["render", s(&m), "--function", s(&short), "-o", s(&out)],
        &out,
        "short.txt",
    );
    assert_fails(
        &[
            "render",
            s(&m),
            "--map",
            s(&far),
            "--texture-from",
            s(&m),
            "-o",
            s(&out),
        ],
        &out,
        "far.txt",
    );
    assert_fails(&["render", s(&bad_mesh), "-o", s(&out)], &out, "bad.off");
    assert_fails(&["render", s(&m), "--up", "w", "-o", s(&out)], &out, "--up");
    assert_fails(
        &["render", s(&m), "--width", "0", "-o", s(&out)],
        &out,
        "image size",
    );
    let id = dir.path().join("id.txt");
    write_lines(&id, &(0..n).collect::<Vec<_>>());
    assert_fails(
        &[
            "render",
            s(&m),
            "--map",
            s(&id),
            "--texture-from",
            s(&m),
            "--height",
            "30",
            "-o",
            s(&out),
        ],
        &out,
        "--height 30",
    );
    assert_fails(
        &[
            "render",
            s(&m),
            "--map",
            s(&id),
            "--texture-from",
            s(&m),
            "--texture",
            "plaid",
            "-o",
            s(&out),
        ],
        &out,
        "'plaid'",
    );
    let jpg = dir.path().join("out.jpg");
    assert_fails(&["render", s(&m), "-o", s(&jpg)], &jpg, "out.jpg");
    let plot = dir.path().join("d.pdf");
    assert_fails(
        &["persistence", s(&m), "--hks", "0.01", "--plot", s(&plot)],
        &plot,
        "d.pdf",
    );
    let missing = dir.path().join("no/such/dir/out.png");
    assert_fails(
        &["render", s(&m), "-o", s(&missing)],
        &missing,
        "does not exist",
    );
}

#[test]
fn persistence_plots_its_diagram_as_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 4);
    let p = dir.path().join("d.png");
    let o = tofu(&["persistence", s(&m), "--hks", "0.01", "--plot", s(&p)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&p);
    assert_eq!((im.width(), im.height()), (520, 520));
    assert!(im.distinct_colors() > 20);
    let svg = dir.path().join("d.svg");
    let o = tofu(&[
        "persistence",
        s(&m),
        "--hks",
        "0.01",
        "--sublevel",
        "--plot",
        s(&svg),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("sub-level") && text.contains("a.off"));
}

#[test]
fn simplify_and_align_render_before_after_and_diagrams() {
    let dir = tempfile::tempdir().unwrap();
    let m1 = write_mesh(dir.path(), "a.off", 5);
    let m2 = write_mesh(dir.path(), "b.off", 6);
    let fig = dir.path().join("simplify.png");
    let out = dir.path().join("s.txt");
    let o = tofu(&[
        "simplify",
        s(&m1),
        "--hks",
        "0.01",
        "--keep",
        "2",
        "-k",
        "20",
        "--max-iter",
        "60",
        "-o",
        s(&out),
        "--render",
        s(&fig),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&fig);
    // Two mesh panels (520 wide), the diagram (516) and the energy (520), 516 high.
    assert_eq!((im.width(), im.height()), (2 * 520 + 516 + 520, 516));
    assert!(im.distinct_colors() > 200);
    let fig2 = dir.path().join("align.png");
    let out2 = dir.path().join("a.txt");
    let o = tofu(&[
        "align",
        s(&m1),
        "hks:0.01",
        s(&m2),
        "hks:0.01",
        "-k",
        "20",
        "--max-iter",
        "40",
        "-o",
        s(&out2),
        "--render",
        s(&fig2),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = png(&fig2);
    assert_eq!((im.width(), im.height()), (3 * 520 + 516 + 520, 516));
    // --render must be a PNG, checked before the work.
    let svg = dir.path().join("x.svg");
    let out3 = dir.path().join("x.txt");
    assert_fails(
        &[
            "simplify",
            s(&m1),
            "--hks",
            "0.01",
            "-o",
            s(&out3),
            "--render",
            s(&svg),
        ],
        &out3,
        "x.svg",
    );
}

#[test]
fn eval_plots_the_cumulative_error_curve() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 7);
    let n = tofu_geometry::io::read_mesh(&m).unwrap().n_vertices();
    let map = dir.path().join("id.txt");
    write_lines(&map, &(0..n).collect::<Vec<_>>());
    let svg = dir.path().join("curve.svg");
    let o = tofu(&["eval", s(&m), s(&m), "--map", s(&map), "--plot", s(&svg)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("id.txt (mean 0.0000)") && text.contains("geodesic error threshold"));
    let p = dir.path().join("curve.png");
    let o = tofu(&["eval", s(&m), s(&m), "--map", s(&map), "--plot", s(&p)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(png(&p).width(), 600);
}

/// Bad option values are usage errors (exit 2, as clap's refusals); unreadable files exit 1.
#[test]
fn render_exit_codes_tell_options_from_files() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.off");
    tofu_geometry::io::write_off(&m, &tofu_geometry::shapes::icosphere(1)).unwrap();
    let out = dir.path().join("r.png");
    for (args, code) in [
        (vec!["--width", "0"], 2),
        (vec!["--view", "sideways"], 2),
        (vec!["--range=1,nan"], 2),
        (vec!["--function", "missing.txt"], 1),
    ] {
        let mut full = vec!["render", s(&m), "-o", s(&out)];
        full.extend(args.iter());
        let o = tofu(&full);
        assert_eq!(o.status.code(), Some(code), "{full:?}: {}", stderr(&o));
    }
    let o = tofu(&["render", s(&m), "-o", s(&dir.path().join("r.jpg"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = tofu(&["render", s(&dir.path().join("none.off")), "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!out.exists());
}
