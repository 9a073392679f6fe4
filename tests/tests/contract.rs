//! The block contract: every block crate implements it (this file does not compile otherwise),
//! lays out the same files, and the joint loop calls the blocks through it only (read from the
//! parsed code).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use starris_channel::{Block, BlockOptimiser};
use syn::visit::Visit;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// The block a runner says it is, through the contract's trait.
fn block_of<B: BlockOptimiser>() -> Block {
    B::BLOCK
}

#[test]
fn every_block_implements_the_contract() {
    assert_eq!(block_of::<starris_srocr::Beamformer>(), Block::Beamforming);
    assert_eq!(block_of::<starris_trajectory::TrajectoryOptimiser>(), Block::Trajectory);
    assert_eq!(block_of::<starris_power::PowerOptimiser>(), Block::Power);
    // The reports are the crates' own typed ones.
    let _: fn(&starris_srocr::BeamformingReport) -> starris_channel::StatusCounts =
        <starris_srocr::BeamformingReport as starris_channel::BlockReport>::counts;
    let _: fn(&starris_trajectory::TrajectoryReport) -> starris_channel::StatusCounts =
        <starris_trajectory::TrajectoryReport as starris_channel::BlockReport>::counts;
    let _: fn(&starris_power::PowerReport) -> starris_channel::StatusCounts =
        <starris_power::PowerReport as starris_channel::BlockReport>::counts;
}

/// The block crates and the runner each implements the contract for.
const BLOCK_CRATES: [(&str, &str); 3] = [
    ("starris-srocr", "Beamformer"),
    ("starris-trajectory", "TrajectoryOptimiser"),
    ("starris-power", "PowerOptimiser"),
];

/// The files every block crate has: the layout shows the contract.
const BLOCK_FILES: [&str; 4] = ["settings.rs", "outcome.rs", "algorithm.rs", "block.rs"];

#[test]
fn every_block_crate_has_the_same_files_and_implements_the_contract_in_block_rs() {
    for (krate, runner) in BLOCK_CRATES {
        let src = root().join("crates").join(krate).join("src");
        for file in BLOCK_FILES {
            assert!(src.join(file).is_file(), "{krate} has no src/{file}");
        }
        let block = std::fs::read_to_string(src.join("block.rs")).unwrap();
        let parsed = syn::parse_file(&block).unwrap();
        let implements = parsed.items.iter().any(|item| match item {
            syn::Item::Impl(i) => {
                let names_trait = i.trait_.as_ref().is_some_and(|(_, path, _)| {
                    path.segments.last().is_some_and(|s| s.ident == "BlockOptimiser")
                });
                let for_runner =
                    matches!(&*i.self_ty, syn::Type::Path(p) if p.path.is_ident(runner));
                names_trait && for_runner
            }
            _ => false,
        });
        assert!(implements, "{krate}/src/block.rs has no `impl BlockOptimiser for {runner}`");
    }
}

/// Method names called in a file (`x.name(..)`) and the last segments of called paths
/// (`Type::name(..)`), test modules left out.
#[derive(Default)]
struct Calls {
    names: BTreeSet<String>,
    propose_calls: usize,
}

impl<'ast> Visit<'ast> for Calls {
    fn visit_expr_method_call(&mut self, call: &'ast syn::ExprMethodCall) {
        let name = call.method.to_string();
        self.propose_calls += usize::from(name == "propose");
        self.names.insert(name);
        syn::visit::visit_expr_method_call(self, call);
    }
    fn visit_expr_call(&mut self, call: &'ast syn::ExprCall) {
        if let syn::Expr::Path(path) = &*call.func
            && let Some(last) = path.path.segments.last()
        {
            self.names.insert(last.ident.to_string());
        }
        syn::visit::visit_expr_call(self, call);
    }
    fn visit_item_mod(&mut self, item: &'ast syn::ItemMod) {
        let test = item.attrs.iter().any(|a| {
            a.path().is_ident("cfg") && a.parse_args::<syn::Ident>().is_ok_and(|i| i == "test")
        });
        if !test {
            syn::visit::visit_item_mod(self, item);
        }
    }
}

/// The public methods of the runners' inherent impls (`impl Beamformer { pub fn … }`), read
/// from the block crates' sources.
fn runner_methods() -> BTreeSet<String> {
    let mut methods = BTreeSet::new();
    for (krate, runner) in BLOCK_CRATES {
        let src = root().join("crates").join(krate).join("src");
        for entry in std::fs::read_dir(&src).unwrap() {
            let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
            for item in syn::parse_file(&text).unwrap().items {
                let syn::Item::Impl(i) = item else { continue };
                let inherent = i.trait_.is_none()
                    && matches!(&*i.self_ty, syn::Type::Path(p) if p.path.is_ident(runner));
                if !inherent {
                    continue;
                }
                for inner in i.items {
                    if let syn::ImplItem::Fn(f) = inner
                        && matches!(f.vis, syn::Visibility::Public(_))
                    {
                        methods.insert(f.sig.ident.to_string());
                    }
                }
            }
        }
    }
    methods
}

/// Runner methods that do not run a block: reading the settings, and the trajectory runner
/// that holds the coefficients (a setting of the block, chosen by the scheme).
const NOT_A_BLOCK_CALL: [&str; 2] = ["settings", "holding_coefficients"];

/// What `text` (a joint loop) does against the contract: runner methods it calls besides
/// `propose`, the per-slot entry points it names, and how many `propose` calls it makes.
fn breaches(text: &str, runner_methods: &BTreeSet<String>) -> (Vec<String>, usize) {
    let file = syn::parse_file(text).unwrap();
    let mut calls = Calls::default();
    calls.visit_file(&file);
    let mut found: Vec<String> = calls
        .names
        .iter()
        .filter(|name| runner_methods.contains(*name) && !NOT_A_BLOCK_CALL.contains(&name.as_str()))
        .cloned()
        .collect();
    for per_slot in ["SlotBeamformingInput", "SlotPowerInput", "map_slots"] {
        if text.contains(per_slot) {
            found.push(per_slot.to_owned());
        }
    }
    (found, calls.propose_calls)
}

#[test]
fn the_joint_loop_calls_the_blocks_through_the_contract_only() {
    let methods = runner_methods();
    // The runners' own entry points are seen, so that a call of one would be found.
    for expected in ["optimise_slot", "optimise_slot_with", "settings", "holding_coefficients"] {
        assert!(methods.contains(expected), "{expected} not among {methods:?}");
    }
    let joint = std::fs::read_to_string(root().join("crates/starris/src/joint.rs")).unwrap();
    let (found, propose_calls) = breaches(&joint, &methods);
    assert!(found.is_empty(), "joint.rs calls the blocks around the contract: {found:?}");
    // One generic call serves the three blocks.
    assert_eq!(propose_calls, 1, "joint.rs should call `propose` in one place");

    // A planted call around the contract is caught.
    let planted = "fn f(b: &Beamformer) { b.optimise_slot(&x); let _ = b.propose(&i, &c); }";
    assert_eq!(breaches(planted, &methods), (vec!["optimise_slot".to_owned()], 1));
    let planted = "fn f() { let _ = SlotPowerInput { gains: &g }; }";
    assert_eq!(breaches(planted, &methods).0, ["SlotPowerInput"]);
}
