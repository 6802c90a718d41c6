//! What to look at when One-Demo does not beat its baselines (issue 5):
//! is the buffer diverse, has the encoder collapsed, does π use z at all?

use crate::coverage::median;
use crate::imitator::{RunImitator, encode_with};
use burn::prelude::*;
use onedemo_core::algorithm::ComponentError;
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::diversity::kl_diversity;
use onedemo_core::gaussian::kl_diag;
use onedemo_core::seed::Rng;
use onedemo_nn::convert::{tensor2, values};
use onedemo_nn::imitation::euclidean_loss;
use rand::seq::SliceRandom as _;
use serde::{Deserialize, Serialize};

/// Statistics of the buffer's encodings and of π's use of z.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// Mean posterior variance σ²_τ over the buffer and dimensions.
    pub posterior_var: f64,
    /// Mean over dimensions of the standard deviation of μ_τ across the
    /// buffer: near 0 means every trajectory gets the same z (collapse).
    pub mean_spread: f64,
    /// Mean, min and max over trajectories of the mean KL to the others
    /// (R_i / N, before scaling).
    pub kl_mean: f64,
    /// See `kl_mean`.
    pub kl_min: f64,
    /// See `kl_mean`.
    pub kl_max: f64,
    /// Imitation loss on buffer steps with each trajectory's own z = μ_τ.
    pub loss_own_z: f64,
    /// The same rows with z taken from other trajectories (a permutation):
    /// equal to `loss_own_z` when π ignores z.
    pub loss_shuffled_z: f64,
    /// The no-encoder π(s) on the same rows.
    pub loss_no_encoder: f64,
    /// Median over the demos of the KL from the demo's posterior to its
    /// nearest buffer trajectory: is the demo inside what π was trained on?
    #[serde(default = "nan", deserialize_with = "crate::nan_json::nan_from_null")]
    pub demo_nearest_kl: f64,
    /// The same for the buffer's own trajectories (nearest other one): the
    /// scale `demo_nearest_kl` compares to.
    #[serde(default = "nan", deserialize_with = "crate::nan_json::nan_from_null")]
    pub buffer_nearest_kl: f64,
    /// Envs with a goal space (`crate::coverage`): median over demos of the
    /// distance from the demo's ending to the nearest ending in B (÷ the
    /// goal box's diagonal). NaN without a goal space.
    #[serde(default = "nan", deserialize_with = "crate::nan_json::nan_from_null")]
    pub demo_nearest_end: f64,
    /// The same for B's own endings (nearest other one): the scale.
    #[serde(default = "nan", deserialize_with = "crate::nan_json::nan_from_null")]
    pub buffer_nearest_end: f64,
    /// Fraction of demos with an ending in B within 5 % of the diagonal.
    #[serde(default = "nan", deserialize_with = "crate::nan_json::nan_from_null")]
    pub demos_covered: f64,
    /// Envs with a goal space (issue 31 § 3): median over demos of the
    /// distance (÷ diagonal) from the demo's ending to the ending of the B
    /// trajectory nearest to it *in z* (the `demo_nearest_kl` one). Near
    /// `demo_nearest_end`: E places the demo by what it does; near the
    /// distance between random endings: E places it by something else.
    #[serde(default = "nan", deserialize_with = "crate::nan_json::nan_from_null")]
    pub demo_z_neighbour_end: f64,
}

/// The diagnostics, and for each demo the position in B (iteration order)
/// of its nearest trajectory in z.
pub struct Diagnosed {
    /// The statistics.
    pub diagnostics: Diagnostics,
    /// Nearest-in-KL B trajectory per demo.
    pub demo_neighbours: Vec<usize>,
}

/// Absent from records written before these diagnostics existed.
fn nan() -> f64 {
    f64::NAN
}

/// Rows per diagnostic batch.
const ROWS: usize = 256;

/// Computes the diagnostics on the current buffer.
pub fn diagnose(
    imitator: &RunImitator,
    buffer: &TrajectoryBuffer,
    demos: &[&onedemo_core::trajectory::Trajectory],
    rng: &mut Rng,
) -> Result<Diagnosed, ComponentError> {
    let all: Vec<_> = buffer.iter().map(|(_, t)| t).collect();
    if all.is_empty() {
        return Ok(Diagnosed {
            diagnostics: Diagnostics::default(),
            demo_neighbours: vec![],
        });
    }
    let post = encode_with(&imitator.main, &all)?;
    let (n, d) = (post.len(), post.dim());
    let mut var_sum = 0.0;
    let mut spread = 0.0;
    for k in 0..d {
        let m: Vec<f64> = (0..n).map(|i| post.mean(i)[k]).collect();
        let mu = m.iter().sum::<f64>() / n as f64;
        spread += (m.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / n as f64).sqrt();
        var_sum += (0..n).map(|i| post.var(i)[k]).sum::<f64>();
    }
    let kl: Vec<f64> = kl_diversity(&post, &post)?
        .into_iter()
        .map(|r| r / n as f64)
        .collect();

    // One random step of each of ROWS random trajectories.
    let ids = buffer.sample_ids(ROWS.min(n.max(1)), rng)?;
    let steps = buffer.sample_steps(&ids, rng)?;
    let index: Vec<usize> = {
        let order: Vec<_> = buffer.iter().map(|(id, _)| id).collect();
        ids.iter()
            .map(|id| order.iter().position(|o| o == id).unwrap_or(0))
            .collect()
    };
    let rows = ids.len();
    let (od, ad) = (all[0].obs_dim(), all[0].act_dim());
    let dev = Device::flex();
    let z_own: Vec<f32> = index
        .iter()
        .flat_map(|i| post.mean(*i).iter().map(|v| *v as f32))
        .collect();
    let mut perm = index.clone();
    perm.shuffle(rng);
    let z_shuffled: Vec<f32> = perm
        .iter()
        .flat_map(|i| post.mean(*i).iter().map(|v| *v as f32))
        .collect();
    let obs = tensor2(&steps.obs, rows, od, &dev);
    let actions = tensor2(&steps.actions, rows, ad, &dev);
    let policy = imitator.main.learner.policy.valid();
    let loss = |z: &[f32]| {
        let pred = policy.forward(obs.clone(), tensor2(z, rows, d, &dev));
        f64::from(values(euclidean_loss(pred, actions.clone()))[0])
    };
    let no_encoder = imitator.baselines.no_encoder.policy.valid();
    let loss_no_encoder = f64::from(
        values(euclidean_loss(
            no_encoder.forward(obs.clone()),
            actions.clone(),
        ))[0],
    );
    let demo_post = encode_with(&imitator.main, demos)?;
    let nearest =
        |m: &[f64], v: &[f64], skip: Option<usize>| -> Result<(f64, usize), ComponentError> {
            let mut best = (f64::INFINITY, 0);
            for j in 0..n {
                if Some(j) != skip {
                    let kl = kl_diag(m, v, post.mean(j), post.var(j))?;
                    if kl < best.0 {
                        best = (kl, j);
                    }
                }
            }
            Ok(best)
        };
    let (demo_nn, demo_neighbours): (Vec<f64>, Vec<usize>) = (0..demo_post.len())
        .map(|i| nearest(demo_post.mean(i), demo_post.var(i), None))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip();
    let buffer_nn = (0..n)
        .map(|i| nearest(post.mean(i), post.var(i), Some(i)).map(|b| b.0))
        .collect::<Result<Vec<_>, _>>()?;
    let diagnostics = Diagnostics {
        demo_nearest_kl: median(demo_nn),
        buffer_nearest_kl: median(buffer_nn),
        posterior_var: var_sum / (n * d) as f64,
        mean_spread: spread / d as f64,
        kl_mean: kl.iter().sum::<f64>() / n as f64,
        kl_min: kl.iter().copied().fold(f64::INFINITY, f64::min),
        kl_max: kl.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        loss_own_z: loss(&z_own),
        loss_shuffled_z: loss(&z_shuffled),
        loss_no_encoder,
        // Filled by the run, which knows the env's goal space.
        demo_nearest_end: f64::NAN,
        buffer_nearest_end: f64::NAN,
        demos_covered: f64::NAN,
        demo_z_neighbour_end: f64::NAN,
    };
    Ok(Diagnosed {
        diagnostics,
        demo_neighbours,
    })
}
