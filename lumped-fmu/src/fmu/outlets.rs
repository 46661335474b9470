//! The four outlet models as FMUs: parameters, documentation, and the link to their physics
//! in `windkessel.rs`. Defaults are the seed's Table 1, outlet 1, with C = 0.95e-4 cm⁵/dyn
//! (the table prints 0.95 × 10⁴; only 10⁻⁴ gives the time constant Rd·C ≈ 0.8 s).

use fmi::model_description::table::{RealVar, Range, VariableTable};
use fmi::model_description::ModelInfo;
use fmi::{Io, ModelError};

use super::outlet::Outlet;
use crate::windkessel::{Rc, Rcr, Resistance, Wk4};

fn info(name: &str, description: &str) -> ModelInfo {
    super::model_info(name, name, description, true, (0.0, 5.0, 1e-3))
}

const RP: (&str, &str, f64) = ("Rp", "Proximal resistance", 500.0);
const RD: (&str, &str, f64) = ("Rd", "Distal resistance", 8500.0);
const C: (&str, &str, f64) = ("C", "Compliance", 0.95e-4);

fn resistance(t: &mut VariableTable, (name, meaning, default): (&str, &str, f64), range: Range) -> RealVar {
    t.parameter(name, "dyn.s/cm5", default, range, meaning)
}
fn compliance(t: &mut VariableTable) -> RealVar {
    t.parameter(C.0, "cm5/dyn", C.2, Range::POSITIVE, C.1)
}
fn distal_pressure(t: &mut VariableTable) -> RealVar {
    t.parameter("Pd", "dyn/cm2", 0.0, Range::ANY, "Distal (venous) pressure")
}
fn initial_pressure(t: &mut VariableTable, meaning: &str) -> RealVar {
    t.parameter("P0", "dyn/cm2", 0.0, Range::ANY, meaning)
}

impl Outlet for Resistance {
    type Params = (RealVar, RealVar);
    const DIRECT_FEEDTHROUGH: bool = true;
    fn info() -> ModelInfo {
        info("resistance", "Resistance outlet: P = Pd + R Q")
    }
    fn documentation() -> &'static str {
        "<p>A pure resistance: <code>P = Pd + R Q</code>. It has no state; <code>dP_dQ = R</code>. \
         With R equal to the characteristic impedance &rho;c/A of a tube, a pressure wave leaves without reflection.</p>"
    }
    fn declare_parameters(t: &mut VariableTable) -> Self::Params {
        (resistance(t, ("R", "Resistance", 1000.0), Range::NON_NEGATIVE), distal_pressure(t))
    }
    fn build(p: &Self::Params, io: &Io, _q: f64) -> Result<Self, ModelError> {
        Ok(Resistance { r: io.get(p.0), pd: io.get(p.1) })
    }
    fn pressure(&self, q: f64) -> f64 {
        Resistance::pressure(self, q)
    }
    fn step(&mut self, _q0: f64, _q1: f64, _h: f64) {}
    fn dp_dq(&self, _h: f64) -> f64 {
        Resistance::dp_dq(self)
    }
    fn feedthrough(&self) -> f64 {
        self.r
    }
}

impl Outlet for Rc {
    type Params = (RealVar, RealVar, RealVar, RealVar);
    const DIRECT_FEEDTHROUGH: bool = false;
    fn info() -> ModelInfo {
        info("rc", "Two-element Windkessel: C dP/dt = Q - (P - Pd)/R")
    }
    fn documentation() -> &'static str {
        "<p>Two-element Windkessel: a compliance C in parallel with a resistance R, \
         <code>C dP/dt = Q &minus; (P &minus; Pd)/R</code>. Integrated exactly for a flow linear over the step: \
         with &tau; = RC and a = h/&tau;, <code>P(tc+h) = e<sup>&minus;a</sup> P + (1 &minus; e<sup>&minus;a</sup>) g(tc) + &phi;(a) (g(tc+h) &minus; g(tc))</code>, \
         g = Pd + R Q, &phi;(a) = 1 &minus; (1 &minus; e<sup>&minus;a</sup>)/a. The pressure is a state, so it does not depend on the \
         flow directly; <code>dP_dQ = R &phi;(h/&tau;)</code>.</p>"
    }
    fn declare_parameters(t: &mut VariableTable) -> Self::Params {
        (
            resistance(t, ("R", "Resistance", 9000.0), Range::POSITIVE),
            compliance(t),
            distal_pressure(t),
            initial_pressure(t, "Initial pressure P(t0)"),
        )
    }
    fn build(p: &Self::Params, io: &Io, _q: f64) -> Result<Self, ModelError> {
        Ok(Rc::new(io.get(p.0), io.get(p.1), io.get(p.2), io.get(p.3)))
    }
    fn pressure(&self, _q: f64) -> f64 {
        self.p
    }
    fn step(&mut self, q0: f64, q1: f64, h: f64) {
        Rc::step(self, q0, q1, h)
    }
    fn dp_dq(&self, h: f64) -> f64 {
        Rc::dp_dq(self, h)
    }
    fn feedthrough(&self) -> f64 {
        0.0
    }
}

impl Outlet for Rcr {
    type Params = (RealVar, RealVar, RealVar, RealVar, RealVar);
    const DIRECT_FEEDTHROUGH: bool = true;
    fn info() -> ModelInfo {
        info("rcr", "Three-element Windkessel (RCR): P = Pc + Rp Q, C dPc/dt = Q - (Pc - Pd)/Rd")
    }
    fn documentation() -> &'static str {
        "<p>Three-element Windkessel (seed, section 3.2.1): a proximal resistance Rp in series with a compliance C \
         in parallel with a distal resistance Rd,</p>\
         <p><code>P = Pc + Rp Q</code>, &nbsp; <code>C dPc/dt = Q &minus; (Pc &minus; Pd)/Rd</code>.</p>\
         <p>Integrated exactly for a flow linear over the step (the FMI input convention with input derivatives): \
         with &tau; = Rd C and a = h/&tau;, <code>Pc(tc+h) = e<sup>&minus;a</sup> Pc + (1 &minus; e<sup>&minus;a</sup>) g(tc) + &phi;(a) (g(tc+h) &minus; g(tc))</code>, \
         g = Pd + Rd Q, &phi;(a) = 1 &minus; (1 &minus; e<sup>&minus;a</sup>)/a. For a smooth flow sampled at the communication points \
         the error is second order in the step. Without input derivatives the flow is held at its value at tc and the \
         error is first order.</p>\
         <p><code>dP_dQ = Rp + Rd &phi;(h/&tau;)</code> is the derivative of the pressure at the end of the step with respect \
         to the flow at the end of the step, for implicit outlet coupling; <code>fmi2GetDirectionalDerivative</code> gives \
         &part;P/&part;Q = Rp at the communication point. The periodic response to Q = Q&#770; e<sup>i&omega;t</sup> has the \
         impedance <code>Z = Rp + Rd/(1 + i&omega;RdC)</code>.</p>\
         <p>Defaults: the seed's Table 1, outlet 1, with C = 0.95e-4 cm<sup>5</sup>/dyn (the table prints 0.95 &times; 10<sup>4</sup>; only \
         10<sup>&minus;4</sup> gives the time constant Rd&middot;C &asymp; 0.8 s).</p>"
    }
    fn declare_parameters(t: &mut VariableTable) -> Self::Params {
        (
            resistance(t, RP, Range::NON_NEGATIVE),
            compliance(t),
            resistance(t, RD, Range::POSITIVE),
            distal_pressure(t),
            initial_pressure(t, "Initial pressure across the compliance, Pc(t0)"),
        )
    }
    fn build(p: &Self::Params, io: &Io, _q: f64) -> Result<Self, ModelError> {
        Ok(Rcr::new(io.get(p.0), io.get(p.1), io.get(p.2), io.get(p.3), io.get(p.4)))
    }
    fn pressure(&self, q: f64) -> f64 {
        Rcr::pressure(self, q)
    }
    fn step(&mut self, q0: f64, q1: f64, h: f64) {
        Rcr::step(self, q0, q1, h)
    }
    fn dp_dq(&self, h: f64) -> f64 {
        Rcr::dp_dq(self, h)
    }
    fn feedthrough(&self) -> f64 {
        self.rp
    }
}

impl Outlet for Wk4 {
    type Params = (RealVar, RealVar, RealVar, RealVar, RealVar, RealVar);
    const DIRECT_FEEDTHROUGH: bool = true;
    fn info() -> ModelInfo {
        info("wk4", "Four-element Windkessel, inertance parallel to Rp (Stergiopulos et al. 1999)")
    }
    fn documentation() -> &'static str {
        "<p>Four-element Windkessel, the <em>parallel</em> variant (Stergiopulos, Westerhof and Westerhof 1999): \
         an inertance L in parallel with the proximal resistance Rp, both in series with C &parallel; Rd:</p>\
         <p><code>P = Pc + Rp (Q &minus; QL)</code>, &nbsp; <code>L dQL/dt = Rp (Q &minus; QL)</code>, &nbsp; \
         <code>C dPc/dt = Q &minus; (Pc &minus; Pd)/Rd</code>.</p>\
         <p>At low frequency the inertance shorts Rp; at high frequency the model is the RCR. Both states relax \
         exactly for a flow linear over the step (&tau;<sub>L</sub> = L/Rp, &tau; = Rd C). The inertance flow starts at \
         the flow at t0, so P(t0) = P0. <code>dP_dQ = Rd &phi;(h/&tau;) + Rp (1 &minus; &phi;(h/&tau;<sub>L</sub>))</code>.</p>"
    }
    fn declare_parameters(t: &mut VariableTable) -> Self::Params {
        (
            resistance(t, RP, Range::NON_NEGATIVE),
            t.parameter("L", "g/cm4", 10.0, Range::POSITIVE, "Inertance, parallel to Rp"),
            compliance(t),
            resistance(t, RD, Range::POSITIVE),
            distal_pressure(t),
            initial_pressure(t, "Initial pressure across the compliance, Pc(t0)"),
        )
    }
    fn build(p: &Self::Params, io: &Io, q: f64) -> Result<Self, ModelError> {
        Ok(Wk4::new(io.get(p.0), io.get(p.1), io.get(p.2), io.get(p.3), io.get(p.4), io.get(p.5), q))
    }
    fn pressure(&self, q: f64) -> f64 {
        Wk4::pressure(self, q)
    }
    fn step(&mut self, q0: f64, q1: f64, h: f64) {
        Wk4::step(self, q0, q1, h)
    }
    fn dp_dq(&self, h: f64) -> f64 {
        Wk4::dp_dq(self, h)
    }
    fn feedthrough(&self) -> f64 {
        self.rp
    }
}
