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

fn root_manifest() -> toml::Table {
    std::fs::read_to_string(root().join("Cargo.toml")).unwrap().parse().unwrap()
}

/// The folders the root manifest excludes from the workspace (the Python package).
fn excluded() -> Vec<PathBuf> {
    root_manifest()["workspace"]
        .get("exclude")
        .and_then(|e| e.as_array())
        .map(|e| e.iter().map(|p| root().join(p.as_str().unwrap())).collect())
        .unwrap_or_default()
}

fn member_manifests() -> Vec<(PathBuf, toml::Table)> {
    let mut manifests = Vec::new();
    let excluded = excluded();
    let mut folders: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .expect("crates/ exists")
        .flatten()
        .map(|e| e.path())
        .filter(|folder| !excluded.contains(folder))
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

/// No workspace member but `allowed` depends on `dependency` or names `dependency::` in code.
fn only_one_crate_names(dependency: &str, allowed: &str) {
    for (folder, manifest) in member_manifests() {
        let name = manifest["package"]["name"].as_str().unwrap();
        if name == allowed {
            continue;
        }
        let mentions = ["dependencies", "dev-dependencies"]
            .iter()
            .filter_map(|t| manifest.get(*t).and_then(|d| d.as_table()))
            .any(|deps| deps.contains_key(dependency));
        assert!(!mentions, "{name} depends on {dependency}; only {allowed} may");
        let mut sources = Vec::new();
        files_with_extension(&folder, "rs", &mut sources);
        // Built at run time so that this file does not match itself.
        let path_prefix = format!("{dependency}::");
        for path in sources {
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(!text.contains(&path_prefix), "{} names {dependency}", path.display());
        }
    }
}

#[test]
fn only_the_modelling_crate_names_clarabel() {
    only_one_crate_names("clarabel", "starris-conic");
}

#[test]
fn only_the_python_crate_names_pyo3_and_it_pins_the_workspaces_versions() {
    let python = root().join("crates/starris-py");
    assert_eq!(excluded(), std::slice::from_ref(&python), "only the Python package is outside");
    only_one_crate_names("pyo3", "starris-py");
    // Its own workspace, but the same pinned versions, so that one build cache serves both.
    let root_manifest = root_manifest();
    let pinned = root_manifest["workspace"]["dependencies"].as_table().unwrap();
    let text = std::fs::read_to_string(python.join("Cargo.toml")).unwrap();
    let manifest = text.parse::<toml::Table>().unwrap();
    for (dep, spec) in manifest["dependencies"].as_table().unwrap() {
        if let Some(ours) = pinned.get(dep).filter(|_| spec.get("path").is_none()) {
            assert_eq!(spec.get("version"), ours.get("version"), "starris-py: {dep}");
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
const LAYERS: [&[&str]; 7] = [
    &["starris-channel", "starris-sdp"],
    &["starris-conic"],
    &["starris-power", "starris-trajectory", "starris-srocr"],
    &["starris"],
    &["starris-study"],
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

/// Every tracked file (`git ls-files`; the whole tree but build output when this is not a git
/// checkout), with its path relative to the root.
fn tracked_files() -> Vec<PathBuf> {
    let listed = std::process::Command::new("git")
        .arg("-C")
        .arg(root())
        .args(["ls-files", "-z"])
        .output()
        .ok()
        .filter(|out| out.status.success() && !out.stdout.is_empty());
    let files: Vec<PathBuf> = match listed {
        Some(out) => out
            .stdout
            .split(|&b| b == 0)
            .filter(|name| !name.is_empty())
            .map(|name| PathBuf::from(String::from_utf8_lossy(name).into_owned()))
            .collect(),
        None => {
            let mut found = Vec::new();
            walk(&root(), &mut found);
            found.into_iter().map(|p| p.strip_prefix(root()).unwrap().to_path_buf()).collect()
        }
    };
    assert!(files.len() > 50, "the listing found too few files: {files:?}");
    files
}

fn walk(folder: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') && name != "cases" {
                walk(&path, found);
            }
        } else {
            found.push(path);
        }
    }
}

/// The text of every tracked UTF-8 file (fonts and figures are skipped), with its path; this
/// file is left out, since its planted mistakes are the checks' own test data.
fn tracked_texts() -> Vec<(PathBuf, String)> {
    tracked_files()
        .into_iter()
        .filter(|path| path != Path::new("tests/tests/tidy.rs"))
        .filter_map(|path| {
            let text = String::from_utf8(std::fs::read(root().join(&path)).ok()?).ok()?;
            Some((path, text))
        })
        .collect()
}

/// Where in `text` a path-like token begins: after a quote, bracket, space or line start.
fn token_starts(text: &str, prefix: &str) -> Vec<usize> {
    text.match_indices(prefix)
        .map(|(i, _)| i)
        .filter(|&i| text[..i].chars().next_back().is_none_or(|c| " \t\n\"'`([<=".contains(c)))
        .collect()
}

fn path_token(text: &str, start: usize) -> &str {
    let end = text[start..]
        .find(|c: char| c.is_whitespace() || "\"'`)]>,;:".contains(c))
        .map_or(text.len(), |e| start + e);
    text[start..end].trim_end_matches('.')
}

/// `path` (relative, possibly with `..`) joined to `folder`, normalised; `None` if it climbs
/// above the repository root.
fn resolve_inside(folder: &Path, path: &str) -> Option<PathBuf> {
    let mut parts: Vec<String> =
        folder.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            other => parts.push(other.to_owned()),
        }
    }
    Some(parts.iter().collect())
}

/// Paths outside the repository that a tracked file names, as `file: token` lines.
fn references_outside(files: &[(PathBuf, String)]) -> Vec<String> {
    // Spelt in pieces so that this file does not match itself.
    let forbidden = [
        concat!("..", "/shared"),
        concat!("shared", "/sdplib"),
        concat!("shared", "/spec"),
        concat!("shared", "/seeds"),
    ];
    let machine = ["/work/", "/home/", "/root/", "/Users/", "/mnt/", "/tmp/"];
    let mut found = Vec::new();
    for (path, text) in files {
        for needle in forbidden {
            if text.contains(needle) {
                found.push(format!("{}: {needle}", path.display()));
            }
        }
        for prefix in machine {
            for start in token_starts(text, prefix) {
                found.push(format!("{}: {}", path.display(), path_token(text, start)));
            }
        }
        let folder = path.parent().unwrap_or(Path::new(""));
        for start in token_starts(text, "../") {
            let token = path_token(text, start);
            match resolve_inside(folder, token) {
                Some(target) if root().join(&target).exists() => {}
                _ => found.push(format!("{}: {token}", path.display())),
            }
        }
    }
    found
}

/// `docs/*.md` files that a tracked file names but the repository does not have.
fn missing_docs(files: &[(PathBuf, String)]) -> Vec<String> {
    let mut found = Vec::new();
    for (path, text) in files {
        for (start, _) in text.match_indices("docs/") {
            let token = path_token(text, start);
            let name = token.split('#').next().unwrap_or(token);
            if name.ends_with(".md") && !root().join(name).is_file() {
                found.push(format!("{}: {name}", path.display()));
            }
        }
    }
    found
}

/// The section numbers ("1", "2", "4.1") of `docs/MODEL.md`'s headings `## 1. …`, `### 4.1 …`.
fn model_sections(model: &str) -> Vec<String> {
    model
        .lines()
        .filter_map(|line| line.strip_prefix("## ").or_else(|| line.strip_prefix("### ")))
        .filter_map(|heading| {
            let number: String =
                heading.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
            let number = number.trim_end_matches('.');
            (!number.is_empty()).then(|| number.to_owned())
        })
        .collect()
}

/// Every section a "MODEL.md §n" citation names: `§n`, `§n.m`, ranges `§1–2` and lists
/// `§3 and §6`, `§1, §2`.
fn model_citations(text: &str) -> Vec<String> {
    let mut cited = Vec::new();
    for (start, needle) in text.match_indices("MODEL.md") {
        let mut rest = &text[start + needle.len()..];
        rest = rest.strip_prefix('`').unwrap_or(rest);
        rest = rest.strip_prefix("'s").unwrap_or(rest);
        loop {
            let trimmed = rest.trim_start();
            let Some(after) = trimmed.strip_prefix('§') else { break };
            let number: String =
                after.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
            let number = number.trim_end_matches('.').to_owned();
            if number.is_empty() {
                break;
            }
            rest = &after[number.len()..];
            if let Some(upper) = rest.strip_prefix('–').or_else(|| rest.strip_prefix('-')) {
                let to: String = upper.chars().take_while(|c| c.is_ascii_digit()).collect();
                if let (Ok(a), Ok(b)) = (number.parse::<u32>(), to.parse::<u32>()) {
                    cited.extend((a..=b).map(|n| n.to_string()));
                    rest = &upper[to.len()..];
                } else {
                    cited.push(number);
                }
            } else {
                cited.push(number);
            }
            let next = rest.trim_start();
            match [", ", "and ", "or "].iter().find_map(|sep| next.strip_prefix(sep)) {
                Some(more) if more.trim_start().starts_with('§') => rest = more,
                _ => break,
            }
        }
    }
    cited
}

/// Citations of `docs/MODEL.md` sections that it does not have, as `file: §n` lines.
fn dangling_model_citations(files: &[(PathBuf, String)], model: &str) -> Vec<String> {
    let sections = model_sections(model);
    let mut found = Vec::new();
    for (path, text) in files {
        for cited in model_citations(text) {
            if !sections.contains(&cited) {
                found.push(format!("{}: MODEL.md §{cited}", path.display()));
            }
        }
    }
    found
}

#[test]
fn no_tracked_file_reaches_outside_the_repository() {
    let found = references_outside(&tracked_texts());
    assert!(found.is_empty(), "paths outside the repository:\n{}", found.join("\n"));
}

#[test]
fn every_docs_file_named_exists() {
    let found = missing_docs(&tracked_texts());
    assert!(found.is_empty(), "missing docs files:\n{}", found.join("\n"));
}

#[test]
fn every_model_citation_names_a_section_of_docs_model() {
    let model = std::fs::read_to_string(root().join("docs/MODEL.md")).unwrap();
    assert!(model_sections(&model).len() >= 7, "docs/MODEL.md lost its numbered sections");
    let files = tracked_texts();
    let citations: usize = files.iter().map(|(_, text)| model_citations(text).len()).sum();
    assert!(citations > 20, "the scan found too few citations ({citations})");
    let found = dangling_model_citations(&files, &model);
    assert!(found.is_empty(), "citations of missing sections:\n{}", found.join("\n"));
}

/// The checks above catch what they are for (so that they cannot pass by finding nothing).
#[test]
fn the_reference_checks_catch_planted_mistakes() {
    let model = "# Model\n\n## 1. Scenario\n\n## 2. Channels\n\n### 2.1 Rates\n";
    assert_eq!(model_sections(model), ["1", "2", "2.1"]);
    let file = "crates/starris-sdp/benches/planted.rs";
    let planted = |text: &str| vec![(PathBuf::from(file), text.to_owned())];
    for outside in [
        concat!("see ", "../", "sha", "red/sdplib for the data"),
        concat!("let p = \"", "/work", "/main/data\";"),
        "#[path = \"../../../../elsewhere/mod.rs\"]",
        "#[path = \"../src/missing.rs\"]",
    ] {
        assert!(!references_outside(&planted(outside)).is_empty(), "not caught: {outside}");
    }
    assert!(references_outside(&planted("#[path = \"../tests/common/mod.rs\"]")).is_empty());
    assert_eq!(missing_docs(&planted("see docs/NOWHERE.md")).len(), 1);
    assert!(missing_docs(&planted("see docs/MODEL.md §1")).is_empty());
    let cited = model_citations("MODEL.md §1–2, MODEL.md's §2.1 and §9; (MODEL.md §3)");
    assert_eq!(cited, ["1", "2", "2.1", "9", "3"]);
    let dangling = dangling_model_citations(&planted("MODEL.md §2 and §9"), model);
    assert_eq!(dangling, [format!("{file}: MODEL.md §9")]);
}

/// The number of fields of each record of a CSV text (RFC 4180: a quoted field may hold commas,
/// doubled quotes and line breaks); `Err` with the line of an unterminated quote.
fn csv_field_counts(text: &str) -> Result<Vec<usize>, usize> {
    let (mut counts, mut fields, mut quoted, mut line) = (Vec::new(), 1, false, 1);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields += 1,
            ('\n', false) => {
                counts.push(fields);
                (fields, line) = (1, line + 1);
            }
            ('\n', true) => line += 1,
            _ => {}
        }
    }
    if quoted {
        return Err(line);
    }
    if !text.is_empty() && !text.ends_with('\n') {
        counts.push(fields);
    }
    Ok(counts)
}

/// Why a CSV text is not a table: the first record whose field count differs from the header's.
fn csv_shape_error(text: &str) -> Option<String> {
    let counts = match csv_field_counts(text) {
        Err(line) => return Some(format!("a quote opened on line {line} is never closed")),
        Ok(counts) => counts,
    };
    let header = *counts.first()?;
    let (record, fields) = counts.iter().enumerate().find(|&(_, &n)| n != header)?;
    Some(format!("record {} has {fields} fields, the header {header}", record + 1))
}

#[test]
fn every_tracked_csv_is_a_table() {
    let broken: Vec<String> = tracked_texts()
        .iter()
        .filter(|(path, _)| path.extension().is_some_and(|e| e == "csv"))
        .filter_map(|(path, text)| Some(format!("{}: {}", path.display(), csv_shape_error(text)?)))
        .collect();
    assert!(broken.is_empty(), "CSV files whose rows do not match their header: {broken:?}");
    let planted = "trajectory,point,x_m,y_m\nSTAR-RIS, energy splitting,1,10,-250\n";
    assert_eq!(csv_shape_error(planted).as_deref(), Some("record 2 has 5 fields, the header 4"));
    let quoted = "trajectory,point\n\"STAR-RIS, \"\"ES\"\"\",1\n\"two\nlines\",2\n";
    assert_eq!(csv_shape_error(quoted), None);
    assert!(csv_shape_error("a,b\n\"open,1\n").is_some());
}
