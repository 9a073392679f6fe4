//! `starris check`: the summary a researcher reads before a long run.

use serde::Serialize;
use starris::BeamformingMethod;
use starris_channel::{
    Fading, GuaranteeScope, ObjectiveKind, Side, ValidScenario, coherent_cascade_snr_db,
    mean_direct_snr_db, rate_upper_bound_bps_hz,
};

/// SROCR's time per slot at M = 40 on one core (s) and its growth exponent in M: the least-squares
/// fit of `cargo xtask beamformers` over M = 16…256 (results/beamformers/scaling.csv).
const SROCR_SLOT_AT_40_S: f64 = 0.0741;
const SROCR_EXPONENT: f64 = 2.51;
/// Beamforming passes of a typical run (outer iterations; the whole runs of that report).
const PASSES: f64 = 3.0;
/// A run estimated longer than this gets a warning.
const WARN_AFTER_S: f64 = 3600.0;
/// When every link's SNR at full power is below this, `check` warns (about 0.14 bit/s/Hz).
const WEAK_LINKS_DB: f64 = -10.0;

/// The estimated time of one run's beamforming with SROCR on one core, in seconds.
fn srocr_run_estimate_s(slots: usize, elements: usize) -> f64 {
    PASSES * slots as f64 * SROCR_SLOT_AT_40_S * (elements as f64 / 40.0).powf(SROCR_EXPONENT)
}

/// Counts, flight feasibility and link budgets of one scenario.
#[derive(Debug, Serialize)]
pub(crate) struct Summary {
    slots: usize,
    elements: usize,
    users_reflection: usize,
    users_transmission: usize,
    straight_line_step_m: f64,
    max_step_m: f64,
    /// The three UAV positions of the budget table: start, middle and end of the straight line.
    positions_m: [[f64; 2]; 3],
    /// The direct links: "no extra loss", "extra loss L dB" or "absent".
    direct_links: String,
    /// `slot` or `flight`.
    coherence: &'static str,
    users: Vec<UserBudget>,
    /// The beamformer the estimate is for.
    beamformer: BeamformingMethod,
    /// SROCR's estimated beamforming time of one run on one core (s), whichever beamformer is
    /// chosen.
    srocr_run_estimate_s: f64,
    /// What is maximised (MODEL.md §9).
    objective: ObjectiveKind,
    /// w_k, when weighted.
    weights: Option<Vec<f64>>,
    /// r_k per user and over what, when guaranteed.
    guarantee: Option<(Vec<f64>, GuaranteeScope)>,
    /// Per user: the upper bound of its flight-average rate (with the surface, without it).
    rate_bounds_bps_hz: Vec<[f64; 2]>,
    /// What the user should know before a run.
    warnings: Vec<String>,
}

/// Per-user SNRs at full power with the UAV at the start, middle and end of the straight line.
#[derive(Debug, Serialize)]
struct UserBudget {
    name: String,
    side: Side,
    /// None when the scenario has no direct links.
    direct_snr_db: [Option<f64>; 3],
    cascade_snr_db: [f64; 3],
}

/// A warning when every link, direct or through all elements aligned, at every position of the
/// budget table, is more than 10 dB below the noise at full power.
fn weak_links_warning(users: &[UserBudget]) -> Option<String> {
    let mut best: Option<(f64, &str, &str)> = None;
    for u in users {
        let links = u.direct_snr_db.iter().flatten().map(|&v| (v, "direct"));
        for (snr, link) in links.chain(u.cascade_snr_db.iter().map(|&v| (v, "cascade"))) {
            if best.is_none_or(|(b, ..)| snr > b) {
                best = Some((snr, link, &u.name));
            }
        }
    }
    let (snr, link, name) = best?;
    (snr < WEAK_LINKS_DB).then(|| {
        format!(
            "every link is more than {} dB below the noise at full power (the best, {name}'s \
             {link} link, has an SNR of {snr:.1} dB): every rate will be near 0; check \
             propagation.reference_gain_db, propagation.noise_dbm and uav.max_power_dbm",
            -WEAK_LINKS_DB
        )
    })
}

/// One user's rate bounds (MODEL.md §9): [with the surface, without it].
struct RateBound {
    /// The flight average of the per-slot bounds.
    flight: [f64; 2],
    /// The least per-slot bound.
    least_slot: [f64; 2],
}

fn rate_bounds(s: &ValidScenario) -> Vec<RateBound> {
    let fading = Fading::for_scenario(s);
    (0..s.users())
        .map(|k| {
            let per_slot = |elements: usize| -> Vec<f64> {
                (0..s.slots())
                    .map(|n| rate_upper_bound_bps_hz(s, &fading, k, n, elements))
                    .collect()
            };
            let (with, without) = (per_slot(s.elements()), per_slot(0));
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let least = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
            RateBound {
                flight: [mean(&with), mean(&without)],
                least_slot: [least(&with), least(&without)],
            }
        })
        .collect()
}

/// A warning for every guarantee above its user's bound, with the surface (no scheme can meet
/// it) or without it (no-surface cannot).
fn guarantee_warnings(s: &ValidScenario, bounds: &[RateBound]) -> Vec<String> {
    let Some(g) = s.objective().guarantee() else { return Vec::new() };
    let mut warnings = Vec::new();
    for (k, (&r, bound)) in g.rates_bps_hz.iter().zip(bounds).enumerate() {
        let (limits, what) = match g.scope {
            GuaranteeScope::Flight => (bound.flight, "flight-average rate"),
            GuaranteeScope::Slot => (bound.least_slot, "rate in its worst slot"),
        };
        let name = &s.scenario().users[k].name;
        if r > limits[0] {
            warnings.push(format!(
                "guarantee of {name} ({r} bit/s/Hz) is above what any point can give it: its \
                 {what} is at most {:.4} bit/s/Hz (MODEL.md §9); every run will end with \
                 guarantees unmet",
                limits[0]
            ));
        } else if r > limits[1] {
            warnings.push(format!(
                "guarantee of {name} ({r} bit/s/Hz) is above what the direct link alone can give \
                 it ({what} at most {:.4} bit/s/Hz): the no-surface scheme cannot meet it",
                limits[1]
            ));
        }
    }
    warnings
}

impl Summary {
    pub(crate) fn of(s: &ValidScenario, beamformer: BeamformingMethod) -> Summary {
        let (start, end) = (s.start_m(), s.end_m());
        let middle = [(start[0] + end[0]) / 2.0, (start[1] + end[1]) / 2.0];
        let positions_m = [start, middle, end];
        let users: Vec<UserBudget> = s
            .scenario()
            .users
            .iter()
            .enumerate()
            .map(|(k, user)| UserBudget {
                name: user.name.clone(),
                side: user.side,
                direct_snr_db: positions_m
                    .map(|q| Some(mean_direct_snr_db(s, q, k)).filter(|v| v.is_finite())),
                cascade_snr_db: positions_m.map(|q| coherent_cascade_snr_db(s, q, k, s.elements())),
            })
            .collect();
        let on = |side| s.scenario().users.iter().filter(|u| u.side == side).count();
        let estimate_s = srocr_run_estimate_s(s.slots(), s.elements());
        let mut warnings = Vec::new();
        if beamformer == BeamformingMethod::Srocr && estimate_s > WARN_AFTER_S {
            warnings.push(format!(
                "beamformer srocr at M = {}: one run is estimated at {:.1} h of beamforming on one \
                 core ({PASSES} passes x {} slots x {:.0} s per slot, from the scaling in \
                 results/beamformers/REPORT.md); --beamformer gradient takes seconds",
                s.elements(),
                estimate_s / 3600.0,
                s.slots(),
                estimate_s / (PASSES * s.slots() as f64)
            ));
        }
        warnings.extend(weak_links_warning(&users));
        let bounds = rate_bounds(s);
        warnings.extend(guarantee_warnings(s, &bounds));
        let objective = s.objective();
        Summary {
            objective: objective.kind(),
            weights: (objective.kind() == ObjectiveKind::WeightedSumRate)
                .then(|| objective.weights().to_vec()),
            guarantee: objective.guarantee().map(|g| (g.rates_bps_hz.clone(), g.scope)),
            rate_bounds_bps_hz: bounds.iter().map(|b| [b.flight[0], b.flight[1]]).collect(),
            slots: s.slots(),
            elements: s.elements(),
            users_reflection: on(Side::Reflection),
            users_transmission: on(Side::Transmission),
            straight_line_step_m: s.straight_line_step_m(),
            max_step_m: s.max_step_m(),
            positions_m,
            direct_links: {
                let p = &s.scenario().propagation;
                match (p.direct_link, p.direct_link_loss_db) {
                    (false, _) => "absent".to_owned(),
                    (true, 0.0) => "no extra loss".to_owned(),
                    (true, loss) => format!("extra loss {loss} dB"),
                }
            },
            coherence: match s.coherence() {
                starris_channel::Coherence::Slot => "slot",
                starris_channel::Coherence::Flight => "flight",
            },
            users,
            beamformer,
            srocr_run_estimate_s: estimate_s,
            warnings,
        }
    }

    pub(crate) fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut t = String::new();
        let _ = writeln!(t, "scenario is valid");
        let _ = writeln!(
            t,
            "slots N = {}, elements M = {}, users K = {} ({} reflection, {} transmission)",
            self.slots,
            self.elements,
            self.users.len(),
            self.users_reflection,
            self.users_transmission
        );
        let _ = writeln!(
            t,
            "straight line: {:.2} m per slot against max_step_m = {:.2} m ({:.0}% of the limit)",
            self.straight_line_step_m,
            self.max_step_m,
            100.0 * self.straight_line_step_m / self.max_step_m
        );
        let [a, b, c] = self.positions_m;
        let _ = writeln!(
            t,
            "mean SNR at P_max in dB, UAV at start ({}, {}), middle ({}, {}), end ({}, {}) m:",
            a[0], a[1], b[0], b[1], c[0], c[1]
        );
        let _ = writeln!(
            t,
            "  direct: Rayleigh link ({}; fading coherence: {}); cascade: all {} elements \
             aligned, beta = 1",
            self.direct_links, self.coherence, self.elements
        );
        let _ = writeln!(
            t,
            "  {:<8} {:<13} {:>8} {:>8} {:>8}   {:>8} {:>8} {:>8}",
            "user", "side", "dir@s", "dir@m", "dir@e", "cas@s", "cas@m", "cas@e"
        );
        for u in &self.users {
            let shown = |v: Option<f64>| v.map_or("none".to_owned(), |v| format!("{v:.2}"));
            let [d0, d1, d2] = u.direct_snr_db.map(shown);
            let [c0, c1, c2] = u.cascade_snr_db;
            let _ = writeln!(
                t,
                "  {:<8} {:<13} {d0:>8} {d1:>8} {d2:>8}   {c0:>8.2} {c1:>8.2} {c2:>8.2}",
                u.name,
                u.side.to_string()
            );
        }
        let _ = write!(t, "objective: {} ({})", self.objective, self.objective.unit());
        if let Some(weights) = &self.weights {
            let _ = write!(t, ", weights {weights:?}");
        }
        let _ = writeln!(t);
        if let Some((rates, scope)) = &self.guarantee {
            let over = match scope {
                GuaranteeScope::Flight => "flight average",
                GuaranteeScope::Slot => "every slot",
            };
            let _ = writeln!(t, "guaranteed rates ({over}), bit/s/Hz: {rates:?}");
        }
        let _ = writeln!(
            t,
            "upper bound of each user's flight-average rate, bit/s/Hz (with the surface / without): {}",
            self.users
                .iter()
                .zip(&self.rate_bounds_bps_hz)
                .map(|(u, [with, without])| format!("{} {with:.3} / {without:.3}", u.name))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for warning in &self.warnings {
            let _ = writeln!(t, "warning: {warning}");
        }
        t
    }
}
