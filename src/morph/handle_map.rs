//! Which design parameters move which cage: derived from the cage dimensions of a design
//! ([`structure_dims`]), not from a table. A parameter moves a cage when changing it alone moves
//! one of that cage's handles (in cage coordinates); the finger bodies of a cage share its
//! parameters (the studio highlights them when a finger link is clicked).

use super::design::{BODIES, structure_dims};
use super::params::NUM_PARAMS;

/// Relative step of each parameter when probing which handles it moves.
const PROBE_STEP: f64 = 0.25;

/// The design parameters (indices into P) that move the handles of cage `structure` (0..8:
/// palm, knuckle, j0, p0, j1, p1, j2, p2, tip) at design `p`, in increasing order; empty for a
/// cage no parameter changes (the palm) or an unknown index.
pub(crate) fn params_moving_cage(structure: usize, p: &[f64; NUM_PARAMS]) -> Vec<usize> {
    let Some(base) = structure_dims(p).get(structure).map(|d| d.handles()) else {
        return Vec::new();
    };
    (0..NUM_PARAMS)
        .filter(|&i| {
            let mut q = *p;
            q[i] *= 1.0 + PROBE_STEP;
            structure_dims(&q)[structure].handles() != base
        })
        .collect()
}

/// The design parameters that move the cage of finger body `body` (0..12, [`BODIES`] order) at
/// design `p` (those that move the cage of its structure); empty for an unknown body.
pub fn params_moving_body(body: usize, p: &[f64; NUM_PARAMS]) -> Vec<usize> {
    BODIES
        .get(body)
        .map(|b| params_moving_cage(b.structure, p))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tip_moves_with_its_four_sizes_and_the_palm_with_none() {
        let one = [1.0; NUM_PARAMS];
        assert_eq!(params_moving_cage(8, &one), vec![2, 3, 4, 5]);
        assert!(params_moving_cage(0, &one).is_empty());
        // phalanx 2: joint 2 width (its base), tip base height and width, its length.
        assert_eq!(params_moving_cage(7, &one), vec![1, 2, 3, 8]);
        assert_eq!(params_moving_body(12, &one), vec![2, 3, 4, 5]);
        assert!(params_moving_body(99, &one).is_empty());
    }
}
