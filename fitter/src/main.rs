fn main() {
    std::process::exit(flexfit_fitter::cli::main());
}
