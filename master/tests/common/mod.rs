//! Helpers for the master's scene tests: scenes in temporary folders, run through the binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn fmu_dir() -> PathBuf {
    let d = root().join("target/fmu");
    assert!(d.join("rcr.fmu").exists() && d.join("affine.fmu").exists(), "{} lacks the FMUs: run `cargo xtask fmu` first", d.display());
    d
}

/// A fresh folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target/master-tests").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn master(args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_master"));
    cmd.args(args).arg("--fmu-dir").arg(fmu_dir());
    cmd.output().unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Run `scene` (a file) into `out`; returns the process output.
pub fn run(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    master(&args)
}

/// Copy the FMU `src` to `dst` with its modelDescription.xml edited by `edit`: a stand-in for
/// a third-party FMU that declares other capabilities, another GUID or another FMI version.
pub fn copy_fmu(src: &Path, dst: &Path, edit: impl Fn(String) -> String) {
    let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(dst).unwrap());
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let name = f.name().to_string();
        let mut data = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut data).unwrap();
        if name == "modelDescription.xml" {
            data = edit(String::from_utf8(data).unwrap()).into_bytes();
        }
        zout.start_file(name, zip::write::SimpleFileOptions::default()).unwrap();
        std::io::Write::write_all(&mut zout, &data).unwrap();
    }
    zout.finish().unwrap();
}

/// A CSV file as its header and rows of numbers.
pub fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

pub fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// The pressure-wave tube's inlet pulse (dyn/cm²).
pub const AMPLITUDE: f64 = 1.3332e4;

/// Time at which a probe's pressure first reaches half the pulse, interpolated.
pub fn arrival(header: &[String], rows: &[Vec<f64>], probe: usize) -> f64 {
    let col = column(header, &format!("fluid.probe[{probe}].pressure"));
    let k = rows.iter().position(|r| r[col] > 0.5 * AMPLITUDE).expect("the pulse reaches the probe");
    let (a, b) = (&rows[k - 1], &rows[k]);
    a[0] + (0.5 * AMPLITUDE - a[col]) / (b[col] - a[col]) * (b[0] - a[0])
}

/// Wave speed of the pressure-wave tube between its probes at L/4 and 3L/4 (2 and 4).
pub fn wave_speed(dir: &Path) -> f64 {
    let (h, rows) = csv(&dir.join("series.csv"));
    2.5 / (arrival(&h, &rows, 4) - arrival(&h, &rows, 2))
}

pub fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The affine pair: a: y = A1 u + b1 (fed by b), b: y = −u (fed by a). The fixed point x
/// (b's output) solves (I + A1) x = −b1; the iteration matrix −A1 has eigenvalues
/// −3, −1, 0.2, 0.5 in a rotated basis, so constant relaxation needs ω < 2/(1 + 3) = 0.5.
pub struct AffinePair {
    pub a1: [[f64; 4]; 4],
    pub b1: [f64; 4],
}

impl AffinePair {
    pub fn new() -> Self {
        let eig = [3.0, 1.0, -0.2, -0.5];
        let v = [1.0, 2.0, 3.0, 4.0];
        let vv: f64 = v.iter().map(|x| x * x).sum();
        let p = |i: usize, j: usize| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j] / vv;
        let mut a1 = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                a1[i][j] = (0..4).map(|k| p(i, k) * eig[k] * p(j, k)).sum();
            }
        }
        AffinePair { a1, b1: [1.0, -2.0, 0.5, 3.0] }
    }

    /// The fixed point, by Gaussian elimination of (I + A1) x = −b1.
    pub fn solution(&self) -> [f64; 4] {
        let mut m = [[0.0; 5]; 4];
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] = self.a1[i][j] + if i == j { 1.0 } else { 0.0 };
            }
            m[i][4] = -self.b1[i];
        }
        for c in 0..4 {
            let p = (c..4).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs())).unwrap();
            m.swap(c, p);
            for r in 0..4 {
                if r != c {
                    let f = m[r][c] / m[c][c];
                    for k in c..5 {
                        m[r][k] -= f * m[c][k];
                    }
                }
            }
        }
        [m[0][4] / m[0][0], m[1][4] / m[1][1], m[2][4] / m[2][2], m[3][4] / m[3][3]]
    }

    /// The scene text; `coupling` is the body of the [coupling] table.
    pub fn scene(&self, steps: usize, g: f64, coupling: &str) -> String {
        let mut a = String::new();
        for i in 0..4 {
            for j in 0..4 {
                a.push_str(&format!("\"A[{}]\" = {:?}, ", i * 4 + j + 1, self.a1[i][j]));
            }
        }
        for (i, b) in self.b1.iter().enumerate() {
            a.push_str(&format!("\"b[{}]\" = {b:?}, ", i + 1));
        }
        format!(
            r#"[time]
stop = {stop:?}
step = 0.1

[components.a]
fmu = "affine"
parameters = {{ {a}g = {g:?} }}

[components.b]
fmu = "affine"
parameters = {{ "A[1]" = -1.0, "A[6]" = -1.0, "A[11]" = -1.0, "A[16]" = -1.0 }}

[[connections]]
from = "a.y"
to = "b.u"

[[connections]]
from = "b.y"
to = "a.u"

[coupling]
scheme = "implicit"
group = ["a", "b"]
{coupling}

[output]
variables = ["b.y"]
"#,
            stop = steps as f64 * 0.1,
        )
    }
}
