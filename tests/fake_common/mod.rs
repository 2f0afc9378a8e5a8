//! The small hand-written generic-interface library (`fake.c`) of the
//! loader tests, compiled with `cc`.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// A strain-based behaviour "Fake": σ1 = σ0 + k·Δε (k = material property
/// `Stiffness`), ISV `Count` incremented per call, speed of sound 123 m/s,
/// failing (−1, message, rdt = 0.25) when a strain increment exceeds the
/// real parameter `limit`; the unsigned-short parameter `mode` = 1 makes
/// every call fail, `mode` = 2 returns success with a NaN stress. "Fake2"
/// declares API version 2.
pub const SOURCE: &str = include_str!("fake.c");

/// Compiles [`SOURCE`] followed by `extra` into a shared library in a
/// temporary folder named after `tag`; `None` (the test says it skipped)
/// without a C compiler `cc`.
pub fn compile(tag: &str, extra: &str) -> Option<PathBuf> {
    let dir = std::env::temp_dir().join(format!("nspfem-{tag}-fake-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("fake.c");
    let lib = dir.join("libfake.so");
    std::fs::write(&src, format!("{SOURCE}\n{extra}")).unwrap();
    match Command::new("cc")
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&lib)
        .arg(&src)
        .arg("-lm")
        .output()
    {
        Ok(o) if o.status.success() => Some(lib),
        Ok(o) => panic!(
            "cc failed to compile the test library: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => {
            println!("skipped: no C compiler `cc` ({e})");
            None
        }
    }
}
