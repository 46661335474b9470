//! The run directory: `series.csv`, `coupling.csv`, `summary.json`, and the scene as run.
//! The CSV files remember how many bytes they hold, so that a restart can cut them back to the
//! last checkpoint and go on appending. They hold their rows until told to write them, so that
//! the run writes both files at the same accepted step (and records their lengths then, in
//! the running summary: a kill can cut a write short).

use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::coupling::convergence::FieldResidual;

pub struct CsvFile {
    path: PathBuf,
    file: File,
    /// Rows not yet written to the file.
    pending: Vec<u8>,
    /// Bytes written so far (header included), pending ones too.
    pub len: u64,
}

impl CsvFile {
    /// A new file with its header, written at once (a run that fails at its first row still
    /// leaves the columns).
    pub fn create(path: &Path, header: &[String]) -> std::io::Result<CsvFile> {
        let file = File::create(path)?;
        let mut f = CsvFile { path: path.to_path_buf(), file, pending: Vec::new(), len: 0 };
        f.line(&header.join(","))?;
        f.flush()?;
        Ok(f)
    }

    /// Whether the file holds at least the `len` bytes a checkpoint names.
    pub fn check_resumable(path: &Path, len: u64) -> std::io::Result<()> {
        let actual = std::fs::metadata(path)?.len();
        if actual < len {
            return Err(std::io::Error::other(format!(
                "{} has {actual} bytes but the checkpoint expects at least {len}; was it edited?",
                path.display()
            )));
        }
        Ok(())
    }

    /// An existing file cut back to `len` bytes, to append to.
    pub fn resume(path: &Path, len: u64) -> std::io::Result<CsvFile> {
        Self::check_resumable(path, len)?;
        let mut file = OpenOptions::new().read(true).write(true).open(path)?;
        file.set_len(len)?;
        file.seek(SeekFrom::End(0))?;
        Ok(CsvFile { path: path.to_path_buf(), file, pending: Vec::new(), len })
    }

    /// One row as written already (its cells joined by commas).
    pub fn line(&mut self, line: &str) -> std::io::Result<()> {
        self.pending.extend_from_slice(line.as_bytes());
        self.pending.push(b'\n');
        self.len += line.len() as u64 + 1;
        Ok(())
    }

    /// Bytes held, not yet written.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// One row of numbers, each written so that it reads back to the same bits.
    pub fn row(&mut self, values: impl IntoIterator<Item = f64>) -> std::io::Result<()> {
        let start = self.pending.len();
        let mut digits = zmij::Buffer::new();
        for (k, v) in values.into_iter().enumerate() {
            if k > 0 {
                self.pending.push(b',');
            }
            self.pending.extend_from_slice(digits.format(v).as_bytes());
        }
        self.pending.push(b'\n');
        self.len += (self.pending.len() - start) as u64;
        Ok(())
    }

    /// Write the rows held.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.file.write_all(&self.pending)?;
        self.pending.clear();
        Ok(())
    }

    /// Write the rows held and wait until they are on the disk (before a checkpoint names the length).
    pub fn sync(&mut self) -> std::io::Result<()> {
        self.flush()?;
        self.file.sync_data()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Written at the start, so that a run killed before its end still says what it was.
    Running,
    Ok,
    /// A component asked to terminate (fmi2Discard, then fmi2Terminated): the run ended there.
    Stopped,
    Diverged,
    Error,
}

#[derive(Debug, Clone, Serialize)]
pub struct ComponentTime {
    pub name: String,
    pub seconds: f64,
    /// Of `seconds`, the part within the time loop (without instantiation, initialization
    /// and set-up): what its steps cost, with its state saves for checkpoints and its
    /// output-row reads.
    pub loop_seconds: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scene: String,
    pub status: Status,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// What the scene allows but may not mean (`master/src/warnings.rs`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    pub scheme: String,
    pub steps: u64,
    pub iterations_total: u64,
    pub iterations_mean: f64,
    /// Steps accepted at the iteration limit (on_max_iterations = "accept").
    pub unconverged_steps: u64,
    pub wall_time_s: f64,
    /// Of `wall_time_s` (which starts after unpacking), the time loop's: without instantiation,
    /// initialization and restoring a checkpoint, which a short run would otherwise spread over
    /// its steps. Checkpoints saved and output rows written during the run are in it.
    pub loop_time_s: f64,
    /// Per component, `Component::time` (its visits in the time loop and its other calls).
    pub time_in_components_s: Vec<ComponentTime>,
    pub time_in_master_s: f64,
    /// Per interface field, the largest residual an accepted step left: what explicit coupling
    /// leaves each pass, and for implicit coupling at most the tolerance unless steps are
    /// accepted at the iteration limit.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub residual_max: Vec<FieldMax>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restarted_from_step: Option<u64>,
    /// While running: the CSV files' lengths when both were last written, after step `steps`.
    /// A kill can cut a write short (the kernel stops between pages), so after a kill the
    /// files hold whole rows up to these lengths and maybe part of a later write.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub written: Option<Written>,
}

/// The largest residual accepted steps left on one interface field: the largest relative one
/// and the time its step ended at (its row of coupling.csv), and the largest absolute one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldMax {
    pub field: String,
    pub relative: f64,
    pub time: f64,
    pub absolute: f64,
}

impl FieldMax {
    pub fn new(field: &str) -> FieldMax {
        FieldMax { field: field.to_string(), relative: 0.0, time: f64::NAN, absolute: 0.0 }
    }

    /// Take the residuals of the accepted step that ended at `time` (one per field, in order).
    pub fn update(max: &mut [FieldMax], time: f64, residuals: &[FieldResidual]) {
        for (m, r) in max.iter_mut().zip(residuals) {
            if r.relative > m.relative {
                m.relative = r.relative;
                m.time = time;
            }
            m.absolute = m.absolute.max(r.absolute);
        }
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Written {
    pub series_bytes: u64,
    pub coupling_bytes: u64,
}

impl Summary {
    /// A run that has started and not yet ended.
    pub fn running(scene: &str) -> Summary {
        Summary {
            scene: scene.to_string(),
            status: Status::Running,
            message: None,
            warnings: Vec::new(),
            scheme: String::new(),
            steps: 0,
            iterations_total: 0,
            iterations_mean: 0.0,
            unconverged_steps: 0,
            wall_time_s: 0.0,
            loop_time_s: 0.0,
            time_in_components_s: Vec::new(),
            time_in_master_s: 0.0,
            residual_max: Vec::new(),
            restarted_from_step: None,
            written: None,
        }
    }

    /// Replace `dir/summary.json` whole (through a rename: a kill never leaves half of one).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        let tmp = dir.join("summary.json.tmp");
        std::fs::write(&tmp, text + "\n")?;
        std::fs::rename(&tmp, dir.join("summary.json"))
    }
}

#[cfg(test)]
mod tests {
    use super::CsvFile;

    #[test]
    fn a_row_reads_back_to_the_same_bits() {
        let dir = std::env::temp_dir().join(format!("csv-row-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("row.csv");
        let values = [0.0, -0.0, 1.0, 15.0, 0.1, 1e-7, 1.6585519187719504e-5, 1e16, 1e17, 123456789012345680.0, 5e-324, f64::MAX, -2.5e-300, 106891.08769422733];
        let mut f = CsvFile::create(&path, &["a".to_string()]).unwrap();
        f.row(values).unwrap();
        f.row([f64::NAN, f64::INFINITY]).unwrap();
        f.flush().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(f.len, text.len() as u64, "the length it books is the file's");
        let lines: Vec<&str> = text.lines().collect();
        let read: Vec<f64> = lines[1].split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(read.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), values.map(f64::to_bits));
        // Python's float() and numpy read these spellings.
        assert_eq!(lines[2], "NaN,inf");
        assert!(lines[1].starts_with("0.0,-0.0,1.0,15.0,0.1,1e-7,0.000016585519187719504,1e+16,1e+17,"), "{}", lines[1]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
