//! Helpers shared by the stage integration tests (`mod common;` in each test file).
#![allow(dead_code)] // each test file uses its own subset

/// Relative deviation |a − b| / |b| [-].
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Run urdfdom's `check_urdf` (Debian liburdfdom-tools) on `path`; asserts it accepts the
/// file and returns its report (stdout).
pub fn check_urdf(path: &str) -> String {
    let out = std::process::Command::new("check_urdf")
        .arg(path)
        .output()
        .expect("check_urdf is installed (liburdfdom-tools)");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("Successfully Parsed XML"), "{text}");
    text
}
