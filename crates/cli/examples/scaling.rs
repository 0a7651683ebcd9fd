//! How the cost of one call grows with the number of bodies, 6 to 200 DoF, on three families of
//! trees: a serial chain, a humanoid-like tree (a trunk and four limbs whose length grows with n)
//! and a balanced binary tree. Times RNEA, CRBA (the mass matrix), FD-CRBA (RNEA for C, CRBA,
//! sparse LᵀDL, solve) and ABA on seeded random states; writes `docs/scaling.csv` and
//! `docs/scaling.svg`, prints a table, least-squares slopes and the DoF from which ABA is cheaper
//! than FD-CRBA in each family.
//!
//! Timing: one thread, one `Data` per model, states cycling over 64 random ones (q uniform in
//! ±π, q̇ and q̈ in ±1, τ = RNEA(q, q̇, q̈)). After a warm-up that also calibrates how many calls
//! fill a round, every pass gives every (model, algorithm) cell one round of ≈ `round-ms`: the
//! models in a fresh random order, the four algorithms of a model one after the other (order
//! rotated each pass), so slow phases of a shared machine spread over all cells and the
//! FD-CRBA / ABA ratio of a pass compares rounds run moments apart. Reported: the median over the
//! passes of this thread's CPU time per call (`CLOCK_THREAD_CPUTIME_ID`, which leaves out the
//! time the thread waited for a core); the CSV also keeps the median wall-clock time. With the
//! defaults the timing takes about 50 s.
//!
//! `cargo run --release -p rigidtree-cli --example scaling [-- --rounds 31 --round-ms 10
//!  --out-dir docs --png /tmp/scaling.png]`
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use spatial::model::{BodySpec, Joint, JointLimits, ModelBuilder};
use spatial::random::{random_inertia, Rng};
use spatial::{aba, crba, forward_dynamics_crba, rnea, Data, Model, Transform};
use std::fmt::Write as _;
use std::hint::black_box;
use std::time::{Duration, Instant};

const SWEEP: [usize; 12] = [6, 8, 12, 16, 23, 32, 48, 64, 96, 128, 160, 200];
const FAMILIES: [&str; 3] = ["chain", "humanoid", "binary"];
const FAMILY_LABELS: [&str; 3] = ["chain", "humanoid (trunk + 4 limbs)", "binary tree"];
const ALGOS: [&str; 4] = ["rnea", "crba", "fd-crba", "aba"];
const STATES: usize = 64;

// ---------------------------------------------------------------------------------------------
// Models

/// Parent of every body (`None`: the root), bodies numbered in the order they are added.
fn topology(family: &str, n: usize) -> Vec<Option<usize>> {
    match family {
        // Body i hangs from body i − 1.
        "chain" => (0..n).map(|i| i.checked_sub(1)).collect(),
        // Root = pelvis. A trunk of max(1, round(n/8)) bodies up from the pelvis; the other
        // bodies split as evenly as possible into two legs (from the pelvis) and two arms (from
        // the top of the trunk). 23 DoF: trunk 3, limbs 5 each.
        "humanoid" => {
            let trunk = ((n as f64 / 8.0).round() as usize).clamp(1, n);
            let rest = n - trunk;
            let mut parents: Vec<Option<usize>> = Vec::with_capacity(n);
            for i in 0..trunk {
                parents.push(i.checked_sub(1));
            }
            let top = trunk - 1;
            for limb in 0..4 {
                let len = rest / 4 + usize::from(limb < rest % 4);
                // legs 0 and 1 from the pelvis, arms 2 and 3 from the top of the trunk
                let mut p = if limb < 2 { None } else { Some(top) };
                for _ in 0..len {
                    parents.push(p);
                    p = Some(parents.len() - 1);
                }
            }
            parents
        }
        // A complete binary tree in heap order: with the root as heap node 1, body i is node
        // i + 2 and its parent node (i + 2) / 2; the root has two children, every body two.
        "binary" => (0..n)
            .map(|i| match (i + 2) / 2 {
                1 => None,
                h => Some(h - 2),
            })
            .collect(),
        _ => unreachable!(),
    }
}

/// A model of the given topology: revolute joints about x, y or z (drawn at random), link
/// offsets up to 0.15 m without rotation (as in `spatial::random::humanoid_tree`), random valid
/// inertias (`spatial::random::random_inertia`).
fn build(family: &str, n: usize, seed: u64) -> Model {
    let parents = topology(family, n);
    let mut rng = Rng::new(seed);
    let mut builder = ModelBuilder::new("base").root_inertia(random_inertia(&mut rng));
    for (i, p) in parents.iter().enumerate() {
        let mut axis = Vector3::zeros();
        axis[rng.below(3)] = 1.0;
        builder.push_body(BodySpec {
            name: format!("link{i}"),
            joint_name: format!("joint{i}"),
            joint: Joint::revolute(axis).expect("unit axis"),
            parent: p.map_or("base".to_string(), |p| format!("link{p}")),
            placement: Transform::new(Matrix3::identity(), rng.vector3(0.15)),
            inertia: random_inertia(&mut rng),
            limits: JointLimits::default(),
        });
    }
    builder.build().expect("a valid tree")
}

/// Counts that explain the costs: Σ depth = the nonzeros of H's lower triangle (diagonal
/// included) = the (body, ancestor-or-self) pairs CRBA visits; and the inner-loop updates of the
/// tree-sparse LᵀDL, Σ_k Σ_{i ancestor of k} depth(i).
fn counts(model: &Model) -> (usize, usize) {
    let n = model.dof();
    let nnz = (0..n).map(|i| model.depth(i)).sum();
    let mut ltdl = 0;
    for k in 0..n {
        let mut i = model.parent(k);
        while let Some(a) = i {
            ltdl += model.depth(a);
            i = model.parent(a);
        }
    }
    (nnz, ltdl)
}

// ---------------------------------------------------------------------------------------------
// Timing

#[path = "../src/clock.rs"]
mod clock;
use clock::{median, thread_cpu_ns};

struct Case {
    family: &'static str,
    n: usize,
    nnz: usize,
    ltdl: usize,
    model: Model,
    data: Data,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
}

impl Case {
    fn new(family: &'static str, n: usize, seed: u64) -> Case {
        let model = build(family, n, seed);
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed ^ 0x5eed);
        let pi = std::f64::consts::PI;
        let q: Vec<f64> = (0..STATES * n).map(|_| rng.range(-pi, pi)).collect();
        let qd = rng.vec(STATES * n, 1.0);
        let qdd = rng.vec(STATES * n, 1.0);
        let mut tau = vec![0.0; STATES * n];
        for k in 0..STATES {
            let r = k * n..(k + 1) * n;
            let t = rnea(
                &model,
                &mut data,
                &q[r.clone()],
                &qd[r.clone()],
                &qdd[r.clone()],
                None,
            );
            tau[r].copy_from_slice(t);
        }
        let (nnz, ltdl) = counts(&model);
        Case {
            family,
            n,
            nnz,
            ltdl,
            model,
            data,
            q,
            qd,
            qdd,
            tau,
        }
    }

    /// One call of algorithm `a` on state `k`.
    #[inline]
    fn call(&mut self, a: usize, k: usize) -> f64 {
        let r = k * self.n..(k + 1) * self.n;
        let (m, d) = (&self.model, &mut self.data);
        let (q, qd) = (&self.q[r.clone()], &self.qd[r.clone()]);
        match a {
            0 => rnea(m, d, q, qd, &self.qdd[r], None)[0],
            1 => crba(m, d, q)[(0, 0)],
            2 => forward_dynamics_crba(m, d, q, qd, &self.tau[r], None).expect("regular H")[0],
            _ => aba(m, d, q, qd, &self.tau[r], None).expect("regular H")[0],
        }
    }

    /// `calls` calls of `a` cycling over the states: (wall, thread CPU) ns per call.
    fn round(&mut self, a: usize, calls: usize) -> (f64, f64) {
        let mut sink = 0.0;
        let c0 = thread_cpu_ns();
        let t0 = Instant::now();
        let mut k = 0;
        for _ in 0..calls {
            sink += self.call(black_box(a), k);
            k += 1;
            if k == STATES {
                k = 0;
            }
        }
        let wall = t0.elapsed().as_nanos() as f64 / calls as f64;
        let cpu = (thread_cpu_ns() - c0) / calls as f64;
        black_box(sink);
        (wall, cpu)
    }

    /// The largest |q̈_FD-CRBA − q̈_ABA| / max(1, |q̈|) over the states (a sanity check).
    fn agreement(&mut self) -> f64 {
        let n = self.n;
        let mut worst: f64 = 0.0;
        for k in 0..STATES {
            let r = k * n..(k + 1) * n;
            let (q, qd, tau) = (
                &self.q[r.clone()],
                &self.qd[r.clone()],
                &self.tau[r.clone()],
            );
            let a = forward_dynamics_crba(&self.model, &mut self.data, q, qd, tau, None)
                .unwrap()
                .to_vec();
            let b = aba(&self.model, &mut self.data, q, qd, tau, None).unwrap();
            for (x, y) in a.iter().zip(b) {
                worst = worst.max((x - y).abs() / y.abs().max(1.0));
            }
        }
        worst
    }
}

// ---------------------------------------------------------------------------------------------
// Fits

/// Least squares `y ≈ X β` (columns of X given): β and R².
fn fit(columns: &[Vec<f64>], y: &[f64]) -> (Vec<f64>, f64) {
    let (rows, cols) = (y.len(), columns.len());
    let x = DMatrix::from_fn(rows, cols, |r, c| columns[c][r]);
    let b = DVector::from_column_slice(y);
    let beta = x.clone().svd(true, true).solve(&b, 1e-12).expect("svd");
    let resid = &b - &x * &beta;
    let mean = y.iter().sum::<f64>() / rows as f64;
    let total: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    (
        beta.iter().copied().collect(),
        1.0 - resid.norm_squared() / total,
    )
}

/// The DoF from which ABA stays cheaper than FD-CRBA, from the median per-pass ratios
/// `FD-CRBA / ABA` at the sweep points, interpolated in log–log around the last change of sign;
/// `None` if never, `Some(0.0)` if ABA is cheaper already at the smallest size.
fn crossover(n: &[f64], ratio: &[f64]) -> Option<f64> {
    let r: Vec<f64> = ratio.iter().map(|v| v.ln()).collect();
    let last_below = r.iter().rposition(|&v| v <= 0.0);
    match last_below {
        None => Some(0.0),
        Some(k) if k + 1 == r.len() => None,
        Some(k) => {
            let (x0, x1) = (n[k].ln(), n[k + 1].ln());
            let t = -r[k] / (r[k + 1] - r[k]);
            Some((x0 + t * (x1 - x0)).exp())
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Figure

const FONT: &str = "sans-serif";
const FAMILY_COLORS: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
];
const ALGO_COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(44, 160, 44),
];

fn register_fonts() {
    let font = epaint_default_fonts::UBUNTU_LIGHT;
    for family in ["sans-serif", "serif", "monospace"] {
        let _ = plotters::style::register_font(family, FontStyle::Normal, font);
    }
}

/// Results: `ns[case][algo]` and the cases' sizes.
struct Results<'a> {
    cases: &'a [Case],
    ns: &'a [[f64; 4]],
    crossovers: &'a [Option<f64>],
}

impl Results<'_> {
    fn series(&self, family: &str, a: usize, per_dof: bool) -> Vec<(f64, f64)> {
        self.cases
            .iter()
            .zip(self.ns)
            .filter(|(c, _)| c.family == family)
            .map(|(c, t)| {
                let d = if per_dof { c.n as f64 } else { 1.0 };
                (c.n as f64, t[a] / d)
            })
            .collect()
    }
}

/// 1, 2, 5 × 10^k within [lo, hi]; with more than 9 of them, only the powers of ten.
fn key_points(lo: f64, hi: f64) -> Vec<f64> {
    let mut v = Vec::new();
    let mut p = 10f64.powf(lo.log10().floor());
    while p <= hi {
        v.extend(
            [p, 2.0 * p, 5.0 * p]
                .into_iter()
                .filter(|x| (lo..=hi).contains(x)),
        );
        p *= 10.0;
    }
    if v.len() > 9 {
        v.retain(|x| (x.log10() - x.log10().round()).abs() < 1e-9);
    }
    v
}

fn log_tick(v: f64) -> String {
    if v >= 1e6 {
        format!("{}M", trim(v / 1e6))
    } else if v >= 1e3 {
        format!("{}k", trim(v / 1e3))
    } else {
        trim(v)
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

type Pts = Vec<(f64, f64)>;

#[allow(clippy::too_many_arguments)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    lines: &[(String, RGBColor, Pts)],
    guides: bool,
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 19))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(62)
        .build_cartesian_2d(
            (5.0f64..230.0)
                .log_scale()
                .with_key_points(vec![6.0, 10.0, 20.0, 50.0, 100.0, 200.0])
                .with_light_points(SWEEP.map(|n| n as f64)),
            (y0..y1).log_scale().with_key_points(key_points(y0, y1)),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("DoF (log)")
        .y_desc(y_desc)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(245, 245, 245))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_label_formatter(&|v| log_tick(*v))
        .y_label_formatter(&|v| log_tick(*v))
        .draw()
        .map_err(|e| e.to_string())?;
    if guides {
        // Dashed slopes 1 and 2 through the geometric mean of the 6-DoF values.
        let at6: Vec<f64> = lines
            .iter()
            .filter_map(|l| l.2.first().map(|p| p.1))
            .collect();
        let mid = (at6.iter().map(|v| v.ln()).sum::<f64>() / at6.len() as f64).exp();
        for (p, label) in [(1.0, "slope 1 (~ n)"), (2.0, "slope 2 (~ n²)")] {
            let pts: Pts = [6.0f64, 200.0]
                .iter()
                .map(|&x| (x, mid * (x / 6.0f64).powf(p)))
                .collect();
            let style = RGBColor(120, 120, 120).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
        }
    }
    for (label, color, pts) in lines {
        let c = *color;
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(2)));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, 14))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn bounds(lines: &[(String, RGBColor, Pts)]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (_, _, pts) in lines {
        for p in pts {
            lo = lo.min(p.1);
            hi = hi.max(p.1);
        }
    }
    (lo / 1.6, hi * 1.6)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, r: &Results) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let body = root
        .titled(
            "Cost per call against the number of bodies (one thread; median CPU time of interleaved rounds)",
            (FONT, 24),
        )
        .map_err(|e| e.to_string())?;
    let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
    // Row 1: one panel per algorithm, the three families.
    let names = ["RNEA", "CRBA (mass matrix)", "FD-CRBA (CRBA + LTDL)", "ABA"];
    for (a, area) in top.split_evenly((1, 4)).iter().enumerate() {
        let lines: Vec<(String, RGBColor, Pts)> = FAMILIES
            .iter()
            .zip(FAMILY_COLORS)
            .zip(FAMILY_LABELS)
            .map(|((f, c), label)| (label.to_string(), c, r.series(f, a, false)))
            .collect();
        let (y0, y1) = bounds(&lines);
        panel(
            area,
            names[a],
            "ns per call (log)",
            &lines,
            true,
            (y0, y1 * 4.0),
        )?;
    }
    // Row 2: one panel per family, the four algorithms, per DoF.
    for (fi, area) in bottom.split_evenly((1, 3)).iter().enumerate() {
        let f = FAMILIES[fi];
        let lines: Vec<(String, RGBColor, Pts)> = ALGOS
            .iter()
            .zip(ALGO_COLORS)
            .enumerate()
            .map(|(a, (name, c))| (name.to_string(), c, r.series(f, a, true)))
            .collect();
        let title = match r.crossovers[fi] {
            Some(x) if x < 6.0 => format!("{f}: ns per DoF (ABA cheaper than FD-CRBA from 6)"),
            Some(x) => format!("{f}: ns per DoF (ABA < FD-CRBA above {x:.0} DoF)"),
            None => format!("{f}: ns per DoF (FD-CRBA cheaper up to 200)"),
        };
        let (y0, y1) = bounds(&lines);
        panel(
            area,
            &title,
            "ns per call / DoF (log)",
            &lines,
            false,
            (y0, y1 * 2.5),
        )?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

const SIZE: (u32, u32) = (1800, 1000);

fn svg(r: &Results) -> Result<String, String> {
    let mut text = String::new();
    {
        let backend = SVGBackend::with_string(&mut text, SIZE);
        draw(backend.into_drawing_area(), r)?;
    }
    Ok(text)
}

fn png(r: &Results) -> Result<Vec<u8>, String> {
    let (w, h) = SIZE;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let backend = BitMapBackend::with_buffer(&mut rgb, (w, h));
        draw(backend.into_drawing_area(), r)?;
    }
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(bytes)
}

// ---------------------------------------------------------------------------------------------

fn main() {
    let mut rounds = 31usize;
    let mut round_ms = 10.0f64;
    let mut out_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs").to_string();
    let mut png_path: Option<String> = None;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next().cloned().unwrap_or_else(|| {
                eprintln!("{a}: a value is missing");
                std::process::exit(2)
            })
        };
        match a.as_str() {
            "--rounds" => rounds = value().parse().expect("--rounds N"),
            "--round-ms" => round_ms = value().parse().expect("--round-ms MS"),
            "--out-dir" => out_dir = value(),
            "--png" => png_path = Some(value()),
            _ => {
                eprintln!(
                    "usage: scaling [--rounds 31] [--round-ms 10] [--out-dir docs] [--png FILE]"
                );
                std::process::exit(2)
            }
        }
    }
    let rounds = rounds.max(1);
    let started = Instant::now();
    let cpu_name = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "?".into());
    let load = || {
        std::fs::read_to_string("/proc/loadavg")
            .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
            .unwrap_or_default()
    };
    println!(
        "{cpu_name}, {} logical CPU(s); load average before: {}",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        load()
    );

    let mut cases: Vec<Case> = Vec::new();
    for (fi, f) in FAMILIES.iter().enumerate() {
        for &n in &SWEEP {
            cases.push(Case::new(f, n, 1000 * fi as u64 + n as u64));
        }
    }
    let worst = cases.iter_mut().map(|c| c.agreement()).fold(0.0, f64::max);
    println!("FD-CRBA vs ABA on every state: max relative difference {worst:.1e}");
    assert!(worst < 1e-6, "FD-CRBA and ABA disagree");

    // Warm-up and calibration: calls per round of every cell.
    let round = Duration::from_secs_f64(round_ms * 1e-3);
    let cells: Vec<(usize, usize)> = (0..cases.len())
        .flat_map(|c| (0..ALGOS.len()).map(move |a| (c, a)))
        .collect();
    let mut calls = vec![0usize; cells.len()];
    for (ci, &(c, a)) in cells.iter().enumerate() {
        let t0 = Instant::now();
        let mut done = 0;
        while t0.elapsed() < round / 2 || done < 20 {
            cases[c].round(a, 10);
            done += 10;
        }
        let per_call = t0.elapsed().as_secs_f64() / done as f64;
        calls[ci] = ((round.as_secs_f64() / per_call) as usize).max(20);
    }
    // Interleaved rounds: each pass visits the models in a new random order and runs the four
    // algorithms of a model one after the other (in an order rotated each pass), so that the
    // FD-CRBA / ABA ratio of a pass compares two rounds run moments apart.
    let mut wall = vec![Vec::with_capacity(rounds); cells.len()];
    let mut cpu = vec![Vec::with_capacity(rounds); cells.len()];
    let mut ratio = vec![Vec::with_capacity(rounds); cases.len()];
    let mut rng = Rng::new(7);
    let mut order: Vec<usize> = (0..cases.len()).collect();
    for pass in 0..rounds {
        for i in (1..order.len()).rev() {
            order.swap(i, rng.below(i + 1));
        }
        for &c in &order {
            let mut this = [0.0; 4];
            for k in 0..ALGOS.len() {
                let a = (pass + k) % ALGOS.len();
                let ci = c * ALGOS.len() + a;
                debug_assert_eq!(cells[ci], (c, a));
                let (w, t) = cases[c].round(a, calls[ci]);
                wall[ci].push(w);
                cpu[ci].push(t);
                this[a] = t;
            }
            ratio[c].push(this[2] / this[3]);
        }
    }
    let ratio: Vec<f64> = ratio.into_iter().map(median).collect();
    let mut ns = vec![[0.0; 4]; cases.len()];
    let mut ns_wall = vec![[0.0; 4]; cases.len()];
    let mut spread = 0.0f64; // largest (max − min) / median of a cell's CPU rounds
    for (ci, &(c, a)) in cells.iter().enumerate() {
        ns[c][a] = median(cpu[ci].clone());
        ns_wall[c][a] = median(wall[ci].clone());
        let lo = cpu[ci].iter().cloned().fold(f64::INFINITY, f64::min);
        spread = spread.max((ns[c][a] - lo) / ns[c][a]);
    }
    let elapsed = started.elapsed().as_secs_f64();

    // Table.
    println!(
        "\n{rounds} interleaved rounds of ≈ {round_ms} ms per cell; median thread CPU time, ns per call \
         (largest gap between a median and its fastest round: {:.0} %)",
        spread * 100.0
    );
    println!(
        "{:<9} {:>4} {:>6} {:>8} {:>9} {:>9} {:>9} {:>9}   {:>7} {:>7} {:>7} {:>7}",
        "family",
        "dof",
        "nnz(H)",
        "ltdl",
        "rnea",
        "crba",
        "fd-crba",
        "aba",
        "rnea/n",
        "crba/n",
        "fd/n",
        "aba/n"
    );
    for (c, t) in cases.iter().zip(&ns) {
        let n = c.n as f64;
        println!(
            "{:<9} {:>4} {:>6} {:>8} {:>9.0} {:>9.0} {:>9.0} {:>9.0}   {:>7.1} {:>7.1} {:>7.1} {:>7.1}",
            c.family,
            c.n,
            c.nnz,
            c.ltdl,
            t[0],
            t[1],
            t[2],
            t[3],
            t[0] / n,
            t[1] / n,
            t[2] / n,
            t[3] / n
        );
    }

    // Fits.
    let col = |fam: Option<&str>, g: &dyn Fn(&Case, &[f64; 4]) -> f64| -> Vec<f64> {
        cases
            .iter()
            .zip(&ns)
            .filter(|(c, _)| match fam {
                None => true,
                Some(f) => c.family == f,
            })
            .map(|(c, t)| g(c, t))
            .collect()
    };
    let ones = |fam: Option<&str>| col(fam, &|_, _| 1.0);
    let dof = |fam: Option<&str>| col(fam, &|c, _| c.n as f64);
    let nnz = |fam: Option<&str>| col(fam, &|c, _| c.nnz as f64);
    let time = |fam: Option<&str>, a: usize| col(fam, &|_, t| t[a]);
    println!("\nLeast-squares fits of the ns per call, R² in brackets:");
    println!(
        "{:<9} {:>18} {:>18} {:>20}   growth exponent p (t ~ n^p, fit over n >= 32)",
        "family", "RNEA: ns per DoF", "ABA: ns per DoF", "CRBA: ns per nnz(H)"
    );
    println!(
        "{:<70} {:>6} {:>6} {:>8} {:>6}",
        "", "rnea", "crba", "fd-crba", "aba"
    );
    for fam in FAMILIES.map(Some).into_iter().chain([None]) {
        let (r, rr) = fit(&[ones(fam), dof(fam)], &time(fam, 0));
        let (b, br) = fit(&[ones(fam), dof(fam)], &time(fam, 3));
        let (z, zr) = fit(&[ones(fam), nnz(fam)], &time(fam, 1));
        let mut line = format!(
            "{:<9} {:>9.1} ({:.4}) {:>9.1} ({:.4}) {:>11.2} ({:.4})",
            fam.unwrap_or("all"),
            r[1],
            rr,
            b[1],
            br,
            z[1],
            zr
        );
        if fam.is_some() {
            let big = |g: &dyn Fn(&Case, &[f64; 4]) -> f64| -> Vec<f64> {
                cases
                    .iter()
                    .zip(&ns)
                    .filter(|(c, _)| Some(c.family) == fam && c.n >= 32)
                    .map(|(c, t)| g(c, t))
                    .collect()
            };
            let ln_n = big(&|c, _| (c.n as f64).ln());
            let one = big(&|_, _| 1.0);
            let _ = write!(line, "   ");
            for a in 0..4 {
                let (p, _) = fit(&[one.clone(), ln_n.clone()], &big(&|_, t| t[a].ln()));
                let w = if a == 2 { 8 } else { 6 };
                let _ = write!(line, " {:>w$.2}", p[1]);
            }
        }
        println!("{line}");
    }
    let (two, two_r) = fit(&[ones(None), dof(None), nnz(None)], &time(None, 1));
    println!(
        "CRBA, all families together: {:.0} + {:.1}·n + {:.2}·nnz(H) ns (R² {:.4})",
        two[0], two[1], two[2], two_r
    );
    let ltdl = col(None, &|c, _| c.ltdl as f64);
    let (fd, fd_r) = fit(&[ones(None), dof(None), nnz(None), ltdl], &time(None, 2));
    println!(
        "FD-CRBA, all families together: {:.0} + {:.1}·n + {:.2}·nnz(H) + {:.2}·ltdl ns (R² {:.4}), \
         ltdl = LTDL inner-loop updates = sum over bodies k and ancestors i of k of depth(i)",
        fd[0], fd[1], fd[2], fd[3], fd_r
    );

    // Crossovers.
    let mut crossovers = Vec::new();
    println!("\nFD-CRBA / ABA per call (median of the per-pass ratios) and the crossover:");
    for f in FAMILIES {
        let r: Vec<f64> = cases
            .iter()
            .zip(&ratio)
            .filter(|(c, _)| c.family == f)
            .map(|(_, r)| *r)
            .collect();
        let x = crossover(&dof(Some(f)), &r);
        let ratios: Vec<String> = r
            .iter()
            .zip(&SWEEP)
            .map(|(r, n)| format!("{n}:{r:.2}"))
            .collect();
        println!("  {f:<9} {}", ratios.join(" "));
        match x {
            Some(x) if x < 6.0 => println!("  {:<9} ABA is cheaper at every DoF of the sweep", ""),
            Some(x) => println!("  {:<9} ABA is cheaper from ≈ {x:.0} DoF on", ""),
            None => println!("  {:<9} FD-CRBA is cheaper up to 200 DoF", ""),
        }
        crossovers.push(x);
    }

    // Files.
    let mut csv =
        String::from("family,dof,algorithm,ns_per_call,ns_per_dof,nnz_h,ns_per_call_wall\n");
    for &(c, a) in &cells {
        let case = &cases[c];
        writeln!(
            csv,
            "{},{},{},{:.1},{:.2},{},{:.1}",
            case.family,
            case.n,
            ALGOS[a],
            ns[c][a],
            ns[c][a] / case.n as f64,
            case.nnz,
            ns_wall[c][a]
        )
        .unwrap();
    }
    std::fs::create_dir_all(&out_dir).expect("output directory");
    let csv_path = format!("{out_dir}/scaling.csv");
    std::fs::write(&csv_path, csv).expect("write the CSV");
    register_fonts();
    let results = Results {
        cases: &cases,
        ns: &ns,
        crossovers: &crossovers,
    };
    let svg_path = format!("{out_dir}/scaling.svg");
    std::fs::write(&svg_path, svg(&results).expect("draw the SVG")).expect("write the SVG");
    if let Some(p) = &png_path {
        std::fs::write(p, png(&results).expect("draw the PNG")).expect("write the PNG");
    }
    println!(
        "\nwrote {csv_path} and {svg_path}{}; timing {elapsed:.0} s, load average after: {}",
        png_path.map_or(String::new(), |p| format!(" and {p}")),
        load()
    );
}
