//! The streaming driver of `inverse`, `forward` and `validate`.
//!
//! A reader thread splits the input into raw chunks of rows (the CSV tokenizer of
//! [`rigidtree_trajectory`], sequential and cheap). Worker threads (one per rayon thread, so
//! `--threads` applies) each take a chunk, convert its numbers, run the dynamics row by row with
//! their own [`Data`] per model, and format the output rows of the chunk into bytes (the
//! contract's [`RowFormatter`]). This thread writes the chunks in input order and returns them to a fixed
//! pool of packets that the reader fills again: memory is bounded by the pool and does not grow
//! with the length of the file, and reading, computing and writing overlap.
//!
//! A `root` column names per row the link or frame the tree is fixed at: one re-rooted model
//! is built per distinct name, once, and its joints are mapped to the base model's by name
//! (outputs are always in the base model's joint order).
//!
//! A floating-base model (nq ≠ nv) reads `q:` with its nq configuration names (the free-flyer's
//! `<fj>:x … <fj>:qw` first) and `qd:`, `qdd:`, `tau:` with its nv velocity or effort names
//! (`<fj>:wx … vz`, `<fj>:nx … fz`); a base quaternion whose norm is off by more than
//! [`QUATERNION_TOLERANCE`] stops the run at its row. With contacts ([`Contacts`], a floating
//! base only) every row goes through `spatial::contact_dynamics` (forward) or
//! `spatial::contact_inverse_dynamics` (inverse), one call per row, and the contact forces follow
//! the results as `force:<frame>:<component>` columns.
use crate::error::{CliError, CliResult};
use crate::output::Output;
use crate::progress::Progress;
use crate::signal;
use rigidtree_trajectory::{
    self as tc, input_display_name, Chunk, Layout, OutputLayout, RawChunk, Request, RowFormatter,
    TrajectoryReader, TrajectoryWriter, Q, QD, QDD, TAU,
};
use spatial::batch::{self, Backend, ForwardMethod};
use spatial::model::configuration::QUATERNION_TOLERANCE;
use spatial::model::reroot::reroot;
use spatial::{
    aba, contact_dynamics, contact_inverse_dynamics, forward_dynamics_crba, rnea, ContactKind,
    ContactSet, Data, DynamicsError, Model,
};
use std::collections::{BTreeMap, HashMap};
use std::io::{Read, Write};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What to compute per row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// RNEA: τ from (q, q̇, q̈).
    Inverse,
    /// Forward dynamics: q̈ from (q, q̇, τ).
    Forward(ForwardMethod),
    /// RNEA, then CRBA and ABA forward dynamics on its τ, compared with the input q̈.
    Validate,
}

impl Op {
    /// The input quantities, in the order of the chunk's value buffers.
    fn inputs(self) -> [&'static str; 3] {
        match self {
            Op::Inverse | Op::Validate => [Q, QD, QDD],
            Op::Forward(_) => [Q, QD, TAU],
        }
    }

    /// The output quantity.
    fn output(self) -> &'static str {
        match self {
            Op::Inverse => TAU,
            Op::Forward(_) | Op::Validate => QDD,
        }
    }
}

/// A streaming job.
pub struct Job<'a> {
    /// The model (after --lock/--root/--gravity).
    pub model: &'a Model,
    /// Its name in messages.
    pub model_name: &'a str,
    /// Input path (`-` is standard input).
    pub input: &'a Path,
    /// Output path (`-` is standard output); `None` for validation.
    pub output: Option<&'a Path>,
    /// What to compute.
    pub op: Op,
    /// Unknown input columns are an error.
    pub strict: bool,
    /// Also write the input state (and the `root` column) after the results.
    pub with_state: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Rows per chunk (0: chosen from the row width).
    pub chunk_rows: usize,
}

/// Which frames the contacts hold.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ContactFrames {
    /// The same links or frames in every row (`--contacts R_FOOT,L_FOOT`).
    List(Vec<String>),
    /// Per row, the frames named by the `contacts` column (`--contacts auto`).
    Auto,
}

/// Contacts for `inverse` and `forward` on a floating-base model.
#[derive(Clone, Debug)]
pub struct Contacts {
    /// The frames held.
    pub frames: ContactFrames,
    /// 6D (a flat sole: `[n; f]`) or 3D (a point: `f`).
    pub kind: ContactKind,
    /// `inverse`: the largest contact-frame acceleration (m/s², rad/s²) accepted in the input
    /// motion (`ContactSet::with_tolerance`).
    pub tolerance: f64,
    /// `inverse --distribution qp`: the HOAP-3 soles' wrenches by the quadratic program of
    /// `hoap3::contacts` (`None`: the minimum-norm forces of `contact_inverse_dynamics`).
    pub qp: Option<QpParams>,
}

/// The sole-wrench distribution of `inverse --distribution qp` (`hoap3-floating` only).
#[derive(Clone, Debug)]
pub struct QpParams {
    /// Friction, pyramid, sole rectangle, weights, and whether an infeasible row is relaxed.
    pub params: hoap3::contacts::ContactParams,
}

/// The soles of the QP distribution, in column order (`[right, left]`).
const SOLES: [&str; 2] = ["R_FOOT", "L_FOOT"];
/// The constraint families a relaxed row may drop, in the order of the `relaxed:` columns.
const RELAXED: [hoap3::contacts::Constraint; 3] = [
    hoap3::contacts::Constraint::Unilateral,
    hoap3::contacts::Constraint::Friction,
    hoap3::contacts::Constraint::CentreOfPressure,
];

impl Contacts {
    /// The names of one contact's force components: `nx … fz` (6D) or `fx … fz` (3D).
    pub fn components(kind: ContactKind) -> &'static [&'static str] {
        match kind {
            ContactKind::SixD => &["nx", "ny", "nz", "fx", "fy", "fz"],
            ContactKind::ThreeD => &["fx", "fy", "fz"],
        }
    }
}

/// The quantity prefix of contact-force columns: `force:<frame>:<component>`.
pub const FORCE: &str = "force";

/// Per-joint statistics of |q̈_algorithm − q̈_input|.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DiffStats {
    /// Largest difference per joint (NaN if one was NaN).
    pub max: Vec<f64>,
    /// Sum of squared differences per joint.
    pub sum_sq: Vec<f64>,
    /// The input line of the largest difference per joint.
    pub max_line: Vec<u64>,
}

impl DiffStats {
    fn new(n: usize) -> DiffStats {
        DiffStats {
            max: vec![0.0; n],
            sum_sq: vec![0.0; n],
            max_line: vec![0; n],
        }
    }

    #[inline]
    fn add(&mut self, j: usize, d: f64, line: u64) {
        let d = d.abs();
        if d > self.max[j] || (d.is_nan() && !self.max[j].is_nan()) {
            self.max[j] = d;
            self.max_line[j] = line;
        }
        self.sum_sq[j] += d * d;
    }

    fn merge(&mut self, other: &DiffStats) {
        for j in 0..self.max.len() {
            let d = other.max[j];
            if d > self.max[j] || (d.is_nan() && !self.max[j].is_nan()) {
                self.max[j] = d;
                self.max_line[j] = other.max_line[j];
            }
            self.sum_sq[j] += other.sum_sq[j];
        }
    }

    fn reset(&mut self) {
        self.max.iter_mut().for_each(|x| *x = 0.0);
        self.sum_sq.iter_mut().for_each(|x| *x = 0.0);
        self.max_line.iter_mut().for_each(|x| *x = 0);
    }

    /// RMS per joint over `rows` rows.
    pub fn rms(&self, rows: u64) -> Vec<f64> {
        self.sum_sq
            .iter()
            .map(|s| {
                if rows > 0 {
                    (s / rows as f64).sqrt()
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The largest difference over all joints (NaN if any was NaN).
    pub fn overall_max(&self) -> f64 {
        self.max.iter().fold(0.0, |m: f64, &x| {
            if x.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.max(x)
            }
        })
    }
}

/// What a job did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Rows processed.
    pub rows: u64,
    /// The base model's joint names (the column order).
    pub joints: Vec<String>,
    /// `validate`: CRBA forward dynamics vs the input q̈.
    pub crba: DiffStats,
    /// `validate`: ABA vs the input q̈.
    pub aba: DiffStats,
    /// Distinct `root` values seen, with their row counts.
    pub roots: Vec<(String, u64)>,
    /// Wall time (s).
    pub seconds: f64,
}

/// One model the rows may use: the base model or a re-rooted copy.
struct Variant {
    model: Model,
    /// `to_base[k]`: the base model's index of this model's joint `k`.
    to_base: Vec<usize>,
    identity: bool,
}

/// The base model and its re-rooted copies, built on demand (shared by the workers).
struct RootSet {
    base: Model,
    model_name: String,
    variants: Vec<Arc<Variant>>,
    by_name: HashMap<String, usize>,
}

impl RootSet {
    fn new(base: &Model, model_name: &str) -> RootSet {
        let n = base.dof();
        RootSet {
            base: base.clone(),
            model_name: model_name.to_string(),
            variants: vec![Arc::new(Variant {
                model: base.clone(),
                to_base: (0..n).collect(),
                identity: true,
            })],
            by_name: HashMap::new(),
        }
    }

    /// The variant for a `root` value; `""` and the base model's own root are the base model.
    fn resolve(&mut self, name: &str) -> Result<usize, String> {
        let name = name.trim();
        if name.is_empty() || name == self.base.root_name() {
            return Ok(0);
        }
        if let Some(&i) = self.by_name.get(name) {
            return Ok(i);
        }
        if self.base.locate(name).is_none() {
            return Err(format!(
                "column \"root\": model \"{}\" has no link or frame \"{name}\"",
                self.model_name
            ));
        }
        let model = reroot(&self.base, name)
            .map_err(|e| format!("column \"root\": re-rooting at \"{name}\": {e}"))?;
        let mut to_base = Vec::with_capacity(model.dof());
        for joint in model.joint_names() {
            match self.base.joint_index(joint) {
                Some(i) => to_base.push(i),
                None => {
                    return Err(format!(
                        "column \"root\": re-rooting at \"{name}\" changed the joints (\"{joint}\")"
                    ))
                }
            }
        }
        if to_base.len() != self.base.dof() {
            return Err(format!(
                "column \"root\": re-rooting at \"{name}\" changed the number of joints"
            ));
        }
        let identity = to_base.iter().enumerate().all(|(k, &i)| k == i);
        self.variants.push(Arc::new(Variant {
            model,
            to_base,
            identity,
        }));
        let i = self.variants.len() - 1;
        self.by_name.insert(name.to_string(), i);
        Ok(i)
    }

    /// The roots used, with their row counts (`rows[v]` for variant `v`).
    fn names(&self, rows: &[u64]) -> Vec<(String, u64)> {
        let count = |v: usize| rows.get(v).copied().unwrap_or(0);
        let mut out = vec![(self.base.root_name().to_string(), count(0))];
        let mut named: Vec<(&String, &usize)> = self.by_name.iter().collect();
        named.sort_by_key(|(_, &i)| i);
        for (name, &i) in named {
            out.push((name.clone(), count(i)));
        }
        out.retain(|(_, rows)| *rows > 0);
        out
    }
}

/// A chunk on its way through the pipeline: reader → worker → writer → back to the pool.
struct Packet {
    seq: u64,
    raw: RawChunk,
    /// The formatted output rows.
    text: Vec<u8>,
    /// Rows computed (before the first bad row).
    rows: usize,
    /// The error at row `rows` (a parse error, an unknown root, a dynamics failure).
    error: Option<CliError>,
    crba: DiffStats,
    aba: DiffStats,
    /// Rows per variant id.
    variant_rows: Vec<u64>,
}

impl Packet {
    fn new(n: usize) -> Packet {
        Packet {
            seq: 0,
            raw: RawChunk::default(),
            text: Vec::new(),
            rows: 0,
            error: None,
            crba: DiffStats::new(n),
            aba: DiffStats::new(n),
            variant_rows: Vec::new(),
        }
    }
}

/// A worker thread's reusable state.
struct Worker {
    chunk: Chunk,
    /// Per distinct root of the chunk: its variant id and model.
    variant_of: Vec<(usize, Arc<Variant>)>,
    out: Vec<f64>,
    datas: Vec<Option<Data>>,
    gather: [Vec<f64>; 3],
    /// The contact sets of the `contacts` fields seen (`auto`), or why a field is refused.
    contact_sets: HashMap<String, Result<Arc<Resolved>, String>>,
    /// The contact forces of the chunk's rows (`rows × force width`).
    forces: Vec<f64>,
    /// Whole-chunk buffers of a re-rooted model (joint order of that model).
    gather_rows: [Vec<f64>; 3],
    result_rows: Vec<f64>,
    /// The models of a chunk: variant id, model, its rows.
    groups: Vec<(usize, Arc<Variant>, Vec<usize>)>,
    tau: Vec<f64>,
    /// Formats the output rows (`None` when nothing is written).
    format: Option<RowFormatter>,
}

/// A contact set for the frames of one `contacts` field, with where each contact's force goes
/// in the row's force block.
struct Resolved {
    set: ContactSet,
    /// Per contact of the set, the offset of its first component in the force block.
    slots: Vec<usize>,
}

/// The QP distribution of a job: per input row (by line) the soles on the ground and their
/// load-transfer weights (which depend on the whole contact sequence).
struct SharedQp {
    params: hoap3::contacts::ContactParams,
    /// The largest sole acceleration accepted (m/s², rad/s²).
    tolerance: f64,
    /// The 1-based input line of every row (increasing), to find a row's index.
    lines: Vec<u64>,
    soles: Vec<hoap3::contacts::Contacts>,
    weights: Vec<[f64; 2]>,
    /// `--contacts LIST`: the same soles and unit weights in every row.
    fixed: Option<hoap3::contacts::Contacts>,
}

impl SharedQp {
    /// The soles and weights of the row at input line `line`.
    fn row(&self, line: u64) -> Option<(hoap3::contacts::Contacts, [f64; 2])> {
        if let Some(soles) = self.fixed {
            return Some((soles, [1.0, 1.0]));
        }
        let k = self.lines.binary_search(&line).ok()?;
        Some((self.soles[k], self.weights[k]))
    }

    /// Whether infeasible rows are relaxed (and flagged in `relaxed:` columns).
    fn relax(&self) -> bool {
        self.params.on_infeasible == hoap3::contacts::OnInfeasible::Relax
    }
}

/// The contacts of a job, shared by the workers.
struct SharedContacts {
    kind: ContactKind,
    /// The consistency tolerance of `contact_inverse_dynamics`.
    tolerance: f64,
    /// The set of every row (`--contacts LIST`); `None` with `auto`.
    fixed: Option<Arc<Resolved>>,
    /// The frames with force columns, in column order.
    frames: Vec<String>,
    /// `--distribution qp`.
    qp: Option<SharedQp>,
    /// The output groups after the results: `force` (and with the QP `normal`, `cop`,
    /// `relaxed`), with their coordinate names.
    groups: Vec<(&'static str, Vec<String>)>,
}

impl SharedContacts {
    /// Values per row of the block after the results (every group of [`Self::groups`]).
    fn width(&self) -> usize {
        self.groups.iter().map(|(_, names)| names.len()).sum()
    }

    fn new(
        kind: ContactKind,
        tolerance: f64,
        fixed: Option<Arc<Resolved>>,
        frames: Vec<String>,
        qp: Option<SharedQp>,
    ) -> SharedContacts {
        let components = Contacts::components(kind);
        let mut groups = vec![(
            FORCE,
            frames
                .iter()
                .flat_map(|f| components.iter().map(move |x| format!("{f}:{x}")))
                .collect::<Vec<String>>(),
        )];
        if let Some(qp) = &qp {
            groups.push(("normal", SOLES.iter().map(|s| s.to_string()).collect()));
            groups.push((
                "cop",
                SOLES
                    .iter()
                    .flat_map(|s| [format!("{s}:x"), format!("{s}:y")])
                    .collect(),
            ));
            if qp.relax() {
                groups.push((
                    "relaxed",
                    RELAXED.iter().map(|c| c.name().to_string()).collect(),
                ));
            }
        }
        SharedContacts {
            kind,
            tolerance,
            fixed,
            frames,
            qp,
            groups,
        }
    }

    /// The contact set of a `contacts` field (`auto`).
    fn resolve(&self, model: &Model, model_name: &str, field: &str) -> Result<Resolved, String> {
        let names: Vec<&str> = tc::contact_frames(field).collect();
        let mut slots = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            if name.is_empty() {
                return Err(format!(
                    "column \"contacts\": empty frame name in \"{field}\""
                ));
            }
            if names[..k].contains(name) {
                return Err(format!(
                    "column \"contacts\": frame \"{name}\" listed twice in \"{field}\""
                ));
            }
            if model.locate(name).is_none() {
                return Err(format!(
                    "column \"contacts\": model \"{model_name}\" has no link or frame \"{name}\""
                ));
            }
            match self.frames.iter().position(|f| f == name) {
                Some(i) => slots.push(i * self.kind.dim()),
                None => return Err(format!("internal: frame \"{name}\" has no force columns")),
            }
        }
        let set = ContactSet::new(model, &names, self.kind)
            .map_err(|e| e.to_string())?
            .with_tolerance(self.tolerance);
        Ok(Resolved { set, slots })
    }
}

/// Everything a worker needs, shared read-only.
struct Shared {
    op: Op,
    /// nv: the width of q̇, q̈, τ (and of a fixed base's q).
    n: usize,
    /// nq: the width of q.
    nq: usize,
    /// The free-flyer's joint name (a floating base: its quaternion is checked per row).
    floating: Option<String>,
    /// Contacts (a floating base only).
    contacts: Option<SharedContacts>,
    model_name: String,
    file: String,
    layout: Layout,
    /// Output columns after the results: the input state (and the root column).
    with_state: bool,
    /// The result column names (`tau:<joint>` or `qdd:<joint>`, base model order).
    columns: Vec<String>,
    /// The output's columns (`None` for validation, which writes nothing).
    output: Option<OutputLayout>,
    base: Arc<Variant>,
}

impl Worker {
    fn new(layout: &Layout, nq: usize, n: usize, output: Option<&OutputLayout>) -> Worker {
        Worker {
            chunk: Chunk::new(layout, 0),
            variant_of: Vec::new(),
            out: Vec::new(),
            datas: Vec::new(),
            gather: [vec![0.0; nq], vec![0.0; n], vec![0.0; n]],
            contact_sets: HashMap::new(),
            forces: Vec::new(),
            gather_rows: [Vec::new(), Vec::new(), Vec::new()],
            result_rows: Vec::new(),
            groups: Vec::new(),
            tau: vec![0.0; n],
            format: output.cloned().map(RowFormatter::new),
        }
    }

    /// Parses, resolves the roots, computes and formats one packet.
    fn process(&mut self, p: &mut Packet, sh: &Shared, roots: &Mutex<RootSet>) {
        p.error = None;
        p.text.clear();
        p.variant_rows.clear();
        p.rows = match p.raw.parse(&sh.layout, &mut self.chunk) {
            Ok(rows) => rows,
            Err(e) => {
                p.error = Some(e.into());
                self.chunk.rows()
            }
        };
        self.resolve(p, sh, roots);
        if let Some(joint) = &sh.floating {
            self.check_quaternions(p, sh, joint);
        }
        self.compute(p, sh);
        self.format(p, sh);
    }

    /// Maps the chunk's roots to models (building new ones); an unknown root cuts `rows`.
    fn resolve(&mut self, p: &mut Packet, sh: &Shared, roots: &Mutex<RootSet>) {
        self.variant_of.clear();
        let names = self.chunk.root_names();
        if names.is_empty() {
            p.variant_rows.push(p.rows as u64);
            return;
        }
        let index = self.chunk.root_indices();
        {
            let mut set = match roots.lock() {
                Ok(set) => set,
                Err(poisoned) => poisoned.into_inner(),
            };
            for (k, name) in names.iter().enumerate() {
                match set.resolve(name) {
                    Ok(v) => self.variant_of.push((v, Arc::clone(&set.variants[v]))),
                    Err(message) => {
                        self.variant_of.push((0, Arc::clone(&sh.base)));
                        if let Some(row) = index.iter().position(|&i| i as usize == k) {
                            if row < p.rows {
                                p.rows = row;
                                p.error = Some(CliError::new(format!(
                                    "{}:{}: {message}",
                                    sh.file,
                                    self.chunk.line(row)
                                )));
                            }
                        }
                    }
                }
            }
        }
        for &i in &index[..p.rows] {
            let v = self.variant_of[i as usize].0;
            if p.variant_rows.len() <= v {
                p.variant_rows.resize(v + 1, 0);
            }
            p.variant_rows[v] += 1;
        }
    }

    /// A floating base: the first row whose base quaternion is not of unit norm (within
    /// [`QUATERNION_TOLERANCE`]) cuts `rows`.
    fn check_quaternions(&mut self, p: &mut Packet, sh: &Shared, joint: &str) {
        let q = self.chunk.values(0);
        for r in 0..p.rows {
            let x = &q[r * sh.nq + 3..r * sh.nq + 7];
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > QUATERNION_TOLERANCE || norm.is_nan() {
                p.rows = r;
                p.error = Some(CliError::new(format!(
                    "{}:{}: columns \"q:{joint}:qx\" … \"q:{joint}:qw\": the base quaternion \
                     ({}, {}, {}, {}) has norm {norm}, not 1 (within {QUATERNION_TOLERANCE:e}); \
                     normalise it",
                    sh.file,
                    self.chunk.line(r),
                    x[0],
                    x[1],
                    x[2],
                    x[3]
                )));
                return;
            }
        }
    }

    fn compute(&mut self, p: &mut Packet, sh: &Shared) {
        p.crba.reset();
        p.aba.reset();
        if let Some(contacts) = &sh.contacts {
            self.contact_rows(p, sh, contacts);
        } else if sh.op == Op::Validate {
            self.validate_rows(p, sh);
        } else {
            self.out.clear();
            self.out.resize(p.rows * sh.n, 0.0);
            if p.rows > 0 {
                self.compute_batch(p, sh);
            }
        }
    }

    /// `validate`, row by row with single calls: τ = RNEA(q, q̇, q̈), then q̈ by CRBA + LᵀDL
    /// and by ABA from that τ, compared with the input q̈.
    #[allow(clippy::needless_range_loop)] // rows index several buffers at once
    fn validate_rows(&mut self, p: &mut Packet, sh: &Shared) {
        let (n, nq) = (sh.n, sh.nq);
        let rows = p.rows;
        let roots = self.chunk.root_indices();
        for r in 0..rows {
            let (vi, var) = if self.variant_of.is_empty() {
                (0, &sh.base)
            } else {
                let (vi, var) = &self.variant_of[roots[r] as usize];
                (*vi, var)
            };
            if self.datas.len() <= vi {
                self.datas.resize_with(vi + 1, || None);
            }
            let data = self.datas[vi].get_or_insert_with(|| Data::new(&var.model));
            let x = [
                &self.chunk.values(0)[r * nq..(r + 1) * nq],
                &self.chunk.values(1)[r * n..(r + 1) * n],
                &self.chunk.values(2)[r * n..(r + 1) * n],
            ];
            let x: [&[f64]; 3] = if var.identity {
                x
            } else {
                for (g, xi) in self.gather.iter_mut().zip(x) {
                    for (k, &b) in var.to_base.iter().enumerate() {
                        g[k] = xi[b];
                    }
                }
                [&self.gather[0], &self.gather[1], &self.gather[2]]
            };
            let m = &var.model;
            let line = self.chunk.line(r);
            self.tau
                .copy_from_slice(rnea(m, data, x[0], x[1], x[2], None));
            // A value that overflows (huge velocities, say) is an input error, as in
            // `inverse` and `forward`, not a failed validation.
            let not_finite = |what: &str, quantity: &str, values: &[f64]| {
                values.iter().position(|v| !v.is_finite()).map(|k| {
                    let column = &sh.columns[var.to_base[k]];
                    let joint = column.strip_prefix("qdd:").unwrap_or(column);
                    format!(
                        "{what} \"{quantity}:{joint}\" is not finite ({})",
                        values[k]
                    )
                })
            };
            let (crba_stats, aba_stats) = (&mut p.crba, &mut p.aba);
            let result: Result<(), String> = match not_finite("the RNEA torque", "tau", &self.tau) {
                Some(message) => Err(message),
                None => forward_dynamics_crba(m, data, x[0], x[1], &self.tau, None)
                    .map_err(|e: DynamicsError| e.to_string())
                    .and_then(|qdd| match not_finite("the CRBA result", "qdd", qdd) {
                        Some(message) => Err(message),
                        None => {
                            for (k, &b) in var.to_base.iter().enumerate() {
                                crba_stats.add(b, qdd[k] - x[2][k], line);
                            }
                            Ok(())
                        }
                    })
                    .and_then(|()| {
                        let qdd =
                            aba(m, data, x[0], x[1], &self.tau, None).map_err(|e| e.to_string())?;
                        if let Some(message) = not_finite("the ABA result", "qdd", qdd) {
                            return Err(message);
                        }
                        for (k, &b) in var.to_base.iter().enumerate() {
                            aba_stats.add(b, qdd[k] - x[2][k], line);
                        }
                        Ok(())
                    }),
            };
            if let Err(e) = result {
                p.rows = r;
                p.error = Some(CliError::new(format!(
                    "{}:{}: {e}",
                    sh.file,
                    self.chunk.line(r)
                )));
                break;
            }
        }
    }

    /// `inverse` and `forward`: the rows of the chunk go through `spatial::batch` (its
    /// parallel, SIMD-lane path), one call per model used in the chunk (rows gathered into that
    /// model's joint order and scattered back).
    fn compute_batch(&mut self, p: &mut Packet, sh: &Shared) {
        let (n, nq) = (sh.n, sh.nq);
        let rows = p.rows;
        // The models used, with their rows.
        self.groups.clear();
        if self.variant_of.is_empty() {
            self.groups.push((0, Arc::clone(&sh.base), Vec::new()));
        } else {
            let index = self.chunk.root_indices();
            for (r, &i) in index[..rows].iter().enumerate() {
                let (vi, var) = &self.variant_of[i as usize];
                match self.groups.iter_mut().find(|g| g.0 == *vi) {
                    Some(g) => g.2.push(r),
                    None => self.groups.push((*vi, Arc::clone(var), vec![r])),
                }
            }
        }
        let mut cut: Option<(usize, String)> = None;
        for (_, var, members) in &self.groups {
            // All rows in order in the base model's joint order: no copies.
            let direct = var.identity && (self.variant_of.is_empty() || members.len() == rows);
            let count = if direct { rows } else { members.len() };
            let len = count * n;
            if !direct {
                for (g, k) in self.gather_rows.iter_mut().zip(0..3) {
                    let x = self.chunk.values(k);
                    g.clear();
                    g.resize(len, 0.0);
                    for (j, &r) in members.iter().enumerate() {
                        let (src, dst) = (&x[r * n..(r + 1) * n], &mut g[j * n..(j + 1) * n]);
                        for (d, &b) in dst.iter_mut().zip(&var.to_base) {
                            *d = src[b];
                        }
                    }
                }
                self.result_rows.clear();
                self.result_rows.resize(len, 0.0);
            }
            let inputs: [&[f64]; 3] = if direct {
                // Only the base model is direct: q is nq wide (a floating base; else nq = n).
                [
                    &self.chunk.values(0)[..count * nq],
                    &self.chunk.values(1)[..len],
                    &self.chunk.values(2)[..len],
                ]
            } else {
                [
                    &self.gather_rows[0],
                    &self.gather_rows[1],
                    &self.gather_rows[2],
                ]
            };
            let result = if direct {
                &mut self.out[..len]
            } else {
                &mut self.result_rows[..]
            };
            let m = &var.model;
            let outcome = match sh.op {
                Op::Inverse => {
                    batch::inverse_dynamics_batch(
                        m,
                        Backend::Auto,
                        inputs[0],
                        inputs[1],
                        inputs[2],
                        result,
                    );
                    Ok(())
                }
                Op::Forward(method) => batch::forward_dynamics_batch(
                    m,
                    Backend::Auto,
                    method,
                    inputs[0],
                    inputs[1],
                    inputs[2],
                    result,
                ),
                Op::Validate => Ok(()),
            };
            let good = match &outcome {
                Ok(()) => count,
                Err(e) => e.sample,
            };
            if !direct {
                for (j, &r) in members[..good].iter().enumerate() {
                    let (src, dst) = (
                        &self.result_rows[j * n..(j + 1) * n],
                        &mut self.out[r * n..(r + 1) * n],
                    );
                    for (&v, &b) in src.iter().zip(&var.to_base) {
                        dst[b] = v;
                    }
                }
            }
            if let Err(e) = outcome {
                let row = if direct { e.sample } else { members[e.sample] };
                let earlier = match &cut {
                    Some((r, _)) => row < *r,
                    None => true,
                };
                if earlier {
                    cut = Some((row, e.error.to_string()));
                }
            }
        }
        if let Some((row, message)) = cut {
            if row < p.rows {
                p.rows = row;
                p.error = Some(CliError::new(format!(
                    "{}:{}: {message}",
                    sh.file,
                    self.chunk.line(row)
                )));
            }
        }
    }

    /// Formats rows `0..rows` into the packet's text; a non-finite result cuts `rows`.
    fn format(&mut self, p: &mut Packet, sh: &Shared) {
        let Some(format) = &mut self.format else {
            return;
        };
        let (n, nq) = (sh.n, sh.nq);
        let m = sh.contacts.as_ref().map_or(0, SharedContacts::width);
        let chunk = &self.chunk;
        let time = chunk.time();
        let with_contacts = format.layout().has_contacts();
        let mut values: [&[f64]; 8] = [&[]; 8];
        for r in 0..p.rows {
            let mut k = 0;
            values[k] = &self.out[r * n..(r + 1) * n];
            k += 1;
            if let Some(contacts) = &sh.contacts {
                let mut rest = &self.forces[r * m..(r + 1) * m];
                for (_, names) in &contacts.groups {
                    let (group, tail) = rest.split_at(names.len());
                    values[k] = group;
                    k += 1;
                    rest = tail;
                }
            }
            if sh.with_state {
                values[k] = &chunk.values(0)[r * nq..(r + 1) * nq];
                values[k + 1] = &chunk.values(1)[r * n..(r + 1) * n];
                values[k + 2] = &chunk.values(2)[r * n..(r + 1) * n];
                k += 3;
            }
            let contacts = if with_contacts {
                chunk.contacts(r)
            } else {
                None
            };
            let written = format.format_row_with_contacts(
                &mut p.text,
                time.map(|t| t[r]),
                chunk.root(r),
                contacts,
                &values[..k],
            );
            if let Err(bad) = written {
                // Only results can be non-finite: the reader refuses non-finite inputs.
                let column = format
                    .layout()
                    .header()
                    .get(bad.column)
                    .map_or_else(String::new, |c| (*c).to_string());
                p.rows = r;
                p.error = Some(CliError::new(format!(
                    "{}:{}: the result {:?} is not finite ({})",
                    sh.file,
                    chunk.line(r),
                    column,
                    bad.value
                )));
                return;
            }
        }
    }

    /// `--contacts`: row by row, `contact_dynamics` (forward) or `contact_inverse_dynamics`
    /// (inverse) with the set of the row; the forces go to their frames' columns (zero for a
    /// frame not in contact in that row).
    fn contact_rows(&mut self, p: &mut Packet, sh: &Shared, contacts: &SharedContacts) {
        let (n, nq) = (sh.n, sh.nq);
        let m = contacts.width();
        let rows = p.rows;
        self.out.clear();
        self.out.resize(rows * n, 0.0);
        self.forces.clear();
        self.forces.resize(rows * m, 0.0);
        if self.datas.is_empty() {
            self.datas.push(None);
        }
        let model = &sh.base.model;
        let data = self.datas[0].get_or_insert_with(|| Data::new(model));
        if let Some(qp) = &contacts.qp {
            for r in 0..rows {
                let line = self.chunk.line(r);
                let q = &self.chunk.values(0)[r * nq..(r + 1) * nq];
                let qd = &self.chunk.values(1)[r * n..(r + 1) * n];
                let qdd = &self.chunk.values(2)[r * n..(r + 1) * n];
                let time = self.chunk.time().map(|t| t[r]);
                let outcome = qp_row(
                    model,
                    data,
                    qp,
                    line,
                    [q, qd, qdd],
                    &mut self.out[r * n..(r + 1) * n],
                    &mut self.forces[r * m..(r + 1) * m],
                );
                if let Err(message) = outcome {
                    let at = match time {
                        Some(t) => format!(" (t = {t} s)"),
                        None => String::new(),
                    };
                    p.rows = r;
                    p.error = Some(CliError::new(format!("{}:{line}{at}: {message}", sh.file)));
                    return;
                }
            }
            return;
        }
        for r in 0..rows {
            let resolved = match &contacts.fixed {
                Some(set) => Arc::clone(set),
                None => {
                    let field = self.chunk.contacts(r).unwrap_or("");
                    let entry = self
                        .contact_sets
                        .entry(field.to_string())
                        .or_insert_with(|| {
                            contacts.resolve(model, &sh.model_name, field).map(Arc::new)
                        });
                    match entry {
                        Ok(set) => Arc::clone(set),
                        Err(message) => {
                            p.rows = r;
                            p.error = Some(CliError::new(format!(
                                "{}:{}: {message}",
                                sh.file,
                                self.chunk.line(r)
                            )));
                            return;
                        }
                    }
                }
            };
            let q = &self.chunk.values(0)[r * nq..(r + 1) * nq];
            let qd = &self.chunk.values(1)[r * n..(r + 1) * n];
            let third = &self.chunk.values(2)[r * n..(r + 1) * n];
            let outcome = match sh.op {
                Op::Forward(_) => contact_dynamics(model, data, q, qd, third, &resolved.set),
                _ => contact_inverse_dynamics(model, data, q, qd, third, &resolved.set),
            };
            match outcome {
                Ok((result, lambda)) => {
                    self.out[r * n..(r + 1) * n].copy_from_slice(result);
                    let row = &mut self.forces[r * m..(r + 1) * m];
                    let dim = contacts.kind.dim();
                    for (c, &slot) in resolved.slots.iter().enumerate() {
                        row[slot..slot + dim].copy_from_slice(&lambda[c * dim..(c + 1) * dim]);
                    }
                }
                Err(e) => {
                    p.rows = r;
                    p.error = Some(CliError::new(format!(
                        "{}:{}: {}",
                        sh.file,
                        self.chunk.line(r),
                        contact_message(&e, &resolved.set)
                    )));
                    return;
                }
            }
        }
    }
}

/// One row of `inverse --distribution qp`: `hoap3::contacts::distribute_floating` with the
/// row's soles and weights; writes τ (nv) and the block `force` (12), `normal` (2), `cop` (4),
/// `relaxed` (3, with `--relax`). A sole without load has its centre of pressure written as 0.
fn qp_row(
    model: &Model,
    data: &mut Data,
    qp: &SharedQp,
    line: u64,
    x: [&[f64]; 3],
    tau: &mut [f64],
    block: &mut [f64],
) -> Result<(), String> {
    use hoap3::contacts::{distribute_floating, sole_motion};
    let (soles, weights) = qp
        .row(line)
        .ok_or_else(|| format!("internal: no contacts for line {line}"))?;
    let (_, acceleration) =
        sole_motion(model, data, x[0], x[1], x[2], soles).map_err(|e| e.to_string())?;
    if acceleration.is_nan() || acceleration > qp.tolerance {
        return Err(format!(
            "contacts \"{}\": the motion moves a sole on the ground (acceleration {acceleration:e}, \
             tolerance {:e}; see --contact-tolerance)",
            soles.field(),
            qp.tolerance
        ));
    }
    let dist = distribute_floating(model, data, x[0], x[1], x[2], soles, weights, &qp.params)
        .map_err(|e| match e {
            hoap3::contacts::ContactError::Infeasible { .. } if !qp.relax() => {
                format!("{e} (with --relax the row is solved without it and flagged)")
            }
            e => e.to_string(),
        })?;
    tau.copy_from_slice(&dist.tau);
    for s in 0..2 {
        let w = dist.wrenches[s].to_vector();
        block[s * 6..(s + 1) * 6].copy_from_slice(w.as_slice());
        block[12 + s] = dist.normal_force(s);
        let cop = dist.centre_of_pressure(s).unwrap_or([0.0, 0.0]);
        block[14 + 2 * s..16 + 2 * s].copy_from_slice(&cop);
    }
    if qp.relax() {
        for (k, c) in RELAXED.iter().enumerate() {
            block[18 + k] = f64::from(u8::from(dist.relaxed == Some(*c)));
        }
    }
    Ok(())
}

/// A contact call's error for the user: the residual of an inconsistent motion and the contact
/// set's frames where the engine's message does not name them.
fn contact_message(e: &DynamicsError, set: &ContactSet) -> String {
    let names: Vec<String> = set
        .contacts()
        .iter()
        .map(|c| format!("\"{}\"", c.name))
        .collect();
    match e {
        DynamicsError::UnbalancedBase { .. } => {
            format!("contacts [{}]: {e}", names.join(", "))
        }
        _ => e.to_string(),
    }
}

/// Counts the bytes read, for the progress bar.
struct Counting<R> {
    inner: R,
    count: Arc<AtomicU64>,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
}

/// What reaches the writer.
enum Msg {
    /// A processed packet.
    Done(Box<Packet>),
    /// The input ended after `seq` packets.
    End { seq: u64 },
    /// Reading failed after `seq` packets.
    Failed { seq: u64, error: CliError },
}

/// The input, counting the bytes read for the progress bar.
type Input = Counting<Box<dyn Read + Send>>;

/// Runs a job: a reader thread, worker threads, and this thread writing in order.
pub fn run(job: &Job) -> CliResult<Report> {
    run_with(job, None)
}

/// [`run`] with contacts (`inverse` and `forward` on a floating-base model): the results are
/// followed by the contact forces, `force:<frame>:<component>` for every frame that is in
/// contact in some row (`auto`: the frames of the `contacts` column in order of first
/// appearance, found by a first pass over the input; standard input is then read whole first).
pub fn run_with(job: &Job, contacts: Option<&Contacts>) -> CliResult<Report> {
    let started = Instant::now();
    let model = job.model;
    let (n, nq) = (model.nv(), model.nq());
    let joints: Vec<String> = model.velocity_names();
    let inputs = job.op.inputs();
    let input_names = inputs.map(|quantity| coordinate_names(model, quantity));
    let groups: Vec<(&str, &[String])> = inputs
        .iter()
        .zip(&input_names)
        .map(|(q, names)| (*q, &names[..]))
        .collect();
    let request = Request::with_names(&groups).strict(job.strict);
    let count = Arc::new(AtomicU64::new(0));
    // `--contacts auto` reads standard input whole, for the first pass.
    let buffered = match contacts {
        Some(c) if c.frames == ContactFrames::Auto && job.input == Path::new("-") => {
            let mut all = Vec::new();
            std::io::stdin()
                .lock()
                .read_to_end(&mut all)
                .map_err(|e| crate::error::io_error("<stdin>", "read error", e))?;
            Some(all)
        }
        _ => None,
    };
    let (reader, total) = open_input(job, &request, &count, buffered.clone())?;
    let layout = reader.layout().clone();
    let shared_contacts = match contacts {
        Some(c) => Some(prepare_contacts(job, c, &layout, buffered)?),
        None => None,
    };
    let (out_layout, mut output) = create_output(job, &layout, shared_contacts.as_ref())?;

    let fields = layout.field_count().max(1);
    let rows_per_chunk = if job.chunk_rows > 0 {
        job.chunk_rows
    } else {
        (65_536 / fields).clamp(16, 4096)
    };
    let workers = rayon::current_num_threads().max(1);
    let in_flight = 4 * workers + 2;

    let roots = Arc::new(Mutex::new(RootSet::new(model, job.model_name)));
    let base = Arc::clone(
        &roots
            .lock()
            .map_err(|_| CliError::new("internal: lock"))?
            .variants[0],
    );
    let shared = Arc::new(Shared {
        op: job.op,
        n,
        nq,
        floating: model.floating_joint_name().map(String::from),
        contacts: shared_contacts,
        model_name: job.model_name.to_string(),
        file: layout.file().to_string(),
        layout,
        with_state: job.with_state,
        columns: coordinate_names(model, job.op.output())
            .iter()
            .map(|j| tc::column_name(job.op.output(), j))
            .collect(),
        output: out_layout,
        base,
    });

    // The packets: pool → reader → workers → this thread → pool.
    let (pool_tx, pool_rx) = mpsc::channel::<Box<Packet>>();
    for _ in 0..in_flight {
        let _ = pool_tx.send(Box::new(Packet::new(n)));
    }
    let (work_tx, work_rx) = mpsc::channel::<Box<Packet>>();
    let (done_tx, done_rx) = mpsc::channel::<Msg>();
    let mut threads = vec![spawn_reader(
        reader,
        rows_per_chunk,
        pool_rx,
        work_tx,
        done_tx.clone(),
    )?];
    let work_rx = Arc::new(Mutex::new(work_rx));
    for k in 0..workers {
        threads.push(spawn_worker(
            k,
            Arc::clone(&work_rx),
            done_tx.clone(),
            Arc::clone(&shared),
            Arc::clone(&roots),
        )?);
    }
    drop(done_tx);

    let mut report = Report {
        joints,
        crba: DiffStats::new(n),
        aba: DiffStats::new(n),
        ..Report::default()
    };
    let mut progress = Progress::new(job.quiet, total);
    let variant_rows = write_in_order(
        job.op,
        &done_rx,
        &pool_tx,
        output.as_mut(),
        &mut report,
        &mut progress,
        &count,
    )?;
    progress.finish(report.rows);
    drop(pool_tx);
    for t in threads {
        let _ = t.join();
    }
    if let Some((out, _)) = output {
        out.commit()?;
    }
    let set = roots.lock().map_err(|_| CliError::new("internal: lock"))?;
    report.roots = set.names(&variant_rows);
    report.seconds = started.elapsed().as_secs_f64();
    Ok(report)
}

/// Opens the input (`-` is standard input) and reads its header against `request`; returns
/// the reader and the input's size in bytes when known.
fn open_input(
    job: &Job,
    request: &Request,
    count: &Arc<AtomicU64>,
    buffered: Option<Vec<u8>>,
) -> CliResult<(TrajectoryReader<Input>, Option<u64>)> {
    let name = input_display_name(job.input);
    let (input, total): (Box<dyn Read + Send>, Option<u64>) = if let Some(all) = buffered {
        let total = all.len() as u64;
        (Box::new(std::io::Cursor::new(all)), Some(total))
    } else if job.input == Path::new("-") {
        (Box::new(std::io::stdin()), None)
    } else {
        let file = std::fs::File::open(job.input).map_err(|e| {
            CliError::from(tc::Error::Io {
                file: name.clone(),
                action: "cannot open",
                source: e,
            })
        })?;
        let total = file.metadata().ok().map(|m| m.len());
        (Box::new(file), total)
    };
    let input = Counting {
        inner: input,
        count: Arc::clone(count),
    };
    Ok((TrajectoryReader::from_reader(input, &name, request)?, total))
}

/// Creates the output (if the job writes one) and writes its header: the results, then with
/// `--with-state` the input state (and the `root` column).
#[allow(clippy::type_complexity)]
fn create_output(
    job: &Job,
    layout: &Layout,
    contacts: Option<&SharedContacts>,
) -> CliResult<(Option<OutputLayout>, Option<(Output, String)>)> {
    let Some(path) = job.output else {
        return Ok((None, None));
    };
    let mut quantities = vec![job.op.output()];
    let mut names: Vec<Vec<String>> = vec![coordinate_names(job.model, job.op.output())];
    if let Some(c) = contacts {
        for (quantity, group) in &c.groups {
            quantities.push(quantity);
            names.push(group.clone());
        }
    }
    if job.with_state {
        for q in job.op.inputs() {
            quantities.push(q);
            names.push(coordinate_names(job.model, q));
        }
    }
    let groups: Vec<(&str, &[String])> = quantities
        .iter()
        .zip(&names)
        .map(|(q, n)| (*q, &n[..]))
        .collect();
    let out_layout = OutputLayout::with_names(&groups)
        .with_time(layout.has_time())
        .with_root(job.with_state && layout.has_root())
        .with_contacts(job.with_state && contacts.is_some() && layout.has_contacts());
    let out = Output::create(path)?;
    let out_name = out.name();
    let writer = TrajectoryWriter::new(out, &out_name, out_layout.clone())?;
    Ok((Some(out_layout), Some((writer.finish()?, out_name))))
}

/// The coordinate names of a quantity's columns (`<quantity>:<name>`): the model's
/// configuration names for `q`, its velocity names for `qd` and `qdd`, its effort names for
/// `tau` (all the joint names for a fixed base).
fn coordinate_names(model: &Model, quantity: &str) -> Vec<String> {
    match quantity {
        Q => model.configuration_names(),
        QD | QDD => model.velocity_names(),
        TAU => model.effort_names(),
        other => unreachable!("no coordinates for quantity {other:?}"),
    }
}

/// The contacts of a job: the set of `--contacts LIST`, or with `auto` the frames of the
/// `contacts` column (a first pass over the input, which also refuses an unknown frame at its
/// line before anything is written); with the QP, the soles and load-transfer weights of every
/// row.
fn prepare_contacts(
    job: &Job,
    contacts: &Contacts,
    layout: &Layout,
    buffered: Option<Vec<u8>>,
) -> CliResult<SharedContacts> {
    use hoap3::contacts::{load_transfer_weights, Contacts as Soles};
    let model = job.model;
    if let ContactFrames::List(frames) = &contacts.frames {
        let names: Vec<&str> = frames.iter().map(String::as_str).collect();
        if let Some(qp) = &contacts.qp {
            let soles = Soles::parse(&tc::contacts_field(&names))
                .map_err(|e| CliError::new(format!("--contacts: {e}")))?;
            let qp = SharedQp {
                params: qp.params,
                tolerance: contacts.tolerance,
                lines: Vec::new(),
                soles: Vec::new(),
                weights: Vec::new(),
                fixed: Some(soles),
            };
            let frames = SOLES.iter().map(|s| s.to_string()).collect();
            return Ok(SharedContacts::new(
                contacts.kind,
                contacts.tolerance,
                None,
                frames,
                Some(qp),
            ));
        }
        let set = ContactSet::new(model, &names, contacts.kind)
            .map_err(|e| CliError::new(format!("--contacts: {e}")))?
            .with_tolerance(contacts.tolerance);
        let dim = contacts.kind.dim();
        let slots = (0..frames.len()).map(|k| k * dim).collect();
        return Ok(SharedContacts::new(
            contacts.kind,
            contacts.tolerance,
            Some(Arc::new(Resolved { set, slots })),
            frames.clone(),
            None,
        ));
    }
    if !layout.has_contacts() {
        return Err(CliError::new(format!(
            "--contacts auto: {} has no \"{}\" column (name the frames instead: \
             --contacts FRAME,FRAME)",
            layout.file(),
            tc::CONTACTS
        )));
    }
    let name = input_display_name(job.input);
    let input: Box<dyn Read + Send> = match buffered {
        Some(all) => Box::new(std::io::Cursor::new(all)),
        None => Box::new(std::fs::File::open(job.input).map_err(|e| {
            CliError::from(tc::Error::Io {
                file: name.clone(),
                action: "cannot open",
                source: e,
            })
        })?),
    };
    let none: [(&str, &[&str]); 0] = [];
    let mut reader = TrajectoryReader::from_reader(input, &name, &Request::with_names(&none))?;
    let mut chunk = reader.new_chunk(4096);
    let mut frames: Vec<String> = Vec::new();
    let mut seen: HashMap<String, Option<Soles>> = HashMap::new();
    let (mut lines, mut soles) = (Vec::new(), Vec::new());
    while reader.read_chunk(4096, &mut chunk)? > 0 {
        for r in 0..chunk.rows() {
            let field = chunk.contacts(r).unwrap_or("");
            let at = |message: String| {
                CliError::new(format!(
                    "{name}:{}: column \"{}\": {message}",
                    chunk.line(r),
                    tc::CONTACTS
                ))
            };
            if !seen.contains_key(field) {
                for frame in tc::contact_frames(field) {
                    if model.locate(frame).is_none() {
                        let hint = crate::model_args::frame_hint(model, frame);
                        return Err(at(format!(
                            "model \"{}\" has no link or frame \"{frame}\"{hint}",
                            job.model_name
                        )));
                    }
                    if !frame.is_empty() && !frames.iter().any(|f| f == frame) {
                        frames.push(frame.to_string());
                    }
                }
                let parsed = match &contacts.qp {
                    Some(_) => Some(Soles::parse(field).map_err(|e| at(e.to_string()))?),
                    None => None,
                };
                seen.insert(field.to_string(), parsed);
            }
            if let Some(Some(s)) = seen.get(field) {
                lines.push(chunk.line(r));
                soles.push(*s);
            }
        }
    }
    let qp = contacts.qp.as_ref().map(|qp| SharedQp {
        params: qp.params,
        tolerance: contacts.tolerance,
        weights: load_transfer_weights(&soles),
        lines,
        soles,
        fixed: None,
    });
    if qp.is_some() {
        frames = SOLES.iter().map(|s| s.to_string()).collect();
    }
    Ok(SharedContacts::new(
        contacts.kind,
        contacts.tolerance,
        None,
        frames,
        qp,
    ))
}

fn spawn_error(e: std::io::Error) -> CliError {
    CliError::new(format!("cannot start a thread: {e}"))
}

/// The reader thread: fills packets from the pool with raw rows and hands them to the workers.
fn spawn_reader(
    mut reader: TrajectoryReader<Input>,
    rows_per_chunk: usize,
    pool_rx: mpsc::Receiver<Box<Packet>>,
    work_tx: mpsc::Sender<Box<Packet>>,
    done_tx: mpsc::Sender<Msg>,
) -> CliResult<std::thread::JoinHandle<()>> {
    std::thread::Builder::new()
        .name("csv-reader".into())
        .spawn(move || {
            let mut seq = 0u64;
            loop {
                let Ok(mut packet) = pool_rx.recv() else {
                    return;
                };
                match reader.read_raw_chunk(rows_per_chunk, &mut packet.raw) {
                    Ok(0) => {
                        let _ = done_tx.send(Msg::End { seq });
                        return;
                    }
                    Ok(_) => {
                        packet.seq = seq;
                        seq += 1;
                        if work_tx.send(packet).is_err() {
                            return;
                        }
                    }
                    Err(e) => {
                        let _ = done_tx.send(Msg::Failed {
                            seq,
                            error: e.into(),
                        });
                        return;
                    }
                }
            }
        })
        .map_err(spawn_error)
}

/// Worker thread `k`: parses, computes and formats packets until the work channel closes.
fn spawn_worker(
    k: usize,
    work_rx: Arc<Mutex<mpsc::Receiver<Box<Packet>>>>,
    done_tx: mpsc::Sender<Msg>,
    shared: Arc<Shared>,
    roots: Arc<Mutex<RootSet>>,
) -> CliResult<std::thread::JoinHandle<()>> {
    std::thread::Builder::new()
        .name(format!("worker-{k}"))
        .spawn(move || {
            let mut worker =
                Worker::new(&shared.layout, shared.nq, shared.n, shared.output.as_ref());
            loop {
                let next = match work_rx.lock() {
                    Ok(rx) => rx.recv(),
                    Err(_) => return,
                };
                let Ok(mut packet) = next else {
                    return;
                };
                worker.process(&mut packet, &shared, &roots);
                if done_tx.send(Msg::Done(packet)).is_err() {
                    return;
                }
            }
        })
        .map_err(spawn_error)
}

/// This thread's part: writes the processed packets in input order, merges their statistics
/// into `report` and returns them to the pool, until the input ends or a packet carries an
/// error; returns the rows per model variant.
fn write_in_order(
    op: Op,
    done_rx: &mpsc::Receiver<Msg>,
    pool_tx: &mpsc::Sender<Box<Packet>>,
    mut output: Option<&mut (Output, String)>,
    report: &mut Report,
    progress: &mut Progress,
    count: &AtomicU64,
) -> CliResult<Vec<u64>> {
    let mut variant_rows: Vec<u64> = Vec::new();
    let mut pending: BTreeMap<u64, Box<Packet>> = BTreeMap::new();
    let mut next = 0u64;
    let mut end: Option<(u64, Option<CliError>)> = None;
    loop {
        // Write every packet that is next in order.
        while let Some(mut p) = pending.remove(&next) {
            report.rows += p.rows as u64;
            for (v, &c) in p.variant_rows.iter().enumerate() {
                if variant_rows.len() <= v {
                    variant_rows.resize(v + 1, 0);
                }
                variant_rows[v] += c;
            }
            if op == Op::Validate {
                report.crba.merge(&p.crba);
                report.aba.merge(&p.aba);
            }
            if let Some((out, out_name)) = output.as_deref_mut() {
                out.write_all(&p.text)
                    .map_err(|e| crate::error::io_error(out_name, "write error", e))?;
            }
            if let Some(e) = p.error.take() {
                return Err(e);
            }
            next += 1;
            let _ = pool_tx.send(p);
            progress.update(count.load(Ordering::Relaxed), report.rows);
        }
        if let Some((seq, error)) = &mut end {
            if next >= *seq {
                if let Some(e) = error.take() {
                    return Err(e);
                }
                return Ok(variant_rows);
            }
        }
        signal::check()?;
        match done_rx.recv_timeout(Duration::from_millis(50)) {
            Ok(Msg::Done(p)) => {
                pending.insert(p.seq, p);
            }
            Ok(Msg::End { seq }) => end = Some((seq, None)),
            Ok(Msg::Failed { seq, error }) => end = Some((seq, Some(error))),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => {
                return Err(CliError::new("internal: the worker threads stopped"));
            }
        }
    }
}
