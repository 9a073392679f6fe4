//! Prints the iteration trace of one SDPA file (a debugging aid for developers).
#![allow(clippy::print_stdout)]
fn main() {
    let path = std::env::args().nth(1).expect("usage: trace FILE");
    let problem = starris_sdp::sdpa::read(&std::fs::read_to_string(path).unwrap()).unwrap();
    let fraction: f64 = std::env::var("FRACTION").map_or(0.95, |v| v.parse().unwrap());
    let solution = starris_sdp::Settings { step_fraction: fraction, ..Default::default() }
        .validate()
        .unwrap()
        .solve(&problem);
    for it in &solution.trace {
        println!(
            "{:3} p {:+.8e} d {:+.8e} gap {:.1e} pinf {:.1e} dinf {:.1e} mu {:.1e} sigma {:.2} ap {:.3} ad {:.3}",
            it.iteration,
            it.primal_objective,
            it.dual_objective,
            it.accuracy.relative_gap,
            it.accuracy.primal_infeasibility,
            it.accuracy.dual_infeasibility,
            it.mu,
            it.sigma,
            it.step_primal,
            it.step_dual
        );
    }
    println!("{:?} {:?}", solution.status, solution.solve_time);
}
