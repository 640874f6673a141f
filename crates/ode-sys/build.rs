//! Finds the system libode with pkg-config. No bindgen: the declarations in
//! `src/lib.rs` are written by hand against ODE 0.16's headers, so building
//! needs neither libclang nor the headers, only the library.

fn main() {
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");
    match pkg_config::Config::new()
        .atleast_version("0.16")
        .probe("ode")
    {
        Ok(_) => {}
        Err(e) => {
            eprintln!(
                "\nerror: the Open Dynamics Engine library was not found ({e}).\n\
                 Install it with:  sudo apt-get install libode-dev pkg-config\n\
                 (or run `make`, which installs it for you)\n"
            );
            std::process::exit(1);
        }
    }
}
