//! No function of the workspace's crates (the library crates, the CLI and xtask) is longer than
//! 100 lines, apart from named numerical kernels whose length is one algorithm (read from the
//! parsed code, `syn` with line spans).

use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// The longest a function may be, in lines of its source (signature to closing brace).
const MAX_LINES: usize = 100;

/// Functions allowed to be longer, as `crate/file.rs::name`, and why.
const KERNELS: &[(&str, &str)] = &[];

/// Every function with a body (free, in an impl or a trait, nested or not) and its length in
/// lines, from `fn` to the closing brace (doc comments and attributes not counted); test modules
/// left out.
#[derive(Default)]
struct Lengths {
    found: Vec<(String, usize)>,
}

impl Lengths {
    /// A function from its `fn` keyword to the closing brace of its body.
    fn push(&mut self, signature: &syn::Signature, body: &syn::Block) {
        let start = signature.fn_token.span.start().line;
        let end = body.brace_token.span.close().end().line;
        self.found.push((signature.ident.to_string(), end - start + 1));
    }
}

fn is_test_module(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && a.parse_args::<syn::Ident>().is_ok_and(|i| i == "test")
    })
}

impl<'ast> Visit<'ast> for Lengths {
    fn visit_item_fn(&mut self, item: &'ast syn::ItemFn) {
        self.push(&item.sig, &item.block);
        syn::visit::visit_item_fn(self, item);
    }
    fn visit_impl_item_fn(&mut self, item: &'ast syn::ImplItemFn) {
        self.push(&item.sig, &item.block);
        syn::visit::visit_impl_item_fn(self, item);
    }
    fn visit_trait_item_fn(&mut self, item: &'ast syn::TraitItemFn) {
        if let Some(body) = &item.default {
            self.push(&item.sig, body);
        }
        syn::visit::visit_trait_item_fn(self, item);
    }
    fn visit_item_mod(&mut self, item: &'ast syn::ItemMod) {
        if !is_test_module(&item.attrs) {
            syn::visit::visit_item_mod(self, item);
        }
    }
}

/// The crates' source files (`crates/*/src`, the CLI's binary included, and `xtask/src`).
fn library_sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut sources: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|krate| krate.unwrap().path().join("src"))
        .collect();
    sources.push(root.join("xtask/src"));
    let mut files = Vec::new();
    for src in sources {
        let mut todo = vec![src];
        while let Some(folder) = todo.pop() {
            for entry in std::fs::read_dir(folder).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    todo.push(path);
                } else if path.extension().is_some_and(|e| e == "rs") {
                    files.push(path);
                }
            }
        }
    }
    files.sort();
    files
}

/// `crate/file.rs::name` → lines, for every function of `text`.
fn lengths(label: &str, text: &str) -> Vec<(String, usize)> {
    let file = syn::parse_file(text).unwrap_or_else(|e| panic!("{label} does not parse: {e}"));
    let mut found = Lengths::default();
    found.visit_file(&file);
    found.found.into_iter().map(|(name, lines)| (format!("{label}::{name}"), lines)).collect()
}

#[test]
fn no_library_function_is_longer_than_100_lines_but_the_named_kernels() {
    let mut long = Vec::new();
    let mut seen_kernels = Vec::new();
    for path in library_sources() {
        let parts: Vec<_> = path.components().rev().take(3).collect();
        let label = format!(
            "{}/{}",
            parts[2].as_os_str().to_string_lossy(),
            parts[0].as_os_str().to_string_lossy()
        );
        let text = std::fs::read_to_string(&path).unwrap();
        for (name, lines) in lengths(&label, &text) {
            if lines <= MAX_LINES {
                continue;
            }
            if KERNELS.iter().any(|(kernel, _)| *kernel == name) {
                seen_kernels.push(name);
            } else {
                long.push(format!("{name}: {lines} lines"));
            }
        }
    }
    assert!(long.is_empty(), "functions over {MAX_LINES} lines:\n{}", long.join("\n"));
    for (kernel, _) in KERNELS {
        assert!(seen_kernels.iter().any(|k| k == kernel), "{kernel} is no longer long: unlist it");
    }
}

#[test]
fn the_length_check_counts_lines_of_every_kind_of_function() {
    let body = "    let _ = 1;\n".repeat(MAX_LINES);
    let text = format!(
        "fn short() {{}}\n/// Documented.\n#[inline]\nfn free() {{\n{body}}}\n\
         impl A {{ fn method() {{\n{body}}} }}\n\
         trait T {{ fn provided() {{\n{body}}} fn required(); }}\n\
         #[cfg(test)]\nmod tests {{ fn in_test() {{\n{body}}} }}\n"
    );
    let found = lengths("c/f.rs", &text);
    let of = |name: &str| found.iter().find(|(n, _)| n == name).map(|(_, l)| *l);
    assert_eq!(of("c/f.rs::short"), Some(1));
    assert_eq!(of("c/f.rs::free"), Some(MAX_LINES + 2));
    assert_eq!(of("c/f.rs::method"), Some(MAX_LINES + 2));
    assert_eq!(of("c/f.rs::provided"), Some(MAX_LINES + 2));
    assert_eq!(of("c/f.rs::required"), None);
    assert_eq!(of("c/f.rs::in_test"), None);
}
