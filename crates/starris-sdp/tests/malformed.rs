//! Malformed problems, settings and SDPA files: typed errors before solving, never a panic.

use proptest::prelude::*;
use starris_sdp::{Block, Location, ProblemBuilder, SdpError, SdpaReason, Settings, c64, sdpa};

fn one(re: f64) -> c64 {
    c64::new(re, 0.0)
}

fn builder() -> ProblemBuilder {
    ProblemBuilder::new(vec![Block::hermitian(3), Block::symmetric(2), Block::diagonal(2)])
}

#[test]
fn empty_block() {
    let b = ProblemBuilder::new(vec![Block::hermitian(2), Block::diagonal(0)]);
    assert_eq!(b.build().unwrap_err(), SdpError::EmptyBlock { block: 1 });
}

#[test]
fn block_index_beyond_the_structure() {
    let mut b = builder();
    b.objective_entry(3, 0, 0, one(1.0));
    assert!(matches!(
        b.build(),
        Err(SdpError::BlockOutOfRange { location: Location::Objective, block: 3, blocks: 3 })
    ));
}

#[test]
fn entry_outside_its_block() {
    let mut b = builder();
    let id = b.add_constraint(1.0);
    b.constraint_entry(id, 1, 0, 2, one(1.0));
    assert!(matches!(
        b.build(),
        Err(SdpError::IndexOutOfRange {
            location: Location::Constraint(0),
            block: 1,
            row: 0,
            col: 2,
            size: 2
        })
    ));
}

#[test]
fn nan_in_data_and_rhs() {
    let mut b = builder();
    let id = b.add_constraint(1.0);
    b.constraint_entry(id, 0, 0, 1, c64::new(f64::NAN, 0.0));
    assert!(matches!(
        b.build(),
        Err(SdpError::NotFinite { location: Location::Constraint(0), block: 0 })
    ));
    let mut b = builder();
    b.add_constraint(f64::INFINITY);
    assert!(matches!(b.build(), Err(SdpError::NotFinite { location: Location::Rhs(0), .. })));
    let mut b = builder();
    b.objective_low_rank(0, f64::NAN, vec![one(1.0); 3]);
    assert!(matches!(
        b.build(),
        Err(SdpError::NotFinite { location: Location::Objective, block: 0 })
    ));
}

#[test]
fn complex_diagonal_entry_is_not_hermitian() {
    let mut b = builder();
    b.objective_entry(0, 1, 1, c64::new(1.0, 0.5));
    assert!(matches!(b.build(), Err(SdpError::NonHermitian { row: 1, col: 1, .. })));
}

#[test]
fn mirrored_entries_that_are_not_conjugate() {
    let mut b = builder();
    b.objective_entry(0, 0, 1, c64::new(1.0, 2.0));
    b.objective_entry(0, 1, 0, c64::new(1.0, 2.0)); // should be 1 − 2j
    assert!(matches!(b.build(), Err(SdpError::NonHermitian { row: 1, col: 0, .. })));
    // The consistent mirror is accepted once.
    let mut b = builder();
    b.objective_entry(0, 0, 1, c64::new(1.0, 2.0));
    b.objective_entry(0, 1, 0, c64::new(1.0, -2.0));
    let problem = b.build().unwrap();
    assert_eq!(problem.objective()[0].1.entries, vec![(0, 1, c64::new(1.0, 2.0))]);
}

#[test]
fn same_entry_twice() {
    let mut b = builder();
    b.objective_entry(1, 0, 1, one(1.0));
    b.objective_entry(1, 0, 1, one(1.0));
    assert!(matches!(b.build(), Err(SdpError::DuplicateEntry { block: 1, row: 0, col: 1, .. })));
}

#[test]
fn complex_value_in_a_real_block() {
    let mut b = builder();
    b.objective_entry(1, 0, 1, c64::new(0.0, 1.0));
    assert!(matches!(b.build(), Err(SdpError::ComplexInRealBlock { block: 1, .. })));
    let mut b = builder();
    b.objective_low_rank(1, 1.0, vec![c64::new(0.0, 1.0), one(1.0)]);
    assert!(matches!(b.build(), Err(SdpError::ComplexInRealBlock { block: 1, .. })));
}

#[test]
fn off_diagonal_or_low_rank_in_a_diagonal_block() {
    let mut b = builder();
    b.objective_entry(2, 0, 1, one(1.0));
    assert!(matches!(b.build(), Err(SdpError::NotDiagonal { block: 2, .. })));
    let mut b = builder();
    b.objective_low_rank(2, 1.0, vec![one(1.0); 2]);
    assert!(matches!(b.build(), Err(SdpError::NotDiagonal { block: 2, .. })));
}

#[test]
fn low_rank_vector_of_the_wrong_length() {
    let mut b = builder();
    let id = b.add_constraint(0.0);
    b.constraint_low_rank(id, 0, 1.0, vec![one(1.0); 4]);
    assert!(matches!(b.build(), Err(SdpError::LowRankLength { got: 4, expected: 3, .. })));
}

#[test]
fn constraint_handle_of_another_builder() {
    let mut other = builder();
    other.add_constraint(0.0);
    let foreign = other.add_constraint(0.0);
    let mut b = builder();
    b.constraint_entry(foreign, 0, 0, 0, one(1.0));
    assert!(matches!(b.build(), Err(SdpError::ConstraintOutOfRange { index: 1, constraints: 0 })));
}

#[test]
fn invalid_settings() {
    let bad = [
        Settings::default().with(|d| d.tolerance_gap = 0.0),
        Settings::default().with(|d| d.tolerance_feasibility = f64::NAN),
        Settings::default().with(|d| d.step_fraction = Some(1.0)),
        Settings::default().with(|d| d.max_iterations = 0),
        Settings::default().with(|d| d.threads = 0),
    ];
    for settings in bad {
        assert!(
            matches!(settings.validate(), Err(SdpError::InvalidSetting { .. })),
            "{settings:?}"
        );
    }
}

const SMALL: &str = "\"a comment\n2 =mdim\n2 =nblocks\n{2, -2}\n1.0 2.0\n0 1 1 1 1.0\n0 2 1 1 1.0\n1 1 1 1 1.0\n1 1 1 2 0.5\n2 1 2 2 1.0\n2 2 2 2 1.0\n";

fn sdpa_error(text: &str) -> SdpaReason {
    match sdpa::read(text) {
        Err(SdpError::Sdpa { reason, .. }) => reason,
        other => panic!("expected an SDPA error, got {other:?}"),
    }
}

#[test]
fn the_small_file_reads_and_round_trips() {
    let problem = sdpa::read(SMALL).unwrap();
    assert_eq!(problem.constraints(), 2);
    assert_eq!(problem.blocks(), &[Block::symmetric(2), Block::diagonal(2)]);
    assert_eq!(sdpa::read(&sdpa::write(&problem).unwrap()).unwrap(), problem);
}

#[test]
fn truncated_sdpa_files() {
    assert_eq!(sdpa_error(""), SdpaReason::Truncated("m"));
    assert_eq!(sdpa_error("2\n"), SdpaReason::Truncated("nblocks"));
    assert_eq!(sdpa_error("2\n2\n"), SdpaReason::Truncated("block structure"));
    assert_eq!(sdpa_error("2\n1\n2\n"), SdpaReason::Truncated("c"));
}

#[test]
fn corrupt_sdpa_files() {
    assert_eq!(sdpa_error("two\n1\n2\n1.0 1.0\n"), SdpaReason::NotANumber);
    assert_eq!(sdpa_error("-2\n1\n2\n"), SdpaReason::BadCount);
    assert_eq!(sdpa_error("1\n0\n"), SdpaReason::BadCount);
    assert_eq!(sdpa_error("1\n1\n0\n1.0\n"), SdpaReason::ZeroBlockSize);
    assert_eq!(sdpa_error("1\n1\n2\n1.0\n0 1 1 1\n"), SdpaReason::EntryFields(4));
    assert_eq!(sdpa_error("1\n1\n2\n1.0\n2 1 1 1 1.0\n"), SdpaReason::MatrixOutOfRange);
    assert_eq!(sdpa_error("1\n1\n2\n1.0\n1 2 1 1 1.0\n"), SdpaReason::BlockOutOfRange);
    assert_eq!(sdpa_error("1\n1\n2\n1.0\n1 1 3 1 1.0\n"), SdpaReason::IndexOutOfRange);
    assert_eq!(sdpa_error("1\n1\n2\n1.0\n1 1 1 1 nan\n"), SdpaReason::NotFinite);
    assert_eq!(sdpa_error("1\n1\n2\n1.0\n1 1 1 2 1.0\n1 1 1 2 2.0\n"), SdpaReason::Duplicate);
}

#[test]
fn negative_block_sizes_in_the_wrong_place() {
    // A diagonal (negative-size) block with an off-diagonal entry.
    assert_eq!(sdpa_error("1\n1\n-3\n1.0\n1 1 1 2 1.0\n"), SdpaReason::OffDiagonalInDiagonalBlock);
    // A negative count of blocks or constraints.
    assert_eq!(sdpa_error("1\n-1\n-3\n1.0\n"), SdpaReason::BadCount);
    assert_eq!(sdpa_error("-1\n1\n-3\n"), SdpaReason::BadCount);
}

#[test]
fn complex_data_is_refused_by_the_writer() {
    let mut b = builder();
    b.objective_entry(0, 0, 1, c64::new(0.0, 1.0));
    assert!(matches!(
        sdpa::write(&b.build().unwrap()),
        Err(SdpError::NotRealForSdpa { location: Location::Objective })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    /// Deleting, replacing or inserting characters anywhere never panics the reader, and what
    /// it accepts solves without panicking.
    #[test]
    fn mutated_files_never_panic(edits in prop::collection::vec((any::<prop::sample::Index>(), 0u8..3, prop::sample::select(vec!['0', '1', '-', ' ', '\n', '.', 'e', '9', 'x', '{'])), 1..6)) {
        let mut text: Vec<char> = SMALL.chars().collect();
        for (index, kind, ch) in edits {
            if text.is_empty() { break; }
            let at = index.index(text.len());
            match kind {
                0 => { text.remove(at); }
                1 => text[at] = ch,
                _ => text.insert(at, ch),
            }
        }
        let text: String = text.into_iter().collect();
        if let Ok(problem) = sdpa::read(&text) {
            let settings = Settings::default().with(|d| d.max_iterations = 30);
            let _ = settings.validate().unwrap().solve(&problem);
        }
    }
}

/// `text` with the first token of header line `index` (0 = m, 1 = nblocks) replaced by `value`.
fn with_header(text: &str, index: usize, value: i64) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut seen = 0;
    for line in &mut lines {
        let trimmed = line.trim_start();
        if trimmed.is_empty() || trimmed.starts_with('"') || trimmed.starts_with('*') {
            continue;
        }
        if seen == index {
            let rest = trimmed.split_once(char::is_whitespace).map_or("", |(_, r)| r);
            *line = format!("{value} {rest}");
            break;
        }
        seen += 1;
    }
    lines.join("\n") + "\n"
}

/// A header whose m or nblocks disagrees with the data is refused, naming the line: it was
/// once read on, truss1 with m = 7 taking its first entry line as the seventh value of c and
/// solving to "optimal" 6e-9 instead of −9 (and m = 16 took three lines as c, exactly).
#[test]
fn miscounted_headers_are_refused() {
    let truss1 = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sdplib/truss1.dat-s"),
    )
    .unwrap();
    assert!(sdpa::read(&truss1).is_ok());
    match sdpa::read(&with_header(&truss1, 0, 7)) {
        Err(SdpError::Sdpa {
            line: 4,
            reason: SdpaReason::SectionLength { section: "c", expected: 7, found: 6 },
        }) => {}
        other => panic!("m = 7: {other:?}"),
    }
    let names = ["truss1", "truss4", "control1", "hinf1", "theta1", "mcp100", "qap5"];
    let mut tried = 0;
    for name in names {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("tests/data/sdplib/{name}.dat-s"));
        let text = std::fs::read_to_string(path).unwrap();
        let problem = sdpa::read(&text).unwrap();
        let counts = [problem.constraints() as i64, problem.blocks().len() as i64];
        for (index, &count) in counts.iter().enumerate() {
            for delta in [-3, -2, -1, 1, 2, 3, 10] {
                let value = count + delta;
                if value <= 0 {
                    continue;
                }
                let changed = with_header(&text, index, value);
                let header = if index == 0 { "m" } else { "nblocks" };
                match sdpa::read(&changed) {
                    Err(SdpError::Sdpa { .. }) => tried += 1,
                    other => panic!("{name} with {header} = {value} (was {count}): {other:?}"),
                }
            }
        }
    }
    assert!(tried > 80, "{tried}");
}

/// Declared counts far beyond the data are refused by what the file holds, without allocating
/// for them first.
#[test]
fn huge_declared_counts_are_refused_without_allocating() {
    for text in [
        "1\n1000000000000\n2\n1.0\n",
        "1000000000000\n1\n2\n1.0\n",
        "1\n1\n2\n1.0\n1 1000000000000 1 1 1.0\n",
        "1\n1000000\n2\n1.0\n",
    ] {
        assert!(matches!(sdpa::read(text), Err(SdpError::Sdpa { .. })), "{text:?}");
    }
}

/// A problem the solver could not hold is refused before anything its size is allocated, with
/// the memory it would need (a few bytes declaring a block of 10^6 once aborted in allocation).
#[test]
fn problems_beyond_the_memory_limit_are_refused_with_the_estimate() {
    for (text, at_least_gib) in [
        ("1\n1\n1000000\n1.0\n1 1 1 1 1.0\n", 10_000.0),
        ("1\n1\n100000000000000\n1.0\n1 1 1 1 1.0\n", 1e9), // saturates at u64::MAX
        ("1\n1\n-1000000000\n1.0\n1 1 1 1 1.0\n", 100.0),
    ] {
        match sdpa::read(text) {
            Err(SdpError::TooLarge { needed_bytes, limit_bytes }) => {
                assert_eq!(limit_bytes, starris_sdp::DEFAULT_MEMORY_LIMIT_BYTES);
                assert!(needed_bytes as f64 / (1u64 << 30) as f64 >= at_least_gib, "{text:?}");
                let message = sdpa::read(text).unwrap_err().to_string();
                assert!(message.contains("GiB") && message.contains("limit"), "{message}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
    // The limit is the caller's: a small problem under a tiny limit is refused, and the SDPLIB
    // problems fit the default.
    let small = "1\n1\n2\n1.0\n1 1 1 1 1.0\n1 1 2 2 1.0\n";
    assert!(sdpa::read(small).is_ok());
    assert!(matches!(sdpa::read_limited(small, 100), Err(SdpError::TooLarge { .. })));
    let mut b = ProblemBuilder::new(vec![Block::hermitian(3000)]);
    b.memory_limit_bytes(1 << 20);
    assert!(matches!(b.build(), Err(SdpError::TooLarge { limit_bytes: 1_048_576, .. })));
    let arch0 = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sdplib/arch0.dat-s"),
    )
    .unwrap();
    let problem = sdpa::read(&arch0).unwrap();
    assert!(problem.estimated_solver_bytes() < 1 << 30);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    /// Random headers, block structures (up to 10^15 per block) and entry lines never panic or
    /// allocate for what is declared; an accepted problem fits the memory limit and matches its
    /// header.
    #[test]
    fn hostile_headers_and_sizes(
        m in prop::sample::select(vec![0i64, 1, 2, 3, 7, 1000, 1_000_000_000_000, -1]),
        sizes in prop::collection::vec(prop::sample::select(vec![1i64, 2, -3, 0, 1_000_000, -1_000_000_000, 1_000_000_000_000_000]), 0..4),
        declared_blocks in prop::sample::select(vec![None, Some(0i64), Some(1), Some(5), Some(1_000_000_000_000)]),
        c_values in 0usize..4,
        entries in prop::collection::vec((0i64..4, 1i64..4, 1i64..4, 1i64..4), 0..6),
    ) {
        let nblocks = declared_blocks.unwrap_or(sizes.len() as i64);
        let mut text = format!("{m}\n{nblocks}\n");
        text += &sizes.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(" ");
        text += "\n";
        text += &vec!["1.0"; c_values].join(" ");
        text += "\n";
        for (matrix, block, row, col) in entries {
            text += &format!("{matrix} {block} {row} {col} 1.0\n");
        }
        if let Ok(problem) = sdpa::read(&text) {
            prop_assert!(problem.estimated_solver_bytes() <= starris_sdp::DEFAULT_MEMORY_LIMIT_BYTES);
            prop_assert_eq!(problem.constraints() as i64, m);
            prop_assert_eq!(problem.blocks().len() as i64, nblocks);
            let settings = Settings::default().with(|d| d.max_iterations = 20);
            let _ = settings.validate().unwrap().solve(&problem);
        }
    }

    /// Edits of a JSON problem (deleted, duplicated or retyped parts, truncation) never panic;
    /// a refusal says what is wrong.
    #[test]
    fn edited_json_problems(cut in any::<prop::sample::Index>(), kind in 0u8..3, ch in prop::sample::select(vec!['{', '}', '[', ']', ',', '"', '1', '-', 'e', ' '])) {
        let mut b = builder();
        b.objective_entry(0, 0, 1, c64::new(0.5, 0.25));
        let id = b.add_constraint(1.0);
        b.constraint_entry(id, 0, 0, 0, one(1.0));
        let text = starris_sdp::json::write(&b.build().unwrap());
        let mut chars: Vec<char> = text.chars().collect();
        let at = cut.index(chars.len());
        match kind {
            0 => { chars.remove(at); }
            1 => chars[at] = ch,
            _ => chars.truncate(at),
        }
        let edited: String = chars.into_iter().collect();
        if let Err(error) = starris_sdp::json::read(&edited) {
            prop_assert!(!error.to_string().is_empty());
        }
    }
}
