//! `rigidtree info`: what a model is.
use super::Global;
use crate::commands::validate::{json_text, Format};
use crate::error::CliResult;
use crate::model_args::ModelArgs;
use clap::Args;
use serde::Serialize;
use spatial::{center_of_mass, Data, JointKind, Model};
use std::fmt::Write;

/// Describes a model: every body (model order = the CSV column order) with its parent, joint
/// type and axis, limits and mass; DoF, total mass, the centre of mass at the zero posture, the
/// root, gravity and the named frames.
#[derive(Args, Debug)]
pub struct InfoArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

fn kind(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

fn vec3(v: &nalgebra::Vector3<f64>) -> String {
    format!("({}, {}, {})", short(v.x), short(v.y), short(v.z))
}

/// A compact number: up to 6 significant digits, no `-0`.
fn short(x: f64) -> String {
    let x = x + 0.0;
    if x == 0.0 {
        return "0".into();
    }
    let s = format!("{:.6}", x);
    let s = if x.abs() >= 1e-3 && x.abs() < 1e6 {
        let t = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if t == "-0" || t.is_empty() {
            format!("{x:.3e}")
        } else {
            t
        }
    } else {
        format!("{x:.4e}")
    };
    s
}

fn com(model: &Model) -> nalgebra::Vector3<f64> {
    let mut data = Data::new(model);
    center_of_mass(model, &mut data, &model.neutral())
}

fn parent_name(model: &Model, i: usize) -> &str {
    match model.parent(i) {
        Some(p) => &model.bodies()[p].name,
        None => model.root_name(),
    }
}

/// The text description.
pub fn describe(model: &Model, name: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model: {name}");
    let _ = writeln!(s, "degrees of freedom: {}", model.dof());
    match model.floating_joint_name() {
        None => {
            let _ = writeln!(
                s,
                "root (fixed to the world): {} ({} kg)",
                model.root_name(),
                short(model.root_inertia().mass)
            );
        }
        Some(joint) => {
            let _ = writeln!(
                s,
                "floating base: {} ({} kg), free-flyer joint \"{joint}\" (nq = {}, nv = {}; \
                 gravity in world coordinates)",
                model.root_name(),
                short(model.root_inertia().mass),
                model.nq(),
                model.nv()
            );
        }
    }
    let _ = writeln!(
        s,
        "gravity: {} m/s² (root coordinates)",
        vec3(&model.gravity())
    );
    let _ = writeln!(s, "total mass: {} kg", short(model.total_mass()));
    let _ = writeln!(
        s,
        "centre of mass at q = 0: {} m (root coordinates)",
        vec3(&com(model))
    );
    let _ = writeln!(s, "bodies (model order = column order):");
    let w_link = model
        .bodies()
        .iter()
        .map(|b| b.name.chars().count())
        .chain([6, model.root_name().chars().count()])
        .max()
        .unwrap_or(4);
    let w_joint = model
        .bodies()
        .iter()
        .map(|b| b.joint_name.chars().count())
        .chain([5])
        .max()
        .unwrap_or(5);
    let _ = writeln!(
        s,
        "  {:>3}  {:<w_link$}  {:<w_link$}  {:<w_joint$}  {:<9}  {:<24}  {:<22}  {:>9}  {:>9}  {:>10}",
        "#", "link", "parent", "joint", "type", "axis", "position limits", "velocity", "effort", "mass (kg)"
    );
    for (i, b) in model.bodies().iter().enumerate() {
        let limits = match b.limits.position {
            Some([lo, hi]) => format!("[{}, {}]", short(lo), short(hi)),
            None => "-".into(),
        };
        let vel = b.limits.velocity.map_or("-".into(), short);
        let eff = b.limits.effort.map_or("-".into(), short);
        let _ = writeln!(
            s,
            "  {:>3}  {:<w_link$}  {:<w_link$}  {:<w_joint$}  {:<9}  {:<24}  {:<22}  {:>9}  {:>9}  {:>10}",
            i,
            b.name,
            parent_name(model, i),
            b.joint_name,
            kind(b.joint.kind()),
            vec3(&b.joint.axis()),
            limits,
            vel,
            eff,
            short(b.inertia.mass)
        );
    }
    let _ = writeln!(s, "frames ({}):", model.frames().len());
    for f in model.frames() {
        let on = match f.body {
            Some(b) => model.bodies()[b].name.as_str(),
            None => model.root_name(),
        };
        let _ = writeln!(s, "  {} on {}", f.name, on);
    }
    s
}

/// `info --format json`: the model.
#[derive(Serialize, Debug)]
pub struct InfoJson<'a> {
    /// The `--model` argument.
    pub model: &'a str,
    /// Degrees of freedom.
    pub dof: usize,
    /// The root link (fixed to the world).
    pub root: &'a str,
    /// Its mass (kg).
    pub root_mass: f64,
    /// Gravity in root coordinates (m/s²).
    pub gravity: [f64; 3],
    /// Total mass (kg).
    pub total_mass: f64,
    /// Centre of mass at q = 0, root coordinates (m).
    pub com_at_zero: [f64; 3],
    /// The bodies in model order.
    pub bodies: Vec<BodyJson<'a>>,
    /// The named frames.
    pub frames: Vec<FrameJson<'a>>,
}

/// A body of `info --format json`.
#[derive(Serialize, Debug)]
pub struct BodyJson<'a> {
    /// Model index (the column order).
    pub index: usize,
    /// The moving link.
    pub link: &'a str,
    /// Its parent link.
    pub parent: &'a str,
    /// The joint.
    pub joint: &'a str,
    /// `revolute` or `prismatic`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// The joint axis.
    pub axis: [f64; 3],
    /// `[lower, upper]` (rad or m), or `null`.
    pub position_limits: Option<[f64; 2]>,
    /// rad/s or m/s, or `null`.
    pub velocity_limit: Option<f64>,
    /// N·m or N, or `null`.
    pub effort_limit: Option<f64>,
    /// The link's mass (kg).
    pub mass: f64,
}

/// A frame of `info --format json`.
#[derive(Serialize, Debug)]
pub struct FrameJson<'a> {
    /// The frame.
    pub name: &'a str,
    /// The link it is fixed to.
    pub on: &'a str,
}

/// The JSON description.
pub fn describe_json<'a>(model: &'a Model, name: &'a str) -> InfoJson<'a> {
    let c = com(model);
    let g = model.gravity();
    InfoJson {
        model: name,
        dof: model.dof(),
        root: model.root_name(),
        root_mass: model.root_inertia().mass,
        gravity: [g.x, g.y, g.z],
        total_mass: model.total_mass(),
        com_at_zero: [c.x, c.y, c.z],
        bodies: model
            .bodies()
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let a = b.joint.axis();
                BodyJson {
                    index: i,
                    link: &b.name,
                    parent: parent_name(model, i),
                    joint: &b.joint_name,
                    kind: kind(b.joint.kind()),
                    axis: [a.x, a.y, a.z],
                    position_limits: b.limits.position,
                    velocity_limit: b.limits.velocity,
                    effort_limit: b.limits.effort,
                    mass: b.inertia.mass,
                }
            })
            .collect(),
        frames: model
            .frames()
            .iter()
            .map(|f| FrameJson {
                name: &f.name,
                on: match f.body {
                    Some(b) => model.bodies()[b].name.as_str(),
                    None => model.root_name(),
                },
            })
            .collect(),
    }
}

/// Runs the command.
pub fn run(args: &InfoArgs, global: &Global) -> CliResult {
    let loaded = args.model.load(global.quiet)?;
    let text = match args.format {
        Format::Text => describe(&loaded.model, &loaded.name),
        Format::Json => json_text(&describe_json(&loaded.model, &loaded.name)),
    };
    crate::stdio::print(&text)?;
    Ok(0)
}
