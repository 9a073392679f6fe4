//! A replication's layout (MODEL.md §1, stream 2): every user of a layout family drawn uniformly
//! in its rectangle from the replication's seed.

use rand_chacha::ChaCha20Rng;
use rand_core::{Rng, SeedableRng};

use crate::study::LayoutFamily;

/// The ChaCha20 stream (of the replication's seed) that draws layouts; the fading uses stream
/// 0 and the `random-phase` scheme stream 1.
pub const LAYOUT_STREAM: u64 = 2;

impl LayoutFamily {
    /// The users' positions `[x, y]` in metres, in the family's order, for replication `seed`:
    /// per user two `u64` draws a, b of stream [`LAYOUT_STREAM`] give x = x_min + (a >> 11)·2⁻⁵³
    /// (x_max − x_min) and y likewise from b.
    pub fn draw(&self, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        rng.set_stream(LAYOUT_STREAM);
        let unit = 1.0 / (1u64 << 53) as f64;
        self.users
            .iter()
            .map(|user| {
                let (a, b) = (rng.next_u64(), rng.next_u64());
                let [x0, x1] = user.x_m;
                let [y0, y1] = user.y_m;
                [x0 + (a >> 11) as f64 * unit * (x1 - x0), y0 + (b >> 11) as f64 * unit * (y1 - y0)]
            })
            .collect()
    }
}
