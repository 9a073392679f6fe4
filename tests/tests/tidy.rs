//! Tidy checks on the whole tree: file headers, manifests, the dependency rules of ARCHITECTURE.md.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace root")
        .to_path_buf()
}

fn files_with_extension(folder: &Path, extension: &str, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        if path.is_dir() {
            if name != "target" && !name.to_string_lossy().starts_with('.') {
                files_with_extension(&path, extension, found);
            }
        } else if path.extension().is_some_and(|e| e == extension) {
            found.push(path);
        }
    }
}

fn rust_files() -> Vec<PathBuf> {
    let mut found = Vec::new();
    for folder in ["crates", "xtask", "tests"] {
        files_with_extension(&root().join(folder), "rs", &mut found);
    }
    assert!(found.len() > 10, "the walk found too few files: {found:?}");
    found
}

fn member_manifests() -> Vec<(PathBuf, toml::Table)> {
    let mut manifests = Vec::new();
    let mut folders: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .expect("crates/ exists")
        .flatten()
        .map(|e| e.path())
        .collect();
    folders.extend([root().join("xtask"), root().join("tests")]);
    for folder in folders {
        let text = std::fs::read_to_string(folder.join("Cargo.toml"))
            .expect("every member has a manifest");
        manifests.push((folder, text.parse::<toml::Table>().expect("manifests parse")));
    }
    manifests
}

#[test]
fn every_rust_file_starts_with_a_module_doc_line() {
    for path in rust_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("//! "), "{} does not start with a `//!` line", path.display());
    }
}

#[test]
fn folder_names_are_package_names_and_lints_are_shared() {
    for (folder, manifest) in member_manifests() {
        let name = manifest["package"]["name"].as_str().unwrap();
        assert_eq!(
            folder.file_name().unwrap().to_str().unwrap(),
            name,
            "folder and package differ"
        );
        let lints =
            manifest.get("lints").and_then(|l| l.get("workspace")).and_then(|w| w.as_bool());
        assert_eq!(lints, Some(true), "{name} does not use the workspace lints");
    }
}

#[test]
fn dependency_versions_are_pinned_in_the_workspace_only() {
    for (_, manifest) in member_manifests() {
        let name = manifest["package"]["name"].as_str().unwrap();
        for table in ["dependencies", "dev-dependencies", "build-dependencies"] {
            let Some(deps) = manifest.get(table).and_then(|d| d.as_table()) else { continue };
            for (dep, spec) in deps {
                let inherited = spec.get("workspace").and_then(|w| w.as_bool()) == Some(true);
                assert!(inherited, "{name}: {table}.{dep} must say `workspace = true`");
            }
        }
    }
}

#[test]
fn only_the_modelling_crate_names_clarabel() {
    for (folder, manifest) in member_manifests() {
        let name = manifest["package"]["name"].as_str().unwrap();
        if name == "starris-conic" {
            continue;
        }
        let mentions = ["dependencies", "dev-dependencies"]
            .iter()
            .filter_map(|t| manifest.get(*t).and_then(|d| d.as_table()))
            .any(|deps| deps.contains_key("clarabel"));
        assert!(!mentions, "{name} depends on clarabel; only starris-conic may");
        let mut sources = Vec::new();
        files_with_extension(&folder, "rs", &mut sources);
        for path in sources {
            let text = std::fs::read_to_string(&path).unwrap();
            // Spelt in two pieces so that this file does not match itself.
            assert!(!text.contains(concat!("clarabel", "::")), "{} names clarabel", path.display());
        }
    }
}

#[test]
fn the_paper_scenario_file_is_the_embedded_one() {
    let shipped = std::fs::read_to_string(root().join("scenarios/paper.toml")).unwrap();
    let embedded =
        std::fs::read_to_string(root().join("crates/starris-channel/src/paper.toml")).unwrap();
    assert_eq!(shipped, embedded, "scenarios/paper.toml and the embedded copy differ");
}

#[test]
fn ci_runs_the_test_command_the_readme_gives() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    let command = "cargo test --workspace";
    assert!(readme.contains(command), "README.md does not give `{command}`");
    assert!(ci.lines().any(|l| l.trim() == command), ".ci/run does not run `{command}`");
}

/// Crate layers, bottom first; a crate may depend only on workspace crates of a lower layer
/// (the dependency direction of ARCHITECTURE.md).
const LAYERS: [&[&str]; 6] = [
    &["starris-channel", "starris-sdp"],
    &["starris-conic"],
    &["starris-power", "starris-trajectory", "starris-srocr"],
    &["starris"],
    &["starris-cli"],
    &["xtask", "tests"],
];

fn layer_of(name: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&name))
}

#[test]
fn workspace_dependencies_point_down_the_layers() {
    for (_, manifest) in member_manifests() {
        let name = manifest["package"]["name"].as_str().unwrap();
        let own = layer_of(name).unwrap_or_else(|| panic!("{name} is in no layer of LAYERS"));
        let deps = manifest.get("dependencies").and_then(|d| d.as_table());
        for dep in deps.into_iter().flat_map(|d| d.keys()) {
            if let Some(theirs) = layer_of(dep) {
                assert!(theirs < own, "{name} (layer {own}) depends on {dep} (layer {theirs})");
            }
        }
    }
}

#[test]
fn evaluation_shares_the_channel_code_not_the_optimiser() {
    for file in ["evaluate.rs", "result.rs"] {
        let text = std::fs::read_to_string(root().join("crates/starris/src").join(file)).unwrap();
        for optimiser in ["starris_srocr", "starris_trajectory", "starris_power"] {
            assert!(!text.contains(optimiser), "crates/starris/src/{file} uses {optimiser}");
        }
    }
}
