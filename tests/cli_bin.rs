//! The pipeline CLI, as a binary of the test package (see Cargo.toml).
fn main() {
    xtask::cli::restore_sigpipe();
    std::process::exit(xtask::cli::main());
}
