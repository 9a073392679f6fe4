//! Solves one P3-shaped instance repeatedly (a profiling aid for developers).
#![allow(clippy::print_stdout)]
#[path = "../tests/common/mod.rs"]
mod common;
fn main() {
    let elements: usize = std::env::args().nth(1).map_or(40, |a| a.parse().unwrap());
    let repeats: usize = std::env::args().nth(2).map_or(20, |a| a.parse().unwrap());
    let instance = common::p3::p3_instance(elements, 5, 2, 0.5, elements as u64);
    // FRACTION=γ for a fixed step fraction (the default is the adaptive one).
    let fraction: Option<f64> = std::env::var("FRACTION").ok().map(|v| v.parse().unwrap());
    let solver =
        starris_sdp::Settings::default().with(|d| d.step_fraction = fraction).validate().unwrap();
    let started = std::time::Instant::now();
    let mut last = None;
    for _ in 0..repeats {
        last = Some(solver.solve(&instance.problem));
    }
    let s = last.unwrap();
    println!(
        "{:?} iterations {} mean {:?}",
        s.status,
        s.iterations,
        started.elapsed() / repeats as u32
    );
    if std::env::var_os("TRACE").is_some() {
        for it in &s.trace {
            println!(
                "{:3} p {:+.8e} d {:+.8e} gap {:.1e} pinf {:.1e} dinf {:.1e} mu {:.1e} sigma {:.2} step {:.3}",
                it.iteration,
                it.primal_objective,
                it.dual_objective,
                it.accuracy.relative_gap,
                it.accuracy.primal_infeasibility,
                it.accuracy.dual_infeasibility,
                it.mu,
                it.sigma,
                it.step_primal
            );
        }
    }
}
