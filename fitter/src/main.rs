#[cfg(feature = "generated")]
fn main() {
    std::process::exit(flexfit_fitter::cli::main());
}

// The CLI needs the generated crate; only the generator builds the fitter without it.
#[cfg(not(feature = "generated"))]
fn main() {
    eprintln!("flexfit: built without the `generated` feature (the CLI needs it)");
    std::process::exit(2);
}
