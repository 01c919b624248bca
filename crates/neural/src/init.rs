//! Seeded parameter initialisation. candle's CPU initialisers draw from the thread RNG,
//! which would make two trainings with the same seed differ; every parameter is therefore
//! overwritten here from one `StdRng`, in name order.

use crate::Result;
use candle_core::{Tensor, Var};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal, Uniform};

/// How one parameter starts.
#[derive(Debug, Clone, Copy)]
pub enum Init {
    Normal(f64),
    Uniform(f64),
    Constant(f64),
}

/// The usual choice by name: layer norms 1 and 0, biases 0, embeddings N(0, 1/√d),
/// weight matrices U(±1/√fan_in) (PyTorch's default for linear layers).
pub fn default_rule(name: &str, dims: &[usize]) -> Init {
    let last = name.rsplit('.').next().unwrap_or(name);
    if name.contains("norm") {
        return Init::Constant(if last == "weight" { 1.0 } else { 0.0 });
    }
    if last.ends_with("bias") {
        return Init::Constant(0.0);
    }
    let fan_in = dims.last().copied().unwrap_or(1).max(1) as f64;
    if name.contains("emb") {
        Init::Normal(1.0 / fan_in.sqrt())
    } else {
        Init::Uniform(1.0 / fan_in.sqrt())
    }
}

/// Overwrites every parameter from a generator seeded with `seed`.
pub fn initialise(
    params: &[(String, Var)],
    seed: u64,
    rule: &dyn Fn(&str, &[usize]) -> Init,
) -> Result<()> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut sorted: Vec<&(String, Var)> = params.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    for (name, var) in sorted {
        let dims = var.as_tensor().dims().to_vec();
        let n: usize = dims.iter().product();
        let values: Vec<f32> = match rule(name, &dims) {
            Init::Normal(std) => {
                let d = Normal::new(0.0, std.max(1e-12)).map_err(|e| {
                    crate::NeuralError::Training(format!("bad init for {name}: {e}"))
                })?;
                (0..n).map(|_| d.sample(&mut rng) as f32).collect()
            }
            Init::Uniform(a) => {
                let d = Uniform::new_inclusive(-a, a);
                (0..n).map(|_| d.sample(&mut rng) as f32).collect()
            }
            Init::Constant(c) => vec![c as f32; n],
        };
        var.set(&Tensor::from_vec(values, dims, var.device())?)?;
    }
    Ok(())
}

/// Dropout with a mask from our own generator (candle's uses the thread RNG).
pub fn dropout(x: &Tensor, p: f64, rng: &mut StdRng) -> Result<Tensor> {
    if p <= 0.0 {
        return Ok(x.clone());
    }
    let n = x.elem_count();
    let keep = 1.0 - p;
    let u = Uniform::new(0.0f64, 1.0);
    let mask: Vec<f32> = (0..n)
        .map(|_| {
            if u.sample(rng) < keep {
                (1.0 / keep) as f32
            } else {
                0.0
            }
        })
        .collect();
    let mask = Tensor::from_vec(mask, x.dims(), x.device())?;
    Ok(x.mul(&mask)?)
}
