//! With the `import` feature, compile the C logger shim: stable Rust cannot define the variadic
//! function an FMU calls as its logger, so a few lines of C format the message first.
fn main() {
    println!("cargo:rerun-if-changed=src/import/logger.c");
    #[cfg(feature = "import")]
    cc::Build::new().file("src/import/logger.c").warnings(true).compile("fmi_import_logger");
}
