//! Where dialogue state lives between two requests: in this process (the default), or in
//! Redis so that several replicas serve one fleet.
//!
//! A stored session carries a version. An update names the version it read and is applied
//! only if that is still the stored one, so two concurrent answers to one session cannot
//! both apply: the second gets a conflict and changes nothing.

use clarifind_session::SessionState;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stored {
    pub version: u64,
    pub state: SessionState,
}

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("the session table is full ({0} open sessions); try again when some have finished or expired")]
    Full(usize),
    #[error("the session changed while this request was applied (another answer won); fetch it and answer again")]
    Conflict,
    #[error("no such session (unknown, or expired after {0} s without a request)")]
    NotFound(u64),
    #[error("the session store is unavailable: {0}")]
    Unavailable(String),
    #[error("a stored session is unreadable: {0}")]
    Corrupt(String),
}

pub enum Store {
    Memory(MemoryStore),
    Redis(RedisStore),
}

impl Store {
    pub fn kind(&self) -> &'static str {
        match self {
            Store::Memory(_) => "memory",
            Store::Redis(_) => "redis",
        }
    }

    pub async fn create(&self, id: &str, state: &SessionState) -> Result<Stored, StoreError> {
        match self {
            Store::Memory(m) => m.create(id, state),
            Store::Redis(r) => r.create(id, state).await,
        }
    }

    pub async fn get(&self, id: &str) -> Result<Stored, StoreError> {
        match self {
            Store::Memory(m) => m.get(id),
            Store::Redis(r) => r.get(id).await,
        }
    }

    /// Replaces the state if the stored version is still `read`; returns the new version.
    pub async fn update(
        &self,
        id: &str,
        read: u64,
        state: &SessionState,
    ) -> Result<Stored, StoreError> {
        match self {
            Store::Memory(m) => m.update(id, read, state),
            Store::Redis(r) => r.update(id, read, state).await,
        }
    }

    pub async fn delete(&self, id: &str) -> Result<bool, StoreError> {
        match self {
            Store::Memory(m) => Ok(m.delete(id)),
            Store::Redis(r) => r.delete(id).await,
        }
    }

    /// Open (unexpired) sessions.
    pub async fn count(&self) -> Result<usize, StoreError> {
        match self {
            Store::Memory(m) => Ok(m.count()),
            Store::Redis(r) => r.count().await,
        }
    }
}

/// Sessions in a map, each with its expiry; expired ones are dropped as they are met and
/// before a new one is counted against the cap.
pub struct MemoryStore {
    ttl: Duration,
    cap: usize,
    map: Mutex<HashMap<String, (Instant, Stored)>>,
}

impl MemoryStore {
    pub fn new(ttl: Duration, cap: usize) -> Self {
        Self {
            ttl,
            cap,
            map: Mutex::new(HashMap::new()),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<String, (Instant, Stored)>> {
        // A panic while holding the lock leaves plain data behind; keep serving it.
        self.map.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn create(&self, id: &str, state: &SessionState) -> Result<Stored, StoreError> {
        let now = Instant::now();
        let mut map = self.lock();
        if map.len() >= self.cap {
            map.retain(|_, (expiry, _)| *expiry > now);
            if map.len() >= self.cap {
                return Err(StoreError::Full(map.len()));
            }
        }
        let stored = Stored {
            version: 1,
            state: state.clone(),
        };
        map.insert(id.to_string(), (now + self.ttl, stored.clone()));
        Ok(stored)
    }

    fn get(&self, id: &str) -> Result<Stored, StoreError> {
        let now = Instant::now();
        let mut map = self.lock();
        match map.get_mut(id) {
            Some((expiry, s)) if *expiry > now => {
                *expiry = now + self.ttl;
                Ok(s.clone())
            }
            Some(_) => {
                map.remove(id);
                Err(StoreError::NotFound(self.ttl.as_secs()))
            }
            None => Err(StoreError::NotFound(self.ttl.as_secs())),
        }
    }

    fn update(&self, id: &str, read: u64, state: &SessionState) -> Result<Stored, StoreError> {
        let now = Instant::now();
        let mut map = self.lock();
        match map.get_mut(id) {
            Some((expiry, s)) if *expiry > now => {
                if s.version != read {
                    return Err(StoreError::Conflict);
                }
                *s = Stored {
                    version: read + 1,
                    state: state.clone(),
                };
                *expiry = now + self.ttl;
                Ok(s.clone())
            }
            _ => Err(StoreError::NotFound(self.ttl.as_secs())),
        }
    }

    fn delete(&self, id: &str) -> bool {
        let now = Instant::now();
        matches!(self.lock().remove(id), Some((expiry, _)) if expiry > now)
    }

    fn count(&self) -> usize {
        let now = Instant::now();
        let mut map = self.lock();
        map.retain(|_, (expiry, _)| *expiry > now);
        map.len()
    }
}

/// Sessions as Redis hashes `clarifind:session:<id>` with fields `version` and `state`
/// (JSON), expiring after the TTL (renewed by every request). Create and update are Lua
/// scripts, so the version check and the write are one atomic step.
pub struct RedisStore {
    conn: redis::aio::ConnectionManager,
    ttl: Duration,
    timeout: Duration,
}

const KEY_PREFIX: &str = "clarifind:session:";

const CREATE: &str = r"
if redis.call('EXISTS', KEYS[1]) == 1 then return 0 end
redis.call('HSET', KEYS[1], 'version', 1, 'state', ARGV[1])
redis.call('EXPIRE', KEYS[1], ARGV[2])
return 1";

const UPDATE: &str = r"
local v = redis.call('HGET', KEYS[1], 'version')
if not v then return -1 end
if tonumber(v) ~= tonumber(ARGV[1]) then return 0 end
redis.call('HSET', KEYS[1], 'version', tonumber(ARGV[1]) + 1, 'state', ARGV[2])
redis.call('EXPIRE', KEYS[1], ARGV[3])
return 1";

impl RedisStore {
    /// Connects to `url` (`redis://HOST:PORT`); fails if Redis cannot be reached now.
    pub async fn connect(url: &str, ttl: Duration) -> Result<Self, StoreError> {
        let client =
            redis::Client::open(url).map_err(|e| StoreError::Unavailable(format!("{url}: {e}")))?;
        let timeout = Duration::from_secs(2);
        let config = redis::aio::ConnectionManagerConfig::new()
            .set_connection_timeout(timeout)
            .set_response_timeout(timeout)
            .set_number_of_retries(1)
            .set_max_delay(200);
        let conn = tokio::time::timeout(
            timeout * 2,
            redis::aio::ConnectionManager::new_with_config(client, config),
        )
        .await
        .map_err(|_| StoreError::Unavailable(format!("{url}: no answer within {timeout:?}")))?
        .map_err(|e| StoreError::Unavailable(format!("{url}: {e}")))?;
        Ok(Self { conn, ttl, timeout })
    }

    fn key(id: &str) -> String {
        format!("{KEY_PREFIX}{id}")
    }

    fn ttl_secs(&self) -> u64 {
        self.ttl.as_secs().max(1)
    }

    /// Runs one Redis call with the store's deadline: a Redis that has gone away is a
    /// quick, clear 503, never a hang.
    async fn call<T>(
        &self,
        f: impl std::future::Future<Output = redis::RedisResult<T>>,
    ) -> Result<T, StoreError> {
        match tokio::time::timeout(self.timeout, f).await {
            Ok(Ok(v)) => Ok(v),
            Ok(Err(e)) => Err(StoreError::Unavailable(e.to_string())),
            Err(_) => Err(StoreError::Unavailable(format!(
                "no answer from Redis within {:?}",
                self.timeout
            ))),
        }
    }

    fn encode(state: &SessionState) -> Result<String, StoreError> {
        serde_json::to_string(state).map_err(|e| StoreError::Corrupt(e.to_string()))
    }

    async fn create(&self, id: &str, state: &SessionState) -> Result<Stored, StoreError> {
        let mut conn = self.conn.clone();
        let json = Self::encode(state)?;
        let script = redis::Script::new(CREATE);
        let mut inv = script.key(Self::key(id));
        inv.arg(json).arg(self.ttl_secs());
        let created: i64 = self.call(inv.invoke_async(&mut conn)).await?;
        if created != 1 {
            return Err(StoreError::Corrupt(format!("session id {id} is taken")));
        }
        Ok(Stored {
            version: 1,
            state: state.clone(),
        })
    }

    async fn get(&self, id: &str) -> Result<Stored, StoreError> {
        let mut conn = self.conn.clone();
        let key = Self::key(id);
        let mut pipe = redis::pipe();
        pipe.atomic()
            .hget(&key, "version")
            .hget(&key, "state")
            .expire(&key, self.ttl_secs() as i64)
            .ignore();
        let (version, state): (Option<u64>, Option<String>) =
            self.call(pipe.query_async(&mut conn)).await?;
        let (Some(version), Some(state)) = (version, state) else {
            return Err(StoreError::NotFound(self.ttl.as_secs()));
        };
        let state = serde_json::from_str(&state)
            .map_err(|e| StoreError::Corrupt(format!("session {id}: {e}")))?;
        Ok(Stored { version, state })
    }

    async fn update(
        &self,
        id: &str,
        read: u64,
        state: &SessionState,
    ) -> Result<Stored, StoreError> {
        let mut conn = self.conn.clone();
        let json = Self::encode(state)?;
        let script = redis::Script::new(UPDATE);
        let mut inv = script.key(Self::key(id));
        inv.arg(read).arg(json).arg(self.ttl_secs());
        let r: i64 = self.call(inv.invoke_async(&mut conn)).await?;
        match r {
            1 => Ok(Stored {
                version: read + 1,
                state: state.clone(),
            }),
            0 => Err(StoreError::Conflict),
            _ => Err(StoreError::NotFound(self.ttl.as_secs())),
        }
    }

    async fn delete(&self, id: &str) -> Result<bool, StoreError> {
        let mut conn = self.conn.clone();
        let n: i64 = self
            .call(redis::cmd("DEL").arg(Self::key(id)).query_async(&mut conn))
            .await?;
        Ok(n > 0)
    }

    async fn count(&self) -> Result<usize, StoreError> {
        let mut conn = self.conn.clone();
        let mut cursor: u64 = 0;
        let mut n = 0;
        loop {
            let (next, keys): (u64, Vec<String>) = self
                .call(
                    redis::cmd("SCAN")
                        .arg(cursor)
                        .arg("MATCH")
                        .arg(format!("{KEY_PREFIX}*"))
                        .arg("COUNT")
                        .arg(1000)
                        .query_async(&mut conn),
                )
                .await?;
            n += keys.len();
            if next == 0 {
                return Ok(n);
            }
            cursor = next;
        }
    }
}
