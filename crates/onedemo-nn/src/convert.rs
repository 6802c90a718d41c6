//! Conversions between core's flat `f32` buffers and burn tensors: the one
//! place where they happen.

use burn::prelude::*;
use burn::tensor::TensorData;

/// A `[rows, cols]` tensor from a row-major buffer.
///
/// Panics if `data.len() != rows * cols` (a programmer error: callers build
/// the buffers from validated trajectories).
pub fn tensor2(data: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    assert_eq!(
        data.len(),
        rows * cols,
        "buffer of {} values is not {rows} × {cols}",
        data.len()
    );
    Tensor::from_data(TensorData::new(data.to_vec(), [rows, cols]), device)
}

/// A `[a, b, c]` tensor from a row-major buffer.
pub fn tensor3(data: &[f32], shape: [usize; 3], device: &Device) -> Tensor<3> {
    assert_eq!(
        data.len(),
        shape.iter().product::<usize>(),
        "buffer does not match {shape:?}"
    );
    Tensor::from_data(TensorData::new(data.to_vec(), shape), device)
}

/// A `[rows, cols]` tensor of standard-normal draws from `rng` (the run's
/// own stream, not burn's process-wide generator).
pub fn normal_noise(
    rows: usize,
    cols: usize,
    rng: &mut onedemo_core::seed::Rng,
    device: &Device,
) -> Tensor<2> {
    let v: Vec<f32> = (0..rows * cols)
        .map(|_| onedemo_core::seed::standard_normal(rng) as f32)
        .collect();
    tensor2(&v, rows, cols, device)
}

/// The values of a tensor, row-major.
pub fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .unwrap_or_default()
}

/// A batch of trajectories as padded tensors: the encoder's input.
#[derive(Debug, Clone)]
pub struct PaddedSteps {
    /// `[batch, T_max, obs_dim + act_dim]`: (s_k, a_k) for k < T_i, zeros after.
    pub steps: Tensor<3>,
    /// `[batch, T_max]`: 1 for real steps, 0 for padding.
    pub mask: Tensor<2>,
    /// `[batch, obs_dim]`: each trajectory's last observation s_{T_i} (the
    /// MLP + last-observation baseline reads it).
    pub last_obs: Tensor<2>,
}

/// [`PaddedSteps`] as plain row-major buffers (the fused networks' input).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PaddedBuffers {
    /// `[batch, t_max, width]`: (s_k, a_k) for k < T_i, zeros after.
    pub steps: Vec<f32>,
    /// `[batch, t_max]`: 1 for real steps, 0 for padding.
    pub mask: Vec<f32>,
    /// `[batch, obs_dim]`: each trajectory's last observation.
    pub last_obs: Vec<f32>,
    /// Trajectories.
    pub batch: usize,
    /// The longest (kept) length.
    pub t_max: usize,
    /// obs_dim + act_dim.
    pub width: usize,
    /// obs_dim.
    pub obs_dim: usize,
}

/// What E reads of each trajectory. The paper's f_φ(s_k, a_k) (Eq. 3) reads
/// every step's state and action: [`EncoderReads::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EncoderReads {
    /// Only each trajectory's last k steps (paper App. Q8, `encoder.last_k`);
    /// `None`: every step.
    pub last_k: Option<usize>,
    /// The actions as well as the states (`encoder.actions`). `false`: each
    /// step's action columns are read as 0 — the same network and parameter
    /// shapes, so both engines and checkpoints are unchanged, and E infers
    /// z from where the states go, not from how the actions that took them
    /// there look (an explorer's noisy actions against an expert's clean ones).
    pub actions: bool,
}

impl EncoderReads {
    /// Every step's state and action (the paper's Eq. 3).
    pub const ALL: Self = Self {
        last_k: None,
        actions: true,
    };
}

impl Default for EncoderReads {
    fn default() -> Self {
        Self::ALL
    }
}

/// Pads trajectories to the longest one, keeping what `reads` says: only
/// the last k steps of each when given (paper App. Q8, `encode_last_k`),
/// the actions or zeros in their place.
///
/// Panics on an empty batch or mixed dimensions (programmer errors: the
/// buffer guarantees one size).
pub fn pad_trajectories(
    trajectories: &[&onedemo_core::trajectory::Trajectory],
    reads: EncoderReads,
    device: &Device,
) -> PaddedSteps {
    let p = pad_buffers(trajectories, reads);
    PaddedSteps {
        steps: tensor3(&p.steps, [p.batch, p.t_max, p.width], device),
        mask: tensor2(&p.mask, p.batch, p.t_max, device),
        last_obs: tensor2(&p.last_obs, p.batch, p.obs_dim, device),
    }
}

/// [`pad_trajectories`] into plain buffers (same layout, same panics).
pub fn pad_buffers(
    trajectories: &[&onedemo_core::trajectory::Trajectory],
    reads: EncoderReads,
) -> PaddedBuffers {
    let first = trajectories.first().expect("at least one trajectory");
    let (od, ad) = (first.obs_dim(), first.act_dim());
    let width = od + ad;
    let lens: Vec<usize> = trajectories
        .iter()
        .map(|t| reads.last_k.map_or(t.len(), |k| t.len().min(k.max(1))))
        .collect();
    let t_max = lens.iter().copied().max().unwrap_or(1);
    let b = trajectories.len();
    let mut steps = vec![0.0f32; b * t_max * width];
    let mut mask = vec![0.0f32; b * t_max];
    let mut last = Vec::with_capacity(b * od);
    for (i, (tr, &len)) in trajectories.iter().zip(&lens).enumerate() {
        assert_eq!(
            (tr.obs_dim(), tr.act_dim()),
            (od, ad),
            "mixed trajectory sizes"
        );
        let start = tr.len() - len;
        for (j, k) in (start..tr.len()).enumerate() {
            let row = (i * t_max + j) * width;
            steps[row..row + od].copy_from_slice(tr.obs(k));
            if reads.actions {
                steps[row + od..row + width].copy_from_slice(tr.action(k));
            }
            mask[i * t_max + j] = 1.0;
        }
        last.extend_from_slice(tr.obs(tr.len()));
    }
    PaddedBuffers {
        steps,
        mask,
        last_obs: last,
        batch: b,
        t_max,
        width,
        obs_dim: od,
    }
}

/// Every float parameter of `module` as (shape, row-major values), in burn's
/// visiting order (declaration order; a `Linear` gives its weight
/// `[input, output]`, then its bias). The bridge to code that holds the same
/// network as plain buffers (e.g. SAC's fused engine).
pub fn parameters<M: burn::module::Module>(module: &M) -> Vec<(Vec<usize>, Vec<f32>)> {
    struct Gather(Vec<(Vec<usize>, Vec<f32>)>);
    impl burn::module::ModuleVisitor for Gather {
        fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
            let t = param.val().detach();
            self.0.push((t.dims().to_vec(), values(t)));
        }
    }
    let mut gather = Gather(Vec::new());
    module.visit(&mut gather);
    gather.0
}

/// `module` with its float parameters replaced by `values`, in the order of
/// [`parameters`]. Errors (nothing replaced) when the count or any length
/// differs: the values belong to another architecture.
pub fn with_parameters<M: burn::module::Module>(
    module: M,
    values: &[Vec<f32>],
) -> Result<M, crate::layout::LayoutError> {
    let shapes = parameters(&module);
    if shapes.len() != values.len() {
        return Err(crate::layout::LayoutError::Count {
            given: values.len(),
            expected: shapes.len(),
        });
    }
    for (i, ((shape, _), v)) in shapes.iter().zip(values).enumerate() {
        let n: usize = shape.iter().product();
        if n != v.len() {
            return Err(crate::layout::LayoutError::Length {
                index: i,
                shape: shape.clone(),
                needed: n,
                given: v.len(),
            });
        }
    }
    struct Replace<'a>(std::slice::Iter<'a, Vec<f32>>);
    impl burn::module::ModuleMapper for Replace<'_> {
        fn map_float<const D: usize>(
            &mut self,
            param: burn::module::Param<Tensor<D>>,
        ) -> burn::module::Param<Tensor<D>> {
            let Some(v) = self.0.next() else {
                return param;
            };
            param.map(|t| {
                let fresh =
                    Tensor::<D>::from_data(TensorData::new(v.clone(), t.dims()), &t.device());
                if t.is_require_grad() {
                    fresh.require_grad()
                } else {
                    fresh
                }
            })
        }
    }
    Ok(module.map(&mut Replace(values.iter())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_round_trip_and_wrong_sizes_are_refused() {
        let device = Device::flex();
        let a = crate::mlp::MlpConfig::new(3, 2)
            .with_layers(1)
            .init(&device);
        let p = parameters(&a);
        assert_eq!(
            p.iter().map(|(s, _)| s.clone()).collect::<Vec<_>>(),
            vec![vec![3, 32], vec![32], vec![32, 2], vec![2]]
        );
        let doubled: Vec<Vec<f32>> = p
            .iter()
            .map(|(_, v)| v.iter().map(|x| 2.0 * x).collect())
            .collect();
        let b = with_parameters(a.clone(), &doubled).expect("same architecture");
        assert_eq!(
            parameters(&b)
                .into_iter()
                .map(|(_, v)| v)
                .collect::<Vec<_>>(),
            doubled
        );
        assert!(with_parameters(a.clone(), &doubled[..3]).is_err());
        let mut short = doubled.clone();
        short[1].pop();
        assert!(with_parameters(a, &short).is_err());
    }
}
