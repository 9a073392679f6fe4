//! `starris check`: the summary a researcher reads before a long run.

use serde::Serialize;
use starris::BeamformingMethod;
use starris_channel::{Side, ValidScenario, coherent_cascade_snr_db, mean_direct_snr_db};

/// SROCR's time per slot at M = 40 on one core (s) and its growth exponent in M: the least-squares
/// fit of `cargo xtask beamformers` over M = 16…256 (results/beamformers/scaling.csv).
const SROCR_SLOT_AT_40_S: f64 = 0.0741;
const SROCR_EXPONENT: f64 = 2.51;
/// Beamforming passes of a typical run (outer iterations; the whole runs of that report).
const PASSES: f64 = 3.0;
/// A run estimated longer than this gets a warning.
const WARN_AFTER_S: f64 = 3600.0;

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

impl Summary {
    pub(crate) fn of(s: &ValidScenario, beamformer: BeamformingMethod) -> Summary {
        let (start, end) = (s.start_m(), s.end_m());
        let middle = [(start[0] + end[0]) / 2.0, (start[1] + end[1]) / 2.0];
        let positions_m = [start, middle, end];
        let users = s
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
        Summary {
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
        for warning in &self.warnings {
            let _ = writeln!(t, "warning: {warning}");
        }
        t
    }
}
