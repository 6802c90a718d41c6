//! One serde tree for a whole run. Every default is the paper's Table 1 or
//! the decisions table of `docs/algorithm.md`; `configs/<env>.toml` holds
//! each task's departures from them. Unknown keys are errors (a typo must not
//! silently run the defaults).

use onedemo_core::algorithm::LoopConfig;
use onedemo_core::demo::{DemoError, Demonstration, load_demo_dir};
use onedemo_core::env::{Backend, EnvSpec};
use onedemo_sac::SacConfig;
use onedemo_sac::conditioned::{GoalConfig, LatentConfig};
use onedemo_sac::curious::IcmSettings;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod memory;
mod sections;

pub use memory::{
    LIMIT_VAR as MEMORY_LIMIT_VAR, check_parts as check_memory, estimate as memory_estimate,
    sac_parts as sac_memory,
};

pub use sections::{
    BaselineConfig, ConditioningMode, EncoderConfig, EncoderKind, EvaluationConfig,
    ImitationEngine, ImitationLearnerKind, ImitationSettings, MultiDemo, PolicyConfig,
};

/// A whole run: env, seed, schedule and every component's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Env id (`onedemo envs`).
    pub env: String,
    /// The simulator (`rapier`, `mujoco`, …); absent: the env's default
    /// (rapier for the point tasks, MuJoCo for the paper's MuJoCo tasks).
    pub backend: Option<Backend>,
    /// The master seed: every random stream of the run derives from it.
    pub seed: u64,
    /// Outer iterations of Algorithm 1.
    pub iterations: usize,
    /// Evaluate (docs/evaluation.md) every this many iterations (and after the last).
    pub eval_every: usize,
    /// Write a checkpoint every this many iterations (and after the last).
    pub checkpoint_every: usize,
    /// Keep a copy of the checkpoint taken at the evaluation with the best
    /// One-Demo score so far in `<run>/best/` (docs/evaluation.md § the best
    /// checkpoint): early stopping on the evaluation demos, as SB3's
    /// `EvalCallback` keeps `best_model` and `onedemo rl` `best_policy.json`.
    /// Choose the checkpoint on a validation set (`demos`), confirm it on
    /// another (`onedemo eval --best --demo-dir`).
    pub keep_best: bool,
    /// The demo set (a directory); default: the env's set built into the
    /// binary (`assets/demos/<env>` of the repository).
    pub demos: Option<PathBuf>,
    /// Who collects the trajectories of B.
    pub explorer: ExplorerKind,
    /// What the agents trained on B (ρ, E, π and the baselines on B)
    /// observe; the references always see the whole observation.
    pub observation: ObservationKind,
    /// Entries of the env's observation those agents do not see either
    /// (beside `observation`'s choice; `onedemo_envs::view::ObservationView::hiding`):
    /// e.g. sawyer-reach's distractor block, 9..15 and 18..21.
    pub observation_hidden: Vec<usize>,
    /// How those agents' observations are scaled.
    pub observation_scaling: ObservationScaling,
    /// Append the time fraction t/T to the explorer's input (π and E never
    /// see it): makes a whole-trajectory reward Markov (docs/algorithm.md).
    pub time_fraction: bool,
    /// The goal-conditioned explorer's settings (`explorer = "goal_sac"`).
    pub goal: GoalConfig,
    /// The latent-conditioned explorer's settings (`explorer = "latent_sac"`).
    pub latent: LatentConfig,
    /// The curious explorer's settings (`explorer = "icm_sac"`).
    pub icm: IcmSettings,
    /// The METRA explorer's settings (`explorer = "metra"`).
    pub metra: crate::explorers::MetraSettings,
    /// Algorithm 1's schedule and the diversity reward (core's `LoopConfig`).
    #[serde(rename = "loop")]
    pub algorithm: LoopConfig,
    /// The explorer ρ (Table 1).
    pub sac: SacConfig,
    /// The encoder E (Eqs. 3–5).
    pub encoder: EncoderConfig,
    /// The context policy π(s, z).
    pub policy: PolicyConfig,
    /// The imitation learner (BC or GAIL) and its step's learning rates.
    pub imitation: ImitationSettings,
    /// GAIL's settings (`imitation.learner = "gail"`, paper Fig. 6).
    pub gail: crate::gail::GailSettings,
    /// The evaluation protocol.
    pub eval: EvaluationConfig,
    /// The baselines evaluated with One-Demo.
    pub baselines: BaselineConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            env: "point-multi-goal".into(),
            backend: None,
            seed: 0,
            iterations: 40,
            eval_every: 5,
            checkpoint_every: 5,
            keep_best: false,
            demos: None,
            explorer: ExplorerKind::Sac,
            observation: ObservationKind::Full,
            observation_hidden: vec![],
            observation_scaling: ObservationScaling::Raw,
            time_fraction: false,
            goal: GoalConfig::default(),
            latent: LatentConfig::default(),
            icm: IcmSettings::default(),
            metra: crate::explorers::MetraSettings::default(),
            algorithm: LoopConfig::default(),
            sac: SacConfig::default(),
            encoder: EncoderConfig::default(),
            policy: PolicyConfig::default(),
            imitation: ImitationSettings::default(),
            gail: crate::gail::GailSettings::default(),
            eval: EvaluationConfig::default(),
            baselines: BaselineConfig::default(),
        }
    }
}

pub use crate::explorers::ExplorerKind;
pub use crate::observation::{ObservationKind, ObservationScaling};

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("config {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Malformed TOML, an unknown key or a value of the wrong type.
    #[error("config {origin}: {message}")]
    Parse {
        /// The file, or `--set`.
        origin: String,
        /// The parser's message (it names the key).
        message: String,
    },
    /// A `--set` argument is not `key.path=value`.
    #[error("override `{0}`: expected key.path=value (e.g. sac.gamma=0.99)")]
    Override(String),
    /// A value out of its range.
    #[error("config: {0}")]
    Invalid(String),
}

impl From<onedemo_sac::InvalidSetting> for ConfigError {
    fn from(e: onedemo_sac::InvalidSetting) -> Self {
        ConfigError::Invalid(e.0)
    }
}

impl From<crate::explorers::ExplorerError> for ConfigError {
    fn from(e: crate::explorers::ExplorerError) -> Self {
        match e {
            crate::explorers::ExplorerError::Invalid(what) => ConfigError::Invalid(what),
            other => ConfigError::Invalid(other.to_string()),
        }
    }
}

impl TrainConfig {
    /// The setting a non-Gaussian encoder kind cannot be combined with, if any.
    fn encoder_clash(&self) -> Option<&'static str> {
        use onedemo_core::reward::DiversityReward;
        let e = &self.encoder;
        let prefix = matches!(self.algorithm.reward, DiversityReward::PrefixKl { .. });
        match e.kind {
            EncoderKind::Gaussian => None,
            EncoderKind::Vae if e.prior => {
                Some("encoder.prior (its KL term to N(0, I) is the prior)")
            }
            EncoderKind::Vae if prefix => Some("loop.reward = prefix_kl (it encodes no prefixes)"),
            EncoderKind::Vae => None,
            EncoderKind::LastObs if !e.actions => {
                Some("encoder.actions = false (it reads the last observation only: no actions)")
            }
            // The point encoders (last_obs, gru).
            _ if e.last_k.is_some() => Some(
                "encoder.last_k (a point encoder: only the Gaussian encoder's factors can be cut to the last k)",
            ),
            _ if e.prior => Some("encoder.prior (it has no factors to multiply)"),
            _ if prefix => Some("loop.reward = prefix_kl (it encodes no prefixes)"),
            _ if !matches!(
                self.algorithm.reward,
                DiversityReward::Euclidean
                    | DiversityReward::Knn {
                        distance: onedemo_core::knn::KnnDistance::Euclidean,
                        ..
                    }
            ) =>
            {
                Some(
                    "a KL reward (a point's KL is ‖Δh‖²/σ²): use loop.reward = \
                     { kind = \"euclidean\" } or kNN with distance = \"euclidean\"",
                )
            }
            _ if self.explorer == ExplorerKind::LatentSac => {
                Some("explorer = \"latent_sac\" (its reward is a Gaussian posterior's likelihood)")
            }
            _ => None,
        }
    }

    /// Parses TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(|e| ConfigError::Parse {
            origin: origin.into(),
            message: toml_message(&e, text) + moved_key_hint(e.message()),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Reads and validates a TOML file. A relative `demos` path is the
    /// file's: it is resolved against the file's directory, as a path
    /// written in a file is read by every tool that takes one.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut config = Self::from_toml(&text, &path.display().to_string())?;
        if let Some(d) = config.demos.as_mut().filter(|d| d.is_relative()) {
            *d = absolute(&path.parent().unwrap_or(Path::new("")).join(&*d));
        }
        Ok(config)
    }

    /// `demos` made absolute (a relative path is the current directory's,
    /// as a command-line path is): what a run records in its
    /// `config.toml`, so that the file means the same wherever it is read.
    pub fn with_absolute_paths(mut self) -> Self {
        if let Some(d) = self.demos.as_mut() {
            *d = absolute(d);
        }
        self
    }

    /// The resolved configuration as TOML (what a run directory records).
    pub fn to_toml(&self) -> String {
        // Every field is a plain value or table: serialisation cannot fail.
        toml::to_string(self).unwrap_or_else(|e| format!("# unserialisable config: {e}\n"))
    }

    /// Applies `key.path=value` overrides (TOML values; bare words are
    /// strings), then validates. One override is one key: a value that
    /// holds a line break or a second `key = value` is refused, as are
    /// unknown keys; a value of the wrong type or range is reported with
    /// its key (`--set sac.batch_size=-1: …`).
    pub fn with_overrides(&self, overrides: &[String]) -> Result<Self, ConfigError> {
        if overrides.is_empty() {
            return Ok(self.clone());
        }
        // The config's own tree: `to_toml` always gives a table.
        let mut tree: toml::Table = toml::from_str(&self.to_toml()).unwrap_or_default();
        for item in overrides {
            let (key, raw) = item
                .split_once('=')
                .ok_or_else(|| ConfigError::Override(item.clone()))?;
            let path: Vec<&str> = key.trim().split('.').collect();
            if path
                .iter()
                .any(|p| p.trim().is_empty() || p.contains(char::is_whitespace))
            {
                return Err(ConfigError::Override(item.clone()));
            }
            let value =
                parse_value(raw.trim()).map_err(|BadValue(message)| ConfigError::Parse {
                    origin: format!("--set {}", one_line_value(item)),
                    message,
                })?;
            let mut table = &mut tree;
            for part in &path[..path.len() - 1] {
                let entry = table
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                table = entry.as_table_mut().ok_or_else(|| ConfigError::Parse {
                    origin: format!("--set {item}"),
                    message: format!("`{part}` is not a table"),
                })?;
            }
            table.insert(path[path.len() - 1].to_string(), value);
        }
        // A type error names the key's line of this document: say which
        // `--set` it was instead.
        let text = toml::to_string(&tree).map_err(|e| ConfigError::Parse {
            origin: "--set".into(),
            message: e.to_string(),
        })?;
        let config: Self = toml::from_str(&text).map_err(|e| {
            let key = e.span().and_then(|s| key_at(&text, s.start));
            let origin = key
                .as_ref()
                .and_then(|k| {
                    overrides.iter().rev().find(|o| {
                        o.split_once('=').is_some_and(|(ok, _)| {
                            let ok = ok.trim();
                            ok == k || ok.starts_with(&format!("{k}."))
                        })
                    })
                })
                .map_or_else(
                    || match &key {
                        Some(k) => format!("--set {k}"),
                        None => format!("--set {}", overrides.join(" --set ")),
                    },
                    |o| format!("--set {o}"),
                );
            ConfigError::Parse {
                origin,
                message: shorten_numbers(e.message()) + moved_key_hint(e.message()),
            }
        })?;
        config.validate()?;
        Ok(config)
    }

    /// What the explorer reads of this config (`crate::explorers`).
    pub fn explorer_settings(&self) -> crate::explorers::ExplorerSettings<'_> {
        self.explorer_settings_behind(None)
    }

    /// [`Self::explorer_settings`] for a run whose agents see the env
    /// through `view` (`observation_scaling = "bounds"`): the covering
    /// explorer maps its observations back to the env's units with it.
    pub fn explorer_settings_behind<'a>(
        &'a self,
        view: Option<&'a onedemo_envs::view::ObservationView>,
    ) -> crate::explorers::ExplorerSettings<'a> {
        crate::explorers::ExplorerSettings {
            kind: self.explorer,
            env: &self.env,
            time_fraction: self.time_fraction,
            observation_scaling: self.observation_scaling,
            observation_hidden: &self.observation_hidden,
            view,
            algorithm: &self.algorithm,
            sac: &self.sac,
            goal: &self.goal,
            latent: &self.latent,
            latent_dim: self.encoder.latent,
            icm: &self.icm,
            metra: &self.metra,
        }
    }

    /// The engine the BC step runs on: `imitation.engine`, with `auto`
    /// resolved (`fused` where it implements the configured networks).
    pub fn imitation_engine(&self) -> ImitationEngine {
        match self.imitation.engine {
            ImitationEngine::Auto if self.fused_imitation_needs().is_none() => {
                ImitationEngine::Fused
            }
            ImitationEngine::Auto => ImitationEngine::Burn,
            engine => engine,
        }
    }

    /// The setting the fused imitation engine needs and this config lacks
    /// (`None`: it implements these networks).
    fn fused_imitation_needs(&self) -> Option<&'static str> {
        if self.encoder.kind != EncoderKind::Gaussian {
            Some("encoder.kind = \"gaussian\"")
        } else if self.policy.conditioning != ConditioningMode::Concat {
            Some("policy.conditioning = \"concat\"")
        } else if self.imitation.learner != ImitationLearnerKind::Bc {
            Some("imitation.learner = \"bc\"")
        } else if self.explorer == ExplorerKind::LatentSac && self.latent.recovery_weight > 0.0 {
            Some("latent.recovery_weight = 0")
        } else {
            None
        }
    }

    /// Checks ranges serde cannot: each section's own ranges (beside its
    /// struct: `sections.rs`, core's `LoopConfig`, `onedemo_sac`'s sections,
    /// the explorer's file in `crate::explorers`), then the checks that span
    /// sections.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |what: &str| Err(ConfigError::Invalid(what.to_string()));
        if self.iterations == 0 {
            return bad("iterations must be ≥ 1");
        }
        if self.seed > i64::MAX as u64 {
            // config.toml could not record it: TOML's integers are signed 64-bit.
            return bad(&format!(
                "seed = {} must be at most {}",
                self.seed,
                i64::MAX
            ));
        }
        if self.eval_every == 0 || self.checkpoint_every == 0 {
            return bad("eval_every and checkpoint_every must be ≥ 1");
        }
        self.algorithm
            .validate_counts()
            .map_err(|e| ConfigError::Invalid(e.to_string()))?;
        self.sac.validate()?;
        self.goal.validate()?;
        self.latent.validate()?;
        self.icm.validate()?;
        self.metra.validate()?;
        let entry = onedemo_envs::entry(&self.env).ok();
        let spec = entry.as_ref().map(|e| &e.spec);
        crate::explorers::validate(&self.explorer_settings(), spec)?;
        // Every section is checked whatever the mode, as `goal.*` is: a bad
        // value must not wait in a config until the mode that reads it.
        self.gail.validate()?;
        if self.imitation.learner == ImitationLearnerKind::Gail && self.latent.recovery_weight > 0.0
        {
            return bad(
                "latent.recovery_weight > 0 trains E by the BC step's DIAYN term; \
                 with imitation.learner = \"gail\" E learns only through the discriminator",
            );
        }
        if self.imitation.engine == ImitationEngine::Fused
            && let Some(need) = self.fused_imitation_needs()
        {
            return Err(ConfigError::Invalid(format!(
                "imitation.engine = \"fused\" implements the default networks only: it needs {need}"
            )));
        }
        self.encoder.validate()?;
        self.policy.validate()?;
        self.imitation.validate()?;
        self.eval.validate()?;
        self.baselines.validate()?;
        if let Some(what) = self.encoder_clash() {
            return bad(&format!(
                "encoder.kind = \"{}\" cannot be used with {what}",
                self.encoder.kind.name()
            ));
        }
        if self.encoder.last_k.is_some()
            && matches!(
                self.algorithm.reward,
                onedemo_core::reward::DiversityReward::PrefixKl { .. }
            )
        {
            return bad(
                "encoder.last_k with loop.reward = prefix_kl: the prefix rewards encode \
                 every prefix from the first step",
            );
        }
        if let Some(spec) = spec {
            let trajectories = self.sac.buffer_capacity / spec.horizon.max(1);
            self.algorithm
                .validate(trajectories)
                .map_err(|e| ConfigError::Invalid(e.to_string()))?;
            memory::check(self, spec)?;
        }
        Ok(())
    }

    /// The demo set this run evaluates on: `demos`, else the set recorded
    /// on the run's backend, built into the binary (crate::builtin) —
    /// `assets/demos/<env>` for the env's default backend,
    /// `assets/demos/<backend>/<env>` for another.
    pub fn demo_source(&self) -> DemoSource {
        if let Some(d) = &self.demos {
            return DemoSource::Dir(d.clone());
        }
        let default = onedemo_envs::entry(&self.env)
            .ok()
            .and_then(|e| e.backends.first().copied());
        match self.backend {
            Some(b) if Some(b) != default => {
                DemoSource::Builtin(format!("{}/{}", b.name(), self.env))
            }
            _ => DemoSource::Builtin(self.env.clone()),
        }
    }
}

/// Every value of a config under its dotted key (`sac.gamma` → `0.995`),
/// from its TOML tree: the key list of the whole tree, derived from the
/// config structs (an `Option` that is `None` has no key).
pub fn flat_keys(c: &TrainConfig) -> std::collections::BTreeMap<String, String> {
    fn flatten(
        prefix: &str,
        v: &toml::Value,
        out: &mut std::collections::BTreeMap<String, String>,
    ) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    flatten(&key, v, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.to_string());
            }
        }
    }
    let mut out = std::collections::BTreeMap::new();
    if let Ok(t) = toml::from_str::<toml::Table>(&c.to_toml()) {
        flatten("", &toml::Value::Table(t), &mut out);
    }
    out
}

/// The dotted keys whose values differ between two configs (e.g.
/// `["env", "sac.gamma"]`), each once.
pub fn config_differences(a: &TrainConfig, b: &TrainConfig) -> Vec<String> {
    let (ta, tb) = (flat_keys(a), flat_keys(b));
    let keys: std::collections::BTreeSet<String> = ta
        .keys()
        .chain(tb.keys())
        .filter(|k| ta.get(*k) != tb.get(*k))
        .cloned()
        .collect();
    keys.into_iter().collect()
}

/// Where a run's evaluation demonstrations come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DemoSource {
    /// A directory of `demo_*.json` (the config's `demos`, or `--demo-dir`).
    Dir(PathBuf),
    /// A set built into the binary: `<env>` or `<backend>/<env>` under the
    /// repository's `assets/demos/`.
    Builtin(String),
}

impl DemoSource {
    /// Loads and validates every demo of the set against `spec`.
    pub fn load(&self, spec: Option<&EnvSpec>) -> Result<Vec<Demonstration>, DemoError> {
        match self {
            DemoSource::Dir(dir) => load_demo_dir(dir, spec),
            DemoSource::Builtin(set) => crate::builtin::demos(set, spec),
        }
    }
}

impl std::fmt::Display for DemoSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DemoSource::Dir(d) => write!(f, "{}", d.display()),
            DemoSource::Builtin(set) => write!(f, "{}/assets/demos/{set}", crate::builtin::PREFIX),
        }
    }
}

/// The env's default config, `configs/<env>.toml` as built into the binary
/// (`None` when the env has none: the paper's defaults apply).
pub fn default_config(env: &str) -> Result<Option<TrainConfig>, ConfigError> {
    crate::builtin::config(&format!("{env}.toml"))
        .map(|text| {
            TrainConfig::from_toml(
                text,
                &format!("{}/configs/{env}.toml", crate::builtin::PREFIX),
            )
        })
        .transpose()
}

/// `assets/demos/<env>` of this repository's source tree (for tests and
/// scripts; a run reads [`TrainConfig::demo_source`]).
pub fn default_demo_dir(env: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/demos")
        .join(env)
}

/// `path` made absolute without touching the file system (it may not exist).
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// A TOML value, or the text as a string when it is not one
/// (`env=point-chase`). A value that is not one value (a line break, a
/// second `key = value`) or a number TOML cannot hold is an error: it must
/// not become a string or drop its second half silently.
fn parse_value(raw: &str) -> Result<toml::Value, BadValue> {
    if raw.contains(['\n', '\r']) {
        return Err(BadValue(
            "a value must be on one line (one --set sets one key)".into(),
        ));
    }
    let parsed = toml::from_str::<toml::Table>(&format!("v = {raw}"));
    match parsed {
        Ok(mut t) if t.len() == 1 => Ok(t.remove("v").unwrap_or(toml::Value::Boolean(false))),
        Ok(_) => Err(BadValue(
            "a value must be one value (one --set sets one key)".into(),
        )),
        Err(e) => {
            let digits = raw.trim_start_matches(['+', '-']);
            if !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit() || c == '_') {
                Err(BadValue(format!(
                    "`{}` is out of the range of TOML's integers ({} to {})",
                    shorten_numbers(raw),
                    i64::MIN,
                    i64::MAX
                )))
            } else if raw.contains('=') || digits.starts_with(|c: char| c.is_ascii_digit()) {
                // `0.001 seed=77`, `1.2.3`: not one value, and not a word.
                Err(BadValue(format!(
                    "`{}` is not one TOML value ({}); one --set sets one key",
                    shorten_numbers(raw),
                    e.message()
                )))
            } else {
                Ok(toml::Value::String(raw.to_string()))
            }
        }
    }
}

/// Why a `--set` value is not one TOML value.
struct BadValue(String);

/// `--set` text for a message: line breaks shown as `\n`.
fn one_line_value(item: &str) -> String {
    item.replace('\n', "\\n").replace('\r', "\\r")
}

/// The dotted key defined on the line of byte `at` of a TOML document
/// written by `toml::to_string` (`[a.b]` headers, then `k = v` lines).
fn key_at(text: &str, at: usize) -> Option<String> {
    let mut table = String::new();
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let end = start + line.len();
        let t = line.trim();
        let header = t.strip_prefix('[').and_then(|h| h.strip_suffix(']'));
        if let Some(h) = header {
            table = h.trim_matches(['[', ']']).to_string();
        }
        if (start..end).contains(&at) {
            // A table where a value belongs (`--set sac.lr={}`) is its header.
            if header.is_some() {
                return Some(table);
            }
            let key = t.split_once('=')?.0.trim().trim_matches('"');
            return Some(if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            });
        }
        start = end;
    }
    None
}

/// A TOML parse error on one line: its message, and where (line, column);
/// the parser's caret diagram spans lines and is not repeated (every
/// TOML file the project reads reports its errors this way).
pub fn toml_message(e: &toml::de::Error, text: &str) -> String {
    let at = e.span().map_or_else(String::new, |s| {
        let before = &text[..s.start.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        format!(" (line {line}, column {column})")
    });
    shorten_numbers(e.message()) + &at
}

/// Writes a run of more than 24 digits (serde prints 1e308 as 309 of them)
/// in scientific notation.
pub(crate) fn shorten_numbers(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut digits = String::new();
    let flush = |digits: &mut String, out: &mut String| {
        if digits.len() > 24
            && let Ok(v) = digits.parse::<f64>()
        {
            out.push_str(&format!("{v:e}"));
        } else {
            out.push_str(digits);
        }
        digits.clear();
    };
    for c in message.chars() {
        if c.is_ascii_digit() {
            digits.push(c);
        } else {
            flush(&mut digits, &mut out);
            out.push(c);
        }
    }
    flush(&mut digits, &mut out);
    out
}

/// The loop's copies of SAC's schedule were removed (each value is declared
/// once, in `[sac]`): say where an old config's key went.
fn moved_key_hint(message: &str) -> &'static str {
    let moved = ["`sac_batch`", "`random_steps`", "`updates_per_step`"];
    if message.contains("unknown field") && moved.iter().any(|k| message.contains(k)) {
        " (the SAC schedule is set once, in [sac]: batch_size, random_steps, updates_per_step)"
    } else {
        ""
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use onedemo_core::schedule::OffPolicySchedule;

    #[test]
    fn the_auto_imitation_engine_is_fused_where_it_implements_the_networks() {
        let auto = TrainConfig::default()
            .with_overrides(&["imitation.engine=\"auto\"".into()])
            .expect("auto parses");
        assert_eq!(auto.imitation_engine(), ImitationEngine::Fused);
        for other in [
            &["encoder.kind=\"gru\"", "loop.reward={kind=\"euclidean\"}"][..],
            &["policy.conditioning=\"cbn\""],
            &["imitation.learner=\"gail\""],
        ] {
            let sets: Vec<String> = other.iter().map(|s| s.to_string()).collect();
            let c = auto.with_overrides(&sets).expect("override parses");
            c.validate()
                .expect("auto falls back to burn, never an error");
            assert_eq!(c.imitation_engine(), ImitationEngine::Burn, "{other:?}");
            let err = c
                .with_overrides(&["imitation.engine=\"fused\"".into()])
                .expect_err("fused refuses these networks")
                .to_string();
            assert!(err.contains("imitation.engine"), "{err}");
        }
        let burn = auto
            .with_overrides(&["imitation.engine=\"burn\"".into()])
            .expect("parses");
        assert_eq!(burn.imitation_engine(), ImitationEngine::Burn);
    }

    #[test]
    fn defaults_are_the_papers() {
        let c = TrainConfig::default();
        assert_eq!(c.sac.gamma, 0.995);
        assert_eq!(c.sac.buffer_capacity, 50_000);
        assert_eq!(c.sac.random_steps, 200);
        assert_eq!((c.sac.layers, c.sac.hidden, c.sac.batch_size), (3, 64, 64));
        assert_eq!(
            (c.encoder.latent, c.encoder.hidden, c.encoder.layers),
            (16, 32, 3)
        );
        assert_eq!((c.policy.hidden, c.policy.layers), (32, 3));
        assert_eq!(c.algorithm.imitation_batch, 20);
        assert_eq!(
            c.sac.schedule(),
            OffPolicySchedule {
                random_steps: 200,
                updates_per_step: 1,
                batch_size: 64,
            }
        );
        assert_eq!(
            (c.imitation.lr_policy, c.imitation.lr_encoder),
            (1e-3, 1e-3)
        );
        c.validate().expect("defaults are valid");
    }

    #[test]
    fn toml_round_trips_and_unknown_keys_are_rejected() {
        let c = TrainConfig::default();
        assert_eq!(TrainConfig::from_toml(&c.to_toml(), "t").expect("parse"), c);
        let e = TrainConfig::from_toml("[sac]\ngamma = 0.9\nlearning_rate = 1.0\n", "t.toml")
            .expect_err("unknown key");
        let msg = e.to_string();
        assert!(
            msg.contains("learning_rate") && msg.contains("t.toml"),
            "{msg}"
        );
        let e = TrainConfig::from_toml("iterations = \"many\"\n", "t").expect_err("type");
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = TrainConfig::from_toml("[loop]\nreward_scale = -1.0\n", "t").expect_err("range");
        assert!(matches!(e, ConfigError::Invalid(_)));
    }

    #[test]
    fn overrides_set_nested_keys_and_reject_unknown_ones() {
        let c = TrainConfig::default()
            .with_overrides(&[
                "sac.gamma=0.99".into(),
                "env=point-chase".into(),
                "loop.comparison=\"new_trajectories\"".into(),
            ])
            .expect("overrides");
        assert_eq!(c.sac.gamma, 0.99);
        assert_eq!(c.env, "point-chase");
        assert_eq!(
            c.algorithm.comparison,
            onedemo_core::algorithm::ComparisonSet::NewTrajectories
        );
        assert!(
            TrainConfig::default()
                .with_overrides(&["sac.gama=0.9".into()])
                .is_err()
        );
        assert!(matches!(
            TrainConfig::default().with_overrides(&["gamma".into()]),
            Err(ConfigError::Override(_))
        ));
    }

    #[test]
    fn the_committed_configs_parse() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let mut n = 0;
        // The task defaults and the paper's presets (configs/paper/).
        let files = std::fs::read_dir(&root)
            .expect("configs/")
            .chain(std::fs::read_dir(root.join("paper")).expect("configs/paper/"));
        for entry in files {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                continue;
            }
            let c = TrainConfig::load(&path).expect("config parses");
            if path.parent().is_some_and(|p| p.ends_with("paper")) {
                // A paper preset is the paper's method: SAC on Eq. 6 at the end.
                assert_eq!(c.explorer, ExplorerKind::Sac, "{}", path.display());
                assert!(!c.time_fraction, "{}", path.display());
                let l = &c.algorithm;
                assert_eq!(l.reward, onedemo_core::reward::DiversityReward::KlSum);
                assert_eq!(
                    (l.reward_steps, l.imitation_steps),
                    (1, 10),
                    "{}",
                    path.display()
                );
            }
            match onedemo_envs::entry(&c.env) {
                Ok(_) => {}
                // A MuJoCo task in a build without the `mujoco` feature.
                Err(onedemo_envs::MakeError::UnavailableBackend { .. }) => {}
                Err(e) => panic!("{}: {e}", path.display()),
            }
            let demos = c.demo_source().load(None);
            assert!(demos.is_ok_and(|d| !d.is_empty()), "{}", path.display());
            n += 1;
        }
        assert!(n >= 12);
    }

    /// `configs/sac/*.toml` are `onedemo rl --sac` files: SAC settings only.
    #[test]
    fn the_committed_sac_configs_parse() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/sac");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).expect("configs/sac/") {
            let path = entry.expect("entry").path();
            let text = std::fs::read_to_string(&path).expect("read");
            let c: SacConfig =
                toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            c.validate()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            // Each file sets something (it may pin a value that is also today's
            // default, as rl-baseline.toml pins the fused engine).
            let table: toml::Table = toml::from_str(&text).expect("a table");
            assert!(!table.is_empty(), "{} sets nothing", path.display());
            n += 1;
        }
        assert!(n >= 1);
    }

    #[test]
    fn the_backend_picks_the_env_and_its_demo_set() {
        let c = TrainConfig::default();
        assert_eq!(c.backend, None);
        assert_eq!(
            c.demo_source(),
            DemoSource::Builtin("point-multi-goal".into())
        );
        let mj = c
            .with_overrides(&["backend=\"mujoco\"".into()])
            .expect("override");
        assert_eq!(mj.backend, Some(Backend::Mujoco));
        assert_eq!(
            mj.demo_source(),
            DemoSource::Builtin("mujoco/point-multi-goal".into())
        );
        assert_eq!(mj.demo_source().load(None).map(|d| d.len()).ok(), Some(10));
        let rapier = c
            .with_overrides(&["backend=\"rapier\"".into()])
            .expect("override");
        assert_eq!(rapier.demo_source(), c.demo_source());
        assert!(
            c.with_overrides(&["backend=\"bullet\"".into()]).is_err(),
            "an unknown backend is an error"
        );
    }
}
