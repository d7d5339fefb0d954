//! Sharded benchmarks (issue 14): N separate `tofu bench --shard I/N` processes merged with
//! `tofu bench merge` give the per-pair errors, means and curves of one run to the last digit; an
//! interrupted run resumes from its journal; the basis cache gives the same numbers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tofu_geometry::shapes::bumpy_sphere;

fn tofu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .output()
        .expect("the tofu binary runs")
}

fn ok(args: &[&str]) -> String {
    let o = tofu(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Five bumpy spheres on one icosphere (identity ground truth) and eight pairs.
fn dataset(dir: &Path) -> (PathBuf, PathBuf) {
    let data = dir.join("data");
    std::fs::create_dir(&data).unwrap();
    for i in 0..5 {
        tofu_geometry::io::write_off(&data.join(format!("s{i}.off")), &bumpy_sphere(2, 4, 30 + i))
            .unwrap();
    }
    let pairs = dir.join("pairs.txt");
    std::fs::write(
        &pairs,
        "s0 s1 a\ns0 s2 a\ns1 s2 b\ns3 s4 b\ns4 s0 a\ns2 s3 c\ns0 s3 c\ns1 s4 a\n",
    )
    .unwrap();
    (data, pairs)
}

fn bench(data: &Path, pairs: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "bench",
        "--data",
        s(data),
        "--pairs",
        s(pairs),
        "--methods",
        "init,zoomout",
        "--landmark-template",
        "3",
        "-k",
        "8",
        "--zoomout-to",
        "16",
        "--descriptor-k",
        "16",
        "--jobs",
        "1",
        "-o",
        s(out),
    ];
    args.extend(extra);
    ok(&args)
}

/// A CSV without its `seconds` column (timings differ between runs; nothing else may).
fn without_seconds(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let header: Vec<&str> = text
        .lines()
        .find(|l| !l.starts_with('#'))
        .unwrap()
        .split(',')
        .collect();
    let col = header.iter().position(|c| *c == "seconds");
    text.lines()
        .map(|l| {
            if l.starts_with('#') {
                return l.to_string();
            }
            let cells: Vec<&str> = l.split(',').collect();
            cells
                .iter()
                .enumerate()
                .filter(|(i, _)| Some(*i) != col)
                .map(|(_, c)| *c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn errors_of(dir: &Path) -> serde_json::Value {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let mut m = v["methods"].clone();
    for (_, x) in m.as_object_mut().unwrap() {
        x.as_object_mut().unwrap().remove("seconds_per_pair");
    }
    serde_json::json!({"pairs": v["pairs"], "methods": m})
}

#[test]
fn shards_merged_equal_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let (data, pairs) = dataset(dir.path());
    let whole = dir.path().join("whole");
    bench(&data, &pairs, &whole, &[]);
    let n = 3;
    let shard_dirs: Vec<PathBuf> = (0..n)
        .map(|i| dir.path().join(format!("shard{i}")))
        .collect();
    // N separate processes, as an array job would run them.
    let children: Vec<_> = (0..n)
        .map(|i| {
            let spec = format!("{i}/{n}");
            Command::new(env!("CARGO_BIN_EXE_tofu"))
                .args([
                    "bench",
                    "--data",
                    s(&data),
                    "--pairs",
                    s(&pairs),
                    "--methods",
                    "init,zoomout",
                    "--landmark-template",
                    "3",
                    "-k",
                    "8",
                    "--zoomout-to",
                    "16",
                    "--descriptor-k",
                    "16",
                    "--jobs",
                    "1",
                    "--shard",
                    &spec,
                    "-o",
                    s(&shard_dirs[i]),
                ])
                .output()
                .unwrap()
        })
        .collect();
    let mut counts = Vec::new();
    for (i, c) in children.iter().enumerate() {
        assert!(
            c.status.success(),
            "shard {i}: {}",
            String::from_utf8_lossy(&c.stderr)
        );
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(shard_dirs[i].join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(v["shard"], format!("{i}/{n}"));
        counts.push(v["pairs"].as_u64().unwrap());
    }
    assert_eq!(counts.iter().sum::<u64>(), 8);
    assert!(
        counts.iter().all(|&c| (2..=3).contains(&c)),
        "unbalanced: {counts:?}"
    );

    let merged = dir.path().join("merged");
    let mut args = vec!["bench", "merge"];
    args.extend(shard_dirs.iter().map(|d| s(d)));
    args.extend(["-o", s(&merged)]);
    ok(&args);
    for f in ["pairs.csv", "records.csv"] {
        assert_eq!(
            without_seconds(&merged.join(f)),
            without_seconds(&whole.join(f)),
            "{f}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(merged.join("curves.csv")).unwrap(),
        std::fs::read_to_string(whole.join("curves.csv")).unwrap()
    );
    assert_eq!(errors_of(&merged), errors_of(&whole));
    for f in ["curves.png", "report.html"] {
        assert!(merged.join(f).exists(), "{f}");
    }

    // A missing shard is named, and nothing is written.
    let partial = dir.path().join("partial");
    let o = tofu(&[
        "bench",
        "merge",
        s(&shard_dirs[0]),
        s(&shard_dirs[2]),
        "-o",
        s(&partial),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("of the benchmark's 8 pairs") && err.contains("--resume"),
        "{err}"
    );
    assert!(!partial.exists());
    // Shards of another benchmark do not merge.
    let other = dir.path().join("other");
    bench(
        &data,
        &pairs,
        &other,
        &["--shard", "1/3", "--w-orient", "0"],
    );
    let o = tofu(&[
        "bench",
        "merge",
        s(&shard_dirs[0]),
        s(&other),
        "-o",
        s(&partial),
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("other settings"));
    // The merge may not write over a shard's records.
    let o = tofu(&[
        "bench",
        "merge",
        s(&shard_dirs[0]),
        s(&shard_dirs[1]),
        "-o",
        s(&shard_dirs[0]),
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("is also an input"));
}

#[test]
fn an_interrupted_run_resumes_where_it_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let (data, pairs) = dataset(dir.path());
    let whole = dir.path().join("whole");
    bench(&data, &pairs, &whole, &[]);
    // An interrupted run: its journal holds three pairs and half a line, no other output.
    let cut = dir.path().join("cut");
    std::fs::create_dir(&cut).unwrap();
    let records = std::fs::read_to_string(whole.join("records.csv")).unwrap();
    let lines: Vec<&str> = records.lines().collect();
    let mut journal = lines[..4 + 6].join("\n") + "\n";
    journal.push_str(&lines[10][..10]);
    std::fs::write(cut.join("records.partial.csv"), journal).unwrap();
    let out = bench(&data, &pairs, &cut, &["--resume"]);
    assert!(out.contains("8 pairs (5 run now)"), "{out}");
    assert!(!cut.join("records.partial.csv").exists());
    assert_eq!(
        without_seconds(&cut.join("records.csv")),
        without_seconds(&whole.join("records.csv"))
    );
    assert_eq!(errors_of(&cut), errors_of(&whole));
    // A finished run resumes to itself without running a pair.
    let out = bench(&data, &pairs, &cut, &["--resume"]);
    assert!(out.contains("8 pairs (0 run now)"), "{out}");
    // Other settings are refused, naming the folder's records.
    let o = tofu(&[
        "bench",
        "--data",
        s(&data),
        "--pairs",
        s(&pairs),
        "--methods",
        "init",
        "--landmark-template",
        "3",
        "-k",
        "8",
        "--zoomout-to",
        "16",
        "--descriptor-k",
        "16",
        "--resume",
        "-o",
        s(&cut),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("other settings"));
}

#[test]
fn the_basis_cache_changes_no_number() {
    let dir = tempfile::tempdir().unwrap();
    let (data, pairs) = dataset(dir.path());
    let (a, b, cache) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("cache"),
    );
    bench(&data, &pairs, &a, &["--cache", s(&cache)]);
    let entries = std::fs::read_dir(&cache).unwrap().count();
    assert_eq!(entries, 5 * 3, "three arrays per shape");
    bench(&data, &pairs, &b, &["--cache", s(&cache)]);
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), entries);
    assert_eq!(errors_of(&a), errors_of(&b));
    assert_eq!(
        without_seconds(&a.join("records.csv")),
        without_seconds(&b.join("records.csv"))
    );
}
