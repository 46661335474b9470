//! Scene files (`scenes/*.toml`): what to couple and how. Every error names the line, the
//! name that is wrong and what would be valid.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;
use crate::coupling::qr::FilterKind;

/// An error in a scene, with the line it is on when known.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub message: String,
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}: {}", self.file.display(), self.message),
            None => write!(f, "{}: {}", self.file.display(), self.message),
        }
    }
}
impl std::error::Error for SceneError {}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub scene: Meta,
    pub time: TimeGrid,
    pub components: BTreeMap<Spanned<String>, ComponentSpec>,
    /// The vessel geometries that components' configs name (`geometry = "<name>"`). Packaging
    /// (`cargo xtask run`) meshes each once into the FMUs that name it; the master checks only
    /// that every name a config gives has its table.
    #[serde(default)]
    pub geometry: BTreeMap<String, toml::Table>,
    #[serde(default)]
    pub connections: Vec<ConnectionSpec>,
    #[serde(default)]
    pub coupling: CouplingSpec,
    #[serde(default)]
    pub output: OutputSpec,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    pub name: Option<String>,
    #[serde(default)]
    pub description: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeGrid {
    #[serde(default)]
    pub start: f64,
    pub stop: Spanned<f64>,
    pub step: Spanned<f64>,
}

/// A component: one of the project's (`fmu = "rcr"`, packaged into target/fmu) or any `.fmu`
/// file (`path = "..."`, relative to the scene file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentSpec {
    pub fmu: Option<Spanned<String>>,
    pub path: Option<Spanned<String>>,
    #[serde(default)]
    pub parameters: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    /// How to package a project component for this scene (its mesh, probes): `cargo xtask run`
    /// writes it into target/fmu/scenes/<scene>/<component>.fmu.
    pub config: Option<Spanned<toml::Value>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    /// `component.variable` of an output.
    pub from: Spanned<String>,
    /// `component.variable` of an input.
    pub to: Spanned<String>,
    /// The input receives `factor` times the output (for a fixed flow split).
    #[serde(default = "one")]
    pub factor: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// One pass per step in group order, no subiterations: the baseline that fails under added mass.
    Explicit,
    /// Subiterations with rollback until the interface converges.
    Implicit,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Gauss–Seidel: the group's components one after the other, each with the latest outputs.
    Serial,
    /// Jacobi: all of the group's components at once, each on its own thread.
    Parallel,
}

/// What the group's components exchange on a connection between them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interface {
    /// The connections as the scene gives them (a wall's area or velocity is a Dirichlet
    /// condition for the fluid).
    #[default]
    DirichletNeumann,
    /// Each connection `a.P.x -> b.Q.y` within the group also carries the source's Robin data:
    /// every output `P.robin.<s>` of `a` goes to the input `Q.robin.<s>` of `b`
    /// (`bind::robin_links`).
    RobinNeumann,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AccelerationKind {
    Constant,
    Aitken,
    IqnIls,
    IqnImvj,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnMaxIterations {
    /// Stop the run with an error.
    Error,
    /// Accept the step with a warning and go on.
    Accept,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingSpec {
    #[serde(default = "explicit")]
    pub scheme: Scheme,
    #[serde(default = "serial")]
    pub mode: Mode,
    /// The strongly coupled components, in serial order.
    #[serde(default)]
    pub group: Vec<Spanned<String>>,
    #[serde(default)]
    pub interface: Interface,
    #[serde(default = "constant")]
    pub acceleration: AccelerationKind,
    /// Constant relaxation factor; the first relaxation of Aitken and IQN-ILS.
    #[serde(default = "half")]
    pub omega: f64,
    #[serde(default = "fifty")]
    pub max_iterations: usize,
    #[serde(default = "error")]
    pub on_max_iterations: OnMaxIterations,
    /// Order of the extrapolation that predicts the interface at the end of a step (0 to 2).
    #[serde(default = "order_zero")]
    pub predictor: Spanned<u8>,
    /// IQN-IMVJ: every this many steps the multi-vector Jacobian's terms are merged by a
    /// truncated SVD (preCICE's RS-SVD restart).
    #[serde(default = "sixteen")]
    pub restart: usize,
    /// IQN-ILS: how many past time steps' columns are reused.
    #[serde(default)]
    pub reuse: usize,
    /// IQN-ILS: at most this many columns in the least-squares problem, newest first.
    #[serde(default = "fifty")]
    pub max_columns: usize,
    /// IQN-ILS and IQN-IMVJ: the QR filter's limit (default 1e-3, or 1e-6 for QR1: `filter_limit`).
    #[serde(default)]
    pub filter: Option<f64>,
    /// Which QR filter (`qr1`, `qr2`, `qr3`; default `qr3`, `coupling/qr.rs`).
    #[serde(default)]
    pub filter_type: FilterKind,
    /// A residual this many times the first of the step means divergence.
    #[serde(default = "divergence")]
    pub divergence: f64,
    /// Explicit coupling: the largest relative residual one pass may leave on an interface
    /// field; a step that leaves more ends the run as diverged (`inf`: no limit).
    #[serde(default = "explicit_max_residual")]
    pub explicit_max_residual: Spanned<f64>,
    #[serde(default)]
    pub convergence: Vec<ConvergenceSpec>,
}

fn explicit() -> Scheme {
    Scheme::Explicit
}
fn serial() -> Mode {
    Mode::Serial
}
fn constant() -> AccelerationKind {
    AccelerationKind::Constant
}
fn half() -> f64 {
    0.5
}
fn fifty() -> usize {
    50
}
fn sixteen() -> usize {
    // Measured (docs/master.md): on aorta-1d 4.49, 3.88 and 3.52 iterations per step at 4, 8
    // and 16; on tube-1d and tube-3d alike at 4 to 32.
    16
}
fn error() -> OnMaxIterations {
    OnMaxIterations::Error
}
fn order_zero() -> Spanned<u8> {
    Spanned::new(0..0, 0)
}
impl CouplingSpec {
    /// The QR filter's limit: as given, or the default of its kind. QR2 and QR3 measure a
    /// column against its own norm: on tube-1d with reuse = 8, 1e-10 lets nearly dependent
    /// columns of old steps through and the iteration blows up, 1e-3 gives 4.95 iterations
    /// per step, 1e-2 5.62. QR1 measures against the whole R: 1e-6 gives 8.14, 1e-5 15.88
    /// (docs/master.md#qr-filters-cargo-xtask-bench---qr-filters).
    pub fn filter_limit(&self) -> f64 {
        self.filter.unwrap_or(match self.filter_type {
            FilterKind::Qr1 => 1e-6,
            FilterKind::Qr2 | FilterKind::Qr3 => 1e-3,
        })
    }
}
fn divergence() -> f64 {
    1e6
}
fn explicit_max_residual() -> Spanned<f64> {
    // tube-1d, explicit with predictor 0, leaves 3.2e-4, 9.5e-4, 1.6e-3 ... up to 7.6e-3 on the
    // wall area and its peak pressure is 44% below the implicit one: a relative residual of
    // 1e-3 is already a visible error in the solution.
    Spanned::new(0..0, 1e-3)
}

impl Default for CouplingSpec {
    fn default() -> Self {
        toml::from_str("").expect("every coupling field has a default")
    }
}

/// A convergence measure on one interface field (`*`: every field without its own).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceSpec {
    #[serde(default = "all_fields")]
    pub field: Spanned<String>,
    /// Converged when ‖r‖ ≤ relative ‖x̃‖ ...
    pub relative: Option<f64>,
    /// ... or when ‖r‖ ≤ absolute.
    pub absolute: Option<f64>,
}

fn all_fields() -> Spanned<String> {
    Spanned::new(0..0, "*".to_string())
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// `component.variable` names; a vector gives one column per element.
    #[serde(default)]
    pub variables: Vec<Spanned<String>>,
    /// Write every N-th step.
    #[serde(default = "one_step")]
    pub every: usize,
}

fn one_step() -> usize {
    1
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec { variables: Vec::new(), every: 1 }
    }
}

/// A scene read from its file, with the overrides applied, and the text it was read from.
pub struct LoadedScene {
    pub scene: Scene,
    pub path: PathBuf,
    /// The scene after `--set`, as written into the run directory.
    pub text: String,
    pub name: String,
    /// The scene file the run started from. Relative `path =` entries and the folder of
    /// components packaged per scene (`target/fmu/scenes/<stem>/`) follow it; a restart reads
    /// the run directory's copy (`path`) but keeps the original's origin.
    pub origin: PathBuf,
}

impl LoadedScene {
    /// The 1-based line of a byte offset in the scene text.
    pub fn line_of(&self, span: &std::ops::Range<usize>) -> Option<usize> {
        (span.end > 0).then(|| self.text[..span.start.min(self.text.len())].matches('\n').count() + 1)
    }

    pub fn error(&self, span: &std::ops::Range<usize>, message: String) -> SceneError {
        SceneError { file: self.path.clone(), line: self.line_of(span), message }
    }

    /// The folder relative paths in the scene start from: the original scene's.
    pub fn dir(&self) -> &Path {
        self.origin.parent().unwrap_or(Path::new("."))
    }

    /// The stem of the original scene file, which names its per-scene packaged components.
    pub fn stem(&self) -> String {
        self.origin.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
    }
}

/// Apply `key=value` overrides (dotted paths into tables) to the scene text.
/// Formatting is kept, so the lines of everything not overridden stay where they were.
pub fn apply_overrides(text: &str, overrides: &[String], path: &Path) -> Result<String, SceneError> {
    let err = |message: String| SceneError { file: path.to_path_buf(), line: None, message };
    if overrides.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| err(format!("not valid TOML: {e}")))?;
    for o in overrides {
        let (key, raw) = o.split_once('=').ok_or_else(|| err(format!("--set '{o}': expected key=value, for example coupling.acceleration=aitken")))?;
        // A TOML value if it parses as one (number, boolean, quoted string, array), else a bare string.
        let value: toml_edit::Value = raw.trim().parse().unwrap_or_else(|_| toml_edit::Value::from(raw.trim()));
        // A dotted TOML key: a part holding dots or brackets is quoted, as in the scene file
        // (components.wall.parameters."region[1].k_s").
        let keys = toml_edit::Key::parse(key.trim()).map_err(|_| {
            err(format!("--set '{o}': '{}' is not a dotted key; quote a part that holds dots or brackets, for example --set 'components.wall.parameters.\"region[1].k_s\"=1e4'", key.trim()))
        })?;
        let parts: Vec<&str> = keys.iter().map(|k| k.get()).collect();
        let mut item = doc.as_item_mut();
        for (i, part) in parts.iter().enumerate() {
            let last = i + 1 == parts.len();
            if part.parse::<usize>().is_ok() {
                return Err(err(format!("--set '{o}': entries of arrays (such as connections) cannot be overridden; edit the scene file")));
            }
            let table = item.as_table_like_mut().ok_or_else(|| err(format!("--set '{o}': '{}' is not a table", parts[..i].join("."))))?;
            if last {
                table.insert(part, toml_edit::Item::Value(value.clone()));
                break;
            }
            if table.get(part).is_none() {
                table.insert(part, toml_edit::Item::Table(toml_edit::Table::new()));
            }
            item = table.get_mut(part).expect("just ensured");
        }
    }
    Ok(doc.to_string())
}

/// Read a scene file, apply overrides, and parse it.
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedScene, SceneError> {
    load_with_origin(path, overrides, path)
}

/// Read a run directory's copy of its scene (`copy`), as the scene file `origin` it was run from.
pub fn load_copy(copy: &Path, origin: &Path) -> Result<LoadedScene, SceneError> {
    load_with_origin(copy, &[], origin)
}

fn load_with_origin(path: &Path, overrides: &[String], origin: &Path) -> Result<LoadedScene, SceneError> {
    let original = std::fs::read_to_string(path)
        .map_err(|e| SceneError { file: path.to_path_buf(), line: None, message: format!("cannot read the scene: {e}") })?;
    let text = apply_overrides(&original, overrides, path)?;
    let scene: Scene = toml::from_str(&text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        SceneError { file: path.to_path_buf(), line, message: e.message().trim().to_string() }
    })?;
    for (component, spec) in &scene.components {
        let Some(config) = &spec.config else { continue };
        let Some(geometry) = config.get_ref().get("geometry") else { continue };
        let known = || if scene.geometry.is_empty() { "none".to_string() } else { scene.geometry.keys().cloned().collect::<Vec<_>>().join(", ") };
        let message = match geometry.as_str() {
            Some(g) if scene.geometry.contains_key(g) => continue,
            Some(g) => format!("components.{}.config: geometry = \"{g}\" has no [geometry.{g}] table (the scene's geometries: {})", component.get_ref(), known()),
            None => format!("components.{}.config: geometry must name a [geometry.<name>] table of the scene (its geometries: {})", component.get_ref(), known()),
        };
        let line = text[..config.span().start.min(text.len())].matches('\n').count() + 1;
        return Err(SceneError { file: path.to_path_buf(), line: Some(line), message });
    }
    // A geometry that no config names is most likely a misspelt one (in the scene or a --set).
    let named: Vec<&str> = scene.components.values().filter_map(|c| c.config.as_ref()?.get_ref().get("geometry")?.as_str()).collect();
    if let Some(unused) = scene.geometry.keys().find(|g| !named.contains(&g.as_str())) {
        return Err(SceneError { file: path.to_path_buf(), line: None, message: format!("[geometry.{unused}] is named by no component's config (they name: {})", if named.is_empty() { "none".to_string() } else { named.join(", ") }) });
    }
    let name = scene
        .scene
        .name
        .clone()
        .unwrap_or_else(|| origin.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into()));
    Ok(LoadedScene { scene, path: path.to_path_buf(), text, name, origin: origin.to_path_buf() })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
[time]
stop = 1.0
step = 0.01

[components.a]
fmu = "rcr"
"#;

    fn parse(text: &str) -> Result<Scene, SceneError> {
        let dir = std::env::temp_dir().join(format!("scene-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("s{}.toml", text.len()));
        std::fs::write(&p, text).unwrap();
        load(&p, &[]).map(|l| l.scene)
    }

    #[test]
    fn defaults_fill_what_is_not_given() {
        let s = parse(MINIMAL).unwrap();
        assert_eq!(s.coupling.scheme, Scheme::Explicit);
        assert_eq!(s.coupling.omega, 0.5);
        assert_eq!(s.output.every, 1);
    }

    #[test]
    fn a_misspelt_field_names_its_line_and_the_valid_fields() {
        let e = parse(&format!("{MINIMAL}\n[coupling]\naccelaration = \"aitken\"\n")).unwrap_err();
        assert_eq!(e.line, Some(10), "{e}");
        assert!(e.message.contains("accelaration") && e.message.contains("acceleration"), "{e}");
    }

    #[test]
    fn an_unknown_scheme_lists_the_valid_ones() {
        let e = parse(&format!("{MINIMAL}\n[coupling]\nacceleration = \"broyden\"\n")).unwrap_err();
        assert_eq!(e.line, Some(10));
        assert!(e.message.contains("iqn-ils"), "{e}");
    }

    #[test]
    fn overrides_keep_lines_and_parse_values() {
        let text = apply_overrides(MINIMAL, &["time.step=1e-4".into(), "coupling.acceleration=aitken".into()], Path::new("x")).unwrap();
        let s: Scene = toml::from_str(&text).unwrap();
        assert_eq!(*s.time.step.get_ref(), 1e-4);
        assert_eq!(s.coupling.acceleration, AccelerationKind::Aitken);
        assert_eq!(text.lines().position(|l| l.starts_with("step")), MINIMAL.lines().position(|l| l.starts_with("step")));
        let e = apply_overrides(MINIMAL, &["time".into()], Path::new("x")).unwrap_err();
        assert!(e.message.contains("expected key=value"));
    }

    #[test]
    fn an_override_reaches_a_quoted_key_with_dots_and_brackets() {
        let scene = "[components.wall]\nparameters = { h = 0.2, \"region[1].k_s\" = 1e3 }\n";
        let text = apply_overrides(scene, &["components.wall.parameters.\"region[1].k_s\"=2.5e6".into()], Path::new("x")).unwrap();
        let doc: toml::Table = toml::from_str(&text).unwrap();
        let parameters = &doc["components"]["wall"]["parameters"];
        assert_eq!(parameters["region[1].k_s"].as_float(), Some(2.5e6));
        assert_eq!(parameters["h"].as_float(), Some(0.2));
        let e = apply_overrides(scene, &["components.wall.parameters.region[1].k_s=1".into()], Path::new("x")).unwrap_err();
        assert!(e.message.contains("quote a part that holds dots or brackets"), "{e}");
    }

    #[test]
    fn a_config_must_name_a_geometry_of_the_scene() {
        let geometry = "\n[geometry.tube]\nradius = 0.5\n";
        let config = "config = { geometry = \"tube\", probes = [1.0] }\n";
        assert!(parse(&format!("{MINIMAL}{config}{geometry}")).is_ok());
        let e = parse(&format!("{MINIMAL}{}{geometry}", config.replace("\"tube\"", "\"tubee\""))).unwrap_err();
        assert_eq!(e.line, Some(8), "{e}");
        assert!(e.message.contains("geometry = \"tubee\" has no [geometry.tubee] table (the scene's geometries: tube)"), "{e}");
        let e = parse(&format!("{MINIMAL}{config}{geometry}{}", geometry.replace("tube", "spare"))).unwrap_err();
        assert!(e.message.contains("[geometry.spare] is named by no component's config (they name: tube)"), "{e}");
        let e = parse(&format!("{MINIMAL}{}", config.replace("\"tube\"", "1"))).unwrap_err();
        assert!(e.message.contains("geometry must name a [geometry.<name>] table of the scene (its geometries: none)"), "{e}");
    }

    #[test]
    fn malformed_toml_names_the_line() {
        let e = parse("[time]\nstop = 1.0\nstep = \n").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
    }
}
