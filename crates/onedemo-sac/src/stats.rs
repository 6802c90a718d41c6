//! What SAC reports about itself, the same on both engines: one update's
//! statistics and every network's parameters in burn's order. Its own file so
//! that the engines, the shadow and the agent share these types without
//! importing one another.

/// What one update measured.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct UpdateStats {
    /// ½ (MSE(Q1, y) + MSE(Q2, y)).
    pub critic_loss: f32,
    /// E[α log π(a|s) − min Q(s, a)].
    pub actor_loss: f32,
    /// −E[log α (log π + H̄)] (0 with a fixed α).
    pub alpha_loss: f32,
    /// α after the update.
    pub alpha: f32,
    /// −E[log π(a|s)]: the policy's entropy estimate.
    pub entropy: f32,
    /// E[Q1(s, a)] on the batch.
    pub q_mean: f32,
}

/// Every network's parameters, each tensor in burn's order (a `Linear`'s
/// weight `[input, output]` row-major, then its bias): the same numbers
/// whichever engine holds them.
#[derive(Debug, Clone, PartialEq)]
pub struct SacParameters {
    /// π's trunk, μ head, log σ head.
    pub actor: Vec<Vec<f32>>,
    /// Q1's layers, then Q2's.
    pub critic: Vec<Vec<f32>>,
    /// Q1' and Q2', as `critic`.
    pub target: Vec<Vec<f32>>,
    /// log α.
    pub log_alpha: f32,
}
