//! Module dependencies inside each crate, read from the parsed code (`syn`), not from its text:
//! no file-level import cycle, and evaluation does not reach the optimiser.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use proc_macro2::{TokenStream, TokenTree};
use syn::visit::Visit;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// One crate's modules (its top-level files) and what each names.
#[derive(Debug, Default)]
struct Crate {
    /// Module → the crate's modules it uses.
    uses: BTreeMap<String, BTreeSet<String>>,
    /// Module → the external paths it names, as `crate_name::Item`.
    external: BTreeMap<String, BTreeSet<String>>,
}

/// Paths a file names: every `a::b` of its code, its `use` trees and the tokens of its macros and
/// attributes (`#[error("{}", crate::X::f())]`), test modules left out.
#[derive(Default)]
struct Names {
    paths: Vec<Vec<String>>,
}

impl Names {
    fn tokens(&mut self, tokens: TokenStream) {
        let trees: Vec<TokenTree> = tokens.into_iter().collect();
        let mut i = 0;
        while i < trees.len() {
            if let TokenTree::Group(group) = &trees[i] {
                self.tokens(group.stream());
            }
            if let TokenTree::Ident(first) = &trees[i] {
                let mut path = vec![first.to_string()];
                let mut j = i + 1;
                while let (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b)), Some(next)) =
                    (trees.get(j), trees.get(j + 1), trees.get(j + 2))
                {
                    let TokenTree::Ident(next) = next else { break };
                    if a.as_char() != ':' || b.as_char() != ':' {
                        break;
                    }
                    path.push(next.to_string());
                    j += 3;
                }
                if path.len() > 1 {
                    self.paths.push(path);
                }
                i = j.max(i + 1);
                continue;
            }
            i += 1;
        }
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => self.push_use(prefix, n.ident.to_string()),
            syn::UseTree::Rename(r) => self.push_use(prefix, r.ident.to_string()),
            syn::UseTree::Glob(_) => self.push_use(prefix, "*".to_owned()),
            syn::UseTree::Group(g) => {
                for tree in &g.items {
                    self.use_tree(prefix, tree);
                }
            }
        }
    }

    fn push_use(&mut self, prefix: &[String], last: String) {
        let mut path = prefix.to_vec();
        path.push(last);
        self.paths.push(path);
    }
}

fn is_test_module(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg")
            && a.parse_args::<syn::Meta>().is_ok_and(|m| m.path().is_ident("test"))
    })
}

impl<'ast> Visit<'ast> for Names {
    fn visit_path(&mut self, path: &'ast syn::Path) {
        self.paths.push(path.segments.iter().map(|s| s.ident.to_string()).collect());
        syn::visit::visit_path(self, path);
    }

    fn visit_item_use(&mut self, item: &'ast syn::ItemUse) {
        self.use_tree(&mut Vec::new(), &item.tree);
    }

    fn visit_item_mod(&mut self, item: &'ast syn::ItemMod) {
        if !is_test_module(&item.attrs) {
            syn::visit::visit_item_mod(self, item);
        }
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        self.tokens(mac.tokens.clone());
        syn::visit::visit_macro(self, mac);
    }

    fn visit_attribute(&mut self, attr: &'ast syn::Attribute) {
        if let syn::Meta::List(list) = &attr.meta {
            self.tokens(list.tokens.clone());
        }
        syn::visit::visit_attribute(self, attr);
    }
}

/// The crate of `sources`: file stem → its code, `lib` or `main` being the root.
fn read_crate(sources: &BTreeMap<String, String>) -> Crate {
    let parse = |name: &str, text: &str| {
        syn::parse_file(text).unwrap_or_else(|e| panic!("{name}.rs does not parse: {e}"))
    };
    let root_name = ["lib", "main"].into_iter().find(|r| sources.contains_key(*r));
    let modules: BTreeSet<String> =
        sources.keys().filter(|k| Some(k.as_str()) != root_name).cloned().collect();
    // Items the root re-exports (`pub use joint::{A, B as C}`): name → module, or name →
    // `crate_name::Item` for another crate's.
    let (mut reexports, mut reexported) = (BTreeMap::new(), BTreeMap::new());
    if let Some(root) = root_name {
        let mut names = Names::default();
        for item in parse(root, &sources[root]).items {
            if let syn::Item::Use(u) = item {
                names.use_tree(&mut Vec::new(), &u.tree);
            }
        }
        for path in names.paths {
            if path.len() == 2 && modules.contains(&path[0]) {
                reexports.insert(path[1].clone(), path[0].clone());
            } else if path.len() == 2 && path[0].starts_with("starris") {
                reexported.insert(path[1].clone(), format!("{}::{}", path[0], path[1]));
            }
        }
    }
    // Items the root defines itself (a function, a type, a constant): a module naming one
    // depends on the root.
    let mut defined = BTreeSet::new();
    if let Some(root) = root_name {
        for item in parse(root, &sources[root]).items {
            let ident = match &item {
                syn::Item::Fn(i) => Some(&i.sig.ident),
                syn::Item::Struct(i) => Some(&i.ident),
                syn::Item::Enum(i) => Some(&i.ident),
                syn::Item::Const(i) => Some(&i.ident),
                syn::Item::Static(i) => Some(&i.ident),
                syn::Item::Type(i) => Some(&i.ident),
                syn::Item::Trait(i) => Some(&i.ident),
                _ => None,
            };
            defined.extend(ident.map(ToString::to_string));
        }
    }
    let mut found = Crate::default();
    for module in modules.iter().chain(root_name.map(str::to_owned).as_ref()) {
        let is_root = Some(module.as_str()) == root_name;
        let mut names = Names::default();
        if is_root {
            // The root's own code, not its `mod` declarations and re-exports (those are how
            // it names its modules, not a use of them).
            for item in parse(module, &sources[module]).items {
                let reexport = matches!(&item, syn::Item::Use(u) if !matches!(u.vis, syn::Visibility::Inherited));
                if !matches!(item, syn::Item::Mod(_)) && !reexport {
                    names.visit_item(&item);
                }
            }
        } else {
            names.visit_file(&parse(module, &sources[module]));
        }
        let (mut uses, mut external) = (BTreeSet::new(), BTreeSet::new());
        for path in &names.paths {
            let Some(first) = path.first() else { continue };
            if first == "crate" || first == "super" {
                let Some(second) = path.get(1) else { continue };
                let target = if modules.contains(second) {
                    Some(second.clone())
                } else if defined.contains(second) {
                    root_name.map(str::to_owned)
                } else {
                    reexports.get(second).cloned()
                };
                if let Some(target) = target.filter(|t| t != module) {
                    uses.insert(target);
                }
                if let Some(item) = reexported.get(second) {
                    external.insert(item.clone());
                }
            } else if is_root && modules.contains(first) && path.len() > 1 {
                // The root names its modules without `crate::` (`paper::run()`).
                uses.insert(first.clone());
            } else if first.starts_with("starris") && path.len() > 1 {
                external.insert(format!("{first}::{}", path[1]));
            }
        }
        found.uses.insert(module.clone(), uses);
        found.external.insert(module.clone(), external);
    }
    found
}

/// A cycle of module uses, if there is one, as `a → b → a`.
fn find_cycle(uses: &BTreeMap<String, BTreeSet<String>>) -> Option<String> {
    fn visit(
        at: &str,
        uses: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<String> {
        if let Some(i) = stack.iter().position(|m| m == at) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(at.to_owned());
            return Some(cycle.join(" → "));
        }
        if done.contains(at) {
            return None;
        }
        stack.push(at.to_owned());
        for next in uses.get(at).into_iter().flatten() {
            if let Some(cycle) = visit(next, uses, stack, done) {
                return Some(cycle);
            }
        }
        stack.pop();
        done.insert(at.to_owned());
        None
    }
    let mut done = BTreeSet::new();
    uses.keys().find_map(|m| visit(m, uses, &mut Vec::new(), &mut done))
}

/// Every module `from` reaches through uses, itself included.
fn reach(uses: &BTreeMap<String, BTreeSet<String>>, from: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::from([from.to_owned()]);
    let mut todo = vec![from.to_owned()];
    while let Some(m) = todo.pop() {
        for next in uses.get(&m).into_iter().flatten() {
            if seen.insert(next.clone()) {
                todo.push(next.clone());
            }
        }
    }
    seen
}

fn sources_of(src: &Path) -> BTreeMap<String, String> {
    let mut sources = BTreeMap::new();
    for entry in std::fs::read_dir(src).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            panic!("{} is a folder: this check reads flat src/ folders only", path.display());
        }
        if path.extension().is_some_and(|e| e == "rs") {
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            sources.insert(stem, std::fs::read_to_string(&path).unwrap());
        }
    }
    sources
}

fn source_folders() -> Vec<PathBuf> {
    let mut folders: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .collect();
    folders.push(root().join("xtask/src"));
    folders.sort();
    folders
}

#[test]
fn no_crate_has_a_module_import_cycle() {
    let (mut cycles, mut modules) = (Vec::new(), 0);
    for src in source_folders() {
        let found = read_crate(&sources_of(&src));
        modules += found.uses.len();
        if let Some(cycle) = find_cycle(&found.uses) {
            cycles.push(format!("{}: {cycle}", src.display()));
        }
    }
    assert!(modules > 40, "only {modules} modules found");
    assert!(cycles.is_empty(), "module import cycles:\n{}", cycles.join("\n"));
}

/// The block crates; their settings and error types are data (a result records the settings, the
/// crate error wraps the errors), everything else optimises.
const OPTIMISERS: [&str; 3] = ["starris_srocr", "starris_trajectory", "starris_power"];

/// What of the optimiser crates `module` reaches through the crate's modules, settings and errors
/// excepted.
fn optimiser_reached(found: &Crate, module: &str) -> Vec<String> {
    let mut reached = Vec::new();
    for m in reach(&found.uses, module) {
        for item in &found.external[&m] {
            let (krate, name) = item.split_once("::").unwrap();
            if OPTIMISERS.contains(&krate)
                && !name.ends_with("Settings")
                && !name.ends_with("Error")
            {
                reached.push(format!("{m}: {item}"));
            }
        }
    }
    reached
}

#[test]
fn evaluation_reaches_the_channel_code_not_the_optimiser() {
    let found = read_crate(&sources_of(&root().join("crates/starris/src")));
    for module in ["evaluate", "result"] {
        let reached = optimiser_reached(&found, module);
        assert!(reached.is_empty(), "{module}.rs reaches the optimiser: {reached:?}");
    }
    // The check sees the optimiser where it is.
    assert!(!optimiser_reached(&found, "joint").is_empty());
}

/// The checks above catch what they are for.
#[test]
fn the_module_checks_catch_planted_mistakes() {
    let sources = |files: &[(&str, &str)]| -> BTreeMap<String, String> {
        files.iter().map(|(n, t)| ((*n).to_owned(), (*t).to_owned())).collect()
    };
    let lib = "mod a; mod b; mod c; pub use a::Alpha; pub use c::Gamma;";
    // A cycle through a re-export, a `super::` path and a macro's tokens.
    for (a, b) in [
        ("pub struct Alpha; use crate::b::Beta;", "pub struct Beta; fn f() { crate::Alpha; }"),
        ("pub struct Alpha; use super::b::Beta;", "use crate::{Alpha as A};"),
        (
            "pub struct Alpha; fn f() { let _ = crate::b::g(); }",
            "#[error(\"{}\", crate::Alpha::n())] struct E;",
        ),
        (
            "pub struct Alpha; use crate::b::Beta;",
            "fn f() { println!(\"{}\", crate::Alpha::n()); }",
        ),
    ] {
        let found = read_crate(&sources(&[("lib", lib), ("a", a), ("b", b), ("c", "")]));
        assert!(find_cycle(&found.uses).is_some(), "missed the cycle in a: {a} / b: {b}");
    }
    // A cycle through the root: it calls a module that uses a function the root defines.
    let found = read_crate(&sources(&[
        ("main", "mod a; fn helper() {} fn main() { a::run(); }"),
        ("a", "pub fn run() { crate::helper(); }"),
    ]));
    assert_eq!(find_cycle(&found.uses).as_deref(), Some("a → main → a"));
    // A root that only declares and re-exports its modules uses none of them.
    let found = read_crate(&sources(&[
        ("lib", "mod a; mod b; pub use a::Alpha; pub use b::Beta;"),
        ("a", "pub struct Alpha; use crate::Beta;"),
        ("b", "pub struct Beta;"),
    ]));
    assert_eq!(find_cycle(&found.uses), None);
    assert!(found.uses["lib"].is_empty(), "{:?}", found.uses["lib"]);
    // Test modules and one-way uses are not cycles.
    let found = read_crate(&sources(&[
        ("lib", lib),
        ("a", "pub struct Alpha; use crate::b::Beta;"),
        ("b", "pub struct Beta; #[cfg(test)] mod tests { use crate::Alpha; }"),
        ("c", "use crate::a::Alpha; use crate::Gamma;"),
    ]));
    assert_eq!(find_cycle(&found.uses), None);
    // The optimiser is reached through another module; its settings are not the optimiser.
    let found = read_crate(&sources(&[
        ("lib", "mod evaluate; mod joint; mod settings; pub use starris_power::optimise_block;"),
        ("evaluate", "use crate::joint::run; fn f() { crate::optimise_block(); }"),
        ("joint", "use starris_srocr::Beamformer; pub fn run() {}"),
        ("settings", "use starris_srocr::BeamformingSettings;"),
    ]));
    assert_eq!(
        optimiser_reached(&found, "evaluate"),
        ["evaluate: starris_power::optimise_block", "joint: starris_srocr::Beamformer"]
    );
    assert!(optimiser_reached(&found, "settings").is_empty());
}
