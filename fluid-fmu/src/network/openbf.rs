//! openBF's network file (YAML, SI units) read into a [`NetworkSpec`] in cgs. The keys are
//! openBF's (docs/src/man/config.md of github.com/INSIGNEO/openBF); the output and
//! convergence keys (`write_results`, `jump`, `cycles`, ...) are accepted and not used, since
//! the scene says what to record and for how long.

use std::path::{Path, PathBuf};

use serde::Deserialize;

/// A relative path that stays below its folder, as a packaged FMU's resources must be.
pub use mesh::shared::is_below;

use super::spec::{Blood, NetworkSpec, Terminal, Thickness, VesselSpec, Waveform};

// SI to cgs.
const M: f64 = 100.0; // m → cm
const PA: f64 = 10.0; // Pa → dyn/cm²
const M3: f64 = 1e6; // m³ → cm³
const RESISTANCE: f64 = PA / M3; // Pa·s/m³ → dyn·s/cm⁵
const COMPLIANCE: f64 = M3 / PA; // m³/Pa → cm⁵/dyn

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // accepted for openBF's sake, not used
struct File {
    project_name: String,
    inlet_file: Option<String>,
    write_results: Option<Vec<String>>,
    output_directory: Option<String>,
    blood: BloodYaml,
    solver: Option<Solver>,
    network: Vec<Vessel>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BloodYaml {
    rho: f64,
    mu: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case, dead_code)]
struct Solver {
    Ccfl: Option<f64>,
    cycles: Option<f64>,
    jump: Option<f64>,
    convergence_tolerance: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct Vessel {
    label: String,
    sn: usize,
    tn: usize,
    L: f64,
    E: f64,
    R0: Option<f64>,
    Rp: Option<f64>,
    Rd: Option<f64>,
    M: Option<usize>,
    h0: Option<f64>,
    Pext: Option<f64>,
    gamma_profile: Option<f64>,
    #[allow(dead_code)]
    to_save: Option<bool>,
    initial_pressure: Option<f64>,
    initial_flow: Option<f64>,
    #[serde(rename = "visco-elastic")]
    visco_elastic: Option<bool>,
    outlet: Option<String>,
    Rt: Option<f64>,
    R1: Option<f64>,
    R2: Option<f64>,
    Cc: Option<f64>,
    Pout: Option<f64>,
    inlet_impedance_matching: Option<bool>,
}

impl Vessel {
    fn to_spec(&self) -> Result<VesselSpec, String> {
        let l = &self.label;
        if self.visco_elastic == Some(true) {
            return Err(format!("vessel '{l}': visco-elastic walls are not supported; remove the key or set it false"));
        }
        if self.inlet_impedance_matching == Some(true) {
            return Err(format!("vessel '{l}': inlet_impedance_matching is not supported; give R1 itself (ρc/A0 matches the vessel)"));
        }
        if self.initial_pressure.is_some_and(|p| p != 0.0) {
            return Err(format!("vessel '{l}': initial_pressure is not supported; a vessel starts at rest at Pext"));
        }
        let (r_source, r_target) = match (self.R0, self.Rp, self.Rd) {
            (Some(r), None, None) => (r, r),
            (None, Some(p), d) => (p, d.unwrap_or(p)),
            (None, None, _) => return Err(format!("vessel '{l}': no radius; give R0, or Rp and Rd for a tapered vessel")),
            _ => return Err(format!("vessel '{l}': give either R0 or Rp (and Rd), not both")),
        };
        let terminal = match (self.R1, self.R2, self.Cc, self.Rt) {
            (r1, Some(r2), Some(c), None) => Some(Terminal::Windkessel { r1: r1.unwrap_or(0.0) * RESISTANCE, r2: r2 * RESISTANCE, c: c * COMPLIANCE, p_out: self.Pout.unwrap_or(0.0) * PA }),
            // openBF's two-element Windkessel: R1 is the peripheral resistance.
            (Some(r), None, Some(c), None) => Some(Terminal::Windkessel { r1: 0.0, r2: r * RESISTANCE, c: c * COMPLIANCE, p_out: self.Pout.unwrap_or(0.0) * PA }),
            (None, None, None, Some(rt)) => Some(Terminal::Reflection { rt }),
            (None, None, None, None) => None,
            _ => return Err(format!("vessel '{l}': the outlet needs Rt alone, R1 and Cc (two-element Windkessel), or R1, R2 and Cc (three-element)")),
        };
        match (self.outlet.as_deref(), &terminal) {
            (Some("wk3"), _) if self.R2.is_none() => return Err(format!("vessel '{l}': outlet = 'wk3' needs R2 (R1, R2 and Cc)")),
            (None, _) | (Some("wk3"), Some(Terminal::Windkessel { .. })) | (Some("wk2"), Some(Terminal::Windkessel { r1: 0.0, .. })) | (Some("reflection"), Some(Terminal::Reflection { .. })) => {}
            (Some(kind), _) => return Err(format!("vessel '{l}': outlet = '{kind}' does not match its parameters (wk3: R1, R2, Cc; wk2: R1, Cc; reflection: Rt)")),
        }
        // openBF's grid: at least M cells, at least 5 and at least one per millimetre.
        let cells = self.M.unwrap_or(5).max(5).max((self.L * 1e3).ceil().max(0.0) as usize);
        Ok(VesselSpec {
            label: l.clone(),
            source: self.sn,
            target: self.tn,
            length: self.L * M,
            r_source: r_source * M,
            r_target: r_target * M,
            young: self.E * PA,
            thickness: self.h0.map_or(Thickness::Empirical, |h| Thickness::Given(h * M)),
            poisson: 0.5,
            p_ext: self.Pext.unwrap_or(0.0) * PA,
            cells,
            gamma_profile: self.gamma_profile.unwrap_or(2.0),
            terminal,
            initial_flow: self.initial_flow.unwrap_or(0.0) * M3,
        })
    }
}

/// Parse an openBF inlet file: two columns, time (s) and flow (m³/s).
pub fn parse_inlet(text: &str, name: &str) -> Result<Waveform, String> {
    let (mut time, mut value) = (Vec::new(), Vec::new());
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(|c: char| c.is_whitespace() || c == ',').filter(|f| !f.is_empty()).collect();
        let number = |s: &str| s.parse::<f64>().map_err(|_| format!("{name}, line {}: '{s}' is not a number", k + 1));
        match fields.as_slice() {
            [t, q] => {
                time.push(number(t)?);
                value.push(number(q)? * M3);
            }
            _ => return Err(format!("{name}, line {}: expected two columns (time in s, flow in m³/s), found {}", k + 1, fields.len())),
        }
    }
    let w = Waveform { time, value };
    if w.time.len() < 2 || w.time[0] != 0.0 || w.time.windows(2).any(|p| !(p[1] > p[0])) {
        return Err(format!("{name}: the times must start at 0 and increase, over at least two rows"));
    }
    Ok(w)
}

/// The network text and its inlet file's name (relative to the network file's folder).
pub fn parse(text: &str, name: &str, read_inlet: impl FnOnce(&str) -> Result<String, String>) -> Result<NetworkSpec, String> {
    let file: File = serde_norway::from_str(text).map_err(|e| format!("{name}: {e}"))?;
    let vessels = file.network.iter().map(Vessel::to_spec).collect::<Result<Vec<_>, _>>().map_err(|e| format!("{name}: {e}"))?;
    let inlet_name = file.inlet_file.clone().unwrap_or_else(|| format!("{}_inlet.dat", file.project_name));
    let inlet_text = read_inlet(&inlet_name).map_err(|e| format!("{name}: inlet_file '{inlet_name}': {e}"))?;
    let inlet = parse_inlet(&inlet_text, &inlet_name)?;
    let spec = NetworkSpec {
        name: file.project_name,
        blood: Blood { rho: file.blood.rho * 1e-3, mu: file.blood.mu * 10.0 },
        vessels,
        inlet,
        courant: file.solver.and_then(|s| s.Ccfl).unwrap_or(0.9),
    };
    spec.check().map_err(|e| format!("{name}: {e}"))?;
    Ok(spec)
}

/// The inlet file's path next to the network file, refusing one that leaves its folder (a
/// packaged FMU ships the folder's files only).
pub fn inlet_path(network: &Path, inlet: &str) -> Result<PathBuf, String> {
    let rel = Path::new(inlet);
    if !is_below(rel) {
        return Err(format!("'{inlet}' must be a path below the network file's folder"));
    }
    Ok(network.parent().unwrap_or(Path::new("")).join(rel))
}

/// A network file as read from disk: the spec, and the two files' texts for packaging.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub spec: NetworkSpec,
    pub network_text: String,
    /// The inlet file's name as the network file gives it, and its text.
    pub inlet_name: String,
    pub inlet_text: String,
}

/// Read a network file and the inlet file it names from disk.
pub fn read(path: &Path) -> Result<Loaded, String> {
    let network_text = std::fs::read_to_string(path).map_err(|e| format!("cannot read the network file {}: {e}", path.display()))?;
    let (mut inlet_name, mut inlet_text) = (String::new(), String::new());
    let spec = parse(&network_text, &path.display().to_string(), |name| {
        let p = inlet_path(path, name)?;
        inlet_text = std::fs::read_to_string(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        inlet_name = name.to_string();
        Ok(inlet_text.clone())
    })?;
    Ok(Loaded { spec, network_text, inlet_name, inlet_text })
}
