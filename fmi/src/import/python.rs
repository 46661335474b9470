//! FMUs that embed Python (built with pythonfmu, for example) call the Python runtime but do
//! not link libpython: they expect a host that is itself Python, as fmpy is. In another host
//! their `dlopen` fails with "undefined symbol: _Py_NoneStruct". The importer then loads
//! libpython into the process with RTLD_GLOBAL, so that the FMU's binary finds those symbols,
//! and tries again; where there is no libpython to load, the error says so and how to fix it.

use std::ffi::CString;
use std::sync::OnceLock;

/// The environment variable naming the libpython to load (a path or a soname); without it the
/// usual sonames of Python 3.8 to 3.14 are tried, newest first.
pub const LIBPYTHON_VAR: &str = "FSI_LIBPYTHON";

/// Whether a `dlopen` failure is a binary's missing Python runtime.
pub fn needs_python(reason: &str) -> bool {
    reason.contains("undefined symbol: _Py") || reason.contains("undefined symbol: Py")
}

fn candidates() -> Vec<String> {
    if let Some(v) = std::env::var_os(LIBPYTHON_VAR) {
        return vec![v.to_string_lossy().into_owned()];
    }
    (8..=14).rev().flat_map(|m| [format!("libpython3.{m}.so.1.0"), format!("libpython3.{m}.so")]).collect()
}

/// Load libpython with RTLD_GLOBAL, once per process: the libpython it loaded, or what was
/// tried. It stays loaded: the Python runtime cannot be unloaded safely, and FMUs loaded
/// later need it too. (Process-wide by nature, so a `OnceLock`, not per instance.)
pub fn load_runtime() -> Result<String, String> {
    static LOADED: OnceLock<Result<String, String>> = OnceLock::new();
    LOADED
        .get_or_init(|| {
            let mut tried = Vec::new();
            for name in candidates() {
                let Ok(c) = CString::new(name.clone()) else { continue };
                // SAFETY: c is a valid NUL-terminated string; loading libpython runs no Python code.
                let handle = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_GLOBAL) };
                if !handle.is_null() {
                    return Ok(name);
                }
                tried.push(super::library::dlopen_error().unwrap_or(name));
            }
            Err(tried.join("; "))
        })
        .clone()
}

/// What to tell the user when the Python runtime could not be provided.
pub fn hint(tried: &str) -> String {
    format!(
        "the binary uses the Python runtime without linking libpython, as FMUs built with pythonfmu do, and no libpython could be loaded ({tried}). \
         Set {LIBPYTHON_VAR} to the libpython of the Python the FMU was built for (or start the master with LD_PRELOAD set to it), for example \
         {LIBPYTHON_VAR}=$(python3 -c 'import sysconfig, os; print(os.path.join(sysconfig.get_config_var(\"LIBDIR\"), sysconfig.get_config_var(\"INSTSONAME\")))'); \
         that Python must have the FMU's packages (pythonfmu) installed"
    )
}
