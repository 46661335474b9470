//! Build script of every component library (each cdylib crate points its `build` here): link with `-z nodelete`, so that a master
//! which `dlclose`s the library after `fmi2FreeInstance` (fmpy does) never unmaps code that
//! thread-local destructors still need (rust-lang/rust#59629).
fn main() {
    println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
}
