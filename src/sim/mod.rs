//! Differentiable articulated rigid-body simulation with penalty contact.
