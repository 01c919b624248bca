//! `clarifind serve`: the HTTP/JSON dialogue service (`clarifind_server`).

use anyhow::{Context, Result};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Knowledge model, as for `ask`. Default: the shipped model.
    #[arg(long)]
    pub model: Option<String>,
    /// Address to listen on; port 0 picks a free one (printed as `listening on ...`).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Where dialogue state lives: `memory`, or `redis://HOST:PORT` to share it between
    /// replicas.
    #[arg(long, default_value = "memory")]
    pub sessions: String,
    /// Seconds a session lives without a request.
    #[arg(long, default_value_t = 900)]
    pub ttl: u64,
    /// Most open sessions in memory; beyond, new sessions get 503.
    #[arg(long, default_value_t = 10_000)]
    pub max_sessions: usize,
    /// Largest request body in bytes.
    #[arg(long, default_value_t = 16 * 1024)]
    pub max_body: usize,
    /// Longest description in characters.
    #[arg(long, default_value_t = 500)]
    pub max_description: usize,
}

pub fn run(args: ServeArgs) -> Result<()> {
    // Structured logs on stderr, one line per request with its id (RUST_LOG to change).
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
    let model = crate::models::load(args.model.as_deref())?;
    let vectors = crate::models::word_vectors()?;
    match &vectors {
        Some(_) => {
            tracing::info!("word vectors loaded: unknown words back off to the nearest class")
        }
        None => tracing::info!(
            "no word vectors (scripts/fetch-glove.sh): unknown words back off through WordNet only"
        ),
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(async move {
        let store = clarifind_server::open_store(
            &args.sessions,
            Duration::from_secs(args.ttl),
            args.max_sessions,
        )
        .await?;
        let limits = clarifind_server::Limits {
            max_body: args.max_body,
            max_description: args.max_description,
            ..clarifind_server::Limits::default()
        };
        let mut state = clarifind_server::AppState::new(model, store, limits)?;
        // Loaded once for every request: a service meets the same words `ask` does.
        if let Some(v) = vectors {
            state = state.with_word_vectors(v);
        }
        let state = Arc::new(state);
        clarifind_server::serve(state, args.addr)
            .await
            .with_context(|| format!("cannot serve on {}", args.addr))
    })
}
