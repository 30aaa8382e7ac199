//! The power-gain reward (docs/decisions.md#reward): the ratio of the farm's and the baseline's
//! mean power over the last few agent steps, minus one.

use std::collections::VecDeque;

/// The last `len` agent-step mean powers of the controlled and the baseline farm.
#[derive(Debug, Clone, PartialEq)]
pub struct RewardWindow {
    len: usize,
    farm: VecDeque<f64>,
    base: VecDeque<f64>,
}

impl RewardWindow {
    /// An empty window of `len` (≥ 1) entries.
    pub fn new(len: usize) -> Self {
        assert!(len >= 1, "a reward window holds at least one step");
        Self {
            len,
            farm: VecDeque::with_capacity(len),
            base: VecDeque::with_capacity(len),
        }
    }

    /// Add one agent step's mean farm and baseline powers (W), dropping the oldest.
    pub fn push(&mut self, farm: f64, base: f64) {
        if self.farm.len() == self.len {
            self.farm.pop_front();
            self.base.pop_front();
        }
        self.farm.push_back(farm);
        self.base.push_back(base);
    }

    /// r = mean(farm) / mean(base) − 1 (a ratio of window means, not a mean of ratios);
    /// 0 when the window is empty or the baseline produced nothing.
    pub fn reward(&self) -> f64 {
        let n = self.farm.len() as f64;
        if n == 0.0 {
            return 0.0;
        }
        let f = self.farm.iter().sum::<f64>() / n;
        let b = self.base.iter().sum::<f64>() / n;
        gain(f, b)
    }
}

/// The power gain of a farm over its baseline, `farm / base − 1` (both means, or both sums, of
/// the same steps: a ratio of means, not a mean of ratios); 0 if the baseline made nothing.
pub fn gain(farm: f64, base: f64) -> f64 {
    if base > 0.0 {
        farm / base - 1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_of_means_over_the_last_entries() {
        let mut w = RewardWindow::new(3);
        for (f, b) in [(1.0, 1.0), (2.0, 1.0), (3.0, 1.0), (6.0, 2.0)] {
            w.push(f, b);
        }
        // Window holds (2,1), (3,1), (6,2): 11/3 over 4/3.
        assert!((w.reward() - (11.0 / 4.0 - 1.0)).abs() < 1e-15);
    }
}
