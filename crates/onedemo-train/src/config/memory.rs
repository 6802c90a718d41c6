//! The memory a configuration asks for, estimated before anything is built:
//! a width that passes every per-key range can still ask for more memory
//! than the machine has (`sac.hidden = 65536` is 16 GiB per layer), and the
//! allocator then aborts the process instead of returning an error. The
//! estimate is an upper bound of the networks' parameters with their
//! gradients and Adam moments, the replay buffers and the largest batch's
//! activations; a config above the limit is refused with the estimate,
//! naming the keys that size each part (docs/reliability.md).

use super::{ConfigError, ExplorerKind, ImitationLearnerKind, TrainConfig};
use onedemo_core::env::EnvSpec;

/// Bytes of one f32.
const F32: f64 = 4.0;
/// A trained network's parameters, gradients and Adam's two moments.
const TRAINED: f64 = 4.0;

/// The environment variable that sets the limit in bytes (a binary suffix
/// is allowed: `8GiB`, `512MiB`); default: the machine's physical memory.
pub const LIMIT_VAR: &str = "ONEDEMO_MEMORY_LIMIT";

/// One part of the estimate: what it is (with the keys that size it) and
/// its bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// What it is, naming its keys (`SAC's networks (sac.hidden, sac.layers)`).
    pub what: &'static str,
    /// Estimated bytes.
    pub bytes: f64,
}

/// Parameters of an MLP `input → hidden × layers → output`.
fn mlp(input: usize, hidden: usize, layers: usize, output: usize) -> f64 {
    let (i, h, l, o) = (input as f64, hidden as f64, layers as f64, output as f64);
    i * h + h + (l - 1.0).max(0.0) * (h * h + h) + h * o + o
}

/// SAC's part of an estimate: its networks, minibatch and replay buffer,
/// for inputs of `input` values and actions of `act`.
pub fn sac_parts(sac: &onedemo_sac::SacConfig, input: usize, act: usize) -> Vec<Part> {
    let row = (2 * input + act + 3) as f64 * F32;
    vec![
        Part {
            what: "SAC's networks (sac.hidden, sac.layers)",
            bytes: sac_nets(sac, input, act),
        },
        Part {
            what: "SAC's minibatch activations (sac.batch_size, sac.hidden, sac.layers)",
            // Every layer's activations and their gradients, for the actor
            // and both critics and targets.
            bytes: sac.batch_size as f64
                * (input + sac.layers * sac.hidden) as f64
                * 5.0
                * 2.0
                * F32,
        },
        Part {
            what: "the replay buffer (sac.buffer_capacity)",
            bytes: sac.buffer_capacity as f64 * row,
        },
    ]
}

/// SAC's actor, two trained critics and their two Polyak targets.
fn sac_nets(sac: &onedemo_sac::SacConfig, input: usize, act: usize) -> f64 {
    let actor = mlp(input, sac.hidden, sac.layers, 2 * act);
    let critic = mlp(input + act, sac.hidden, sac.layers, 1);
    (actor + 2.0 * critic) * TRAINED * F32 + 2.0 * critic * F32
}

/// The estimate for `config` on `spec`, largest part first.
pub fn estimate(config: &TrainConfig, spec: &EnvSpec) -> Vec<Part> {
    let (obs, act, horizon) = (spec.obs_dim, spec.act_dim, spec.horizon.max(1) as f64);
    let latent = config.encoder.latent;
    // The explorer's widest input: the observation, a goal or a latent, t/T.
    let explorer_in = obs + obs.max(latent) + 1;
    let sac = &config.sac;
    let row = (2 * explorer_in + act + 3) as f64 * F32;
    let mut parts = sac_parts(sac, explorer_in, act);
    parts.push(Part {
        what: "the trajectory buffer B (sac.buffer_capacity, loop.trajectories_per_iteration)",
        bytes: (sac.buffer_capacity as f64
            + config.algorithm.trajectories_per_iteration as f64 * horizon)
            * (obs + act) as f64
            * F32,
    });
    let e = &config.encoder;
    let step_in = obs + act;
    parts.push(Part {
        what: "the encoder E (encoder.hidden, encoder.layers, encoder.latent)",
        bytes: mlp(step_in, e.hidden, e.layers, 2 * latent) * TRAINED * F32,
    });
    parts.push(Part {
        what: "the encoder's batch activations (loop.imitation_batch, encoder.hidden, encoder.layers)",
        // Every step of every trajectory of the batch goes through E.
        bytes: config.algorithm.imitation_batch as f64
            * horizon
            * (step_in + e.layers * e.hidden + 2 * latent) as f64
            * 3.0
            * F32,
    });
    let p = &config.policy;
    parts.push(Part {
        what: "the context policy π (policy.hidden, policy.layers)",
        bytes: mlp(obs + latent, p.hidden, p.layers, 2 * act) * TRAINED * F32
            + config.algorithm.imitation_batch as f64
                * horizon
                * (p.layers * p.hidden) as f64
                * 3.0
                * F32,
    });
    if config.explorer == ExplorerKind::IcmSac {
        let icm = &config.icm;
        let (f, h) = (icm.features, icm.hidden);
        // φ(s), the inverse model (φ(s), φ(s')) → a, the forward model (φ(s), a) → φ(s').
        // Each is two hidden layers of icm.hidden (onedemo_nn::icm).
        let params = mlp(obs, h, 2, f) + mlp(2 * f, h, 2, act) + mlp(f + act, h, 2, f);
        let batch = sac.batch_size as f64 * (2.0 * (f + 2 * h) as f64) * 3.0 * F32;
        parts.push(Part {
            what: "ICM's networks (icm.hidden, icm.features)",
            bytes: params * TRAINED * F32 + batch,
        });
    }
    if config.imitation.learner == ImitationLearnerKind::Gail {
        let g = &config.gail;
        let input = obs + latent;
        parts.push(Part {
            what: "GAIL's discriminator and π (gail.hidden, sac.hidden)",
            bytes: mlp(input + act, g.hidden, 2, 1) * TRAINED * F32 + sac_nets(sac, input, act),
        });
        parts.push(Part {
            what: "GAIL's rollout replay (gail.replay_rollouts, gail.rows_per_source)",
            bytes: (g.replay_rollouts as f64 * horizon
                + g.sources_per_step as f64 * g.rows_per_source as f64)
                * row,
        });
    }
    parts.sort_by(|a, b| b.bytes.total_cmp(&a.bytes));
    parts
}

/// The limit: [`LIMIT_VAR`] when set, else the machine's physical memory
/// (`/proc/meminfo`), else 16 GiB.
pub fn limit() -> Result<f64, ConfigError> {
    if let Ok(v) = std::env::var(LIMIT_VAR) {
        return parse_bytes(&v).ok_or_else(|| {
            ConfigError::Invalid(format!(
                "{LIMIT_VAR} = `{v}` is not a size in bytes (e.g. 8000000000, 8GiB, 512MiB)"
            ))
        });
    }
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find_map(|l| l.strip_prefix("MemTotal:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
            .map(|kb| kb * 1024.0)
    });
    Ok(total.unwrap_or(16.0 * GIB))
}

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// `123`, `8GiB`, `512MiB`, `64KiB` (also GB/MB/KB, as binary units).
fn parse_bytes(text: &str) -> Option<f64> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    if split == 0 {
        return None;
    }
    let (number, unit) = t.split_at(split);
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" | "kib" => 1024.0,
        "m" | "mb" | "mib" => 1024.0 * 1024.0,
        "g" | "gb" | "gib" => GIB,
        "t" | "tb" | "tib" => 1024.0 * GIB,
        _ => return None,
    };
    number.parse::<f64>().ok().map(|v| v * scale)
}

/// Whole-number bytes as GiB/MiB for a message.
pub fn human(bytes: f64) -> String {
    if bytes >= 1e3 * 1024.0 * GIB {
        format!("{bytes:.2e} bytes")
    } else if bytes >= GIB {
        format!("{:.1} GiB", bytes / GIB)
    } else {
        format!("{:.0} MiB", bytes / (1024.0 * 1024.0))
    }
}

/// Refuses a config whose estimate exceeds the limit; the message gives
/// the estimate, its largest part and the keys that size it.
pub fn check(config: &TrainConfig, spec: &EnvSpec) -> Result<(), ConfigError> {
    check_parts(estimate(config, spec))
}

/// [`check`] for any estimate (`onedemo rl`: [`sac_parts`] alone).
pub fn check_parts(mut parts: Vec<Part>) -> Result<(), ConfigError> {
    parts.sort_by(|a, b| b.bytes.total_cmp(&a.bytes));
    let total: f64 = parts.iter().map(|p| p.bytes).sum();
    let limit = limit()?;
    if total <= limit {
        return Ok(());
    }
    let largest = &parts[0];
    Err(ConfigError::Invalid(format!(
        "the configured networks and buffers need about {} ({} {}), more than the {} this \
         machine allows ({LIMIT_VAR} sets the limit): make {} smaller",
        human(total),
        largest.what,
        human(largest.bytes),
        human(limit),
        largest
            .what
            .split_once('(')
            .map_or("them", |(_, keys)| keys.trim_end_matches(')')),
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point() -> EnvSpec {
        onedemo_envs::entry("point-multi-goal").expect("env").spec
    }

    #[test]
    fn the_defaults_need_little_and_huge_widths_are_refused_naming_the_key() {
        let c = TrainConfig::default();
        let total: f64 = estimate(&c, &point()).iter().map(|p| p.bytes).sum();
        assert!(total < 256.0 * 1024.0 * 1024.0, "{}", human(total));
        let mut wide = c.clone();
        wide.sac.hidden = 65536;
        let e = check(&wide, &point())
            .expect_err("64 GiB of SAC")
            .to_string();
        assert!(e.contains("sac.hidden") && e.contains("GiB"), "{e}");
        let mut icm = c.clone();
        icm.explorer = ExplorerKind::IcmSac;
        icm.icm.hidden = usize::MAX / 2;
        let e = check(&icm, &point())
            .expect_err("ICM of 2^63 units")
            .to_string();
        assert!(e.contains("icm.hidden"), "{e}");
    }

    #[test]
    fn sizes_parse_with_binary_units() {
        assert_eq!(parse_bytes("1024"), Some(1024.0));
        assert_eq!(parse_bytes("2KiB"), Some(2048.0));
        assert_eq!(parse_bytes("1.5 GiB"), Some(1.5 * GIB));
        assert_eq!(parse_bytes("lots"), None);
        assert_eq!(parse_bytes("8 parsecs"), None);
    }
}
