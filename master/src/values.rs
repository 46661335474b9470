//! Values of any numeric FMI type as f64, so that links and output columns hold one kind of
//! number: a Real as it is, an Integer (or Enumeration) exactly (every i32 is an f64), a
//! Boolean as 0 or 1. Only Real inputs take derivatives (`fmi2SetRealInputDerivatives`).

use fmi::import::{CallError, Slave};
use fmi::model_description::BaseType;

/// `out[i]` = the value of `vrs[i]`, all of type `kind`.
pub fn get(slave: &Slave, kind: BaseType, vrs: &[u32], out: &mut [f64]) -> Result<(), CallError> {
    match kind {
        BaseType::Integer => {
            let mut v = vec![0; vrs.len()];
            slave.get_integer(vrs, &mut v)?;
            out.iter_mut().zip(&v).for_each(|(o, x)| *o = *x as f64);
        }
        BaseType::Boolean => {
            let mut v = vec![false; vrs.len()];
            slave.get_boolean(vrs, &mut v)?;
            out.iter_mut().zip(&v).for_each(|(o, b)| *o = if *b { 1.0 } else { 0.0 });
        }
        // Ports are Real, Integer or Boolean (bind refuses String ports).
        _ => {
            slave.get_real(vrs, out)?;
        }
    }
    Ok(())
}

/// Set `vrs[i]` to `values[i]`; an Integer or Boolean link only ever carries values read by
/// `get` from a port of the same type, so the conversions back are exact.
pub fn set(slave: &Slave, kind: BaseType, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
    match kind {
        BaseType::Integer => {
            let v: Vec<i32> = values.iter().map(|x| *x as i32).collect();
            slave.set_integer(vrs, &v)?;
        }
        BaseType::Boolean => {
            let v: Vec<bool> = values.iter().map(|x| *x != 0.0).collect();
            slave.set_boolean(vrs, &v)?;
        }
        _ => {
            slave.set_real(vrs, values)?;
        }
    }
    Ok(())
}
