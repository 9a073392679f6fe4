//! No command replaces a file without `--force`; the default result name says which beamformer
//! ran, and the summary says it too; arguments the help advertises are taken as written.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{folder, starris, text};
use starris_channel::Scenario;

/// `starris` with `args`, run in `dir`.
fn starris_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_starris")).args(args).current_dir(dir).output().unwrap()
}

fn refused_as_existing(output: &Output, path: &Path) {
    assert_eq!(output.status.code(), Some(1), "{}", text(&output.stdout));
    let stderr = text(&output.stderr);
    let expected = format!("{} exists; pass --force to replace it", path.display());
    assert!(stderr.contains(&expected), "{stderr}");
}

#[test]
fn init_writes_to_a_positional_file_and_never_replaces_one_without_force() {
    let dir = folder("safe_init");
    let path = dir.join("keep.toml");
    let path_str = path.to_string_lossy().into_owned();
    let first = starris(&["init", &path_str]);
    assert!(first.status.success(), "{}", text(&first.stderr));
    std::fs::write(&path, "# edited by hand\n").unwrap();
    for args in [vec!["init", &path_str], vec!["init", "--out", &path_str]] {
        refused_as_existing(&starris(&args), &path);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "# edited by hand\n");
    }
    let forced = starris(&["init", &path_str, "--force"]);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    assert!(std::fs::read_to_string(&path).unwrap().contains("[uav]"));
    // FILE and --out name the same thing: not both.
    let both = starris(&["init", &path_str, "--out", &path_str]);
    assert_eq!(both.status.code(), Some(2));
}

#[test]
fn run_names_its_default_file_by_beamformer_and_never_replaces_a_result_without_force() {
    let dir = folder("safe_run");
    std::fs::write(dir.join("s.toml"), Scenario::small().to_toml()).unwrap();
    let args = ["run", "s.toml", "--quiet", "--threads", "1"];
    for beamformer in ["gradient", "aligned"] {
        let run = starris_in(&dir, &[&args[..], &["--beamformer", beamformer]].concat());
        assert!(run.status.success(), "{}", text(&run.stderr));
        let name = format!("s.energy-splitting.{beamformer}.result.json");
        assert!(dir.join(&name).is_file(), "{name} not written");
        let summary = text(&run.stdout);
        assert!(summary.contains(&format!("beamformer: {beamformer}\n")), "{summary}");
        assert!(summary.contains(&format!("written: {name}")), "{summary}");
    }
    // The gradient run's file is refused, before the optimisation, and kept as it was.
    let path = dir.join("s.energy-splitting.gradient.result.json");
    let before = std::fs::read(&path).unwrap();
    let again = starris_in(&dir, &[&args[..], &["--beamformer", "gradient"]].concat());
    refused_as_existing(&again, Path::new("s.energy-splitting.gradient.result.json"));
    assert!(again.stdout.is_empty(), "the run went ahead");
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let forced = starris_in(&dir, &[&args[..], &["--beamformer", "gradient", "--force"]].concat());
    assert!(forced.status.success(), "{}", text(&forced.stderr));
}

#[test]
fn sweep_summaries_are_not_replaced_without_force() {
    let dir = folder("safe_sweep");
    std::fs::write(dir.join("small.toml"), Scenario::small().to_toml()).unwrap();
    let sweep = dir.join("sweep.toml");
    let spec = "scenario_file = \"small.toml\"\nschemes = [\"no-surface\"]\nseeds = [1]\n\
                [settings]\nthreads = 1\n";
    std::fs::write(&sweep, spec).unwrap();
    let summary = dir.join("summary.json");
    let (sweep_str, summary_str) = (sweep.to_string_lossy(), summary.to_string_lossy());
    let out = dir.join("runs");
    let out_str = out.to_string_lossy();
    let args = ["sweep", &sweep_str, "--out", &out_str, "--quiet", "--summary", &summary_str];
    let first = starris(&args);
    assert!(first.status.success(), "{}", text(&first.stderr));
    refused_as_existing(&starris(&args), &summary);
    // The sweep folder itself resumes as before; only the summary file needed --force.
    let forced = starris(&[&args[..], &["--force"]].concat());
    assert!(forced.status.success(), "{}", text(&forced.stderr));
}

#[test]
fn negative_numbers_reach_the_range_check_and_defaults_print_once() {
    let dir = folder("negative_numbers");
    std::fs::write(dir.join("s.toml"), Scenario::small().to_toml()).unwrap();
    let run = starris_in(&dir, &["run", "s.toml", "--quiet", "--tolerance", "-1"]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = text(&run.stderr);
    assert!(stderr.contains("relative_tolerance = -1 is out of range"), "{stderr}");
    assert!(!stderr.contains("tip:"), "{stderr}");
    let sdp = starris(&["sdp", "missing.dat-s", "--tolerance", "-1"]);
    assert!(!text(&sdp.stderr).contains("tip:"), "{}", text(&sdp.stderr));

    let help = text(&starris(&["beamform", "--help"]).stdout);
    let threads = help.split("--threads").nth(1).unwrap_or_default();
    let threads = threads.split("\n  -").next().unwrap_or_default();
    assert_eq!(threads.matches("default").count(), 1, "{threads}");
    let help = text(&starris(&["sdp", "--help"]).stdout);
    assert!(help.contains("[default: 1e-8]") && !help.contains("0.00000001"), "{help}");
}
