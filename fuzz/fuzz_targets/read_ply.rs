//! Fuzz `tofu_geometry::io::read_ply`: any input must give a mesh or an error, never a panic, an
//! abort or an allocation sized by an unchecked header (libFuzzer's `-malloc_limit_mb` catches
//! those); a mesh that is read is then validated, which must not panic either.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    match tofu_geometry::io::read_ply(data, Path::new("fuzz.ply")) {
        Ok(mesh) => {
            let report = tofu_geometry::validate::validate(&mesh);
            assert_eq!(report.n_vertices, mesh.n_vertices());
        }
        Err(tofu_geometry::GeometryError::Parse { .. }) => {}
        Err(e) => panic!("a reader returned a non-Parse error on bytes: {e:?}"),
    }
});
