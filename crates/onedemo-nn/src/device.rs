//! Choosing the CPU backend at run time (burn 0.22 has no backend type
//! parameter: the device decides). See docs/adr/0003-burn-flex-backend.md.

use burn::prelude::*;

/// The CPU backends this crate can run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CpuBackend {
    /// burn's pure-Rust `flex` backend: the default.
    #[default]
    Flex,
    /// burn's deprecated `ndarray` backend, for comparison (cargo feature `ndarray`).
    NdArray,
}

/// The requested backend is not compiled in.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the {0:?} backend is not in this build; rebuild onedemo-nn with `--features ndarray`")]
pub struct BackendUnavailable(pub CpuBackend);

/// A device of `backend`; with `autodiff`, one whose tensors record gradients.
pub fn cpu_device(backend: CpuBackend, autodiff: bool) -> Result<Device, BackendUnavailable> {
    let device = match backend {
        CpuBackend::Flex => Device::flex(),
        #[cfg(feature = "ndarray")]
        #[allow(deprecated)] // the comparison is the point of the feature
        CpuBackend::NdArray => Device::ndarray(),
        #[cfg(not(feature = "ndarray"))]
        CpuBackend::NdArray => return Err(BackendUnavailable(backend)),
    };
    Ok(if autodiff { device.autodiff() } else { device })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flex_is_always_available() {
        let d = cpu_device(CpuBackend::Flex, true).expect("flex");
        let t: Tensor<1> = Tensor::ones([3], &d);
        assert_eq!(t.sum().into_scalar::<f32>(), 3.0);
        #[cfg(not(feature = "ndarray"))]
        assert_eq!(
            cpu_device(CpuBackend::NdArray, false),
            Err(BackendUnavailable(CpuBackend::NdArray))
        );
        #[cfg(feature = "ndarray")]
        assert!(cpu_device(CpuBackend::NdArray, false).is_ok());
    }
}
