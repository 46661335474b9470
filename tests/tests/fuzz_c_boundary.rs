//! A fuzz test of the C boundary: seeded random call sequences against the exported functions
//! of packaged FMUs, a few thousand calls per component, checked against the FMI 2.0
//! Co-Simulation state machine kept here independently of `fmi::state`.
//!
//! Every status must be OK, Warning or Error (these FMUs never discard, pend or panic: Fatal
//! is a panic inside); a call the standard does not allow in the current state, or one with
//! invalid arguments, must be Error, and must say why through the logger. Deterministic: the
//! seed of a failing run is in the assertion message, with the calls that led there.

use std::ffi::CString;
use std::ptr::{null, null_mut};

use fmi::ffi::*;
use fmi::import::{callbacks, Fmu, LogSink};
use fmi::model_description::{BaseType, Causality, Variability};
use tests::fmu;

/// splitmix64: small, seeded, the same on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 > 1.0 - p
    }
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }
}

/// The standard's states this driver can reach (no asynchronous steps: never stepInProgress).
#[derive(Debug, Clone, Copy, PartialEq)]
enum S {
    Instantiated,
    Init,
    StepComplete,
    Terminated,
    Error,
}
use S::*;

/// What the driver knows of an FMU state it holds: the state machine state and time it was
/// taken at (None: a corrupted state that the FMU accepted, whose content is unknown).
type Held = Option<(S, f64)>;

struct Variable {
    vr: u32,
    t: BaseType,
    causality: Causality,
    variability: Variability,
}

struct Driver<'a> {
    f: &'a Fmu,
    rng: Rng,
    vars: Vec<Variable>,
    guid: CString,
    c: fmi2Component,
    sink: Box<LogSink>,
    callbacks: Box<fmi2CallbackFunctions>,
    s: S,
    time: f64,
    errors_logged: bool,
    states: Vec<(fmi2FMUstate, Held)>,
    bytes: Vec<(Vec<u8>, Held)>,
    trace: Vec<String>,
    /// Accepted steps and calls answered by Error, for the summary.
    steps: usize,
    errors: usize,
    errors_by: std::collections::BTreeMap<String, usize>,
}

const STATUSES: [fmi2Status; 3] = [fmi2Status::OK, fmi2Status::WARNING, fmi2Status::ERROR];

impl<'a> Driver<'a> {
    fn new(f: &'a Fmu, seed: u64) -> Driver<'a> {
        let vars = f
            .model_description
            .model_variables
            .variables
            .iter()
            .filter_map(|v| Some(Variable { vr: v.value_reference, t: v.base_type()?, causality: v.causality(), variability: v.variability() }))
            .collect();
        let sink = Box::new(LogSink::default());
        let callbacks = Box::new(callbacks(&sink));
        let guid = CString::new(f.model_description.guid.clone()).unwrap();
        Driver { f, rng: Rng(seed), vars, guid, c: null_mut(), sink, callbacks, s: Instantiated, time: 0.0, errors_logged: true, states: Vec::new(), bytes: Vec::new(), trace: Vec::new(), steps: 0, errors: 0, errors_by: Default::default() }
    }

    fn fail(&self, what: &str) -> ! {
        let tail: Vec<&String> = self.trace.iter().rev().take(12).rev().collect();
        panic!("{}: {what}\nlast calls:\n{}", self.f.model_description.model_name, tail.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("\n"));
    }

    fn logged_errors(&self) -> usize {
        self.sink.messages.lock().unwrap().iter().filter(|m| m.status >= fmi2Status::ERROR).count()
    }

    /// Check one call's status: legal and `valid` calls may succeed; the others must be Error.
    fn check(&mut self, name: &str, allowed_in: &[S], valid: bool, errors_before: usize, status: fmi2Status) -> bool {
        self.trace.push(format!("{name} in {:?} -> {}", self.s, status.name()));
        if !STATUSES.contains(&status) {
            self.fail(&format!("{name} returned {} (a panic inside, or a status these FMUs never give)", status.name()));
        }
        let legal = allowed_in.contains(&self.s);
        if !(legal && valid) && status != fmi2Status::ERROR {
            self.fail(&format!("{name} in state {:?} with valid = {valid} returned {}, not Error", self.s, status.name()));
        }
        if status == fmi2Status::ERROR {
            if self.errors_logged && self.logged_errors() == errors_before {
                self.fail(&format!("{name} returned Error without a message"));
            }
            self.errors += 1;
            *self.errors_by.entry(format!("{}@{:?}", name.split('(').next().unwrap_or(name), self.s)).or_default() += 1;
            self.s = Error;
            return false;
        }
        true
    }

    fn instantiate(&mut self) {
        // Mostly as a master would; one in five with something wrong.
        let odd = self.rng.chance(0.2);
        let name = CString::new(if odd { self.rng.pick(&["fuzz", "", "é"]) } else { "fuzz" }).unwrap();
        let real = self.f.resource_uri();
        let locations = [real.as_str(), "", "ééé/x", "http://host/x", "file://server/x", "file:///a%2"];
        let location = CString::new(if odd { self.rng.pick(&locations) } else { real.as_str() }).unwrap();
        let bad_guid = odd && self.rng.chance(0.2);
        let guid = if bad_guid { CString::new("{not-the-guid}").unwrap() } else { self.guid.clone() };
        let kind = if odd && self.rng.chance(0.2) { fmi2ModelExchange } else { fmi2CoSimulation };
        let before = self.logged_errors();
        // SAFETY: valid strings; the callbacks and their sink live in the driver, past the instance.
        let c = unsafe { (self.f.library.functions.fmi2Instantiate)(name.as_ptr(), kind, guid.as_ptr(), location.as_ptr(), &*self.callbacks, 0, 0) };
        self.trace.push(format!("fmi2Instantiate({name:?}, {kind}, bad guid {bad_guid}, {location:?}) -> {c:?}"));
        let must_fail = bad_guid || kind != fmi2CoSimulation || name.is_empty() || !(location.as_bytes().is_empty() || location.to_bytes() == real.as_bytes());
        if must_fail && !c.is_null() {
            self.fail("fmi2Instantiate accepted what it must refuse");
        }
        if c.is_null() && self.logged_errors() == before {
            self.fail("fmi2Instantiate returned NULL without a message");
        }
        if !c.is_null() {
            (self.c, self.s, self.time, self.errors_logged) = (c, Instantiated, 0.0, true);
        }
    }

    fn free_instance(&mut self) {
        let fns = self.f.library.functions;
        for (mut p, _) in self.states.drain(..) {
            // SAFETY: live instance; each state came from this library and is freed once.
            assert_ne!(unsafe { (fns.fmi2FreeFMUstate)(self.c, &mut p) }, fmi2Status::FATAL);
        }
        // SAFETY: live instance, freed once.
        unsafe { (fns.fmi2FreeInstance)(self.c) };
        self.trace.push("fmi2FreeInstance".into());
        self.c = null_mut();
    }

    fn vrs(&mut self, t: BaseType, wanted: impl Fn(&Variable) -> bool) -> (Vec<u32>, bool) {
        let candidates: Vec<u32> = self.vars.iter().filter(|v| v.t == t && wanted(v)).map(|v| v.vr).collect();
        let mut out: Vec<u32> = (0..1 + self.rng.below(3)).filter(|_| !candidates.is_empty()).map(|_| self.rng.pick(&candidates)).collect();
        let bad = out.is_empty() || self.rng.chance(0.05);
        if bad {
            out.push(10_000 + self.rng.below(5) as u32);
        }
        (out, !bad)
    }

    fn settable(&self, v: &Variable) -> bool {
        match v.causality {
            Causality::Input => true,
            Causality::Parameter => v.variability == Variability::Tunable || matches!(self.s, Instantiated | Init),
            _ => false,
        }
    }

    fn value(&mut self) -> f64 {
        match self.rng.below(30) {
            0 => f64::NAN,
            1 => 1e300,
            2 => -1.0,
            _ => self.rng.below(2000) as f64 / 10.0,
        }
    }

    fn step(&mut self) {
        let fns = self.f.library.functions;
        let c = self.c;
        let before = self.logged_errors();
        let get = [Init, StepComplete, Terminated, Error];
        let set = [Instantiated, Init, StepComplete];
        let states = [Instantiated, Init, StepComplete, Terminated, Error];
        // The next call: mostly what a master would do next, the rest at random.
        let sensible = match self.s {
            Instantiated => self.rng.pick(&[1, 2]),
            Init => self.rng.pick(&[3, 6, 7]),
            StepComplete => self.rng.pick(&[8, 8, 8, 8, 8, 6, 7, 9, 10, 11, 12]),
            Terminated => self.rng.pick(&[5, 7]),
            Error => self.rng.pick(&[5, 5, 5, 10]),
        };
        let call = if self.rng.chance(0.85) { sensible } else { self.rng.below(16) };
        // SAFETY (every call below): `c` is a live instance of this library; arrays are valid
        // for the lengths passed, or NULL with length 0; out-pointers are valid.
        unsafe {
            match call {
                1 => {
                    let start = if self.rng.chance(0.05) { f64::NAN } else { self.rng.pick(&[0.0, 1.5]) };
                    let st = (fns.fmi2SetupExperiment)(c, 0, 0.0, start, 0, 0.0);
                    if self.check("fmi2SetupExperiment", &[Instantiated], start.is_finite(), before, st) {
                        self.time = start;
                    }
                }
                2 => {
                    let st = (fns.fmi2EnterInitializationMode)(c);
                    if self.check("fmi2EnterInitializationMode", &[Instantiated], true, before, st) {
                        self.s = Init;
                    }
                }
                3 => {
                    let st = (fns.fmi2ExitInitializationMode)(c);
                    // Random parameters may be out of range: Error is a legal answer here.
                    if self.check("fmi2ExitInitializationMode", &[Init], true, before, st) {
                        self.s = StepComplete;
                    }
                }
                4 => {
                    let st = (fns.fmi2Terminate)(c);
                    if self.check("fmi2Terminate", &[StepComplete], true, before, st) {
                        self.s = Terminated;
                    }
                }
                5 => {
                    let st = (fns.fmi2Reset)(c);
                    if self.check("fmi2Reset", &states, true, before, st) {
                        (self.s, self.time) = (Instantiated, 0.0);
                    }
                }
                6 => {
                    let (vrs, valid) = self.vrs(BaseType::Real, |_| true);
                    let mut out = vec![0.0; vrs.len()];
                    let st = (fns.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
                    // In the error state the values are whatever the failed call left, for diagnosis.
                    let s = self.s;
                    if self.check("fmi2GetReal", &get, valid, before, st) && s != Error && out.iter().any(|x| !x.is_finite()) {
                        self.fail(&format!("fmi2GetReal gave a non-finite value: {out:?}"));
                    }
                }
                7 => {
                    let settable: Vec<u32> = self.vars.iter().filter(|v| v.t == BaseType::Real && self.settable(v)).map(|v| v.vr).collect();
                    let any = self.rng.chance(0.1);
                    let (vrs, mut valid) = self.vrs(BaseType::Real, |v| any || settable.contains(&v.vr));
                    let values: Vec<f64> = (0..vrs.len()).map(|_| self.value()).collect();
                    valid &= vrs.iter().all(|r| settable.contains(r)) && values.iter().all(|x| x.is_finite());
                    let st = (fns.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), values.as_ptr());
                    self.check("fmi2SetReal", &set, valid, before, st);
                }
                8 => {
                    // A wrong tc is wrong by more than any round-off of the time.
                    let off = 1e-6 * self.time.abs();
                    let tc = match self.rng.below(30) {
                        0 => self.time + 0.5 + off,
                        1 => self.time - 1000.001 - off,
                        2 => f64::NAN,
                        _ => self.time,
                    };
                    let h = match self.rng.below(30) {
                        0 => 0.0,
                        1 => -1e-3,
                        2 => f64::NAN,
                        3 => f64::INFINITY,
                        4 => 1e10,
                        5 => 1e-160,
                        6 => 1e-320,
                        _ => self.rng.pick(&[1e-4, 1e-3, 2e-3]),
                    };
                    let valid = tc == self.time && h > 0.0 && h.is_finite() && tc + h != tc;
                    let st = (fns.fmi2DoStep)(c, tc, h, 1);
                    if self.check(&format!("fmi2DoStep({tc}, {h})"), &[StepComplete], valid, before, st) {
                        self.time = tc + h;
                        self.steps += 1;
                    }
                }
                9 => {
                    let mut p: fmi2FMUstate = null_mut();
                    let st = (fns.fmi2GetFMUstate)(c, &mut p);
                    if self.check("fmi2GetFMUstate", &states, true, before, st) {
                        self.states.push((p, Some((self.s, self.time))));
                    }
                }
                10 if !self.states.is_empty() => {
                    let (p, held) = self.states[self.rng.below(self.states.len())];
                    let st = (fns.fmi2SetFMUstate)(c, p);
                    if self.check("fmi2SetFMUstate", &states, true, before, st) {
                        match held {
                            Some((s, t)) => (self.s, self.time) = (s, t),
                            // What the state holds is unknown: start over from a known state.
                            None => {
                                let st = (fns.fmi2Reset)(c);
                                self.check("fmi2Reset", &states, true, before, st);
                                (self.s, self.time) = (Instantiated, 0.0);
                            }
                        }
                    }
                }
                11 if !self.states.is_empty() => {
                    let (p, held) = self.states[self.rng.below(self.states.len())];
                    let mut n = 0usize;
                    let st = (fns.fmi2SerializedFMUstateSize)(c, p, &mut n);
                    if self.check("fmi2SerializedFMUstateSize", &states, true, before, st) {
                        let mut bytes = vec![0u8; n];
                        let st = (fns.fmi2SerializeFMUstate)(c, p, bytes.as_mut_ptr() as *mut fmi2Byte, n);
                        if self.check("fmi2SerializeFMUstate", &states, true, before, st) {
                            self.bytes.push((bytes, held));
                        }
                    }
                }
                12 if !self.bytes.is_empty() => {
                    let (mut bytes, mut held) = self.bytes[self.rng.below(self.bytes.len())].clone();
                    // Corrupt: cut short or add a byte (invalid), or flip bits anywhere (perhaps
                    // still a valid state, of unknown content).
                    let (mut valid, mut how) = (true, "intact");
                    match self.rng.below(6) {
                        0 => {
                            bytes.truncate(self.rng.below(bytes.len()));
                            (valid, how) = (false, "cut short");
                        }
                        1 => {
                            bytes.push(0);
                            (valid, how) = (false, "a trailing byte");
                        }
                        2 | 3 => {
                            how = "bits flipped";
                            for _ in 0..1 + self.rng.below(3) {
                                let i = self.rng.below(bytes.len());
                                bytes[i] ^= 1 << self.rng.below(8);
                            }
                            held = None;
                        }
                        _ => {}
                    }
                    let mut p: fmi2FMUstate = null_mut();
                    let st = (fns.fmi2DeSerializeFMUstate)(c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut p);
                    if self.check(&format!("fmi2DeSerializeFMUstate({how})"), &states, valid, before, st) {
                        self.states.push((p, held));
                    }
                }
                13 => {
                    let (cats, valid): (&[&str], bool) = match self.rng.below(3) {
                        0 => (&[], true),
                        1 => (&["logStatusError", "logEvents"], true),
                        _ => (&["logNonsense"], false),
                    };
                    let on = self.rng.chance(0.8);
                    let cs: Vec<CString> = cats.iter().map(|s| CString::new(*s).unwrap()).collect();
                    let ptrs: Vec<fmi2String> = cs.iter().map(|s| s.as_ptr()).collect();
                    let st = (fns.fmi2SetDebugLogging)(c, on as fmi2Boolean, ptrs.len(), if ptrs.is_empty() { null() } else { ptrs.as_ptr() });
                    if self.check("fmi2SetDebugLogging", &states, valid, before, st) && (cats.is_empty() || cats.contains(&"logStatusError")) {
                        self.errors_logged = on;
                    }
                }
                14 => {
                    // NULL arrays with a nonzero length.
                    let st = (fns.fmi2GetReal)(c, null(), 1, null_mut());
                    self.check("fmi2GetReal(NULL, 1)", &get, false, before, st);
                }
                15 => {
                    let st = (fns.fmi2CancelStep)(c);
                    self.check("fmi2CancelStep", &[], false, before, st);
                }
                _ => {
                    let mut t = 0.0;
                    let st = (fns.fmi2GetRealStatus)(c, fmi2LastSuccessfulTime, &mut t);
                    if self.check("fmi2GetRealStatus", &[StepComplete, Terminated], true, before, st) && t != self.time {
                        self.fail(&format!("fmi2LastSuccessfulTime is {t}, the driver's time {}", self.time));
                    }
                }
            }
        }
    }

    /// `calls` calls; an instance is freed now and then and a new one made.
    fn run(&mut self, calls: usize) -> String {
        let mut instantiations = 0;
        for _ in 0..calls {
            if self.c.is_null() {
                self.instantiate();
                instantiations += 1;
            } else if self.rng.chance(0.01) {
                self.free_instance();
            } else {
                self.step();
            }
        }
        if !self.c.is_null() {
            self.free_instance();
        }
        format!("{calls} calls: {instantiations} instantiations, {} accepted steps, {} errors {:?}", self.steps, self.errors, self.errors_by)
    }
}

#[test]
fn random_call_sequences_give_legal_statuses_and_never_panic() {
    // About a second in all (optimized test profile). Every component of `cargo xtask fmu`;
    // the 3D ones, packaged per scene, cost too much per step for this.
    let runs = [
        ("rcr", 1, 6000),
        ("solid-ring", 2, 5000),
        ("fluid-1d", 3, 4000),
        ("inflow", 4, 2000),
        ("resistance", 5, 1000),
        ("rc", 6, 1000),
        ("wk4", 7, 1000),
        ("pressure-pulse", 8, 1000),
        ("heart-motion", 9, 1000),
    ];
    for (name, seed, calls) in runs {
        let f = fmu(name);
        let mut d = Driver::new(&f, seed);
        let summary = d.run(calls);
        eprintln!("{name}: {summary}");
        // The driver must get past initialization often enough for the test to mean something.
        assert!(d.steps > calls / 20, "{name}: {summary}");
    }
}
