//! `cargo fmu build`: build a Rust model crate as a release cdylib and pack
//! its FMI 2.0 and/or FMI 3.0 FMU.
//!
//! A model crate needs only `crate-type = ["cdylib"]`, the `fmi-export`
//! dependency and `fmi_export::export_fmu!(Model)`. Its files
//! (modelDescription.xml, documentation, parameter sets) come from the built
//! library itself: `export_fmu!` exports `fmu_export_describe`, which this
//! crate calls after dlopen ([`load`]). The workspace's `packaging` packs its
//! FMUs through [`build`] too.
//!
//! Layout of the output directory (default `<target dir>/fmu`):
//! `<id>.fmu` (FMI 2.0), `fmi3/<id>.fmu` (FMI 3.0), `parameter-sets/<id>/*.json`
//! (the parameter sets beside the archive, for users to load), and the
//! staging trees the archives were zipped from (`staging/<crate>/`,
//! `staging-fmi3/<crate>/`).

pub mod archive;
pub mod cargo;
pub mod load;
pub mod toolchain;

use std::path::PathBuf;
pub use toolchain::Toolchain;

/// Which FMI versions to pack.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi {
    /// FMI 2.0 only: `<out>/<id>.fmu`.
    V2,
    /// FMI 3.0 only: `<out>/fmi3/<id>.fmu`.
    V3,
    /// Both (the default).
    Both,
}

impl Fmi {
    /// The versions as the describe function numbers them (2, 3).
    pub fn versions(self) -> &'static [i32] {
        match self {
            Fmi::V2 => &[2],
            Fmi::V3 => &[3],
            Fmi::Both => &[2, 3],
        }
    }
}

/// What `cargo fmu build` was asked to do.
#[derive(Debug, Clone)]
pub struct Options {
    /// `--manifest-path`: the crate's (or the workspace's) Cargo.toml;
    /// default: the one cargo finds from the current directory.
    pub manifest_path: Option<PathBuf>,
    /// `-p NAME` (repeatable): packages of the workspace to pack; default:
    /// the package of the manifest.
    pub packages: Vec<String>,
    /// `--fmi 2|3|both`.
    pub fmi: Fmi,
    /// `--out-dir`: default `<target dir>/fmu`.
    pub out_dir: Option<PathBuf>,
    /// `--target-dir`: cargo's target directory (default: cargo's, which
    /// honours CARGO_TARGET_DIR).
    pub target_dir: Option<PathBuf>,
    /// `--host`: a plain `cargo build --release` for this machine's glibc
    /// instead of the GLIBC_2.17 cargo-zigbuild build.
    pub host: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            manifest_path: None,
            packages: Vec::new(),
            fmi: Fmi::Both,
            out_dir: None,
            target_dir: None,
            host: false,
        }
    }
}

/// Build the selected crates and pack their FMUs; returns the .fmu paths,
/// the FMI 2.0 ones first, each version in the order of the packages.
pub fn build(options: &Options) -> Result<Vec<PathBuf>, String> {
    let meta = cargo::metadata(options.manifest_path.as_deref())?;
    let packages = cargo::select(&meta, options.manifest_path.as_deref(), &options.packages)?;
    let target = options.target_dir.clone().unwrap_or_else(|| meta.target_directory.clone());
    let out = options.out_dir.clone().unwrap_or_else(|| target.join("fmu"));
    let toolchain = if options.host { Toolchain::Host } else { toolchain::choose(&meta.workspace_root) };
    let manifest = options.manifest_path.clone().unwrap_or_else(|| meta.workspace_root.join("Cargo.toml"));
    let libraries = cargo::build_release(&meta.workspace_root, &manifest, &target, &packages, &toolchain)?;
    let mut fmus = Vec::new();
    for &version in options.fmi.versions() {
        for (package, library) in packages.iter().zip(&libraries) {
            fmus.push(archive::pack(&out, &package.name, library, version)?);
        }
    }
    Ok(fmus)
}
