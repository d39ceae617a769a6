//! The native harness: drives a built FMU through its C API.
//!
//! `fmi-harness --fmu-dir DIR [--library SO] --h 0.01 --steps N [--mode time|count|memory]
//! [--set NAME=VALUE ...]`
//! - DIR: an unpacked FMU (modelDescription.xml, binaries/linux64/<id>.so);
//!   `--library` loads another build of the same model instead of its binary
//! - `--set`: parameters set (fmi2SetReal/Integer/Boolean) before initialization
//! - time: median ns per fmi2DoStep + fmi2GetReal(outputs)
//! - count: just N steps (run under callgrind for instruction counts)
//! - memory: RSS per instance with --instances M alive at once
//!
//! The library loaded is named on stderr ("fmi-harness: library PATH").

use bench::harness::Library;
use bench::measure::{arg, ns_per_iteration, parameter_settings, resident_bytes};
use std::path::PathBuf;

fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("fmi-harness: {e}");
    std::process::exit(2);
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
    let instance = |name: &str| lib.initialized_instance(name, &settings).unwrap_or_else(|e| fail(e));
    let check = |status: i32, t: f64| {
        if status != 0 {
            fail(format!("step at t = {t} returned status {status}"));
        }
    };
    match mode.as_str() {
        "count" => {
            let mut inst = instance("count");
            for i in 0..steps {
                let t = i as f64 * h;
                check(inst.step_and_read(t, h), t);
            }
            println!("{}", inst.outputs[0]);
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
            let mut t = 0.0;
            let mut worst = 0;
            let ns = ns_per_iteration(7, steps, |_| {
                worst = worst.max(inst.step_and_read(t, h));
                t += h;
            });
            check(worst, t);
            println!("ns_per_step {ns:.1}");
        }
    }
}
