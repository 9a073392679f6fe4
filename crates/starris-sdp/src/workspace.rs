//! The matrices an interior-point solve keeps across its iterations: the free-list of n × n
//! matrices, the batched Cholesky factorisation's storage, and the step lengths' scratch space.

use faer::{Mat, c64};

use crate::cholesky_batch::FactorBatch;
use crate::dense::Pool;
use crate::spectral::SpectralWorkspace;

/// Everything an iteration reuses instead of allocating, sized by the first iterations and kept
/// for the solve.
pub(crate) struct Workspace {
    /// Recycled n × n matrices.
    pub(crate) pool: Pool,
    /// The interleaved storage of the batched inverse Cholesky factors.
    pub(crate) factor_batch: FactorBatch,
    /// The step lengths' scratch space.
    pub(crate) steps: StepWorkspace,
}

impl Workspace {
    pub(crate) fn new() -> Self {
        Workspace {
            pool: Pool::default(),
            factor_batch: FactorBatch::default(),
            steps: StepWorkspace {
                spectral: SpectralWorkspace::default(),
                products: Vec::new(),
                products_real: Vec::new(),
            },
        }
    }
}

/// Scratch space of the step lengths (`StepWorkspace::max_steps` in step.rs).
pub(crate) struct StepWorkspace {
    pub(crate) spectral: SpectralWorkspace,
    /// Per side and block, L⁻¹ ΔV L⁻ᴴ and L⁻¹ ΔV (one pair each, so that blocks of different
    /// sizes do not resize and refill a shared pair at every call), for complex blocks …
    pub(crate) products: Vec<(Mat<c64>, Mat<c64>)>,
    /// … and for real ones.
    pub(crate) products_real: Vec<(Mat<f64>, Mat<f64>)>,
}
