//! The pipeline CLI, as a binary of the test package (see Cargo.toml).
fn main() {
    std::process::exit(xtask::cli::main());
}
