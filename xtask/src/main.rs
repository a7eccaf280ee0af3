//! `cargo xtask …`: the figure pipeline's command line (see `cli`).
fn main() {
    xtask::cli::restore_sigpipe();
    std::process::exit(xtask::cli::main());
}
