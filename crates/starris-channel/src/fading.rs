//! The seeded small-scale fading realisation h̃_kn ~ CN(0, 1) of every user and slot.

use num_complex::Complex64;
use rand_chacha::ChaCha20Rng;
use rand_core::{Rng, SeedableRng};

use crate::error::{ChannelError, Reason};
use crate::scenario::{Coherence, ValidScenario};

/// h̃_kn for k = 1…K, n = 1…N, drawn once and held fixed for the whole optimisation.
///
/// The stream is fixed by this crate and documented so that anyone can redraw it: ChaCha20
/// seeded with `seed_from_u64(seed)`; for user k = 0…K−1 and, inside, slot n = 0…N−1, two
/// `u64` draws a, b give u₁ = ((a >> 11) + 1) · 2⁻⁵³ ∈ (0, 1] and u₂ = (b >> 11) · 2⁻⁵³ ∈ [0, 1),
/// and h̃ = √(−ln u₁) · e^{j 2π u₂}. Then |h̃|² = −ln u₁ is Exp(1) and the phase is uniform,
/// which is exactly CN(0, 1) (Box–Muller in polar form).
#[derive(Debug, Clone, PartialEq)]
pub struct Fading {
    users: usize,
    slots: usize,
    values: Vec<Complex64>,
}

const UNIT_53: f64 = 1.0 / (1u64 << 53) as f64;

impl Fading {
    /// Draws the realisation for `users × slots` from `seed`.
    pub fn draw(seed: u64, users: usize, slots: usize) -> Fading {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        let values = (0..users * slots)
            .map(|_| {
                let u1 = ((rng.next_u64() >> 11) + 1) as f64 * UNIT_53;
                let u2 = (rng.next_u64() >> 11) as f64 * UNIT_53;
                Complex64::from_polar((-u1.ln()).sqrt(), 2.0 * std::f64::consts::PI * u2)
            })
            .collect();
        Fading { users, slots, values }
    }

    /// Draws the realisation a scenario's seed, sizes and coherence define: per slot, the
    /// stream of [`Fading::draw`]; over the flight, its first K values (one per user, in user
    /// order) held in every slot.
    pub fn for_scenario(s: &ValidScenario) -> Fading {
        match s.coherence() {
            Coherence::Slot => Fading::draw(s.seed(), s.users(), s.slots()),
            Coherence::Flight => {
                let once = Fading::draw(s.seed(), s.users(), 1);
                let values = (0..s.users())
                    .flat_map(|k| std::iter::repeat_n(once.values[k], s.slots()))
                    .collect();
                Fading { users: s.users(), slots: s.slots(), values }
            }
        }
    }

    /// Rebuilds a stored realisation, `[user][slot] = [re, im]` (the result-file layout).
    pub fn from_nested(values: &[Vec<[f64; 2]>]) -> Result<Fading, ChannelError> {
        let users = values.len();
        let slots = values.first().map_or(0, Vec::len);
        let mut flat = Vec::with_capacity(users * slots);
        for (k, row) in values.iter().enumerate() {
            if row.len() != slots {
                return Err(ChannelError::invalid(
                    format!("fading[{k}]"),
                    Reason::Length { got: row.len(), expected: slots },
                ));
            }
            for (n, &[re, im]) in row.iter().enumerate() {
                if !(re.is_finite() && im.is_finite()) {
                    let value = if re.is_finite() { im } else { re };
                    return Err(ChannelError::invalid(
                        format!("fading[{k}][{n}]"),
                        Reason::NotFinite { value },
                    ));
                }
                flat.push(Complex64::new(re, im));
            }
        }
        Ok(Fading { users, slots, values: flat })
    }

    /// The realisation as `[user][slot] = [re, im]`.
    pub fn to_nested(&self) -> Vec<Vec<[f64; 2]>> {
        self.values
            .chunks(self.slots.max(1))
            .map(|row| row.iter().map(|h| [h.re, h.im]).collect())
            .collect()
    }

    /// h̃ of user `user` in slot `slot` (both from 0).
    pub fn get(&self, user: usize, slot: usize) -> Complex64 {
        self.values[user * self.slots + slot]
    }

    /// Number of users.
    pub fn users(&self) -> usize {
        self.users
    }

    /// Number of slots.
    pub fn slots(&self) -> usize {
        self.slots
    }
}
