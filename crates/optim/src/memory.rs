//! The limited-memory inverse-Hessian approximation and its two-loop recursion
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Algorithm 7.4).

/// Dot product `a . b`, summed in 8 interleaved partial sums (so that the compiler can vectorise
/// it; the order of summation is fixed, so the result is deterministic).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0_f64; 8];
    let (ac, bc) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ac
        .remainder()
        .iter()
        .zip(bc.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ac.zip(bc) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// Euclidean norm `||a||_2`.
#[inline]
pub(crate) fn norm2(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Infinity norm `max_i |a_i|`.
#[inline]
pub(crate) fn norm_inf(a: &[f64]) -> f64 {
    a.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// Ring buffer of the last `m` curvature pairs `(s_i, y_i)` with `rho_i = 1 / (s_i . y_i)`.
///
/// Storage `2 m n + 2 m` floats, allocated once.
#[derive(Debug)]
pub(crate) struct Memory {
    n: usize,
    capacity: usize,
    s: Vec<f64>,
    y: Vec<f64>,
    rho: Vec<f64>,
    alpha: Vec<f64>,
    /// Slot of the oldest pair.
    start: usize,
    len: usize,
    /// `gamma = s.y / y.y` of the newest pair (the scaling of `H_0 = gamma I`, N&W eq. 7.20).
    gamma: f64,
}

impl Memory {
    pub(crate) fn new(n: usize, capacity: usize) -> Self {
        Self {
            n,
            capacity,
            s: vec![0.0; capacity * n],
            y: vec![0.0; capacity * n],
            rho: vec![0.0; capacity],
            alpha: vec![0.0; capacity],
            start: 0,
            len: 0,
            gamma: 1.0,
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    pub(crate) fn clear(&mut self) {
        self.start = 0;
        self.len = 0;
        self.gamma = 1.0;
    }

    /// Stores the pair `(s, y)` with `sy = s . y > 0` (the caller checks the curvature condition),
    /// dropping the oldest pair when full. Cost `O(n)`.
    pub(crate) fn push(&mut self, s: &[f64], y: &[f64], sy: f64) {
        if self.capacity == 0 {
            return;
        }
        let slot = if self.len < self.capacity {
            let slot = (self.start + self.len) % self.capacity;
            self.len += 1;
            slot
        } else {
            let slot = self.start;
            self.start = (self.start + 1) % self.capacity;
            slot
        };
        let n = self.n;
        self.s[slot * n..(slot + 1) * n].copy_from_slice(s);
        self.y[slot * n..(slot + 1) * n].copy_from_slice(y);
        self.rho[slot] = 1.0 / sy;
        self.gamma = sy / dot(y, y);
    }

    /// Computes `d = -H g` by the two-loop recursion, where `H` is the L-BFGS inverse-Hessian
    /// approximation built from the stored pairs on `H_0 = gamma I` (`d = -g` when empty).
    /// Cost `4 m n + O(n)` flops, no allocation.
    pub(crate) fn direction(&mut self, g: &[f64], d: &mut [f64]) {
        let n = self.n;
        d.copy_from_slice(g);
        // First loop: newest to oldest.
        for k in (0..self.len).rev() {
            let slot = (self.start + k) % self.capacity;
            let s = &self.s[slot * n..(slot + 1) * n];
            let y = &self.y[slot * n..(slot + 1) * n];
            let a = self.rho[slot] * dot(s, d);
            self.alpha[slot] = a;
            d.iter_mut().zip(y).for_each(|(q, yi)| *q -= a * yi);
        }
        if self.len > 0 {
            let gamma = self.gamma;
            d.iter_mut().for_each(|q| *q *= gamma);
        }
        // Second loop: oldest to newest.
        for k in 0..self.len {
            let slot = (self.start + k) % self.capacity;
            let s = &self.s[slot * n..(slot + 1) * n];
            let y = &self.y[slot * n..(slot + 1) * n];
            let b = self.rho[slot] * dot(y, d);
            let c = self.alpha[slot] - b;
            d.iter_mut().zip(s).for_each(|(r, si)| *r += c * si);
        }
        d.iter_mut().for_each(|v| *v = -*v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense BFGS inverse update `H+ = (I - rho s y^T) H (I - rho y s^T) + rho s s^T`
    /// (N&W eq. 6.17), the obviously-correct reference for the two-loop recursion.
    fn dense_h(n: usize, pairs: &[(Vec<f64>, Vec<f64>)]) -> Vec<f64> {
        let (s, y) = pairs.last().unwrap();
        let gamma = dot(s, y) / dot(y, y);
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            h[i * n + i] = gamma;
        }
        for (s, y) in pairs {
            let rho = 1.0 / dot(s, y);
            let mut v = vec![0.0; n * n]; // V = I - rho y s^T
            for i in 0..n {
                for j in 0..n {
                    v[i * n + j] = f64::from(u8::from(i == j)) - rho * y[i] * s[j];
                }
            }
            // H <- V^T H V + rho s s^T
            let mut hv = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    hv[i * n + j] = (0..n).map(|k| h[i * n + k] * v[k * n + j]).sum();
                }
            }
            for i in 0..n {
                for j in 0..n {
                    h[i * n + j] = (0..n).map(|k| v[k * n + i] * hv[k * n + j]).sum::<f64>()
                        + rho * s[i] * s[j];
                }
            }
        }
        h
    }

    #[test]
    fn two_loop_matches_dense_bfgs_update_and_ring_buffer_drops_oldest() {
        let n = 5;
        let mut state = 12345u64;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        let mut pairs = Vec::new();
        for _ in 0..7 {
            let s: Vec<f64> = (0..n).map(|_| rnd()).collect();
            // y = A s with A SPD (diagonally dominant) so s.y > 0.
            let y: Vec<f64> = (0..n)
                .map(|i| (3.0 + i as f64) * s[i] + 0.3 * s[(i + 1) % n])
                .collect();
            assert!(dot(&s, &y) > 0.0);
            pairs.push((s, y));
        }
        let mut mem = Memory::new(n, 3);
        for (s, y) in &pairs {
            mem.push(s, y, dot(s, y));
        }
        assert_eq!(mem.len(), 3);
        let g: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let mut d = vec![0.0; n];
        mem.direction(&g, &mut d);
        let h = dense_h(n, &pairs[4..]);
        for i in 0..n {
            let want: f64 = -(0..n).map(|j| h[i * n + j] * g[j]).sum::<f64>();
            assert!(
                (d[i] - want).abs() < 1e-12 * (1.0 + want.abs()),
                "{i}: {} vs {want}",
                d[i]
            );
        }
        mem.clear();
        mem.direction(&g, &mut d);
        assert_eq!(d, g.iter().map(|v| -v).collect::<Vec<_>>());
    }
}
