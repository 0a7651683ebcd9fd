//! `--model`, `--root`, `--lock`, `--gravity`: which tree a command works on.
use crate::commands::MODEL;
use crate::error::CliError;
use crate::pipeline::{ContactFrames, Contacts};
use clap::{Args, ValueEnum};
use hoap3::models::BUILTIN_NAMES;
use nalgebra::Vector3;
use spatial::model::urdf::{self, UrdfOptions};
use spatial::model::{lock::lock, reroot::reroot};
use spatial::{ContactKind, Model};
use std::path::Path;

/// The heading of the contact options in `--help`.
pub const CONTACTS: &str = "Contacts";

/// `--contact-kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KindArg {
    /// A flat contact (a sole): the frame's whole motion is held; force `[n; f]`.
    #[value(name = "6d")]
    SixD,
    /// A point contact: the frame origin's linear motion is held; force `f`.
    #[value(name = "3d")]
    ThreeD,
}

/// `--contacts`, `--contact-kind`: contact constraints on a floating-base model.
#[derive(Args, Clone, Debug)]
pub struct ContactArgs {
    /// Hold links or frames of a floating-base model by contacts: FRAME,FRAME,... (e.g.
    /// R_FOOT,L_FOOT), or `auto`: per row the frames of the `contacts` column (joined by `+`,
    /// empty for none). The contact forces follow the results: force:<frame>:nx,ny,nz,fx,fy,fz
    /// (6D) or force:<frame>:fx,fy,fz (3D), in the contact frame, acting on the robot (0 for a
    /// frame not in contact in that row).
    #[arg(long, value_name = "FRAME,...|auto", help_heading = CONTACTS)]
    pub contacts: Option<String>,
    /// The kind of every contact: 6d (a flat sole: moment and force) or 3d (a point: force).
    #[arg(long, value_enum, value_name = "KIND", default_value_t = KindArg::SixD, help_heading = CONTACTS)]
    pub contact_kind: KindArg,
    /// `inverse --contacts`: the largest acceleration of a contact frame (m/s², rad/s²) the
    /// input motion may have before the row is refused as one the contacts cannot explain.
    #[arg(long, value_name = "A", default_value_t = 1e-8, allow_negative_numbers = true, help_heading = CONTACTS)]
    pub contact_tolerance: f64,
}

impl ContactArgs {
    /// The contacts for the pipeline (`None` without `--contacts`), checked against the model.
    pub fn resolve(&self, loaded: &LoadedModel) -> Result<Option<Contacts>, CliError> {
        let Some(text) = &self.contacts else {
            return Ok(None);
        };
        let model = &loaded.model;
        if !model.is_floating() {
            return Err(CliError::new(format!(
                "--contacts: model \"{}\" has a fixed base: contacts need a floating base \
                 (hoap3-floating, or --floating-base)",
                loaded.name
            )));
        }
        if !(self.contact_tolerance.is_finite() && self.contact_tolerance >= 0.0) {
            return Err(CliError::new(format!(
                "--contact-tolerance: {} is not a finite number >= 0",
                self.contact_tolerance
            )));
        }
        let tolerance = self.contact_tolerance;
        let kind = match self.contact_kind {
            KindArg::SixD => ContactKind::SixD,
            KindArg::ThreeD => ContactKind::ThreeD,
        };
        if text.trim() == "auto" {
            return Ok(Some(Contacts {
                frames: ContactFrames::Auto,
                kind,
                tolerance,
                qp: None,
            }));
        }
        let mut frames: Vec<String> = Vec::new();
        for name in text.split(',').map(str::trim) {
            if name.is_empty() {
                return Err(CliError::new(format!(
                    "--contacts: \"{text}\": empty frame name (expected FRAME,FRAME,... or auto)"
                )));
            }
            if model.locate(name).is_none() {
                return Err(CliError::new(format!(
                    "--contacts: model \"{}\" has no link or frame \"{name}\"{}",
                    loaded.name,
                    frame_hint(model, name)
                )));
            }
            if frames.iter().any(|f| f == name) {
                return Err(CliError::new(format!(
                    "--contacts: frame \"{name}\" given twice"
                )));
            }
            frames.push(name.to_string());
        }
        Ok(Some(Contacts {
            frames: ContactFrames::List(frames),
            kind,
            tolerance,
            qp: None,
        }))
    }
}

/// `; did you mean "X"?` for a link or frame name of `model` close to `name`, or nothing.
pub fn frame_hint(model: &Model, name: &str) -> String {
    let names = std::iter::once(model.root_name())
        .chain(model.bodies().iter().map(|b| b.name.as_str()))
        .chain(model.frames().iter().map(|f| f.name.as_str()));
    did_you_mean(&close_names(name, names))
}

/// The model options shared by every command that takes a model.
#[derive(Args, Clone, Debug)]
pub struct ModelArgs {
    /// A URDF file, or a built-in model: hoap3-upper (8 DoF, chest-fixed arms), hoap3-right
    /// (23 DoF, right sole fixed), hoap3-left (23 DoF, left sole fixed), hoap3 (26 DoF, pelvis
    /// fixed), hoap3-floating (23 joints and a free-flyer at the pelvis).
    #[arg(long, short = 'm', value_name = "URDF|NAME", help_heading = MODEL)]
    pub model: String,
    /// Fix the tree to the world at this link or frame instead (re-rooting; joints keep their
    /// names, coordinates and torques).
    #[arg(long, value_name = "LINK", help_heading = MODEL)]
    pub root: Option<String>,
    /// Lock joints at fixed positions (rad or m), merging their bodies: JOINT=VALUE,...
    /// (repeatable). Applied before --root.
    #[arg(long, value_name = "JOINT=VALUE,...", help_heading = MODEL)]
    pub lock: Vec<String>,
    /// Gravity in root coordinates (m/s²), e.g. 0,0,-9.81 (default: the model's).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, help_heading = MODEL)]
    pub gravity: Option<String>,
    /// Give the root link a free-flyer joint `root_joint` (applied last): q gains
    /// root_joint:x,y,z,qx,qy,qz,qw (base pose in the world, quaternion base→world), qd/qdd
    /// root_joint:wx,wy,wz,vx,vy,vz (base frame), tau root_joint:nx,ny,nz,fx,fy,fz.
    #[arg(long, help_heading = MODEL)]
    pub floating_base: bool,
    /// Refuse URDF inertias that are not positive semi-definite or break the triangle inequality
    /// (otherwise a warning).
    #[arg(long, help_heading = MODEL)]
    pub strict_urdf: bool,
}

/// A model ready for use, with the name to show in messages.
#[derive(Clone, Debug)]
pub struct LoadedModel {
    /// The model after --lock, --root and --gravity.
    pub model: Model,
    /// The `--model` argument (built-in name or path).
    pub name: String,
    /// The robot name for URDF export (built-in name, or the file stem).
    pub robot_name: String,
    /// URDF import warnings.
    pub warnings: Vec<String>,
}

impl ModelArgs {
    /// Loads the model and applies the options. Warnings go to stderr unless `quiet`.
    pub fn load(&self, quiet: bool) -> Result<LoadedModel, CliError> {
        let loaded = self.load_quiet()?;
        if !quiet {
            for w in &loaded.warnings {
                crate::stdio::eprint_line(&format!("warning: {w}"));
            }
        }
        Ok(loaded)
    }

    fn load_quiet(&self) -> Result<LoadedModel, CliError> {
        let name = self.model.clone();
        let (mut model, robot_name, warnings) = load_base(&name, self.strict_urdf)?;
        let locks = parse_locks(&self.lock)?;
        if !locks.is_empty() {
            for (joint, _) in &locks {
                if model.joint_index(joint).is_none() {
                    let close = close_names(joint, model.joint_names());
                    let hint = if close.is_empty() {
                        format!(" (joints: {})", list(model.joint_names()))
                    } else {
                        did_you_mean(&close)
                    };
                    return Err(CliError::new(format!(
                        "--lock: model \"{name}\" has no joint \"{joint}\"{hint}"
                    )));
                }
            }
            model = lock(&model, &locks).map_err(|e| CliError::new(format!("--lock: {e}")))?;
        }
        if let Some(root) = &self.root {
            let root = root.trim();
            if model.locate(root).is_none() {
                let hint = frame_hint(&model, root);
                return Err(CliError::new(format!(
                    "--root: model \"{name}\" has no link or frame \"{root}\"{hint}"
                )));
            }
            model = reroot(&model, root).map_err(|e| CliError::new(format!("--root: {e}")))?;
        }
        if let Some(g) = &self.gravity {
            let v = parse_vector3(g).map_err(|e| CliError::new(format!("--gravity: {e}")))?;
            model = model.with_gravity(Vector3::from(v));
        }
        if self.floating_base {
            model = model
                .with_floating_base()
                .map_err(|e| CliError::new(format!("--floating-base: model \"{name}\": {e}")))?;
        }
        Ok(LoadedModel {
            model,
            name,
            robot_name,
            warnings,
        })
    }
}

/// `"a", "b", "c"`, shortened after 30 names.
fn list<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let names: Vec<&str> = names.collect();
    let mut s: Vec<String> = names.iter().take(30).map(|n| format!("\"{n}\"")).collect();
    if names.len() > 30 {
        s.push(format!("… ({} in all)", names.len()));
    }
    if s.is_empty() {
        "none".into()
    } else {
        s.join(", ")
    }
}

/// The names of `candidates` close to `name` (a typo away: an edit distance of at most a third
/// of the name's length, 1 to 3, ignoring case), closest first, at most five.
pub fn close_names<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let target: Vec<char> = name.to_lowercase().chars().collect();
    let limit = (target.len() / 3).clamp(1, 3);
    let mut close: Vec<(usize, &str)> = Vec::new();
    for c in candidates {
        if c == name || close.iter().any(|(_, n)| *n == c) {
            continue;
        }
        let d = edit_distance(&target, &c.to_lowercase().chars().collect::<Vec<_>>());
        if d <= limit {
            close.push((d, c));
        }
    }
    close.sort_by_key(|(d, _)| *d);
    close.into_iter().take(5).map(|(_, n)| n).collect()
}

/// `; did you mean "a"?` or `; did you mean "a" or "b"?`, or nothing.
fn did_you_mean(close: &[&str]) -> String {
    let quoted: Vec<String> = close.iter().map(|n| format!("\"{n}\"")).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => format!("; did you mean {last}?"),
        Some((last, rest)) => format!("; did you mean {} or {last}?", rest.join(", ")),
    }
}

/// Levenshtein distance (insertions, deletions, substitutions; a transposition counts 2).
fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diagonal + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// Loads a built-in model or a URDF file.
fn load_base(name: &str, strict: bool) -> Result<(Model, String, Vec<String>), CliError> {
    if BUILTIN_NAMES.contains(&name) {
        let model = hoap3::models::builtin(name).map_err(|e| CliError::new(e.to_string()))?;
        return Ok((model, name.to_string(), Vec::new()));
    }
    let path = Path::new(name);
    let looks_like_path = path.exists()
        || name.contains(std::path::MAIN_SEPARATOR)
        || name.contains('/')
        || matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("urdf" | "xml" | "URDF" | "XML")
        );
    if !looks_like_path {
        let hint = did_you_mean(&close_names(name, BUILTIN_NAMES.iter().copied()));
        return Err(CliError::new(format!(
            "{}{hint}",
            hoap3::models::BuiltinError::Unknown(name.to_string())
        )));
    }
    if path.is_dir() {
        return Err(CliError::new(format!(
            "{name}: is a directory, not a URDF file"
        )));
    }
    let options = UrdfOptions { strict };
    let imported =
        urdf::from_file_with(path, &options).map_err(|e| CliError::new(e.to_string()))?;
    let robot = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "robot".into());
    Ok((imported.model, robot, imported.warnings))
}

/// Parses `JOINT=VALUE,JOINT=VALUE` items (each `--lock` may hold a comma list).
pub fn parse_locks(items: &[String]) -> Result<Vec<(String, f64)>, CliError> {
    let mut out = Vec::new();
    for item in items {
        for part in item.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let Some((joint, value)) = part.split_once('=') else {
                return Err(CliError::new(format!(
                    "--lock: \"{part}\": expected JOINT=VALUE"
                )));
            };
            let joint = joint.trim();
            let value: f64 = value.trim().parse().map_err(|_| {
                CliError::new(format!(
                    "--lock: \"{part}\": \"{}\" is not a number",
                    value.trim()
                ))
            })?;
            if !value.is_finite() {
                return Err(CliError::new(format!(
                    "--lock: \"{part}\": the value must be finite"
                )));
            }
            if out.iter().any(|(j, _)| j == joint) {
                return Err(CliError::new(format!(
                    "--lock: joint \"{joint}\" given twice"
                )));
            }
            out.push((joint.to_string(), value));
        }
    }
    Ok(out)
}

/// Parses `X,Y,Z` as three finite numbers.
pub fn parse_vector3(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("\"{text}\": expected three numbers X,Y,Z"));
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("\"{text}\": \"{p}\" is not a finite number"))?;
    }
    Ok(v)
}

/// A model with no moving joint cannot be used by the dynamics commands.
pub fn require_dof(loaded: &LoadedModel) -> Result<(), CliError> {
    if loaded.model.dof() == 0 {
        Err(CliError::new(format!(
            "model \"{}\" has no moving joints",
            loaded.name
        )))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_names_are_a_typo_away() {
        let builtins = BUILTIN_NAMES.iter().copied();
        assert_eq!(
            close_names("hoap3-rigth", builtins.clone()),
            vec!["hoap3-right"]
        );
        assert_eq!(
            close_names("HOAP3-UPPER", builtins.clone()),
            vec!["hoap3-upper"]
        );
        assert_eq!(close_names("hoap4", builtins.clone()), vec!["hoap3"]);
        assert!(close_names("panda", builtins).is_empty());
        assert_eq!(did_you_mean(&[]), "");
        assert_eq!(did_you_mean(&["a"]), "; did you mean \"a\"?");
        assert_eq!(
            did_you_mean(&["a", "b", "c"]),
            "; did you mean \"a\", \"b\" or \"c\"?"
        );
        let chars = |s: &str| s.chars().collect::<Vec<_>>();
        assert_eq!(edit_distance(&chars("kitten"), &chars("sitting")), 3);
        assert_eq!(edit_distance(&chars(""), &chars("abc")), 3);
    }
}
