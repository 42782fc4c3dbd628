//! Reading a scenario: from TOML text, a scenario file or a built-in name
//! ([`BUILTIN`]), always validated (see [`Scenario::validate`]).

use std::path::Path;

use auvtrack_core::ExternalDisturbance;

use crate::error::ScenarioError;
use crate::scenario::{BUILTIN, Scenario, VehicleKind};

impl Scenario {
    /// Parse TOML text; `origin` names the source (file path or `builtin:NAME`) in errors.
    ///
    /// The external disturbance a text leaves out is the paper's for the
    /// WL-II vehicle, none for REMUS 100 (`vehicle.kind = "remus100"`).
    ///
    /// An omitted `name` or `description` is the paper's, as every other
    /// key; [`Self::load`] names a file's scenario after the file instead.
    ///
    /// ```
    /// use auvtrack_sim::Scenario;
    ///
    /// let s = Scenario::from_toml("[initial]\nz = 2.0\n", "deeper.toml").unwrap();
    /// assert_eq!(s.initial.z, 2.0);
    /// assert_eq!(s.initial.u, Scenario::default().initial.u, "other keys: the paper's");
    /// ```
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Self::parse(text, origin, None)
    }

    /// [`Self::from_toml`] of the text of the scenario file `path`: a file
    /// without `name` is named after its file stem (`stiff.toml` →
    /// `stiff`), and one without `description` says that it derives from the
    /// `paper` scenario, so that it never passes for the paper study (nor
    /// overwrites `runs/paper/`).
    ///
    /// ```
    /// use auvtrack_sim::Scenario;
    ///
    /// let s = Scenario::from_file_text("[controller.observer]\nu = 20.0\n", "studies/stiff.toml")
    ///     .unwrap();
    /// assert_eq!(s.name, "stiff");
    /// assert!(s.description.contains("`paper`"), "{}", s.description);
    /// ```
    pub fn from_file_text(text: &str, path: &str) -> Result<Self, ScenarioError> {
        Self::parse(text, path, Some(path))
    }

    /// Deserialize, name after `file` (when given) what the text leaves
    /// unnamed, give a REMUS 100 no external disturbance but what the text
    /// sets, then validate.
    fn parse(text: &str, origin: &str, file: Option<&str>) -> Result<Self, ScenarioError> {
        let mut scenario: Scenario = crate::error::deserialize_toml(text, origin)
            .map_err(|e| crate::locate::in_trajectory(text, e))?;
        let set: toml::Table = toml::from_str(text).unwrap_or_default();
        if let Some(file) = file {
            scenario.name_after_file(&set, file);
        }
        if scenario.vehicle.kind == VehicleKind::Remus100 {
            scenario.disturbance = match set.get("disturbance") {
                None => ExternalDisturbance::none(),
                Some(given) => ExternalDisturbance::deserialize_over(
                    ExternalDisturbance::none(),
                    given.clone(),
                )
                .expect("the table deserialized over the paper's values"),
            };
        }
        scenario.validate().map_err(|mut problems| {
            crate::validate::angles_as_written(&scenario, &toml::Value::Table(set), &mut problems);
            ScenarioError::Invalid {
                origin: origin.to_string(),
                problems,
            }
        })?;
        Ok(scenario)
    }

    /// The defaults of a file's `name` and `description`, for the keys its
    /// (already parsed) table `set` does not set.
    fn name_after_file(&mut self, set: &toml::Table, file: &str) {
        let stem = Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned());
        if !set.contains_key("name") {
            if let Some(stem) = &stem {
                self.name.clone_from(stem);
            }
        }
        if !set.contains_key("description") {
            let shown = Path::new(file)
                .file_name()
                .map_or_else(|| file.to_string(), |n| n.to_string_lossy().into_owned());
            self.description = format!(
                "derived from the built-in `paper` scenario: the keys set in {shown} changed, every other key the paper's"
            );
        }
    }

    /// Load a scenario from a file path, or a built-in one by name (see
    /// [`Self::from_file_text`] for the name of a file's scenario). A name
    /// that is neither gives [`ScenarioError::NotFound`] with the closest
    /// built-in name.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if let Some((name, text)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_toml(text, &format!("builtin:{name}"));
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            return Err(ScenarioError::NotFound {
                name: name_or_path.to_string(),
                builtins: BUILTIN.iter().map(|(n, _)| (*n).to_string()).collect(),
            });
        }
        let text = read_scenario_file(path).map_err(|source| ScenarioError::Io {
            origin: name_or_path.to_string(),
            source,
        })?;
        Self::from_file_text(&text, name_or_path)
    }

    /// The TOML text of the built-in scenario `name` (what `auvtrack
    /// scenario show` prints), or [`ScenarioError::NoBuiltin`] naming the
    /// closest built-in name.
    pub fn builtin_text(name: &str) -> Result<&'static str, ScenarioError> {
        BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| *text)
            .ok_or_else(|| ScenarioError::NoBuiltin {
                name: name.to_string(),
                builtins: BUILTIN.iter().map(|(n, _)| (*n).to_string()).collect(),
            })
    }
}

/// Largest scenario file read \[bytes\] (16 MiB: a scenario of the
/// largest lists accepted is far smaller).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The text of the scenario file at `path`: only a regular file (not a
/// FIFO, a device or a folder, which could block or never end), of at
/// most [`MAX_FILE_BYTES`], in UTF-8 (an error names the byte offset of
/// the first invalid byte).
pub fn read_scenario_file(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::other("not a regular file"));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(Error::other(format!(
            "{} bytes: scenario files are read up to {MAX_FILE_BYTES} bytes (16 MiB)",
            meta.len()
        )));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Error::other(format!(
            "longer than {MAX_FILE_BYTES} bytes (16 MiB), the most a scenario file may have"
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        Error::other(format!(
            "not UTF-8 text: invalid byte 0x{:02x} at byte offset {at} (line {line})",
            e.as_bytes()[at]
        ))
    })
}
