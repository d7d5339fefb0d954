//! The basis cache: a cached basis is the computed one, bit for bit; another mesh or size misses.
use tofu_pipeline::cache::{basis_key, BasisCache};
use tofu_pipeline::{PipelineOptions, PreparedShape};

fn options() -> PipelineOptions {
    let mut o = PipelineOptions {
        k: 8,
        zoomout_to: 12,
        ..PipelineOptions::default()
    };
    o.descriptors.k = 10;
    o
}

#[test]
fn a_cached_basis_is_the_computed_one() {
    let dir = tempfile::tempdir().unwrap();
    let cache = BasisCache::new(&dir.path().join("cache")).unwrap();
    let mesh = tofu_geometry::shapes::bumpy_sphere(2, 3, 5);
    let fresh = PreparedShape::new("m".into(), mesh.clone(), &options()).unwrap();
    let first =
        PreparedShape::new_cached("m".into(), mesh.clone(), &options(), Some(&cache)).unwrap();
    assert_eq!(first.basis, fresh.basis);
    assert_eq!(
        std::fs::read_dir(dir.path().join("cache")).unwrap().count(),
        3
    );
    let second =
        PreparedShape::new_cached("m".into(), mesh.clone(), &options(), Some(&cache)).unwrap();
    assert_eq!(second.basis, fresh.basis);

    // The key follows the content and the settings, not the name.
    let other = tofu_geometry::shapes::bumpy_sphere(2, 3, 6);
    assert_ne!(basis_key(&mesh, "s"), basis_key(&other, "s"));
    assert_ne!(basis_key(&mesh, "s"), basis_key(&mesh, "t"));
    let mut bigger = options();
    bigger.zoomout_to = 14;
    let b = PreparedShape::new_cached("m".into(), mesh, &bigger, Some(&cache)).unwrap();
    assert_eq!(b.basis.k(), 14);
    assert_eq!(
        std::fs::read_dir(dir.path().join("cache")).unwrap().count(),
        6
    );

    // A damaged entry is recomputed, not trusted.
    for e in std::fs::read_dir(dir.path().join("cache")).unwrap() {
        std::fs::write(e.unwrap().path(), b"garbage").unwrap();
    }
    let mesh = tofu_geometry::shapes::bumpy_sphere(2, 3, 5);
    let again = PreparedShape::new_cached("m".into(), mesh, &options(), Some(&cache)).unwrap();
    assert_eq!(again.basis, fresh.basis);
}
