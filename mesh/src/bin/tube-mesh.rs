//! `tube-mesh`: mesh a straight or bent tube, print its quality, and write it as VTU files
//! that ParaView reads: `volume.vtu` (tetrahedra) and `surface.vtu` (boundary triangles with
//! their region: 1 inlet, 2 outlet, 3 wall).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use mesh::quality::quality;
use mesh::tube::{Centreline, TubeMesh, TubeSpec};
use mesh::vtu::{self, Cells, Field};

#[derive(Parser)]
#[command(about = "Tetrahedral mesh of a tube swept along a centreline, written as VTU")]
struct Args {
    /// Tube radius (cm).
    #[arg(long, default_value_t = 0.5)]
    radius: f64,
    /// Length of a straight tube (cm); ignored with --bend-radius.
    #[arg(long, default_value_t = 5.0)]
    length: f64,
    /// Bend the centreline into a circular arc of this radius (cm).
    #[arg(long)]
    bend_radius: Option<f64>,
    /// Angle of the bend (degrees).
    #[arg(long, default_value_t = 90.0)]
    bend_angle: f64,
    /// Nodes around the circumference.
    #[arg(long, default_value_t = 16)]
    around: usize,
    /// Rings from the centre to the wall.
    #[arg(long, default_value_t = 4)]
    rings: usize,
    /// Cells along the centreline.
    #[arg(long, default_value_t = 40)]
    along: usize,
    /// The wall ring's thickness over the uniform one, in [0.001, 1]: below 1 the rings thin
    /// geometrically towards the wall (a boundary-layer mesh).
    #[arg(long, default_value_t = 1.0)]
    wall_layer: f64,
    /// Output folder.
    #[arg(long, default_value = "mesh-out")]
    out: PathBuf,
}

fn main() -> ExitCode {
    let a = Args::parse();
    let line = match a.bend_radius {
        Some(r) => Centreline::arc(r, a.bend_angle.to_radians(), 4 * a.along),
        None => Centreline::straight(a.length),
    };
    let spec = TubeSpec { wall_layer: a.wall_layer, ..TubeSpec::uniform(a.radius, a.around, a.rings, a.along) };
    let m = match TubeMesh::sweep(&line, &spec) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let q = quality(&m.nodes, &m.tets);
    println!("{} nodes, {} wall nodes; {q}; volume {:.6} cm³", m.nodes.len(), m.wall_nodes.len(), m.volume());
    let surface: Vec<[usize; 3]> = m.inlet.iter().chain(&m.outlet).chain(&m.wall).copied().collect();
    let region: Vec<f64> = m.inlet.iter().map(|_| 1.0).chain(m.outlet.iter().map(|_| 2.0)).chain(m.wall.iter().map(|_| 3.0)).collect();
    let mut arc = vec![-1.0; m.nodes.len()];
    for (k, &n) in m.wall_nodes.iter().enumerate() {
        arc[n] = m.wall_coordinates[k].0;
    }
    let written = std::fs::create_dir_all(&a.out)
        .and_then(|_| vtu::write(&a.out.join("volume.vtu"), &m.nodes, Cells::Tetrahedra(&m.tets), &[Field { name: "wall_arc_length", components: 1, values: &arc }], &[]))
        .and_then(|_| vtu::write(&a.out.join("surface.vtu"), &m.nodes, Cells::Triangles(&surface), &[], &[Field { name: "region", components: 1, values: &region }]));
    match written {
        Ok(()) => {
            println!("wrote {} and {}", a.out.join("volume.vtu").display(), a.out.join("surface.vtu").display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write into {}: {e}", a.out.display());
            ExitCode::FAILURE
        }
    }
}
