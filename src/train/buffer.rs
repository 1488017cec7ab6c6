//! The experience buffer of Task2Morph's online training (docs/scenarios.md §9): a FIFO of
//! (task features, optimised morphology) pairs with a fixed capacity (the paper's 100). Unlike the
//! reference, whose write pointer never wraps (a 101st admission crashes it), the oldest entry
//! leaves when a new one arrives at capacity.

use std::collections::VecDeque;

use crate::morph::NUM_PARAMS;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// One experience: a task and the morphology the co-design found for it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experience {
    /// Task features.
    pub features: Vec<f64>,
    /// The optimised morphology P.
    pub morph: [f64; NUM_PARAMS],
}

/// A FIFO experience buffer.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperienceBuffer {
    capacity: usize,
    rows: VecDeque<Experience>,
}

impl ExperienceBuffer {
    /// An empty buffer holding at most `capacity` experiences (at least 1).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            capacity,
            rows: VecDeque::with_capacity(capacity),
        }
    }

    /// A buffer holding `rows` (oldest first), keeping the newest `capacity` of them.
    pub fn from_rows(capacity: usize, rows: Vec<Experience>) -> Self {
        let mut b = Self::new(capacity);
        for r in rows {
            b.push(r);
        }
        b
    }

    /// Adds an experience, dropping the oldest one when full.
    pub fn push(&mut self, e: Experience) {
        if self.rows.len() == self.capacity {
            self.rows.pop_front();
        }
        self.rows.push_back(e);
    }

    /// Replaces the `k`-th experience (oldest first); `false` if there is none.
    pub(crate) fn replace(&mut self, k: usize, e: Experience) -> bool {
        match self.rows.get_mut(k) {
            Some(slot) => {
                *slot = e;
                true
            }
            None => false,
        }
    }

    /// Number of experiences held.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the buffer is empty.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The experiences, oldest first.
    pub fn rows(&self) -> impl Iterator<Item = &Experience> {
        self.rows.iter()
    }

    /// `k` distinct experiences drawn uniformly (all of them, in a random order, when fewer
    /// than `k` are held).
    pub fn sample<R: Rng + ?Sized>(&self, k: usize, rng: &mut R) -> Vec<&Experience> {
        let k = k.min(self.rows.len());
        rand::seq::index::sample(rng, self.rows.len(), k)
            .into_iter()
            .map(|i| &self.rows[i])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn exp(i: usize) -> Experience {
        Experience {
            features: vec![i as f64],
            morph: [i as f64; 9],
        }
    }

    #[test]
    fn the_buffer_is_a_fifo_that_wraps_at_capacity() {
        let mut b = ExperienceBuffer::new(100);
        for i in 0..250 {
            b.push(exp(i));
        }
        assert_eq!(b.len(), 100);
        let firsts: Vec<f64> = b.rows().map(|e| e.features[0]).collect();
        assert_eq!(firsts, (150..250).map(|i| i as f64).collect::<Vec<_>>());
    }

    #[test]
    fn a_minibatch_holds_distinct_experiences() {
        let mut b = ExperienceBuffer::new(100);
        for i in 0..30 {
            b.push(exp(i));
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let batch = b.sample(10, &mut rng);
        let mut ids: Vec<i64> = batch.iter().map(|e| e.features[0] as i64).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), 10);
        assert_eq!(b.sample(50, &mut rng).len(), 30);
    }
}
