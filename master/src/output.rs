//! The run directory: `series.csv`, `coupling.csv`, `summary.json`, and the scene as run.
//! The CSV files remember how many bytes they hold, so that a restart can cut them back to the
//! last checkpoint and go on appending.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

pub struct CsvFile {
    path: PathBuf,
    writer: BufWriter<File>,
    /// Bytes written so far (header included).
    pub len: u64,
}

impl CsvFile {
    /// A new file with its header.
    pub fn create(path: &Path, header: &[String]) -> std::io::Result<CsvFile> {
        let file = File::create(path)?;
        let mut f = CsvFile { path: path.to_path_buf(), writer: BufWriter::new(file), len: 0 };
        f.write_line(&header.join(","))?;
        Ok(f)
    }

    /// An existing file cut back to `len` bytes, to append to.
    pub fn resume(path: &Path, len: u64) -> std::io::Result<CsvFile> {
        let mut file = OpenOptions::new().read(true).write(true).open(path)?;
        let actual = file.metadata()?.len();
        if actual < len {
            return Err(std::io::Error::other(format!(
                "{} has {actual} bytes but the checkpoint expects at least {len}; was it edited?",
                path.display()
            )));
        }
        file.set_len(len)?;
        file.seek(SeekFrom::End(0))?;
        Ok(CsvFile { path: path.to_path_buf(), writer: BufWriter::new(file), len })
    }

    fn write_line(&mut self, line: &str) -> std::io::Result<()> {
        self.writer.write_all(line.as_bytes())?;
        self.writer.write_all(b"\n")?;
        self.len += line.len() as u64 + 1;
        Ok(())
    }

    /// One row of numbers, each written so that it reads back to the same bits.
    pub fn row(&mut self, values: impl IntoIterator<Item = f64>) -> std::io::Result<()> {
        let line: Vec<String> = values.into_iter().map(|v| format!("{v:?}")).collect();
        self.write_line(&line.join(","))
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Diverged,
    Error,
}

#[derive(Debug, Clone, Serialize)]
pub struct ComponentTime {
    pub name: String,
    pub seconds: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scene: String,
    pub status: Status,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    pub scheme: String,
    pub steps: u64,
    pub iterations_total: u64,
    pub iterations_mean: f64,
    /// Steps accepted at the iteration limit (on_max_iterations = "accept").
    pub unconverged_steps: u64,
    pub wall_time_s: f64,
    pub time_in_components_s: Vec<ComponentTime>,
    pub time_in_master_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restarted_from_step: Option<u64>,
}

impl Summary {
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        std::fs::write(dir.join("summary.json"), text + "\n")
    }
}
