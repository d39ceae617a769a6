//! AuvSensors: the AUV's five sensors as an FMI 2.0 and 3.0 co-simulation
//! FMU between the plant and the controller. Each channel (depth, depth
//! rate, pitch, pitch rate, speed) samples its true value periodically and
//! outputs a measurement with bias, white Gaussian noise, quantization, a
//! delay in samples and dropouts (a lost sample holds the last value).
//!
//! Sampling: sample k of a channel is at start + k period. Sample 0 is taken
//! at fmi2ExitInitializationMode from the inputs set before it; a
//! communication step from t to t + h takes every sample in (t, t + h] (an
//! instant up to a millionth of the period past t + h included) from the
//! input as it was set before the step (held over it, as a co-simulation
//! FMU sees it). The outputs change only at samples: no output depends on
//! an input directly, so the FMU breaks the plant-controller loop.
//!
//! Determinism: channel i draws from ChaCha12 stream i keyed by `seed`, a
//! fixed three 64-bit words per sample (whatever the parameters), so sample
//! k's noise is a function of (seed, channel, k) alone; the FMU state holds
//! each channel's next sample index (the stream's position), its delay line
//! and its held output, so a restored state continues with the same noise.

pub mod channel;
pub mod noise;

use channel::{Channel, MAX_DELAY, MAX_SAMPLES_PER_STEP};
use fmi_export::{
    export_fmu, field, model_info, DecodeError, Experiment, FmuModel, ModelError, ParameterSet, ParameterValue,
    StateReader, StateWriter, Table, Variable,
};

/// The channels, in the order of their value references: the true values
/// are the inputs of these names (the plant's outputs), the measurements the
/// outputs `<name>_measured` (for the controller's inputs of these names).
pub const CHANNELS: [&str; 5] = ["y_e", "dy_e", "theta", "omega_z1", "v"];

/// The sensor noise of an ordinary AUV, per sample (`sensors-typical`):
/// pressure-sensor depth 0.05 m, depth rate 0.02 m/s, AHRS pitch 0.1 deg and
/// pitch rate 0.1 deg/s, DVL speed 0.02 m/s, in the table's units.
pub const TYPICAL_SIGMAS: [f64; 5] = [0.05, 0.02, 0.1 * DEG, 0.1 * DEG, 0.02];

const DEG: f64 = std::f64::consts::PI / 180.0;

#[derive(Debug, Clone, PartialEq)]
pub struct AuvSensors {
    /// Selects the noise: the same seed gives the same bits on every run and platform.
    pub seed: i32,
    pub channels: [Channel; 5],
    /// The start time, from which the sample instants count.
    pub start_time: f64,
}

impl Default for AuvSensors {
    /// Perfect sensors sampled every 10 ms, at rest at the surface at 30 m/s.
    fn default() -> Self {
        let seed = 1;
        let inputs = [0.0, 0.0, 0.0, 0.0, 30.0];
        AuvSensors { seed, channels: std::array::from_fn(|i| Channel::new(inputs[i], seed, i)), start_time: 0.0 }
    }
}

/// One channel's rows of the table: its input, its output and its six
/// parameters (value references: input 1 + i, output 11 + i, parameters
/// 30 + 10 i to 35 + 10 i; the seed is 80, after them all, so that the
/// initial dependencies are in the same order by index and by value reference).
macro_rules! channel_rows {
    ($t:ident, $i:literal, $name:literal, $unit:literal, $what:literal) => {
        $t.input($name, 1 + $i, $unit, concat!("True ", $what, " (from the plant)"), field!(channels[$i].input));
        $t.output(
            concat!($name, "_measured"),
            11 + $i,
            $unit,
            concat!("Measured ", $what, " (to the controller's ", $name, "): the last sample delivered"),
            &[],
            |m| m.channels[$i].output,
        )
        .initially(&[
            $name,
            concat!("bias_", $name),
            concat!("resolution_", $name),
            "seed",
            concat!("sigma_", $name),
        ]);
        $t.parameter(
            concat!("sigma_", $name),
            30 + 10 * $i,
            $unit,
            concat!("Standard deviation of the white Gaussian noise on ", $what, ", per sample"),
            field!(channels[$i].p.sigma),
        )
        .range(Some(0.0), None);
        $t.parameter(
            concat!("bias_", $name),
            31 + 10 * $i,
            $unit,
            concat!("Constant bias added to ", $what),
            field!(channels[$i].p.bias),
        );
        $t.parameter(
            concat!("resolution_", $name),
            32 + 10 * $i,
            $unit,
            concat!("Quantization step of ", $what, ": the nearest multiple is output (0 = none)"),
            field!(channels[$i].p.resolution),
        )
        .range(Some(0.0), None);
        $t.integer_parameter(
            concat!("delay_", $name),
            33 + 10 * $i,
            concat!(
                "Delay of ",
                $what,
                " in samples: sample k outputs the measurement of sample k - delay (before that, sample 0's)"
            ),
            field!(channels[$i].p.delay),
        )
        .range(Some(0.0), Some(MAX_DELAY as f64));
        $t.parameter(
            concat!("period_", $name),
            34 + 10 * $i,
            "s",
            concat!("Sample period of ", $what, ": samples at start + k period, held between"),
            field!(channels[$i].p.period),
        )
        .positive();
        $t.parameter(
            concat!("dropout_", $name),
            35 + 10 * $i,
            "1",
            concat!(
                "Probability that a sample of ",
                $what,
                " is lost (the output holds the last one; sample 0 never is)"
            ),
            field!(channels[$i].p.dropout),
        )
        .range(Some(0.0), Some(1.0));
    };
}

fn overflow(name: &str, c: &Channel) -> ModelError {
    ModelError(format!(
        "the measurement of '{name}' = {} with bias_{name} = {}, sigma_{name} = {} and resolution_{name} = {} could \
         overflow",
        c.input, c.p.bias, c.p.sigma, c.p.resolution
    ))
}

impl AuvSensors {
    /// A measurement that could overflow: refused, naming the channel's variables.
    fn check_finite(&self) -> Result<(), ModelError> {
        match self.channels.iter().zip(CHANNELS).find(|(c, _)| c.p.may_overflow(c.input)) {
            Some((c, name)) => Err(overflow(name, c)),
            None => Ok(()),
        }
    }

    fn sets() -> Vec<ParameterSet> {
        let with_sigmas = |factor: f64| -> Vec<(&'static str, ParameterValue)> {
            const SIGMAS: [&str; 5] = ["sigma_y_e", "sigma_dy_e", "sigma_theta", "sigma_omega_z1", "sigma_v"];
            const BIASES: [&str; 5] = ["bias_y_e", "bias_dy_e", "bias_theta", "bias_omega_z1", "bias_v"];
            let sigmas = SIGMAS.iter().zip(TYPICAL_SIGMAS).map(move |(n, s)| (*n, ParameterValue::Real(factor * s)));
            sigmas.chain(BIASES.iter().map(|n| (*n, ParameterValue::Real(0.0)))).collect()
        };
        vec![
            ParameterSet {
                name: "sensors-typical",
                description: "Ordinary AUV sensors, white noise per sample, no bias: depth 0.05 m, depth rate \
                              0.02 m/s, pitch 0.1 deg, pitch rate 0.1 deg/s, speed 0.02 m/s (angles in rad).",
                values: with_sigmas(1.0),
            },
            ParameterSet {
                name: "sensors-noisy",
                description: "Three times the noise of sensors-typical, no bias.",
                values: with_sigmas(3.0),
            },
        ]
    }
}

impl FmuModel for AuvSensors {
    const MODEL_IDENTIFIER: &'static str = "AuvSensors";
    const MODEL_NAME: &'static str = "AUV sensors";
    const DESCRIPTION: &'static str = "The AUV's depth, depth-rate, pitch, pitch-rate and speed sensors: periodic \
        samples with bias, white Gaussian noise, quantization, delay and dropouts, reproducible from a seed.";
    const DOCUMENTATION_HTML: &'static str = include_str!("documentation.html");

    fn variable_table() -> Vec<Variable<Self>> {
        let mut t = Table::<Self>::default();
        channel_rows!(t, 0, "y_e", "m", "depth y_e");
        channel_rows!(t, 1, "dy_e", "m/s", "depth rate dy_e/dt");
        channel_rows!(t, 2, "theta", "rad", "pitch theta");
        channel_rows!(t, 3, "omega_z1", "rad/s", "pitch rate omega_z1");
        channel_rows!(t, 4, "v", "m/s", "speed v");
        t.integer_parameter(
            "seed",
            80,
            "Seed of the noise (every value, negative ones too, selects its own noise)",
            field!(seed),
        );
        t.into_vec()
    }

    model_info!(AuvSensors);

    fn default_experiment() -> Experiment {
        Experiment { start_time: 0.0, stop_time: 60.0, step_size: 0.01 }
    }

    fn parameter_sets() -> Vec<ParameterSet> {
        Self::sets()
    }

    fn update_initial_unknowns(&mut self) {
        self.update_outputs();
    }

    /// Before initialization (and in Initialization Mode) the outputs show
    /// sample 0 of the current inputs; after it they change only in do_step.
    fn update_outputs(&mut self) {
        let seed = self.seed;
        for (i, c) in self.channels.iter_mut().enumerate().filter(|(_, c)| c.next == 0) {
            c.output = c.first_measurement(seed, i);
        }
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.check_finite()?;
        self.start_time = start_time;
        let seed = self.seed;
        for (i, c) in self.channels.iter_mut().enumerate() {
            c.start(seed, i);
        }
        Ok(())
    }

    /// Take every sample due in (t, t + h] from the held inputs. Checked
    /// before anything changes (too many samples, a measurement that could
    /// overflow), so a refused step leaves the state as it was.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        let t_end = t + h;
        let mut due = [(0u64, 0u64); 5];
        for (i, c) in self.channels.iter().enumerate() {
            let d = c.due(self.start_time, t, t_end);
            if d.count > MAX_SAMPLES_PER_STEP {
                return Err(ModelError(format!(
                    "step {h} s is too long: {:e} samples of '{}' (period_{} = {} s), more than {MAX_SAMPLES_PER_STEP:e}",
                    d.count, CHANNELS[i], CHANNELS[i], c.p.period
                )));
            }
            if d.count > 0.0 && c.p.may_overflow(c.input) {
                return Err(overflow(CHANNELS[i], c));
            }
            // (Indices past 2^64, after a restored time of 10^17 s, saturate.)
            due[i] = (d.from as u64, d.count as u64);
        }
        let seed = self.seed;
        for (i, (c, (from, n))) in self.channels.iter_mut().zip(due).enumerate() {
            c.skip_to(from, seed, i);
            c.take(n);
        }
        Ok(())
    }

    /// The internal state: the start time and, per channel, the next sample's
    /// index (the generator's position follows from it), the delay line and
    /// the held output. The export layer saves the parameters, the seed and
    /// the inputs from the table.
    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.start_time);
        for c in &self.channels {
            out.u64(c.next);
            out.u32(c.head as u32);
            out.f64s(&c.line);
            out.f64(c.output);
        }
    }

    fn load_state(&mut self, input: &mut StateReader) -> Result<(), DecodeError> {
        self.start_time = input.f64()?;
        if !self.start_time.is_finite() {
            return Err(DecodeError(format!("start time {} is not finite", self.start_time)));
        }
        let seed = self.seed;
        for (i, c) in self.channels.iter_mut().enumerate() {
            let name = CHANNELS[i];
            c.next = input.u64()?;
            c.head = input.u32()? as usize;
            let n = input.u64()? as usize;
            if n > MAX_DELAY as usize {
                return Err(DecodeError(format!("delay line of '{name}' holds {n} samples, more than {MAX_DELAY}")));
            }
            c.line = (0..n).map(|_| input.f64()).collect::<Result<_, _>>()?;
            c.output = input.f64()?;
            if c.next == 0 && !c.line.is_empty() {
                return Err(DecodeError(format!("'{name}': a delay line before the first sample")));
            }
            if !(c.head < c.line.len() || (c.head == 0 && c.line.is_empty())) {
                return Err(DecodeError(format!("'{name}': delay line head {} outside its {n} samples", c.head)));
            }
            // (Before initialization the output is recomputed below from the
            // inputs, and may show an overflow that initialization refuses.)
            let output = if c.next > 0 { Some(&c.output) } else { None };
            if let Some(x) = c.line.iter().chain(output).find(|x| !x.is_finite()) {
                return Err(DecodeError(format!("'{name}': non-finite measurement {x} in the state")));
            }
            // (The delay line's length is its own: delay sizes it at
            // fmi2ExitInitializationMode only, and `take` does not need it
            // to match.)
            c.rng = noise::generator(seed, i, c.next);
        }
        self.update_outputs();
        Ok(())
    }
}

export_fmu!(AuvSensors);

#[cfg(test)]
mod tests;
