//! What the command-line tests share: running the built binary.

use std::path::Path;
use std::process::Command;

/// Runs `coldspray ARGS` in `dir` with warnings-only logs: (success, stdout, stderr).
pub fn coldspray(args: &[&str], dir: &Path) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_coldspray"))
        .args(args)
        .current_dir(dir)
        .env("RUST_LOG", "warn")
        .output()
        .expect("the binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
