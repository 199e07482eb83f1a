//! Marks whether the shared motion capture (`../shared/mocap` beside the repository) is
//! there: the integration tests that read it are ignored without it, so a run without the
//! clips says so in its summary ("N ignored") instead of passing them silently. `make
//! test` checks for the folder itself and fails when it is missing.

use std::path::Path;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(mocap_missing)");
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let mocap = Path::new(&manifest).join("../../../shared/mocap");
    // Watching the folder reruns this when it appears or goes away.
    println!("cargo::rerun-if-changed={}", mocap.display());
    if !mocap.is_dir() {
        println!("cargo::rustc-cfg=mocap_missing");
    }
}
