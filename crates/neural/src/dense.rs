//! Dense f32 kernels on plain slices for the Transformer's hand-written forward and backward
//! pass ([`crate::fast`]): matrix products over the `gemm` crate (the kernels candle itself
//! calls), and the row-wise pieces around them (bias, ReLU, layer norm, softmax).
//!
//! Why by hand: the network is small (4 to 8 tokens a row, d = 200), so candle's generic
//! ops, each a fresh allocation and a strided pass, cost more than the arithmetic; and only
//! the mask token's output is read, which a generic encoder cannot exploit. The products,
//! where the time is, still go through `gemm`.

use gemm::Parallelism;

/// A read-only matrix view: element (i, j) is `data[i * rs + j * cs]`.
#[derive(Clone, Copy)]
pub struct Mat<'a> {
    data: &'a [f32],
    rows: usize,
    cols: usize,
    rs: usize,
    cs: usize,
}

impl<'a> Mat<'a> {
    /// A row-major `rows × cols` matrix.
    pub fn new(data: &'a [f32], rows: usize, cols: usize) -> Self {
        assert!(
            data.len() >= rows * cols,
            "matrix of {rows}×{cols} over {} numbers",
            data.len()
        );
        Self {
            data,
            rows,
            cols,
            rs: cols,
            cs: 1,
        }
    }

    /// The transpose, without copying.
    pub fn t(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            rs: self.cs,
            cs: self.rs,
            ..self
        }
    }
}

/// How many threads the products use; 1 below the size where splitting pays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Threads(pub usize);

impl Threads {
    /// rayon's pool size (`RAYON_NUM_THREADS`), as candle uses.
    pub fn from_env() -> Self {
        Self(rayon::current_num_threads().max(1))
    }

    fn for_product(self, m: usize, n: usize, k: usize) -> Parallelism {
        // Below about a million multiply-adds the fork-join costs more than it saves.
        if self.0 > 1 && m * n * k >= 1 << 20 {
            Parallelism::Rayon(self.0)
        } else {
            Parallelism::None
        }
    }
}

/// `out = a · b`, or `out += a · b` when `accumulate`; `out` is row-major `a.rows × b.cols`.
pub fn matmul(out: &mut [f32], a: Mat, b: Mat, accumulate: bool, threads: Threads) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(k, b.rows, "inner dimensions {k} and {}", b.rows);
    assert!(out.len() >= m * n, "output of {m}×{n} over {}", out.len());
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            out[..m * n].fill(0.0);
        }
        return;
    }
    // The largest index each view reads, so that the unsafe call stays inside the slices.
    let last = |x: &Mat| (x.rows - 1) * x.rs + (x.cols - 1) * x.cs;
    assert!(last(&a) < a.data.len() && last(&b) < b.data.len());
    // SAFETY: every index gemm touches is (i·rs + j·cs) with i, j inside the views' shapes,
    // bounded above by the asserts; `out` holds m·n row-major numbers and is borrowed
    // mutably, so it aliases neither input.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            out.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.data.as_ptr(),
            a.cs as isize,
            a.rs as isize,
            b.data.as_ptr(),
            b.cs as isize,
            b.rs as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            threads.for_product(m, n, k),
        )
    }
}

/// `y = x · Wᵀ + b` for a linear layer stored as candle stores it (`W` is `out × in`).
pub fn linear(x: &[f32], rows: usize, w: &[f32], b: &[f32], threads: Threads) -> Vec<f32> {
    let (outs, ins) = (b.len(), w.len() / b.len().max(1));
    if rows <= FEW_ROWS {
        return linear_few_rows(x, rows, w, b, ins);
    }
    let mut y = Vec::with_capacity(rows * outs);
    for _ in 0..rows {
        y.extend_from_slice(b);
    }
    matmul(
        &mut y,
        Mat::new(x, rows, ins),
        Mat::new(w, outs, ins).t(),
        true,
        threads,
    );
    y
}

/// Up to this many rows, a linear layer is dot products over the weights as stored:
/// gemm would first repack the whole weight matrix, which costs more than the product.
const FEW_ROWS: usize = 4;

/// `y = x · Wᵀ + b` row by row: each weight row is read once and met by every input row.
fn linear_few_rows(x: &[f32], rows: usize, w: &[f32], b: &[f32], ins: usize) -> Vec<f32> {
    let outs = b.len();
    assert!(x.len() >= rows * ins && w.len() >= outs * ins);
    let mut y = vec![0.0; rows * outs];
    for (o, (wo, bo)) in w.chunks_exact(ins).zip(b).enumerate() {
        for r in 0..rows {
            y[r * outs + o] = bo + dot(&x[r * ins..(r + 1) * ins], wo);
        }
    }
    y
}

/// Column sums of a row-major `rows × cols` matrix, added into `out` (a bias gradient).
pub fn add_column_sums(out: &mut [f32], x: &[f32], cols: usize) {
    for row in x.chunks_exact(cols) {
        for (o, v) in out.iter_mut().zip(row) {
            *o += v;
        }
    }
}

/// Layer normalisation over rows of `x` in place, keeping what the backward pass needs:
/// the normalised rows `x̂` and each row's 1/σ.
pub struct Normalised {
    pub xhat: Vec<f32>,
    pub rstd: Vec<f32>,
}

pub fn layer_norm(x: &mut [f32], d: usize, gamma: &[f32], beta: &[f32], eps: f32) -> Normalised {
    let rows = x.len() / d;
    let mut xhat = vec![0.0; x.len()];
    let mut rstd = vec![0.0; rows];
    for (r, (row, h)) in x
        .chunks_exact_mut(d)
        .zip(xhat.chunks_exact_mut(d))
        .enumerate()
    {
        let mean = sum(row) / d as f32;
        for (hj, x) in h.iter_mut().zip(row.iter()) {
            *hj = x - mean;
        }
        let var = dot(h, h) / d as f32;
        let s = 1.0 / (var + eps).sqrt();
        rstd[r] = s;
        for j in 0..d {
            h[j] *= s;
            row[j] = h[j] * gamma[j] + beta[j];
        }
    }
    Normalised { xhat, rstd }
}

/// The backward pass of [`layer_norm`]: from `dy`, accumulates dγ and dβ and returns dx:
/// dx = (1/σ) (g − mean(g) − x̂ · mean(g ⊙ x̂)) with g = dy ⊙ γ.
pub fn layer_norm_backward(
    dy: &[f32],
    n: &Normalised,
    gamma: &[f32],
    dgamma: &mut [f32],
    dbeta: &mut [f32],
) -> Vec<f32> {
    let d = gamma.len();
    let mut dx = vec![0.0; dy.len()];
    for (r, ((dyr, h), dxr)) in dy
        .chunks_exact(d)
        .zip(n.xhat.chunks_exact(d))
        .zip(dx.chunks_exact_mut(d))
        .enumerate()
    {
        let (mut mg, mut mgx) = (0.0f32, 0.0f32);
        for j in 0..d {
            dgamma[j] += dyr[j] * h[j];
            dbeta[j] += dyr[j];
            let g = dyr[j] * gamma[j];
            mg += g;
            mgx += g * h[j];
        }
        mg /= d as f32;
        mgx /= d as f32;
        for j in 0..d {
            dxr[j] = n.rstd[r] * (dyr[j] * gamma[j] - mg - h[j] * mgx);
        }
    }
    dx
}

/// Σ aᵢ bᵢ in eight independent partial sums, so that the compiler can keep them in one
/// vector register (a single running sum is a dependency chain it may not reorder).
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    acc.iter().sum::<f32>() + tail
}

/// Σ aᵢ, as [`dot`] does.
pub fn sum(a: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let c = a.chunks_exact(8);
    let tail: f32 = c.remainder().iter().sum();
    for x in c {
        for i in 0..8 {
            acc[i] += x[i];
        }
    }
    acc.iter().sum::<f32>() + tail
}

/// Softmax of a short row in place.
pub fn softmax(row: &mut [f32]) {
    let max = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    for v in row.iter_mut() {
        *v = (*v - max).exp();
        sum += *v;
    }
    for v in row.iter_mut() {
        *v /= sum;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_of_views_match_the_definition() {
        // a = [[1, 2, 3], [4, 5, 6]], b = [[1, 0], [0, 1], [1, 1]]: a·b = [[4, 5], [10, 11]].
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let b = [1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let mut out = [0.0; 4];
        matmul(
            &mut out,
            Mat::new(&a, 2, 3),
            Mat::new(&b, 3, 2),
            false,
            Threads(1),
        );
        assert_eq!(out, [4.0, 5.0, 10.0, 11.0]);
        // aᵀ·a is 3×3; its (0, 2) entry is 1·3 + 4·6 = 27; accumulating adds it again.
        let mut g = [1.0; 9];
        matmul(
            &mut g,
            Mat::new(&a, 2, 3).t(),
            Mat::new(&a, 2, 3),
            true,
            Threads(1),
        );
        assert_eq!(g[2], 28.0);
        assert_eq!(g[8], 1.0 + 9.0 + 36.0);
    }

    #[test]
    fn few_row_layers_equal_the_product() {
        // 3 rows of 9 inputs, 5 outputs: the dot-product path against gemm's.
        let x: Vec<f32> = (0..27).map(|i| (i as f32 * 0.37).sin()).collect();
        let w: Vec<f32> = (0..45).map(|i| (i as f32 * 0.11).cos()).collect();
        let b = [0.1, -0.2, 0.3, 0.0, 0.5];
        let few = linear(&x, 3, &w, &b, Threads(1));
        let mut many = Vec::new();
        for _ in 0..3 {
            many.extend_from_slice(&b);
        }
        matmul(
            &mut many,
            Mat::new(&x, 3, 9),
            Mat::new(&w, 5, 9).t(),
            true,
            Threads(1),
        );
        for (a, c) in few.iter().zip(&many) {
            assert!((a - c).abs() < 1e-5, "{a} vs {c}");
        }
    }

    #[test]
    fn linear_layers_read_weights_as_out_by_in() {
        // W = [[1, 1], [0, 2], [3, 0]] (3 outputs of 2 inputs), b = (0, 1, 2), x = (1, 2).
        let y = linear(
            &[1.0, 2.0],
            1,
            &[1.0, 1.0, 0.0, 2.0, 3.0, 0.0],
            &[0.0, 1.0, 2.0],
            Threads(1),
        );
        assert_eq!(y, vec![3.0, 5.0, 5.0]);
    }

    #[test]
    fn layer_norm_backward_matches_finite_differences() {
        let x0 = [0.3f32, -1.2, 2.0, 0.7];
        let gamma = [1.0, 0.5, -2.0, 1.5];
        let beta = [0.1, 0.0, 0.2, -0.3];
        let dy = [0.2, -0.4, 1.0, 0.3];
        // L = Σ dy ⊙ LN(x): its gradient is what the backward pass returns for dy.
        let loss = |x: &[f32]| -> f64 {
            let mut y = x.to_vec();
            layer_norm(&mut y, 4, &gamma, &beta, 1e-5);
            y.iter().zip(&dy).map(|(a, b)| f64::from(a * b)).sum()
        };
        let mut y = x0.to_vec();
        let n = layer_norm(&mut y, 4, &gamma, &beta, 1e-5);
        let (mut dg, mut db) = ([0.0; 4], [0.0; 4]);
        let dx = layer_norm_backward(&dy, &n, &gamma, &mut dg, &mut db);
        for j in 0..4 {
            let h = 1e-3;
            let (mut up, mut down) = (x0, x0);
            up[j] += h;
            down[j] -= h;
            let numeric = (loss(&up) - loss(&down)) / (2.0 * f64::from(h));
            assert!(
                (numeric - f64::from(dx[j])).abs() < 1e-3,
                "{j}: {numeric} vs {}",
                dx[j]
            );
        }
        assert_eq!(db, dy);
    }

    #[test]
    fn dot_and_sum_count_every_element() {
        // 19 elements: two full chunks of eight and a tail of three.
        let a: Vec<f32> = (1..=19).map(|i| i as f32).collect();
        let ones = vec![1.0; 19];
        assert_eq!(sum(&a), 190.0);
        assert_eq!(dot(&a, &ones), 190.0);
        // Σ i² for i = 1..19 = 19·20·39/6 = 2470.
        assert_eq!(dot(&a, &a), 2470.0);
    }

    #[test]
    fn softmax_is_a_distribution_in_order() {
        let mut r = [1.0, 2.0, 3.0];
        softmax(&mut r);
        assert!((r.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(r[0] < r[1] && r[1] < r[2]);
        // e / (1 + e + e²) for the middle entry.
        let e = std::f32::consts::E;
        assert!((r[1] - e / (1.0 + e + e * e)).abs() < 1e-6);
    }
}
