//! Bytes → a random tree (`spatial::random::random_tree`), a sequence of transformations
//! (re-root at a link or frame, lock a set of joints at values, scale a link's inertia), then
//! every algorithm at a bounded random state.
//!
//! Checks: nothing panics; a transformation of an existing name succeeds and one of a missing
//! name, a repeated joint or a non-finite value fails with an error; the results are finite;
//! ABA(RNEA(q̈)) and the CRBA forward dynamics give back q̈ within a bound scaled by cond(H).
#![no_main]
use libfuzzer_sys::arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use spatial::model::{lock::lock, reroot::reroot};
use spatial::random::{random_tree, TreeOptions};
use spatial::{
    aba, center_of_mass, crba, forward_dynamics_crba, forward_kinematics, kinetic_energy, rnea,
    Data, Model,
};

/// A value in [−scale, scale] from 16 bits.
fn bounded(u: &mut Unstructured, scale: f64) -> Result<f64> {
    let v: i16 = u.arbitrary()?;
    Ok(f64::from(v) / 32768.0 * scale)
}

fn unit(u: &mut Unstructured) -> Result<f64> {
    let v: u8 = u.arbitrary()?;
    Ok(f64::from(v) / 255.0)
}

/// Every link and frame name of the model (root first).
fn names(model: &Model) -> Vec<String> {
    std::iter::once(model.root_name().to_string())
        .chain(model.bodies().iter().map(|b| b.name.clone()))
        .chain(model.frames().iter().map(|f| f.name.clone()))
        .collect()
}

fn transform(u: &mut Unstructured, model: Model, log: &mut Vec<String>) -> Result<Model> {
    Ok(match u.int_in_range(0..=2u8)? {
        0 => {
            let names = names(&model);
            let k = u.choose_index(names.len() + 1)?;
            let target = names.get(k).map(String::as_str).unwrap_or("no_such_link");
            log.push(format!("reroot(&model, {target:?})"));
            match reroot(&model, target) {
                Ok(m) => {
                    assert!(k < names.len(), "re-rooted at a missing name");
                    assert_eq!(m.dof(), model.dof());
                    assert_eq!(m.root_name(), target);
                    m
                }
                Err(e) => {
                    assert!(k == names.len(), "reroot at {target} failed: {e}");
                    model
                }
            }
        }
        1 => {
            let mut joints: Vec<(String, f64)> = Vec::new();
            for name in model.joint_names() {
                if u.ratio(1, 3)? {
                    joints.push((name.to_string(), bounded(u, 4.0)?));
                }
            }
            let bad = match u.int_in_range(0..=15u8)? {
                0 => {
                    joints.push(("no_such_joint".into(), 0.0));
                    true
                }
                1 if !joints.is_empty() => {
                    joints.push(joints[0].clone());
                    true
                }
                2 if !joints.is_empty() => {
                    joints[0].1 = f64::NAN;
                    true
                }
                _ => false,
            };
            log.push(format!("lock(&model, &{joints:?})"));
            match lock(&model, &joints) {
                Ok(m) => {
                    assert!(!bad, "lock accepted a bad request {joints:?}");
                    assert_eq!(m.dof() + joints.len(), model.dof());
                    m
                }
                Err(e) => {
                    assert!(bad, "lock of {joints:?} failed: {e}");
                    model
                }
            }
        }
        _ if log.iter().any(|l| l.starts_with("scale")) => model,
        _ => {
            // Scale one link's inertia by 10^k, k in −6..=6 (light and heavy links), once: the
            // mass ratio stays within ~1e7 (ratios of 1e24 make pivots vanish in round-off).
            let links: Vec<String> = std::iter::once(model.root_name().to_string())
                .chain(model.bodies().iter().map(|b| b.name.clone()))
                .collect();
            let name = &links[u.choose_index(links.len())?];
            let inertia = match model.body_index(name) {
                Some(i) => model.bodies()[i].inertia,
                None => *model.root_inertia(),
            };
            let k = u.int_in_range(-6..=6i32)?;
            let s = 10f64.powi(k);
            log.push(format!("scale {name:?} by 1e{k}"));
            let scaled = spatial::Inertia::new(
                inertia.mass * s,
                inertia.first_moment * s,
                inertia.rotational * s,
            );
            model
                .with_inertia(name, scaled)
                .unwrap_or_else(|e| panic!("scaling {name} by {s}: {e}"))
        }
    })
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The case decoded from the bytes: the tree, the transformations applied and the state.
struct Case {
    model: Model,
    log: Vec<String>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

fn decode(u: &mut Unstructured) -> Result<Case> {
    let seed: u64 = u.arbitrary()?;
    let n = u.int_in_range(1..=16usize)?;
    let options = TreeOptions {
        chain_probability: unit(u)?,
        prismatic_probability: unit(u)?,
        aligned_axis_probability: unit(u)?,
    };
    let mut log = vec![format!("random_tree({seed}, {n}, &{options:?})")];
    let mut model = random_tree(seed, n, &options);
    for _ in 0..u.int_in_range(0..=4u8)? {
        model = transform(u, model, &mut log)?;
    }
    let n = model.dof();
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..n {
        q.push(bounded(u, 4.0)?);
        qd.push(bounded(u, 10.0)?);
        qdd.push(bounded(u, 10.0)?);
    }
    Ok(Case {
        model,
        log,
        q,
        qd,
        qdd,
    })
}

/// Runs the algorithms on the case; the first failed check as a message.
fn check(c: &Case) -> std::result::Result<(), String> {
    let (model, q, qd, qdd) = (&c.model, &c.q, &c.qd, &c.qdd);
    let n = model.dof();
    let mut data = Data::new(model);
    let tau = rnea(model, &mut data, q, qd, qdd, None).to_vec();
    if !tau.iter().all(|t| t.is_finite()) {
        return Err(format!("RNEA not finite: {tau:?}"));
    }
    let h = crba(model, &mut data, q).clone();
    if !h.iter().all(|x| x.is_finite()) {
        return Err("CRBA not finite".into());
    }
    let by_aba = aba(model, &mut data, q, qd, &tau, None)
        .map_err(|e| format!("ABA: {e}"))?
        .to_vec();
    let by_crba = forward_dynamics_crba(model, &mut data, q, qd, &tau, None)
        .map_err(|e| format!("CRBA forward dynamics: {e}"))?
        .to_vec();
    if !by_aba.iter().chain(&by_crba).all(|x| x.is_finite()) {
        return Err("forward dynamics not finite".into());
    }
    forward_kinematics(model, &mut data, q);
    if !center_of_mass(model, &mut data, q)
        .iter()
        .all(|x| x.is_finite())
        || !kinetic_energy(model, &mut data, q, qd).is_finite()
    {
        return Err("centre of mass or kinetic energy not finite".into());
    }
    if n > 0 {
        // Forward error bound of a backward-stable solve: C · cond(H) · ε · ‖q̈‖ (C = 1e3·n,
        // generous for the error of RNEA's τ itself), checked only where cond(H)·ε ≤ 1e-6.
        let sv = h.singular_values();
        let cond = sv.max() / sv.min();
        let bound = 1e3 * n as f64 * cond * f64::EPSILON;
        if cond.is_finite() && cond * f64::EPSILON <= 1e-6 {
            let scale = max_abs(qdd).max(1.0);
            for (name, x) in [("ABA", &by_aba), ("CRBA", &by_crba)] {
                let e = by_diff(x, qdd) / scale;
                if e > bound {
                    return Err(format!(
                        "{name}(RNEA(q̈)) off by {e:e} > {bound:e} (cond {cond:e})"
                    ));
                }
            }
        }
    }
    Ok(())
}

fn by_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fuzz_target!(|data: &[u8]| {
    let Ok(case) = decode(&mut Unstructured::new(data)) else {
        return;
    };
    if let Err(e) = check(&case) {
        panic!(
            "{e}\n  model: {}\n  q = {:?}\n  qd = {:?}\n  qdd = {:?}",
            case.log.join("\n    then "),
            case.q,
            case.qd,
            case.qdd
        );
    }
});
