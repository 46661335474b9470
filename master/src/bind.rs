//! Bind a scene to FMUs: load each component, resolve every `component.variable` to value
//! references, and check connections (causality, size, unit), parameters, the coupled group
//! and the outputs. Each error names the line, the wrong name and what would be valid.

use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use fmi::import::Fmu;
use fmi::model_description::{BaseType, Causality, CoSimulation, ModelDescription, ScalarVariable};
use toml::Spanned;

use crate::scene::{Interface, LoadedScene, Scheme, SceneError};

/// A component of the scene, unpacked and loaded (not yet instantiated).
pub struct BoundComponent {
    pub name: String,
    pub fmu: Fmu,
    pub parameters: Vec<Parameter>,
}

impl BoundComponent {
    fn cs(&self) -> &CoSimulation {
        self.fmu.model_description.co_simulation.as_ref().expect("checked when loaded")
    }
    pub fn can_interpolate_inputs(&self) -> bool {
        CoSimulation::flag(self.cs().can_interpolate_inputs)
    }
    pub fn can_get_and_set_state(&self) -> bool {
        CoSimulation::flag(self.cs().can_get_and_set_fmu_state)
    }
    pub fn can_serialize_state(&self) -> bool {
        CoSimulation::flag(self.cs().can_serialize_fmu_state)
    }
}

/// A parameter value to set before initialization.
#[derive(Debug, Clone, PartialEq)]
pub enum Parameter {
    Real(u32, f64),
    Integer(u32, i32),
    Boolean(u32, bool),
    String(u32, String),
}

/// A resolved `component.variable`: one value reference for a scalar, N for a vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    pub component: usize,
    pub name: String,
    pub vrs: Vec<u32>,
    pub unit: Option<String>,
    /// Real, Integer (Enumeration included) or Boolean: every element has this type; a
    /// series.csv column may also be String.
    pub kind: BaseType,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub from: Port,
    pub to: Port,
    pub factor: f64,
    /// A Robin-data link that `coupling.interface = "robin-neumann"` added: the index of the
    /// link whose Robin data it carries.
    pub robin_of: Option<usize>,
    /// Under Robin–Neumann, the source's own value for the end of the step,
    /// `a.P.robin.ahead.x` for `a.P.x` where a offers it (`robin_ahead`): it takes the place
    /// of the predicted one as the step's first iterate.
    pub ahead: Option<Port>,
}

pub struct Bound {
    pub components: Vec<BoundComponent>,
    pub links: Vec<Link>,
    pub outputs: Vec<Port>,
    /// Indices into `components`, in serial order.
    pub group: Vec<usize>,
    pub grid: crate::timegrid::Grid,
}

/// Where packaged project components (`fmu = "name"`) are found, and where FMUs are unpacked.
pub struct Places {
    pub fmu_dir: PathBuf,
    pub unpack_dir: PathBuf,
}

fn names(vars: &[&ScalarVariable]) -> String {
    let mut n: Vec<String> = Vec::new();
    for v in vars {
        // Show a vector once, as name[1..N].
        let base = v.name.split('[').next().unwrap_or(&v.name);
        let shown = if v.name.contains('[') { format!("{base}[..]") } else { v.name.clone() };
        if !n.contains(&shown) {
            n.push(shown);
        }
    }
    if n.is_empty() {
        "none".into()
    } else {
        n.join(", ")
    }
}

/// A variable by name: a scalar, or the vector `name[1]`, `name[2]`, ...
fn resolve_variable<'a>(md: &'a ModelDescription, index: &HashMap<&str, usize>, name: &str) -> Vec<&'a ScalarVariable> {
    let vars = &md.model_variables.variables;
    if let Some(&i) = index.get(name) {
        return vec![&vars[i]];
    }
    let mut out = Vec::new();
    for k in 1.. {
        match index.get(format!("{name}[{k}]").as_str()) {
            Some(&i) => out.push(&vars[i]),
            None => break,
        }
    }
    out
}

pub fn bind(loaded: &LoadedScene, places: &Places) -> Result<Bound, SceneError> {
    let scene = &loaded.scene;
    let err = |span: &Range<usize>, m: String| loaded.error(span, m);

    let grid = crate::timegrid::grid(&scene.time).map_err(|e| err(&e.span, e.message))?;
    let limit = &scene.coupling.explicit_max_residual;
    if !(*limit.get_ref() > 0.0) {
        return Err(err(&limit.span(), format!("coupling.explicit_max_residual = {} must be positive (inf for no limit)", limit.get_ref())));
    }
    if *scene.coupling.predictor.get_ref() > 2 {
        return Err(err(&scene.coupling.predictor.span(), format!("coupling.predictor = {}: the extrapolation order is 0, 1 or 2", scene.coupling.predictor.get_ref())));
    }

    let mut components = Vec::new();
    for (name, spec) in &scene.components {
        let span = name.span();
        if name.get_ref().contains('.') {
            return Err(err(&span, format!("component name '{}' contains a '.', which separates component and variable", name.get_ref())));
        }
        let scene_stem = loaded.stem();
        let (source, span) = match (&spec.fmu, &spec.path) {
            (Some(f), None) if spec.config.is_some() => (places.fmu_dir.join("scenes").join(&scene_stem).join(format!("{}.fmu", name.get_ref())), f.span()),
            (Some(f), None) => (places.fmu_dir.join(format!("{}.fmu", f.get_ref())), f.span()),
            (None, Some(p)) => (loaded.dir().join(p.get_ref()), p.span()),
            _ => return Err(err(&span, format!("component '{}' needs exactly one of fmu = \"<project component>\" or path = \"<file.fmu>\"", name.get_ref()))),
        };
        if !source.is_file() {
            let hint = if spec.path.is_some() { String::new() } else { crate::locate::missing_hint(loaded, spec, name.get_ref(), &places.fmu_dir) };
            return Err(err(&span, format!("component '{}': {} does not exist{hint}", name.get_ref(), source.display())));
        }
        let fmu = Fmu::unpack(&source, &places.unpack_dir.join(name.get_ref())).map_err(|e| err(&span, format!("component '{}': {e}", name.get_ref())))?;
        if let Some(config) = &spec.config {
            let packaged = std::fs::read_to_string(fmu.dir.join("resources/config.toml")).ok().and_then(|t| toml::from_str::<toml::Value>(&t).ok());
            if packaged.as_ref() != Some(&packaged_form(config.get_ref(), &scene.geometry)) {
                return Err(err(
                    &config.span(),
                    format!(
                        "component '{}': {} was packaged with another config (or another version of the geometry it names); run `cargo xtask run {}` to package it for this scene",
                        name.get_ref(),
                        source.display(),
                        loaded.origin.display()
                    ),
                ));
            }
        }
        let mut parameters = Vec::new();
        for (pname, value) in &spec.parameters {
            parameters.push(parameter(&fmu.model_description, name.get_ref(), pname, value).map_err(|m| err(&value.span(), m))?);
        }
        components.push(BoundComponent { name: name.get_ref().clone(), fmu, parameters });
    }
    let meshes: Vec<Option<&str>> = components.iter().map(|c| mesh_hash(&c.fmu.model_description)).collect();
    let component_names = || components.iter().map(|c| c.name.clone()).collect::<Vec<_>>().join(", ");
    let indices: Vec<HashMap<&str, usize>> = components.iter().map(|c| c.fmu.model_description.name_index()).collect();

    // `column`: a series.csv column, which may also be a String (written as text).
    let port = |text: &Spanned<String>, want: Causality, column: bool| -> Result<Port, SceneError> {
        let span = text.span();
        let (cname, vname) = text
            .get_ref()
            .split_once('.')
            .ok_or_else(|| err(&span, format!("'{}' should be component.variable", text.get_ref())))?;
        let ci = components
            .iter()
            .position(|c| c.name == cname)
            .ok_or_else(|| err(&span, format!("unknown component '{cname}' in '{}' (components: {})", text.get_ref(), component_names())))?;
        let md = &components[ci].fmu.model_description;
        let of_kind: Vec<&ScalarVariable> = md.model_variables.variables.iter().filter(|v| v.causality() == want).collect();
        let vars = resolve_variable(md, &indices[ci], vname);
        if vars.is_empty() {
            return Err(err(&span, format!("component '{cname}' has no variable '{vname}' ({:?} variables: {})", want, names(&of_kind))));
        }
        for v in &vars {
            if v.causality() != want {
                return Err(err(&span, format!("'{}' has causality {:?}, but {:?} is needed here ({:?} variables of '{cname}': {})", v.name, v.causality(), want, want, names(&of_kind))));
            }
        }
        let kind = port_kind(text.get_ref(), &vars, column).map_err(|m| err(&span, m))?;
        Ok(Port { component: ci, name: text.get_ref().clone(), vrs: vars.iter().map(|v| v.value_reference).collect(), unit: vars[0].unit().map(String::from), kind })
    };

    let mut links: Vec<Link> = Vec::new();
    for c in &scene.connections {
        let from = port(&c.from, Causality::Output, false)?;
        let to = port(&c.to, Causality::Input, false)?;
        if from.kind != to.kind {
            return Err(err(&c.to.span(), format!("type mismatch: '{}' is {:?}, '{}' is {:?}; a connection joins variables of one type", from.name, from.kind, to.name, to.kind)));
        }
        if from.kind != BaseType::Real && c.factor != 1.0 {
            return Err(err(&c.to.span(), format!("factor = {} on the {:?} connection '{}' -> '{}': only Real connections are scaled", c.factor, from.kind, from.name, to.name)));
        }
        if let Some(m) = link_problem(&from, &to, &links).or_else(|| mesh_problem(&from, &to, &meshes, &components)) {
            return Err(err(&c.to.span(), m));
        }
        if !c.factor.is_finite() {
            return Err(err(&c.to.span(), format!("factor = {} must be finite", c.factor)));
        }
        links.push(Link { from, to, factor: c.factor, robin_of: None, ahead: None });
    }

    let mut group = Vec::new();
    for g in &scene.coupling.group {
        let i = components
            .iter()
            .position(|c| &c.name == g.get_ref())
            .ok_or_else(|| err(&g.span(), format!("unknown component '{}' in coupling.group (components: {})", g.get_ref(), component_names())))?;
        if group.contains(&i) {
            return Err(err(&g.span(), format!("'{}' appears twice in coupling.group", g.get_ref())));
        }
        if scene.coupling.scheme == Scheme::Implicit && !components[i].can_get_and_set_state() {
            return Err(err(
                &g.span(),
                format!("'{}' cannot be in the implicit group: its FMU lacks canGetAndSetFMUstate, so its steps cannot be rolled back", g.get_ref()),
            ));
        }
        group.push(i);
    }
    if scene.coupling.scheme == Scheme::Implicit && group.is_empty() {
        return Err(SceneError { file: loaded.path.clone(), line: None, message: "coupling.scheme = \"implicit\" needs coupling.group, the components to iterate".into() });
    }

    if scene.coupling.interface == Interface::RobinNeumann {
        let span = scene.coupling.group.first().map(|g| g.span()).unwrap_or(0..0);
        let added = robin_links(&links, &group, &components, &indices).map_err(|m| err(&span, m))?;
        let mut wired = Vec::new();
        for (parent, from, to) in added {
            let text = |s: String| Spanned::new(span.clone(), s);
            let (from, to) = (port(&text(from), Causality::Output, false)?, port(&text(to), Causality::Input, false)?);
            let problem = if from.kind != to.kind { Some(format!("'{}' is {:?}, '{}' is {:?}", from.name, from.kind, to.name, to.kind)) } else { link_problem(&from, &to, &links).or_else(|| mesh_problem(&from, &to, &meshes, &components)) };
            if let Some(m) = problem {
                return Err(err(&span, format!("coupling.interface = \"robin-neumann\" connects '{}' to '{}': {m} (leave the Robin data to the option)", from.name, to.name)));
            }
            wired.push(Link { from, to, factor: 1.0, robin_of: Some(parent), ahead: None });
        }
        links.extend(wired);
        // The first iterate of a step, explicit or implicit: the source's own value ahead.
        for (i, ahead) in robin_ahead(&links, &group, &indices) {
            let from = port(&Spanned::new(span.clone(), ahead), Causality::Output, false)?;
            if from.vrs.len() != links[i].from.vrs.len() {
                return Err(err(&span, format!("'{}' has {} elements, '{}' {}: a step-ahead output must match its field", from.name, from.vrs.len(), links[i].from.name, links[i].from.vrs.len())));
            }
            links[i].ahead = Some(from);
        }
    }

    let mut outputs = Vec::new();
    for o in &scene.output.variables {
        outputs.push(port(o, Causality::Output, true)?);
    }
    if scene.output.every == 0 {
        return Err(SceneError { file: loaded.path.clone(), line: None, message: "output.every must be at least 1".into() });
    }
    Ok(Bound { components, links, outputs, group, grid })
}

/// The config a component packaged for this scene carries: the scene's, with the table of the
/// geometry it names in place of the name (and the name inside it), and the mesh file's path
/// that packaging adds. Compared with the scene's, it tells a stale package from a current one.
fn packaged_form(config: &toml::Value, geometries: &std::collections::BTreeMap<String, toml::Table>) -> toml::Value {
    let mut config = config.clone();
    if let Some(table) = config.as_table_mut() {
        if let Some(name) = table.get("geometry").and_then(|g| g.as_str()).map(String::from) {
            let mut geometry = geometries.get(&name).cloned().unwrap_or_default();
            geometry.insert("name".into(), toml::Value::String(name.clone()));
            table.insert("geometry".into(), toml::Value::Table(geometry));
            table.insert("mesh".into(), toml::Value::String(format!("geometry/{name}.mesh")));
        }
    }
    config
}

/// The hash of the mesh an FMU was packaged with: its String constant `mesh.hash`, if any.
fn mesh_hash(md: &ModelDescription) -> Option<&str> {
    md.model_variables.variables.iter().find(|v| v.name == "mesh.hash").and_then(|v| v.string.as_ref()).and_then(|s| s.start.as_deref())
}

/// What forbids a vector connection between two FMUs that both carry a mesh: different
/// meshes. A vector on a mesh (a wall force per node, say) means something only on the mesh
/// it was made on, even when another mesh has as many nodes; scalars (a flow, a pressure)
/// may join FMUs of any meshes. (So may a single element of a vector, which is not told apart
/// from a scalar here.)
fn mesh_problem(from: &Port, to: &Port, meshes: &[Option<&str>], components: &[BoundComponent]) -> Option<String> {
    match (meshes[from.component], meshes[to.component]) {
        (Some(a), Some(b)) if a != b && from.vrs.len() > 1 => Some(format!(
            "mesh mismatch: '{}' is on the mesh of '{}' (mesh.hash {a}), '{}' on that of '{}' (mesh.hash {b}); a vector joins FMUs packaged with one mesh: give both components the same geometry and package the scene again (`cargo xtask run`)",
            from.name, components[from.component].name, to.name, components[to.component].name
        )),
        _ => None,
    }
}

/// What forbids the connection `from -> to` beside `links`: a size or unit mismatch, or an
/// input already fed.
fn link_problem(from: &Port, to: &Port, links: &[Link]) -> Option<String> {
    if from.vrs.len() != to.vrs.len() {
        return Some(format!("size mismatch: '{}' has {} elements, '{}' has {}", from.name, from.vrs.len(), to.name, to.vrs.len()));
    }
    if let (Some(a), Some(b)) = (&from.unit, &to.unit) {
        if a != b {
            return Some(format!("unit mismatch: '{}' is in {a}, '{}' in {b}", from.name, to.name));
        }
    }
    links
        .iter()
        .find(|l| l.to.component == to.component && l.to.vrs.iter().any(|v| to.vrs.contains(v)))
        .map(|other| format!("input '{}' is already fed by '{}'; an input takes one connection", to.name, other.from.name))
}

/// The Robin data links of `coupling.interface = "robin-neumann"`, as (link,
/// "a.P.robin.s", "b.Q.robin.s"): for each connection `a.P.x -> b.Q.y` within the group (a
/// feedback one, or one forward such as the fluid's force to the wall), every output
/// `P.robin.<s>` of a, to b's input `Q.robin.<s>`. A naming rule only: what the data mean
/// is between the two components.
fn robin_links(links: &[Link], group: &[usize], components: &[BoundComponent], indices: &[HashMap<&str, usize>]) -> Result<Vec<(usize, String, String)>, String> {
    // A port's name is "component.variable"; the prefix is the variable's up to its last dot.
    let prefix = |port: &str| {
        let variable = port.split_once('.').map_or(port, |(_, v)| v);
        variable.rsplit_once('.').map_or(String::new(), |(p, _)| format!("{p}."))
    };
    let position = |c: usize| group.iter().position(|&g| g == c);
    let mut out = Vec::new();
    for (i, l) in links.iter().enumerate() {
        if position(l.from.component).is_none() || position(l.to.component).is_none() || l.robin_of.is_some() {
            continue;
        }
        let (a, b) = (&components[l.from.component], &components[l.to.component]);
        let robin = format!("{}robin.", prefix(&l.from.name));
        let mut bases: Vec<&str> = a
            .fmu
            .model_description
            .model_variables
            .variables
            .iter()
            .filter(|v| v.causality() == Causality::Output && v.name.starts_with(&robin) && !v.name.starts_with(&format!("{robin}ahead.")))
            .map(|v| v.name.split('[').next().unwrap_or(&v.name))
            .collect();
        bases.dedup();
        for base in bases {
            let input = format!("{}robin.{}", prefix(&l.to.name), &base[robin.len()..]);
            if !indices[l.to.component].contains_key(input.as_str()) && !indices[l.to.component].contains_key(format!("{input}[1]").as_str()) {
                return Err(format!(
                    "coupling.interface = \"robin-neumann\": '{}' offers its Robin data '{}', but '{}' has no input '{input}' to take it (it cannot be coupled this way)",
                    a.name, base, b.name
                ));
            }
            let pair = (format!("{}.{base}", a.name), format!("{}.{input}", b.name));
            // Two connections between the same components with the same prefix share them.
            if !out.iter().any(|(_, f, t)| (f, t) == (&pair.0, &pair.1)) {
                out.push((i, pair.0, pair.1));
            }
        }
    }
    if out.is_empty() {
        return Err("coupling.interface = \"robin-neumann\", but no connection within coupling.group has Robin data: the source of a connection 'a.P.x' must have outputs 'P.robin.*' (solid-ring's wall.robin.pressure and wall.robin.compliance)".into());
    }
    Ok(out)
}

/// Robin–Neumann: the connections within the group whose source offers its own value for the
/// end of the step ahead, as (link, "a.P.robin.ahead.x") for `a.P.x`. That value is the step's
/// first iterate. With no subiteration (explicit coupling) the receiver's step must see the
/// source's answer over that step to its Robin data, and the value at the start of the step,
/// held, is a step late (solid-membrane's wall velocity: docs/fsi-3d.md); with subiterations
/// the first pass is that explicit step, and the iteration starts from it. A naming rule
/// only, like `robin_links`.
fn robin_ahead(links: &[Link], group: &[usize], indices: &[HashMap<&str, usize>]) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, l) in links.iter().enumerate() {
        if !group.contains(&l.from.component) || !group.contains(&l.to.component) || l.robin_of.is_some() {
            continue;
        }
        let Some((component, variable)) = l.from.name.split_once('.') else { continue };
        let (prefix, last) = variable.rsplit_once('.').map_or((String::new(), variable), |(p, x)| (format!("{p}."), x));
        let ahead = format!("{prefix}robin.ahead.{last}");
        if indices[l.from.component].contains_key(ahead.as_str()) || indices[l.from.component].contains_key(format!("{ahead}[1]").as_str()) {
            out.push((i, format!("{component}.{ahead}")));
        }
    }
    out
}

/// The one type of a port's variables: Real, Integer or Boolean, which the master moves as
/// numbers; a String has no number, so it is only a series.csv column (`column`), as text.
fn port_kind(name: &str, vars: &[&ScalarVariable], column: bool) -> Result<BaseType, String> {
    let kind = vars[0].base_type();
    if let Some(v) = vars.iter().find(|v| v.base_type() != kind) {
        return Err(format!("'{name}' mixes types: '{}' is {:?}, '{}' is {:?}", vars[0].name, kind, v.name, v.base_type()));
    }
    match kind {
        Some(k @ (BaseType::Real | BaseType::Integer | BaseType::Boolean)) => Ok(k),
        Some(BaseType::String) if column => Ok(BaseType::String),
        _ => Err(format!("'{}' is a String variable; connections join Real, Integer or Boolean variables (a String output can be a column of series.csv)", vars[0].name)),
    }
}

fn parameter(md: &ModelDescription, component: &str, name: &Spanned<String>, value: &Spanned<toml::Value>) -> Result<Parameter, String> {
    let params: Vec<&ScalarVariable> = md.model_variables.variables.iter().filter(|v| v.causality() == Causality::Parameter).collect();
    let v = match md.variable(name.get_ref()) {
        Some((_, v)) if v.causality() == Causality::Parameter => v,
        _ => return Err(format!("component '{component}' has no parameter '{}' (parameters: {})", name.get_ref(), names(&params))),
    };
    let vr = v.value_reference;
    let wrong = |t: &str| format!("parameter '{}' of '{component}' is {t}; {} is not one", name.get_ref(), value.get_ref());
    Ok(match (v.base_type(), value.get_ref()) {
        (Some(BaseType::Real), toml::Value::Float(x)) => Parameter::Real(vr, *x),
        (Some(BaseType::Real), toml::Value::Integer(x)) => Parameter::Real(vr, *x as f64),
        (Some(BaseType::Real), _) => return Err(wrong("a Real")),
        (Some(BaseType::Integer), toml::Value::Integer(x)) => Parameter::Integer(vr, i32::try_from(*x).map_err(|_| wrong("a 32-bit Integer"))?),
        (Some(BaseType::Integer), _) => return Err(wrong("an Integer")),
        (Some(BaseType::Boolean), toml::Value::Boolean(b)) => Parameter::Boolean(vr, *b),
        (Some(BaseType::Boolean), _) => return Err(wrong("a Boolean")),
        (Some(BaseType::String), toml::Value::String(s)) => Parameter::String(vr, s.clone()),
        _ => return Err(wrong("a String")),
    })
}

/// The default folder of packaged project components: target/fmu of the workspace the
/// current directory is in, else ./target/fmu.
pub fn default_fmu_dir() -> PathBuf {
    let mut dir = std::env::current_dir().unwrap_or_default();
    loop {
        if dir.join("target/fmu").is_dir() {
            return dir.join("target/fmu");
        }
        if !dir.pop() {
            return Path::new("target/fmu").to_path_buf();
        }
    }
}

/// Components that declare a String parameter `output_dir` (for files of their own, such as
/// VTU snapshots) and whose scene does not set it write into `<run dir>/<component>`.
pub fn set_output_dirs(bound: &mut Bound, run_dir: &std::path::Path) {
    for c in &mut bound.components {
        let Some((_, v)) = c.fmu.model_description.variable("output_dir") else { continue };
        if v.causality() != Causality::Parameter || v.base_type() != Some(BaseType::String) {
            continue;
        }
        let vr = v.value_reference;
        let set = c.parameters.iter().any(|p| matches!(p, Parameter::String(r, _) if *r == vr));
        if !set {
            let dir = run_dir.join(&c.name);
            c.parameters.push(Parameter::String(vr, dir.to_string_lossy().into_owned()));
        }
    }
}
