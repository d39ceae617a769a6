//! `cargo fmu build [--manifest-path P | -p NAME]... [--fmi 2|3|both] [--out-dir D] [--target-dir D] [--host]`
//! (cargo runs this binary as `cargo-fmu fmu build ...`).

use cargo_fmu::{Fmi, Options};
use std::path::PathBuf;

const USAGE: &str = "\
usage: cargo fmu build [--manifest-path PATH | -p NAME ...] [--fmi 2|3|both] [--out-dir DIR] [--target-dir DIR] [--host]

Builds the crate (a cdylib calling fmi_export::export_fmu!) in release mode and packs
  <out>/<modelIdentifier>.fmu        FMI 2.0
  <out>/fmi3/<modelIdentifier>.fmu   FMI 3.0
where <out> is --out-dir, by default <target dir>/fmu.
On x86_64 Linux it links against GLIBC_2.17 with cargo-zigbuild when that is found
(<workspace>/.venv/bin or PATH; FMU_GLIBC picks another glibc); --host (or FMU_HOST_BUILD=1)
builds for this machine's glibc.";

fn parse(args: &[String]) -> Result<Options, String> {
    let mut options = Options::default();
    let mut it = args.iter();
    match it.next().map(String::as_str) {
        Some("build") => {}
        Some("-h" | "--help") | None => return Err(String::new()),
        Some(other) => return Err(format!("unknown command '{other}' (only 'build')")),
    }
    while let Some(arg) = it.next() {
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (f, Some(v.to_string())),
            _ => (arg.as_str(), None),
        };
        let mut value = || inline.clone().or_else(|| it.next().cloned()).ok_or(format!("{flag} needs a value"));
        match flag {
            "--manifest-path" => options.manifest_path = Some(PathBuf::from(value()?)),
            "-p" | "--package" => options.packages.push(value()?),
            "--out-dir" => options.out_dir = Some(PathBuf::from(value()?)),
            "--target-dir" => options.target_dir = Some(PathBuf::from(value()?)),
            "--fmi" => {
                options.fmi = match value()?.as_str() {
                    "2" => Fmi::V2,
                    "3" => Fmi::V3,
                    "both" => Fmi::Both,
                    v => return Err(format!("--fmi {v}: expected 2, 3 or both")),
                }
            }
            "--host" => options.host = true,
            "-h" | "--help" => return Err(String::new()),
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    Ok(options)
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    // `cargo fmu ...` runs `cargo-fmu fmu ...`.
    if args.first().is_some_and(|a| a == "fmu") {
        args.remove(0);
    }
    let options = match parse(&args) {
        Ok(o) => o,
        Err(e) if e.is_empty() => {
            println!("{USAGE}");
            return;
        }
        Err(e) => {
            eprintln!("cargo fmu: error: {e}\n{USAGE}");
            std::process::exit(2);
        }
    };
    match cargo_fmu::build(&options) {
        Ok(fmus) => {
            for f in fmus {
                println!("wrote {}", f.display());
            }
        }
        Err(e) => {
            eprintln!("cargo fmu: error: {e}");
            std::process::exit(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn the_flags_are_read_in_both_spellings() {
        let o = parse(&args("build -p a --package=b --fmi 3 --out-dir o --host --manifest-path=m/Cargo.toml")).unwrap();
        assert_eq!(o.packages, ["a", "b"]);
        assert_eq!((o.fmi, o.host), (Fmi::V3, true));
        assert_eq!(o.out_dir, Some(PathBuf::from("o")));
        assert_eq!(o.manifest_path, Some(PathBuf::from("m/Cargo.toml")));
        assert_eq!(parse(&args("build")).unwrap().fmi, Fmi::Both);
        assert!(parse(&args("build --fmi 4")).unwrap_err().contains("expected 2, 3 or both"));
        assert!(parse(&args("build --out-dir")).unwrap_err().contains("needs a value"));
        assert!(parse(&args("pack")).unwrap_err().contains("unknown command"));
    }
}
