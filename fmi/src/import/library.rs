//! Load an FMU binary with `dlopen` and bind every FMI 2.0 common and Co-Simulation function.

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};
use std::path::{Path, PathBuf};

use crate::ffi::*;

/// A library that could not be loaded or lacks a function.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadError {
    Open { path: PathBuf, reason: String },
    MissingSymbol { path: PathBuf, symbol: &'static str },
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Open { path, reason } => write!(f, "cannot load FMU binary '{}': {reason}", path.display()),
            LoadError::MissingSymbol { path, symbol } => write!(
                f,
                "FMU binary '{}' does not export {symbol}; an FMI 2.0 Co-Simulation binary must export every common and Co-Simulation function",
                path.display()
            ),
        }
    }
}
impl std::error::Error for LoadError {}

macro_rules! functions {
    ($($name:ident : fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// Every FMI 2.0 common and Co-Simulation function of one binary.
        #[allow(non_snake_case)]
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl Functions {
            /// # Safety
            /// `handle` is a live handle from `dlopen`.
            unsafe fn bind(handle: *mut c_void, path: &Path) -> Result<Functions, LoadError> {
                Ok(Functions {
                    $($name: {
                        let symbol = concat!(stringify!($name), "\0");
                        // SAFETY: handle is live; the name is NUL-terminated.
                        let p = unsafe { libc::dlsym(handle, symbol.as_ptr() as *const c_char) };
                        if p.is_null() {
                            return Err(LoadError::MissingSymbol { path: path.to_path_buf(), symbol: stringify!($name) });
                        }
                        // SAFETY: the standard fixes the signature of each FMI function; a binary
                        // exporting the name with another signature breaks the standard.
                        unsafe { std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(p) }
                    },)*
                })
            }
        }
    };
}

functions! {
    fmi2GetTypesPlatform: fn() -> *const c_char;
    fmi2GetVersion: fn() -> *const c_char;
    fmi2SetDebugLogging: fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2Instantiate: fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    fmi2FreeInstance: fn(fmi2Component);
    fmi2SetupExperiment: fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status;
    fmi2EnterInitializationMode: fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationMode: fn(fmi2Component) -> fmi2Status;
    fmi2Terminate: fn(fmi2Component) -> fmi2Status;
    fmi2Reset: fn(fmi2Component) -> fmi2Status;
    fmi2GetReal: fn(fmi2Component, *const fmi2ValueReference, usize, *mut f64) -> fmi2Status;
    fmi2GetInteger: fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBoolean: fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetString: fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
    fmi2SetReal: fn(fmi2Component, *const fmi2ValueReference, usize, *const f64) -> fmi2Status;
    fmi2SetInteger: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
    fmi2SetBoolean: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2SetString: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstate: fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstate: fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstate: fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSize: fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate: fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate: fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    fmi2GetDirectionalDerivative: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2ValueReference, usize, *const f64, *mut f64) -> fmi2Status;
    fmi2SetRealInputDerivatives: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *const f64) -> fmi2Status;
    fmi2GetRealOutputDerivatives: fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *mut f64) -> fmi2Status;
    fmi2DoStep: fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status;
    fmi2CancelStep: fn(fmi2Component) -> fmi2Status;
    fmi2GetStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus: fn(fmi2Component, fmi2StatusKind, *mut f64) -> fmi2Status;
    fmi2GetIntegerStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}

/// A loaded FMU binary. Share it between instances with `Arc`; it is closed when dropped.
pub struct Library {
    handle: *mut c_void,
    pub path: PathBuf,
    pub functions: Functions,
}

// SAFETY: the handle is only used by dlclose in Drop; FMI functions are callable from any
// thread as long as one instance is not used from two threads at once (the callers' rule).
unsafe impl Send for Library {}
unsafe impl Sync for Library {}

/// The reason `dlerror` gives for the last failed `dlopen` of this thread, if any.
pub(super) fn dlopen_error() -> Option<String> {
    // SAFETY: dlerror returns NULL or a valid C string describing the last failure.
    let e = unsafe { libc::dlerror() };
    (!e.is_null()).then(|| unsafe { CStr::from_ptr(e) }.to_string_lossy().into_owned())
}

impl Library {
    pub fn load(path: &Path) -> Result<Library, LoadError> {
        let open_error = |reason: String| LoadError::Open { path: path.to_path_buf(), reason };
        if !path.is_file() {
            return Err(open_error("no such file".into()));
        }
        let c_path = CString::new(path.as_os_str().as_encoded_bytes()).map_err(|_| open_error("path contains a NUL byte".into()))?;
        let open = || {
            // SAFETY: c_path is a valid NUL-terminated string.
            let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
            if handle.is_null() {
                return Err(dlopen_error().unwrap_or_else(|| "dlopen failed".to_string()));
            }
            Ok(handle)
        };
        let handle = match open() {
            Ok(h) => h,
            // An FMU that embeds Python: give it the runtime and try once more.
            Err(reason) if super::python::needs_python(&reason) => match super::python::load_runtime() {
                Ok(libpython) => open().map_err(|again| open_error(format!("{again} (even with {libpython} loaded, which the binary's Python symbols need)")))?,
                Err(tried) => return Err(open_error(format!("{reason}: {}", super::python::hint(&tried)))),
            },
            Err(reason) => return Err(open_error(reason)),
        };
        // SAFETY: handle is live.
        match unsafe { Functions::bind(handle, path) } {
            Ok(functions) => Ok(Library { handle, path: path.to_path_buf(), functions }),
            Err(e) => {
                // SAFETY: handle is live and no function of it is in use.
                unsafe { libc::dlclose(handle) };
                Err(e)
            }
        }
    }

    /// `fmi2GetVersion()` of the binary.
    pub fn version(&self) -> String {
        // SAFETY: the function takes no arguments and returns a static C string.
        let p = unsafe { (self.functions.fmi2GetVersion)() };
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: non-null static C string.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: every instance holds an Arc of the library, so none is alive here.
        unsafe { libc::dlclose(self.handle) };
    }
}
