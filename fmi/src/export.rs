//! `export_fmu!(Model)` defines every FMI 2.0 common and Co-Simulation function as an
//! unmangled C symbol of the component library, each forwarding to `entry::<name>::<Model>`.
//! Written out once here; `ffi::EXPORTED_FUNCTIONS` lists the same names and a test compares
//! the symbols of each built library with that list.

#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        const _: () = {
            use $crate::ffi::*;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::os::raw::c_char {
                TYPES_PLATFORM.as_ptr()
            }

            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const ::std::os::raw::c_char {
                VERSION.as_ptr()
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetDebugLogging, which the entry point requires.
                unsafe { $crate::entry::set_debug_logging::<$model>(c, on, n, cats) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(name: fmi2String, kind: fmi2Type, guid: fmi2String, res: fmi2String, f: *const fmi2CallbackFunctions, vis: fmi2Boolean, log: fmi2Boolean) -> fmi2Component {
                // SAFETY: the caller holds the FMI contract of fmi2Instantiate, which the entry point requires.
                unsafe { $crate::entry::instantiate::<$model>(name, kind, guid, res, f, vis, log) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                // SAFETY: the caller holds the FMI contract of fmi2FreeInstance, which the entry point requires.
                unsafe { $crate::entry::free_instance::<$model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(c: fmi2Component, td: fmi2Boolean, tol: fmi2Real, t0: fmi2Real, sd: fmi2Boolean, t1: fmi2Real) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetupExperiment, which the entry point requires.
                unsafe { $crate::entry::setup_experiment::<$model>(c, td, tol, t0, sd, t1) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2EnterInitializationMode, which the entry point requires.
                unsafe { $crate::entry::enter_initialization_mode::<$model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2ExitInitializationMode, which the entry point requires.
                unsafe { $crate::entry::exit_initialization_mode::<$model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2Terminate, which the entry point requires.
                unsafe { $crate::entry::terminate::<$model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2Reset, which the entry point requires.
                unsafe { $crate::entry::reset::<$model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetReal, which the entry point requires.
                unsafe { $crate::entry::get_real::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetInteger, which the entry point requires.
                unsafe { $crate::entry::get_integer::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetBoolean, which the entry point requires.
                unsafe { $crate::entry::get_boolean::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetString, which the entry point requires.
                unsafe { $crate::entry::get_string::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetReal, which the entry point requires.
                unsafe { $crate::entry::set_real::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetInteger, which the entry point requires.
                unsafe { $crate::entry::set_integer::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetBoolean, which the entry point requires.
                unsafe { $crate::entry::set_boolean::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetString, which the entry point requires.
                unsafe { $crate::entry::set_string::<$model>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetFMUstate, which the entry point requires.
                unsafe { $crate::entry::get_fmu_state::<$model>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetFMUstate, which the entry point requires.
                unsafe { $crate::entry::set_fmu_state::<$model>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2FreeFMUstate, which the entry point requires.
                unsafe { $crate::entry::free_fmu_state::<$model>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SerializedFMUstateSize, which the entry point requires.
                unsafe { $crate::entry::serialized_fmu_state_size::<$model>(c, s, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, s: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SerializeFMUstate, which the entry point requires.
                unsafe { $crate::entry::serialize_fmu_state::<$model>(c, s, bytes, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: fmi2Component, bytes: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2DeSerializeFMUstate, which the entry point requires.
                unsafe { $crate::entry::de_serialize_fmu_state::<$model>(c, bytes, size, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: fmi2Component, u: *const fmi2ValueReference, nu: usize, k: *const fmi2ValueReference, nk: usize, dk: *const fmi2Real, du: *mut fmi2Real) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetDirectionalDerivative, which the entry point requires.
                unsafe { $crate::entry::get_directional_derivative::<$model>(c, u, nu, k, nk, dk, du) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, v: *const fmi2Real) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2SetRealInputDerivatives, which the entry point requires.
                unsafe { $crate::entry::set_real_input_derivatives::<$model>(c, vr, n, order, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, v: *mut fmi2Real) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetRealOutputDerivatives, which the entry point requires.
                unsafe { $crate::entry::get_real_output_derivatives::<$model>(c, vr, n, order, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, tc: fmi2Real, h: fmi2Real, prior: fmi2Boolean) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2DoStep, which the entry point requires.
                unsafe { $crate::entry::do_step::<$model>(c, tc, h, prior) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2CancelStep, which the entry point requires.
                unsafe { $crate::entry::cancel_step::<$model>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetStatus, which the entry point requires.
                unsafe { $crate::entry::get_status::<$model>(c, k, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetRealStatus, which the entry point requires.
                unsafe { $crate::entry::get_real_status::<$model>(c, k, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetIntegerStatus, which the entry point requires.
                unsafe { $crate::entry::get_integer_status::<$model>(c, k, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetBooleanStatus, which the entry point requires.
                unsafe { $crate::entry::get_boolean_status::<$model>(c, k, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status {
                // SAFETY: the caller holds the FMI contract of fmi2GetStringStatus, which the entry point requires.
                unsafe { $crate::entry::get_string_status::<$model>(c, k, v) }
            }
        };
    };
}
