//! The variable table a component declares once, in Rust, next to the code that reads and
//! writes the variables. The modelDescription is generated from it, and the FMI glue uses the
//! same table at run time (value references, causality checks, ranges, start values).
//!
//! Value references are assigned in declaration order, separately per base type, so the
//! elements of a vector (`name[1]`, `name[2]`, ...) have contiguous value references and one
//! `fmi2GetReal` moves a whole interface field.

use std::collections::HashMap;

use crate::schema::{BaseType, Causality, Initial, Variability};

/// The valid range of a parameter. `min`/`max` are written into the modelDescription
/// (inclusive, as the standard reads them); `min_exclusive` tightens the lower bound for the
/// check made at `fmi2ExitInitializationMode` (a capacitance must be > 0, not ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    pub min_exclusive: bool,
}

impl Range {
    pub const ANY: Range = Range { min: f64::NEG_INFINITY, max: f64::INFINITY, min_exclusive: false };
    pub const NON_NEGATIVE: Range = Range { min: 0.0, max: f64::INFINITY, min_exclusive: false };
    pub const POSITIVE: Range = Range { min: 0.0, max: f64::INFINITY, min_exclusive: true };
    pub fn closed(min: f64, max: f64) -> Range {
        Range { min, max, min_exclusive: false }
    }
    pub fn contains(&self, x: f64) -> bool {
        let above = if self.min_exclusive { x > self.min } else { x >= self.min };
        above && x <= self.max
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let lo = if self.min_exclusive { "(" } else { "[" };
        let hi = if self.max.is_finite() { "]" } else { ")" };
        let fmt_bound = |x: f64| {
            if x == f64::INFINITY {
                "inf".to_string()
            } else if x == f64::NEG_INFINITY {
                "-inf".to_string()
            } else {
                format!("{x}")
            }
        };
        let lo = if self.min.is_finite() { lo } else { "(" };
        write!(f, "{lo}{}, {}{hi}", fmt_bound(self.min), fmt_bound(self.max))
    }
}

/// Which inputs an output depends on directly (within the same communication point).
#[derive(Debug, Clone, PartialEq)]
pub enum Feedthrough {
    /// No direct dependence on any input (`dependencies=""`).
    None,
    /// Depends on the named inputs.
    On(Vec<String>),
}

/// Start value and type-specific attributes of one variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real { start: Option<f64>, unit: Option<String>, range: Range },
    Integer { start: Option<i32>, min: Option<i32>, max: Option<i32> },
    Boolean { start: Option<bool> },
    String { start: Option<String> },
}

impl Value {
    pub fn base_type(&self) -> BaseType {
        match self {
            Value::Real { .. } => BaseType::Real,
            Value::Integer { .. } => BaseType::Integer,
            Value::Boolean { .. } => BaseType::Boolean,
            Value::String { .. } => BaseType::String,
        }
    }
}

/// One declared variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    /// Value reference, unique within its base type.
    pub vr: u32,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub value: Value,
    /// For outputs: which inputs they depend on directly.
    pub feedthrough: Option<Feedthrough>,
}

/// Handle to a Real variable: its value reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RealVar(pub u32);
/// Handle to contiguous Real variables `name[1..=len]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RealVec {
    pub first: u32,
    pub len: u32,
}
impl RealVec {
    pub fn at(&self, i: usize) -> RealVar {
        assert!(i < self.len as usize, "element {i} of a vector of {}", self.len);
        RealVar(self.first + i as u32)
    }
}
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct IntegerVar(pub u32);
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StringVar(pub u32);

/// The table of a component's variables, in declaration order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VariableTable {
    pub variables: Vec<Variable>,
    next_vr: [u32; 4],
    /// Index into `variables` by name, and by value reference per base type: look-ups stay
    /// O(1) for tables of tens of thousands of interface variables.
    by_name: HashMap<String, usize>,
    by_vr: [Vec<usize>; 4],
}

fn type_slot(t: BaseType) -> usize {
    match t {
        BaseType::Real => 0,
        BaseType::Integer => 1,
        BaseType::Boolean => 2,
        BaseType::String => 3,
    }
}

impl VariableTable {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a variable; its value reference is the next free one of its base type.
    fn push(&mut self, mut v: Variable) -> u32 {
        let index = self.variables.len();
        let previous = self.by_name.insert(v.name.clone(), index);
        assert!(previous.is_none(), "variable '{}' declared twice", v.name);
        let slot = type_slot(v.value.base_type());
        v.vr = self.next_vr[slot];
        self.next_vr[slot] += 1;
        self.by_vr[slot].push(index);
        let vr = v.vr;
        self.variables.push(v);
        vr
    }

    /// Number of variables of a base type (the value references are 0..count).
    pub fn count(&self, t: BaseType) -> usize {
        self.next_vr[type_slot(t)] as usize
    }

    /// The variable of a base type with a given value reference.
    pub fn get(&self, t: BaseType, vr: u32) -> Option<&Variable> {
        self.by_vr[type_slot(t)].get(vr as usize).map(|&i| &self.variables[i])
    }

    /// Position of a variable in declaration order (0-based).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    fn real(
        &mut self,
        name: &str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        start: Option<f64>,
        unit: &str,
        range: Range,
        description: &str,
    ) -> RealVar {
        RealVar(self.push(Variable {
            name: name.to_string(),
            vr: 0,
            description: description.to_string(),
            causality,
            variability,
            initial,
            value: Value::Real { start, unit: (!unit.is_empty()).then(|| unit.to_string()), range },
            feedthrough: None,
        }))
    }

    /// A fixed Real parameter (settable before initialization only).
    pub fn parameter(&mut self, name: &str, unit: &str, default: f64, range: Range, description: &str) -> RealVar {
        assert!(range.contains(default), "default of '{name}' outside its range");
        self.real(name, Causality::Parameter, Variability::Fixed, Some(Initial::Exact), Some(default), unit, range, description)
    }

    /// A vector of fixed Real parameters `name[1..=len]`, each with the same default.
    pub fn parameter_vec(&mut self, name: &str, defaults: &[f64], unit: &str, range: Range, description: &str) -> RealVec {
        let mut first = None;
        for (i, &d) in defaults.iter().enumerate() {
            let vr = self.parameter(&format!("{name}[{}]", i + 1), unit, d, range, description);
            first.get_or_insert(vr.0);
        }
        RealVec { first: first.expect("a vector has at least one element"), len: defaults.len() as u32 }
    }

    /// A continuous Real input with its start value.
    pub fn input(&mut self, name: &str, unit: &str, start: f64, description: &str) -> RealVar {
        self.real(name, Causality::Input, Variability::Continuous, None, Some(start), unit, Range::ANY, description)
    }

    /// A vector of continuous Real inputs `name[1..=len]`, all starting at `start`.
    pub fn input_vec(&mut self, name: &str, len: usize, unit: &str, start: f64, description: &str) -> RealVec {
        self.input_vec_starting(name, &vec![start; len], unit, description)
    }

    /// A vector of continuous Real inputs `name[1..=len]`, each with its own start value.
    pub fn input_vec_starting(&mut self, name: &str, starts: &[f64], unit: &str, description: &str) -> RealVec {
        let mut first = None;
        for (i, &start) in starts.iter().enumerate() {
            let vr = self.input(&format!("{name}[{}]", i + 1), unit, start, description);
            first.get_or_insert(vr.0);
        }
        RealVec { first: first.expect("a vector has at least one element"), len: starts.len() as u32 }
    }

    /// A continuous Real output computed by the model; `feedthrough` names the inputs it
    /// depends on directly.
    pub fn output(&mut self, name: &str, unit: &str, feedthrough: Feedthrough, description: &str) -> RealVar {
        let vr = self.real(name, Causality::Output, Variability::Continuous, Some(Initial::Calculated), None, unit, Range::ANY, description);
        self.variables.last_mut().expect("just pushed").feedthrough = Some(feedthrough);
        vr
    }

    /// A vector of continuous Real outputs `name[1..=len]`.
    pub fn output_vec(&mut self, name: &str, len: usize, unit: &str, feedthrough: Feedthrough, description: &str) -> RealVec {
        let mut first = None;
        for i in 0..len {
            let vr = self.output(&format!("{name}[{}]", i + 1), unit, feedthrough.clone(), description);
            first.get_or_insert(vr.0);
        }
        RealVec { first: first.expect("a vector has at least one element"), len: len as u32 }
    }

    /// A fixed Integer parameter with an inclusive range (used for choices such as a mode).
    pub fn integer_parameter(&mut self, name: &str, default: i32, min: i32, max: i32, description: &str) -> IntegerVar {
        assert!((min..=max).contains(&default), "default of '{name}' outside its range");
        IntegerVar(self.push(Variable {
            name: name.to_string(),
            vr: 0,
            description: description.to_string(),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            value: Value::Integer { start: Some(default), min: Some(min), max: Some(max) },
            feedthrough: None,
        }))
    }

    /// A String constant (causality local): a fact about the FMU that tools read from its
    /// modelDescription, such as the hash of the mesh it was packaged with.
    pub fn string_constant(&mut self, name: &str, value: &str, description: &str) -> StringVar {
        StringVar(self.push(Variable {
            name: name.to_string(),
            vr: 0,
            description: description.to_string(),
            causality: Causality::Local,
            variability: Variability::Constant,
            initial: Some(Initial::Exact),
            value: Value::String { start: Some(value.to_string()) },
            feedthrough: None,
        }))
    }

    /// A fixed String parameter.
    pub fn string_parameter(&mut self, name: &str, default: &str, description: &str) -> StringVar {
        StringVar(self.push(Variable {
            name: name.to_string(),
            vr: 0,
            description: description.to_string(),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            value: Value::String { start: Some(default.to_string()) },
            feedthrough: None,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_contiguous_per_type() {
        let mut t = VariableTable::new();
        let a = t.parameter("a", "", 1.0, Range::ANY, "");
        let m = t.integer_parameter("mode", 0, 0, 1, "");
        let v = t.output_vec("v", 3, "cm", Feedthrough::None, "");
        assert_eq!(a, RealVar(0));
        assert_eq!(m, IntegerVar(0));
        assert_eq!(v, RealVec { first: 1, len: 3 });
        assert_eq!(t.get(BaseType::Real, 3).unwrap().name, "v[3]");
        assert_eq!(t.count(BaseType::Real), 4);
    }

    #[test]
    fn range_bounds() {
        assert!(!Range::POSITIVE.contains(0.0));
        assert!(Range::NON_NEGATIVE.contains(0.0));
        assert!(!Range::NON_NEGATIVE.contains(f64::NAN));
        assert_eq!(Range::POSITIVE.to_string(), "(0, inf)");
        assert_eq!(Range::closed(0.0, 1.0).to_string(), "[0, 1]");
    }
}
