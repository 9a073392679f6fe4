//! P3-shaped SDPs (the beamforming subproblem): optimal with independently checked KKT residuals.

mod common;

use common::kkt;
use common::p3::p3_instance;
use starris_sdp::{Settings, Status};

#[test]
fn p3_instances_solve_to_optimality() {
    for (elements, alpha, seed) in
        [(4, 0.0, 1), (10, 0.0, 2), (10, 0.5, 3), (20, 0.3, 4), (40, 0.0, 5), (40, 0.5, 6)]
    {
        let p3 = p3_instance(elements, 5, 2, alpha, seed);
        assert_eq!(
            p3.problem.constraints(),
            elements + 3 * 5 + 1 + if alpha > 0.0 { 2 } else { 0 }
        );
        let solution = Settings::default().validate().unwrap().solve(&p3.problem);
        assert_eq!(
            solution.status,
            Status::Optimal,
            "M = {elements}, α = {alpha}: {:?}",
            solution.accuracy
        );
        let k = kkt(&p3.problem, &solution);
        assert!(
            k.relative_gap <= 1e-7 && k.primal_residual <= 1e-7 && k.dual_residual <= 1e-7,
            "{k:?}"
        );
        assert!(k.min_eigenvalue_x >= -1e-10 && k.min_eigenvalue_z >= -1e-10, "{k:?}");
    }
}
