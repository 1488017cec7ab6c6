//! A bounded undo/redo history of snapshots: recording a change keeps the state before it and
//! forgets what could be redone; undo and redo trade the current state for the one before or
//! after it. The oldest snapshots give way once [`History::capacity`] are kept.

use std::collections::VecDeque;

/// How many steps the studio can undo.
pub(crate) const UNDO_STEPS: usize = 100;

/// Snapshots before (undo) and after (redo) the current state.
#[derive(Clone, Debug)]
pub struct History<T> {
    undo: VecDeque<T>,
    redo: Vec<T>,
    capacity: usize,
}

impl<T> Default for History<T> {
    fn default() -> Self {
        Self::new(UNDO_STEPS)
    }
}

impl<T> History<T> {
    /// An empty history keeping at most `capacity` undo steps (at least one).
    pub fn new(capacity: usize) -> Self {
        Self {
            undo: VecDeque::new(),
            redo: Vec::new(),
            capacity: capacity.max(1),
        }
    }

    /// How many undo steps are kept at most.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// A change was made from state `before`: it can be undone; nothing can be redone.
    pub fn record(&mut self, before: T) {
        if self.undo.len() == self.capacity {
            self.undo.pop_front();
        }
        self.undo.push_back(before);
        self.redo.clear();
    }

    /// The state before `current`, which becomes redoable; `None` when nothing can be undone.
    pub fn undo(&mut self, current: T) -> Option<T> {
        let before = self.undo.pop_back()?;
        self.redo.push(current);
        Some(before)
    }

    /// The state after `current`, which becomes undoable; `None` when nothing can be redone.
    pub fn redo(&mut self, current: T) -> Option<T> {
        let after = self.redo.pop()?;
        self.undo.push_back(current);
        Some(after)
    }

    /// Whether a step can be undone.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether a step can be redone.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_and_redo_walk_the_recorded_states_and_a_new_change_forgets_the_redo() {
        let mut h = History::new(10);
        assert_eq!(h.undo(0), None);
        h.record(0);
        h.record(1);
        // current is 2.
        assert_eq!(h.undo(2), Some(1));
        assert_eq!(h.undo(1), Some(0));
        assert_eq!(h.undo(0), None);
        assert_eq!(h.redo(0), Some(1));
        assert!(h.can_redo());
        h.record(1);
        assert!(!h.can_redo());
        assert_eq!(h.redo(7), None);
    }

    #[test]
    fn the_oldest_steps_give_way_at_capacity() {
        let mut h = History::new(2);
        for s in 0..5 {
            h.record(s);
        }
        assert_eq!(h.undo(5), Some(4));
        assert_eq!(h.undo(4), Some(3));
        assert_eq!(h.undo(3), None);
        assert_eq!(h.capacity(), 2);
    }
}
