//! One sensor channel: what a sample does to the true value (bias, noise,
//! quantization), the delay line, the dropout hold and the sample schedule.

use crate::noise::{self, Draws, GAUSSIAN_BOUND};
use rand_chacha::ChaCha12Rng;

/// The longest delay line, in samples (a typo guard; 10,000 samples are
/// 100 s at 10 ms).
pub const MAX_DELAY: i32 = 10_000;

/// The most samples one channel may take in one communication step, so that
/// an absurd step (or period) is refused at once instead of blocking the master.
pub const MAX_SAMPLES_PER_STEP: f64 = 1e6;

/// A sample instant counts as reached by a step that ends at most this
/// fraction of the period before it, so that round-off in the master's time
/// (t = 0.1 + 0.2) does not put a sample into the next step.
pub const SAMPLE_TOLERANCE: f64 = 1e-6;

/// A channel's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// Standard deviation of the white Gaussian noise, per sample.
    pub sigma: f64,
    /// Constant offset added to the true value.
    pub bias: f64,
    /// Quantization step (0: none).
    pub resolution: f64,
    /// Delay in samples.
    pub delay: i32,
    /// Sample period (s).
    pub period: f64,
    /// Probability that a sample is lost (the output holds the last one).
    pub dropout: f64,
}

impl Default for Parameters {
    /// A perfect sensor sampled every 10 ms.
    fn default() -> Self {
        Parameters { sigma: 0.0, bias: 0.0, resolution: 0.0, delay: 0, period: 0.01, dropout: 0.0 }
    }
}

impl Parameters {
    /// The measurement of the true value `x` with the standard normal `z`:
    /// x + bias + sigma z, rounded to the nearest multiple of the resolution
    /// (halves away from zero).
    pub fn measure(&self, x: f64, z: f64) -> f64 {
        quantize(x + self.bias + self.sigma * z, self.resolution)
    }

    /// Whether a measurement of `x` could overflow to infinity (each term
    /// at its largest: the Gaussian is bounded, the rounding adds at most a
    /// step).
    pub fn may_overflow(&self, x: f64) -> bool {
        !(x.abs() + self.bias.abs() + GAUSSIAN_BOUND * self.sigma + self.resolution < f64::MAX / 2.0)
    }
}

/// `m` rounded to the nearest multiple of `step` (`step` = 0: `m`). Where
/// m / step reaches 2^52 the multiples are finer than the doubles near m and
/// `m` is returned.
pub fn quantize(m: f64, step: f64) -> f64 {
    let n = m / step;
    if step > 0.0 && n.abs() < 4_503_599_627_370_496.0 {
        n.round() * step
    } else {
        m
    }
}

/// A channel's parameters, input and state.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub p: Parameters,
    /// The true value (the input), held over a communication step.
    pub input: f64,
    /// What the channel outputs: the last sample delivered.
    pub output: f64,
    /// The index of the next sample (sample k is at start + k period); 0
    /// before initialization.
    pub next: u64,
    /// The last `delay` measurements, the oldest at `head` (empty before
    /// initialization and without delay).
    pub line: Vec<f64>,
    pub head: usize,
    /// This channel's stream, at the draws of sample `next`.
    pub rng: ChaCha12Rng,
}

impl Channel {
    pub fn new(input: f64, seed: i32, index: usize) -> Channel {
        let mut c = Channel {
            p: Parameters::default(),
            input,
            output: input,
            next: 0,
            line: Vec::new(),
            head: 0,
            rng: noise::generator(seed, index, 0),
        };
        c.output = c.first_measurement(seed, index);
        c
    }

    /// Sample 0's measurement of the current input, without taking it: what
    /// the output will be after initialization (never dropped, no delay yet).
    pub fn first_measurement(&self, seed: i32, index: usize) -> f64 {
        let d = noise::draw(&mut noise::generator(seed, index, 0));
        self.p.measure(self.input, d.gaussian)
    }

    /// Take sample 0 at the start time: the output is its measurement, and
    /// the delay line is full of it (until `delay` samples have been taken,
    /// the delayed output is the first measurement).
    pub fn start(&mut self, seed: i32, index: usize) {
        self.rng = noise::generator(seed, index, 0);
        let d = noise::draw(&mut self.rng);
        let m = self.p.measure(self.input, d.gaussian);
        self.line.clear();
        self.line.resize(self.p.delay as usize, m);
        self.head = 0;
        self.output = m;
        self.next = 1;
    }

    /// How many samples a step from the start time `start` to `t_end` takes
    /// (those at start + k period <= t_end, with the tolerance, not yet
    /// taken), as f64 so that an absurd step cannot overflow the count.
    pub fn samples_due(&self, start: f64, t_end: f64) -> f64 {
        let last = ((t_end - start) / self.p.period + SAMPLE_TOLERANCE).floor();
        (last + 1.0 - self.next as f64).max(0.0)
    }

    /// Take `n` samples of the (held) input.
    pub fn take(&mut self, n: u64) {
        for _ in 0..n {
            let Draws { gaussian, uniform } = noise::draw(&mut self.rng);
            let m = self.p.measure(self.input, gaussian);
            let delivered = match self.line.get_mut(self.head) {
                Some(oldest) => {
                    let delayed = std::mem::replace(oldest, m);
                    self.head = (self.head + 1) % self.line.len();
                    delayed
                }
                None => m,
            };
            if !(uniform < self.p.dropout) {
                self.output = delivered;
            }
            self.next += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantization_rounds_to_the_nearest_step() {
        assert_eq!(quantize(0.26, 0.1), 0.30000000000000004);
        assert_eq!(quantize(-0.26, 0.5), -0.5);
        assert_eq!(quantize(0.25, 0.5), 0.5);
        assert_eq!(quantize(0.24, 0.5), 0.0);
        assert_eq!(quantize(1.234, 0.0), 1.234);
        // Steps below the doubles' resolution leave the value.
        assert_eq!(quantize(1e300, 1e-300), 1e300);
        assert_eq!(quantize(1.0, 5e-324), 1.0);
    }

    #[test]
    fn the_overflow_bound_holds_at_its_edge() {
        let p = Parameters { sigma: 1e307, ..Parameters::default() };
        assert!(!p.may_overflow(1.0));
        assert!(p.measure(1.0, GAUSSIAN_BOUND).is_finite());
        let p = Parameters { sigma: 1e308, ..Parameters::default() };
        assert!(p.may_overflow(0.0));
    }

    fn channel(p: Parameters) -> Channel {
        let mut c = Channel::new(0.0, 5, 0);
        c.p = p;
        c.start(5, 0);
        c
    }

    #[test]
    fn a_delay_of_d_samples_outputs_the_measurement_d_samples_back() {
        let mut c = channel(Parameters { delay: 3, ..Parameters::default() });
        let mut seen = vec![c.output];
        for k in 1..=8 {
            c.input = k as f64;
            c.take(1);
            seen.push(c.output);
        }
        // Sample k measures k (sample 0 measured 0); with delay 3 the output at k is max(k - 3, 0).
        assert_eq!(seen, [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn without_delay_the_output_is_the_current_measurement() {
        let mut c = channel(Parameters::default());
        for k in 1..=3 {
            c.input = k as f64;
            c.take(1);
            assert_eq!(c.output, k as f64);
        }
    }

    #[test]
    fn samples_due_count_the_instants_up_to_the_step_end() {
        let c = channel(Parameters { period: 0.1, ..Parameters::default() });
        assert_eq!(c.samples_due(0.0, 0.05), 0.0);
        assert_eq!(c.samples_due(0.0, 0.1), 1.0);
        // 0.1 + 0.2 = 0.30000000000000004, and the sample at 0.3 is due at 0.3 - tiny.
        assert_eq!(c.samples_due(0.0, 0.3 - 1e-12), 3.0);
        assert_eq!(c.samples_due(0.0, 0.35), 3.0);
        assert_eq!(c.samples_due(1.0, 1.0 + 0.25), 2.0);
        assert_eq!(c.samples_due(0.0, 1e300), 1e301);
    }

    #[test]
    fn dropout_one_holds_the_first_sample_and_zero_drops_none() {
        let mut c = channel(Parameters { dropout: 1.0, ..Parameters::default() });
        c.input = 7.0;
        c.take(100);
        assert_eq!(c.output, 0.0);
        let mut c = channel(Parameters { dropout: 0.0, ..Parameters::default() });
        c.input = 7.0;
        c.take(100);
        assert_eq!(c.output, 7.0);
    }
}
