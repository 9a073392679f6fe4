//! Developer aid: Algorithm 2 on the default scenario with β = 1/2, θ = 0 and equal powers held,
//! printing the objective against the straight line and the trace (the numbers of the notes).
#![allow(clippy::print_stdout)]

#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let (s, model, line, decisions) = common::held_decisions(starris_channel::Scenario::paper());
    let started = std::time::Instant::now();
    let result = starris_trajectory::TrajectorySettings::default()
        .validate()
        .and_then(|o| common::propose(&o, &model, &line, &decisions))
        .expect("the default scenario is valid");
    let elapsed = started.elapsed();
    for step in &result.report.trace {
        println!(
            "r = {:8.4} m  surrogate {:10.4}  exact {:10.4}  resorted {:2}  {:?}",
            step.trust_radius_m,
            step.surrogate_bps_hz,
            step.exact_bps_hz,
            step.resorted_slots,
            step.outcome
        );
    }
    let n = s.slots() as f64;
    println!(
        "straight line {:.4} bit/s/Hz ({:.4} per slot), optimised {:.4} ({:.4} per slot): +{:.2}%",
        result.report.initial_objective_bps_hz,
        result.report.initial_objective_bps_hz / n,
        result.report.objective_bps_hz,
        result.report.objective_bps_hz / n,
        100.0 * (result.report.objective_bps_hz / result.report.initial_objective_bps_hz - 1.0)
    );
    let violation = starris_trajectory::trajectory_violation(&s, &result.trajectory_m);
    println!(
        "status {:?}, {} P6 solves, {:.1} ms, largest violation {:.2e} m",
        result.report.termination,
        result.report.trace.len(),
        elapsed.as_secs_f64() * 1e3,
        violation.largest_m()
    );
}
