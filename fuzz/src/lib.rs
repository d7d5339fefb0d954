//! The check the mesh-reader targets share: what a reader's answer on bytes must be.
#![deny(missing_docs)]

use std::path::Path;
use tofu_geometry_io::{validate, GeometryError, TriMesh};

/// Require `result`, returned by a mesh reader given bytes under `name`, to be a mesh whose faces
/// index its vertices, whose coordinates are finite and that `validate` accepts without panicking,
/// or a `GeometryError::Parse` naming `name` that displays as one line starting with `name: `
/// (the weaker rule of `check_message_no_line_feed`: these readers quote control characters raw).
///
/// # Panics
/// When any of that does not hold; libFuzzer reports the panic as a crash and saves the input.
pub fn check_mesh(result: Result<TriMesh, GeometryError>, name: &Path) {
    match result {
        Ok(mesh) => {
            let n = mesh.n_vertices();
            assert!(mesh.faces().iter().flatten().all(|&v| v < n));
            assert!(mesh.vertices().iter().flatten().all(|c| c.is_finite()));
            let report = validate::validate(&mesh);
            assert_eq!(report.n_vertices, n);
        }
        Err(e @ GeometryError::Parse { .. }) => {
            if let GeometryError::Parse { path, .. } = &e {
                assert_eq!(path, name, "the error names another file: {e}");
            }
            tofu_fuzz_common::check_message_no_line_feed(
                &e.to_string(),
                &name.display().to_string(),
            );
        }
        Err(e) => panic!("a reader returned a non-Parse error on bytes: {e:?}"),
    }
}
