//! VTK XML unstructured grids (`.vtu`, ASCII), which ParaView and meshio read.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::tube::Point;

/// Cells of one kind: tetrahedra (VTK type 10) or triangles (type 5).
pub enum Cells<'a> {
    Tetrahedra(&'a [[usize; 4]]),
    Triangles(&'a [[usize; 3]]),
}

/// A named field: `components` values per point or per cell.
pub struct Field<'a> {
    pub name: &'a str,
    pub components: usize,
    pub values: &'a [f64],
}

fn data_array(out: &mut String, field: &Field) {
    let _ = write!(out, "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">", field.name, field.components);
    for v in field.values {
        let _ = write!(out, "{v:?} ");
    }
    out.push_str("</DataArray>\n");
}

/// Write `nodes` and `cells` with point and cell fields.
pub fn write(path: &Path, nodes: &[Point], cells: Cells, point_data: &[Field], cell_data: &[Field]) -> std::io::Result<()> {
    std::fs::write(path, to_string(nodes, cells, point_data, cell_data))
}

/// The VTU text of `nodes` and `cells` with point and cell fields.
pub fn to_string(nodes: &[Point], cells: Cells, point_data: &[Field], cell_data: &[Field]) -> String {
    let (connectivity, per_cell, kind): (Vec<usize>, usize, u8) = match cells {
        Cells::Tetrahedra(t) => (t.iter().flatten().copied().collect(), 4, 10),
        Cells::Triangles(t) => (t.iter().flatten().copied().collect(), 3, 5),
    };
    let n_cells = connectivity.len() / per_cell;
    for f in point_data {
        assert_eq!(f.values.len(), f.components * nodes.len(), "point field {}", f.name);
    }
    for f in cell_data {
        assert_eq!(f.values.len(), f.components * n_cells, "cell field {}", f.name);
    }
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(out, "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{n_cells}\">", nodes.len());
    out.push_str("<PointData>\n");
    point_data.iter().for_each(|f| data_array(&mut out, f));
    out.push_str("</PointData>\n<CellData>\n");
    cell_data.iter().for_each(|f| data_array(&mut out, f));
    out.push_str("</CellData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">");
    for p in nodes {
        let _ = write!(out, "{:?} {:?} {:?} ", p[0], p[1], p[2]);
    }
    out.push_str("</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">");
    for c in &connectivity {
        let _ = write!(out, "{c} ");
    }
    out.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">");
    for k in 1..=n_cells {
        let _ = write!(out, "{} ", k * per_cell);
    }
    out.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">");
    for _ in 0..n_cells {
        let _ = write!(out, "{kind} ");
    }
    out.push_str("</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    out
}

/// The wall surface in the shared node order, with each node's arc length and angle where
/// the mesh has a centreline: the interface mesh that the fluid and wall `.fmu` files carry.
pub fn wall_mesh(mesh: &crate::vessel::VesselMesh) -> String {
    let points = mesh.wall_points();
    let coordinates: Option<Vec<(f64, f64)>> = points.iter().map(|&x| mesh.coordinates(x)).collect();
    let (s, angle): (Vec<f64>, Vec<f64>) = coordinates.unwrap_or_default().into_iter().unzip();
    let fields = [Field { name: "arc_length", components: 1, values: &s }, Field { name: "angle", components: 1, values: &angle }];
    to_string(&points, Cells::Triangles(&mesh.wall_surface()), if s.is_empty() { &[] } else { &fields }, &[])
}

/// When a time-stepped component writes VTU snapshots: every `interval` of time into a folder,
/// numbered from 0 (the initial state). Off when the interval is 0 or no folder is given.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshots {
    interval: f64,
    dir: Option<PathBuf>,
    /// The number of the last snapshot written (part of the component's state).
    pub written: u64,
}

impl Snapshots {
    /// Creates the folder when snapshots are on; the error names the folder.
    pub fn new(interval: f64, dir: &str) -> Result<Snapshots, (PathBuf, std::io::Error)> {
        let dir = (interval > 0.0 && !dir.is_empty()).then(|| PathBuf::from(dir));
        if let Some(d) = &dir {
            std::fs::create_dir_all(d).map_err(|e| (d.clone(), e))?;
        }
        Ok(Snapshots { interval, dir, written: 0 })
    }

    pub fn on(&self) -> bool {
        self.dir.is_some()
    }

    /// The number of the snapshot due at time t, if one is; it then counts as written.
    pub fn due(&mut self, t: f64) -> Option<u64> {
        self.dir.as_ref()?;
        let k = (t / self.interval + 1e-9).floor() as u64;
        (k > self.written).then(|| {
            self.written = k;
            k
        })
    }

    /// The file of snapshot k: `<dir>/<stem>-<k, 5 digits>.vtu`.
    fn path(&self, stem: &str, k: u64) -> PathBuf {
        self.dir.as_deref().unwrap_or(Path::new(".")).join(Self::file_name(stem, k))
    }

    fn file_name(stem: &str, k: u64) -> String {
        format!("{stem}-{k:05}.vtu")
    }

    /// Writes snapshot k and then the series file `<dir>/<stem>.pvd` that lists snapshots
    /// 0..=k, so that ParaView opens the run as one animation, even one cut short. Snapshot j
    /// is listed at j·interval: it was taken at the end of the first step that reached that
    /// time. The series is replaced by a rename, so a kill never leaves half of one. The error
    /// names the file that could not be written.
    pub fn write(&self, stem: &str, k: u64, nodes: &[Point], cells: Cells, point_data: &[Field], cell_data: &[Field]) -> Result<(), (PathBuf, std::io::Error)> {
        let path = self.path(stem, k);
        write(&path, nodes, cells, point_data, cell_data).map_err(|e| (path.clone(), e))?;
        let series = path.with_file_name(format!("{stem}.pvd"));
        let partial = path.with_file_name(format!("{stem}.pvd.partial"));
        std::fs::write(&partial, self.series(stem, k))
            .and_then(|()| std::fs::rename(&partial, &series))
            .map_err(|e| (series, e))
    }

    /// The text of the `.pvd` collection of snapshots 0..=k.
    fn series(&self, stem: &str, k: u64) -> String {
        let mut out = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n");
        for j in 0..=k {
            let _ = writeln!(out, "<DataSet timestep=\"{:?}\" group=\"\" part=\"0\" file=\"{}\"/>", j as f64 * self.interval, Self::file_name(stem, j));
        }
        out.push_str("</Collection>\n</VTKFile>\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapshots_are_listed_in_a_series_that_paraview_opens_as_one_animation() {
        let dir = std::env::temp_dir().join(format!("vtu-series-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut snapshots = Snapshots::new(0.25, dir.to_str().unwrap()).unwrap();
        let nodes = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let values = [1.0, 2.0, 3.0];
        let field = [Field { name: "p", components: 1, values: &values }];
        snapshots.write("wall", 0, &nodes, Cells::Triangles(&[[0, 1, 2]]), &field, &[]).unwrap();
        // Steps of 0.1: snapshot 1 falls due at t = 0.3 and snapshot 2 at 0.5, once each.
        let due: Vec<Option<u64>> = [0.1, 0.2, 0.3, 0.4, 0.5].iter().map(|&t| snapshots.due(t)).collect();
        assert_eq!(due, [None, None, Some(1), None, Some(2)]);
        for k in [1, 2] {
            snapshots.write("wall", k, &nodes, Cells::Triangles(&[[0, 1, 2]]), &field, &[]).unwrap();
        }
        let series = std::fs::read_to_string(dir.join("wall.pvd")).unwrap();
        let listed: Vec<&str> = series.lines().filter(|l| l.starts_with("<DataSet")).collect();
        assert_eq!(listed.len(), 3, "{series}");
        assert!(listed[2].contains("timestep=\"0.5\"") && listed[2].contains("file=\"wall-00002.vtu\""), "{series}");
        for k in 0..3 {
            assert!(dir.join(format!("wall-0000{k}.vtu")).is_file());
        }
        assert!(!dir.join("wall.pvd.partial").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_snapshot_that_cannot_be_written_names_its_file() {
        let snapshots = Snapshots::new(1.0, "/proc/no-such-folder-for-snapshots").err();
        assert!(snapshots.is_some_and(|(path, _)| path.ends_with("no-such-folder-for-snapshots")));
    }
}
