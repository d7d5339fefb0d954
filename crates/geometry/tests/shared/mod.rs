//! Where the tests find the shared research data (never part of the repository).

/// `$TOFU_DATA/<rel>`, by default `../shared/data/<rel>` beside the repository. Tests that use it
/// say so and pass when it is absent.
pub fn shared_data(rel: &str) -> std::path::PathBuf {
    std::env::var_os("TOFU_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data")
        })
        .join(rel)
}
