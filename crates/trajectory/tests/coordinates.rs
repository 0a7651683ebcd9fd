//! Per-quantity coordinate names (a free-flyer's q, q̇ and τ have different columns) and the
//! per-row `contacts` column. No model is needed: the names are those a floating-base model's
//! `configuration_names`, `velocity_names` and `effort_names` give.
use std::io::Cursor;

use rigidtree_trajectory::*;

const JOINTS: [&str; 2] = ["hip", "knee"];

/// The base's coordinates `base:<suffix>`, then the joints.
fn names(suffixes: &[&str]) -> Vec<String> {
    suffixes
        .iter()
        .map(|s| format!("base:{s}"))
        .chain(JOINTS.iter().map(|j| j.to_string()))
        .collect()
}

fn configuration() -> Vec<String> {
    names(&["x", "y", "z", "qx", "qy", "qz", "qw"])
}

fn velocity() -> Vec<String> {
    names(&["wx", "wy", "wz", "vx", "vy", "vz"])
}

fn effort() -> Vec<String> {
    names(&["nx", "ny", "nz", "fx", "fy", "fz"])
}

/// Two rows of q (9 values), q̇ (8) and τ (8), distinct values everywhere.
fn rows() -> [Vec<f64>; 3] {
    let fill = |n: usize, offset: f64| -> Vec<f64> {
        (0..2 * n).map(|k| offset + k as f64 * 0.25).collect()
    };
    [fill(9, 0.0), fill(8, 100.0), fill(8, -50.0)]
}

fn free_flyer_file(contacts: bool) -> Vec<u8> {
    let (q, v, e) = (configuration(), velocity(), effort());
    let layout = OutputLayout::with_names(&[(Q, &q[..]), (QD, &v[..]), (TAU, &e[..])])
        .with_time(true)
        .with_contacts(contacts);
    let mut writer = TrajectoryWriter::new(Vec::new(), "ff.csv", layout).unwrap();
    let [qv, vv, ev] = rows();
    let fields = [contacts_field(&["R_FOOT", "L_FOOT"]), String::new()];
    writer
        .write_rows_with_contacts(
            2,
            Some(&[0.0, 0.01]),
            None,
            contacts.then_some(&fields[..]),
            &[&qv, &vv, &ev],
        )
        .unwrap();
    writer.finish().unwrap()
}

#[test]
fn free_flyer_columns_are_named_per_quantity() {
    let text = String::from_utf8(free_flyer_file(false)).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "time,q:base:x,q:base:y,q:base:z,q:base:qx,q:base:qy,q:base:qz,q:base:qw,q:hip,q:knee,\
         qd:base:wx,qd:base:wy,qd:base:wz,qd:base:vx,qd:base:vy,qd:base:vz,qd:hip,qd:knee,\
         tau:base:nx,tau:base:ny,tau:base:nz,tau:base:fx,tau:base:fy,tau:base:fz,tau:hip,tau:knee"
    );
    assert_eq!(text.lines().count(), 3);
}

#[test]
fn free_flyer_round_trip_in_any_column_order() {
    let bytes = free_flyer_file(false);
    let (q, v, e) = (configuration(), velocity(), effort());
    // Ask in another order than written: τ, q, q̇.
    let request = Request::with_names(&[(TAU, &e[..]), (Q, &q[..]), (QD, &v[..])]).strict(true);
    let mut reader = TrajectoryReader::from_reader(Cursor::new(bytes), "ff.csv", &request).unwrap();
    let layout = reader.layout().clone();
    assert_eq!(
        (layout.width(0), layout.width(1), layout.width(2)),
        (8, 9, 8)
    );
    assert_eq!(layout.column(1, 6), "q:base:qw");
    assert_eq!(layout.column(2, 0), "qd:base:wx");
    assert_eq!(layout.column(0, 5), "tau:base:fz");
    assert_eq!(layout.column(0, 7), "tau:knee");
    assert_eq!(request.names(1), &q[..]);
    let mut chunk = reader.new_chunk(16);
    assert_eq!(reader.read_chunk(16, &mut chunk).unwrap(), 2);
    let [qv, vv, ev] = rows();
    assert_eq!(chunk.values(0), &ev[..]);
    assert_eq!(chunk.values(1), &qv[..]);
    assert_eq!(chunk.values(2), &vv[..]);
    assert_eq!((chunk.width(0), chunk.width(1), chunk.width(2)), (8, 9, 8));
    assert_eq!(chunk.row(1, 1), &qv[9..]);
    assert_eq!(chunk.row(2, 1), &vv[8..]);
    assert_eq!(chunk.time(), Some(&[0.0, 0.01][..]));
    assert_eq!(chunk.contacts(0), None);
}

#[test]
#[should_panic(expected = "different widths")]
fn dof_is_refused_when_the_widths_differ() {
    let (q, v) = (configuration(), velocity());
    let bytes = free_flyer_file(false);
    let request = Request::with_names(&[(Q, &q[..]), (QD, &v[..])]);
    let reader = TrajectoryReader::from_reader(Cursor::new(bytes), "ff.csv", &request).unwrap();
    reader.layout().dof();
}

#[test]
fn a_joint_list_for_every_quantity_is_the_fixed_base_case() {
    let same = Request::with_names(&[(Q, &JOINTS[..]), (QD, &JOINTS[..])]);
    assert_eq!(Request::new(&JOINTS, &[Q, QD]), same);
    assert_eq!(
        OutputLayout::new(&JOINTS, &[TAU, Q]),
        OutputLayout::with_names(&[(TAU, &JOINTS[..]), (Q, &JOINTS[..])])
    );
    let text = "q:hip,q:knee,qd:hip,qd:knee\n1,2,3,4\n";
    let mut reader = TrajectoryReader::from_reader(Cursor::new(text), "j.csv", &same).unwrap();
    assert_eq!(reader.layout().dof(), 2);
    let mut chunk = reader.new_chunk(4);
    reader.read_chunk(4, &mut chunk).unwrap();
    assert_eq!(chunk.dof(), 2);
    assert_eq!(chunk.values(1), &[3.0, 4.0]);
}

#[test]
fn missing_free_flyer_columns_are_named_with_their_quantity_names() {
    // A file written with the joint list of the velocities for q: the quaternion columns and
    // the position columns of the base are missing, the velocity names are not positions.
    let (q, v) = (configuration(), velocity());
    let wrong = OutputLayout::with_names(&[(Q, &v[..]), (QD, &v[..])]);
    let mut writer = TrajectoryWriter::new(Vec::new(), "w.csv", wrong).unwrap();
    writer
        .write_row(None, None, &[&[0.0; 8], &[0.0; 8]])
        .unwrap();
    let bytes = writer.finish().unwrap();
    let request = Request::with_names(&[(Q, &q[..]), (QD, &v[..])]);
    let Err(err) = TrajectoryReader::from_reader(Cursor::new(bytes), "w.csv", &request) else {
        panic!("the velocity names are not configuration names");
    };
    let message = err.to_string();
    assert!(
        message.starts_with(
            "w.csv:1: missing columns \"q:base:x\", \"q:base:y\", \"q:base:z\", \"q:base:qx\", \
             \"q:base:qy\", \"q:base:qz\", \"q:base:qw\""
        ),
        "{message}"
    );
    assert!(!message.contains("\"qd:"), "{message}");
}

#[test]
fn contacts_are_read_and_passed_through() {
    let bytes = free_flyer_file(true);
    let text = String::from_utf8(bytes.clone()).unwrap();
    assert!(text.starts_with("time,contacts,q:base:x,"), "{text}");
    // `+` needs no quoting; an empty list is written as `""` (a field that is never an empty
    // line).
    assert!(
        text.lines()
            .nth(1)
            .unwrap()
            .starts_with("0.0,R_FOOT+L_FOOT,0.0,0.25,"),
        "{text}"
    );
    assert!(
        text.lines().nth(2).unwrap().starts_with("0.01,\"\",2.25,"),
        "{text}"
    );

    let (q, v, e) = (configuration(), velocity(), effort());
    let request = Request::with_names(&[(Q, &q[..]), (QD, &v[..]), (TAU, &e[..])]).strict(true);
    let mut reader = TrajectoryReader::from_reader(Cursor::new(bytes), "c.csv", &request).unwrap();
    assert!(reader.layout().has_contacts());
    assert!(reader.layout().ignored_columns().is_empty());
    let mut chunk = reader.new_chunk(4);
    reader.read_chunk(4, &mut chunk).unwrap();
    assert_eq!(chunk.contacts(0), Some("R_FOOT+L_FOOT"));
    assert_eq!(chunk.contacts(1), Some(""));
    let frames: Vec<&str> = contact_frames(chunk.contacts(0).unwrap()).collect();
    assert_eq!(frames, ["R_FOOT", "L_FOOT"]);
    assert_eq!(contact_frames(chunk.contacts(1).unwrap()).count(), 0);

    // Passed through by write_chunk, byte for byte.
    let layout = OutputLayout::with_names(&[(Q, &q[..]), (QD, &v[..]), (TAU, &e[..])])
        .with_time(true)
        .with_contacts(true);
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout).unwrap();
    writer
        .write_chunk(&chunk, &[chunk.values(0), chunk.values(1), chunk.values(2)])
        .unwrap();
    assert_eq!(String::from_utf8(writer.finish().unwrap()).unwrap(), text);
}

#[test]
fn contact_fields_split_on_plus_with_white_space_ignored() {
    let split = |s| contact_frames(s).collect::<Vec<_>>();
    assert_eq!(split(" R_FOOT + L_FOOT "), ["R_FOOT", "L_FOOT"]);
    assert_eq!(split("R_FOOT"), ["R_FOOT"]);
    assert!(split("  ").is_empty());
    // An empty name is the caller's to judge.
    assert_eq!(split("R_FOOT++L_FOOT"), ["R_FOOT", "", "L_FOOT"]);
    assert_eq!(contacts_field(&["a", "b", "c"]), "a+b+c");
    assert_eq!(contacts_field::<&str>(&[]), "");
}

#[test]
fn contacts_in_whole_trajectories() {
    let text = "time,contacts,x\n0.0,R_FOOT,1.0\n1.0,R_FOOT+L_FOOT,2.0\n2.0,\"\",3.0\n";
    let t = read_trajectory_from(Cursor::new(text), "t.csv").unwrap();
    assert_eq!(t.columns, ["x"]);
    assert_eq!(
        t.contacts.as_deref(),
        Some(
            &[
                "R_FOOT".to_owned(),
                "R_FOOT+L_FOOT".to_owned(),
                String::new()
            ][..]
        )
    );
    let back = write_trajectory_to(Vec::new(), "t.csv", &t).unwrap();
    assert_eq!(String::from_utf8(back).unwrap(), text);
    // `contacts` is a reserved name for a numeric column.
    let bad = Trajectory {
        columns: vec!["contacts".into()],
        data: vec![1.0],
        ..Trajectory::default()
    };
    let err = write_trajectory_to(Vec::new(), "t.csv", &bad).unwrap_err();
    assert!(err.to_string().contains("reserved name"), "{err}");
}

#[test]
fn contacts_that_are_not_utf8_are_an_error() {
    let mut text = b"contacts,q:hip,q:knee\n".to_vec();
    text.extend_from_slice(b"R_\xffFOOT,1,2\n");
    let request = Request::new(&JOINTS, &[Q]);
    let mut reader = TrajectoryReader::from_reader(Cursor::new(text), "u.csv", &request).unwrap();
    let mut chunk = reader.new_chunk(4);
    let err = reader.read_chunk(4, &mut chunk).unwrap_err();
    assert_eq!(
        err.to_string(),
        "u.csv:2: column \"contacts\": not valid UTF-8: \"R_\u{fffd}FOOT\""
    );
}
