//! Polyak averaging (Polyak & Juditsky, 1992), in its exponential form: a moving average
//! of the weights Adam visits, step by step. With a constant learning rate the weights of
//! one epoch and the next differ by a draw from the minibatch noise (the Transformer's
//! validation location HIT@1 went 0.52 → 0.41 → 0.53 over three epochs), and the final
//! fit, which cannot be validated, keeps whatever its last epoch drew. The average over
//! about an epoch of steps sits in the middle of that wandering.
//!
//! The sums start at zero and are divided by `1 - decay^t`, as Adam corrects its moments,
//! so that after `t` steps the average is a proper weighted mean of the `t` weights seen
//! (the initial weights get no share). Like [`crate::adam::Adam`] the sums are plain
//! tensors so that a checkpoint holds them and a resumed run averages as an uninterrupted
//! one does.

use crate::{NeuralError, Result};
use candle_core::{Tensor, Var};
use std::collections::HashMap;

pub struct WeightAverage {
    params: Vec<(String, Var)>,
    sums: Vec<Tensor>,
    /// Each step's weight in the sum is `1 - decay`; the last `1 / (1 - decay)` steps
    /// carry about two thirds of the average.
    pub decay: f64,
    /// Updates so far.
    pub steps: usize,
}

impl WeightAverage {
    pub fn new(params: Vec<(String, Var)>, decay: f64) -> Result<Self> {
        if !(decay > 0.0 && decay < 1.0) {
            return Err(NeuralError::Training(format!(
                "the weight average's decay must lie between 0 and 1 (exclusive), not {decay}"
            )));
        }
        let sums = params
            .iter()
            .map(|(_, p)| p.as_tensor().zeros_like())
            .collect::<candle_core::Result<Vec<_>>>()?;
        Ok(Self {
            params,
            sums,
            decay,
            steps: 0,
        })
    }

    /// Adds the current weights (call after each optimiser step).
    pub fn update(&mut self) -> Result<()> {
        for (i, (_, p)) in self.params.iter().enumerate() {
            let sum = ((&self.sums[i] * self.decay)? + (p.as_tensor() * (1.0 - self.decay))?)?;
            self.sums[i] = sum.detach();
        }
        self.steps += 1;
        Ok(())
    }

    /// The averaged weights by parameter name; the current weights before any update.
    pub fn averaged(&self) -> Result<HashMap<String, Tensor>> {
        let correction = 1.0 - self.decay.powi(self.steps.min(i32::MAX as usize) as i32);
        self.params
            .iter()
            .zip(&self.sums)
            .map(|((name, p), sum)| {
                let t = if self.steps == 0 {
                    p.as_tensor().detach().copy()?
                } else {
                    (sum / correction)?
                };
                Ok((name.clone(), t))
            })
            .collect()
    }

    /// The sums, named `average.<param>`, for a checkpoint.
    pub fn state(&self) -> HashMap<String, Tensor> {
        self.params
            .iter()
            .zip(&self.sums)
            .map(|((name, _), s)| (format!("average.{name}"), s.clone()))
            .collect()
    }

    /// Restores sums written by [`WeightAverage::state`] after `steps` updates.
    pub fn restore(&mut self, state: &HashMap<String, Tensor>, steps: usize) -> Result<()> {
        for (i, (name, p)) in self.params.iter().enumerate() {
            let key = format!("average.{name}");
            let x = state
                .get(&key)
                .ok_or_else(|| NeuralError::Training(format!("checkpoint lacks {key}")))?;
            if x.dims() != p.as_tensor().dims() {
                return Err(NeuralError::Training(format!(
                    "checkpoint {key} has shape {:?}, expected {:?}",
                    x.dims(),
                    p.as_tensor().dims()
                )));
            }
            self.sums[i] = x.clone();
        }
        self.steps = steps;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;

    fn scalar(v: f32) -> Var {
        Var::from_tensor(&Tensor::new(&[v], &Device::Cpu).unwrap()).unwrap()
    }

    fn value(avg: &WeightAverage) -> f32 {
        avg.averaged().unwrap()["w"].to_vec1::<f32>().unwrap()[0]
    }

    /// Decay 0.5, weights 1 then 3: sums 0.5, then 0.25 + 1.5 = 1.75; corrected by
    /// 1 - 0.25 = 0.75: 7/3, the mean of 1 and 3 weighted 1/3 and 2/3.
    #[test]
    fn the_average_is_a_bias_corrected_moving_mean() {
        let w = scalar(5.0);
        let mut avg = WeightAverage::new(vec![("w".into(), w.clone())], 0.5).unwrap();
        assert_eq!(value(&avg), 5.0, "before any step: the weights themselves");
        w.set(&Tensor::new(&[1f32], &Device::Cpu).unwrap()).unwrap();
        avg.update().unwrap();
        assert!(
            (value(&avg) - 1.0).abs() < 1e-6,
            "one step: that step's weights"
        );
        w.set(&Tensor::new(&[3f32], &Device::Cpu).unwrap()).unwrap();
        avg.update().unwrap();
        assert!((value(&avg) - 7.0 / 3.0).abs() < 1e-6, "{}", value(&avg));
        // The weights themselves are left as Adam moved them.
        assert_eq!(w.as_tensor().to_vec1::<f32>().unwrap(), vec![3.0]);
    }

    #[test]
    fn restored_sums_continue_the_same_average_and_bad_ones_are_refused() {
        let w = scalar(2.0);
        let mut a = WeightAverage::new(vec![("w".into(), w.clone())], 0.9).unwrap();
        a.update().unwrap();
        let mut b = WeightAverage::new(vec![("w".into(), w.clone())], 0.9).unwrap();
        b.restore(&a.state(), a.steps).unwrap();
        w.set(&Tensor::new(&[4f32], &Device::Cpu).unwrap()).unwrap();
        a.update().unwrap();
        b.update().unwrap();
        assert_eq!(value(&a), value(&b));
        let err = b.restore(&HashMap::new(), 1).unwrap_err().to_string();
        assert!(err.contains("average.w"), "{err}");
        for decay in [0.0, 1.0, -0.5, f64::NAN] {
            assert!(WeightAverage::new(vec![("w".into(), w.clone())], decay).is_err());
        }
    }
}
