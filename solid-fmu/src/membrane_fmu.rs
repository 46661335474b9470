//! The membrane wall as an FMU, on the wall of the mesh its config names: the scene
//! geometry's mesh file (with its support regions and outlet ports), shipped in
//! resources/geometry/ to the fluid as well (`mesh::shared`).
//!
//! Inputs: `wall.force[3N]` (the blood's nodal force), `root.translation[3]`,
//! `root.rotation[3]`, `root.center[3]` (the heart's rigid motion, for the inlet ring), and
//! for Robin–Neumann coupling `wall.pressure[N]` (the blood's pressure on each node, which
//! the wall's Robin data answer) and the fluid's Robin data, `wall.robin.force[3N]` and
//! `wall.robin.inertia[N]` (the force without its part −β u that moves with the wall, and β). Robin data out: `wall.robin.pressure[N]` (that pressure, as
//! the last step took it), `wall.robin.compliance[N]` (∂(u·n̂)/∂p of each node) and
//! `wall.robin.ahead.velocity[3N]` (the velocity one more step under the held load would
//! reach, the first iterate of a Robin–Neumann step; `Membrane::velocity_ahead`).
//! Outputs: `wall.velocity[3N]`, `wall.displacement[3N]`, `wall.swept_volume`,
//! `inlet_ring.displacement[3]` (its mean), per probe the radial displacement, and per region
//! the mean radial displacement.

use std::path::Path;

use fmi::model_description::table::{Feedthrough, IntegerVar, Range, RealVar, RealVec, StringVar, VariableTable};
use fmi::model_description::ModelInfo;
use fmi::{check_state_vector, Context, Io, Model, ModelError, Step};

use mesh::shared::MeshConfig;
use mesh::vtu::{Cells, Field, Snapshots};
use serde::{Deserialize, Serialize};

use crate::membrane::{EdgeSupport, Membrane, MembraneParams, MembraneState, Patch, Point};

/// The wall's own config key: `probe_angles` (degrees; each probe position is measured at
/// each angle, default 0).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallKeys {
    #[serde(default)]
    pub probe_angles: Vec<f64>,
}

impl WallKeys {
    fn angles(&self) -> Vec<f64> {
        if self.probe_angles.is_empty() {
            vec![0.0]
        } else {
            self.probe_angles.clone()
        }
    }
}

/// The mesh (resources/geometry/<name>.mesh, the file the fluid reads too, with the wall
/// regions and outlet ports of the scene's geometry), probes and probe angles.
pub type MembraneConfig = MeshConfig<WallKeys>;

#[derive(Clone)]
pub struct Vars {
    config: MembraneConfig,
    force: RealVec,
    pressure: RealVec,
    robin_force: RealVec,
    robin_inertia: RealVec,
    robin_pressure: RealVec,
    robin_compliance: RealVec,
    robin_ahead: RealVec,
    translation: RealVec,
    rotation: RealVec,
    center: RealVec,
    velocity: RealVec,
    displacement: RealVec,
    swept_volume: RealVar,
    ring_displacement: RealVec,
    probes: Vec<RealVar>,
    h: RealVar,
    e: RealVar,
    nu: RealVar,
    rho_s: RealVar,
    shear_factor: RealVar,
    viscous_time: RealVar,
    /// (k_s, c_s, p0, h) per region.
    region: Vec<[RealVar; 4]>,
    region_displacement: Vec<RealVar>,
    inlet_ring: [RealVar; 2],
    outlet_ring: [RealVar; 2],
    clamped: IntegerVar,
    snapshot_interval: RealVar,
    output_dir: StringVar,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MembraneFmuState {
    wall: MembraneState,
    snapshots: u64,
    /// The Robin data the outputs report: the pressure the last step took, its compliance.
    robin_pressure: Vec<f64>,
    compliance: Vec<f64>,
    ahead: Vec<f64>,
}

pub struct MembraneFmu {
    /// Per wall triangle of the membrane, its region, 1-based (0: none): the snapshots' cell
    /// field `region`, by which `tests/python/wall_distance.py` measures region by region.
    triangle_regions: Vec<f64>,
    wall: Membrane,
    inlet: Vec<usize>,
    /// Per wall node, the wall's outward unit normal: the direction of "radial"
    /// displacements.
    normals: Vec<Point>,
    /// Per probe: wall node and its outward normal.
    probes: Vec<(usize, Point)>,
    /// Per region: its wall nodes, each with its weight (summing to 1) times its outward
    /// normal, so that the mean radial displacement is Σ y·w.
    region_nodes: Vec<Vec<(usize, Point)>>,
    force: [Vec<f64>; 2],
    target: [Vec<f64>; 2],
    snapshots: Snapshots,
    /// The Robin data of the last step (0 before the first, whose Δt is not known).
    robin_pressure: Vec<f64>,
    compliance: Vec<f64>,
    /// The fluid's inertia per node at the end of the step (its Robin data).
    inertia: Vec<f64>,
    /// The velocity one more step of the last one's length would reach under its held load
    /// (before the first step: the velocity, the step's length not being known).
    ahead: Vec<f64>,
}

impl MembraneFmu {
    /// y_b = T + θ × (X − c) on every node (read only on the inlet ring): the linear membrane's
    /// rigid motion. c = root.center − root.translation.
    fn fill_target(&mut self, v: &Vars, io: &Io, at: f64, slot: usize) {
        let get = |vec: RealVec| -> Point { [0, 1, 2].map(|d| io.input_at(vec.at(d), at)) };
        let (t, theta, now) = (get(v.translation), get(v.rotation), get(v.center));
        let c = [0, 1, 2].map(|d| now[d] - t[d]);
        for &i in &self.inlet {
            let x = self.wall.nodes()[i];
            let r = [x[0] - c[0], x[1] - c[1], x[2] - c[2]];
            let q = [theta[1] * r[2] - theta[2] * r[1], theta[2] * r[0] - theta[0] * r[2], theta[0] * r[1] - theta[1] * r[0]];
            for d in 0..3 {
                self.target[slot][3 * i + d] = t[d] + q[d];
            }
        }
    }

    fn snapshot(&self, k: u64) -> Result<(), ModelError> {
        let s = &self.wall.state;
        let radial_displacement: Vec<f64> = self.normals.iter().enumerate().map(|(i, n)| (0..3).map(|d| s.y[3 * i + d] * n[d]).sum()).collect();
        let fields = [
            Field { name: "displacement", components: 3, values: &s.y },
            Field { name: "velocity", components: 3, values: &s.u },
            Field { name: "radial_displacement", components: 1, values: &radial_displacement },
        ];
        self.snapshots
            .write("wall", k, self.wall.nodes(), Cells::Triangles(self.wall.triangles()), &fields, &[Field { name: "region", components: 1, values: &self.triangle_regions }])
            .map_err(|(path, e)| ModelError::Resource { path, message: format!("cannot write the snapshot: {e}") })
    }
}

impl Model for MembraneFmu {
    type Config = MembraneConfig;
    type Vars = Vars;
    type State = MembraneFmuState;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "solid-membrane".into(),
            model_identifier: "solid_membrane".into(),
            description: "Vessel wall for 3D flow: a linear elastic membrane with regional tissue support and heart-motion forcing".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            provides_directional_derivative: false,
            default_experiment: Some((0.0, 0.01, 1e-4)),
        }
    }

    fn documentation() -> &'static str {
        "<p>The wall of the coupled momentum method (seed, section 3.3.2): a linear elastic membrane on the wall triangles of the \
         tube (Figueroa et al. 2006: plane stress, transverse shear of the normal displacement with factor <code>shear_factor</code>, \
         mass &rho;<sub>s</sub> h), in the wall nodes' order of the mesh file it shares with the fluid (<code>resources/geometry/</code>).</p>\
         <p>Robin&ndash;Neumann coupling: the wall reports <code>wall.robin.compliance</code>, d(u&middot;n)/dp of each node over the last step \
         (its mass, damping, supports and the fluid's inertia; not the membrane stiffness), and <code>wall.robin.pressure</code>, the \
         <code>wall.pressure</code> it took. Given <code>wall.robin.inertia</code> &beta; &gt; 0 it loads itself at the end of the step with \
         <code>wall.robin.force</code> &minus; &beta; u, &beta; taken into its step matrix.</p>\
         <p>Loads: <code>wall.force</code>, the blood's consistent nodal force; the tissue support of each region, \
         <code>&minus;k<sub>s</sub> y &minus; c<sub>s</sub> &#7823; &minus; p<sub>0</sub> n</code> (seed, equation (9)); on the inlet ring the pull \
         <code>&minus;h k<sub>s</sub>(y &minus; y<sub>b</sub>)</code> per unit length towards the heart's motion (equation (10)), \
         y<sub>b</sub> = T + &theta; &times; (X &minus; c) from <code>root.translation</code>, <code>root.rotation</code> and \
         <code>root.center</code> = c + T (the linear membrane's rigid motion: a finite rotation's quadratic part would strain it); \
         on the outlet ring a Robin support <code>&minus;h(k<sub>s</sub> y + c<sub>s</sub> &#7823;)</code>. With <code>clamped</code> = 1 both end rings \
         are fixed instead. Kelvin&ndash;Voigt viscosity <code>viscous_time</code> &tau;<sub>v</sub> damps the membrane: &sigma; = D(&epsilon; + &tau;<sub>v</sub> &epsilon;&#775;).</p>\
         <p>The mid-point rule (Newmark &gamma; = 1/2, &beta; = 1/4), loads averaged over the step; the step matrix is factorized once \
         per step length. Mass and springs are lumped to the nodes.</p>\
         <p>Note: the transverse shear (without rotation unknowns) is not invariant under rigid rotation, so the wall resists a \
         rotation of the heart; translations it follows freely.</p>\
         <p>Config: <code>mesh</code>, the scene geometry's mesh file (shared with fluid-3d, with the geometry's wall <code>regions</code>: \
         name, from, to, optional angle_from, angle_to in degrees), <code>probes</code> (arc lengths) and \
         <code>probe_angles</code> (degrees). The geometry's outlet <code>ports</code> are holes in the wall: their triangles are left out \
         and the nodes inside them are fixed. Outputs per probe (position k, angle j): <code>probe[n].displacement</code>, the radial \
         displacement of the nearest wall node, n = k &times; angles + j + 1.</p>"
    }

    fn load_config(text: &str, dir: Option<&Path>) -> Result<MembraneConfig, String> {
        MembraneConfig::load(text, dir)
    }

    fn declare(t: &mut VariableTable, config: &MembraneConfig) -> Vars {
        let mesh = &config.shared.mesh;
        let n = mesh.wall_nodes.len();
        t.string_constant(mesh::shared::HASH_VARIABLE, &config.shared.hash, mesh::shared::HASH_DESCRIPTION);
        let centre = mesh.centroid(&mesh.inlet);
        let vector3 = |t: &mut VariableTable, name: &str, unit: &str, what: &str| t.input_vec(name, 3, unit, 0.0, what);
        let translation = vector3(t, "root.translation", "cm", "Heart motion: translation of the rotation centre");
        let rotation = vector3(t, "root.rotation", "rad", "Heart motion: rotation vector");
        let center = t.input_vec_starting("root.center", &centre, "cm", "Heart motion: current rotation centre c + T (start: the inlet centre)");
        let angles = config.keys.angles();
        let probes = config
            .probes
            .iter()
            .flat_map(|&s| angles.iter().map(move |&a| (s, a)))
            .enumerate()
            .map(|(k, (s, a))| t.output(&format!("probe[{}].displacement", k + 1), "cm", Feedthrough::None, &format!("Radial displacement at s = {s} cm, angle {a} degrees")))
            .collect();
        let d = MembraneParams::default();
        let regions = &config.shared.regions;
        let region = regions
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let name = |q: &str| format!("region[{}].{q}", k + 1);
                [
                    t.parameter(&name("k_s"), "dyn/cm3", 0.0, Range::NON_NEGATIVE, &format!("Tissue spring of region '{}'", r.name)),
                    t.parameter(&name("c_s"), "dyn.s/cm3", 0.0, Range::NON_NEGATIVE, &format!("Tissue dashpot of region '{}'", r.name)),
                    t.parameter(&name("p0"), "dyn/cm2", 0.0, Range::ANY, &format!("External pressure of region '{}'", r.name)),
                    t.parameter(&name("h"), "cm", 0.0, Range::NON_NEGATIVE, &format!("Thickness of region '{}' (0: the wall's h)", r.name)),
                ]
            })
            .collect();
        Vars {
            force: t.input_vec("wall.force", 3 * n, "dyn", 0.0, "Force of the blood on each wall node, x y z"),
            pressure: t.input_vec("wall.pressure", n, "dyn/cm2", 0.0, "Blood pressure on each wall node, which the Robin data answer (Robin-Neumann coupling only)"),
            robin_force: t.input_vec("wall.robin.force", 3 * n, "dyn", 0.0, "The blood's force without its part that moves with the wall, taken with wall.robin.inertia (Robin-Neumann coupling)"),
            robin_inertia: t.input_vec("wall.robin.inertia", n, "g/s", 0.0, "The fluid's inertia per node: the end-of-step load is wall.robin.force minus it times the velocity (0: wall.force as given)"),
            robin_pressure: t.output_vec("wall.robin.pressure", n, "dyn/cm2", Feedthrough::None, "The wall.pressure the last step took (Robin-Neumann coupling)"),
            robin_compliance: t.output_vec("wall.robin.compliance", n, "cm2.s/g", Feedthrough::None, "d(u.n)/dp of each node over the last step (Robin-Neumann coupling; 0 before the first step)"),
            robin_ahead: t.output_vec("wall.robin.ahead.velocity", 3 * n, "cm/s", Feedthrough::None, "The velocity one more step as long as the last would reach under the load it held (Robin-Neumann coupling: a step's first iterate; before the first step: wall.velocity)"),
            translation,
            rotation,
            center,
            velocity: t.output_vec("wall.velocity", 3 * n, "cm/s", Feedthrough::None, "Wall velocity, x y z per wall node"),
            displacement: t.output_vec("wall.displacement", 3 * n, "cm", Feedthrough::None, "Wall displacement, x y z per wall node"),
            swept_volume: t.output("wall.swept_volume", "cm3", Feedthrough::None, "Volume swept by the wall, the integral of y.n"),
            ring_displacement: t.output_vec("inlet_ring.displacement", 3, "cm", Feedthrough::None, "Mean displacement of the inlet ring"),
            probes,
            h: t.parameter("h", "cm", 0.1, Range::POSITIVE, "Wall thickness"),
            e: t.parameter("E", "dyn/cm2", d.e, Range::POSITIVE, "Young's modulus"),
            nu: t.parameter("nu", "", d.nu, Range { min: 0.0, max: 0.5, min_exclusive: false }, "Poisson's ratio (below 0.5)"),
            rho_s: t.parameter("rho_s", "g/cm3", d.rho_s, Range::POSITIVE, "Wall density"),
            shear_factor: t.parameter("shear_factor", "", d.shear_factor, Range::NON_NEGATIVE, "Transverse shear factor k (Figueroa et al. 2006: 5/6; 0: a pure membrane)"),
            viscous_time: t.parameter("viscous_time", "s", 0.0, Range::NON_NEGATIVE, "Kelvin-Voigt viscosity over modulus (0: elastic)"),
            region_displacement: (0..regions.len())
                .map(|k| t.output(&format!("region[{}].displacement", k + 1), "cm", Feedthrough::None, &format!("Mean radial displacement of region '{}'", regions[k].name)))
                .collect(),
            region,
            inlet_ring: [
                t.parameter("inlet_ring.k_s", "dyn/cm3", 0.0, Range::NON_NEGATIVE, "Inlet ring spring towards the heart motion"),
                t.parameter("inlet_ring.c_s", "dyn.s/cm3", 0.0, Range::NON_NEGATIVE, "Inlet ring dashpot"),
            ],
            outlet_ring: [
                t.parameter("outlet_ring.k_s", "dyn/cm3", 0.0, Range::NON_NEGATIVE, "Outlet ring Robin spring"),
                t.parameter("outlet_ring.c_s", "dyn.s/cm3", 0.0, Range::NON_NEGATIVE, "Outlet ring Robin dashpot"),
            ],
            clamped: t.integer_parameter("clamped", 0, 0, 1, "1: clamp both end rings (instead of the ring supports)"),
            snapshot_interval: t.parameter("snapshot_interval", "s", 0.0, Range::NON_NEGATIVE, "Time between VTU snapshots of the wall (0 = none)"),
            output_dir: t.string_parameter("output_dir", "", "Folder for VTU snapshots (the master sets its run directory)"),
            config: config.clone(),
        }
    }

    fn initialize(v: &Vars, io: &Io, _t0: f64, _ctx: &Context) -> Result<Self, ModelError> {
        let shared = v.config.shared.clone();
        let (mesh, regions) = (&shared.mesh, &shared.regions);
        let params = MembraneParams { e: io.get(v.e), nu: io.get(v.nu), rho_s: io.get(v.rho_s), shear_factor: io.get(v.shear_factor), viscous_time: io.get(v.viscous_time) };
        if params.nu >= 0.5 {
            return Err(ModelError::Parameter { name: "nu".into(), value: params.nu.to_string(), expected: "must be below 0.5 (plane stress)".into() });
        }
        let h = io.get(v.h);
        // Outlet ports are holes in the wall: their triangles go, their inner nodes are fixed.
        let ports = shared.port_layout();
        let owner = shared.region_of_triangles();
        // Per wall triangle kept, its region (1-based, 0: none) for the snapshots.
        let (mut triangles, mut patches, mut triangle_regions) = (Vec::new(), Vec::new(), Vec::new());
        // Each region's mean radial displacement weighs its triangles' nodes by a third of
        // the area.
        let mut region_nodes: Vec<Vec<(usize, f64)>> = vec![Vec::new(); regions.len()];
        for (k, t) in mesh.wall_surface().into_iter().enumerate().filter(|(k, _)| !ports.in_port[*k]) {
            let patch = match owner[k] {
                Some(r) => {
                    let p = v.region[r];
                    let area = crate::membrane::triangle_area(t.map(|i| mesh.nodes[mesh.wall_nodes[i]]));
                    region_nodes[r].extend(t.iter().map(|&i| (i, area / 3.0)));
                    let thickness = io.get(p[3]);
                    Patch { k_s: io.get(p[0]), c_s: io.get(p[1]), p0: io.get(p[2]), h: if thickness > 0.0 { thickness } else { h } }
                }
                None => Patch { h, ..Patch::default() },
            };
            triangles.push(t);
            patches.push(patch);
            triangle_regions.push(owner[k].map_or(0.0, |r| (r + 1) as f64));
        }
        for nodes in &mut region_nodes {
            // Not empty: the mesh file's regions hold at least one triangle each.
            let total: f64 = nodes.iter().map(|n| n.1).sum();
            nodes.iter_mut().for_each(|n| n.1 /= total);
        }
        let normals = mesh.wall_normals();
        let region_nodes: Vec<Vec<(usize, Point)>> = region_nodes.into_iter().map(|nodes| nodes.into_iter().map(|(i, w)| (i, normals[i].map(|r| w * r))).collect()).collect();
        // The wall's boundary rings: the inlet's, then the outlet's and any branch ends'.
        let (inlet, outlets) = mesh.wall_rings().map_err(|e| ModelError::Numerical(format!("{}: {e}", shared.name)))?;
        let (mut edges, mut clamped) = (Vec::new(), Vec::new());
        clamped.extend(ports.interior_nodes());
        if io.integer(v.clamped) == 1 {
            clamped.extend(inlet.iter().chain(outlets.iter().flatten()));
        } else {
            for (nodes, [k_s, c_s]) in std::iter::once((&inlet, v.inlet_ring)).chain(outlets.iter().map(|o| (o, v.outlet_ring))) {
                let (k_s, c_s) = (io.get(k_s), io.get(c_s));
                if k_s > 0.0 || c_s > 0.0 {
                    edges.push(EdgeSupport { nodes: nodes.clone(), h, k_s, c_s });
                }
            }
        }
        let wall = Membrane::new(params, mesh.wall_points(), triangles, &patches, &edges, &clamped).map_err(ModelError::Numerical)?;
        // A probe at (s, angle): the wall node nearest to that point of the circle at the
        // station nearest to s (the config's probes are checked against the centreline).
        let angles = v.config.keys.angles();
        let probes = v
            .config
            .probes
            .iter()
            .flat_map(|&s| angles.iter().map(move |&a| (s, a)))
            .filter_map(|(s, a)| mesh.nearest_station(s).map(|k| mesh.nearest_wall_node(mesh.stations[k].wall_point(a.to_radians()))))
            .map(|i| (i, normals[i]))
            .collect();
        let n = 3 * mesh.wall_nodes.len();
        let snapshots = Snapshots::new(io.get(v.snapshot_interval), &io.string(v.output_dir))
            .map_err(|(path, e)| ModelError::Resource { path, message: format!("cannot create the snapshot folder: {e}") })?;
        let fmu = MembraneFmu {
            wall,
            inlet,
            normals,
            probes,
            region_nodes,
            force: [vec![0.0; n], vec![0.0; n]],
            target: [vec![0.0; n], vec![0.0; n]],
            snapshots,
            robin_pressure: vec![0.0; n / 3],
            compliance: vec![0.0; n / 3],
            inertia: vec![0.0; n / 3],
            ahead: vec![0.0; n],
            triangle_regions,
        };
        if fmu.snapshots.on() {
            fmu.snapshot(0)?;
        }
        Ok(fmu)
    }

    fn write_outputs(&self, v: &Vars, io: &mut Io) {
        let s = &self.wall.state;
        io.slice_mut(v.velocity).copy_from_slice(&s.u);
        io.slice_mut(v.displacement).copy_from_slice(&s.y);
        io.set(v.swept_volume, self.wall.swept_volume());
        io.slice_mut(v.robin_pressure).copy_from_slice(&self.robin_pressure);
        io.slice_mut(v.robin_compliance).copy_from_slice(&self.compliance);
        io.slice_mut(v.robin_ahead).copy_from_slice(&self.ahead);
        for d in 0..3 {
            io.set(v.ring_displacement.at(d), self.inlet.iter().map(|&i| s.y[3 * i + d]).sum::<f64>() / self.inlet.len() as f64);
        }
        for (k, &(i, r)) in self.probes.iter().enumerate() {
            io.set(v.probes[k], (0..3).map(|d| s.y[3 * i + d] * r[d]).sum());
        }
        for (k, nodes) in self.region_nodes.iter().enumerate() {
            let mean = nodes.iter().map(|&(i, w)| (0..3).map(|d| s.y[3 * i + d] * w[d]).sum::<f64>()).sum();
            io.set(v.region_displacement[k], mean);
        }
    }

    fn do_step(&mut self, v: &Vars, io: &mut Io, step: Step) -> Result<(), ModelError> {
        for (slot, at) in [(0, 0.0), (1, step.h)] {
            for i in 0..self.force[slot].len() {
                self.force[slot][i] = io.input_at(v.force.at(i), at);
            }
            self.fill_target(v, io, at, slot);
        }
        // Robin–Neumann from the fluid's side: the end-of-step load is the force without its
        // part that moves with the wall, that part taken implicitly (Membrane::set_fluid_inertia).
        for (i, b) in self.inertia.iter_mut().enumerate() {
            *b = io.input_at(v.robin_inertia.at(i), step.h).max(0.0);
        }
        if self.inertia.iter().any(|&b| b > 0.0) {
            for i in 0..self.force[1].len() {
                self.force[1][i] = io.input_at(v.robin_force.at(i), step.h);
            }
        }
        self.wall.set_fluid_inertia(&self.inertia);
        let [f0, f1] = &self.force;
        let [y0, y1] = &self.target;
        self.wall.step(step.h, f0, f1, y0, y1).map_err(|e| ModelError::Numerical(format!("membrane wall at t = {}: {e}", step.tc + step.h)))?;
        for (i, p) in self.robin_pressure.iter_mut().enumerate() {
            *p = io.input_at(v.pressure.at(i), step.h);
        }
        self.wall.normal_compliance(step.h, &mut self.compliance);
        self.wall.velocity_ahead(step.h, &self.force[1], &self.target[1], &mut self.ahead).map_err(|e| ModelError::Numerical(format!("membrane wall, the step ahead of t = {}: {e}", step.tc + step.h)))?;
        self.write_outputs(v, io);
        if let Some(k) = self.snapshots.due(step.tc + step.h) {
            self.snapshot(k)?;
        }
        Ok(())
    }

    fn save(&self) -> MembraneFmuState {
        MembraneFmuState { wall: self.wall.state.clone(), snapshots: self.snapshots.written, robin_pressure: self.robin_pressure.clone(), compliance: self.compliance.clone(), ahead: self.ahead.clone() }
    }

    fn check_state(&self, s: &MembraneFmuState) -> Result<(), ModelError> {
        let now = &self.wall.state;
        check_state_vector("y", &s.wall.y, now.y.len())?;
        check_state_vector("u", &s.wall.u, now.u.len())?;
        check_state_vector("robin_pressure", &s.robin_pressure, self.robin_pressure.len())?;
        check_state_vector("compliance", &s.compliance, self.compliance.len())?;
        check_state_vector("ahead", &s.ahead, self.ahead.len())
    }

    fn restore(&mut self, s: &MembraneFmuState) {
        self.wall.state.clone_from(&s.wall);
        self.snapshots.written = s.snapshots;
        self.robin_pressure.clone_from(&s.robin_pressure);
        self.compliance.clone_from(&s.compliance);
        self.ahead.clone_from(&s.ahead);
    }

    /// The mesh file, under the path the config names, and the wall as VTU for other tools.
    fn generated_resources(config: &MembraneConfig) -> Result<fmi::ResourceFiles, String> {
        Ok(config.resources())
    }
}
