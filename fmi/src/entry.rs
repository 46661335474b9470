//! The generic implementation of every FMI 2.0 entry point. `export_fmu!` forwards each
//! exported C function to the function of the same name here.
//!
//! Each call goes through [`guarded`]: null instance, state machine, `catch_unwind`, logging of
//! failures. Pointer arguments are turned into slices by [`slice`]/[`slice_mut`], which handle
//! `n == 0` before any slice is made and name a NULL argument.
//!
//! # Safety
//! Every `unsafe fn` here has the contract of the FMI function it implements: pointer
//! arguments are NULL or valid for the lengths the standard gives, and a component pointer
//! was returned by `fmi2Instantiate` of the same library and not yet freed. That contract is
//! the one [`guarded`], [`get_values`] and [`set_values`] require, so the entry points call
//! them directly.

use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use model_description::table::RealVar;
use model_description::{BaseType, Causality, Variability, LOG_CATEGORIES};

use crate::ffi::*;
use crate::instance::{log_to, CallResult, Category, Failure, Instance, MAGIC};
use crate::model::{Context, Model, Step};
use crate::snapshot::{decode, encode, Snapshot, SnapshotBox, SNAPSHOT_MAGIC};
use crate::state::{FsmState, Func};

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-string payload".to_string()
    }
}

/// Run `body` on the instance behind `c` if `func` is allowed in its state; log and map
/// failures and panics to their status.
///
/// # Safety
/// `c` is NULL or a component returned by `instantiate::<M>` of this library and not yet freed
/// (the FMI contract). NULL and a wrong magic number are refused before the instance is
/// touched; the magic check is a best effort against stray pointers, not a guarantee.
unsafe fn guarded<M: Model>(c: fmi2Component, func: Func, body: impl FnOnce(&mut Instance<M>) -> CallResult) -> fmi2Status {
    let p = c as *mut Instance<M>;
    if p.is_null() {
        return fmi2Status::ERROR;
    }
    // SAFETY: non-null, so by the contract above it points to a boxed Instance<M>. Only the
    // magic field is read, through the raw pointer, before any reference to the instance exists.
    if unsafe { std::ptr::addr_of!((*p).magic).read() } != MAGIC {
        return fmi2Status::ERROR;
    }
    // SAFETY: a live instance of this library (the magic matched); the master does not call
    // one instance from two threads at once (FMI contract), so this reference is exclusive.
    let inst = unsafe { &mut *p };
    if !func.allowed_in(inst.state) {
        inst.log(
            Category::Error,
            &format!(
                "{}: illegal call sequence: not allowed in state {} (allowed in: {})",
                func.name(),
                inst.state.name(),
                func.allowed_states().join(", ")
            ),
        );
        if inst.state != FsmState::Fatal {
            inst.state = FsmState::Error;
        }
        return fmi2Status::ERROR;
    }
    if inst.logging(Category::Calls) {
        inst.log(Category::Calls, func.name());
    }
    let result = catch_unwind(AssertUnwindSafe(|| body(&mut *inst)));
    match result {
        Ok(Ok(status)) => status,
        Ok(Err(failure)) => {
            let category = if failure.status >= fmi2Status::ERROR { Category::Error } else { Category::Warning };
            inst.log(category, &format!("{}: {}", func.name(), failure.message));
            if failure.status >= fmi2Status::ERROR {
                inst.state = FsmState::Error;
            }
            failure.status
        }
        Err(payload) => {
            inst.state = FsmState::Fatal;
            inst.log(
                Category::Fatal,
                &format!("{}: panic inside the model: {}; the instance can only be freed", func.name(), panic_message(&*payload)),
            );
            fmi2Status::FATAL
        }
    }
}

/// A slice from a C array; `n == 0` gives an empty slice whatever the pointer.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Failure::error(format!("argument {what} is NULL but {n} elements were announced")));
    }
    // SAFETY: non-null and, by the FMI contract, valid for n elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(Failure::error(format!("argument {what} is NULL but {n} elements were announced")));
    }
    // SAFETY: non-null and, by the FMI contract, valid and exclusively ours for n elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

unsafe fn text(p: fmi2String) -> Option<String> {
    // SAFETY: a non-null fmi2String is a NUL-terminated C string (FMI contract).
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

fn null<T>(p: *const T, what: &str) -> Result<(), Failure> {
    if p.is_null() {
        Err(Failure::error(format!("argument {what} is NULL")))
    } else {
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction

pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null, points to the master's callback struct (FMI contract).
    let callbacks = unsafe { *functions };
    // SAFETY: FMI contract for C strings.
    let name = unsafe { text(instance_name) }.unwrap_or_default();
    let cname = CString::new(name.clone()).unwrap_or_default();
    let fail = |message: String| {
        log_to(callbacks.logger, callbacks.componentEnvironment, &cname, true, fmi2Status::ERROR, LOG_CATEGORIES[1].0, &format!("fmi2Instantiate: {message}"));
        std::ptr::null_mut()
    };
    let made = catch_unwind(AssertUnwindSafe(|| {
        if instance_name.is_null() || name.is_empty() {
            return fail("instanceName is NULL or empty".into());
        }
        if fmu_type != fmi2CoSimulation {
            return fail(format!("fmuType {fmu_type} requested; this FMU supports Co-Simulation (fmi2CoSimulation = 1) only"));
        }
        // SAFETY: FMI contract for C strings.
        let resources = match unsafe { text(resource_location) } {
            None => None,
            Some(uri) if uri.is_empty() => None,
            Some(uri) => match crate::uri::resource_path(&uri) {
                Ok(p) => Some(p),
                Err(e) => return fail(e.to_string()),
            },
        };
        let ctx = Context { instance_name: name.clone(), resources };
        let inst = match Instance::<M>::new(cname.clone(), callbacks.logger, callbacks.componentEnvironment, logging_on != fmi2False, ctx) {
            Ok(inst) => inst,
            Err(e) => return fail(e),
        };
        // SAFETY: FMI contract for C strings.
        let given = unsafe { text(guid) }.unwrap_or_default();
        if given != inst.guid {
            return fail(format!(
                "GUID mismatch: the master passed '{given}' but this binary of '{}' has GUID '{}'; the modelDescription.xml and the binary come from different builds",
                M::info().model_identifier,
                inst.guid
            ));
        }
        inst.log(Category::Events, &format!("instantiated '{}' ({})", name, M::info().model_identifier));
        Box::into_raw(Box::new(inst)) as fmi2Component
    }));
    // A panic here is a bug of ours; the master still learns why it got NULL.
    made.unwrap_or_else(|payload| fail(format!("panic while instantiating: {}", panic_message(&*payload))))
}

pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let mut ok = false;
    guarded::<M>(c, Func::FreeInstance, |inst| {
        inst.magic = 0;
        ok = true;
        Ok(fmi2Status::OK)
    });
    if ok {
        // SAFETY: `c` was boxed by `instantiate::<M>`; the magic check in `guarded` passed and
        // the magic is now cleared, so a second free of the same pointer is refused.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    }
}

// ---------------------------------------------------------------------------------------------
// Logging, experiment, initialization, termination

pub unsafe fn set_debug_logging<M: Model>(c: fmi2Component, logging_on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status {
    guarded::<M>(c, Func::SetDebugLogging, |inst| {
        let on = logging_on != fmi2False;
        // SAFETY: FMI contract (n strings).
        let cats = unsafe { slice(categories, n, "categories[]") }?;
        if cats.is_empty() {
            inst.log_enabled = [on; LOG_CATEGORIES.len()];
            return Ok(fmi2Status::OK);
        }
        for &p in cats {
            // SAFETY: FMI contract for C strings.
            let name = unsafe { text(p) }.unwrap_or_default();
            match LOG_CATEGORIES.iter().position(|(n, _)| *n == name) {
                Some(i) => inst.log_enabled[i] = on,
                None => {
                    let valid: Vec<_> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                    return Err(Failure::error(format!("unknown log category '{name}' (valid: {})", valid.join(", "))));
                }
            }
        }
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn setup_experiment<M: Model>(c: fmi2Component, _tol_defined: fmi2Boolean, _tol: f64, start: f64, _stop_defined: fmi2Boolean, _stop: f64) -> fmi2Status {
    guarded::<M>(c, Func::SetupExperiment, |inst| {
        if !start.is_finite() {
            return Err(Failure::error(format!("startTime = {start} is not finite")));
        }
        inst.start_time = start;
        inst.time = start;
        inst.dirty = true;
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, Func::EnterInitializationMode, |inst| {
        inst.state = FsmState::InitializationMode;
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, Func::ExitInitializationMode, |inst| {
        inst.ensure_model()?;
        inst.state = FsmState::StepComplete;
        if inst.logging(Category::Events) {
            let params: Vec<String> = inst
                .table
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Parameter && v.value.base_type() == BaseType::Real)
                .map(|v| format!("{} = {}", v.name, inst.io.reals[v.vr as usize]))
                .collect();
            inst.log(Category::Events, &format!("initialized at t = {}: {}", inst.time, params.join(", ")));
        }
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, Func::Terminate, |inst| {
        inst.state = FsmState::Terminated;
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, Func::Reset, |inst| {
        inst.io = inst.start_io.clone();
        inst.model = None;
        inst.dirty = true;
        inst.start_time = 0.0;
        inst.time = 0.0;
        inst.last_step = 0.0;
        inst.state = FsmState::Instantiated;
        inst.log(Category::Events, "reset to the instantiated state with start values");
        Ok(fmi2Status::OK)
    })
}

// ---------------------------------------------------------------------------------------------
// Getters and setters

/// Outputs are current when read: rebuilt in initialization mode after a change, recomputed
/// after an input changed at a communication point (direct feedthrough).
fn refresh_outputs<M: Model>(inst: &mut Instance<M>) -> Result<(), Failure> {
    match inst.state {
        FsmState::InitializationMode => {
            inst.ensure_model()?;
        }
        FsmState::StepComplete if inst.dirty => {
            if let Some(m) = inst.model.as_ref() {
                m.write_outputs(&inst.vars, &mut inst.io);
            }
            inst.dirty = false;
            let t = inst.time;
            inst.check_outputs(|| format!("from the inputs set at t = {t}"))?;
        }
        _ => {}
    }
    Ok(())
}

/// The getters' common body: check the value references, refresh the outputs, read.
///
/// # Safety
/// `c` as for [`guarded`]; `vr` and `out` are NULL or valid for `n` elements (FMI contract).
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    func: Func,
    t: BaseType,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    read: impl Fn(&Instance<M>, usize) -> T,
) -> fmi2Status {
    guarded::<M>(c, func, |inst| {
        // SAFETY: FMI contract (n value references, n values).
        let (vrs, out) = unsafe { (slice(vr, n, "vr[]")?, slice_mut(out, n, "value[]")?) };
        refresh_outputs(inst)?;
        for (&r, o) in vrs.iter().zip(out.iter_mut()) {
            inst.check_vr(t, r)?;
            *o = read(inst, r as usize);
        }
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn get_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut f64) -> fmi2Status {
    get_values::<M, f64>(c, Func::GetReal, BaseType::Real, vr, n, v, |i, k| i.io.reals[k])
}
pub unsafe fn get_integer<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status {
    get_values::<M, fmi2Integer>(c, Func::GetInteger, BaseType::Integer, vr, n, v, |i, k| i.io.integers[k])
}
pub unsafe fn get_boolean<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status {
    get_values::<M, fmi2Boolean>(c, Func::GetBoolean, BaseType::Boolean, vr, n, v, |i, k| i.io.booleans[k] as fmi2Boolean)
}
pub unsafe fn get_string<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status {
    guarded::<M>(c, Func::GetString, |inst| {
        // SAFETY: FMI contract (n value references, n values).
        let (vrs, out) = unsafe { (slice(vr, n, "vr[]")?, slice_mut(v, n, "value[]")?) };
        inst.string_out.clear();
        for &r in vrs {
            inst.check_vr(BaseType::String, r)?;
            let s = inst.io.strings[r as usize].replace('\0', " ");
            inst.string_out.push(CString::new(s).expect("NULs replaced"));
        }
        for (o, s) in out.iter_mut().zip(&inst.string_out) {
            *o = s.as_ptr();
        }
        Ok(fmi2Status::OK)
    })
}

/// May the variable be set now? Inputs always; fixed parameters before initialization ends;
/// tunable parameters always; nothing else.
fn check_settable<M: Model>(inst: &Instance<M>, t: BaseType, vr: u32) -> Result<(), Failure> {
    let v = inst.check_vr(t, vr)?;
    let before_init_end = matches!(inst.state, FsmState::Instantiated | FsmState::InitializationMode);
    match (v.causality, v.variability) {
        (Causality::Input, _) => Ok(()),
        (Causality::Parameter, Variability::Tunable) => Ok(()),
        (Causality::Parameter, _) if before_init_end => Ok(()),
        (Causality::Parameter, _) => Err(Failure::error(format!(
            "parameter '{}' is fixed: it can be set only before fmi2ExitInitializationMode (state is {})",
            v.name,
            inst.state.name()
        ))),
        (causality, _) => Err(Failure::error(format!("variable '{}' has causality {causality:?} and cannot be set", v.name))),
    }
}

/// The setters' common body: check every value reference and value, then write them all.
///
/// # Safety
/// `c` as for [`guarded`]; `vr` and `values` are NULL or valid for `n` elements (FMI contract).
unsafe fn set_values<M: Model, T: Copy>(
    c: fmi2Component,
    func: Func,
    t: BaseType,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const T,
    check: impl Fn(&str, T) -> Result<(), Failure>,
    write: impl Fn(&mut Instance<M>, usize, T),
) -> fmi2Status {
    guarded::<M>(c, func, |inst| {
        // SAFETY: FMI contract (n value references, n values).
        let (vrs, vals) = unsafe { (slice(vr, n, "vr[]")?, slice(values, n, "value[]")?) };
        // Check everything first, so that a refused call changes nothing.
        for (&r, &x) in vrs.iter().zip(vals) {
            check_settable(inst, t, r)?;
            check(&inst.check_vr(t, r)?.name, x)?;
        }
        for (&r, &x) in vrs.iter().zip(vals) {
            write(inst, r as usize, x);
        }
        if !vrs.is_empty() {
            inst.dirty = true;
        }
        Ok(fmi2Status::OK)
    })
}

fn finite(name: &str, x: f64) -> Result<(), Failure> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Failure::error(format!("value {x} for '{name}' refused: values must be finite; nothing was set")))
    }
}

pub unsafe fn set_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const f64) -> fmi2Status {
    set_values::<M, f64>(c, Func::SetReal, BaseType::Real, vr, n, v, finite, |inst, k, x| {
        inst.io.reals[k] = x;
        // A new input value without a derivative is held constant over the next step.
        inst.io.real_slopes[k] = 0.0;
    })
}
pub unsafe fn set_integer<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status {
    set_values::<M, fmi2Integer>(c, Func::SetInteger, BaseType::Integer, vr, n, v, |_, _| Ok(()), |inst, k, x| inst.io.integers[k] = x)
}
pub unsafe fn set_boolean<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status {
    set_values::<M, fmi2Boolean>(c, Func::SetBoolean, BaseType::Boolean, vr, n, v, |_, _| Ok(()), |inst, k, x| inst.io.booleans[k] = x != fmi2False)
}
pub unsafe fn set_string<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status {
    set_values::<M, fmi2String>(
        c,
        Func::SetString,
        BaseType::String,
        vr,
        n,
        v,
        |name, p| null(p, &format!("value for '{name}'")),
        // SAFETY: checked non-null above; FMI contract for C strings.
        |inst, k, p| inst.io.strings[k] = unsafe { text(p) }.unwrap_or_default(),
    )
}

// ---------------------------------------------------------------------------------------------
// FMU states

unsafe fn snapshot_ref<'a, M: Model>(state: fmi2FMUstate) -> Result<&'a mut SnapshotBox<M>, Failure> {
    null(state, "FMUstate")?;
    let p = state as *mut SnapshotBox<M>;
    // SAFETY: non-null FMU states are created by get_fmu_state/de_serialize of this library
    // (FMI contract). Only the magic is read, through the raw pointer, before a reference is
    // made; it catches most stray pointers.
    if unsafe { std::ptr::addr_of!((*p).magic).read() } != SNAPSHOT_MAGIC {
        return Err(Failure::error("FMUstate does not point to a state made by this FMU (freed already?)"));
    }
    // SAFETY: a live state of this library (the magic matched), not used elsewhere during the call.
    Ok(unsafe { &mut *p })
}

fn store_snapshot<M: Model>(slot: *mut fmi2FMUstate, snapshot: Snapshot<M>) -> Result<(), Failure> {
    null(slot, "FMUstate*")?;
    // SAFETY: non-null pointer to the master's fmi2FMUstate variable.
    let current = unsafe { *slot };
    if current.is_null() {
        let b = Box::new(SnapshotBox::<M> { magic: SNAPSHOT_MAGIC, snapshot });
        // SAFETY: as above.
        unsafe { *slot = Box::into_raw(b) as fmi2FMUstate };
    } else {
        // The standard lets a master pass back a state it got before, to be overwritten.
        // SAFETY: see snapshot_ref.
        unsafe { snapshot_ref::<M>(current) }?.snapshot = snapshot;
    }
    Ok(())
}

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guarded::<M>(c, Func::GetFMUstate, |inst| {
        store_snapshot(state, inst.snapshot())?;
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guarded::<M>(c, Func::SetFMUstate, |inst| {
        // SAFETY: see snapshot_ref.
        let s = unsafe { snapshot_ref::<M>(state) }?;
        inst.restore(&s.snapshot)?;
        inst.log(Category::Events, &format!("FMU state restored at t = {}", inst.time));
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guarded::<M>(c, Func::FreeFMUstate, |_| {
        null(state, "FMUstate*")?;
        // SAFETY: non-null pointer to the master's fmi2FMUstate variable.
        let p = unsafe { *state };
        if p.is_null() {
            return Ok(fmi2Status::OK);
        }
        // SAFETY: see snapshot_ref.
        unsafe { snapshot_ref::<M>(p) }?.magic = 0;
        // SAFETY: the box was made by store_snapshot and is freed once (magic now cleared).
        drop(unsafe { Box::from_raw(p as *mut SnapshotBox<M>) });
        // SAFETY: as above.
        unsafe { *state = std::ptr::null_mut() };
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn serialized_fmu_state_size<M: Model>(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    guarded::<M>(c, Func::SerializedFMUstateSize, |_| {
        null(size, "size*")?;
        // SAFETY: see snapshot_ref.
        let s = unsafe { snapshot_ref::<M>(state) }?;
        let n = bincode::serialized_size(&s.snapshot).map_err(|e| Failure::error(e.to_string()))? as usize;
        // SAFETY: non-null pointer to the master's size_t.
        unsafe { *size = n };
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status {
    guarded::<M>(c, Func::SerializeFMUstate, |_| {
        // SAFETY: see snapshot_ref.
        let data = encode(&unsafe { snapshot_ref::<M>(state) }?.snapshot)?;
        if size < data.len() {
            return Err(Failure::error(format!(
                "buffer of {size} bytes is too small for the serialized state of {} bytes (ask fmi2SerializedFMUstateSize)",
                data.len()
            )));
        }
        // SAFETY: FMI contract (size bytes).
        let out = unsafe { slice_mut(bytes as *mut u8, data.len(), "serializedState[]") }?;
        out.copy_from_slice(&data);
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn de_serialize_fmu_state<M: Model>(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status {
    guarded::<M>(c, Func::DeSerializeFMUstate, |inst| {
        // SAFETY: FMI contract (size bytes).
        let data = unsafe { slice(bytes as *const u8, size, "serializedState[]") }?;
        let s = decode(inst, data)?;
        store_snapshot(state, s)?;
        Ok(fmi2Status::OK)
    })
}

// ---------------------------------------------------------------------------------------------
// Derivatives

pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> fmi2Status {
    guarded::<M>(c, Func::GetDirectionalDerivative, |inst| {
        if !M::info().provides_directional_derivative {
            return Err(Failure::error("this model does not provide directional derivatives (providesDirectionalDerivative=false)"));
        }
        // SAFETY: FMI contract on the four arrays.
        let (u, k, dk, du) = unsafe {
            (
                slice(unknown, n_unknown, "vUnknown_ref[]")?,
                slice(known, n_known, "vKnown_ref[]")?,
                slice(dv_known, n_known, "dvKnown[]")?,
                slice_mut(dv_unknown, n_unknown, "dvUnknown[]")?,
            )
        };
        for &r in u {
            let v = inst.check_vr(BaseType::Real, r)?;
            if v.causality != Causality::Output {
                return Err(Failure::error(format!("unknown '{}' is not an output", v.name)));
            }
        }
        for &r in k {
            let v = inst.check_vr(BaseType::Real, r)?;
            if v.causality != Causality::Input {
                return Err(Failure::error(format!("known '{}' is not an input", v.name)));
            }
        }
        refresh_outputs(inst)?;
        let model = inst.model.as_ref().ok_or_else(|| Failure::error("the model is not initialized"))?;
        for (out, &ru) in du.iter_mut().zip(u) {
            let mut sum = 0.0;
            for (&rk, &seed) in k.iter().zip(dk) {
                sum += model.directional_derivative(&inst.vars, &inst.io, RealVar(ru), RealVar(rk))? * seed;
            }
            *out = sum;
        }
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *const f64,
) -> fmi2Status {
    guarded::<M>(c, Func::SetRealInputDerivatives, |inst| {
        // SAFETY: FMI contract (n elements each).
        let (vrs, orders, vals) = unsafe { (slice(vr, n, "vr[]")?, slice(order, n, "order[]")?, slice(value, n, "value[]")?) };
        for ((&r, &o), &x) in vrs.iter().zip(orders).zip(vals) {
            let v = inst.check_vr(BaseType::Real, r)?;
            if v.causality != Causality::Input {
                return Err(Failure::error(format!("'{}' is not an input; derivatives can be set on inputs only", v.name)));
            }
            if o != 1 {
                return Err(Failure::error(format!(
                    "derivative of order {o} for '{}': only first-order input derivatives are supported",
                    v.name
                )));
            }
            finite(&v.name, x)?;
        }
        for (&r, &x) in vrs.iter().zip(vals) {
            inst.io.real_slopes[r as usize] = x;
        }
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize, _order: *const fmi2Integer, _value: *mut f64) -> fmi2Status {
    guarded::<M>(c, Func::GetRealOutputDerivatives, |_| {
        Err(Failure::error("output derivatives are not provided (maxOutputDerivativeOrder=0)"))
    })
}

// ---------------------------------------------------------------------------------------------
// Stepping

pub unsafe fn do_step<M: Model>(c: fmi2Component, tc: f64, h: f64, _no_set_prior: fmi2Boolean) -> fmi2Status {
    guarded::<M>(c, Func::DoStep, |inst| {
        if !(h > 0.0 && h.is_finite()) {
            return Err(Failure::error(format!("communicationStepSize = {h}: it must be positive and finite")));
        }
        // tc may differ from the FMU's time by the round-off of the master's own time keeping
        // (t0 + k h against a running sum): a part in 1e9 of the time and of the last step.
        // Never of the new h: a large h must not widen the window for a wrong tc.
        let tolerance = 1e-9 * (inst.time.abs() + inst.last_step);
        if !tc.is_finite() || (tc - inst.time).abs() > tolerance {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {tc}, but the FMU is at t = {} (tolerance {tolerance:e}); restore an earlier FMU state to step from another time",
                inst.time
            )));
        }
        let end = tc + h;
        if !end.is_finite() || end == tc {
            return Err(Failure::error(format!(
                "communicationStepSize = {h} from t = {tc} ends at t = {end}: the step must move time to a finite later value"
            )));
        }
        if inst.logging(Category::Calls) {
            inst.log(Category::Calls, &format!("fmi2DoStep(tc = {tc}, h = {h})"));
        }
        let model = inst.model.as_mut().ok_or_else(|| Failure::error("the model is not initialized"))?;
        model.do_step(&inst.vars, &mut inst.io, Step { tc, h })?;
        inst.check_outputs(|| format!("in the step from t = {tc} to {end}"))?;
        // Inputs now hold their value at the new communication point.
        for &vr in &inst.real_inputs {
            let k = vr as usize;
            inst.io.reals[k] += h * inst.io.real_slopes[k];
        }
        inst.time = end;
        inst.last_step = h;
        inst.dirty = false;
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, Func::CancelStep, |_| Err(Failure::error("steps are synchronous; there is nothing to cancel")))
}

pub unsafe fn get_status<M: Model>(c: fmi2Component, _kind: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    guarded::<M>(c, Func::GetStatus, |_| Err(Failure::error("steps are synchronous (canRunAsynchronuously=false); no step status to report")))
}

pub unsafe fn get_real_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut f64) -> fmi2Status {
    guarded::<M>(c, Func::GetRealStatus, |inst| {
        null(value, "value*")?;
        if kind != fmi2LastSuccessfulTime {
            return Err(Failure::error(format!("status kind {kind}: only fmi2LastSuccessfulTime (2) is a Real status")));
        }
        // SAFETY: non-null pointer to the master's variable.
        unsafe { *value = inst.time };
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn get_integer_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, _value: *mut fmi2Integer) -> fmi2Status {
    guarded::<M>(c, Func::GetIntegerStatus, |_| Err(Failure::error(format!("status kind {kind}: there is no Integer status"))))
}

pub unsafe fn get_boolean_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    guarded::<M>(c, Func::GetBooleanStatus, |_| {
        null(value, "value*")?;
        if kind != fmi2Terminated {
            return Err(Failure::error(format!("status kind {kind}: only fmi2Terminated (3) is a Boolean status")));
        }
        // SAFETY: non-null pointer to the master's variable. The models never ask to stop.
        unsafe { *value = fmi2False };
        Ok(fmi2Status::OK)
    })
}

pub unsafe fn get_string_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status {
    guarded::<M>(c, Func::GetStringStatus, |_| Err(Failure::error(format!("status kind {kind}: there is no String status"))))
}
