//! Draws from a fit's uncertainty: N parameter sets from the multivariate
//! normal N(θ̂, Σ), θ = θ̂ + L·z with L·Lᵀ = Σ (nalgebra's Cholesky; a
//! semi-definite Σ, e.g. zero, through its eigen-decomposition) and z
//! standard normal (rand_distr's `StandardNormal` on [`Draws`], ChaCha12
//! seeded: the same seed gives the same draws on every platform and in
//! every version; a test pins the first draws).

use super::Uncertainty;
use crate::num::MinMax;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// The generator of the draws: ChaCha with 12 rounds (rand_chacha), whose
/// stream is fixed by its algorithm and seed. rand's `StdRng` is documented
/// as free to change between rand versions, which would change what a
/// `--seed` flies; this one cannot. (rand 0.8's `StdRng` is this very
/// generator, so the draws of earlier seeds are unchanged.)
pub type Draws = rand_chacha::ChaCha12Rng;

/// The generator of the draws for `seed` (`fly --monte-carlo --seed S`).
pub fn draws(seed: u64) -> Draws {
    Draws::seed_from_u64(seed)
}

impl Uncertainty {
    /// A factor L with L·Lᵀ = Σ: Cholesky when Σ is positive definite, else
    /// from the eigen-decomposition with negative rounding clipped to zero.
    pub fn factor(&self) -> DMatrix<f64> {
        let n = self.names.len();
        let s = DMatrix::from_fn(n, n, |i, j| self.cov[i][j]);
        if let Some(c) = s.clone().cholesky() {
            return c.l();
        }
        let e = s.symmetric_eigen();
        let mut l = e.eigenvectors.clone();
        for j in 0..n {
            let r = e.eigenvalues[j].fmax(0.0).sqrt();
            for i in 0..n {
                l[(i, j)] *= r;
            }
        }
        l
    }

    /// `n` draws from N(mean, cov) with the generator seeded by `seed`.
    pub fn sample(&self, n: usize, seed: u64) -> Vec<Vec<f64>> {
        let l = self.factor();
        let k = self.names.len();
        let mut rng = draws(seed);
        let mut z = vec![0.0; k];
        (0..n)
            .map(|_| {
                for zi in z.iter_mut() {
                    *zi = StandardNormal.sample(&mut rng);
                }
                (0..k)
                    .map(|i| self.mean[i] + (0..k).map(|j| l[(i, j)] * z[j]).sum::<f64>())
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_generator_of_the_draws_gives_the_same_first_numbers_in_every_version() {
        // Measured once: a rand or rand_chacha upgrade that changes the
        // stream of a seed (and so what `--seed` flies) fails here.
        use rand::RngCore;
        let mut g = draws(1);
        let first: Vec<u64> = (0..4).map(|_| g.next_u64()).collect();
        assert_eq!(first, PINNED_U64, "{first:?}");
    }

    #[test]
    fn the_first_standard_normal_draws_of_a_seed_are_pinned() {
        // The whole path of a draw, generator and normal law (rand_distr's
        // ziggurat): the numbers a seed's first run is drawn from.
        let u = Uncertainty::new("thrust-speed", &["k"], &[0.0], vec![vec![1.0]]).unwrap();
        // (To 1e-12: the law's exp may differ in the last bit by platform.)
        let z: Vec<f64> = u.sample(4, 1).into_iter().map(|r| r[0]).collect();
        for (a, b) in z.iter().zip(PINNED_NORMAL) {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{z:?}");
        }
    }

    /// `draws(1).next_u64()`, four times.
    const PINNED_U64: [u64; 4] = [
        17971643333364160609,
        12751046405260142922,
        7894741264938617306,
        3238990930839348691,
    ];
    /// The first four standard normal draws of seed 1.
    const PINNED_NORMAL: [f64; 4] = [
        1.6636271298814513,
        0.740667540660361,
        -0.12714211781873225,
        -0.613180441250226,
    ];

    #[test]
    fn draws_have_the_fits_mean_and_covariance() {
        let cov = vec![vec![4.0, -1.2], vec![-1.2, 1.0]];
        let u = Uncertainty::new("thrust-speed", &["k", "k1"], &[10.0, -3.0], cov.clone()).unwrap();
        let n = 20_000;
        let x = u.sample(n, 7);
        let m: Vec<f64> = (0..2)
            .map(|j| x.iter().map(|r| r[j]).sum::<f64>() / n as f64)
            .collect();
        assert!(
            (m[0] - 10.0).abs() < 0.05 && (m[1] + 3.0).abs() < 0.03,
            "{m:?}"
        );
        for a in 0..2 {
            for b in 0..2 {
                let c =
                    x.iter().map(|r| (r[a] - m[a]) * (r[b] - m[b])).sum::<f64>() / (n - 1) as f64;
                assert!(
                    (c - cov[a][b]).abs() < 0.05 * 2.0,
                    "cov[{a}][{b}] = {c}, want {}",
                    cov[a][b]
                );
            }
        }
        // Same seed, same draws.
        assert_eq!(u.sample(5, 7), x[..5].to_vec());
    }

    #[test]
    fn zero_and_singular_covariances_sample_without_failing() {
        let u = Uncertainty::new("thrust-speed", &["k"], &[2.0], vec![vec![0.0]]).unwrap();
        assert!(u.sample(10, 1).iter().all(|x| x[0] == 2.0));
        // Perfectly correlated: rank one.
        let u = Uncertainty::new(
            "thrust-speed",
            &["a", "b"],
            &[0.0, 0.0],
            vec![vec![1.0, 1.0], vec![1.0, 1.0]],
        )
        .unwrap();
        for x in u.sample(100, 3) {
            assert!((x[0] - x[1]).abs() < 1e-12);
        }
    }
}
