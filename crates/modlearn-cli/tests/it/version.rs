//! One version for the project: the CLI's, every crate's and the Python package's.

use super::*;

/// The `version = "..."` of a manifest's `[package]` (or `[workspace.package]`).
fn manifest_version(path: &Path) -> Option<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().find_map(|l| l.strip_prefix("version = \"").map(|v| v.trim_end_matches('"').to_string()))
}

#[test]
fn the_cli_and_the_python_package_have_the_one_version() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let version = manifest_version(&crates.parent().unwrap().join("Cargo.toml")).expect("[workspace.package] version");
    assert_eq!(env!("CARGO_PKG_VERSION"), version, "the CLI crate takes the workspace's version");
    assert_eq!(ok(&["--version"]).trim(), format!("modlearn {version}"));
    // The Python package: its crate's version is what maturin gives the wheel (pyproject.toml: dynamic).
    let py = crates.join("modlearn-py");
    assert_eq!(
        manifest_version(&py.join("Cargo.toml")).as_deref(),
        Some(version.as_str()),
        "crates/modlearn-py/Cargo.toml"
    );
    let pyproject = std::fs::read_to_string(py.join("pyproject.toml")).unwrap();
    assert!(
        pyproject.contains("dynamic = [\"version\"]") && !pyproject.lines().any(|l| l.starts_with("version =")),
        "pyproject.toml takes its version from Cargo.toml"
    );
    // `modlearn.__version__`, where the package writes it out.
    let init = std::fs::read_to_string(py.join("python/modlearn/__init__.py")).unwrap();
    if let Some(line) = init.lines().find(|l| l.starts_with("__version__ = \"")) {
        assert_eq!(line, format!("__version__ = \"{version}\""), "python/modlearn/__init__.py");
    }
}
