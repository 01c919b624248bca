//! clarifind's engine: schema, evidence, the knowledge-model trait, informative
//! clarification and the iterative room-then-location dialogue.
//!
//! Nothing here knows about any backend: the engine sees only [`KnowledgeModel`].

pub mod clarify;
pub mod corpus;
pub mod dialogue;
pub mod distribution;
pub mod evidence;
pub mod knowledge;
pub mod metrics;
pub mod one_of;
pub mod schema;

pub use clarify::{AnswerPrior, Gain, Policy};
pub use dialogue::{
    Answer, Dialogue, DialogueConfig, DialogueError, DialogueState, Phase, Prediction, Question,
    Said, Stage, Step,
};
pub use distribution::{entropy, Distribution};
pub use evidence::{Evidence, Origin};
pub use knowledge::{KnowledgeError, KnowledgeModel};
pub use one_of::OneOfMixture;
pub use schema::{Feature, Schema, SchemaError, TypeId, ValueId};
