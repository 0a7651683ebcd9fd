//! `rigidtree animate`: one self-contained HTML page that plays a trajectory in 3D.
//!
//! The page builder is the `rigidtree-animate` crate (shared with the Python module); this
//! command reads the files, runs it and writes the page atomically.
use super::Global;
use crate::commands::inverse::DistributionArg;
use crate::error::{CliError, CliResult};
use crate::model_args::{require_dof, ContactArgs, ModelArgs, CONTACTS};
use crate::output;
use crate::pipeline::{ContactFrames, Contacts};
use clap::Args;
use nalgebra::Vector3;
use rigidtree_animate::{self as animate, Arrow, Options, Table, Torques, MAX_ARROWS};
use rigidtree_trajectory::{self as tc, input_display_name, read_trajectory, Trajectory};
use spatial::model::urdf::visual::{self, Visual};
use spatial::{contact_inverse_dynamics, pose_of, ContactKind, ContactSet, Data, Model};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Write an HTML page that plays a trajectory in 3D.
///
/// Reads `q:<joint>` for every joint of the model (and, when present, `qd:`, `qdd:` for the ZMP
/// and the torques by RNEA, `tau:` for given torques; `time`; a `root` column fixes the tree per
/// row at that link or frame, as for `inverse`, and the motion is drawn in one world frame).
/// The page needs no network access: the player and the motion are inside it. A URDF model is
/// drawn with its `<visual>` boxes, cylinders and spheres where it has them. A floating-base
/// model is drawn at the base pose of each row (`q:<fj>:x … qw`); with `--contacts` its contact
/// forces are drawn as arrows (from the rows' q, q̇, q̈, as `rigidtree inverse --contacts`
/// computes them; a 6D contact's arrow starts at its centre of pressure).
#[derive(Args, Debug)]
pub struct AnimateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contacts: ContactArgs,
    /// With --contacts: the arrows' forces are the minimum-norm ones (`min-norm`) or, for
    /// hoap3-floating's soles, those of the QP of `rigidtree inverse --distribution qp`.
    #[arg(long, value_enum, default_value_t = DistributionArg::MinNorm, help_heading = CONTACTS)]
    pub distribution: DistributionArg,
    /// Input trajectory CSV (`-`: standard input).
    #[arg(long, short = 'i', value_name = "FILE")]
    pub input: PathBuf,
    /// Output HTML page.
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: PathBuf,
    /// Joint torques (`tau:<joint>` columns, the same rows as the input) for the colours, e.g.
    /// the output of `rigidtree inverse`.
    #[arg(long, value_name = "FILE")]
    pub tau: Option<PathBuf>,
    /// Frames per second of the poses stored in the page (the rows nearest each frame time).
    #[arg(long, value_name = "FPS", default_value_t = 30.0)]
    pub fps: f64,
    /// The page title (default: the input file and the model).
    #[arg(long, value_name = "TEXT")]
    pub title: Option<String>,
}

/// What a page holds, for the summary line.
pub struct Written {
    /// The page's size (bytes).
    pub bytes: usize,
    /// Frames and rows.
    pub frames: usize,
    pub rows: usize,
    /// Where the torque colours come from.
    pub torques: Torques,
    /// Whether the ZMP and the support polygon are shown.
    pub zmp: bool,
    /// The URDF visual primitives drawn.
    pub shapes: usize,
    /// Wall time to read, compute and write (s).
    pub seconds: f64,
}

fn table<'a>(name: &'a str, t: &'a Trajectory) -> Table<'a> {
    Table {
        name,
        csv_lines: true,
        time: t.time.as_deref(),
        root: t.root.as_deref(),
        columns: &t.columns,
        data: &t.data,
    }
}

/// Reads `input` (and `tau`), builds the page (with the URDF `visuals` of the model's links)
/// and writes it to `output` atomically.
#[allow(clippy::too_many_arguments)]
pub fn write_page(
    model: &Model,
    model_name: &str,
    visuals: Vec<Visual>,
    input: &Path,
    tau: Option<&Path>,
    output: &Path,
    fps: f64,
    title: Option<String>,
) -> CliResult<Written> {
    write_page_with(
        model, model_name, visuals, input, tau, output, fps, title, None,
    )
}

/// [`write_page`] with contact-force arrows (`contacts`: the contacts and whether the QP
/// chooses the forces).
#[allow(clippy::too_many_arguments)]
pub fn write_page_with(
    model: &Model,
    model_name: &str,
    visuals: Vec<Visual>,
    input: &Path,
    tau: Option<&Path>,
    output: &Path,
    fps: f64,
    title: Option<String>,
    contacts: Option<(&Contacts, bool)>,
) -> CliResult<Written> {
    let start = Instant::now();
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(CliError::new(format!(
            "--fps: {fps} is not a number of frames per second in (0, 1000]"
        )));
    }
    let input_name = input_display_name(input);
    let trajectory = read_trajectory(input)?;
    let tau_file = match tau {
        Some(path) => Some((input_display_name(path), read_trajectory(path)?)),
        None => None,
    };
    let tau_table = tau_file.as_ref().map(|(name, t)| table(name, t));
    let arrows = match contacts {
        Some((c, qp)) => Some(contact_arrows(
            model,
            model_name,
            &input_name,
            &trajectory,
            c,
            qp,
        )?),
        None => None,
    };
    let options = Options {
        fps,
        title,
        model_name: model_name.to_string(),
        visuals,
        arrows,
    };
    let page = animate::build(
        model,
        &table(&input_name, &trajectory),
        tau_table.as_ref(),
        &options,
    )
    .map_err(|e| CliError::new(e.to_string()))?;
    output::write_file(output, page.html.as_bytes())?;
    Ok(Written {
        shapes: page.shapes,
        bytes: page.html.len(),
        frames: page.frames,
        rows: page.rows,
        torques: page.torques,
        zmp: page.zmp,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Runs the command.
pub fn run(args: &AnimateArgs, global: &Global) -> CliResult {
    let loaded = args.model.load(global.quiet)?;
    require_dof(&loaded)?;
    let contacts = args.contacts.resolve(&loaded)?;
    let qp = args.distribution == DistributionArg::Qp;
    if qp {
        if contacts.is_none() {
            return Err(CliError::new(
                "--distribution qp needs --contacts (auto, or R_FOOT,L_FOOT)",
            ));
        }
        hoap3::contacts::FloatingSoles::of(&loaded.model).map_err(|e| {
            CliError::new(format!("--distribution qp: model \"{}\": {e}", loaded.name))
        })?;
    }
    // A URDF model's visuals (the model itself keeps none); a built-in model has none.
    let visuals = if hoap3::models::BUILTIN_NAMES.contains(&args.model.model.as_str()) {
        Vec::new()
    } else {
        let read =
            visual::read_file(&args.model.model).map_err(|e| CliError::new(e.to_string()))?;
        if !global.quiet {
            for w in &read.warnings {
                crate::stdio::eprint_line(&format!("warning: {}: {w}", args.model.model));
            }
        }
        read.visuals
    };
    let written = write_page_with(
        &loaded.model,
        &loaded.name,
        visuals,
        &args.input,
        args.tau.as_deref(),
        &args.output,
        args.fps,
        args.title.clone(),
        contacts.as_ref().map(|c| (c, qp)),
    )?;
    if !global.quiet {
        eprintln!("{}", summary(&args.output, &written));
    }
    Ok(0)
}

/// `motion.html: 612 kB, 949 frames of 3161 rows (torques from the RNEA, ZMP), 0.21 s`.
pub fn summary(output: &Path, w: &Written) -> String {
    let torques = match w.torques {
        Torques::None => "no torques",
        Torques::Given => "torques given",
        Torques::Rnea => "torques from the RNEA",
    };
    format!(
        "{}: {:.0} kB, {} frames of {} rows ({torques}{}{}), {:.2} s",
        output.display(),
        w.bytes as f64 / 1000.0,
        w.frames,
        w.rows,
        if w.zmp {
            ", ZMP and support polygon"
        } else {
            ""
        },
        match w.shapes {
            0 => String::new(),
            1 => ", 1 URDF shape".to_string(),
            k => format!(", {k} URDF shapes"),
        },
        w.seconds
    )
}

/// `rigidtree reproduce`'s pages: `walk.html` (hoap3-right) and `dance.html` (hoap3-upper)
/// from the `walk.csv` and `dance.csv` in `dir`, added to `files`.
pub fn reproduce_pages(dir: &Path, files: &mut Vec<String>, quiet: bool) -> CliResult<()> {
    for (name, model, title) in [
        ("walk", "hoap3-right", "HOAP-3 walk (rigidtree reproduce)"),
        ("dance", "hoap3-upper", "HOAP-3 dance (rigidtree reproduce)"),
    ] {
        let model_value =
            hoap3::models::builtin(model).map_err(|e| CliError::new(e.to_string()))?;
        let page = dir.join(format!("{name}.html"));
        let written = write_page(
            &model_value,
            model,
            Vec::new(),
            &dir.join(format!("{name}.csv")),
            None,
            &page,
            30.0,
            Some(title.to_string()),
        )?;
        if !quiet {
            eprintln!("reproduce: {}", summary(&page, &written));
        }
        files.push(format!("{name}.html"));
    }
    Ok(())
}

/// The contact forces of every row as arrows (world frame): per row the contact set (the list,
/// or the row's `contacts` field), `contact_inverse_dynamics` (or the HOAP-3 sole QP) on the
/// row's q, q̇, q̈; a 6D contact's arrow starts at its centre of pressure when it pushes, else at
/// the frame origin.
fn contact_arrows(
    model: &Model,
    model_name: &str,
    file: &str,
    t: &Trajectory,
    contacts: &Contacts,
    qp: bool,
) -> CliResult<Vec<Vec<Arrow>>> {
    use hoap3::contacts::{distribute_floating, load_transfer_weights, ContactParams};
    let rows = t.rows();
    let at = |r: usize| format!("{file}:{}", r + 2);
    let index = |names: Vec<String>| -> CliResult<Vec<usize>> {
        let mut missing = Vec::new();
        let found: Vec<usize> = names
            .iter()
            .filter_map(|n| {
                let i = t.column_index(n);
                if i.is_none() {
                    missing.push(format!("\"{n}\""));
                }
                i
            })
            .collect();
        if missing.is_empty() {
            Ok(found)
        } else {
            Err(CliError::new(format!(
                "--contacts: the contact forces need q̇ and q̈: {file}:1: missing columns {}",
                missing.join(", ")
            )))
        }
    };
    let prefixed = |q: &str, names: Vec<String>| -> Vec<String> {
        names.iter().map(|n| tc::column_name(q, n)).collect()
    };
    let cols = [
        index(prefixed(tc::Q, model.configuration_names()))?,
        index(prefixed(tc::QD, model.velocity_names()))?,
        index(prefixed(tc::QDD, model.velocity_names()))?,
    ];
    // The row's contact field.
    let fields: Vec<String> = match &contacts.frames {
        ContactFrames::List(frames) => vec![tc::contacts_field(frames); rows],
        ContactFrames::Auto => t.contacts.clone().ok_or_else(|| {
            CliError::new(format!(
                "--contacts auto: {file} has no \"{}\" column (name the frames instead: \
                 --contacts FRAME,FRAME)",
                tc::CONTACTS
            ))
        })?,
    };
    let soles = if qp {
        let mut soles = Vec::with_capacity(rows);
        for (r, f) in fields.iter().enumerate() {
            soles.push(hoap3::contacts::Contacts::parse(f).map_err(|e| {
                CliError::new(format!("{}: column \"{}\": {e}", at(r), tc::CONTACTS))
            })?);
        }
        soles
    } else {
        Vec::new()
    };
    let weights = load_transfer_weights(&soles);
    let params = ContactParams::default();
    let mut sets: std::collections::HashMap<&str, ContactSet> = std::collections::HashMap::new();
    let mut data = Data::new(model);
    let (mut x, width) = (
        [
            vec![0.0; model.nq()],
            vec![0.0; model.nv()],
            vec![0.0; model.nv()],
        ],
        t.columns.len(),
    );
    let mut out = Vec::with_capacity(rows);
    for r in 0..rows {
        for (buf, c) in x.iter_mut().zip(&cols) {
            for (v, &k) in buf.iter_mut().zip(c) {
                *v = t.data[r * width + k];
            }
        }
        model
            .check_configuration(&x[0])
            .map_err(|e| CliError::new(format!("{}: {e}", at(r))))?;
        let mut arrows = Vec::new();
        if qp {
            let d = distribute_floating(
                model, &mut data, &x[0], &x[1], &x[2], soles[r], weights[r], &params,
            )
            .map_err(|e| CliError::new(format!("{}: {e}", at(r))))?;
            for (s, on) in soles[r].on_ground().into_iter().enumerate() {
                if on {
                    arrows.push(arrow(
                        &d.sole_poses[s],
                        &d.wrenches[s].to_vector(),
                        ContactKind::SixD,
                    ));
                }
            }
        } else {
            let field = fields[r].as_str();
            if !sets.contains_key(field) {
                let names: Vec<&str> = tc::contact_frames(field).collect();
                if names.len() > MAX_ARROWS {
                    return Err(CliError::new(format!(
                        "{}: column \"{}\": {} contacts, at most {MAX_ARROWS} arrows are drawn",
                        at(r),
                        tc::CONTACTS,
                        names.len()
                    )));
                }
                let set = ContactSet::new(model, &names, contacts.kind)
                    .map_err(|e| {
                        CliError::new(format!(
                            "{}: column \"{}\": model \"{model_name}\": {e}",
                            at(r),
                            tc::CONTACTS
                        ))
                    })?
                    .with_tolerance(contacts.tolerance);
                sets.insert(field, set);
            }
            let set = &sets[field];
            let (_, lambda) = contact_inverse_dynamics(model, &mut data, &x[0], &x[1], &x[2], set)
                .map_err(|e| CliError::new(format!("{}: {e}", at(r))))?;
            let lambda = lambda.to_vec();
            for (c, contact) in set.contacts().iter().enumerate() {
                let pose = pose_of(model, &data, contact.location);
                let w = &lambda[set.rows_of(c)];
                let w6 = match contact.kind {
                    ContactKind::SixD => nalgebra::Vector6::from_column_slice(w),
                    ContactKind::ThreeD => nalgebra::Vector6::new(0.0, 0.0, 0.0, w[0], w[1], w[2]),
                };
                arrows.push(arrow(&pose, &w6, contact.kind));
            }
        }
        out.push(arrows);
    }
    Ok(out)
}

/// The arrow of a contact wrench `[n; f]` (contact frame at world pose `pose`): the force in the
/// world, from the centre of pressure of a 6D contact that pushes (`f_z > 0`), else from the
/// frame origin.
fn arrow(pose: &spatial::Pose, w: &nalgebra::Vector6<f64>, kind: ContactKind) -> Arrow {
    let f = Vector3::new(w[3], w[4], w[5]);
    let local = if kind == ContactKind::SixD && f.z > 0.0 {
        Vector3::new(-w[1] / f.z, w[0] / f.z, 0.0)
    } else {
        Vector3::zeros()
    };
    Arrow {
        origin: pose.transform_point(&local),
        force: pose.rotation * f,
    }
}
