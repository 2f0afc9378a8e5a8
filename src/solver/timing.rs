//! Wall time per phase of the step.

use std::time::Duration;

/// Accumulated wall time of each phase of [`super::Model::step`].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseTimes {
    /// Delaunay triangulation (spade).
    pub triangulation: Duration,
    /// Alpha filter, boundary, smoothing areas and `B̃`.
    pub filter_b_tilde: Duration,
    /// Strain increments `B̃ Δu`.
    pub strain: Duration,
    /// Behaviour integration.
    pub integration: Duration,
    /// Internal forces.
    pub internal_force: Duration,
    /// Velocity/position updates and boundary conditions.
    pub update: Duration,
}

impl PhaseTimes {
    /// `(name, seconds)` of every phase, in step order.
    pub fn as_list(&self) -> [(&'static str, f64); 6] {
        [
            ("triangulation", self.triangulation.as_secs_f64()),
            ("alpha_filter_b_tilde", self.filter_b_tilde.as_secs_f64()),
            ("strain", self.strain.as_secs_f64()),
            ("integration", self.integration.as_secs_f64()),
            ("internal_force", self.internal_force.as_secs_f64()),
            ("update", self.update.as_secs_f64()),
        ]
    }
    /// Total, s.
    pub fn total(&self) -> f64 {
        self.as_list().iter().map(|(_, s)| s).sum()
    }
}
