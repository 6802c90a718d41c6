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

/// The values of a tensor, row-major.
pub fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .unwrap_or_default()
}
