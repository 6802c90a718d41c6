//! Why plain parameter buffers do not fit a network: what a checkpoint or a
//! conversion between the burn and fused engines (ADR 0008–0010) reports
//! when the numbers belong to another architecture.

/// Parameters, Adam moments or a record that do not fit the network.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    /// Another number of parameter tensors.
    #[error("{given} parameter tensors given, the network has {expected}")]
    Count {
        /// Tensors given.
        given: usize,
        /// Tensors the network has.
        expected: usize,
    },
    /// A tensor of another size.
    #[error("parameter {index} {shape:?} needs {needed} values, {given} given")]
    Length {
        /// Its position in the network's parameter order.
        index: usize,
        /// Its shape in the network.
        shape: Vec<usize>,
        /// Values it needs.
        needed: usize,
        /// Values given.
        given: usize,
    },
    /// Another number of Adam moment tensors.
    #[error("{given} moment tensors for {layers} layers")]
    MomentCount {
        /// Moment tensors given.
        given: usize,
        /// Layers of the network.
        layers: usize,
    },
    /// Adam moments of another layer's size.
    #[error("moments do not fit a {input} × {output} layer")]
    MomentShape {
        /// The layer's inputs.
        input: usize,
        /// Its outputs.
        output: usize,
    },
    /// Not (weight, bias) pairs.
    #[error("{0} tensors are not (weight, bias) pairs")]
    NotPairs(usize),
    /// A pair that is not a linear layer.
    #[error("shapes {weight:?}, {bias:?} are not a linear layer")]
    NotLinear {
        /// The weight's shape.
        weight: Vec<usize>,
        /// The bias's shape.
        bias: Vec<usize>,
    },
    /// Layers whose sizes do not chain.
    #[error("consecutive layers do not connect")]
    Disconnected,
    /// The network's parts do not fit together (e.g. an actor's heads).
    #[error("{0}")]
    Structure(&'static str),
    /// burn could not read the record (its message).
    #[error("{0}")]
    Record(String),
}
