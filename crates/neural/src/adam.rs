//! Adam with global gradient-norm clipping, its moments kept as plain tensors so that a
//! checkpoint can hold them (candle-nn's optimisers keep theirs private, which would make
//! resumed training differ from uninterrupted training).

use crate::Result;
use candle_core::backprop::GradStore;
use candle_core::{Tensor, Var};
use std::collections::HashMap;

pub struct Adam {
    params: Vec<(String, Var)>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    /// Steps taken so far (for bias correction).
    pub t: usize,
    pub lr: f64,
    beta1: f64,
    beta2: f64,
    eps: f64,
    /// Largest global L2 norm of the gradient; larger gradients are scaled down to it.
    clip: f64,
}

impl Adam {
    pub fn new(params: Vec<(String, Var)>, lr: f64, clip: f64) -> Result<Self> {
        let m = params
            .iter()
            .map(|(_, p)| p.as_tensor().zeros_like())
            .collect::<candle_core::Result<Vec<_>>>()?;
        let v = m.clone();
        Ok(Self {
            params,
            m,
            v,
            t: 0,
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            clip,
        })
    }

    /// One update; returns the gradient norm before clipping.
    pub fn step(&mut self, grads: &GradStore) -> Result<f64> {
        let mut sq = 0f64;
        for (_, p) in &self.params {
            if let Some(g) = grads.get(p.as_tensor()) {
                sq += g.sqr()?.sum_all()?.to_scalar::<f32>()? as f64;
            }
        }
        let norm = sq.sqrt();
        let scale = if self.clip > 0.0 && norm > self.clip {
            self.clip / norm
        } else {
            1.0
        };
        self.t += 1;
        let t = self.t as i32;
        let bc1 = 1.0 - self.beta1.powi(t);
        let bc2 = 1.0 - self.beta2.powi(t);
        for (i, (_, p)) in self.params.iter().enumerate() {
            let Some(g) = grads.get(p.as_tensor()) else {
                continue;
            };
            // Detached: the moments must not keep each step's graph alive.
            let g = g.detach().affine(scale, 0.0)?;
            let m = ((&self.m[i] * self.beta1)? + (&g * (1.0 - self.beta1))?)?;
            let v = ((&self.v[i] * self.beta2)? + (g.sqr()? * (1.0 - self.beta2))?)?;
            let mhat = (&m / bc1)?;
            let vhat = (&v / bc2)?;
            let update = (mhat / (vhat.sqrt()? + self.eps)?)?;
            p.set(&(p.as_tensor() - (update * self.lr)?)?)?;
            self.m[i] = m.detach();
            self.v[i] = v.detach();
        }
        Ok(norm)
    }

    /// The moments, named `adam_m.<param>` and `adam_v.<param>`, for a checkpoint.
    pub fn state(&self) -> HashMap<String, Tensor> {
        let mut out = HashMap::new();
        for (i, (name, _)) in self.params.iter().enumerate() {
            out.insert(format!("adam_m.{name}"), self.m[i].clone());
            out.insert(format!("adam_v.{name}"), self.v[i].clone());
        }
        out
    }

    /// Restores moments written by [`Adam::state`].
    pub fn restore(&mut self, state: &HashMap<String, Tensor>, t: usize) -> Result<()> {
        for (i, (name, p)) in self.params.iter().enumerate() {
            for (prefix, slot) in [("adam_m", &mut self.m[i]), ("adam_v", &mut self.v[i])] {
                let key = format!("{prefix}.{name}");
                let x = state.get(&key).ok_or_else(|| {
                    crate::NeuralError::Training(format!("checkpoint lacks {key}"))
                })?;
                if x.dims() != p.as_tensor().dims() {
                    return Err(crate::NeuralError::Training(format!(
                        "checkpoint {key} has shape {:?}, expected {:?}",
                        x.dims(),
                        p.as_tensor().dims()
                    )));
                }
                *slot = x.clone();
            }
        }
        self.t = t;
        Ok(())
    }
}
