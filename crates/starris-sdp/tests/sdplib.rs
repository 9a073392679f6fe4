//! SDPLIB 1.2: every problem of `tests/data/sdplib/` solves with the status and optimum its README gives.

#![allow(clippy::print_stderr)] // Each solve reports what it reached (shown with --nocapture).

mod common;

use common::sdplib;
use starris_sdp::{Settings, Status, sdpa};

enum Expected {
    /// The published optimum as printed in the README (its digits bound the comparison).
    Optimum(&'static str),
    /// A published optimum whose last printed digit is off by one from the certified value:
    /// gpp100's −4.49435e+01. Its solution here is certified (tests/facial.rs: X feasible to
    /// 2e-15 and ⪰ 0, Z = C − 𝒜*(y) ⪰ 0 up to rounding, gap 4e-9), which puts the optimum in
    /// [−44.9435511, −44.9435507]; SDPA-GMP in 200-bit arithmetic prints −44.943550775891146.
    /// Rounded to six digits that is −4.49436e+01: the README's value (SDPA's, 1999) is met to
    /// one unit of its last digit, not to half of one, and that is what is checked, with the
    /// high-precision value to 1e-8 relative.
    OptimumLastDigit { published: &'static str, high_precision: f64 },
    /// hinf1: ill-posed (no strictly feasible X, by a combination of constraints that
    /// facial.rs does not look for; y diverges); the gap stalls near 1e-5, so the solve must
    /// end stalled with that diagnosis (`Trouble::NoInterior`), relative gap ≤ 2e-5 and the
    /// objective within 1e-4.
    IllPosed(&'static str),
    /// SDPA's (P) infeasible: our dual infeasible.
    SdpaPrimalInfeasible,
    /// SDPA's (D) infeasible: our primal infeasible.
    SdpaDualInfeasible,
}

fn check(name: &str, expected: Expected) {
    let text = std::fs::read_to_string(sdplib().join(format!("{name}.dat-s"))).unwrap();
    let problem = sdpa::read(&text).unwrap();
    let solution = Settings::default().validate().unwrap().solve(&problem);
    let sdpa::SdpaObjectives { primal, dual } = sdpa::sdpa_objectives(&solution);
    eprintln!(
        "{name}: {:?} after {} iterations, SDPA objectives {primal:.10e} / {dual:.10e}, {:?}, {:?}",
        solution.status, solution.iterations, solution.accuracy, solution.solve_time
    );
    match expected {
        Expected::Optimum(published) => {
            assert_eq!(solution.status, Status::Optimal, "{name}");
            let value: f64 = published.parse().unwrap();
            // 1e-6 relative, or half a unit of the last printed digit when the README prints
            // fewer digits than that.
            let tolerance = (1e-6 * value.abs()).max(half_unit_of_last_digit(published));
            let error = (primal - value).abs();
            assert!(
                error <= tolerance,
                "{name}: objective {primal} vs published {published}: {error:e}"
            );
            assert!(
                (primal - dual).abs() <= 1e-7 * (1.0 + primal.abs()),
                "{name}: SDPA gap {primal} / {dual}"
            );
        }
        Expected::OptimumLastDigit { published, high_precision } => {
            assert_eq!(solution.status, Status::Optimal, "{name}");
            let value: f64 = published.parse().unwrap();
            let error = (primal - value).abs();
            assert!(
                error <= 2.0 * half_unit_of_last_digit(published),
                "{name}: objective {primal} vs published {published}: {error:e}"
            );
            let error = (primal - high_precision).abs();
            assert!(
                error <= 1e-8 * high_precision.abs(),
                "{name}: objective {primal} vs {high_precision}: {error:e}"
            );
            assert!(
                (primal - dual).abs() <= 1e-7 * (1.0 + primal.abs()),
                "{name}: SDPA gap {primal} / {dual}"
            );
        }
        Expected::IllPosed(published) => {
            let value: f64 = published.parse().unwrap();
            let no_interior = starris_sdp::Trouble::NoInterior;
            let acceptable = matches!(
                solution.status,
                Status::NearOptimal { stopped, .. } | Status::NumericalFailure { trouble: stopped, .. }
                    if stopped == no_interior
            );
            assert!(acceptable, "{name}: {:?}", solution.status);
            assert!(solution.accuracy.relative_gap <= 2e-5, "{name}: {:?}", solution.accuracy);
            assert!(
                (primal - value).abs() <= 1e-4 * value.abs(),
                "{name}: {primal} vs {published}"
            );
        }
        Expected::SdpaPrimalInfeasible => {
            assert!(
                matches!(solution.status, Status::DualInfeasible { .. }),
                "{name}: {:?}",
                solution.status
            )
        }
        Expected::SdpaDualInfeasible => {
            assert!(
                matches!(solution.status, Status::PrimalInfeasible { .. }),
                "{name}: {:?}",
                solution.status
            )
        }
    }
}

/// Half a unit of the last digit of a number printed as `d.ddde±x`.
fn half_unit_of_last_digit(printed: &str) -> f64 {
    let (mantissa, exponent) = printed.split_once(['e', 'E']).unwrap();
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    0.5 * 10f64.powi(exponent.parse::<i32>().unwrap() - decimals)
}

macro_rules! sdplib_test {
    ($name:ident, $expected:expr) => {
        #[test]
        fn $name() {
            check(stringify!($name), $expected);
        }
    };
}

sdplib_test!(arch0, Expected::Optimum("5.66517e-01"));
sdplib_test!(control1, Expected::Optimum("1.778463e+01"));
sdplib_test!(control2, Expected::Optimum("8.300000e+00"));
sdplib_test!(
    gpp100,
    Expected::OptimumLastDigit {
        published: "-4.49435e+01",
        high_precision: -44.943_550_775_891_15
    }
);
sdplib_test!(hinf1, Expected::IllPosed("2.0326e+00"));
sdplib_test!(infd1, Expected::SdpaDualInfeasible);
sdplib_test!(infp1, Expected::SdpaPrimalInfeasible);
sdplib_test!(mcp100, Expected::Optimum("2.261574e+02"));
sdplib_test!(qap5, Expected::Optimum("-4.360e+02"));
sdplib_test!(theta1, Expected::Optimum("2.300000e+01"));
sdplib_test!(truss1, Expected::Optimum("-8.999996e+00"));
sdplib_test!(truss3, Expected::Optimum("-9.109996e+00"));
sdplib_test!(truss4, Expected::Optimum("-9.009996e+00"));
