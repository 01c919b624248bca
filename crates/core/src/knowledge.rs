//! The knowledge-model trait: the one thing the engine knows about a backend.

use crate::distribution::{Distribution, DistributionError};
use crate::evidence::Evidence;
use crate::schema::{Schema, TypeId};

#[derive(Debug, thiserror::Error)]
pub enum KnowledgeError {
    #[error("model '{model}' cannot predict type '{query}'")]
    UnsupportedQuery { model: String, query: String },
    #[error("model '{model}' returned {got} distributions for {asked} evidence sets")]
    BatchMismatch {
        model: String,
        asked: usize,
        got: usize,
    },
    #[error("model '{model}' produced an invalid distribution: {source}")]
    Distribution {
        model: String,
        #[source]
        source: DistributionError,
    },
    #[error("model '{model}' failed: {message}")]
    Backend { model: String, message: String },
    #[error(
        "model '{model}' cannot choose its own questions (policy 'model-chosen' needs an LLM)"
    )]
    UnsupportedPolicy { model: String },
}

/// A source of semantic knowledge: for each evidence set of a batch, a probability
/// distribution over the values of `query`.
///
/// The batch is the unit of work because one information-gain decision asks for dozens
/// of hypothetical evidence sets at once; a neural backend answers them in one forward
/// pass, an LLM backend reuses its prompt prefix.
pub trait KnowledgeModel: Send + Sync {
    /// A short name for tables and logs ("cooccur", "transformer", "llm:smollm2").
    fn name(&self) -> String;

    fn schema(&self) -> &Schema;

    /// The confidence threshold theta that suits this model (0.65 for the custom encoders
    /// in the paper, 0.99 for LLMs). Callers may override it.
    fn default_threshold(&self) -> f64 {
        0.65
    }

    /// One distribution per evidence set, over the values of `query`, in schema order.
    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError>;

    /// Whether the answer depends on the evidence at all. A baseline that always says the
    /// same (the majority value) does not, so asking it questions measures nothing.
    fn reads_evidence(&self) -> bool {
        true
    }

    /// Whether the model can choose its own clarifying questions
    /// ([`KnowledgeModel::own_question`]; the paper's "Clar" variants of LLMs). Callers
    /// ask this instead of reading the model's name.
    fn chooses_questions(&self) -> bool {
        false
    }

    /// For models that choose their own clarifying questions: given the evidence, the
    /// query being predicted and the types that may still be asked, the type to ask now or
    /// `None` to predict. Models without that ability return `UnsupportedPolicy`. (The
    /// engine's own choice, by information gain, is `clarify::choose_question`.)
    fn own_question(
        &self,
        _evidence: &Evidence,
        _query: TypeId,
        _candidates: &[TypeId],
    ) -> Result<Option<TypeId>, KnowledgeError> {
        Err(KnowledgeError::UnsupportedPolicy { model: self.name() })
    }

    /// The most values this model can put in one distribution (an LLM scores at most 26
    /// option letters); `None` for no limit. Types with more values are never asked of it
    /// as a query (see `clarify::MAX_HYPOTHETICAL_ANSWERS`).
    fn max_query_values(&self) -> Option<usize> {
        None
    }

    /// Convenience for a single evidence set.
    fn distribution(
        &self,
        evidence: &Evidence,
        query: TypeId,
    ) -> Result<Distribution, KnowledgeError> {
        let mut out = self.distributions(std::slice::from_ref(evidence), query)?;
        if out.len() != 1 {
            return Err(KnowledgeError::BatchMismatch {
                model: self.name(),
                asked: 1,
                got: out.len(),
            });
        }
        Ok(out.remove(0))
    }
}
