//! `starris check`: the summary a researcher reads before a long run.

use serde::Serialize;
use starris_channel::{Side, ValidScenario, coherent_cascade_snr_db, mean_direct_snr_db};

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
    pub(crate) fn of(s: &ValidScenario) -> Summary {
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
        t
    }
}
