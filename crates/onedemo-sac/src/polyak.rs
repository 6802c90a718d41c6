//! Polyak averaging of target networks: θ' ← τ θ + (1 − τ) θ'.
//!
//! The source parameters are gathered (detached, flattened, on their device)
//! by a visitor and blended into the target by a mapper in the same order,
//! so nothing is copied to the host.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::prelude::*;

struct Gather {
    tensors: Vec<Tensor<1>>,
}

impl ModuleVisitor for Gather {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let t = param.val().detach();
        let n = t.shape().num_elements();
        self.tensors.push(t.reshape([n]));
    }
}

struct Blend {
    sources: std::vec::IntoIter<Tensor<1>>,
    tau: f64,
}

impl ModuleMapper for Blend {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let Some(src) = self.sources.next() else {
            return param;
        };
        let tau = self.tau;
        param.map(|t| {
            let shape = t.shape();
            let src: Tensor<D> = src.reshape(shape);
            (t.detach().mul_scalar(1.0 - tau) + src.mul_scalar(tau)).detach()
        })
    }
}

/// Returns `target` moved a fraction `tau` toward `source` (same architecture).
pub fn polyak_update<M: Module>(target: M, source: &M, tau: f64) -> M {
    let mut gather = Gather { tensors: vec![] };
    source.visit(&mut gather);
    let mut blend = Blend {
        sources: gather.tensors.into_iter(),
        tau,
    };
    target.map(&mut blend)
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::nn::LinearConfig;

    #[test]
    fn moves_each_parameter_by_tau() {
        let device = Device::flex();
        device.seed(1);
        let a = LinearConfig::new(3, 2).init(&device);
        let b = LinearConfig::new(3, 2).init(&device);
        let wa = a.weight.val().into_data().try_to_vec::<f32>().expect("f32");
        let wb = b.weight.val().into_data().try_to_vec::<f32>().expect("f32");
        let mixed = polyak_update(b, &a, 0.25);
        let wm = mixed
            .weight
            .val()
            .into_data()
            .try_to_vec::<f32>()
            .expect("f32");
        for i in 0..wa.len() {
            assert!((wm[i] - (0.25 * wa[i] + 0.75 * wb[i])).abs() < 1e-6);
        }
        let full = polyak_update(mixed, &a, 1.0);
        assert_eq!(
            full.weight
                .val()
                .into_data()
                .try_to_vec::<f32>()
                .expect("f32"),
            wa
        );
    }
}
