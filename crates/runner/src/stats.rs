//! Streaming summary statistics: mean, standard deviation and 95% confidence
//! half-width, with memory independent of the episode count.

/// Welford's running mean and variance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Running {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Running {
    /// Adds one value (non-finite values are skipped).
    pub fn push(&mut self, x: f64) {
        if !x.is_finite() {
            return;
        }
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// The statistics of both samples together (Chan et al.'s pairwise update).
    pub fn merge(&self, other: &Running) -> Running {
        if self.n == 0 {
            return *other;
        }
        if other.n == 0 {
            return *self;
        }
        let n = self.n + other.n;
        let d = other.mean - self.mean;
        let mean = self.mean + d * other.n as f64 / n as f64;
        let m2 = self.m2 + other.m2 + d * d * (self.n as f64 * other.n as f64) / n as f64;
        Running { n, mean, m2 }
    }

    /// How many values.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The mean (NaN when empty).
    pub fn mean(&self) -> f64 {
        if self.n == 0 { f64::NAN } else { self.mean }
    }

    /// The sample standard deviation (NaN below two values).
    pub fn std(&self) -> f64 {
        if self.n < 2 { f64::NAN } else { (self.m2 / (self.n - 1) as f64).sqrt() }
    }

    /// Half-width of the 95% confidence interval of the mean (Student t).
    pub fn ci95(&self) -> f64 {
        if self.n < 2 { f64::NAN } else { t95(self.n - 1) * self.std() / (self.n as f64).sqrt() }
    }
}

/// The two-sided 95% quantile of Student's t with `df` degrees of freedom.
pub fn t95(df: u64) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => TABLE[(df - 1) as usize],
        31..=60 => 2.042 - (df - 30) as f64 * (2.042 - 2.000) / 30.0,
        61..=120 => 2.000 - (df - 60) as f64 * (2.000 - 1.980) / 60.0,
        _ => 1.960,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_std_ci_of_a_known_sample() {
        let mut r = Running::default();
        for x in [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0] {
            r.push(x);
        }
        assert!((r.mean() - 5.0).abs() < 1e-15);
        // Sample variance 32 / 7.
        assert!((r.std() - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert!((r.ci95() - 2.365 * r.std() / 8f64.sqrt()).abs() < 1e-12);
        assert!(Running::default().mean().is_nan());
        // Merging two halves equals pushing all.
        let (mut a, mut b) = (Running::default(), Running::default());
        for x in [2.0, 4.0, 4.0] {
            a.push(x);
        }
        for x in [4.0, 5.0, 5.0, 7.0, 9.0] {
            b.push(x);
        }
        let m = a.merge(&b);
        assert_eq!(m.count(), 8);
        assert!((m.mean() - r.mean()).abs() < 1e-12 && (m.std() - r.std()).abs() < 1e-12);
    }
}
