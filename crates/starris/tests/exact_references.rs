//! Tiny exact references (MODEL.md §9): two users, one per side, M = 2 and two slots on the
//! straight line, every objective solved by exhaustive search and reached by the beamforming
//! and power blocks (the `straight-line` scheme) with SROCR and with `gradient`.
//!
//! The search is over the amplitudes and the power split; the phases and the spread of β over
//! the elements need no grid. With one user per side each side's phases reach only that user,
//! and its gain |h + Σ_m c_m √β_m e^{jθ_m}| takes every value between | |h| − |c| Σ_m √β_m |
//! (0 if that sum exceeds |h|) and |h| + |c| Σ_m √β_m, where |c_m| = |c| for every element (the
//! steering vectors have unit modulus). For a given Σ_m √β_m of the reflection user, the
//! transmission user's Σ_m √(1 − β_m) is largest with every β_m equal (√(1 − a²) is concave), so
//! one β serves every element. In a fixed decoding order every rate grows with its own gain, so
//! per β only two gain pairs matter: both at their largest in the order they give; and, when the
//! stronger user's gain can come down to the weaker one's largest, both at that value with the
//! weaker user decoded last (the order reversed, which the gain order 7h allows at equality).
//! For given gains, the user decoded last gets p_s ≤ P/2 (7i) and the other one P − p_s (its rate
//! grows with its power): so for every reflection rate x the transmission rate is a closed form.
//! Per slot, the best transmission rate at each x of a grid is the largest of these closed forms
//! over a grid of β, uniform in the angle of √β = cos φ; the two slots' grids are then combined
//! exhaustively. Every grid point is reached by a feasible point, so the true optimum is at
//! least the grid's, and above it by at most the grid's resolution, measured by halving it.

use starris::{
    BeamformingMethod, JointSettings, ObjectiveKind, ObjectiveSpec, Scenario, Scheme,
    ValidScenario, evaluate,
};
use starris_channel::{ChannelModel, SlotChannel, SurfaceKind, geometry::straight_line_m};

/// R1 (reflection) and T1 (transmission), M = 2, N = 2 over 100 m.
fn tiny(objective: ObjectiveSpec) -> ValidScenario {
    let mut s = Scenario::small();
    s.users = vec![s.users[0].clone(), s.users[2].clone()];
    s.surface.elements = 2;
    s.uav.slots = 2;
    s.uav.max_step_m = 60.0;
    s.objective = objective;
    s.validate().unwrap()
}

/// The best transmission rate at each reflection rate `x_j` (−∞ where none is reached), over
/// `grid` + 1 values of β.
fn frontier(channel: &SlotChannel, p: f64, grid: usize, x: &[f64]) -> Vec<f64> {
    let (r, t) = (0, 1);
    let elements = channel.cascade[r].len() as f64;
    // The least and largest |g_k| when every element gives the user's side `amplitude` = √β.
    let range = |k: usize, amplitude: f64| {
        let cascade = channel.cascade[k][0].norm() * elements * amplitude;
        let direct = channel.direct[k].norm();
        ((direct - cascade).max(0.0), direct + cascade)
    };
    let mut best = vec![f64::NEG_INFINITY; x.len()];
    for i in 0..=grid {
        let phi = std::f64::consts::FRAC_PI_2 * i as f64 / grid as f64;
        let (low_r, high_r) = range(r, phi.cos());
        let (low_t, high_t) = range(t, phi.sin());
        // (largest |g_r|, largest |g_t|, whether r is decoded last)
        let mut pairs = vec![(high_r, high_t, high_r >= high_t)];
        if high_r >= high_t && low_r <= high_t {
            pairs.push((high_t, high_t, false));
        }
        if high_t > high_r && low_t <= high_r {
            pairs.push((high_r, high_r, true));
        }
        for (a_r, a_t, r_last) in pairs {
            let (g_r, g_t) = (a_r * a_r, a_t * a_t);
            for (j, &x) in x.iter().enumerate() {
                // The power of the user decoded last that gives r the rate x, and t's rate.
                let (last_w, rate_t) = if r_last {
                    let w = (x.exp2() - 1.0) / g_r;
                    (w, ((p * g_t + 1.0) / (w * g_t + 1.0)).log2())
                } else {
                    let w = ((p * g_r + 1.0) / x.exp2() - 1.0) / g_r;
                    (w, (w * g_t).ln_1p() / std::f64::consts::LN_2)
                };
                if (0.0..=0.5 * p).contains(&last_w) {
                    best[j] = best[j].max(rate_t);
                }
            }
        }
    }
    best
}

/// The frontiers of both slots on a grid of `points` reflection rates, β on `points` values.
fn frontiers(s: &ValidScenario, points: usize) -> (Vec<f64>, [Vec<f64>; 2]) {
    let model = ChannelModel::for_scenario(s, SurfaceKind::EnergySplitting).unwrap();
    let line = straight_line_m(s);
    let channels = [0, 1].map(|n| model.slot(n, line[n]).unwrap());
    // Up to the reflection user's rate with the whole budget and every element, in any slot.
    let top = channels
        .iter()
        .map(|c| {
            let a = c.direct[0].norm() + c.cascade[0][0].norm() * c.cascade[0].len() as f64;
            (s.max_power_w() * a * a).ln_1p() / std::f64::consts::LN_2
        })
        .fold(0.0, f64::max);
    let x: Vec<f64> = (0..=points).map(|j| top * j as f64 / points as f64).collect();
    let fronts = channels.map(|c| frontier(&c, s.max_power_w(), points, &x));
    (x, fronts)
}

/// max–min's grid optimum: the two totals made equal. The frontiers are taken as piecewise
/// linear between their grid points (below a concave frontier, above another by the grid's
/// curvature only); for each x1 of the grid, x2 solves x1 + x2 = f1(x1) + f2(x2) by bisection
/// (the difference grows with x2), so that no grid step stands between the two totals.
fn max_min_optimum((x, fronts): &(Vec<f64>, [Vec<f64>; 2])) -> f64 {
    let reached: Vec<usize> = (0..x.len()).filter(|&j| fronts[1][j].is_finite()).collect();
    let (first, last) = (reached[0], reached[reached.len() - 1]);
    let f2 = |v: f64| {
        let step = x[1] - x[0];
        let j = (((v - x[0]) / step) as usize).clamp(first, last.saturating_sub(1).max(first));
        let w = ((v - x[j]) / step).clamp(0.0, 1.0);
        fronts[1][j] * (1.0 - w) + fronts[1][(j + 1).min(last)] * w
    };
    let mut best = f64::NEG_INFINITY;
    for (&x1, &t1) in x.iter().zip(&fronts[0]).filter(|(_, t)| t.is_finite()) {
        let (mut low, mut high) = (x[first], x[last]);
        for _ in 0..60 {
            let mid = 0.5 * (low + high);
            if x1 + mid < t1 + f2(mid) { low = mid } else { high = mid }
        }
        best = best.max((x1 + low).min(t1 + f2(low)) / 2.0);
    }
    best
}

/// The grid optimum of `value(total_r, total_t)` over the two slots.
fn grid_optimum((x, fronts): &(Vec<f64>, [Vec<f64>; 2]), value: impl Fn(f64, f64) -> f64) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for (x1, t1) in x.iter().zip(&fronts[0]).filter(|(_, t)| t.is_finite()) {
        for (x2, t2) in x.iter().zip(&fronts[1]).filter(|(_, t)| t.is_finite()) {
            best = best.max(value(x1 + x2, t1 + t2));
        }
    }
    best
}

/// An objective and its value at the two users' flight totals.
type Reference = (ObjectiveSpec, fn(f64, f64) -> f64);

#[test]
fn the_blocks_reach_the_grid_optimum_of_every_objective() {
    let objectives: [Reference; 4] = [
        (ObjectiveSpec::default(), |r, t| r + t),
        (
            ObjectiveSpec {
                kind: ObjectiveKind::WeightedSumRate,
                weights: Some(vec![1.0, 3.0]),
                guarantee: None,
            },
            |r, t| r + 3.0 * t,
        ),
        (
            ObjectiveSpec { kind: ObjectiveKind::ProportionalFairness, ..ObjectiveSpec::default() },
            |r, t| (r / 2.0).ln() + (t / 2.0).ln(),
        ),
        (ObjectiveSpec { kind: ObjectiveKind::MaxMin, ..ObjectiveSpec::default() }, |r, t| {
            r.min(t) / 2.0
        }),
    ];
    // The frontiers do not depend on the objective.
    let (coarse_grid, fine_grid) = (
        frontiers(&tiny(ObjectiveSpec::default()), 400),
        frontiers(&tiny(ObjectiveSpec::default()), 800),
    );
    for (spec, value) in objectives {
        let s = tiny(spec);
        let optimum = |grid: &(Vec<f64>, [Vec<f64>; 2])| match s.objective().kind() {
            ObjectiveKind::MaxMin => max_min_optimum(grid),
            _ => grid_optimum(grid, value),
        };
        let (coarse, fine) = (optimum(&coarse_grid), optimum(&fine_grid));
        let resolution = (fine - coarse).abs();
        for method in [BeamformingMethod::Srocr, BeamformingMethod::Gradient] {
            // The blocks alternate until an outer iteration gains less than 1e-8 (the default
            // 1e-3 stops them earlier than the grid's resolution).
            let optimiser = JointSettings::default()
                .with(|j| {
                    j.beamforming.method = method;
                    j.relative_tolerance = 1e-8;
                    j.max_outer_iterations = 200;
                })
                .validate()
                .unwrap();
            let result = optimiser.run(&s, Scheme::StraightLine).unwrap();
            assert!(evaluate(&s, &result).unwrap().passed, "{method}");
            let rates = result.rates_bps_hz();
            let reached = s.objective().value(&rates);
            let line = format!(
                "{} {method}: blocks {reached:.6} ({} outer iterations, {}), grid {fine:.6} \
                 (coarser grid {coarse:.6})",
                s.objective().kind(),
                result.outer_iterations,
                result.status
            );
            // Within the grid's resolution (and 1e-4 relative) of the grid optimum, from both
            // sides: below it by more is a block that stopped short; above it by more, a wrong
            // reference.
            let tolerance = 2.0 * resolution + 1e-4 * fine.abs();
            assert!((reached - fine).abs() <= tolerance, "{line}; tolerance {tolerance:.2e}");
        }
    }
}
