//! Timing and memory measurement.

use std::time::Instant;

/// Median nanoseconds per iteration of `f` over `repeats` runs of `iterations`.
pub fn ns_per_iteration(repeats: usize, iterations: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut samples: Vec<f64> = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            for i in 0..iterations {
                f(i);
            }
            start.elapsed().as_nanos() as f64 / iterations as f64
        })
        .collect();
    samples.sort_by(|a, b| a.partial_cmp(b).unwrap());
    samples[samples.len() / 2]
}

/// Resident set size of this process in bytes (Linux /proc/self/statm).
pub fn resident_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    Some(pages * page.max(1) as u64)
}

/// The argument parser of the benchmark binaries: `--name value` pairs.
pub fn arg<T: std::str::FromStr>(name: &str, default: T) -> T {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Every `--set NAME=VALUE` argument, as (NAME, VALUE) pairs in order: the
/// parameters a benchmark sets before initialization (the same syntax for
/// the harness and the bare-Rust examples, so both run the same case).
pub fn parameter_settings() -> Result<Vec<(String, String)>, String> {
    settings_from(std::env::args())
}

fn settings_from(args: impl IntoIterator<Item = String>) -> Result<Vec<(String, String)>, String> {
    let args: Vec<String> = args.into_iter().collect();
    let mut out = Vec::new();
    for (i, a) in args.iter().enumerate() {
        if a == "--set" {
            let s = args.get(i + 1).ok_or("--set needs NAME=VALUE")?;
            let (name, value) = s.split_once('=').ok_or_else(|| format!("--set {s}: expected NAME=VALUE"))?;
            out.push((name.trim().to_string(), value.trim().to_string()));
        }
    }
    Ok(out)
}

/// A Boolean parameter's value as given on the command line.
pub fn parse_bool(value: &str) -> Result<bool, String> {
    match value {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        _ => Err(format!("{value:?} is not a Boolean (true, false, 1, 0)")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn settings_are_collected_in_order() {
        let got = settings_from(args("prog --h 0.01 --set structure=2 --steps 5 --set tau_delta=0.1")).unwrap();
        assert_eq!(got, [("structure".to_string(), "2".to_string()), ("tau_delta".to_string(), "0.1".to_string())]);
        assert!(settings_from(args("prog --set structure")).is_err());
        assert!(settings_from(args("prog --set")).is_err());
        assert_eq!(settings_from(args("prog --h 1")).unwrap(), []);
    }

    #[test]
    fn booleans_parse_strictly() {
        assert_eq!(parse_bool("true"), Ok(true));
        assert_eq!(parse_bool("0"), Ok(false));
        assert!(parse_bool("yes").is_err());
    }
}
