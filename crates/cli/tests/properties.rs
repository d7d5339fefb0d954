//! Property tests of the `tofu` binary, one per command (issue 15, item 3).
//!
//! Each case draws an argument vector from every option's domain and its edges (0, 1, huge
//! numbers, negative, NaN, infinities, empty strings, unknown names, missing paths, a folder, an
//! input given as output, `/dev/null`, nested missing folders) over small procedural meshes
//! (icospheres and bumpy spheres of 12 to 162 vertices as OFF, PLY and OBJ) and small function,
//! diagram, map, landmark and dataset files, valid and broken, all written into a temporary
//! folder the command runs in. Every run must end within [`TIMEOUT`] in one of two ways:
//!
//! * **success** (exit 0): every output the command line names exists and parses (matrices of the
//!   right shape with finite values, diagrams with the filtration's order, CSV with its header,
//!   PNG and SVG by their first bytes, JSON), nothing else in the folder appeared or changed, and
//!   no input changed;
//! * **failure** (exit 1 or 2): exactly one line of standard error starts with `error:`, none says
//!   `panicked` or `RUST_BACKTRACE`, and the folder is exactly as before (temporaries included).
//!
//! Cases come in three kinds, drawn per case: *valid* (every value from its option's domain: the
//! run must succeed), *one edge* (a valid case with one value swapped for an edge: a value that
//! must be refused must fail, the error line must name the option, its value or the file, and a
//! value outside its option's domain whatever the input must exit with 2), and *random* (every
//! value an edge with probability 0.3: only the two outcomes above are checked).
//!
//! `TOFU_PROPERTY_CASES=N` sets the number of cases of each light command (default
//! [`DEFAULT_CASES`], sized for `.ci/run`: the whole file in under a minute on two cores in the
//! dev profile); the heavy ones (`match`, `bench`, `align`, `simplify`) run half as many.
//! `TOFU_PROPERTY_SEED=S` changes the seed (the default is fixed, so failures reproduce);
//! `TOFU_PROPERTY_KEEP=1` keeps each command's folder and prints where it is, so that a failing
//! argument vector (printed relative to that folder) can be run again by hand. The child runs
//! under `ulimit -v` ([`MEMORY_KB`]), so a runaway allocation fails the case instead of the
//! machine.
//!
//! What the properties found is kept as named cases at the end of the file; findings reported to
//! other owners and still open are listed in [`KNOWN_OPEN`] (`TOFU_PROPERTY_STRICT=1` fails on
//! them too).

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cell::Cell;
use std::collections::BTreeMap;
use std::hash::{Hash, Hasher};
use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tofu_geometry::io::{write_obj, write_off, write_ply, PlyFormat, VertexAttributes};
use tofu_geometry::shapes::{bumpy_sphere, icosphere};

/// A run that takes longer than this is killed and fails its case.
const TIMEOUT: Duration = Duration::from_secs(20);
/// Address-space limit of a run, in KiB (`ulimit -v`).
const MEMORY_KB: u64 = 3_000_000;
/// Cases per light command when `TOFU_PROPERTY_CASES` is not set.
const DEFAULT_CASES: usize = 200;
/// The seed when `TOFU_PROPERTY_SEED` is not set.
const DEFAULT_SEED: u64 = 15;

// ---------------------------------------------------------------------------------------------
// Running the binary

/// What a run of the binary did.
struct Run {
    /// Exit code; `None` if killed by a signal (or by the time limit).
    code: Option<i32>,
    stdout: String,
    stderr: String,
    timed_out: bool,
    seconds: f64,
}

/// Run `tofu args` in `dir` with [`TIMEOUT`] and [`MEMORY_KB`], capturing both streams.
fn run_tofu(dir: &Path, args: &[String]) -> Run {
    let start = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sh runs");
    let reader = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            String::from_utf8_lossy(&v).into_owned()
        })
    };
    let out = reader(Box::new(child.stdout.take().unwrap()));
    let err = reader(Box::new(child.stderr.take().unwrap()));
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Run {
        code: status.code(),
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
        timed_out,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// One entry of a folder's listing.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Entry {
    Dir,
    /// Length and hash of the contents.
    File(u64, u64),
    /// A link (its target) or a special file.
    Other(String),
}

/// Every path under `root` (relative, `/`-separated), recursively, links not followed.
fn snapshot(root: &Path) -> BTreeMap<String, Entry> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Entry>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap())
            .collect();
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            if meta.is_dir() {
                out.insert(rel, Entry::Dir);
                walk(root, &p, out);
            } else if meta.is_file() {
                let bytes = std::fs::read(&p).unwrap();
                let mut h = std::collections::hash_map::DefaultHasher::new();
                bytes.hash(&mut h);
                out.insert(rel, Entry::File(bytes.len() as u64, h.finish()));
            } else {
                let target = std::fs::read_link(&p).map_or_else(
                    |_| "special".to_string(),
                    |t| t.to_string_lossy().into_owned(),
                );
                out.insert(rel, Entry::Other(target));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

// ---------------------------------------------------------------------------------------------
// The fixture: meshes and files, valid and broken

/// A mesh file of the fixture.
#[derive(Debug, Clone)]
struct MeshFile {
    name: &'static str,
    n: usize,
}

const fn mesh_file(name: &'static str, n: usize) -> MeshFile {
    MeshFile { name, n }
}

/// The valid meshes (12 to 162 vertices; the 162-vertex ones share one connectivity).
const MESHES: [MeshFile; 6] = [
    mesh_file("ico0.off", 12),
    mesh_file("ico1.ply", 42),
    mesh_file("bumpy1.obj", 42),
    mesh_file("ico2.obj", 162),
    mesh_file("bumpy2.off", 162),
    mesh_file("bumpy2b.ply", 162),
];

/// Meshes at the edge of the domain: they may be refused or not (vertex counts given).
const ODD_MESHES: [MeshFile; 5] = [
    // A single triangle.
    mesh_file("tri.off", 3),
    // Two disjoint tetrahedra.
    mesh_file("two.off", 8),
    // An icosahedron with one vertex in no face.
    mesh_file("lonely.off", 13),
    // A square of two triangles and one degenerate (zero-area) face.
    mesh_file("flat.off", 5),
    // A link to ico1.ply.
    mesh_file("ln_ico1.ply", 42),
];

/// Mesh paths that must be refused.
const BAD_MESHES: &[&str] = &[
    "empty.off",
    "garbage.ply",
    "truncated.obj",
    "nan.off",
    "words.off",
    "ico0.txt",
    "dir.off",
    "missing.off",
    "nope/a/b.off",
    "dangling.off",
    "/dev/null",
    "",
];

/// Vertex counts of the function files `f{n}.txt`, `f{n}.npy`, `g{n}.txt`, `const{n}.txt`.
const FUNCTION_SIZES: [usize; 8] = [3, 5, 8, 12, 13, 42, 162, 161];

/// Function paths that must be refused whatever the mesh.
const BAD_FUNCTIONS: &[&str] = &[
    "nanf.txt",
    "inff.txt",
    "words.txt",
    "empty.txt",
    "mat162.txt",
    "bad.npy",
    "dir.off",
    "missing.txt",
    "nope/a/f.txt",
    "/dev/null",
    "",
];

/// Function files at the edge (162 values): huge, tiny, constant.
const ODD_FUNCTIONS: &[&str] = &["huge162.txt", "tiny162.txt", "const162.txt", "big162.txt"];

/// Valid diagrams.
const DIAGRAMS: &[&str] = &["d1.csv", "d2.csv", "dinf.csv", "dnohdr.csv", "dswap.csv"];
/// Diagrams at the edge: empty, huge values.
const ODD_DIAGRAMS: &[&str] = &[
    "dempty.csv",
    "zero.csv",
    "dhuge.csv",
    "dtiny.csv",
    "/dev/null",
];
/// Diagrams that must be refused.
const BAD_DIAGRAMS: &[&str] = &[
    "dnan.csv",
    "dtext.csv",
    "dcol.csv",
    "dinfbirth.csv",
    "dir.off",
    "missing.csv",
    "",
];

/// Map and ground-truth files that must be refused (for 162-vertex meshes).
const BAD_MAPS: &[&str] = &[
    "map_oob.txt",
    "map_neg.txt",
    "map_words.txt",
    "map_short.txt",
    "map_float.txt",
    "empty.txt",
    "dir.off",
    "missing.txt",
    "/dev/null",
    "",
];

/// The bench dataset's shapes (all 162 vertices) under `data/`.
const DATA_SHAPES: [&str; 3] = ["a", "b", "c"];
/// Ground-truth points per shape in `data/corres/NAME.vts`.
const VTS_POINTS: usize = 30;

struct Fixture {
    dir: tempfile::TempDir,
    fresh: Cell<usize>,
}

fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) {
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn lines<T: std::fmt::Display>(v: impl IntoIterator<Item = T>) -> String {
    v.into_iter().map(|x| format!("{x}\n")).collect()
}

/// A deterministic pseudo-random sequence in [-1, 1].
fn values(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn off_text(vertices: &[[f64; 3]], faces: &[[usize; 3]]) -> String {
    let mut s = format!("OFF\n{} {} 0\n", vertices.len(), faces.len());
    for v in vertices {
        s.push_str(&format!("{} {} {}\n", v[0], v[1], v[2]));
    }
    for f in faces {
        s.push_str(&format!("3 {} {} {}\n", f[0], f[1], f[2]));
    }
    s
}

fn npy(data: &[f64]) -> Vec<u8> {
    tofu_formats::matrix::npy_bytes(data, data.len(), None)
}

impl Fixture {
    fn new() -> Fixture {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let ico0 = icosphere(0);
        write_off(&d.join("ico0.off"), &ico0).unwrap();
        let ico1 = icosphere(1);
        write_ply(
            &d.join("ico1.ply"),
            &ico1,
            &VertexAttributes::default(),
            PlyFormat::BinaryLittleEndian,
        )
        .unwrap();
        write_obj(&d.join("bumpy1.obj"), &bumpy_sphere(1, 3, 5)).unwrap();
        write_obj(&d.join("ico2.obj"), &icosphere(2)).unwrap();
        write_off(&d.join("bumpy2.off"), &bumpy_sphere(2, 4, 7)).unwrap();
        write_ply(
            &d.join("bumpy2b.ply"),
            &bumpy_sphere(2, 4, 11),
            &VertexAttributes::default(),
            PlyFormat::Ascii,
        )
        .unwrap();
        // Odd meshes.
        write(
            d,
            "tri.off",
            off_text(&[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]], &[[0, 1, 2]]),
        );
        let tet = |o: f64| [[o, 0., 0.], [o + 1., 0., 0.], [o, 1., 0.], [o, 0., 1.]];
        let mut two_v = tet(0.0).to_vec();
        two_v.extend(tet(5.0));
        let tet_f = |b: usize| {
            [
                [b, b + 2, b + 1],
                [b, b + 1, b + 3],
                [b, b + 3, b + 2],
                [b + 1, b + 2, b + 3],
            ]
        };
        let mut two_f = tet_f(0).to_vec();
        two_f.extend(tet_f(4));
        write(d, "two.off", off_text(&two_v, &two_f));
        let mut lonely_v = ico0.vertices().to_vec();
        lonely_v.push([3.0, 3.0, 3.0]);
        write(d, "lonely.off", off_text(&lonely_v, ico0.faces()));
        write(
            d,
            "flat.off",
            off_text(
                &[
                    [0., 0., 0.],
                    [1., 0., 0.],
                    [1., 1., 0.],
                    [0., 1., 0.],
                    [2., 0., 0.],
                ],
                &[[0, 1, 2], [0, 2, 3], [0, 1, 4]],
            ),
        );
        std::os::unix::fs::symlink("ico1.ply", d.join("ln_ico1.ply")).unwrap();
        // Broken meshes.
        write(d, "empty.off", "");
        let mut garbage = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n".to_vec();
        garbage.extend((0..200u32).map(|i| (i.wrapping_mul(2654435761) >> 24) as u8));
        write(d, "garbage.ply", garbage);
        write(d, "truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
        write(
            d,
            "nan.off",
            off_text(
                &[[0., 0., 0.], [f64::NAN, 0., 0.], [0., 1., 0.]],
                &[[0, 1, 2]],
            ),
        );
        write(d, "words.off", "OFF\nthree vertices and one face\n");
        write(d, "ico0.txt", off_text(ico0.vertices(), ico0.faces()));
        std::fs::create_dir(d.join("dir.off")).unwrap();
        std::fs::create_dir(d.join("out")).unwrap();
        std::os::unix::fs::symlink("nothing.off", d.join("dangling.off")).unwrap();
        for ext in ["txt", "png", "svg"] {
            write(d, &format!("out/tgt.{ext}"), "to be replaced\n");
            std::os::unix::fs::symlink(format!("out/tgt.{ext}"), d.join(format!("lnout.{ext}")))
                .unwrap();
        }
        for m in &MESHES {
            std::os::unix::fs::symlink(m.name, d.join(format!("ln_{}", m.name))).ok();
        }
        // Functions.
        for (i, &n) in FUNCTION_SIZES.iter().enumerate() {
            let f = values(n, 100 + i as u64);
            write(d, &format!("f{n}.txt"), lines(&f));
            write(d, &format!("f{n}.npy"), npy(&f));
            let g: Vec<f64> = (0..n).map(|j| ((j * 7 % 13) as f64 - 6.0) / 6.0).collect();
            write(d, &format!("g{n}.txt"), lines(&g));
            write(d, &format!("const{n}.txt"), lines(vec![0.5; n]));
        }
        let f162 = values(162, 7);
        let mut nanf = f162.clone();
        nanf[5] = f64::NAN;
        write(d, "nanf.txt", lines(&nanf));
        write(
            d,
            "inff.txt",
            lines(f162.iter().enumerate().map(|(i, v)| {
                if i == 3 {
                    "inf".to_string()
                } else {
                    v.to_string()
                }
            })),
        );
        write(d, "words.txt", "one\ntwo\n");
        write(d, "empty.txt", "");
        write(
            d,
            "mat162.txt",
            lines(f162.iter().map(|v| format!("{v} {v}"))),
        );
        write(d, "bad.npy", b"\x93NUMPY\x01\x00garbage garbage garbage");
        write(d, "huge162.txt", lines(f162.iter().map(|v| v * 1e300)));
        write(d, "big162.txt", lines(f162.iter().map(|v| v * 1e150)));
        write(d, "tiny162.txt", lines(f162.iter().map(|v| v * 1e-300)));
        // Diagrams (super-level: birth >= death).
        write(
            d,
            "d1.csv",
            "birth,death,birth_vertex,death_vertex\n0.9,-0.8,1,2\n0.5,0.1,3,4\n0.3,0.25,5,6\n",
        );
        write(
            d,
            "d2.csv",
            "birth,death\n0.8,-0.7\n0.45,0.2\n0.1,0.05\n0.02,0.0\n",
        );
        write(d, "dinf.csv", "birth,death\n1.0,-inf\n0.5,0.2\n");
        write(d, "dnohdr.csv", "0.7,0.1\n0.4,0.3\n");
        write(d, "dswap.csv", "death,birth,other\n0.1,0.6,x\n-0.2,0.9,y\n");
        write(d, "dempty.csv", "birth,death\n");
        write(d, "zero.csv", "");
        write(
            d,
            "dhuge.csv",
            "birth,death\n1e308,-1e308\n-1e308,1e308\n1.7e308,0\n",
        );
        write(d, "dtiny.csv", "birth,death\n1e-300,0\n5e-324,0\n");
        write(d, "dnan.csv", "birth,death\nnan,0.5\n");
        write(d, "dtext.csv", "birth,death\none,two\n");
        write(d, "dcol.csv", "birth\n0.5\n");
        write(d, "dinfbirth.csv", "birth,death\ninf,0.5\n");
        // Maps between every pair of sizes, 0- and 1-based; identities.
        for ns in [12usize, 42, 162] {
            for nt in [12usize, 42, 162] {
                let m: Vec<usize> = (0..ns).map(|i| (i * 31 + 7) % nt).collect();
                write(d, &format!("map_{ns}_{nt}.txt"), lines(&m));
                write(
                    d,
                    &format!("map1_{ns}_{nt}.txt"),
                    lines(m.iter().map(|v| v + 1)),
                );
            }
            write(d, &format!("id_{ns}.txt"), lines(0..ns));
            write(d, &format!("id1_{ns}.txt"), lines(1..=ns));
        }
        let mut oob: Vec<usize> = (0..162).collect();
        oob[10] = 162;
        write(d, "map_oob.txt", lines(&oob));
        write(d, "map_neg.txt", lines((0..162).map(|i| i as i64 - 1)));
        write(
            d,
            "map_words.txt",
            lines((0..162).map(|i| if i == 4 { "x".into() } else { i.to_string() })),
        );
        write(d, "map_short.txt", lines(0..161));
        write(
            d,
            "map_float.txt",
            lines((0..162).map(|i| format!("{i}.5"))),
        );
        // Landmark pairs.
        write(d, "lm.txt", "0 0\n7 9\n");
        write(d, "lm1.txt", "3 3\n");
        write(d, "lm_oob.txt", "0 100000\n");
        write(d, "lm_words.txt", "zero zero\n");
        write(d, "lm_one.txt", "5\n");
        write(
            d,
            "lm_many.txt",
            lines((0..300).map(|i| format!("{} {}", i % 162, i % 162))),
        );
        // The bench dataset.
        let data = d.join("data");
        std::fs::create_dir_all(data.join("corres")).unwrap();
        write_off(&data.join("a.off"), &bumpy_sphere(2, 4, 21)).unwrap();
        write_ply(
            &data.join("b.ply"),
            &bumpy_sphere(2, 4, 22),
            &VertexAttributes::default(),
            PlyFormat::BinaryLittleEndian,
        )
        .unwrap();
        write_obj(&data.join("c.obj"), &icosphere(2)).unwrap();
        for (i, s) in DATA_SHAPES.iter().enumerate() {
            let pts = (0..VTS_POINTS).map(|k| (k * 5 + i) % 162 + 1);
            write(&data.join("corres"), &format!("{s}.vts"), lines(pts));
        }
        write(d, "pairs.txt", "a b\n");
        write(d, "pairs2.txt", "# two pairs\na b cat1\nc a cat2\n");
        write(d, "pairs_missing.txt", "a zz\n");
        write(d, "pairs_bad.txt", "a\n");
        write(d, "pairs_words.txt", "a b c d\n");
        write(d, "lmf.txt", "a 0 10\nb 0 10\nc 0 10\n");
        write(d, "lmf_bad.txt", "a 0 10\nb 0\nc 1 2\n");
        write(d, "lmf_oob.txt", "a 0 100000\nb 0 1\nc 0 1\n");
        Fixture {
            dir,
            fresh: Cell::new(0),
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    /// A new name under `out/` with this extension (or none if `ext` is empty).
    fn fresh(&self, stem: &str, ext: &str) -> String {
        let i = self.fresh.get();
        self.fresh.set(i + 1);
        if ext.is_empty() {
            format!("out/{stem}{i}")
        } else {
            format!("out/{stem}{i}.{ext}")
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Drawing a case

/// What values a case draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Every value from its domain, except the option drawn at this position, which takes an
    /// edge (a position past the last option leaves the case valid).
    OneEdge(usize),
    /// Every value an edge with probability 0.3.
    Random,
}

/// The value of a one-edge case that differs from a valid case.
#[derive(Debug, Clone)]
struct Culprit {
    option: String,
    value: String,
    /// The value must be refused (else it may be accepted).
    must_fail: bool,
    /// The value is outside its option's domain whatever the input: a usage error (exit 2).
    usage: bool,
}

/// What an output must hold when the run succeeds.
#[derive(Debug, Clone)]
enum Check {
    /// A matrix file (`cols: None`: a vector of `rows` values) of finite values.
    Matrix {
        path: String,
        rows: usize,
        cols: Option<usize>,
        values: Values,
    },
    /// A diagram as `tofu persistence` writes it (CSV, or JSON with `--json`).
    Diagram {
        path: String,
        json: bool,
        sublevel: bool,
        n: usize,
    },
    /// PNG or SVG, by the extension.
    Image { path: String },
    /// CSV whose first line starts with `header`.
    Csv { path: String, header: String },
    /// The cumulative curve of `tofu eval --curve`.
    Curve { path: String },
    /// A JSON document.
    Json { path: String },
    /// An HTML page.
    Html { path: String },
    /// `p2p_21.txt`: `len` lines, each a vertex below `range`.
    P2p {
        path: String,
        len: usize,
        range: usize,
    },
}

/// A property of a matrix's values.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Values {
    Finite,
    /// Finite and not negative (signatures).
    NonNegative,
    /// Finite, ascending, the first about 0 (Laplacian eigenvalues).
    Spectrum,
}

/// What standard output must hold when the run succeeds.
#[derive(Debug, Clone)]
enum Stdout {
    Any,
    Json,
    Diagram {
        json: bool,
        sublevel: bool,
        n: usize,
    },
    /// `distance: X` with `X >= 0` (`X = 0` if `zero`).
    Distance {
        zero: bool,
    },
    /// `mean error: X` with `X >= 0` finite (`X = 0` if `zero`).
    MeanError {
        zero: bool,
    },
}

/// A case being drawn: the argument vector and what its outcome must be.
struct Case<'f> {
    fx: &'f Fixture,
    rng: ChaCha8Rng,
    mode: Mode,
    calls: usize,
    args: Vec<String>,
    /// Files the command reads: none may change, none may be an output.
    inputs: Vec<String>,
    checks: Vec<Check>,
    /// Folders the command may create (its output folder).
    dirs: Vec<String>,
    stdout: Stdout,
    culprit: Option<Culprit>,
    /// Values that must make the run fail (random mode), with the option.
    must_fail: Vec<String>,
    /// The values of the option being drawn that are usage errors whatever the input.
    usage: Vec<String>,
}

const INT_FAIL: &[&str] = &[
    "-1",
    "nan",
    "inf",
    "",
    "abc",
    "1.5",
    "1e3",
    "18446744073709551616",
    "0x10",
];
const INT_HUGE: &[&str] = &[
    "9223372036854775808",
    "18446744073709551615",
    "10000000000000000",
];
const FLOAT_FAIL: &[&str] = &["nan", "NaN", "inf", "-inf", "", "abc", "1e400", "0x1p3"];
const FLOAT_ODD: &[&str] = &[
    "0", "-0", "1e308", "-1e308", "1e16", "1e-308", "5e-324", "1e-16",
];

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

impl<'f> Case<'f> {
    fn new(fx: &'f Fixture, seed: u64, mode: Mode) -> Case<'f> {
        let rng = ChaCha8Rng::seed_from_u64(seed);
        Case {
            fx,
            rng,
            mode,
            calls: 0,
            args: Vec::new(),
            inputs: Vec::new(),
            checks: Vec::new(),
            dirs: Vec::new(),
            stdout: Stdout::Any,
            culprit: None,
            must_fail: Vec::new(),
            usage: Vec::new(),
        }
    }

    /// Whether `name` is a number of eigenpairs of a mesh: `-k 0` and `--hks-k 0` exit with 1
    /// (a regression test of `tests/cli.rs` holds them to it), not with the 2 of other bad values.
    fn counts_eigenpairs(&self, name: &str) -> bool {
        let command = self.args.first().map_or("", String::as_str);
        name == "--hks-k"
            || (name == "-k" && ["basis", "descriptor", "simplify", "align"].contains(&command))
    }

    /// Whether the next option takes an edge value.
    fn edge(&mut self) -> bool {
        let i = self.calls;
        self.calls += 1;
        match self.mode {
            Mode::OneEdge(slot) => i == slot,
            Mode::Random => self.rng.random_bool(0.3),
        }
    }

    /// Whether this is a one-edge case that has not taken its edge yet, so far valid.
    fn valid_so_far(&self) -> bool {
        matches!(self.mode, Mode::OneEdge(_)) && self.culprit.is_none()
    }

    fn pick<T: Clone>(&mut self, v: &[T]) -> T {
        v.choose(&mut self.rng).expect("a non-empty choice").clone()
    }

    fn coin(&mut self, p: f64) -> bool {
        self.rng.random_bool(p)
    }

    /// A number in `lo..=hi` (`lo` if the range is empty).
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        self.rng.random_range(lo..=hi.max(lo))
    }

    /// Append an option (or a positional argument, for names without a leading `-`).
    fn push(&mut self, name: &str, value: &str) {
        if name.starts_with('-') {
            self.args.push(format!("{name}={value}"));
        } else {
            self.args.push(value.to_string());
        }
    }

    fn flag(&mut self, name: &str) -> bool {
        let on = self.coin(0.5);
        if on {
            self.args.push(name.to_string());
        }
        on
    }

    fn record(&mut self, name: &str, value: &str, must_fail: bool) {
        if must_fail {
            self.must_fail.push(format!("{name} {value:?}"));
        }
        if matches!(self.mode, Mode::OneEdge(_)) {
            self.culprit = Some(Culprit {
                option: name.to_string(),
                value: value.to_string(),
                must_fail,
                usage: must_fail && self.usage.contains(&value.to_string()),
            });
        }
    }

    /// A value of `name`: from `domain`, or when it is this option's turn an edge from `fail`
    /// (values that must be refused) or `odd` (values that may be accepted). `None`: omitted
    /// (only if `optional`).
    fn value(
        &mut self,
        name: &str,
        optional: bool,
        domain: &[String],
        fail: &[String],
        odd: &[String],
    ) -> Option<String> {
        if self.edge() && !(fail.is_empty() && odd.is_empty()) {
            let from_fail = odd.is_empty() || (!fail.is_empty() && self.coin(0.6));
            let v = if from_fail {
                self.pick(fail)
            } else {
                self.pick(odd)
            };
            self.record(name, &v, from_fail);
            self.push(name, &v);
            return Some(v);
        }
        if optional && (domain.is_empty() || self.coin(0.35)) {
            return None;
        }
        let v = self.pick(domain);
        self.push(name, &v);
        Some(v)
    }

    /// An integer option with domain `lo..=hi`; `fail_above` values above which must be refused
    /// (`None`: any size is valid, so huge values are odd, not failing).
    fn integer(
        &mut self,
        name: &str,
        optional: bool,
        lo: usize,
        hi: usize,
        extra_fail: &[usize],
        huge_fails: bool,
    ) -> Option<String> {
        let domain: Vec<String> = (0..4).map(|_| self.int(lo, hi).to_string()).collect();
        let mut fail = strings(INT_FAIL);
        // The option's own limits, listed four times: drawn about as often as the generic edges.
        for _ in 0..4 {
            fail.extend(extra_fail.iter().map(|v| v.to_string()));
        }
        let mut odd = vec!["0".to_string(), "1".to_string(), "2".to_string()];
        odd.retain(|v| !fail.contains(v));
        if huge_fails {
            fail.extend(strings(INT_HUGE));
        } else {
            odd.extend(strings(INT_HUGE));
        }
        // Not integers, and 0 where it is refused: usage errors.
        self.usage = strings(INT_FAIL);
        if extra_fail.contains(&0) && !self.counts_eigenpairs(name) {
            self.usage.push("0".into());
        }
        let v = self.value(name, optional, &domain, &fail, &odd);
        self.usage.clear();
        v
    }

    /// A float option with domain `lo..hi` (`fail`: extra values to refuse, `odd`: extra edges
    /// that may be accepted).
    fn float(
        &mut self,
        name: &str,
        optional: bool,
        lo: f64,
        hi: f64,
        fail: &[&str],
        odd: &[&str],
    ) -> Option<String> {
        let domain: Vec<String> = (0..4)
            .map(|_| format!("{:.4}", self.rng.random_range(lo..hi)))
            .collect();
        let mut f = strings(FLOAT_FAIL);
        f.extend(strings(fail));
        let mut o = strings(FLOAT_ODD);
        o.extend(strings(odd));
        o.retain(|v| !f.contains(v));
        self.usage = f.clone();
        let v = self.value(name, optional, &domain, &f, &o);
        self.usage.clear();
        v
    }

    /// An enumerated option.
    fn choice(&mut self, name: &str, optional: bool, known: &[&str]) -> Option<String> {
        let mut fail = strings(&["", "unknown", "inf", "0"]);
        fail.push(format!("{} ", known[0]));
        fail.retain(|v| !known.contains(&v.as_str()));
        // Another case may or may not be accepted.
        let odd = vec![known[0].to_uppercase()];
        self.usage = fail.clone();
        let v = self.value(name, optional, &strings(known), &fail, &odd);
        self.usage.clear();
        v
    }

    /// An input file: one of `domain`, or an edge from `fail` / `odd`. Recorded as an input.
    fn input(
        &mut self,
        name: &str,
        optional: bool,
        domain: &[String],
        fail: &[String],
        odd: &[String],
    ) -> Option<String> {
        let v = self.value(name, optional, domain, fail, odd)?;
        if !v.is_empty() && !v.starts_with("/dev") {
            self.inputs.push(v.clone());
        }
        Some(v)
    }

    /// A mesh: valid ones from `domain` (by name), odd and broken ones as edges.
    fn mesh(&mut self, name: &str, domain: &[MeshFile], odd: &[MeshFile]) -> Option<MeshFile> {
        let names: Vec<String> = domain.iter().map(|m| m.name.to_string()).collect();
        let odd_names: Vec<String> = odd.iter().map(|m| m.name.to_string()).collect();
        let v = self.input(name, false, &names, &strings(BAD_MESHES), &odd_names)?;
        domain.iter().chain(odd).find(|m| m.name == v).cloned()
    }

    /// An output file with one of `exts`: a fresh path (checked with `check` on success), or an
    /// edge: an input of the case, a folder, a missing folder, `/dev/null`, the empty string, or
    /// a wrong extension if `strict`.
    fn output(
        &mut self,
        name: &str,
        optional: bool,
        exts: &[&str],
        strict: bool,
        check: impl Fn(String) -> Check,
    ) -> Option<String> {
        let ext = self.pick(exts);
        let fresh = self.fx.fresh("o", ext);
        let mut fail: Vec<String> = self.inputs.clone();
        fail.extend(
            self.inputs
                .iter()
                .filter(|i| MESHES.iter().any(|m| m.name == i.as_str()))
                .map(|i| format!("ln_{i}")),
        );
        fail.extend(strings(&["out", "", "nope/deeper/o.txt", "out/"]));
        fail.push(format!(
            "./{}",
            self.inputs.first().cloned().unwrap_or_default()
        ));
        fail.extend(self.inputs.iter().take(1).map(|i| format!("out/../{i}")));
        // Another output of the same command.
        fail.extend(self.checks.iter().map(check_path));
        let wrong = self.fx.fresh("o", "jpg");
        if strict {
            fail.push(wrong.clone());
        }
        // A link to a file that is no input: followed, the file replaced.
        let link_ext = if ["png", "svg"].contains(&ext) {
            ext
        } else {
            "txt"
        };
        let link = format!("lnout.{link_ext}");
        let odd = vec![
            "/dev/null".to_string(),
            "/dev/stdout".to_string(),
            self.fx.fresh("o", &ext.to_uppercase()),
            link.clone(),
        ];
        let v = self.value(name, optional, std::slice::from_ref(&fresh), &fail, &odd)?;
        if v.starts_with("out/o") && v != wrong {
            self.checks.push(check(v.clone()));
        }
        if v == link {
            self.checks.push(check(v.clone()));
            self.dirs.push(format!("out/tgt.{link_ext}"));
        }
        Some(v)
    }

    /// The outcome's problems, if any (empty: the property holds).
    fn judge(
        &self,
        run: &Run,
        before: &BTreeMap<String, Entry>,
        after: &BTreeMap<String, Entry>,
    ) -> Vec<String> {
        let mut bad = Vec::new();
        if run.timed_out {
            bad.push(format!("did not end within {} s", TIMEOUT.as_secs()));
            return bad;
        }
        if run.stderr.contains("panicked") || run.stderr.contains("RUST_BACKTRACE") {
            bad.push("panicked".into());
        }
        let errors: Vec<&str> = run
            .stderr
            .lines()
            .filter(|l| l.starts_with("error:"))
            .collect();
        match run.code {
            Some(0) => {
                if let Some(c) = &self.culprit {
                    if c.must_fail {
                        bad.push(format!("accepted {} {:?}", c.option, c.value));
                    }
                }
                if self.culprit.is_none() && matches!(self.mode, Mode::Random) {
                    for m in &self.must_fail {
                        bad.push(format!("accepted {m}"));
                    }
                }
                if !errors.is_empty() {
                    bad.push("exit 0 with an error: line".into());
                }
                bad.extend(self.check_success(run, before, after));
            }
            Some(1) | Some(2) => {
                if matches!(self.mode, Mode::OneEdge(_)) && self.culprit.is_none() {
                    bad.push("refused a valid command line".into());
                }
                if let Some(c) = self.culprit.as_ref().filter(|c| c.usage) {
                    if run.code != Some(2) {
                        bad.push(format!(
                            "{} {:?} is a bad option value: exit 2, not {:?}",
                            c.option, c.value, run.code
                        ));
                    }
                }
                if errors.len() != 1 {
                    bad.push(format!("{} error: lines", errors.len()));
                } else if let Some(c) = self.culprit.as_ref().filter(|c| c.must_fail) {
                    // (An odd value may fail further on, on what it did to the data.)
                    if !names_culprit(errors[0], c) {
                        bad.push(format!(
                            "the error names neither {} nor {:?}",
                            c.option, c.value
                        ));
                    }
                }
                if before != after {
                    bad.push(format!(
                        "failed but changed the folder: {}",
                        diff(before, after)
                    ));
                }
            }
            Some(c) => bad.push(format!("exit code {c}")),
            None => bad.push("killed by a signal (a crash or an abort)".into()),
        }
        bad
    }

    fn check_success(
        &self,
        run: &Run,
        before: &BTreeMap<String, Entry>,
        after: &BTreeMap<String, Entry>,
    ) -> Vec<String> {
        let mut bad = Vec::new();
        let dir = self.fx.path();
        // Only declared outputs (and the output folders with what is in them) may appear or
        // change; no input may change.
        let declared: Vec<String> = self.checks.iter().map(check_path).collect();
        for (p, e) in after {
            if before.get(p) == Some(e) {
                continue;
            }
            let allowed = declared.contains(p)
                || self.dirs.iter().any(|d| {
                    p == d || p.starts_with(&format!("{d}/")) || d.starts_with(&format!("{p}/"))
                });
            if !allowed || p.contains(".tofu-tmp") {
                bad.push(format!("wrote or changed {p}, not a declared output"));
            }
            if self.inputs.contains(p) {
                bad.push(format!("changed its input {p}"));
            }
        }
        for p in before.keys() {
            if !after.contains_key(p) {
                bad.push(format!("removed {p}"));
            }
        }
        for c in &self.checks {
            if let Err(e) = verify(dir, c) {
                bad.push(format!("{}: {e}", check_path(c)));
            }
        }
        if let Err(e) = verify_stdout(&run.stdout, &self.stdout) {
            bad.push(format!("standard output: {e}"));
        }
        bad
    }
}

/// Whether an error line names the culprit: its option, its value, or the file it names.
fn names_culprit(line: &str, c: &Culprit) -> bool {
    let l = line.to_lowercase();
    let opt = c.option.trim_start_matches('-').to_lowercase();
    let value = c.value.trim().to_lowercase();
    let file = Path::new(&c.value)
        .file_name()
        .map(|f| f.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let named_option = if c.option.starts_with("--") {
        l.contains(&opt)
    } else if c.option.starts_with('-') {
        l.contains(&format!("-{opt}")) || l.contains(&format!("{opt} ="))
    } else {
        // A positional argument, as clap names it (`<MESH>`).
        l.contains(&format!("<{opt}>"))
    };
    named_option
        || (!value.is_empty() && l.contains(&value))
        || (!file.is_empty() && l.contains(&file))
        // An empty value: the message quotes it or says what is missing.
        || (value.is_empty() && (l.contains("''") || l.contains("\"\"") || l.contains("empty")))
}

fn diff(before: &BTreeMap<String, Entry>, after: &BTreeMap<String, Entry>) -> String {
    let mut v = Vec::new();
    for (p, e) in after {
        match before.get(p) {
            None => v.push(format!("+{p}")),
            Some(b) if b != e => v.push(format!("~{p}")),
            _ => {}
        }
    }
    for p in before.keys() {
        if !after.contains_key(p) {
            v.push(format!("-{p}"));
        }
    }
    v.join(" ")
}

fn check_path(c: &Check) -> String {
    match c {
        Check::Matrix { path, .. }
        | Check::Diagram { path, .. }
        | Check::Image { path }
        | Check::Csv { path, .. }
        | Check::Curve { path }
        | Check::Json { path }
        | Check::Html { path }
        | Check::P2p { path, .. } => path.clone(),
    }
}

fn verify(dir: &Path, c: &Check) -> Result<(), String> {
    let path = dir.join(check_path(c));
    let bytes = std::fs::read(&path).map_err(|e| format!("not written ({e})"))?;
    let text = || String::from_utf8(bytes.clone()).map_err(|_| "not UTF-8".to_string());
    match c {
        Check::Matrix {
            rows, cols, values, ..
        } => {
            let m = tofu_formats::matrix::read_matrix(&path).map_err(|e| e.to_string())?;
            let (r, k) = match cols {
                Some(k) => (*rows, *k),
                None if m.rows == 1 => (1, *rows),
                None => (*rows, 1),
            };
            if (m.rows, m.cols) != (r, k) {
                return Err(format!("{} x {}, expected {r} x {k}", m.rows, m.cols));
            }
            check_values(&m.data, *values)
        }
        Check::Diagram {
            json, sublevel, n, ..
        } => check_diagram(&text()?, *json, *sublevel, *n),
        Check::Image { path: p } => {
            if p.to_lowercase().ends_with(".svg") {
                let t = text()?;
                if !t.contains("<svg") {
                    return Err("no <svg element".into());
                }
                Ok(())
            } else if bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 60 {
                Ok(())
            } else {
                Err("not a PNG".into())
            }
        }
        Check::Csv { header, .. } => {
            let t = text()?;
            let first = t.lines().next().unwrap_or("");
            if !first.starts_with(header.as_str()) {
                return Err(format!("header {first:?}, expected {header:?}..."));
            }
            let cols = first.split(',').count();
            match t.lines().skip(1).find(|l| l.split(',').count() != cols) {
                Some(l) => Err(format!("row {l:?} has not {cols} fields")),
                None => Ok(()),
            }
        }
        Check::Curve { .. } => {
            let t = text()?;
            let mut lines = t.lines();
            if lines.next() != Some("threshold,fraction") {
                return Err("no threshold,fraction header".into());
            }
            let mut last = 0.0;
            let mut rows = 0;
            for l in lines {
                let (_, y) = l.split_once(',').ok_or(format!("row {l:?}"))?;
                let y: f64 = y.parse().map_err(|_| format!("row {l:?}"))?;
                if !(y >= last && y <= 1.0) {
                    return Err(format!("fraction {y} after {last}"));
                }
                last = y;
                rows += 1;
            }
            if rows == 0 {
                return Err("no rows".into());
            }
            Ok(())
        }
        Check::Json { .. } => serde_json::from_str::<serde_json::Value>(&text()?)
            .map(|_| ())
            .map_err(|e| format!("not JSON: {e}")),
        Check::Html { .. } => {
            if text()?.to_lowercase().contains("<html") {
                Ok(())
            } else {
                Err("not HTML".into())
            }
        }
        Check::P2p { len, range, .. } => {
            let t = text()?;
            let v: Vec<&str> = t.lines().collect();
            if v.len() != *len {
                return Err(format!("{} entries, expected {len}", v.len()));
            }
            for l in v {
                match l.trim().parse::<usize>() {
                    Ok(i) if i < *range => {}
                    _ => return Err(format!("entry {l:?} is not a vertex below {range}")),
                }
            }
            Ok(())
        }
    }
}

fn check_values(v: &[f64], what: Values) -> Result<(), String> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("non-finite value {x}"));
    }
    match what {
        Values::Finite => Ok(()),
        Values::NonNegative => match v.iter().find(|&&x| x < -1e-9) {
            Some(x) => Err(format!("negative value {x}")),
            None => Ok(()),
        },
        Values::Spectrum => {
            if v.windows(2)
                .any(|w| w[1] < w[0] - 1e-9 * w[0].abs().max(1.0))
            {
                return Err(format!("eigenvalues not ascending: {v:?}"));
            }
            if v.first().is_some_and(|x| x.abs() > 1e-6) {
                return Err(format!("first eigenvalue {} is not about 0", v[0]));
            }
            Ok(())
        }
    }
}

/// A diagram as `tofu persistence` writes it: CSV `birth,death,birth_vertex,death_vertex` or its
/// JSON; every birth and death on the filtration's side, vertices below `n`.
fn check_diagram(text: &str, json: bool, sublevel: bool, n: usize) -> Result<(), String> {
    let mut points: Vec<(f64, f64, usize, usize)> = Vec::new();
    if json {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        if v["n_vertices"] != n {
            return Err(format!("n_vertices {} for {n}", v["n_vertices"]));
        }
        let num = |x: &serde_json::Value| match x {
            serde_json::Value::String(s) if s == "inf" => Some(f64::INFINITY),
            serde_json::Value::String(s) if s == "-inf" => Some(f64::NEG_INFINITY),
            x => x.as_f64(),
        };
        for p in v["points"].as_array().ok_or("no points array")? {
            let (b, d) = (num(&p["birth"]), num(&p["death"]));
            let (bv, dv) = (p["birth_vertex"].as_u64(), p["death_vertex"].as_u64());
            match (b, d, bv, dv) {
                (Some(b), Some(d), Some(bv), Some(dv)) => {
                    points.push((b, d, bv as usize, dv as usize))
                }
                _ => return Err(format!("point {p}")),
            }
        }
    } else {
        let mut lines = text.lines();
        if lines.next() != Some("birth,death,birth_vertex,death_vertex") {
            return Err("no birth,death,birth_vertex,death_vertex header".into());
        }
        for l in lines {
            let f: Vec<&str> = l.split(',').collect();
            let parse = || -> Option<(f64, f64, usize, usize)> {
                if f.len() != 4 {
                    return None;
                }
                Some((
                    f[0].parse().ok()?,
                    f[1].parse().ok()?,
                    f[2].parse().ok()?,
                    f[3].parse().ok()?,
                ))
            };
            points.push(parse().ok_or(format!("row {l:?}"))?);
        }
    }
    if points.is_empty() {
        return Err("no points (a mesh has at least one component)".into());
    }
    for (b, d, bv, dv) in points {
        if b.is_nan() || d.is_nan() || !b.is_finite() {
            return Err(format!("point ({b}, {d})"));
        }
        if (sublevel && b > d) || (!sublevel && b < d) {
            return Err(format!(
                "point ({b}, {d}) on the wrong side for a {} filtration",
                if sublevel { "sub-level" } else { "super-level" }
            ));
        }
        if bv >= n || dv >= n {
            return Err(format!("vertices {bv}, {dv} of {n}"));
        }
    }
    Ok(())
}

fn verify_stdout(out: &str, want: &Stdout) -> Result<(), String> {
    let number = |prefix: &str| -> Result<f64, String> {
        let line = out
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .ok_or(format!("no '{prefix}' line"))?;
        line.trim()
            .parse::<f64>()
            .map_err(|_| format!("'{prefix}{line}' is not a number"))
    };
    match want {
        Stdout::Any => Ok(()),
        Stdout::Json => serde_json::from_str::<serde_json::Value>(out)
            .map(|_| ())
            .map_err(|e| format!("not JSON: {e}")),
        Stdout::Diagram { json, sublevel, n } => check_diagram(out, *json, *sublevel, *n),
        Stdout::Distance { zero } => {
            let d = number("distance: ")?;
            if d.is_nan() || d < 0.0 || (*zero && d != 0.0) {
                return Err(format!(
                    "distance {d}{}",
                    if *zero { ", expected 0" } else { "" }
                ));
            }
            Ok(())
        }
        Stdout::MeanError { zero } => {
            let e = number("mean error: ")?;
            if !e.is_finite() || e < 0.0 || (*zero && e != 0.0) {
                return Err(format!(
                    "mean error {e}{}",
                    if *zero { ", expected 0" } else { "" }
                ));
            }
            Ok(())
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Driving the cases of one command

fn env_usize(name: &str) -> Option<u64> {
    std::env::var(name).ok().map(|v| {
        v.trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v} is not a non-negative integer"))
    })
}

/// The number of cases of a command that runs `1 / divisor` of `TOFU_PROPERTY_CASES` (at least
/// one case unless it is 0).
fn case_count(divisor: usize) -> usize {
    let n = env_usize("TOFU_PROPERTY_CASES").map_or(DEFAULT_CASES, |n| n as usize);
    n.div_ceil(divisor).max(usize::from(n > 0))
}

/// Findings reported to the code's owners and not fixed yet: `(what the error line holds, the
/// finding)`. A case whose only fault is an error line that names neither its option nor its
/// value, with one of these messages, is listed but does not fail the property (unless
/// `TOFU_PROPERTY_STRICT` is set).
const KNOWN_OPEN: &[(&str, &str)] = &[];

/// The known open finding behind `bad`, if it is the only fault and the error line shows it.
fn known_open(stderr: &str, bad: &[String]) -> Option<&'static str> {
    if bad.is_empty() || !bad.iter().all(|b| b.starts_with("the error names neither")) {
        return None;
    }
    let line = stderr.lines().find(|l| l.starts_with("error:"))?;
    KNOWN_OPEN
        .iter()
        .find(|(pattern, _)| line.contains(pattern))
        .map(|(_, finding)| *finding)
}

/// The seed of case `i` of `command`: FNV-1a of the three, stable across toolchains.
fn case_seed(base: u64, command: &str, i: usize) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let bytes = base
        .to_le_bytes()
        .into_iter()
        .chain(command.bytes())
        .chain((i as u64).to_le_bytes());
    for b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Run `cases` cases of `command`, each drawn by `draw`, and fail listing every case that broke
/// the property.
fn property(command: &str, divisor: usize, draw: impl Fn(&mut Case)) {
    let fx = Fixture::new();
    let base = env_usize("TOFU_PROPERTY_SEED").unwrap_or(DEFAULT_SEED);
    let cases = case_count(divisor);
    let mut failures = Vec::new();
    let mut known_seen = Vec::new();
    let strict = std::env::var_os("TOFU_PROPERTY_STRICT").is_some();
    let (mut ok, mut refused, mut total, mut slowest) = (0, 0, 0.0, (0.0, String::new()));
    let start = Instant::now();
    for i in 0..cases {
        let seed = case_seed(base, command, i);
        // A first draw counts the options, so that the edge of a one-edge case falls on one of
        // them (or, a quarter of the time, past the last: a valid case).
        let mut probe = Case::new(&fx, seed, Mode::OneEdge(usize::MAX));
        draw(&mut probe);
        let mut mode_rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        let mode = if mode_rng.random_bool(0.3) {
            Mode::Random
        } else {
            Mode::OneEdge(mode_rng.random_range(0..=probe.calls + probe.calls / 3))
        };
        let mut case = Case::new(&fx, seed, mode);
        case.args.push(command.to_string());
        draw(&mut case);
        let before = snapshot(fx.path());
        let run = run_tofu(fx.path(), &case.args);
        let after = snapshot(fx.path());
        let bad = case.judge(&run, &before, &after);
        let argv = format!("tofu {}", shell_words(&case.args));
        total += run.seconds;
        if run.seconds > slowest.0 {
            slowest = (run.seconds, argv.clone());
        }
        match run.code {
            Some(0) => ok += 1,
            _ => refused += 1,
        }
        let known = known_open(&run.stderr, &bad);
        if let Some(k) = known {
            known_seen.push(format!("case {i}: {k}"));
        }
        if !bad.is_empty() && (known.is_none() || strict) {
            let err: Vec<&str> = run
                .stderr
                .lines()
                .filter(|l| !l.trim().is_empty())
                .take(4)
                .collect();
            failures.push(format!(
                "case {i} ({:?}{}): {argv}\n    -> {}\n    exit {:?}, {:.2} s; stderr: {}",
                case.mode,
                case.culprit.as_ref().map_or(String::new(), |c| format!(
                    ", edge {} {:?}",
                    c.option, c.value
                )),
                bad.join("; "),
                run.code,
                run.seconds,
                err.join(" | ")
            ));
        }
    }
    eprintln!(
        "{command}: {cases} cases ({ok} succeeded, {refused} refused) in {:.1} s (runs {total:.1} s); slowest {:.2} s: {}",
        start.elapsed().as_secs_f64(),
        slowest.0,
        slowest.1
    );
    for k in &known_seen {
        eprintln!("{command}: known open finding, {k}");
    }
    if std::env::var_os("TOFU_PROPERTY_KEEP").is_some() {
        let kept = fx.dir.keep();
        eprintln!("{command}: the cases ran in {}", kept.display());
    }
    assert!(
        failures.is_empty(),
        "{command}: {} of {cases} cases broke the property (seed {base}):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The argument vector as a shell would need it typed.
fn shell_words(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            if !a.is_empty()
                && a.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+".contains(c))
            {
                a.clone()
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

// ---------------------------------------------------------------------------------------------
// Option helpers shared by the commands

/// Valid function files for an `n`-vertex mesh.
fn functions_for(n: usize) -> Vec<String> {
    vec![
        format!("f{n}.txt"),
        format!("f{n}.npy"),
        format!("g{n}.txt"),
    ]
}

/// Function edges for an `n`-vertex mesh: ones to refuse (broken, or of another length) and odd
/// ones (constant, huge or tiny values).
fn function_edges(n: usize) -> (Vec<String>, Vec<String>) {
    let mut fail = strings(BAD_FUNCTIONS);
    let other = if n == 162 { 42 } else { 162 };
    fail.push(format!("f{other}.txt"));
    if n == 162 {
        fail.push("f161.txt".into());
    }
    let mut odd = vec![format!("const{n}.txt")];
    if n == 162 {
        odd.extend(strings(ODD_FUNCTIONS));
    }
    (fail, odd)
}

/// `--function FILE | --hks T` and `--hks-k K` for a mesh of `n` vertices (`None`: unknown).
/// Returns whether the function is read from a file.
fn function_args(c: &mut Case, n: Option<usize>) -> bool {
    let size = n.unwrap_or(162);
    let from_file = c.coin(0.5);
    if c.edge() {
        // Both sources, or neither.
        let both = c.coin(0.5);
        c.record(
            "--hks",
            if both { "and --function" } else { "missing" },
            true,
        );
        if both {
            c.push("--function", &format!("f{size}.txt"));
            c.inputs.push(format!("f{size}.txt"));
            c.push("--hks", "0.1");
        }
        return both;
    }
    if from_file {
        let (fail, odd) = function_edges(size);
        c.input("--function", false, &functions_for(size), &fail, &odd);
    } else {
        c.float(
            "--hks",
            false,
            0.005,
            2.0,
            &["0", "-0", "-1", "-1e308", "5e-324x"],
            &[],
        );
    }
    let hi = size.saturating_sub(1).clamp(2, 20);
    // Without --hks the count is not used: any number is accepted.
    let fail = if from_file {
        vec![]
    } else {
        vec![0, size, size + 1, 1_000_000]
    };
    let hks_k = c.integer("--hks-k", size > 101 || from_file, 2, hi, &fail, !from_file);
    if hks_k.is_none() && !from_file && size <= 100 && c.valid_so_far() {
        // The default (100) needs more vertices.
        c.push("--hks-k", &hi.to_string());
    }
    from_file
}

// ---------------------------------------------------------------------------------------------
// One property per command

#[test]
fn info_ends_cleanly_on_any_arguments() {
    property("info", 1, |c| {
        c.mesh("MESH", &MESHES, &ODD_MESHES);
        if c.flag("--json") {
            c.stdout = Stdout::Json;
        }
    });
}

#[test]
fn basis_ends_cleanly_on_any_arguments() {
    property("basis", 1, |c| {
        let m = c.mesh("MESH", &MESHES, &ODD_MESHES);
        let n = m.as_ref().map_or(162, |m| m.n);
        let k = c
            .integer(
                "-k",
                n > 101,
                1,
                (n - 1).min(20),
                &[0, n, n + 1, 1_000_000],
                true,
            )
            .map_or(100, |k| k.parse().unwrap_or(0));
        c.output("-o", false, &["npy", "txt"], false, |path| Check::Matrix {
            path,
            rows: n,
            cols: Some(k),
            values: Values::Finite,
        });
        c.output("--eigenvalues", true, &["npy", "txt"], false, |path| {
            Check::Matrix {
                path,
                rows: k,
                cols: None,
                values: Values::Spectrum,
            }
        });
        c.choice("--mass", true, &["barycentric", "voronoi"]);
    });
}

#[test]
fn descriptor_ends_cleanly_on_any_arguments() {
    property("descriptor", 1, |c| {
        let m = c.mesh("MESH", &MESHES, &ODD_MESHES);
        let n = m.as_ref().map_or(162, |m| m.n);
        let mut columns = 0;
        let mut wks = false;
        if c.edge() {
            let both = c.coin(0.5);
            c.record("--hks", if both { "and --wks" } else { "missing" }, true);
            if both {
                c.push("--hks", "0.1");
                c.push("--wks", "3");
            }
        } else if c.coin(0.5) {
            let count = c.int(1, 3);
            let times: Vec<String> = (0..count)
                .map(|_| format!("{:.4}", c.rng.random_range(0.001..5.0)))
                .collect();
            let fail = strings(&[
                "0", "-1", "nan", "inf", "", ",", "0.1,", "0.1,,0.2", "0.1;0.2", "abc", "-1e-308",
            ]);
            let odd = strings(&["1e16", "1e308", "1e-308", "5e-324", "0.01,1e16", "1e-12"]);
            if let Some(v) = c.value("--hks", false, &[times.join(",")], &fail, &odd) {
                columns = v.split(',').count();
            }
            c.flag("--no-scaling");
        } else if let Some(v) = c.integer("--wks", false, 1, 20, &[0, 1_000_000_000], true) {
            columns = v.parse().unwrap_or(0);
            wks = true;
        }
        // The WKS needs two distinct nonzero eigenvalues: k >= 3.
        let (lo, mut fail) = if wks { (3, vec![1, 2]) } else { (2, vec![]) };
        fail.extend([0, n, n + 1, 1_000_000]);
        c.integer("-k", n > 101, lo, (n - 1).min(20), &fail, true);
        c.output("-o", false, &["npy", "txt"], false, |path| Check::Matrix {
            path,
            rows: n,
            cols: Some(columns),
            values: Values::NonNegative,
        });
    });
}

#[test]
fn persistence_ends_cleanly_on_any_arguments() {
    property("persistence", 1, |c| {
        let m = c.mesh("MESH", &MESHES, &ODD_MESHES);
        let n = m.as_ref().map_or(162, |m| m.n);
        function_args(c, m.as_ref().map(|m| m.n));
        let sublevel = c.flag("--sublevel");
        c.flag("--infinite");
        let json = c.flag("--json");
        let out = c.output("-o", true, &["csv", "txt"], false, |path| Check::Diagram {
            path,
            json,
            sublevel,
            n,
        });
        if out.is_none() {
            c.stdout = Stdout::Diagram { json, sublevel, n };
        }
        c.output("--plot", true, &["png", "svg"], true, |path| Check::Image {
            path,
        });
    });
}

#[test]
fn distance_ends_cleanly_on_any_arguments() {
    property("distance", 1, |c| {
        let a = c.input(
            "A",
            false,
            &strings(DIAGRAMS),
            &strings(BAD_DIAGRAMS),
            &strings(ODD_DIAGRAMS),
        );
        let b = c.input(
            "B",
            false,
            &strings(DIAGRAMS),
            &strings(BAD_DIAGRAMS),
            &strings(ODD_DIAGRAMS),
        );
        if c.coin(0.2) {
            c.flag("--bottleneck");
        } else {
            let domain = strings(&["1", "1.5", "2", "3", "inf", "1000", "200", "1e6"]);
            let fail = strings(&["0", "0.5", "-1", "nan", "", "abc", "-inf", "0.999"]);
            let odd = strings(&["1e308", "1e16", "infinity", "1.0000001"]);
            c.value("--wasserstein", true, &domain, &fail, &odd);
            let domain = strings(&["1", "2", "inf", "500", "1.5"]);
            c.value("--ground", true, &domain, &fail, &odd);
        }
        c.output("--matching", true, &["csv"], false, |path| Check::Csv {
            path,
            header: "a,b,cost".into(),
        });
        c.stdout = Stdout::Distance {
            zero: a.is_some() && a == b,
        };
    });
}

#[test]
fn simplify_ends_cleanly_on_any_arguments() {
    property("simplify", 2, |c| {
        let m = c.mesh("MESH", &MESHES, &ODD_MESHES);
        let n = m.as_ref().map_or(162, |m| m.n);
        function_args(c, m.as_ref().map(|m| m.n));
        // More maxima than the function has keeps them all.
        c.integer("--keep", true, 1, 3, &[], false);
        let hi = (n - 1).clamp(2, 15);
        if c.integer("-k", n > 41, 2, hi, &[0, n, n + 1, 1_000_000], true)
            .is_none()
            && n <= 41
            && c.valid_so_far()
        {
            c.push("-k", &hi.to_string());
        }
        let fail = strings(INT_FAIL);
        let odd = strings(&["0", "1", "100000"]);
        let domain: Vec<String> = (0..3).map(|_| c.int(5, 60).to_string()).collect();
        c.value("--max-iter", true, &domain, &fail, &odd);
        c.output("-o", false, &["txt", "npy"], false, |path| Check::Matrix {
            path,
            rows: n,
            cols: None,
            values: Values::Finite,
        });
        diagrams_option(c, &["before", "after"]);
        c.output("--render", true, &["png"], true, |path| Check::Image {
            path,
        });
    });
}

/// `--diagrams PREFIX`: PREFIX_{suffix}.csv for each suffix.
fn diagrams_option(c: &mut Case, suffixes: &[&str]) {
    let prefix = c.fx.fresh("p", "");
    let fail = strings(&["nope/deeper/p", "dir.off/../nope/p"]);
    // PREFIX_before.csv and the rest are plain names even for these.
    let odd = strings(&["out/", "", "dir.off/p"]);
    if let Some(v) = c.value("--diagrams", true, &[prefix], &fail, &odd) {
        if !fail.contains(&v) {
            for s in suffixes {
                c.checks.push(Check::Csv {
                    path: format!("{v}_{s}.csv"),
                    header: "birth,death".into(),
                });
            }
        }
    }
}

/// A function argument of `align`: a file for an `n`-vertex mesh or `hks:T`.
fn align_function(c: &mut Case, name: &str, n: usize) -> String {
    let (mut fail, odd) = function_edges(n);
    fail.extend(strings(&[
        "hks:", "hks:0", "hks:-1", "hks:nan", "hks:inf", "hks:abc", "HKS:0.1",
    ]));
    let mut domain = functions_for(n);
    domain.push("hks:0.05".into());
    domain.push("hks:0.5".into());
    let v = c
        .value(name, false, &domain, &fail, &odd)
        .unwrap_or_default();
    if !v.starts_with("hks:") && !v.is_empty() && !v.starts_with("/dev") {
        c.inputs.push(v.clone());
    }
    v
}

#[test]
fn align_ends_cleanly_on_any_arguments() {
    property("align", 2, |c| {
        let m1 = c.mesh("MESH1", &MESHES, &ODD_MESHES);
        let n1 = m1.as_ref().map_or(162, |m| m.n);
        let f1 = align_function(c, "FUNCTION1", n1);
        let m2 = c.mesh("MESH2", &MESHES, &ODD_MESHES);
        let n2 = m2.as_ref().map_or(162, |m| m.n);
        let f2 = align_function(c, "FUNCTION2", n2);
        c.choice("--distance", true, &["bottleneck", "w2"]);
        let raw = c.flag("--raw-target");
        // -k eigenpairs on MESH2, and on MESH1 unless the target is its raw diagram.
        let k_small = if raw { n2 } else { n1.min(n2) };
        let hi = (k_small - 1).clamp(2, 15);
        if c.integer("-k", k_small > 41, 2, hi, &[0, k_small, 1_000_000], true)
            .is_none()
            && k_small <= 41
            && c.valid_so_far()
        {
            c.push("-k", &hi.to_string());
        }
        // --hks-k eigenpairs on each mesh whose function is an HKS.
        let hks_small = [(&f1, n1), (&f2, n2)]
            .iter()
            .filter(|(f, _)| f.starts_with("hks:"))
            .map(|(_, n)| *n)
            .min();
        let h = hks_small.unwrap_or(162);
        let hi = (h - 1).clamp(2, 15);
        let fail = if hks_small.is_some() {
            vec![0, h, 1_000_000]
        } else {
            vec![]
        };
        if c.integer("--hks-k", h > 101, 2, hi, &fail, hks_small.is_some())
            .is_none()
            && h <= 101
            && c.valid_so_far()
        {
            c.push("--hks-k", &hi.to_string());
        }
        let domain: Vec<String> = (0..3).map(|_| c.int(5, 40).to_string()).collect();
        c.value(
            "--max-iter",
            true,
            &domain,
            &strings(INT_FAIL),
            &strings(&["0", "1", "100000"]),
        );
        c.output("-o", false, &["txt", "npy"], false, |path| Check::Matrix {
            path,
            rows: n2,
            cols: None,
            values: Values::Finite,
        });
        diagrams_option(c, &["before", "after", "target"]);
        c.output("--render", true, &["png"], true, |path| Check::Image {
            path,
        });
    });
}

/// The matching options of `match` and `bench`, in domains small enough for 162-vertex meshes.
/// Returns `(k, zoomout_to)` as given (defaults 50 and max(100, k)).
fn matching_args(c: &mut Case, n: usize) -> (usize, usize) {
    let k = c
        .integer("-k", false, 2, 10, &[0, 1, 65, 200, 1_000_000], true)
        .and_then(|v| v.parse().ok())
        .unwrap_or(50);
    // ZoomOut grows the map: --zoomout-to above -k, below the vertex count.
    let fail = vec![0, 1, k, n, n + 1, 1_000_000];
    let zoomout = c
        .integer(
            "--zoomout-to",
            true,
            k.min(64) + 1,
            k.min(64) + 20,
            &fail,
            true,
        )
        .and_then(|v| v.parse().ok())
        .unwrap_or(100.max(k));
    // The WKS needs two distinct nonzero eigenvalues.
    c.integer(
        "--descriptor-k",
        true,
        3,
        30,
        &[0, 1, 2, n, 1_000_000],
        true,
    );
    c.integer("--energies", true, 1, 60, &[0, 1_000_000_000], true);
    c.integer("--energy-step", true, 1, 10, &[0], false);
    c.float(
        "--sigma-factor",
        true,
        0.5,
        12.0,
        &["0", "-0", "-1", "-1e308"],
        &[],
    );
    for w in ["--w-desc", "--w-lap", "--w-comm", "--w-orient"] {
        c.float(w, true, 0.0, 10.0, &["-1", "-1e308"], &[]);
    }
    c.flag("--full-wks");
    (k, zoomout)
}

/// A setting's key, its valid values, values to refuse and odd ones.
type Setting = (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
    &'static [&'static str],
);

/// Settings of a topological method with values cheap on 162 vertices, and edges: values to
/// refuse, and odd ones that may be accepted.
const TOPO_SETTINGS: &[Setting] = &[
    (
        "rounds",
        &["1", "2"],
        &[
            "0",
            "-1",
            "",
            "x",
            "10001",
            "1000000000",
            "18446744073709551615",
        ],
        &[],
    ),
    (
        "regions",
        &["2", "3", "4"],
        &["0", "163", "1000000000", "18446744073709551615", "1.5"],
        &["1", "162"],
    ),
    (
        "iters",
        &["1", "2", "3"],
        &["-1", "18446744073709551616", "nan"],
        &["0"],
    ),
    (
        "draws",
        &["1", "2"],
        &["0", "1001", "1000000000", "18446744073709551615"],
        &[],
    ),
    (
        "seed",
        &["0", "7"],
        &["-1", "x", ""],
        &["18446744073709551615"],
    ),
    (
        "data",
        &["0", "0.5"],
        &["-1", "nan", "inf", "-inf", "x"],
        &["1e308", "5e-324"],
    ),
    ("lap", &["0", "10"], &["-1", "nan", "inf"], &["1e308"]),
    ("prox", &["0", "1"], &["-1e-300", "nan"], &["1e308"]),
    ("cw", &["1", "2"], &["-1", "inf"], &["0", "1e308"]),
    (
        "energy",
        &["persist", "cont", "cont_w2"],
        &["none", "", "CONT"],
        &[],
    ),
    ("carrier", &["target", "source", "both"], &["all", ""], &[]),
    ("sampling", &["random", "fps"], &["grid", ""], &[]),
    ("conversion", &["nearest", "adjoint"], &["exact"], &[]),
    (
        "pick",
        &["0", "1", "class", "flip", "orient", "energy"],
        &["2", "best", ""],
        &[],
    ),
];

/// A method as `--refine` or an entry of `--methods` spells it, settings included, with one
/// setting (or the spelling) at an edge when it is this option's turn.
fn method(c: &mut Case, name: &str, optional: bool, none: bool) -> Option<String> {
    let edge = c.edge();
    if !edge && optional && c.coin(0.3) {
        return None;
    }
    let mut bases = vec![
        "icp",
        "zoomout",
        "topo",
        "proj",
        "topo+zoomout",
        "proj+zoomout",
    ];
    bases.push(if none { "none" } else { "init" });
    let base = c.pick(&bases);
    let topo = base.starts_with("topo") || base.starts_with("proj");
    let mut settings: Vec<String> = Vec::new();
    if topo {
        // Few, small rounds: each costs a partition and an optimisation.
        for key in ["rounds", "regions", "iters"] {
            let (_, domain, _, _) = TOPO_SETTINGS.iter().find(|s| s.0 == key).unwrap();
            settings.push(format!("{key}={}", c.pick(domain)));
        }
        for _ in 0..c.int(0, 2) {
            let (key, domain, _, _) = c.pick(&TOPO_SETTINGS[3..]);
            if !settings.iter().any(|s| s.starts_with(&format!("{key}="))) {
                settings.push(format!("{key}={}", c.pick(domain)));
            }
        }
    }
    let mut must_fail = false;
    if edge {
        must_fail = true;
        match c.int(0, 5) {
            0..=2 if topo => {
                // One setting at an edge (replacing its valid value, if any).
                let (key, _, fail, odd) = c.pick(TOPO_SETTINGS);
                let from_fail = odd.is_empty() || c.coin(0.7);
                let v = if from_fail { c.pick(fail) } else { c.pick(odd) };
                must_fail = from_fail;
                settings.retain(|s| !s.starts_with(&format!("{key}=")));
                settings.push(format!("{key}={v}"));
            }
            0..=2 => settings.push("seed=1".into()),
            3 => {
                let odd = c.pick(&["bogus=1", "rounds", "", "=", "rounds=1=2"]);
                settings.push(odd.to_string());
            }
            4 => {
                let s = c.pick(&[
                    "nope",
                    "ICP",
                    "",
                    "topo zoomout",
                    "topo+icp",
                    "init+zoomout",
                ]);
                let v = s.to_string();
                c.record(name, &v, true);
                c.push(name, &v);
                return Some(v);
            }
            _ => {
                // A setting given twice: the last one counts, or it is refused.
                must_fail = false;
                settings.push(if topo { "rounds=1" } else { "seed=1" }.into());
                must_fail |= !topo;
            }
        }
    }
    let mut v = base.to_string();
    for s in &settings {
        v.push(':');
        v.push_str(s);
    }
    if edge {
        c.record(name, &v, must_fail);
    }
    c.push(name, &v);
    Some(v)
}

#[test]
fn match_ends_cleanly_on_any_arguments() {
    property("match", 2, |c| {
        let big: Vec<MeshFile> = MESHES.iter().filter(|m| m.n == 162).cloned().collect();
        let small: Vec<MeshFile> = MESHES.iter().filter(|m| m.n < 162).cloned().collect();
        let m1 = c.mesh("MESH1", &big, &small);
        let m2 = c.mesh("MESH2", &big, &small);
        let (n1, n2) = (m1.map_or(162, |m| m.n), m2.map_or(162, |m| m.n));
        let lm_domain = strings(&["auto", "none", "lm.txt", "lm1.txt"]);
        let lm_fail = strings(&[
            "lm_oob.txt",
            "lm_words.txt",
            "lm_one.txt",
            "missing.txt",
            "dir.off",
            "",
        ]);
        let lm_odd = strings(&["empty.txt", "lm_many.txt", "AUTO"]);
        if let Some(l) = c.value("--landmarks", true, &lm_domain, &lm_fail, &lm_odd) {
            if l.ends_with(".txt") || l == "dir.off" {
                c.inputs.push(l);
            }
        }
        let refine = method(c, "--refine", true, true);
        let (k, zoomout_to) = matching_args(c, n1.min(n2));
        let fresh = c.fx.fresh("m", "");
        let nested = format!("{}/deep/er", c.fx.fresh("m", ""));
        let fail = strings(&["bumpy2.off", "/dev/null", "", "empty.txt"]);
        let v = c.value("-o", false, &[fresh.clone(), nested.clone()], &fail, &[]);
        if let Some(v) = v.filter(|v| *v == fresh || *v == nested) {
            c.dirs
                .push(v.split('/').take(2).collect::<Vec<_>>().join("/"));
            c.checks.push(Check::P2p {
                path: format!("{v}/p2p_21.txt"),
                len: n2,
                range: n1,
            });
            let zoomed = refine.as_deref().is_some_and(|r| r.contains("zoomout"));
            let size = if zoomed { zoomout_to } else { k };
            c.checks.push(Check::Matrix {
                path: format!("{v}/fmap_12.txt"),
                rows: size,
                cols: Some(size),
                values: Values::Finite,
            });
        }
    });
}

#[test]
fn eval_ends_cleanly_on_any_arguments() {
    property("eval", 1, |c| {
        let sizes: Vec<MeshFile> = MESHES
            .iter()
            .filter(|m| m.name != "bumpy1.obj")
            .cloned()
            .collect();
        let s = c.mesh("SOURCE", &sizes, &ODD_MESHES[..0]);
        let t = c.mesh("TARGET", &sizes, &ODD_MESHES[..0]);
        let (ns, nt) = (s.map_or(162, |m| m.n), t.map_or(162, |m| m.n));
        let one_based = c.coin(0.3);
        let b = if one_based { "1" } else { "" };
        let mut maps = vec![format!("map{b}_{ns}_{nt}.txt")];
        if ns == nt {
            maps.push(format!("id{b}_{ns}.txt"));
        }
        let mut fail = strings(BAD_MAPS);
        // A map from a mesh of another size: the wrong number of entries.
        fail.push(format!(
            "map{b}_{}_{nt}.txt",
            if ns == 162 { 42 } else { 162 }
        ));
        let map = c.input("--map", false, &maps, &fail, &[]);
        let mut gts = maps.clone();
        if ns == nt {
            gts.push("identity".into());
        }
        let gt = c.value("--gt", ns == nt, &gts, &fail, &strings(&["IDENTITY"]));
        if let Some(g) = &gt {
            if g != "identity" && !g.is_empty() && !g.starts_with("/dev") {
                c.inputs.push(g.clone());
            }
        } else if ns != nt && c.valid_so_far() {
            // Meshes of different sizes need a ground-truth file.
            c.push("--gt", &maps[0]);
        }
        if one_based {
            c.args.push("--one-based".into());
        }
        c.choice("--geodesics", true, &["exact", "heat"]);
        c.output("--curve", true, &["csv"], false, |path| Check::Curve {
            path,
        });
        c.output("--plot", true, &["png", "svg"], true, |path| Check::Image {
            path,
        });
        // The identity map against the identity ground truth has no error.
        let identity = |v: &str| v.starts_with("id");
        c.stdout = Stdout::MeanError {
            zero: map.as_deref().is_some_and(identity) && gt.as_deref().is_none_or(identity),
        };
    });
}

#[test]
fn bench_ends_cleanly_on_any_arguments() {
    property("bench", 2, |c| {
        let fail = strings(&["missing", "bumpy2.off", "", "out", "data/corres"]);
        if let Some(d) = c.value("--data", false, &["data".to_string()], &fail, &[]) {
            if d == "data" {
                for s in ["data/a.off", "data/b.ply", "data/c.obj"] {
                    c.inputs.push(s.into());
                }
            }
        }
        let pfail = strings(&[
            "pairs_missing.txt",
            "pairs_bad.txt",
            "pairs_words.txt",
            "empty.txt",
            "missing.txt",
            "dir.off",
            "",
        ]);
        c.input(
            "--pairs",
            false,
            &strings(&["pairs.txt", "pairs2.txt"]),
            &pfail,
            &[],
        );
        let gt = c
            .choice("--gt", true, &["identity", "vts"])
            .unwrap_or("identity".into());
        // Methods: init and up to two more, one of them possibly at an edge; or a list at an edge.
        if c.coin(0.8) {
            let mut names = vec!["init".to_string()];
            let before = c.args.len();
            for _ in 0..c.int(0, 2) {
                if let Some(m) = method(c, "--methods", false, false) {
                    names.push(m);
                }
            }
            // The entries were pushed as options: gather them into one list.
            c.args.truncate(before);
            let culprit = c.culprit.as_ref().is_some_and(|k| k.option == "--methods");
            if !culprit {
                // A valid list names each method once.
                let mut seen = Vec::new();
                names.retain(|m| {
                    let new = !seen.contains(m);
                    seen.push(m.clone());
                    new
                });
            }
            // The error is to name the entry at the edge (recorded by `method`), or the one
            // listed twice.
            let twice = names
                .iter()
                .enumerate()
                .find(|(i, m)| names[..*i].contains(m))
                .map(|(_, m)| m.clone());
            if let (true, Some(m)) = (culprit, twice) {
                c.record("--methods", &m, true);
            }
            let list = names.join(",");
            c.push("--methods", &list);
        } else {
            let fail = strings(&["init,init", "init,", ",", "init,,icp", "", "init;icp"]);
            c.value("--methods", true, &strings(&["init,icp"]), &fail, &[]);
        }
        // Landmarks: a count with a first point, none, the tips, or a file.
        let points = if gt == "vts" { VTS_POINTS } else { 162 };
        match c.int(0, 3) {
            0 => {
                let n = c.integer("--landmarks", false, 1, 4, &[points + 1, 100_000], true);
                if n.as_deref().is_some_and(|n| n != "0") {
                    let first = c.int(0, points - 1);
                    let fail = vec![points, 100_000];
                    let name = if gt == "vts" || c.coin(0.5) {
                        "--landmark-point"
                    } else {
                        "--landmark-template"
                    };
                    c.integer(name, false, first, first, &fail, true);
                }
            }
            1 => {
                c.value(
                    "--landmarks",
                    false,
                    &strings(&["0", "auto"]),
                    &strings(&["AUTO", "none", ""]),
                    &[],
                );
            }
            _ => {
                let lf = strings(&["lmf_bad.txt", "lmf_oob.txt", "missing.txt", "empty.txt"]);
                c.input("--landmark-file", false, &["lmf.txt".to_string()], &lf, &[]);
            }
        }
        let jfail = vec![0];
        c.integer("--jobs", true, 1, 2, &jfail, false);
        let (_k, _z) = matching_args(c, 162);
        c.choice("--geodesics", true, &["exact", "heat"]);
        c.integer("--limit", true, 1, 3, &[0], false);
        let fresh = c.fx.fresh("b", "");
        let nested = format!("{}/deep", c.fx.fresh("b", ""));
        let ofail = strings(&["bumpy2.off", "/dev/null", "", "pairs.txt"]);
        if let Some(v) = c.value("-o", false, &[fresh.clone(), nested.clone()], &ofail, &[]) {
            if v == fresh || v == nested {
                c.dirs
                    .push(v.split('/').take(2).collect::<Vec<_>>().join("/"));
                c.checks.push(Check::Json {
                    path: format!("{v}/summary.json"),
                });
                c.checks.push(Check::Csv {
                    path: format!("{v}/pairs.csv"),
                    header: "source,target".into(),
                });
                c.checks.push(Check::Csv {
                    path: format!("{v}/curves.csv"),
                    header: "threshold,".into(),
                });
                c.checks.push(Check::Image {
                    path: format!("{v}/curves.png"),
                });
                c.checks.push(Check::Html {
                    path: format!("{v}/report.html"),
                });
            }
        }
    });
}

#[test]
fn render_ends_cleanly_on_any_arguments() {
    property("render", 1, |c| {
        let m = c.mesh("MESH", &MESHES, &ODD_MESHES);
        let n = m.as_ref().map_or(162, |m| m.n);
        match c.int(0, 2) {
            0 => {
                let (fail, odd) = function_edges(n);
                if c.input("--function", false, &functions_for(n), &fail, &odd)
                    .is_some()
                {
                    c.flag("--diverging");
                    let fail = strings(&[
                        "1,0", "0,0", "nan,1", "0,inf", "-inf,1", "", "1", "a,b", "0,1,2",
                    ]);
                    let odd = strings(&[
                        "-1e308,1e308",
                        "-1e300,1e300",
                        "0,1e-300",
                        "1e308,1.7e308",
                        "-5e-324,5e-324",
                    ]);
                    c.value(
                        "--range",
                        true,
                        &strings(&["-1,1", "0,0.5", "-0.25,2"]),
                        &fail,
                        &odd,
                    );
                    c.flag("--colorbar");
                }
            }
            // A texture through a map (there are map files for these sizes only).
            1 if [12, 42, 162].contains(&n) => {
                let ns = [12usize, 42, 162];
                let nt = c.pick(&ns);
                let target: Vec<String> = MESHES
                    .iter()
                    .filter(|m| m.n == nt)
                    .map(|m| m.name.to_string())
                    .collect();
                let one_based = c.coin(0.3);
                let b = if one_based { "1" } else { "" };
                let map = format!("map{b}_{n}_{nt}.txt");
                let mut fail = strings(BAD_MAPS);
                fail.push(format!("map{b}_42_{nt}.txt"));
                fail.retain(|f| *f != map);
                c.input("--map", false, &[map], &fail, &[]);
                c.input("--texture-from", false, &target, &strings(BAD_MESHES), &[]);
                if one_based {
                    c.args.push("--one-based".into());
                }
                c.choice("--texture", true, &["checker-xyz", "xyz", "checker"]);
                c.integer("--squares", true, 1, 20, &[0, 1_048_577], true);
            }
            _ => {}
        }
        let views = ["front", "side", "back", "top", "30,20", "-45,-10", "0,90"];
        let mut chosen: Vec<String> = (0..c.int(1, 3))
            .map(|_| c.pick(&views).to_string())
            .collect();
        if c.edge() {
            let fail = strings(&[
                "",
                "left",
                "0,91",
                "nan,0",
                "0,nan",
                "inf,0",
                "0",
                "0,0,0",
                "1e308,100",
            ]);
            let odd = strings(&["1e308,0", "-720,-90", "0,-90", "5e-324,5e-324", "FRONT"]);
            let must_fail = c.coin(0.6);
            let v = if must_fail {
                c.pick(&fail)
            } else {
                c.pick(&odd)
            };
            c.record("--view", &v, must_fail);
            chosen[0] = v;
        } else if c.coin(0.3) {
            chosen.clear();
        }
        for v in &chosen {
            c.push("--view", v);
        }
        c.choice("--up", true, &["x", "y", "z"]);
        let big = vec![0, 16_385, 100_000];
        c.integer("--width", true, 160, 400, &big, true);
        c.integer("--height", true, 40, 300, &big, true);
        c.flag("--transparent");
        c.flag("--wireframe");
        c.integer("--supersample", true, 1, 3, &[0, 5, 1_000], true);
        c.output("-o", false, &["png", "svg"], true, |path| Check::Image {
            path,
        });
    });
}

// ---------------------------------------------------------------------------------------------
// What the properties found: one named case each, on the same fixture

/// Run `tofu args` in a fresh fixture; also returns the folder's listing before and after.
fn run_in_fixture(args: &[&str]) -> (Run, bool) {
    let fx = Fixture::new();
    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    let before = snapshot(fx.path());
    let run = run_tofu(fx.path(), &args);
    let unchanged = snapshot(fx.path()) == before;
    (run, unchanged)
}

/// The run failed with exit `code`, one `error:` line holding every string of `want`, no panic,
/// and nothing written.
fn refused(args: &[&str], code: i32, want: &[&str]) {
    let (run, unchanged) = run_in_fixture(args);
    let errors: Vec<&str> = run
        .stderr
        .lines()
        .filter(|l| l.starts_with("error:"))
        .collect();
    assert_eq!(run.code, Some(code), "{args:?}: {}", run.stderr);
    assert_eq!(errors.len(), 1, "{args:?}: {}", run.stderr);
    for w in want {
        assert!(
            errors[0].contains(w),
            "{args:?}: wanted '{w}' in {}",
            errors[0]
        );
    }
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    assert!(unchanged, "{args:?} failed but wrote");
}

/// The run succeeded.
fn accepted(args: &[&str]) {
    let (run, _) = run_in_fixture(args);
    assert_eq!(run.code, Some(0), "{args:?}: {}", run.stderr);
}

/// Errors of the eigensolver named neither the mesh nor the option ("invalid mesh: vertex 12 is
/// not part of any non-degenerate face", "asked for k = 12 eigenpairs of a problem of size n =
/// 12").
#[test]
fn eigenpair_errors_name_the_mesh_and_the_option() {
    refused(
        &["basis", "lonely.off", "-k", "4", "-o", "out/b.npy"],
        1,
        &["lonely.off", "zero mass"],
    );
    refused(
        &["basis", "ico0.off", "-k", "12", "-o", "out/b.npy"],
        1,
        &["ico0.off", "-k 12", "12 vertices"],
    );
    refused(
        &[
            "descriptor",
            "lonely.off",
            "--wks",
            "4",
            "-k",
            "9",
            "-o",
            "out/d.npy",
        ],
        1,
        &["lonely.off"],
    );
    refused(
        &["persistence", "ico1.ply", "--hks", "0.1"],
        1,
        &["ico1.ply", "--hks-k 100", "42 vertices"],
    );
}

/// The WKS of fewer than 3 eigenpairs failed on "wks: need two distinct nonzero eigenvalues",
/// naming neither -k nor the file; the matching descriptors likewise for --descriptor-k 2.
#[test]
fn the_wks_needs_three_eigenpairs() {
    refused(
        &[
            "descriptor",
            "bumpy2.off",
            "--wks",
            "10",
            "-k",
            "2",
            "-o",
            "out/d.npy",
        ],
        2,
        &["-k 2", "at least 3"],
    );
    refused(
        &[
            "match",
            "bumpy2.off",
            "bumpy2b.ply",
            "-k",
            "8",
            "--descriptor-k",
            "2",
            "-o",
            "out/m",
        ],
        2,
        &["--descriptor-k", "at least 3"],
    );
}

/// simplify and align computed max(-k, --hks-k) eigenpairs even for a function read from a file,
/// so on a 42-vertex mesh `-k 10` failed for the unused --hks-k default of 100.
#[test]
fn a_function_file_needs_no_hks_eigenpairs() {
    accepted(&[
        "simplify",
        "ico1.ply",
        "--function",
        "f42.txt",
        "-k",
        "10",
        "--max-iter",
        "5",
        "-o",
        "out/s.txt",
    ]);
    accepted(&[
        "align",
        "ico1.ply",
        "f42.txt",
        "bumpy1.obj",
        "g42.txt",
        "-k",
        "10",
        "--max-iter",
        "5",
        "-o",
        "out/a.txt",
    ]);
}

/// An HKS time given as a function argument or in a list was refused without saying which
/// ("'abc' is not a number (HKS time)").
#[test]
fn hks_time_errors_quote_the_argument() {
    refused(
        &[
            "align",
            "bumpy2.off",
            "hks:0.1",
            "bumpy2b.ply",
            "hks:abc",
            "-o",
            "out/a.txt",
        ],
        2,
        &["'hks:abc'"],
    );
    refused(
        &[
            "align",
            "bumpy2.off",
            "hks:0",
            "bumpy2b.ply",
            "f162.txt",
            "-o",
            "out/a.txt",
        ],
        2,
        &["'hks:0'", "positive"],
    );
    refused(
        &[
            "descriptor",
            "bumpy2.off",
            "--hks",
            "0.1,,0.2",
            "-o",
            "out/d.npy",
        ],
        2,
        &["--hks '0.1,,0.2'"],
    );
    refused(
        &["persistence", "bumpy2.off", "--hks", "nan"],
        2,
        &["--hks", "NaN"],
    );
}

/// An empty path was read as a file named "" (": No such file or directory").
#[test]
fn empty_paths_are_usage_errors_naming_the_option() {
    refused(
        &[
            "eval",
            "bumpy2.off",
            "bumpy2b.ply",
            "--map",
            "id_162.txt",
            "--gt",
            "",
        ],
        2,
        &["--gt is empty"],
    );
    refused(
        &[
            "match",
            "bumpy2.off",
            "bumpy2b.ply",
            "--landmarks",
            "",
            "-k",
            "8",
            "-o",
            "out/m",
        ],
        2,
        &["--landmarks is empty"],
    );
    refused(
        &[
            "align",
            "bumpy2.off",
            "",
            "bumpy2b.ply",
            "f162.txt",
            "-o",
            "out/a.txt",
        ],
        2,
        &["''", "hks:T"],
    );
}

/// `-k 18446744073709551615` panicked on `k * k` overflowing (and would have wrapped to 1 in a
/// release build).
#[test]
fn a_huge_map_size_is_refused_without_overflow() {
    refused(
        &[
            "match",
            "bumpy2.off",
            "bumpy2b.ply",
            "-k",
            "18446744073709551615",
            "-o",
            "out/m",
        ],
        2,
        &["-k", "too large", "k <= 64"],
    );
}

/// The matching settings ZoomOut, the WKS and the solve cannot use were found only after both
/// bases were computed, under the library's names (`zoomout_to must exceed k`), or not at all (a
/// weight below the solve's rounding, 1e9 energies).
#[test]
fn matching_settings_are_refused_up_front_naming_the_option() {
    let base = [
        "match",
        "bumpy2.off",
        "bumpy2b.ply",
        "-k",
        "8",
        "-o",
        "out/m",
    ];
    let with = |extra: &[&'static str]| [&base[..], extra].concat();
    refused(
        &with(&["--zoomout-to", "8", "--refine", "zoomout"]),
        2,
        &["--zoomout-to: 8 is equal to -k 8"],
    );
    refused(
        &with(&["--energies", "1000000000"]),
        2,
        &["--energies", "1000000000"],
    );
    refused(
        &with(&["--w-desc", "1e16"]),
        2,
        &["--w-desc 1e16", "--w-orient", "set --w-orient to 0"],
    );
    refused(&with(&["--w-orient", "5e-324"]), 2, &["--w-orient 5e-324"]);
    // Huge weights are fine: only their ratios matter.
    accepted(&with(&[
        "--w-desc",
        "1e308",
        "--w-lap",
        "1e308",
        "--w-comm",
        "1e308",
        "--w-orient",
        "1e308",
    ]));
    // A bandwidth that underflows named nothing ("descriptors.d1[0, 0] = NaN is not finite").
    refused(
        &with(&["--sigma-factor", "5e-324"]),
        1,
        &["bumpy2.off", "sigma", "5e-324"],
    );
}

/// Topological settings beyond memory aborted the process (an 80 GB allocation for
/// `draws=1000000000`), and one beyond the shape failed without naming the method.
#[test]
fn topological_settings_are_bounded_and_named() {
    let base = [
        "match",
        "bumpy2.off",
        "bumpy2b.ply",
        "-k",
        "6",
        "-o",
        "out/m",
    ];
    let with = |m: &'static str| [&base[..], &["--refine", m]].concat();
    refused(
        &with("topo:rounds=1:regions=2:iters=2:draws=1000000000"),
        2,
        &["draws=1000000000 is more than 1000"],
    );
    refused(
        &with("topo:rounds=1000000000"),
        2,
        &["rounds=1000000000 is more than 10000"],
    );
    refused(
        &with("topo:rounds=1:regions=163:iters=1"),
        1,
        &["method 'topo:rounds=1:regions=163:iters=1'", "163 regions"],
    );
}

/// A function too large for the optimisation was refused without naming it.
#[test]
fn a_non_finite_optimisation_names_the_function() {
    refused(
        &[
            "align",
            "bumpy2b.ply",
            "hks:0.5",
            "ico2.obj",
            "huge162.txt",
            "--raw-target",
            "--distance",
            "w2",
            "-o",
            "out/a.txt",
        ],
        1,
        &["huge162.txt", "non-finite energy"],
    );
}
