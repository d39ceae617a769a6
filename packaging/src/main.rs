//! `cargo run --release -p packaging`: build and pack every FMU of the workspace.

fn main() {
    let root = packaging::workspace_root();
    match packaging::package_all(&root) {
        Ok(fmus) => {
            for f in fmus {
                println!("wrote {}", f.display());
            }
        }
        Err(e) => {
            eprintln!("packaging failed: {e}");
            std::process::exit(1);
        }
    }
}
