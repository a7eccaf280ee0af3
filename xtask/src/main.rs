//! `cargo xtask …`: the figure pipeline's command line (see `cli`).
fn main() {
    std::process::exit(xtask::cli::main());
}
