//! The cgs units the project uses, with their SI base-unit exponents and factors, so that a
//! master can check and convert units on a connection.

use crate::schema::{BaseUnit, Unit};

/// (name, kg, m, s, rad, factor to SI)
const CGS: &[(&str, i32, i32, i32, i32, f64)] = &[
    ("s", 0, 0, 1, 0, 1.0),
    ("1/s", 0, 0, -1, 0, 1.0),
    ("cm", 0, 1, 0, 0, 1e-2),
    ("cm/s", 0, 1, -1, 0, 1e-2),
    ("cm2", 0, 2, 0, 0, 1e-4),
    ("cm2/s", 0, 2, -1, 0, 1e-4),
    ("cm3", 0, 3, 0, 0, 1e-6),
    ("cm3/s", 0, 3, -1, 0, 1e-6),
    ("cm3/s2", 0, 3, -2, 0, 1e-6),
    ("g", 1, 0, 0, 0, 1e-3),
    ("g/cm3", 1, -3, 0, 0, 1e3),
    ("dyn", 1, 1, -2, 0, 1e-5),
    ("dyn/cm", 1, 0, -2, 0, 1e-3),
    ("dyn/cm2", 1, -1, -2, 0, 0.1),
    ("dyn/cm3", 1, -2, -2, 0, 10.0),
    ("dyn.s/cm3", 1, -2, -1, 0, 10.0),
    ("P", 1, -1, -1, 0, 0.1),
    // resistance: dyn s / cm^5 = 1e5 Pa s / m^3
    ("dyn.s/cm5", 1, -4, -1, 0, 1e5),
    // compliance: cm^5 / dyn = 1e-5 m^4 s^2 / kg
    ("cm5/dyn", -1, 4, 2, 0, 1e-5),
    // a lumen area's compliance dA/dp: cm^4 / dyn = 1e-3 m^3 s^2 / kg
    ("cm4/dyn", -1, 3, 2, 0, 1e-3),
    // a wall's velocity per pressure d(u.n)/dp: (cm/s) / (dyn/cm^2) = cm^2 s / g = 0.1 m^2 s / kg
    ("cm2.s/g", -1, 2, 1, 0, 0.1),
    // a force per velocity (an impedance of a node): dyn s / cm = g / s
    ("g/s", 1, 0, -1, 0, 1e-3),
    // inertance: dyn s^2 / cm^5 = g / cm^4
    ("g/cm4", 1, -4, 0, 0, 1e5),
    ("rad", 0, 0, 0, 1, 1.0),
    ("rad/s", 0, 0, -1, 1, 1.0),
];

/// The unit definition of a cgs unit, or `None` if the project does not know it.
pub fn cgs(name: &str) -> Option<Unit> {
    CGS.iter().find(|u| u.0 == name).map(|&(name, kg, m, s, rad, factor)| {
        let nz = |e: i32| (e != 0).then_some(e);
        Unit {
            name: name.to_string(),
            base_unit: Some(BaseUnit {
                kg: nz(kg),
                m: nz(m),
                s: nz(s),
                rad: nz(rad),
                factor: (factor != 1.0).then_some(factor),
                ..BaseUnit::default()
            }),
        }
    })
}

/// Names of all known units, for error messages.
pub fn known() -> Vec<&'static str> {
    CGS.iter().map(|u| u.0).collect()
}
