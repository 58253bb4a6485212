//! Resuming a sweep: the manifest that says how a folder's records were made.
//!
//! A sweep writes [`MANIFEST`] into its folder before its first run: covplan's version, the
//! [kind of machine](super::machine_kind), and the settings that decide which runs it makes and
//! what they find. A resumed sweep compares its own manifest with the folder's, field by field
//! ([`Manifest::mismatches`]), and refuses to add records made another way unless forced; it
//! then skips every run whose [key](super::RunKey) is among the folder's records.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// The manifest file of a sweep's folder.
pub const MANIFEST: &str = "sweep.json";

/// How a folder's records were made.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// covplan's version.
    pub version: String,
    /// The kind of machine ([`machine_kind`](super::machine_kind)).
    pub machine_kind: String,
    /// The settings by name (problems, planners, seeds, runs, time limit, shard…), as text.
    pub settings: BTreeMap<String, String>,
    /// The number of runs the sweep (or its shard) makes.
    pub runs: usize,
}

/// A field of a folder's manifest that differs from a command's.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mismatch {
    /// The field: `version`, `machine kind`, or a setting's name.
    pub field: String,
    /// Its value in the folder's manifest (`(none)` when missing).
    pub folder: String,
    /// Its value in the command's.
    pub command: String,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: `{}` in the folder, `{}` in this command",
            self.field, self.folder, self.command
        )
    }
}

impl Manifest {
    /// This process's manifest for a sweep of `runs` runs with `settings`.
    pub fn new(settings: BTreeMap<String, String>, runs: usize) -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION").into(),
            machine_kind: super::machine_kind(),
            settings,
            runs,
        }
    }

    /// Reads the manifest of the folder `dir`; `None` when it has none.
    ///
    /// # Errors
    ///
    /// A message naming the file when it cannot be read or is not a manifest.
    pub fn read(dir: &Path) -> Result<Option<Self>, String> {
        let file = dir.join(MANIFEST);
        match std::fs::read_to_string(&file) {
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .map_err(|e| format!("{}: not a sweep manifest: {e}", file.display())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("cannot read {}: {e}", file.display())),
        }
    }

    /// Writes the manifest into the folder `dir` (created if missing), replacing any there
    /// only once the new one is complete.
    ///
    /// # Errors
    ///
    /// A message naming the folder or the file.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let text = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        super::records::replace(&dir.join(MANIFEST), |file| {
            std::io::Write::write_all(file, text.as_bytes()).map_err(|e| e.to_string())
        })
    }

    /// The fields in which `folder`'s manifest differs from this one: the version, the machine
    /// kind, then each setting in name order. The run count is not compared: it follows from
    /// the settings.
    pub fn mismatches(&self, folder: &Self) -> Vec<Mismatch> {
        let mut found = Vec::new();
        let mut compare = |field: &str, there: Option<&String>, here: Option<&String>| {
            if there != here {
                let text = |value: Option<&String>| value.map_or("(none)".into(), Clone::clone);
                found.push(Mismatch {
                    field: field.into(),
                    folder: text(there),
                    command: text(here),
                });
            }
        };
        compare("version", Some(&folder.version), Some(&self.version));
        compare(
            "machine kind",
            Some(&folder.machine_kind),
            Some(&self.machine_kind),
        );
        let names: std::collections::BTreeSet<&String> =
            folder.settings.keys().chain(self.settings.keys()).collect();
        for name in names {
            compare(name, folder.settings.get(name), self.settings.get(name));
        }
        found
    }
}
