//! Model transformations and built-in models, from the engine crates.
use crate::errors::model_error;
use pyo3::prelude::*;
use spatial::{Location, Model, ModelError};

/// The same model fixed to the world at `link` (a link or frame).
///
/// An unknown name says what kind of name `reroot` takes and, when the name is a joint's, the
/// link that joint moves; otherwise it lists the close link and frame names.
pub fn reroot(model: &Model, link: &str) -> PyResult<Model> {
    spatial::model::reroot::reroot(model, link).map_err(|e| match e {
        ModelError::UnknownName(_) => {
            let hint = match model.joint_index(link) {
                Some(i) => format!(
                    ": that is a joint; reroot takes a link or frame name, e.g. the link it moves, \
                     {:?}",
                    model.bodies()[i].name
                ),
                None => close_names_hint(link, &link_and_frame_names(model), "links and frames"),
            };
            model_error(format!(
                "reroot({link:?}): no link or frame named {link:?}{hint}"
            ))
        }
        other => model_error(format!("reroot({link:?}): {other}")),
    })
}

/// The model with `values` joints welded at the given positions.
///
/// An unknown name says that `lock` takes joint names and, when the name is a moving link's, the
/// joint that moves it; otherwise it lists the close joint names.
pub fn lock(model: &Model, values: &[(String, f64)]) -> PyResult<Model> {
    spatial::model::lock::lock(model, values).map_err(|e| match e {
        ModelError::UnknownName(name) => {
            let hint = match model.locate(&name) {
                Some(Location::Body(i)) => format!(
                    ": that is a link; lock takes joint names, e.g. the joint that moves it, {:?}",
                    model.bodies()[i].joint_name
                ),
                Some(_) => {
                    ": that is a link or frame no joint moves; lock takes joint names".into()
                }
                None => {
                    let joints: Vec<&str> = model.joint_names().collect();
                    close_names_hint(&name, &joints, "joints")
                }
            };
            model_error(format!("lock: no joint named {name:?}{hint}"))
        }
        other => model_error(format!("lock: {other}")),
    })
}

/// The root, the moving links and the fixed frames: the names `reroot` takes.
fn link_and_frame_names(model: &Model) -> Vec<&str> {
    std::iter::once(model.root_name())
        .chain(model.bodies().iter().map(|b| b.name.as_str()))
        .chain(model.frames().iter().map(|f| f.name.as_str()))
        .collect()
}

/// ` (close: "a", "b")` with the candidates within a small edit distance of `name` (at most
/// five, closest first), or, when none is close, ` (<what>: …)` with all of them if there are at
/// most twelve, else the empty string.
fn close_names_hint(name: &str, candidates: &[&str], what: &str) -> String {
    let close = close_names(name, candidates);
    let quoted = |names: &[&str]| {
        names
            .iter()
            .map(|n| format!("{n:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if !close.is_empty() {
        format!(" (close: {})", quoted(&close))
    } else if candidates.len() <= 12 {
        format!(" ({what}: {})", quoted(candidates))
    } else {
        String::new()
    }
}

/// The candidates within edit distance `max(2, len/3)` of `name`, case ignored, closest first
/// (ties in model order), at most five.
pub fn close_names<'a>(name: &str, candidates: &[&'a str]) -> Vec<&'a str> {
    let wanted: Vec<char> = name.to_lowercase().chars().collect();
    let limit = (wanted.len() / 3).max(2);
    let mut scored: Vec<(usize, usize, &str)> = candidates
        .iter()
        .enumerate()
        .filter_map(|(k, c)| {
            let d = edit_distance(&wanted, &c.to_lowercase().chars().collect::<Vec<_>>());
            (d <= limit).then_some((d, k, *c))
        })
        .collect();
    scored.sort();
    scored.into_iter().take(5).map(|(_, _, c)| c).collect()
}

/// Levenshtein distance (insertions, deletions, substitutions; one row of the table).
fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// A built-in model by name.
pub fn builtin(name: &str) -> PyResult<Model> {
    hoap3::models::builtin(name).map_err(|e| match e {
        hoap3::models::BuiltinError::Unknown(_) => model_error(format!(
            "unknown built-in model {name:?} (built-ins: {})",
            hoap3::models::BUILTIN_NAMES.join(", ")
        )),
        other => model_error(other.to_string()),
    })
}

/// The built-in model names.
pub fn builtin_names() -> Vec<String> {
    hoap3::models::BUILTIN_NAMES
        .iter()
        .map(|s| s.to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_and_close_names() {
        let d = |a: &str, b: &str| {
            edit_distance(
                &a.chars().collect::<Vec<_>>(),
                &b.chars().collect::<Vec<_>>(),
            )
        };
        assert_eq!(d("kitten", "sitting"), 3);
        assert_eq!(d("", "abc"), 3);
        assert_eq!(d("abc", "abc"), 0);
        let names = ["panda_link3", "panda_link2", "panda_joint3", "R_FOOT"];
        assert_eq!(
            close_names("panda_lnk3", &names),
            vec!["panda_link3", "panda_link2"]
        );
        assert_eq!(close_names("r_foot", &names), vec!["R_FOOT"]);
        assert!(close_names("NOWHERE", &names).is_empty());
    }
}
