//! `tofu render` at the edges (issue 15): colour ranges whose width overflows, degenerate and
//! non-finite ranges and values, extreme meshes, every numeric option at and beyond its limits,
//! output formats, outputs that are inputs, special files. Each bad case exits 1 with one
//! `error:` line naming the option or file and leaves no file behind; each run is bounded in
//! time, so a hang fails instead of stalling the suite.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use tofu_geometry::TriMesh;
use tofu_render::Image;

/// Seconds one run of the binary may take (each takes well under a second).
const BOUND: Duration = Duration::from_secs(60);

/// Run `tofu ARGS` in `dir`; kill it and fail if it does not end within [`BOUND`].
fn tofu_in(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the tofu binary runs");
    let (mut out, mut err) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        out.read_to_end(&mut v).unwrap();
        v
    });
    let err_reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        err.read_to_end(&mut v).unwrap();
        v
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > BOUND {
            let _ = child.kill();
            let _ = child.wait();
            panic!("tofu {args:?} did not end within {BOUND:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Output {
        status,
        stdout: reader.join().unwrap(),
        stderr: err_reader.join().unwrap(),
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A folder with a small closed mesh `m.off` (an octahedron-like bumpy sphere), its height as
/// `f.txt`, and nothing else.
struct Case {
    dir: tempfile::TempDir,
    n: usize,
}

impl Case {
    fn new() -> Case {
        let dir = tempfile::tempdir().unwrap();
        let mesh = tofu_geometry::shapes::bumpy_sphere(2, 3, 7);
        tofu_geometry::io::write_off(&dir.path().join("m.off"), &mesh).unwrap();
        let f: Vec<f64> = mesh.vertices().iter().map(|p| p[1]).collect();
        write_values(&dir.path().join("f.txt"), &f);
        Case {
            dir,
            n: mesh.n_vertices(),
        }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn mesh(&self) -> TriMesh {
        tofu_geometry::io::read_mesh(&self.path("m.off")).unwrap()
    }

    fn run(&self, args: &[&str]) -> Output {
        tofu_in(self.dir.path(), args)
    }

    /// `tofu render m.off ARGS` must fail: exit 1 or 2, one `error:` line containing every one of
    /// `mentions`, and no new file in the folder (inputs unchanged).
    fn fails(&self, args: &[&str], mentions: &[&str]) {
        let before: Vec<(String, Vec<u8>)> = listing(self.dir.path())
            .into_iter()
            .map(|n| {
                let bytes = std::fs::read(self.path(&n)).unwrap_or_default();
                (n, bytes)
            })
            .collect();
        let mut full = vec!["render", "m.off"];
        full.extend_from_slice(args);
        let o = self.run(&full);
        let err = stderr(&o);
        // 2 for an option's value, 1 for a file (render_cli.rs checks the split).
        assert!(matches!(o.status.code(), Some(1 | 2)), "{full:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.trim_end().lines().count() == 1,
            "{full:?}: not one error line: {err}"
        );
        for m in mentions {
            assert!(
                err.contains(m),
                "{full:?}: '{}' should mention '{m}'",
                err.trim_end()
            );
        }
        let after: Vec<(String, Vec<u8>)> = listing(self.dir.path())
            .into_iter()
            .map(|n| {
                let bytes = std::fs::read(self.path(&n)).unwrap_or_default();
                (n, bytes)
            })
            .collect();
        assert!(
            before == after,
            "{full:?} changed the folder: {:?}",
            listing(self.dir.path())
        );
    }

    /// `tofu render m.off ARGS -o NAME` must succeed; the picture it wrote.
    fn picture(&self, args: &[&str], name: &str) -> Image {
        let mut full = vec!["render", "m.off"];
        full.extend_from_slice(args);
        full.extend_from_slice(&["-o", name]);
        let o = self.run(&full);
        assert!(o.status.success(), "{full:?}: {}", stderr(&o));
        Image::from_png(&std::fs::read(self.path(name)).unwrap()).unwrap()
    }
}

fn write_values(path: &Path, values: &[f64]) {
    let text: String = values.iter().map(|v| format!("{v:e}\n")).collect();
    std::fs::write(path, text).unwrap();
}

/// `2^k`, exact over the whole range of exponents.
fn pow2(k: i32) -> f64 {
    (k as f64).exp2()
}

#[test]
fn the_issue_range_draws_a_picture_with_its_colour_bar() {
    // `--range=-1e308,1e308 --colorbar` never returned.
    let c = Case::new();
    let im = c.picture(
        &["--function", "f.txt", "--range=-1e308,1e308", "--colorbar"],
        "r.png",
    );
    assert_eq!((im.width(), im.height()), (450, 670));
    // The function (|f| <= 1.2) is the middle of that range: every drawn vertex is viridis(0.5)
    // shaded; the bar runs from viridis(0) to viridis(1).
    let bar_row: Vec<[u8; 4]> = (0..450).map(|x| im.get(x, 610).unwrap()).collect();
    let near = |p: [u8; 4], c: [u8; 3]| (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= 4);
    assert!(bar_row[..60]
        .iter()
        .any(|&p| near(p, tofu_render::viridis(0.0))));
    assert!(bar_row[390..]
        .iter()
        .any(|&p| near(p, tofu_render::viridis(1.0))));
    let centre = im.get(225, 300).unwrap();
    let mid = tofu_render::viridis(0.5);
    // Shading only darkens: the hue is that of viridis(0.5), green-blue with g > b > r.
    assert!(
        centre[1] > centre[2] && centre[2] > centre[0],
        "{centre:?} vs {mid:?}"
    );
    // The other overflowing ranges.
    for range in [
        "--range=-1.7976931348623157e308,1.7976931348623157e308",
        "--range=0,1.7976931348623157e308",
        "--range=1,1.0000000000000002",
        "--range=-1e-310,1e-310",
    ] {
        let im = c.picture(&["--function", "f.txt", range, "--colorbar"], "r.png");
        assert_eq!((im.width(), im.height()), (450, 670), "{range}");
    }
}

#[test]
fn functions_whose_range_overflows_colour_as_their_scaled_copies() {
    let c = Case::new();
    let f: Vec<f64> = std::fs::read_to_string(c.path("f.txt"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let m = f.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // Dyadic values k / 1024 in [-1, 1], scaled by 2^1023 (max - min overflows) and by 2^-1060
    // (subnormal, still exact): every position (v - lo) / (hi - lo) is that of the unit copy, and
    // so is every colour.
    let mut unit: Vec<f64> = f
        .iter()
        .map(|v| (v / m * 1024.0).round() / 1024.0)
        .collect();
    // Both ends of [-1, 1] present, so that max - min = 2^1024 overflows for the Auto range too.
    let (lo, hi) = (0..unit.len()).fold((0, 0), |(l, h), i| {
        (
            if unit[i] < unit[l] { i } else { l },
            if unit[i] > unit[h] { i } else { h },
        )
    });
    unit[lo] = -1.0;
    unit[hi] = 1.0;
    let big: Vec<f64> = unit.iter().map(|v| v * pow2(1023)).collect();
    let tiny: Vec<f64> = unit.iter().map(|v| v * pow2(-1060)).collect();
    write_values(&c.path("unit.txt"), &unit);
    write_values(&c.path("big.txt"), &big);
    write_values(&c.path("tiny.txt"), &tiny);
    let size = ["--width", "160", "--height", "120"];
    for extra in [&[][..], &["--diverging"][..]] {
        let pic = |name: &str| {
            let mut a = vec!["--function", name];
            a.extend_from_slice(&size);
            a.extend_from_slice(extra);
            c.picture(&a, "out.png")
        };
        let reference = pic("unit.txt");
        assert!(reference.distinct_colors() > 50);
        assert!(
            pic("big.txt") == reference,
            "{extra:?}: 2^1023 copy differs"
        );
        assert!(
            pic("tiny.txt") == reference,
            "{extra:?}: 2^-1060 copy differs"
        );
    }
}

#[test]
fn constant_functions_of_any_magnitude_take_the_centre_colour() {
    let c = Case::new();
    let size = ["--width", "120", "--height", "100"];
    let mut reference = None;
    for v in [0.0, 1e308, -1e308, 1e-310] {
        write_values(&c.path("const.txt"), &vec![v; c.n]);
        let mut a = vec!["--function", "const.txt"];
        a.extend_from_slice(&size);
        let im = c.picture(&a, "out.png");
        match &reference {
            None => reference = Some(im),
            Some(r) => assert!(im == *r, "constant {v:e} differs from constant 0"),
        }
    }
    // With a colour bar too.
    write_values(&c.path("const.txt"), &vec![1e308; c.n]);
    let im = c.picture(&["--function", "const.txt", "--colorbar"], "out.png");
    assert_eq!((im.width(), im.height()), (450, 670));
}

#[test]
fn bad_ranges_and_values_are_one_error_naming_the_option_or_file() {
    let c = Case::new();
    let out = ["-o", "r.png"];
    let with = |extra: &[&'static str]| {
        let mut a = vec!["--function", "f.txt", "--colorbar"];
        a.extend_from_slice(extra);
        a.extend_from_slice(&out);
        a
    };
    c.fails(
        &with(&["--range", "1,1"]),
        &["--range '1,1'", "LO must be below HI"],
    );
    c.fails(&with(&["--range", "2,1"]), &["--range '2,1'", "below"]);
    c.fails(&with(&["--range", "nan,1"]), &["--range 'nan,1'", "finite"]);
    c.fails(&with(&["--range=-inf,1"]), &["--range '-inf,1'", "finite"]);
    c.fails(
        &with(&["--range", "0,1e400"]),
        &["--range '0,1e400'", "finite"],
    );
    c.fails(&with(&["--range", "0;1"]), &["--range '0;1'", "LO,HI"]);
    let mut f: Vec<String> = std::fs::read_to_string(c.path("f.txt"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    for bad in ["nan", "inf", "-inf", "1e400"] {
        f[3] = bad.into();
        std::fs::write(c.path("bad.txt"), f.join("\n")).unwrap();
        c.fails(
            &["--function", "bad.txt", "-o", "r.png"],
            &["bad.txt", "line 4"],
        );
        c.fails(
            &["--function", "bad.txt", "--range", "0,1", "-o", "r.png"],
            &["bad.txt", "line 4"],
        );
    }
    f[3] = "0.5".into();
    std::fs::write(c.path("short.txt"), f[..5].join("\n")).unwrap();
    c.fails(
        &["--function", "short.txt", "-o", "r.png"],
        &["short.txt", "5 values", &format!("{} vertices", c.n)],
    );
}

#[test]
fn output_formats_are_png_or_svg_and_the_messages_say_so() {
    let c = Case::new();
    // The message lists what is accepted, and .svg is one of them.
    c.fails(&["-o", "r.jpg"], &["r.jpg", ".png or .svg", "'.jpg'"]);
    c.fails(&["-o", "r"], &["-o r", ".png or .svg"]);
    c.fails(&["-o", "r.PDF"], &["'.PDF'"]);
    let o = c.run(&[
        "render", "m.off", "--width", "64", "--height", "48", "-o", "r.svg",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(c.path("r.svg")).unwrap();
    assert!(svg.starts_with("<?xml") && svg.contains("<svg") && svg.contains("width=\"64\""));
    let start = svg.find("href=\"data:image/png;base64,").unwrap() + 28;
    let end = start + svg[start..].find('"').unwrap();
    let png = Image::from_png(&base64_decode(&svg[start..end])).unwrap();
    assert_eq!((png.width(), png.height()), (64, 48));
    let direct = c.picture(&["--width", "64", "--height", "48"], "r.png");
    assert!(png == direct, "the SVG holds the same picture as the PNG");
    // The figures of simplify/align are PNG only, and say so.
    let o = c.run(&[
        "simplify", "m.off", "--hks", "0.01", "-o", "s.txt", "--render", "s.svg",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("s.svg: this figure is written as .png only"),
        "{}",
        stderr(&o)
    );
}

fn base64_decode(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let bytes: Vec<u8> = s.bytes().filter(|&c| c != b'=').map(val).collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (i, &b) in chunk.iter().enumerate() {
            n |= (b as u32) << (18 - 6 * i);
        }
        for i in 0..chunk.len() - 1 {
            out.push((n >> (16 - 8 * i)) as u8);
        }
    }
    out
}

#[test]
fn sizes_and_counts_at_and_beyond_their_limits() {
    let c = Case::new();
    c.fails(
        &["--width", "0", "-o", "r.png"],
        &["--width 0", "image size"],
    );
    c.fails(&["--height", "0", "-o", "r.png"], &["--height 0", "16384"]);
    c.fails(
        &["--width", "16385", "-o", "r.png"],
        &["--width 16385", "16384"],
    );
    c.fails(&["--height", "16385", "-o", "r.png"], &["--height 16385"]);
    c.fails(
        &["--width", "4294967295", "-o", "r.png"],
        &["--width 4294967295"],
    );
    c.fails(
        &["--supersample", "0", "-o", "r.png"],
        &["--supersample 0", "1 to 4"],
    );
    c.fails(&["--supersample", "5", "-o", "r.png"], &["--supersample 5"]);
    // The sample budget (width x height x supersample^2 <= 2^26) is named.
    c.fails(
        &[
            "--width",
            "16384",
            "--height",
            "8192",
            "--supersample",
            "1",
            "-o",
            "r.png",
        ],
        &["--width 16384", "--height 8192", "67108864"],
    );
    c.fails(
        &["--width", "8192", "--height", "8192", "-o", "r.png"],
        &["--supersample 2", "67108864"],
    );
    // Many views at the default width.
    let views: Vec<&str> = std::iter::repeat_n("front", 37).collect();
    let mut a = vec!["--view"];
    a.extend_from_slice(&views);
    a.extend_from_slice(&["-o", "r.png"]);
    c.fails(&a, &["default width 16650", "16384"]);
    c.fails(
        &["--view", "front", "side", "--width", "1", "-o", "r.png"],
        &["--width 1", "2 panels"],
    );
    // The colour bar's own limits: the output has the size asked for, or an error.
    c.fails(
        &[
            "--function",
            "f.txt",
            "--colorbar",
            "--width",
            "100",
            "-o",
            "r.png",
        ],
        &["--width 100", "colour bar", "160"],
    );
    c.fails(
        &[
            "--function",
            "f.txt",
            "--colorbar",
            "--height",
            "16384",
            "-o",
            "r.png",
        ],
        &["--height 16384", "--colorbar", "16454"],
    );
    // With a map: two shapes, each needs a pixel; titles need room.
    let id: String = (0..c.n).map(|i| format!("{i}\n")).collect();
    std::fs::write(c.path("id.txt"), id).unwrap();
    let map = ["--map", "id.txt", "--texture-from", "m.off"];
    let with_map = |extra: &[&'static str]| {
        let mut v = map.to_vec();
        v.extend_from_slice(extra);
        v.extend_from_slice(&["-o", "r.png"]);
        v
    };
    c.fails(&with_map(&["--width", "1"]), &["--width 1", "2 panels"]);
    c.fails(&with_map(&["--width", "0"]), &["--width 0"]);
    c.fails(&with_map(&["--height", "36"]), &["--height 36", "titles"]);
    c.fails(&with_map(&["--squares", "0"]), &["--squares 0", "1048576"]);
    c.fails(
        &with_map(&["--squares", "18446744073709551615"]),
        &["--squares 18446744073709551615"],
    );
    c.fails(
        &with_map(&["--texture", "plaid"]),
        &["--texture", "'plaid'"],
    );
    // At the limits, pictures of the size asked for.
    let im = c.picture(
        &["--width", "1", "--height", "1", "--supersample", "4"],
        "r.png",
    );
    assert_eq!((im.width(), im.height()), (1, 1));
    let im = c.picture(
        &["--width", "16384", "--height", "8", "--supersample", "1"],
        "r.png",
    );
    assert_eq!((im.width(), im.height()), (16384, 8));
    let mut v = map.to_vec();
    v.extend_from_slice(&["--width", "3", "--height", "37", "--squares", "1048576"]);
    let im = c.picture(&v, "r.png");
    assert_eq!((im.width(), im.height()), (2, 37));
}

#[test]
fn views_must_be_finite_angles() {
    let c = Case::new();
    for (v, why) in [
        ("nan,0", "finite"),
        ("inf,0", "finite"),
        ("0,-inf", "finite"),
        ("1e400,0", "finite"),
        ("0,91", "[-90, 90]"),
        ("0,-90.5", "[-90, 90]"),
        ("sideways", "expected"),
        ("30", "expected"),
    ] {
        c.fails(
            &["--view", v, "-o", "r.png"],
            &["--view", &format!("'{v}'"), why],
        );
    }
    let im = c.picture(
        &[
            "--view",
            "1e300,90",
            "--view=-720,-90",
            "--width",
            "80",
            "--height",
            "40",
        ],
        "r.png",
    );
    assert_eq!((im.width(), im.height()), (80, 40));
}

#[test]
fn meshes_that_cannot_be_drawn_name_their_file_and_extreme_ones_draw() {
    let c = Case::new();
    std::fs::write(c.path("empty.off"), "OFF\n0 0 0\n").unwrap();
    std::fs::write(c.path("nofaces.off"), "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n").unwrap();
    std::fs::write(
        c.path("point.off"),
        "OFF\n3 1 0\n2 2 2\n2 2 2\n2 2 2\n3 0 1 2\n",
    )
    .unwrap();
    for (name, why) in [
        ("empty.off", "no vertices"),
        ("nofaces.off", "no faces"),
        ("point.off", "coincide"),
    ] {
        let o = c.run(&["render", name, "-o", "r.png"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(
            err.starts_with(&format!("error: {name}: ")) && err.contains(why),
            "{err}"
        );
        assert!(!c.path("r.png").exists());
    }
    // The mesh scaled by 2^1000 and 2^-1040 (subnormal coordinates): the same picture. The
    // vertices are dyadic (k / 2^20) so that both scalings are exact.
    let mesh = c.mesh();
    let dyadic: Vec<[f64; 3]> = mesh
        .vertices()
        .iter()
        .map(|p| p.map(|x| (x * pow2(20)).round() * pow2(-20)))
        .collect();
    write_off(&c.path("d.off"), &dyadic, mesh.faces());
    let o = c.run(&[
        "render", "d.off", "--width", "100", "--height", "90", "-o", "d.png",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = Image::from_png(&std::fs::read(c.path("d.png")).unwrap()).unwrap();
    assert!(reference.distinct_colors() > 20);
    for k in [1000, -1040] {
        let scaled: Vec<[f64; 3]> = dyadic.iter().map(|p| p.map(|x| x * pow2(k))).collect();
        write_off(&c.path("s.off"), &scaled, mesh.faces());
        let back = tofu_geometry::io::read_mesh(&c.path("s.off")).unwrap();
        assert_eq!(back.vertices(), &scaled[..], "2^{k}: exact in the file");
        let o = c.run(&[
            "render", "s.off", "--width", "100", "--height", "90", "-o", "s.png",
        ]);
        assert!(o.status.success(), "2^{k}: {}", stderr(&o));
        let im = Image::from_png(&std::fs::read(c.path("s.png")).unwrap()).unwrap();
        assert!(im == reference, "2^{k}: the picture differs");
    }
}

/// An OFF file with every coordinate in its shortest exact form.
fn write_off(path: &Path, vertices: &[[f64; 3]], faces: &[[usize; 3]]) {
    let mut s = format!("OFF\n{} {} 0\n", vertices.len(), faces.len());
    for p in vertices {
        s.push_str(&format!("{:e} {:e} {:e}\n", p[0], p[1], p[2]));
    }
    for f in faces {
        s.push_str(&format!("3 {} {} {}\n", f[0], f[1], f[2]));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn outputs_are_never_inputs_and_special_files_are_written_through() {
    let c = Case::new();
    // A link named like a picture that points at the mesh, a hard link, a function named .png.
    std::os::unix::fs::symlink(c.path("m.off"), c.path("link.png")).unwrap();
    std::fs::hard_link(c.path("m.off"), c.path("hard.png")).unwrap();
    std::fs::copy(c.path("f.txt"), c.path("f.png")).unwrap();
    let mesh_bytes = std::fs::read(c.path("m.off")).unwrap();
    c.fails(&["-o", "link.png"], &["link.png", "input"]);
    c.fails(&["-o", "hard.png"], &["hard.png", "input"]);
    c.fails(&["--function", "f.png", "-o", "f.png"], &["f.png", "input"]);
    let id: String = (0..c.n).map(|i| format!("{i}\n")).collect();
    std::fs::write(c.path("map.png"), id).unwrap();
    c.fails(
        &[
            "--map",
            "map.png",
            "--texture-from",
            "m.off",
            "-o",
            "map.png",
        ],
        &["map.png", "input"],
    );
    assert_eq!(std::fs::read(c.path("m.off")).unwrap(), mesh_bytes);
    // No folder, a folder as the output.
    c.fails(
        &["-o", "no/such/r.png"],
        &["no/such/r.png", "does not exist"],
    );
    std::fs::create_dir(c.path("d.png")).unwrap();
    c.fails(&["-o", "d.png"], &["d.png"]);
    // A link to /dev/null stays a link, /dev/null a device.
    std::os::unix::fs::symlink("/dev/null", c.path("null.png")).unwrap();
    let o = c.run(&["render", "m.off", "-o", "null.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(c.path("null.png"))
        .unwrap()
        .file_type()
        .is_symlink());
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    // Standard output without an extension: the PNG on stdout, the note on stderr.
    let o = c.run(&[
        "render",
        "m.off",
        "--width",
        "50",
        "--height",
        "40",
        "-o",
        "/dev/stdout",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let im = Image::from_png(&o.stdout).unwrap();
    assert_eq!((im.width(), im.height()), (50, 40));
    assert!(stderr(&o).contains("wrote /dev/stdout"), "{}", stderr(&o));
}

/// Append an option and its value.
fn push(args: &mut Vec<String>, option: &str, value: &str) {
    args.push(option.into());
    args.push(value.into());
}

/// A deterministic generator (64-bit LCG, high bits) for the random command lines below.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }

    fn pick<'a>(&mut self, options: &[&'a str]) -> &'a str {
        options[self.next() as usize % options.len()]
    }

    /// A value from `valid` three times in four, else one from `edge`.
    fn edge<'a>(&mut self, valid: &[&'a str], edge: &[&'a str]) -> &'a str {
        if self.next().is_multiple_of(4) {
            self.pick(edge)
        } else {
            self.pick(valid)
        }
    }
}

/// Random command lines drawn from each option's domain and its edges: every run ends within the
/// bound, and either succeeds with a PNG of the announced size or exits 1 (bad value) or 2
/// (unparsable) with one `error:` line and no file written.
#[test]
fn random_command_lines_end_in_a_picture_or_one_error_and_no_file() {
    let c = Case::new();
    let id: String = (0..c.n).map(|i| format!("{i}\n")).collect();
    std::fs::write(c.path("id.txt"), id).unwrap();
    let f: Vec<f64> = std::fs::read_to_string(c.path("f.txt"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    write_values(
        &c.path("big.txt"),
        &f.iter().map(|v| v * 1e308).collect::<Vec<_>>(),
    );
    write_values(&c.path("const.txt"), &vec![-1e308; c.n]);
    let mut rng = Lcg(15);
    let cases = 60;
    let (mut ok, mut failed) = (0, 0);
    for _ in 0..cases {
        let mut args: Vec<String> = vec!["render".into(), "m.off".into()];
        let function = !rng.next().is_multiple_of(3);
        if function {
            push(
                &mut args,
                "--function",
                rng.pick(&["f.txt", "big.txt", "const.txt"]),
            );
            if rng.next().is_multiple_of(2) {
                let r = rng.edge(
                    &[
                        "-1e308,1e308",
                        "0,1",
                        "-1.7976931348623157e308,1.7976931348623157e308",
                        "1,1.0000000000000002",
                        "5e-324,1e-323",
                    ],
                    &["1,1", "nan,1", "0,inf"],
                );
                args.push(format!("--range={r}"));
            }
            if rng.next().is_multiple_of(2) {
                args.push("--colorbar".into());
            }
            if rng.next().is_multiple_of(3) {
                args.push("--diverging".into());
            }
        } else if rng.next().is_multiple_of(2) {
            push(&mut args, "--map", "id.txt");
            push(&mut args, "--texture-from", "m.off");
            push(
                &mut args,
                "--squares",
                rng.edge(&["1", "10", "1048576"], &["0", "1048577"]),
            );
            push(
                &mut args,
                "--texture",
                rng.edge(&["checker-xyz", "xyz", "checker"], &["plaid"]),
            );
        }
        if rng.next().is_multiple_of(2) {
            push(
                &mut args,
                "--width",
                rng.edge(
                    &["2", "160", "300", "451"],
                    &["0", "1", "159", "16385", "-1"],
                ),
            );
        }
        if rng.next().is_multiple_of(2) {
            push(
                &mut args,
                "--height",
                rng.edge(
                    &["1", "37", "120", "333"],
                    &["0", "36", "16384", "99999999999"],
                ),
            );
        }
        if rng.next().is_multiple_of(2) {
            push(
                &mut args,
                "--supersample",
                rng.edge(&["1", "2", "4"], &["0", "5"]),
            );
        }
        if rng.next().is_multiple_of(2) {
            push(
                &mut args,
                "--view",
                rng.edge(
                    &["front", "top", "30,20", "0,90", "-1e300,-90"],
                    &["nan,0", "0,90.001", "inf,1"],
                ),
            );
        }
        if rng.next().is_multiple_of(4) {
            push(&mut args, "--up", rng.edge(&["x", "Z", "y"], &["w"]));
        }
        let name = rng.edge(&["out.png", "out.svg", "OUT.PNG"], &["out.jpg", "out"]);
        push(&mut args, "-o", name);
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = c.run(&argv);
        let err = stderr(&o);
        let out = c.path(name);
        match o.status.code() {
            Some(0) => {
                ok += 1;
                let text = String::from_utf8_lossy(&o.stdout);
                let size = text
                    .trim()
                    .rsplit_once('(')
                    .map(|(_, s)| s.trim_end_matches(')').to_string())
                    .unwrap();
                let bytes = std::fs::read(&out).unwrap();
                let im = if name.ends_with(".svg") {
                    let s = String::from_utf8(bytes).unwrap();
                    let start = s.find("base64,").unwrap() + 7;
                    let end = start + s[start..].find('"').unwrap();
                    Image::from_png(&base64_decode(&s[start..end])).unwrap()
                } else {
                    Image::from_png(&bytes).unwrap()
                };
                assert_eq!(
                    format!("{} x {}", im.width(), im.height()),
                    size,
                    "{argv:?}"
                );
                std::fs::remove_file(&out).unwrap();
            }
            Some(1) | Some(2) => {
                failed += 1;
                assert!(err.starts_with("error: "), "{argv:?}: {err}");
                if o.status.code() == Some(1) {
                    assert_eq!(err.trim_end().lines().count(), 1, "{argv:?}: {err}");
                }
                assert!(!out.exists(), "{argv:?} left {name}");
            }
            other => panic!("{argv:?}: exit {other:?}: {err}"),
        }
        let left: Vec<String> = listing(c.dir.path())
            .into_iter()
            .filter(|n| n.starts_with('.') || n.to_lowercase().starts_with("out"))
            .collect();
        assert!(left.is_empty(), "{argv:?} left {left:?}");
    }
    eprintln!("{cases} random command lines: {ok} pictures, {failed} errors");
    assert_eq!(ok + failed, cases);
    assert!(
        ok > 3 && failed > 3,
        "{ok} pictures, {failed} errors: the draw covers both"
    );
}
