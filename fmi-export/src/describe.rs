//! The describe tool of an FMU crate: both front-ends' files for one model.

use crate::core::model::FmuModel;

/// The describe tool of an FMU crate: `<bin> DIR` writes modelDescription.xml,
/// documentation/index.html and resources/parameter-sets/*.json into DIR and
/// prints the modelIdentifier; `--fmi3` writes the FMI 3.0 files instead.
pub fn main<M: FmuModel>() {
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    let fmi3 = args.iter().any(|a| a == "--fmi3");
    let Some(dir) = args.iter().find(|a| *a != "--fmi3").map(std::path::PathBuf::from) else {
        eprintln!("usage: describe [--fmi3] OUTPUT_DIR");
        std::process::exit(2);
    };
    let written = if fmi3 {
        crate::fmi3::describe::write_files::<M>(&dir)
    } else {
        crate::fmi2::describe::write_files::<M>(&dir)
    };
    if let Err(e) = written {
        eprintln!("cannot write the description of {} to {}: {e}", M::MODEL_IDENTIFIER, dir.display());
        std::process::exit(1);
    }
    println!("{}", M::MODEL_IDENTIFIER);
}
