//! Neural knowledge models on candle, each in its own module and file:
//!
//! - [`transformer`]: the masked role-value Transformer of LINK (Liu et al., RSS 2021),
//!   the paper's best encoder;
//! - [`nalp`]: NaLP (Guan et al., 2019), relatedness of all role-value pairs of a fact;
//! - [`tucker`]: TuckER+ — TuckER trained on the binary relations between the role-value
//!   entities of each instance, candidates scored by the mean of their binary scores.
//!
//! All three are trained by [`train::train`] (seeded, early stopping on the validation
//! split, resumable checkpoints), saved as safetensors weights beside a JSON file with the
//! hyper-parameters and schema ([`file`]), and answer the knowledge-model trait with batched
//! inference: the evidence sets of one information-gain decision are one forward pass.

pub mod adam;
pub mod average;
pub mod batch;
pub mod dense;
mod fast;
pub mod file;
pub mod init;
pub mod nalp;
pub mod norm;
pub mod train;
pub mod transformer;
pub mod tucker;

pub use file::{load, NetworkKind, NeuralFile};
pub use train::{train, TrainConfig, TrainReport, Validation};

#[derive(Debug, thiserror::Error)]
pub enum NeuralError {
    #[error("tensor error: {0}")]
    Candle(#[from] candle_core::Error),
    #[error("cannot read or write {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("model file {path}: {message}")]
    Format { path: String, message: String },
    #[error("weights {path} do not fit the model file: {message}")]
    Weights { path: String, message: String },
    #[error("training: {0}")]
    Training(String),
    #[error(transparent)]
    Knowledge(#[from] clarifind_core::KnowledgeError),
}

pub type Result<T> = std::result::Result<T, NeuralError>;

/// What every network provides to the shared training loop.
pub trait Network: clarifind_core::KnowledgeModel {
    /// One training example (a masked instance, a triple, a fact and its negatives).
    type Example: Clone + Send + Sync;

    /// The trainable parameters, by name (sorted, so initialisation and saving are stable).
    fn parameters(&self) -> Vec<(String, candle_core::Var)>;

    /// The training examples of some corpus instances.
    fn examples(&self, instances: &[&clarifind_core::corpus::Instance]) -> Vec<Self::Example>;

    /// The mean loss of a batch; `rng` drives dropout and negative sampling.
    fn loss(
        &self,
        batch: &[Self::Example],
        rng: &mut rand::rngs::StdRng,
    ) -> Result<candle_core::Tensor>;

    /// The mean loss of a batch and its gradient for every parameter. By default candle's
    /// autograd over [`Network::loss`]; a network may compute both by hand.
    fn loss_and_gradients(
        &self,
        batch: &[Self::Example],
        rng: &mut rand::rngs::StdRng,
    ) -> Result<(f64, candle_core::backprop::GradStore)> {
        let loss = self.loss(batch, rng)?;
        let value = f64::from(loss.to_scalar::<f32>()?);
        Ok((value, loss.backward()?))
    }
}

/// The variables of a map, sorted by name.
pub(crate) fn sorted_parameters(varmap: &candle_nn::VarMap) -> Vec<(String, candle_core::Var)> {
    let data = varmap.data().lock().map(|m| {
        let mut v: Vec<(String, candle_core::Var)> =
            m.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    });
    data.unwrap_or_default()
}

/// Maps a candle error into the trait's error type.
pub(crate) fn knowledge_error(
    model: &str,
    e: impl std::fmt::Display,
) -> clarifind_core::KnowledgeError {
    clarifind_core::KnowledgeError::Backend {
        model: model.to_string(),
        message: e.to_string(),
    }
}
