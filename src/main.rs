fn main() {
    std::process::exit(gaitscript::cli::main());
}
