//! `tofu simplify --basis FILE`: a basis written by `tofu basis` gives the very result of a
//! computed one, and a file that is not this mesh's basis is refused with a message naming it.

use std::path::Path;
use std::process::{Command, Output};
use tofu_geometry::shapes::bumpy_sphere;

fn tofu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .output()
        .expect("the tofu binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Write `rows x cols` row-major values as a text matrix.
fn write_text_matrix(p: &Path, data: &[f64], cols: usize) {
    let text: String = data
        .chunks(cols)
        .map(|r| {
            r.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect();
    std::fs::write(p, text).unwrap();
}

#[test]
fn a_basis_file_gives_the_result_of_a_computed_basis() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("m.off");
    tofu_geometry::io::write_off(&mesh, &bumpy_sphere(3, 4, 7)).unwrap();
    let basis = dir.path().join("b.npy");
    let o = tofu(&["basis", s(&mesh), "-k", "30", "-o", s(&basis)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (with, without) = (dir.path().join("with.txt"), dir.path().join("without.txt"));
    for (out, extra) in [(&without, vec![]), (&with, vec!["--basis", s(&basis)])] {
        let mut args = vec!["simplify", s(&mesh), "--hks", "0.01", "--hks-k", "30"];
        args.extend(["-k", "20", "-o", s(out)]);
        args.extend(extra);
        let o = tofu(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // The same vectors (stored exactly in .npy) and the same mass give bit-identical output; the
    // HKS uses the eigenvalues, here the Rayleigh quotients, equal to the solver's to ~1e-12,
    // so the function may differ in its last digits.
    let read = |p: &Path| -> Vec<f64> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| l.trim().parse().unwrap())
            .collect()
    };
    let (a, b) = (read(&with), read(&without));
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-8 * scale, "{x} vs {y}");
    }
    // A function file and the basis's own size: the vectors are those `tofu basis -k 30` computes
    // and no eigenvalue is used, so the output is byte-identical.
    let f = dir.path().join("f.txt");
    let n = bumpy_sphere(3, 4, 7).n_vertices();
    let values: Vec<f64> = (0..n).map(|i| ((i * 37 % 101) as f64).sin()).collect();
    write_text_matrix(&f, &values, 1);
    let (c, d) = (dir.path().join("c.txt"), dir.path().join("d.txt"));
    for (out, extra) in [(&c, vec![]), (&d, vec!["--basis", s(&basis)])] {
        let mut args = vec!["simplify", s(&mesh), "--function", s(&f), "-k", "30"];
        args.extend(["-o", s(out)]);
        args.extend(extra);
        let o = tofu(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert!(std::fs::read(&c).unwrap() == std::fs::read(&d).unwrap());
}

#[test]
fn a_file_that_is_not_this_meshs_basis_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("m.off");
    tofu_geometry::io::write_off(&mesh, &bumpy_sphere(3, 4, 7)).unwrap();
    let other = dir.path().join("other.off");
    tofu_geometry::io::write_off(&other, &bumpy_sphere(3, 4, 8)).unwrap();
    let small = dir.path().join("small.off");
    tofu_geometry::io::write_off(&small, &bumpy_sphere(2, 4, 7)).unwrap();
    let basis = dir.path().join("b.txt");
    let o = tofu(&["basis", s(&mesh), "-k", "12", "-o", s(&basis)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&basis).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let flat = |r: &[Vec<f64>]| r.iter().flatten().copied().collect::<Vec<f64>>();
    // Scaled by 2: not mass-normalised.
    let scaled = dir.path().join("scaled.txt");
    write_text_matrix(
        &scaled,
        &flat(&rows).iter().map(|x| 2.0 * x).collect::<Vec<_>>(),
        12,
    );
    // Columns 3 and 2 swapped: the eigenvalues are not ascending.
    let swapped = dir.path().join("swapped.txt");
    let sw: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.swap(2, 3);
            r.swap(3, 11);
            r
        })
        .collect();
    write_text_matrix(&swapped, &flat(&sw), 12);
    let f = dir.path().join("out.txt");
    let cases: [(&Path, &Path, &str, &str); 5] = [
        (
            &mesh,
            &basis,
            "20",
            "holds 12 eigenvectors, but -k 20 needs at least 20",
        ),
        (&small, &basis, "5", "rows, but"),
        (&other, &basis, "5", "mass norm"),
        (&mesh, &scaled, "5", "mass norm phi^T A phi = 4"),
        (&mesh, &swapped, "5", "not ascending"),
    ];
    for (m, b, k, expect) in cases {
        let o = tofu(&[
            "simplify",
            s(m),
            "--hks",
            "0.01",
            "--hks-k",
            "8",
            "-k",
            k,
            "--basis",
            s(b),
            "-o",
            s(&f),
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(expect), "expected '{expect}' in: {err}");
        assert!(err.contains(s(b)), "the file is named: {err}");
        assert_eq!(err.lines().filter(|l| l.starts_with("error:")).count(), 1);
        assert!(!f.exists(), "nothing written");
    }
}
