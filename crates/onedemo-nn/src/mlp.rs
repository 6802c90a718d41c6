//! A multilayer perceptron with a configurable depth, width and activation.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;

/// The hidden-layer nonlinearity.
#[derive(Config, Debug, Copy, PartialEq, Eq)]
pub enum Activation {
    /// max(0, x) (the paper's choice everywhere).
    Relu,
    /// tanh(x).
    Tanh,
}

/// Configuration of an [`Mlp`].
#[derive(Config, Debug)]
pub struct MlpConfig {
    /// Input size.
    pub input: usize,
    /// Output size.
    pub output: usize,
    /// Width of each hidden layer.
    #[config(default = 32)]
    pub hidden: usize,
    /// Number of hidden layers (the paper: 3).
    #[config(default = 3)]
    pub layers: usize,
    /// Hidden nonlinearity.
    #[config(default = "Activation::Relu")]
    pub activation: Activation,
}

/// `layers` hidden layers of `hidden` units, then a linear output layer.
#[derive(Module, Debug)]
pub struct Mlp {
    hidden: Vec<Linear>,
    output: Linear,
    #[module(skip)]
    activation: Activation,
}

impl MlpConfig {
    /// Builds the network with burn's default initialisation.
    pub fn init(&self, device: &Device) -> Mlp {
        let mut hidden = Vec::with_capacity(self.layers);
        let mut width = self.input;
        for _ in 0..self.layers {
            hidden.push(LinearConfig::new(width, self.hidden).init(device));
            width = self.hidden;
        }
        crate::init::materialized(Mlp {
            hidden,
            output: LinearConfig::new(width, self.output).init(device),
            activation: self.activation,
        })
    }
}

impl Mlp {
    /// `[batch, input]` → `[batch, output]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let mut x = x;
        for layer in &self.hidden {
            x = layer.forward(x);
            x = match self.activation {
                Activation::Relu => burn::tensor::activation::relu(x),
                Activation::Tanh => x.tanh(),
            };
        }
        self.output.forward(x)
    }

    /// The hidden nonlinearity.
    pub fn activation(&self) -> Activation {
        self.activation
    }

    /// The layers as plain numbers, input first (for [`onedemo_core::mlp_policy`]).
    pub fn dense_layers(&self) -> Vec<onedemo_core::mlp_policy::DenseLayer> {
        self.hidden
            .iter()
            .chain(std::iter::once(&self.output))
            .map(dense_layer)
            .collect()
    }
}

/// A burn `Linear` (weight `[input, output]`) as a [`DenseLayer`](onedemo_core::mlp_policy::DenseLayer).
pub fn dense_layer(layer: &Linear) -> onedemo_core::mlp_policy::DenseLayer {
    let [input, output] = layer.weight.val().dims();
    onedemo_core::mlp_policy::DenseLayer {
        input,
        output,
        weights: crate::convert::values(layer.weight.val()),
        bias: layer
            .bias
            .as_ref()
            .map_or_else(|| vec![0.0; output], |b| crate::convert::values(b.val())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes() {
        let device = Device::flex();
        let mlp = MlpConfig::new(5, 3).with_layers(2).init(&device);
        let y = mlp.forward(Tensor::zeros([7, 5], &device));
        assert_eq!(y.dims(), [7, 3]);
    }
}
