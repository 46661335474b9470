//! From a component's variable table to its modelDescription.

use crate::schema::*;
use crate::table::{Feedthrough, Value, VariableTable};
use crate::units;

/// What a component says about itself; the rest of the modelDescription comes from its table.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    pub model_name: String,
    /// The `.so` inside the `.fmu` is `binaries/linux64/<model_identifier>.so`.
    pub model_identifier: String,
    pub description: String,
    pub version: String,
    pub provides_directional_derivative: bool,
    /// (start, stop, step) in seconds.
    pub default_experiment: Option<(f64, f64, f64)>,
}

/// The log categories every component of the project declares, with their meaning.
/// `fmi2SetDebugLogging` accepts exactly these names.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "Warnings: the computation goes on but something is not quite right"),
    ("logStatusError", "Errors: why a call returned fmi2Error (bad parameter, illegal call sequence, NaN input)"),
    ("logStatusFatal", "Fatal errors: a panic inside the model"),
    ("logEvents", "Initialization, parameter summary, resets and state restores"),
    ("logCalls", "Every FMI call with its arguments (verbose)"),
];

#[derive(Debug, Clone, PartialEq)]
pub enum BuildError {
    UnknownUnit { variable: String, unit: String },
    UnknownFeedthroughInput { output: String, input: String },
}

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BuildError::UnknownUnit { variable, unit } => write!(
                f,
                "variable '{variable}' has unit '{unit}', which is not a known cgs unit (known: {})",
                units::known().join(", ")
            ),
            BuildError::UnknownFeedthroughInput { output, input } => {
                write!(f, "output '{output}' is declared to depend on '{input}', which is not an input")
            }
        }
    }
}
impl std::error::Error for BuildError {}

/// The GUID is derived from everything the binary and the XML must agree on, so that a
/// modelDescription and a binary from different versions of a table never match.
pub fn guid(info: &ModelInfo, table: &VariableTable) -> String {
    let canonical = format!("{}|{}|{:?}", info.model_identifier, info.version, table.variables);
    let namespace = uuid::Uuid::from_bytes(*b"fsi-arteries-fmu");
    format!("{{{}}}", uuid::Uuid::new_v5(&namespace, canonical.as_bytes()))
}

/// Build the modelDescription of a component from its info and variable table.
pub fn build(info: &ModelInfo, table: &VariableTable) -> Result<ModelDescription, BuildError> {
    let mut unit_names: Vec<String> = Vec::new();
    let mut variables = Vec::with_capacity(table.variables.len());
    for v in &table.variables {
        let mut sv = ScalarVariable {
            name: v.name.clone(),
            value_reference: v.vr,
            description: (!v.description.is_empty()).then(|| v.description.clone()),
            causality: Some(v.causality),
            variability: Some(v.variability),
            initial: v.initial,
            real: None,
            integer: None,
            boolean: None,
            string: None,
            enumeration: None,
        };
        match &v.value {
            Value::Real { start, unit, range } => {
                if let Some(u) = unit {
                    if units::cgs(u).is_none() {
                        return Err(BuildError::UnknownUnit { variable: v.name.clone(), unit: u.clone() });
                    }
                    if !unit_names.contains(u) {
                        unit_names.push(u.clone());
                    }
                }
                sv.real = Some(RealAttributes {
                    unit: unit.clone(),
                    min: range.min.is_finite().then_some(range.min),
                    max: range.max.is_finite().then_some(range.max),
                    start: *start,
                    ..RealAttributes::default()
                });
            }
            Value::Integer { start, min, max } => {
                sv.integer = Some(IntegerAttributes { start: *start, min: *min, max: *max, ..Default::default() })
            }
            Value::Boolean { start } => sv.boolean = Some(BooleanAttributes { start: *start, ..Default::default() }),
            Value::String { start } => sv.string = Some(StringAttributes { start: start.clone(), ..Default::default() }),
        }
        variables.push(sv);
    }
    unit_names.sort();

    let index_of = |name: &str| table.index_of(name).map(|i| i as u32 + 1);
    let mut outputs = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, v) in table.variables.iter().enumerate() {
        let index = i as u32 + 1;
        if v.causality == Causality::Output {
            let dependencies = match v.feedthrough.as_ref().unwrap_or(&Feedthrough::None) {
                Feedthrough::None => String::new(),
                Feedthrough::On(inputs) => {
                    let mut idx = Vec::new();
                    for input in inputs {
                        match (index_of(input), table.by_name(input)) {
                            (Some(k), Some(w)) if w.causality == Causality::Input => idx.push(k),
                            _ => {
                                return Err(BuildError::UnknownFeedthroughInput {
                                    output: v.name.clone(),
                                    input: input.clone(),
                                })
                            }
                        }
                    }
                    idx.sort();
                    idx.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
                }
            };
            outputs.push(Unknown { index, dependencies: Some(dependencies) });
        }
        // Outputs computed in Initialization Mode are initial unknowns; without a dependencies
        // attribute they are declared to depend on all inputs and exact parameters.
        let calculated = matches!(v.initial, Some(Initial::Approx) | Some(Initial::Calculated));
        if calculated && matches!(v.causality, Causality::Output | Causality::CalculatedParameter) {
            initial_unknowns.push(Unknown { index, dependencies: None });
        }
    }

    Ok(ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.clone(),
        guid: guid(info, table),
        description: Some(info.description.clone()),
        version: Some(info.version.clone()),
        generation_tool: Some(format!("fsi-arteries model-description {}", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        model_exchange: None,
        co_simulation: Some(CoSimulation {
            model_identifier: info.model_identifier.clone(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(true),
            max_output_derivative_order: Some(0),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(info.provides_directional_derivative),
        }),
        unit_definitions: (!unit_names.is_empty()).then(|| UnitDefinitions {
            units: unit_names.iter().map(|u| units::cgs(u).expect("checked above")).collect(),
        }),
        type_definitions: None,
        log_categories: Some(LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| Category { name: n.to_string(), description: Some(d.to_string()) })
                .collect(),
        }),
        default_experiment: info.default_experiment.map(|(start, stop, step)| DefaultExperiment {
            start_time: Some(start),
            stop_time: Some(stop),
            tolerance: None,
            step_size: Some(step),
        }),
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: (!outputs.is_empty()).then_some(Unknowns { unknowns: outputs }),
            derivatives: None,
            initial_unknowns: (!initial_unknowns.is_empty()).then_some(Unknowns { unknowns: initial_unknowns }),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::Range;

    fn sample() -> (ModelInfo, VariableTable) {
        let mut t = VariableTable::new();
        t.input("flow", "cm3/s", 0.0, "inflow");
        t.output("pressure", "dyn/cm2", Feedthrough::On(vec!["flow".into()]), "pressure");
        t.output("dP_dQ", "dyn.s/cm5", Feedthrough::None, "step derivative");
        t.parameter("R", "dyn.s/cm5", 1000.0, Range::NON_NEGATIVE, "resistance");
        t.integer_parameter("mode", 0, 0, 1, "mode");
        t.string_parameter("table", "a.csv", "file");
        let info = ModelInfo {
            model_name: "sample".into(),
            model_identifier: "sample".into(),
            description: "a sample".into(),
            version: "1".into(),
            provides_directional_derivative: true,
            default_experiment: Some((0.0, 1.0, 1e-3)),
        };
        (info, t)
    }

    #[test]
    fn round_trip_through_xml() {
        let (info, t) = sample();
        let md = build(&info, &t).unwrap();
        let xml = md.to_xml();
        let back = ModelDescription::from_xml(&xml).unwrap();
        assert_eq!(back, md, "{xml}");
        let outputs = &back.model_structure.outputs.as_ref().unwrap().unknowns;
        assert_eq!(outputs[0].dependencies.as_deref(), Some("1"));
        assert_eq!(outputs[1].dependencies.as_deref(), Some(""));
        assert!(xml.contains(r#"<Unit name="dyn/cm2">"#), "{xml}");
    }

    #[test]
    fn guid_changes_with_the_table() {
        let (info, mut t) = sample();
        let g1 = guid(&info, &t);
        t.parameter("extra", "", 0.0, Range::ANY, "");
        assert_ne!(g1, guid(&info, &t));
    }

    #[test]
    fn unknown_unit_is_named() {
        let (info, mut t) = sample();
        t.parameter("x", "furlong", 0.0, Range::ANY, "");
        let e = build(&info, &t).unwrap_err().to_string();
        assert!(e.contains("'x'") && e.contains("furlong"), "{e}");
    }

    #[test]
    fn reads_a_third_party_description() {
        // Shape of a tool-exported FMU: ModelExchange and CoSimulation, type definitions,
        // an enumeration, vendor annotations, attributes this model does not know.
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BouncingBall" guid="{1AE5E10D}" generationDateAndTime="2020-01-01T00:00:00Z">
  <ModelExchange modelIdentifier="BouncingBall" canGetAndSetFMUstate="true"/>
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true">
    <SourceFiles><File name="a.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/><DisplayUnit name="cm" factor="100"/></Unit></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Position"><Real quantity="Length" unit="m"/></SimpleType></TypeDefinitions>
  <VendorAnnotations><Tool name="x"><a/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="h" valueReference="1" causality="output" initial="exact"><Real declaredType="Position" start="1" reinit="true"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="M" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>"#;
        let md = ModelDescription::from_xml(xml).unwrap();
        assert_eq!(md.co_simulation.as_ref().unwrap().model_identifier, "BouncingBall");
        assert_eq!(md.model_variables.variables.len(), 3);
        assert_eq!(md.model_variables.variables[2].base_type(), Some(BaseType::Integer));
        assert_eq!(md.model_structure.outputs.unwrap().unknowns[0].dependency_indices(), None);
    }

    #[test]
    fn malformed_description_is_an_error_that_says_so() {
        let e = ModelDescription::from_xml("<fmiModelDescription fmiVersion=\"2.0\"/>").unwrap_err();
        assert!(e.to_string().contains("not a valid FMI 2.0 model description"), "{e}");
        let e = ModelDescription::from_xml(
            r#"<fmiModelDescription fmiVersion="3.0" modelName="a" guid="g"><ModelVariables/><ModelStructure/></fmiModelDescription>"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("supports FMI 2.0 only"), "{e}");
    }

    /// An FMI 3.0 description as the Reference-FMUs ship it: no guid, an instantiationToken,
    /// typed variable elements. It was refused with "missing field `@guid`" (issue 18, point 16).
    #[test]
    fn an_fmi_3_description_is_refused_as_fmi_3() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall" instantiationToken="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}">
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="exact" start="1"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="1"/></ModelStructure>
</fmiModelDescription>"#;
        let e = ModelDescription::from_xml(xml).unwrap_err().to_string();
        assert!(e.contains("fmiVersion=\"3.0\": this is an FMI 3 FMU, and the master supports FMI 2.0 only"), "{e}");
        assert!(!e.contains("guid"), "{e}");
        let e = ModelDescription::from_xml(&xml.replace("3.0", "1.0")).unwrap_err().to_string();
        assert!(e.contains("FMI 1 FMU"), "{e}");
    }
}
