//! One Co-Simulation instance of an imported FMU, with the calls in the order the standard
//! prescribes and the FMU's log messages collected.

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};
use std::sync::{Arc, Mutex};

use crate::ffi::*;
use crate::import::Library;

/// One message an FMU sent through the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogMessage {
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// Where an instance's messages go: kept for the caller, and echoed to stderr if asked.
#[derive(Default)]
pub struct LogSink {
    pub messages: Mutex<Vec<LogMessage>>,
    pub echo: bool,
}

extern "C" {
    fn fmi_import_logger(env: *mut c_void, instance: *const c_char, status: fmi2Status, category: *const c_char, format: *const c_char, ...);
}

/// Called by the C shim with the formatted message.
#[no_mangle]
extern "C" fn fmi_import_log_message(env: *mut c_void, instance: *const c_char, status: c_int, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: env is the LogSink the Slave passed as componentEnvironment; it outlives the instance.
        let sink = unsafe { &*(env as *const LogSink) };
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: the FMU passes NUL-terminated strings (FMI contract); the shim formats its own.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let m = LogMessage { status: fmi2Status(status), category: text(category), message: text(message) };
        if sink.echo {
            eprintln!("[{}] {} {}: {}", text(instance), m.status.name(), m.category, m.message);
        }
        if let Ok(mut v) = sink.messages.lock() {
            v.push(m);
        }
    });
}

/// The callbacks an importer passes to `fmi2Instantiate`: the printf-formatting logger writing
/// into `sink` (which must outlive the instance), and calloc/free.
pub fn callbacks(sink: &LogSink) -> fmi2CallbackFunctions {
    // SAFETY: fmi_import_logger has the logger's C signature (variadic), defined in logger.c.
    let logger: fmi2CallbackLogger = Some(unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char, ...),
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(fmi_import_logger)
    });
    fmi2CallbackFunctions {
        logger,
        allocateMemory: Some(allocate),
        freeMemory: Some(release),
        stepFinished: None,
        componentEnvironment: sink as *const LogSink as *mut c_void,
    }
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc has no preconditions; FMUs free with `release` below.
    unsafe { libc::calloc(n, size) }
}
unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: p came from `allocate` (calloc) or is NULL.
    unsafe { libc::free(p) }
}

/// A call that did not return fmi2OK (fmi2Warning is reported as success with its messages kept).
#[derive(Debug, Clone, PartialEq)]
pub struct CallError {
    pub function: &'static str,
    pub status: fmi2Status,
    /// The FMU's messages logged during the call.
    pub messages: Vec<String>,
}

impl std::fmt::Display for CallError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} returned {}", self.function, self.status.name())?;
        if !self.messages.is_empty() {
            write!(f, ": {}", self.messages.join("; "))?;
        }
        Ok(())
    }
}
impl std::error::Error for CallError {}

/// An FMU state saved with `fmi2GetFMUstate`, freed with its instance.
pub struct FmuState(fmi2FMUstate);

// SAFETY: the state is only handed back to the instance it came from, which may move between
// threads (see Slave); it is never used from two threads at once.
unsafe impl Send for FmuState {}

pub struct Slave {
    pub library: Arc<Library>,
    pub component: fmi2Component,
    sink: Box<LogSink>,
    // Kept alive for the instance's lifetime: the FMU may keep the pointer.
    _callbacks: Box<fmi2CallbackFunctions>,
    states: Vec<fmi2FMUstate>,
}

// SAFETY: an instance may move between threads; the Slave is not Sync, so it is never called
// from two threads at once.
unsafe impl Send for Slave {}

impl Slave {
    /// `fmi2Instantiate` for Co-Simulation. On failure, the error carries the FMU's messages.
    pub fn instantiate(library: Arc<Library>, name: &str, guid: &str, resource_uri: &str, logging_on: bool, echo: bool) -> Result<Slave, CallError> {
        let sink = Box::new(LogSink { messages: Mutex::new(Vec::new()), echo });
        let callbacks = Box::new(callbacks(&sink));
        let c = |s: &str| CString::new(s).unwrap_or_default();
        let (name_c, guid_c, uri_c) = (c(name), c(guid), c(resource_uri));
        // SAFETY: all strings are valid for the call; callbacks outlive the instance (kept in Slave).
        let component = unsafe {
            (library.functions.fmi2Instantiate)(
                name_c.as_ptr(),
                fmi2CoSimulation,
                guid_c.as_ptr(),
                uri_c.as_ptr(),
                &*callbacks,
                fmi2False,
                logging_on as fmi2Boolean,
            )
        };
        if component.is_null() {
            let messages = sink.messages.lock().map(|m| m.iter().map(|m| m.message.clone()).collect()).unwrap_or_default();
            return Err(CallError { function: "fmi2Instantiate", status: fmi2Status::ERROR, messages });
        }
        Ok(Slave { library, component, sink, _callbacks: callbacks, states: Vec::new() })
    }

    /// Messages logged so far, removed from the instance's buffer.
    pub fn take_messages(&self) -> Vec<LogMessage> {
        self.sink.messages.lock().map(|mut m| std::mem::take(&mut *m)).unwrap_or_default()
    }

    fn check(&self, function: &'static str, status: fmi2Status) -> Result<fmi2Status, CallError> {
        if status <= fmi2Status::WARNING {
            return Ok(status);
        }
        let messages = self.take_messages().into_iter().map(|m| m.message).collect();
        Err(CallError { function, status, messages })
    }

    pub fn setup_experiment(&self, start: f64, stop: Option<f64>) -> Result<fmi2Status, CallError> {
        // SAFETY: live instance.
        let s = unsafe { (self.library.functions.fmi2SetupExperiment)(self.component, fmi2False, 0.0, start, stop.is_some() as c_int, stop.unwrap_or(0.0)) };
        self.check("fmi2SetupExperiment", s)
    }
    pub fn enter_initialization_mode(&self) -> Result<fmi2Status, CallError> {
        // SAFETY: live instance.
        self.check("fmi2EnterInitializationMode", unsafe { (self.library.functions.fmi2EnterInitializationMode)(self.component) })
    }
    pub fn exit_initialization_mode(&self) -> Result<fmi2Status, CallError> {
        // SAFETY: live instance.
        self.check("fmi2ExitInitializationMode", unsafe { (self.library.functions.fmi2ExitInitializationMode)(self.component) })
    }
    pub fn terminate(&self) -> Result<fmi2Status, CallError> {
        // SAFETY: live instance.
        self.check("fmi2Terminate", unsafe { (self.library.functions.fmi2Terminate)(self.component) })
    }
    pub fn reset(&self) -> Result<fmi2Status, CallError> {
        // SAFETY: live instance.
        self.check("fmi2Reset", unsafe { (self.library.functions.fmi2Reset)(self.component) })
    }

    pub fn get_real(&self, vr: &[u32], out: &mut [f64]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), out.len());
        // SAFETY: live instance; both arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2GetReal)(self.component, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }
    pub fn set_real(&self, vr: &[u32], values: &[f64]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: live instance; both arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2SetReal)(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s)
    }
    pub fn get_integer(&self, vr: &[u32], out: &mut [i32]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), out.len());
        // SAFETY: live instance; both arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2GetInteger)(self.component, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        self.check("fmi2GetInteger", s)
    }
    pub fn set_integer(&self, vr: &[u32], values: &[i32]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: live instance; both arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2SetInteger)(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetInteger", s)
    }
    pub fn get_boolean(&self, vr: &[u32], out: &mut [bool]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), out.len());
        let mut v = vec![fmi2False; vr.len()];
        // SAFETY: live instance; both arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2GetBoolean)(self.component, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        let status = self.check("fmi2GetBoolean", s)?;
        for (o, b) in out.iter_mut().zip(&v) {
            *o = *b != fmi2False;
        }
        Ok(status)
    }
    pub fn set_boolean(&self, vr: &[u32], values: &[bool]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), values.len());
        let v: Vec<fmi2Boolean> = values.iter().map(|&b| b as fmi2Boolean).collect();
        // SAFETY: live instance; both arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2SetBoolean)(self.component, vr.as_ptr(), vr.len(), v.as_ptr()) };
        self.check("fmi2SetBoolean", s)
    }
    /// String values, copied out (the FMU's strings are valid only until its next call).
    pub fn get_string(&self, vr: &[u32]) -> Result<Vec<String>, CallError> {
        let mut ptrs: Vec<fmi2String> = vec![std::ptr::null(); vr.len()];
        // SAFETY: live instance; both arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2GetString)(self.component, vr.as_ptr(), vr.len(), ptrs.as_mut_ptr()) };
        self.check("fmi2GetString", s)?;
        Ok(ptrs
            .iter()
            .map(|&p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: the FMU returned NUL-terminated strings, valid until its next call (now).
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            })
            .collect())
    }
    pub fn set_string(&self, vr: &[u32], values: &[&str]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), values.len());
        let owned: Vec<CString> = values.iter().map(|s| CString::new(s.replace('\0', " ")).expect("NULs replaced")).collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: live instance; both arrays have vr.len() elements; the strings outlive the call.
        let s = unsafe { (self.library.functions.fmi2SetString)(self.component, vr.as_ptr(), vr.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", s)
    }
    /// First-order input derivatives (the master's end-of-step iterate, DESIGN.md time convention).
    pub fn set_input_derivatives(&self, vr: &[u32], values: &[f64]) -> Result<fmi2Status, CallError> {
        assert_eq!(vr.len(), values.len());
        // The orders, all 1: from a static array for the usual few inputs (no allocation
        // per call on a 0D component's step), else a vector.
        const ONES: [fmi2Integer; 32] = [1; 32];
        let many;
        let order: &[fmi2Integer] = if vr.len() <= ONES.len() {
            &ONES[..vr.len()]
        } else {
            many = vec![1 as fmi2Integer; vr.len()];
            &many
        };
        // SAFETY: live instance; all arrays have vr.len() elements.
        let s = unsafe { (self.library.functions.fmi2SetRealInputDerivatives)(self.component, vr.as_ptr(), vr.len(), order.as_ptr(), values.as_ptr()) };
        self.check("fmi2SetRealInputDerivatives", s)
    }
    pub fn do_step(&self, tc: f64, h: f64) -> Result<fmi2Status, CallError> {
        // SAFETY: live instance.
        self.check("fmi2DoStep", unsafe { (self.library.functions.fmi2DoStep)(self.component, tc, h, fmi2True) })
    }
    /// `fmi2GetBooleanStatus`, for example `fmi2Terminated` after a step returned fmi2Discard.
    pub fn get_boolean_status(&self, kind: fmi2StatusKind) -> Result<bool, CallError> {
        let mut v: fmi2Boolean = fmi2False;
        // SAFETY: live instance; v is a valid out-pointer.
        let s = unsafe { (self.library.functions.fmi2GetBooleanStatus)(self.component, kind, &mut v) };
        self.check("fmi2GetBooleanStatus", s).map(|_| v != fmi2False)
    }
    /// `fmi2GetRealStatus`, for example `fmi2LastSuccessfulTime` after a discarded step.
    pub fn get_real_status(&self, kind: fmi2StatusKind) -> Result<f64, CallError> {
        let mut v = 0.0;
        // SAFETY: live instance; v is a valid out-pointer.
        let s = unsafe { (self.library.functions.fmi2GetRealStatus)(self.component, kind, &mut v) };
        self.check("fmi2GetRealStatus", s).map(|_| v)
    }
    pub fn directional_derivative(&self, unknown: &[u32], known: &[u32], seed: &[f64], out: &mut [f64]) -> Result<fmi2Status, CallError> {
        assert!(known.len() == seed.len() && unknown.len() == out.len());
        // SAFETY: live instance; array lengths as asserted.
        let s = unsafe {
            (self.library.functions.fmi2GetDirectionalDerivative)(self.component, unknown.as_ptr(), unknown.len(), known.as_ptr(), known.len(), seed.as_ptr(), out.as_mut_ptr())
        };
        self.check("fmi2GetDirectionalDerivative", s)
    }

    /// Save the instance's state; the state lives until the instance is dropped.
    pub fn get_state(&mut self) -> Result<FmuState, CallError> {
        let mut p: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: live instance; p is a valid out-pointer.
        let s = unsafe { (self.library.functions.fmi2GetFMUstate)(self.component, &mut p) };
        self.check("fmi2GetFMUstate", s)?;
        self.states.push(p);
        Ok(FmuState(p))
    }
    /// Overwrite a state saved before (the standard lets the FMU reuse its memory).
    pub fn update_state(&mut self, state: &mut FmuState) -> Result<fmi2Status, CallError> {
        let old = state.0;
        // SAFETY: live instance; state.0 came from this instance.
        let s = unsafe { (self.library.functions.fmi2GetFMUstate)(self.component, &mut state.0) };
        if state.0 != old {
            // The FMU chose new memory: track the pointer it returned.
            if let Some(slot) = self.states.iter_mut().find(|p| **p == old) {
                *slot = state.0;
            }
        }
        self.check("fmi2GetFMUstate", s)
    }
    pub fn set_state(&self, state: &FmuState) -> Result<fmi2Status, CallError> {
        // SAFETY: live instance; state.0 came from this instance and is not freed.
        self.check("fmi2SetFMUstate", unsafe { (self.library.functions.fmi2SetFMUstate)(self.component, state.0) })
    }
    pub fn serialize_state(&self, state: &FmuState) -> Result<Vec<u8>, CallError> {
        let mut n = 0usize;
        // SAFETY: live instance and state; n is a valid out-pointer.
        let s = unsafe { (self.library.functions.fmi2SerializedFMUstateSize)(self.component, state.0, &mut n) };
        self.check("fmi2SerializedFMUstateSize", s)?;
        let mut bytes = vec![0u8; n];
        // SAFETY: the buffer has n bytes.
        let s = unsafe { (self.library.functions.fmi2SerializeFMUstate)(self.component, state.0, bytes.as_mut_ptr() as *mut fmi2Byte, n) };
        self.check("fmi2SerializeFMUstate", s)?;
        Ok(bytes)
    }
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState, CallError> {
        let mut p: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: live instance; the buffer has bytes.len() bytes; p is a valid out-pointer.
        let s = unsafe { (self.library.functions.fmi2DeSerializeFMUstate)(self.component, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut p) };
        self.check("fmi2DeSerializeFMUstate", s)?;
        self.states.push(p);
        Ok(FmuState(p))
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        for mut p in self.states.drain(..) {
            // SAFETY: each state came from this live instance and is freed once.
            unsafe { (self.library.functions.fmi2FreeFMUstate)(self.component, &mut p) };
        }
        // SAFETY: the instance is live and freed once; the sink and callbacks outlive this call.
        unsafe { (self.library.functions.fmi2FreeInstance)(self.component) };
    }
}
