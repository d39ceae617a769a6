//! The native harness: drives a built FMU through its C API.
//!
//! `fmi-harness --fmu-dir DIR --h 0.01 --steps N [--mode time|count|memory]`
//! - time: median ns per fmi2DoStep + fmi2GetReal(outputs)
//! - count: just N steps (run under callgrind for instruction counts)
//! - memory: RSS per instance with --instances M alive at once

use bench::harness::Library;
use bench::measure::{arg, ns_per_iteration, resident_bytes};
use std::path::PathBuf;

fn main() {
    let dir: PathBuf = arg("--fmu-dir", String::new()).into();
    let h: f64 = arg("--h", 0.01);
    let steps: usize = arg("--steps", 10_000);
    let mode: String = arg("--mode", "time".to_string());
    let lib = match Library::load(&dir) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("fmi-harness: {e}");
            std::process::exit(2);
        }
    };
    match mode.as_str() {
        "count" => {
            let mut inst = lib.initialized_instance("count");
            for i in 0..steps {
                inst.step_and_read(i as f64 * h, h);
            }
            println!("{}", inst.outputs[0]);
        }
        "memory" => {
            let n: usize = arg("--instances", 10_000);
            let before = resident_bytes().unwrap_or(0);
            let mut all: Vec<_> = (0..n).map(|i| lib.initialized_instance(&format!("i{i}"))).collect();
            for inst in all.iter_mut() {
                inst.step_and_read(0.0, h);
            }
            let after = resident_bytes().unwrap_or(0);
            println!("instances {n} rss_bytes_per_instance {:.0}", (after.saturating_sub(before)) as f64 / n as f64);
            drop(all);
        }
        _ => {
            let mut inst = lib.initialized_instance("time");
            let mut t = 0.0;
            let ns = ns_per_iteration(7, steps, |_| {
                inst.step_and_read(t, h);
                t += h;
            });
            println!("ns_per_step {ns:.1}");
        }
    }
}
