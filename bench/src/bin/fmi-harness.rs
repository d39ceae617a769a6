//! The native harness: drives a built FMU through its C API.
//!
//! `fmi-harness --fmu-dir DIR [--library SO] --h 0.01 --steps N [--mode time|count|memory]
//! [--set NAME=VALUE ...]`
//! - DIR: an unpacked FMU (modelDescription.xml, `binaries/linux64/<id>.so`);
//!   `--library` loads another build of the same model instead of its binary
//! - `--set`: parameters set (fmi2SetReal/Integer/Boolean) before initialization
//! - time: median ns per fmi2DoStep + fmi2GetReal(outputs)
//! - count: just N steps (run under callgrind for instruction counts)
//! - memory: RSS per instance with --instances M alive at once
//!
//! - `--pattern read-all` (default): fmi2DoStep + fmi2GetReal of every Real output
//!   (and fmi2GetInteger of the Integer outputs, if any: Stair's counter);
//!   `--pattern loop [--get NAME] [--one-by-one]`: a master's closed-loop call pattern:
//!   fmi2SetReal of every Real input (one call, or one per input), fmi2DoStep,
//!   fmi2GetReal of the output NAME (default: the first output);
//!   `--pattern gauss-seidel [--get NAME]`: a Gauss-Seidel master's order: fmi2SetReal of
//!   every Real input (one call), fmi2GetReal of NAME, fmi2DoStep;
//!   `--pattern step-get [--get NAME]`: fmi2DoStep, fmi2GetReal of NAME, the inputs held
//!   (set once, before the first step, to their start values + `--hold-offset`, default 1e-6,
//!   so that a plant leaves its rest state as the inputs that move in the other patterns make
//!   it do: at rest libm's sincos takes a shortcut for its zero arguments);
//!   `--pattern derivatives`: a Model Exchange instance, one fmi2GetDerivatives per iteration
//!
//! The library loaded is named on stderr ("fmi-harness: library PATH").

use bench::harness::Library;
use bench::measure::{arg, ns_per_iteration, parameter_settings, resident_bytes};
use std::path::PathBuf;

fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("fmi-harness: {e}");
    std::process::exit(2);
}

/// The call pattern of one iteration (`--pattern`), decided before the loop
/// so that the loop pays no string comparisons.
#[derive(Clone, Copy, PartialEq)]
enum Pattern {
    ReadAll,
    Loop,
    GaussSeidel,
    StepGet,
    Derivatives,
}

impl Pattern {
    fn parse(name: &str) -> Pattern {
        match name {
            "read-all" => Pattern::ReadAll,
            "loop" => Pattern::Loop,
            "gauss-seidel" => Pattern::GaussSeidel,
            "step-get" => Pattern::StepGet,
            "derivatives" => Pattern::Derivatives,
            other => fail(format!("--pattern {other}: not read-all, loop, gauss-seidel, step-get or derivatives")),
        }
    }
}

fn main() {
    let dir: PathBuf = arg("--fmu-dir", String::new()).into();
    let library: Option<PathBuf> = Some(arg("--library", String::new())).filter(|s| !s.is_empty()).map(PathBuf::from);
    let h: f64 = arg("--h", 0.01);
    let steps: usize = arg("--steps", 10_000);
    let mode: String = arg("--mode", "time".to_string());
    let settings = parameter_settings().unwrap_or_else(|e| fail(e));
    let lib = Library::load(&dir, library.as_deref()).unwrap_or_else(|e| fail(e));
    eprintln!("fmi-harness: library {}", lib.library_path.display());
    let pattern_name: String = arg("--pattern", "read-all".to_string());
    let pattern = Pattern::parse(&pattern_name);
    let one_by_one = std::env::args().any(|a| a == "--one-by-one");
    let instance = |name: &str| {
        let kind = if pattern == Pattern::Derivatives {
            fmi_export::fmi2::types::FMI2_MODEL_EXCHANGE
        } else {
            fmi_export::fmi2::types::FMI2_CO_SIMULATION
        };
        lib.initialized_as(name, &settings, kind).unwrap_or_else(|e| fail(e))
    };
    let get: String = arg("--get", String::new());
    let out_vr = if !get.is_empty() {
        lib.value_reference(&get).unwrap_or_else(|e| fail(e))
    } else if [Pattern::Loop, Pattern::GaussSeidel, Pattern::StepGet].contains(&pattern) {
        *lib.outputs
            .first()
            .unwrap_or_else(|| fail(format!("--pattern {pattern_name}: no Real output (name one with --get)")))
    } else {
        0
    };
    let input_vrs: Vec<u32> = lib.inputs.iter().map(|i| i.0).collect();
    let n_states = lib.description.model_structure.derivatives.as_ref().map_or(0, |d| d.unknowns.len());
    let mut values: Vec<f64> = lib.inputs.iter().map(|i| i.1).collect();
    let hold_offset: f64 = arg("--hold-offset", 1e-6);
    let held: Vec<f64> = values.iter().map(|v| v + hold_offset).collect();
    let mut dx = vec![0.0; n_states];
    // One iteration of the chosen pattern at step i.
    let mut iterate = |inst: &mut bench::harness::Instance<'_>, i: usize| -> i32 {
        let t = i as f64 * h;
        match pattern {
            Pattern::Loop => {
                // Inputs that move a little every step, as a plant's outputs do.
                for v in values.iter_mut() {
                    *v += 1e-9;
                }
                inst.set_step_get(&input_vrs, &values, one_by_one, t, h, out_vr)
            }
            Pattern::GaussSeidel => {
                for v in values.iter_mut() {
                    *v += 1e-9;
                }
                inst.set_get_step(&input_vrs, &values, t, h, out_vr)
            }
            Pattern::StepGet => {
                let held_status = if i == 0 { inst.set_reals(&input_vrs, &held) } else { 0 };
                held_status.max(inst.step_get(t, h, out_vr))
            }
            Pattern::Derivatives => inst.derivatives(&mut dx),
            Pattern::ReadAll => inst.step_and_read(t, h),
        }
    };
    let check = |status: i32, t: f64| {
        if status != 0 {
            fail(format!("step at t = {t} returned status {status}"));
        }
    };
    match mode.as_str() {
        "count" => {
            let mut inst = instance("count");
            for i in 0..steps {
                check(iterate(&mut inst, i), i as f64 * h);
            }
            println!("{}", inst.first_output());
        }
        "memory" => {
            let n: usize = arg("--instances", 10_000);
            let before = resident_bytes().unwrap_or(0);
            let mut all: Vec<_> = (0..n).map(|i| instance(&format!("i{i}"))).collect();
            for inst in all.iter_mut() {
                check(inst.step_and_read(0.0, h), 0.0);
            }
            let after = resident_bytes().unwrap_or(0);
            println!("instances {n} rss_bytes_per_instance {:.0}", (after.saturating_sub(before)) as f64 / n as f64);
            drop(all);
        }
        _ => {
            let mut inst = instance("time");
            let mut i = 0;
            let mut worst = 0;
            let ns = ns_per_iteration(7, steps, |_| {
                worst = worst.max(iterate(&mut inst, i));
                i += 1;
            });
            check(worst, i as f64 * h);
            println!("ns_per_step {ns:.1}");
        }
    }
}
