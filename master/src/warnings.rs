//! What a scene allows but may not mean, said at `check` and at the start of a run (and kept in
//! summary.json): nothing here stops a run.

use crate::bind::Bound;
use crate::scene::{LoadedScene, Scheme};

/// Warnings about a bound scene.
pub fn of(loaded: &LoadedScene, bound: &Bound) -> Vec<String> {
    let mut out = Vec::new();
    // Under Robin–Neumann a field whose source gives its value ahead starts each step from it,
    // and its Robin data from their present values: the predictor does not reach them.
    let ahead: Vec<&str> = bound.links.iter().filter(|l| l.ahead.is_some()).map(|l| l.from.name.as_str()).collect();
    if *loaded.scene.coupling.predictor.get_ref() > 0 && !ahead.is_empty() {
        out.push(format!(
            "coupling.predictor = {} does not act on {} or its Robin data: under coupling.interface = \"robin-neumann\" each step starts from the value its source gives for the step's end",
            loaded.scene.coupling.predictor.get_ref(),
            ahead.join(", ")
        ));
    }
    if loaded.scene.coupling.scheme != Scheme::Implicit {
        return out;
    }
    // A member that does not interpolate its inputs is only ever given their values at the
    // start of the step (DESIGN.md time convention), never the iterate at its end: the links
    // into it from the group act explicitly, and the iteration converges on them at once.
    for &m in &bound.group {
        let c = &bound.components[m];
        if c.can_interpolate_inputs() {
            continue;
        }
        let held: Vec<String> = bound.links.iter().filter(|l| l.to.component == m && bound.group.contains(&l.from.component)).map(|l| format!("{} -> {}", l.from.name, l.to.name)).collect();
        if held.is_empty() {
            continue;
        }
        out.push(format!(
            "component '{}' is in the implicit group but its FMU does not declare canInterpolateInputs: it sees its inputs from the group ({}) at the start of each step only, never the iterate, so these links stay explicit however well the iteration converges; put it outside coupling.group, or use an FMU that interpolates its inputs",
            c.name,
            held.join(", ")
        ));
    }
    out
}
