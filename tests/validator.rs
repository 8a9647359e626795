//! The Khronos glTF validator over written files, shared by the test crates
//! at the top of the workspace (`cli`, `materials`).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Run the validator script on `files`; `None` when node or the package is missing.
pub fn validate(files: &[PathBuf]) -> Option<(bool, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if !root.join("node_modules/gltf-validator").exists() {
        return None;
    }
    let out = Command::new("node")
        .arg(root.join("scripts/validate-gltf.mjs"))
        .args(files)
        .output()
        .ok()?;
    Some((
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    ))
}

/// Every one of `files` passes with no errors and no warnings; skipped (with
/// a note) where node or the validator package is missing.
pub fn assert_valid(files: &[PathBuf]) {
    match validate(files) {
        None => println!("note: node_modules/gltf-validator or node not found; validator skipped"),
        Some((ok, report)) => {
            println!("{report}");
            assert!(ok, "{report}");
            assert_eq!(
                report.matches("errors 0, warnings 0").count(),
                files.len(),
                "{report}"
            );
        }
    }
}
