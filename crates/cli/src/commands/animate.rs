//! `rigidtree animate`: one self-contained HTML page that plays a trajectory in 3D.
//!
//! The page builder is the `rigidtree-animate` crate (shared with the Python module); this
//! command reads the files, runs it and writes the page atomically.
use super::Global;
use crate::error::{CliError, CliResult};
use crate::model_args::{require_dof, require_fixed_base, ModelArgs};
use crate::output;
use clap::Args;
use rigidtree_animate::{self as animate, Options, Table, Torques};
use rigidtree_trajectory::{input_display_name, read_trajectory, Trajectory};
use spatial::model::urdf::visual::{self, Visual};
use spatial::Model;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Write an HTML page that plays a trajectory in 3D.
///
/// Reads `q:<joint>` for every joint of the model (and, when present, `qd:`, `qdd:` for the ZMP
/// and the torques by RNEA, `tau:` for given torques; `time`; a `root` column fixes the tree per
/// row at that link or frame, as for `inverse`, and the motion is drawn in one world frame).
/// The page needs no network access: the player and the motion are inside it. A URDF model is
/// drawn with its `<visual>` boxes, cylinders and spheres where it has them.
#[derive(Args, Debug)]
pub struct AnimateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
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
    let options = Options {
        fps,
        title,
        model_name: model_name.to_string(),
        visuals,
        arrows: None,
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
    require_fixed_base(&loaded, "animate")?;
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
    let written = write_page(
        &loaded.model,
        &loaded.name,
        visuals,
        &args.input,
        args.tau.as_deref(),
        &args.output,
        args.fps,
        args.title.clone(),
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
