//! Shared by the CLI tests: the expression fixture in the upstream layout.

use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `tests/fixtures/expressions` copied into `dir` in the Expression Dataset's layout
/// (5 expressions of 3 made-up objects once filtered).
pub fn dataset(dir: &Path) -> PathBuf {
    let src = root().join("tests/fixtures/expressions");
    let d = dir.join("expression-dataset");
    std::fs::create_dir_all(d.join("expression_data")).unwrap();
    std::fs::copy(src.join("features.pkl"), d.join("object_features_data.obj")).unwrap();
    for id in [3, 5, 19] {
        std::fs::copy(
            src.join(format!("object{id}.lines")),
            d.join(format!("expression_data/object{id}.txt")),
        )
        .unwrap();
    }
    d
}
