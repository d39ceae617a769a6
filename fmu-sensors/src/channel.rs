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

/// The samples a step takes: `count` of them from index `from`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Due {
    pub from: f64,
    pub count: f64,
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

    /// The samples a step from t to t_end takes (start: the start time;
    /// instants start + k period <= t_end, with the tolerance): from the
    /// next one not taken, or, when the instance's time has moved more than
    /// a sample past it (a restored state with another time), from the first
    /// instant after t: samples before t were in no step of this instance.
    /// As f64, so that an absurd step cannot overflow the count.
    pub fn due(&self, start: f64, t: f64, t_end: f64) -> Due {
        let index = |time: f64| ((time - start) / self.p.period + SAMPLE_TOLERANCE).floor();
        let (next, first_after_t) = (self.next as f64, index(t) + 1.0);
        let from = if first_after_t > next + 1.0 { first_after_t } else { next };
        Due { from, count: (index(t_end) + 1.0 - from).max(0.0) }
    }

    /// Continue at sample `from` (at or after `next`), skipping the draws
    /// of the samples before it.
    pub fn skip_to(&mut self, from: u64, seed: i32, index: usize) {
        if from > self.next {
            self.next = from;
            self.rng = noise::generator(seed, index, from);
        }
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
            self.next = self.next.saturating_add(1);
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
    fn a_step_takes_the_instants_up_to_its_end() {
        let c = channel(Parameters { period: 0.1, ..Parameters::default() });
        let count = |t: f64, t_end: f64| c.due(0.0, t, t_end).count;
        assert_eq!(count(0.0, 0.05), 0.0);
        assert_eq!(count(0.0, 0.1), 1.0);
        // 0.1 + 0.2 = 0.30000000000000004, and the sample at 0.3 is due at 0.3 - tiny.
        assert_eq!(count(0.0, 0.3 - 1e-12), 3.0);
        assert_eq!(count(0.0, 0.35), 3.0);
        assert_eq!(c.due(1.0, 1.0, 1.25).count, 2.0);
        assert_eq!(count(0.0, 1e300), 1e301);
        // A step from a time within one sample of the next is taken from the next sample; one
        // from further on (a restored state's time) from the first instant after its start.
        assert_eq!(c.due(0.0, 0.15, 0.25), Due { from: 1.0, count: 2.0 });
        assert_eq!(c.due(0.0, 1.0, 1.05), Due { from: 11.0, count: 0.0 });
        assert_eq!(c.due(0.0, 1.0, 1.25), Due { from: 11.0, count: 2.0 });
        assert_eq!(c.due(0.0, 1e300, 1e300 + 0.1).count, 0.0);
    }

    #[test]
    fn skipping_ahead_draws_what_the_skipped_samples_would_have_left() {
        let p = Parameters { sigma: 1.0, ..Parameters::default() };
        let (mut all, mut skipped) = (channel(p), channel(p));
        all.take(7);
        skipped.skip_to(6, 5, 0);
        skipped.take(2);
        // Both at sample 8 now, with sample 7's measurement out; and on from there alike.
        assert_eq!((skipped.next, skipped.output), (all.next, all.output));
        all.take(3);
        skipped.take(3);
        assert_eq!(skipped, all);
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
