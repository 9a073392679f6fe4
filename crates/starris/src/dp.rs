//! A grid dynamic programme over the UAV's trajectory (MODEL.md §6, "Starts"): points on a square
//! grid through the start, moves of at most D between slots, each slot's point scored by the
//! initial coefficients' (weighted) sum rate there, and the sum over the slots maximised exactly.

use starris_channel::{ChannelModel, DecodingOrder, ObjectiveKind, distance, sic_rates_bps_hz};

use crate::coefficients::{PhaseSource, slot_coefficients};
use crate::error::StarrisError;

/// The grid of [`dp_trajectory`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DpGrid {
    /// The spacing of the square grid, in metres.
    pub spacing_m: f64,
    /// How far the grid's box reaches beyond the start, the end, the surface and the users, in
    /// metres.
    pub margin_m: f64,
}

impl Default for DpGrid {
    /// 5 m spacing, 25 m margin (MODEL.md §6).
    fn default() -> DpGrid {
        DpGrid { spacing_m: 5.0, margin_m: 25.0 }
    }
}

/// The programme's trajectory and the score it maximised.
#[derive(Debug, Clone, PartialEq)]
pub struct DpTrajectory {
    /// q_1 … q_{N+1}, metres: the scenario's start and end with grid points between.
    pub trajectory_m: Vec<[f64; 2]>,
    /// Σ_n score_n(q_n): the (weighted) sum rate of the initial point along the trajectory,
    /// bit/s/Hz over the flight.
    pub score_bps_hz: f64,
}

/// The grid's points, in metres, and the moves (in grid steps) of at most D.
struct Lattice {
    points_m: Vec<[f64; 2]>,
    /// Each point's column and row.
    cells: Vec<(i64, i64)>,
    /// The point at column i, row j is `index[i * rows + j]`.
    index: Vec<Option<usize>>,
    columns: i64,
    rows: i64,
    moves: Vec<(i64, i64)>,
}

impl Lattice {
    fn new(model: &ChannelModel, grid: DpGrid) -> Lattice {
        let s = model.scenario();
        let start = s.start_m();
        let mut anchors = vec![start, s.end_m(), s.surface_position_m()];
        anchors.extend((0..s.users()).map(|k| s.user_position_m(k)));
        let low = |axis: usize| anchors.iter().map(|p| p[axis]).fold(f64::MAX, f64::min);
        let high = |axis: usize| anchors.iter().map(|p| p[axis]).fold(f64::MIN, f64::max);
        let mut x_low = low(0) - grid.margin_m;
        if s.stay_on_reflection_side() {
            x_low = x_low.max(s.surface_position_m()[0]);
        }
        let g = grid.spacing_m;
        // Grid steps from the start to the box's edges (the start is a grid point).
        let i0 = ((x_low - start[0]) / g).ceil() as i64;
        let i1 = ((high(0) + grid.margin_m - start[0]) / g).floor() as i64;
        let j0 = ((low(1) - grid.margin_m - start[1]) / g).ceil() as i64;
        let j1 = ((high(1) + grid.margin_m - start[1]) / g).floor() as i64;
        let (columns, rows) = (i1 - i0 + 1, j1 - j0 + 1);
        let (mut points_m, mut cells) = (Vec::new(), Vec::new());
        let mut index = vec![None; (columns * rows) as usize];
        for i in 0..columns {
            for j in 0..rows {
                let p = [start[0] + (i + i0) as f64 * g, start[1] + (j + j0) as f64 * g];
                if !s.stay_on_reflection_side() || p[0] >= s.surface_position_m()[0] {
                    index[(i * rows + j) as usize] = Some(points_m.len());
                    points_m.push(p);
                    cells.push((i, j));
                }
            }
        }
        let reach = (s.max_step_m() / g).floor() as i64;
        let d2 = s.max_step_m() * s.max_step_m();
        let moves = (-reach..=reach)
            .flat_map(|di| (-reach..=reach).map(move |dj| (di, dj)))
            .filter(|&(di, dj)| ((di * di + dj * dj) as f64) * g * g <= d2)
            .collect();
        Lattice { points_m, cells, index, columns, rows, moves }
    }

    /// The points one move from point `p` (by index).
    fn neighbours(&self, p: usize) -> impl Iterator<Item = usize> + '_ {
        let (i, j) = self.cells[p];
        self.moves.iter().filter_map(move |&(di, dj)| {
            let (a, b) = (i + di, j + dj);
            let inside = (0..self.columns).contains(&a) && (0..self.rows).contains(&b);
            if inside { self.index[(a * self.rows + b) as usize] } else { None }
        })
    }
}

/// The (weighted) sum rate of slot `n` at `uav_m` with the initial coefficients (plain
/// amplitudes, phases aligned to each side's strongest user), the equal split and the order by
/// gain: what [`crate::JointOptimiser`]'s initial point would have there.
fn score(
    model: &ChannelModel,
    n: usize,
    uav_m: [f64; 2],
    weights: &[f64],
) -> Result<f64, StarrisError> {
    let s = model.scenario();
    let channel = model.slot(n, uav_m)?;
    let coefficients =
        slot_coefficients(model.kind(), model.elements_per_side(), &channel, PhaseSource::Aligned);
    let gains = channel.gains(&coefficients)?;
    let order = DecodingOrder::by_gain(&gains);
    let powers_w = vec![s.max_power_w() / s.users() as f64; s.users()];
    let rates = sic_rates_bps_hz(&gains, &powers_w, &order, model.noise_power())?;
    Ok(rates.iter().zip(weights).map(|(r, w)| r * w).sum())
}

/// The trajectory maximising Σ_n score_n(q_n) over grid points q_2 … q_N with ‖q_{n+1} − q_n‖
/// ≤ D, q_1 and q_{N+1} the scenario's start and end (and x ≥ x_R while the side constraint is
/// on). The score is the sum rate of the initial point, weighted by the objective's weights for
/// `weighted-sum-rate`; for the objectives that do not separate over the slots (proportional
/// fairness, max–min) it is the sum rate. Exact over the grid. An error when no grid path
/// joins the start to the end (a spacing too coarse for D).
pub fn dp_trajectory(model: &ChannelModel, grid: DpGrid) -> Result<DpTrajectory, StarrisError> {
    let s = model.scenario();
    if !(grid.spacing_m.is_finite() && grid.spacing_m > 0.0) {
        return Err(invalid("spacing_m", grid.spacing_m, "must be finite and positive"));
    }
    if !(grid.margin_m.is_finite() && grid.margin_m >= 0.0) {
        return Err(invalid("margin_m", grid.margin_m, "must be finite and non-negative"));
    }
    let objective = s.objective();
    let weights = match objective.kind() {
        ObjectiveKind::WeightedSumRate => objective.weights().to_vec(),
        _ => vec![1.0; s.users()],
    };
    let lattice = Lattice::new(model, grid);
    let (start, end, slots, step) = (s.start_m(), s.end_m(), s.slots(), s.max_step_m());
    let start_index = lattice
        .points_m
        .iter()
        .position(|p| *p == start)
        .ok_or_else(|| invalid("spacing_m", grid.spacing_m, "leaves the start off the grid"))?;
    // best[p], and per slot the predecessor of every point on its best path.
    let mut best = vec![f64::NEG_INFINITY; lattice.points_m.len()];
    best[start_index] = score(model, 0, start, &weights)?;
    let mut back: Vec<Vec<u32>> = Vec::with_capacity(slots);
    for n in 1..slots {
        // Points reachable from the start in n moves that can still reach the end in N − n.
        let scores: Vec<Option<f64>> = lattice
            .points_m
            .iter()
            .map(|&p| {
                let open = distance(start, p) <= n as f64 * step
                    && distance(p, end) <= (slots - n) as f64 * step;
                open.then(|| score(model, n, p, &weights)).transpose()
            })
            .collect::<Result<_, _>>()?;
        let mut next = vec![f64::NEG_INFINITY; best.len()];
        let mut from = vec![u32::MAX; best.len()];
        for (p, value) in scores.iter().enumerate() {
            let Some(value) = value else { continue };
            let prior = lattice
                .neighbours(p)
                .filter(|&q| best[q] > f64::NEG_INFINITY)
                .max_by(|&a, &b| best[a].total_cmp(&best[b]).then(b.cmp(&a)));
            if let Some(q) = prior {
                next[p] = best[q] + value;
                from[p] = q as u32;
            }
        }
        back.push(from);
        best = next;
    }
    let last = (0..best.len())
        .filter(|&p| best[p] > f64::NEG_INFINITY && distance(lattice.points_m[p], end) <= step)
        .max_by(|&a, &b| best[a].total_cmp(&best[b]).then(b.cmp(&a)))
        .ok_or_else(|| {
            invalid("spacing_m", grid.spacing_m, "leaves no grid path from the start to the end")
        })?;
    let mut path = vec![last];
    for from in back.iter().rev() {
        path.push(from[*path.last().expect("the path is never empty")] as usize);
    }
    path.reverse();
    let mut trajectory_m: Vec<[f64; 2]> = path.iter().map(|&p| lattice.points_m[p]).collect();
    trajectory_m.push(end);
    Ok(DpTrajectory { trajectory_m, score_bps_hz: best[last] })
}

fn invalid(field: &'static str, value: f64, reason: &'static str) -> StarrisError {
    StarrisError::InvalidSetting { field, value, reason }
}

#[cfg(test)]
mod tests {
    use starris_channel::{Scenario, SurfaceKind};

    use super::*;

    /// Three slots between points 30 m apart with D = 15 m, so that q_2, q_3 range over a few
    /// hundred grid points and every path can be enumerated.
    fn tiny(stay_on_reflection_side: bool) -> ChannelModel {
        let mut s = Scenario::small();
        s.uav.slots = 3;
        s.uav.start_m = [10.0, -15.0];
        s.uav.end_m = [10.0, 15.0];
        s.uav.max_step_m = 15.0;
        s.uav.stay_on_reflection_side = stay_on_reflection_side;
        let s = s.validate().unwrap();
        ChannelModel::for_scenario(&s, SurfaceKind::EnergySplitting).unwrap()
    }

    #[test]
    fn the_programme_is_the_best_of_every_grid_path() {
        for side in [true, false] {
            let model = tiny(side);
            let s = model.scenario();
            let grid = DpGrid { spacing_m: 5.0, margin_m: 10.0 };
            let found = dp_trajectory(&model, grid).unwrap();
            let lattice = Lattice::new(&model, grid);
            let w = vec![1.0; s.users()];
            let (start, end, d) = (s.start_m(), s.end_m(), s.max_step_m());
            let first = score(&model, 0, start, &w).unwrap();
            let mut best = f64::NEG_INFINITY;
            for &q2 in &lattice.points_m {
                if distance(start, q2) > d {
                    continue;
                }
                let second = score(&model, 1, q2, &w).unwrap();
                for &q3 in &lattice.points_m {
                    if distance(q2, q3) <= d && distance(q3, end) <= d {
                        best = best.max(first + second + score(&model, 2, q3, &w).unwrap());
                    }
                }
            }
            assert!(
                (found.score_bps_hz - best).abs() <= 1e-12 * best,
                "{} vs {best}",
                found.score_bps_hz
            );
            let q = &found.trajectory_m;
            assert_eq!((q.len(), q[0], q[3]), (4, start, end));
            assert!(q.windows(2).all(|p| distance(p[0], p[1]) <= d));
            let rescored: f64 = (0..3).map(|n| score(&model, n, q[n], &w).unwrap()).sum();
            assert!((rescored - found.score_bps_hz).abs() <= 1e-12 * best);
            if side {
                assert!(q.iter().all(|p| p[0] >= s.surface_position_m()[0]));
            }
        }
    }

    #[test]
    fn a_grid_without_a_path_or_spacing_is_refused_by_name() {
        let model = tiny(true);
        for (spacing_m, reason) in
            [(0.0, "positive"), (f64::NAN, "positive"), (40.0, "no grid path")]
        {
            let e = dp_trajectory(&model, DpGrid { spacing_m, margin_m: 10.0 }).unwrap_err();
            assert!(matches!(e, StarrisError::InvalidSetting { field: "spacing_m", .. }), "{e}");
            assert!(e.to_string().contains(reason), "{e}");
        }
        let e = dp_trajectory(&model, DpGrid { spacing_m: 5.0, margin_m: -1.0 }).unwrap_err();
        assert!(e.to_string().contains("margin_m"), "{e}");
    }
}
