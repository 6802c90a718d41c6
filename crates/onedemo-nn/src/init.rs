//! Eager parameter initialisation.
//!
//! burn initialises parameters lazily, on first use, from the device's
//! random generator. Two networks built one after the other from the same
//! seed would then draw their weights in the order they are first *used*,
//! which breaks "same seed → same run". Every `init` in this crate therefore
//! returns its module [`materialized`]: all weights drawn at construction, in
//! a fixed order.

use burn::module::{Module, ModuleVisitor, Param};
use burn::prelude::*;

struct Touch;

impl ModuleVisitor for Touch {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        // `val` forces the lazy initialiser to run now.
        let _ = param.val();
    }
}

/// Forces every parameter of `module` to be initialised now.
pub fn materialized<M: Module>(module: M) -> M {
    module.visit(&mut Touch);
    module
}

/// Redraws every weight and bias from `rng` with the default of PyTorch and
/// burn for linear layers, U(−1/√fan_in, 1/√fan_in), where fan_in is the
/// input size of the weight matrix last visited (a bias follows its weight).
///
/// burn's own initialiser draws from a process-wide generator per device, so
/// two threads building networks at once interleave their draws. Drawing from
/// a named stream of the run's master seed instead makes initialisation a
/// pure function of that seed (the project's reproducibility rule).
pub fn seeded<M: Module>(module: M, rng: &mut onedemo_core::seed::Rng) -> M {
    let mut mapper = Redraw { rng, fan_in: 1 };
    module.map(&mut mapper)
}

struct Redraw<'a> {
    rng: &'a mut onedemo_core::seed::Rng,
    fan_in: usize,
}

impl burn::module::ModuleMapper for Redraw<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        param.map(|t| {
            let dims = t.dims();
            if D >= 2 {
                self.fan_in = dims[0].max(1);
            }
            let bound = 1.0 / (self.fan_in as f64).sqrt();
            let n: usize = dims.iter().product();
            let values: Vec<f32> = (0..n)
                .map(|_| onedemo_core::seed::uniform(self.rng, -bound, bound) as f32)
                .collect();
            let fresh =
                Tensor::<D>::from_data(burn::tensor::TensorData::new(values, dims), &t.device());
            if t.is_require_grad() {
                fresh.require_grad()
            } else {
                fresh
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::mlp::MlpConfig;
    use burn::prelude::*;

    struct AllInitialized(bool);

    impl burn::module::ModuleVisitor for AllInitialized {
        fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
            self.0 &= param.is_initialized();
        }
    }

    #[test]
    fn init_returns_every_parameter_initialised() {
        // (Values are not compared: burn's generator is shared by parallel
        // test threads; `seeded` is the reproducible path.)
        let device = Device::flex();
        let m = MlpConfig::new(3, 2).init(&device);
        let mut check = AllInitialized(true);
        burn::module::Module::visit(&m, &mut check);
        assert!(check.0);
    }

    #[test]
    fn seeded_init_is_a_function_of_the_stream_only() {
        let device = Device::flex();
        let x = Tensor::ones([1, 3], &device);
        let make = |seed| {
            let mut rng = onedemo_core::seed::Seeds::new(seed).rng("init");
            let m = super::seeded(MlpConfig::new(3, 2).init(&device), &mut rng);
            crate::convert::values(m.forward(x.clone()))
        };
        assert_eq!(make(1), make(1));
        assert_ne!(make(1), make(2));
    }
}
