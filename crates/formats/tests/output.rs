//! The commit step: all outputs or none, no output over an input, special files written through.
use std::path::Path;
use tofu_formats::output::{write_atomic, Outputs};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn nothing_is_written_unless_committed() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
    {
        let mut out = Outputs::new();
        out.put(&a, b"one".to_vec()).unwrap();
        out.put(&b, b"two".to_vec()).unwrap();
        // The command fails here: dropping the outputs removes their temporaries.
    }
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
    let mut out = Outputs::new();
    out.put(&a, b"one".to_vec()).unwrap();
    let tmp = out.temp_path(&b).unwrap();
    std::fs::write(&tmp, b"two").unwrap();
    out.commit().unwrap();
    assert_eq!(names(dir.path()), ["a.txt", "b.txt"]);
    assert_eq!(std::fs::read(&b).unwrap(), b"two");
}

#[test]
fn folders_are_created_only_at_commit() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("x/y");
    let f = sub.join("p2p.txt");
    let mut out = Outputs::new();
    assert!(out
        .declare(&f)
        .unwrap_err()
        .to_string()
        .contains("does not exist"));
    out.create_dir(&sub);
    out.put(&f, b"1\n".to_vec()).unwrap();
    drop(out);
    assert!(!dir.path().join("x").exists());
    let mut out = Outputs::new();
    out.create_dir(&sub);
    out.put(&f, b"1\n".to_vec()).unwrap();
    out.commit().unwrap();
    assert_eq!(std::fs::read(&f).unwrap(), b"1\n");
}

#[test]
fn an_input_is_never_an_output() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("m.ply");
    std::fs::write(&input, b"mesh").unwrap();
    let link = dir.path().join("link.ply");
    let hard = dir.path().join("hard.ply");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&input, &link).unwrap();
    std::fs::hard_link(&input, &hard).unwrap();
    let dotted = dir.path().join(".").join("m.ply");
    for dest in [&input, &link, &hard, &dotted] {
        let mut out = Outputs::new();
        out.input(&input);
        let e = out.declare(dest).unwrap_err().to_string();
        assert!(e.contains("is also an input"), "{}: {e}", dest.display());
    }
    assert_eq!(std::fs::read(&input).unwrap(), b"mesh");
}

#[test]
fn an_output_given_twice_or_a_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.txt");
    let mut out = Outputs::new();
    out.declare(&a).unwrap();
    let e = out
        .declare(&dir.path().join(".").join("a.txt"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("two outputs"), "{e}");
    let e = Outputs::new().declare(dir.path()).unwrap_err().to_string();
    assert!(e.contains("is a folder"), "{e}");
    let e = Outputs::new().commit();
    assert!(e.is_ok());
    let mut out = Outputs::new();
    out.declare(&a).unwrap();
    assert!(out
        .commit()
        .unwrap_err()
        .to_string()
        .contains("never written"));
}

#[cfg(unix)]
#[test]
fn links_are_followed_and_special_files_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.txt");
    std::fs::write(&real, b"old").unwrap();
    let link = dir.path().join("link.txt");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    write_atomic(&link, b"new").unwrap();
    assert!(link.is_symlink(), "the link was replaced by a file");
    assert_eq!(std::fs::read(&real).unwrap(), b"new");

    write_atomic(Path::new("/dev/null"), b"discarded").unwrap();
    assert!(!Path::new("/dev/null").is_file());

    let fifo = dir.path().join("pipe");
    let status = std::process::Command::new("mkfifo").arg(&fifo).status();
    if status.is_ok_and(|s| s.success()) {
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_atomic(&fifo, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    }
    let e = Outputs::new()
        .temp_path(Path::new("/dev/null"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
}
