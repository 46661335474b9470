//! The importer: unpack a `.fmu`, read its modelDescription, `dlopen` its binary, bind every
//! FMI 2.0 function, and drive instances in the order the standard prescribes. Works for FMUs
//! this project did not build: the logger formats printf-style messages through a C shim.

mod library;
pub mod python;
mod slave;

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use library::{Functions, Library, LoadError};
pub use slave::{callbacks, CallError, FmuState, LogMessage, LogSink, Slave};

use model_description::ModelDescription;

/// An unpacked `.fmu` with its binary loaded.
pub struct Fmu {
    pub dir: PathBuf,
    pub model_description: ModelDescription,
    pub library: Arc<Library>,
}

impl Fmu {
    /// Unpack `fmu` into `dir` (replacing what was there) and load it.
    pub fn unpack(fmu: &Path, dir: &Path) -> Result<Fmu, String> {
        let file = fs::File::open(fmu).map_err(|e| format!("cannot open '{}': {e}", fmu.display()))?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| format!("'{}' is not a zip archive (an .fmu is one): {e}", fmu.display()))?;
        if dir.exists() {
            fs::remove_dir_all(dir).map_err(|e| format!("cannot clear '{}': {e}", dir.display()))?;
        }
        archive.extract(dir).map_err(|e| format!("cannot unpack '{}' into '{}': {e}", fmu.display(), dir.display()))?;
        Fmu::open(dir).map_err(|e| format!("{}: {e}", fmu.display()))
    }

    /// Load an already unpacked FMU directory.
    pub fn open(dir: &Path) -> Result<Fmu, String> {
        let md_path = dir.join("modelDescription.xml");
        let xml = fs::read_to_string(&md_path).map_err(|e| format!("cannot read '{}': {e}", md_path.display()))?;
        let model_description = ModelDescription::from_xml(&xml).map_err(|e| e.to_string())?;
        let cs = model_description
            .co_simulation
            .as_ref()
            .ok_or("the FMU has no CoSimulation element; only Co-Simulation FMUs can be coupled")?;
        let binary = dir.join("binaries/linux64").join(format!("{}.so", cs.model_identifier));
        let library = Library::load(&binary).map_err(|e| e.to_string())?;
        Ok(Fmu { dir: dir.to_path_buf(), model_description, library: Arc::new(library) })
    }

    /// The `file:///` URI of the resources folder, percent-escaped.
    pub fn resource_uri(&self) -> String {
        file_uri(&self.dir.join("resources"))
    }

    /// A new Co-Simulation instance.
    pub fn instantiate(&self, name: &str, logging_on: bool, echo: bool) -> Result<Slave, CallError> {
        Slave::instantiate(self.library.clone(), name, &self.model_description.guid, &self.resource_uri(), logging_on, echo)
    }

    /// The value reference of a Real variable by name.
    pub fn real_vr(&self, name: &str) -> Result<u32, String> {
        match self.model_description.variable(name) {
            Some((_, v)) if v.real.is_some() => Ok(v.value_reference),
            Some(_) => Err(format!("variable '{name}' is not a Real")),
            None => Err(format!(
                "no variable '{name}' in {} (variables: {})",
                self.model_description.model_name,
                self.model_description.model_variables.variables.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ")
            )),
        }
    }
}

/// `file:///...` for an absolute path, with everything outside the unreserved set escaped.
pub fn file_uri(path: &Path) -> String {
    let abs = if path.is_absolute() { path.to_path_buf() } else { std::env::current_dir().unwrap_or_default().join(path) };
    let mut uri = String::from("file://");
    for &b in abs.as_os_str().as_encoded_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    #[test]
    fn file_uris_round_trip_through_the_exporters_parser() {
        let p = std::path::Path::new("/tmp/with space/é/res");
        let uri = super::file_uri(p);
        assert_eq!(uri, "file:///tmp/with%20space/%C3%A9/res");
        assert_eq!(crate::uri::resource_path(&uri).unwrap(), p);
    }
}
