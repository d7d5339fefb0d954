//! Fuzz `tofu_geometry::io::read_off` (compiled from its source by `tofu-geometry-io`): any input
//! gives a mesh or an error, never a panic, an abort or an allocation above the cap of
//! `tofu-fuzz-common` (a count the header declares and the file does not hold); a mesh read has
//! its faces within its vertices, finite coordinates and passes `validate` without a panic; an
//! error is a one-line `Parse` error naming the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.off");
    tofu_geometry_fuzz::check_mesh(tofu_geometry_io::io::read_off(data, name), name);
});
