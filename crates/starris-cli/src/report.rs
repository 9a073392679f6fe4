//! `starris report STUDY --from DIR`: a study's finished cases turned into its verdicts, tables
//! and REPORT.md (MODEL.md §7), every file written atomically.

use std::path::PathBuf;

use anyhow::{Context, bail};

use crate::output;

/// What `starris report` was asked for.
#[derive(Debug, clap::Args)]
pub(crate) struct ReportArgs {
    /// The study file (format = "starris-study/1").
    study: PathBuf,
    /// The folder the study ran in (`starris sweep STUDY --out DIR`).
    #[arg(long, value_name = "DIR")]
    from: PathBuf,
    /// Where to write the report [default: DIR/report].
    #[arg(long)]
    out: Option<PathBuf>,
    /// The study's `[quick]` subset.
    #[arg(long)]
    quick: bool,
    /// Report what is there even if cases are missing.
    #[arg(long)]
    allow_missing: bool,
}

/// Reads the study and its folder, decides every claim, writes the report's files and prints
/// what it did; returns whether every run passed its checks. Missing cases are an error unless
/// allowed; a case that fails `evaluate` or ends below its hand-made solution makes it return
/// false after the files are written (REPORT.md names it).
pub(crate) fn report(request: &ReportArgs) -> anyhow::Result<bool> {
    let text = output::read_text(&request.study, "study")?;
    let study = starris_study::Study::from_toml(&text)
        .with_context(|| format!("study {}", request.study.display()))?;
    let runs = study.read_runs(&request.from, request.quick)?;
    if !runs.missing.is_empty() && !request.allow_missing {
        bail!(
            "{} cases of the study are not in {} (run the study to compute them, or pass \
             --allow-missing):\n{}",
            runs.missing.len(),
            request.from.join("cases").display(),
            runs.missing.join("\n")
        );
    }
    let report = study.report(&runs.quantities);
    let out = request.out.clone().unwrap_or_else(|| request.from.join("report"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let mut markdown = report.markdown(&study);
    markdown += &checks_section(&runs);
    let files = [
        ("REPORT.md", markdown),
        ("verdicts.csv", report.verdicts_csv()),
        ("quantities.csv", report.quantities_csv()),
        ("beta.csv", report.beta_csv()),
        ("starts.csv", report.starts_csv()),
        ("cross_check.csv", report.cross_check_csv()),
    ];
    for (name, content) in &files {
        output::write_atomically(&out.join(name), content.as_bytes())?;
    }
    let clean = runs.failed_evaluation.is_empty() && runs.below_hand_made.is_empty();
    let text = format!(
        "report of {} runs ({} verdicts) in {}; {} missing, {} failing evaluation, {} below the \
         hand-made solution\n",
        runs.quantities.len(),
        report.verdicts.len(),
        out.display(),
        runs.missing.len(),
        runs.failed_evaluation.len(),
        runs.below_hand_made.len()
    );
    output::stdout(&text)?;
    Ok(clean)
}

/// REPORT.md's section on the checks beside the verdicts.
fn checks_section(runs: &starris_study::StudyRuns) -> String {
    let mut md = format!(
        "## Checks\n\n{} runs read; every one was re-evaluated by `starris evaluate`.\n\n",
        runs.quantities.len()
    );
    let list = |title: &str, items: &[String]| -> String {
        if items.is_empty() {
            format!("- {title}: none.\n")
        } else {
            format!("- {title}: {}\n  - {}\n", items.len(), items.join("\n  - "))
        }
    };
    md += &list("missing cases", &runs.missing);
    md += &list("cases failing evaluation", &runs.failed_evaluation);
    md += &list("runs with a surface below their hand-made solution", &runs.below_hand_made);
    md
}
