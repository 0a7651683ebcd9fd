//! The command-line half of `docs/ERRORS.md`: every `cli-*` row of its tables is run here, by
//! its id, exactly as the document writes the command, in a fresh directory holding the
//! document's fixtures; the exit code and the whole of stderr must be the documented ones, and
//! an error must leave every file of the directory as it was (an existing `out.csv`
//! byte-identical, no new output, no temporary file), with and without an existing `out.csv`.
//! Every documented id must have a case below and every case a documented row. A few rows run
//! with standard input on a pseudo-terminal or standard output into a closed pipe (see
//! [`mode`]).
mod common;
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::bin;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn document() -> String {
    let path = repo().join("docs/ERRORS.md");
    fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

// -------------------------------------------------------------------------------------------
// Reading the document
// -------------------------------------------------------------------------------------------

/// The cells of a Markdown table row: split at `|` not escaped as `\|`, trimmed, with code
/// spans (`` `x` `` or ``` `` x `` ```) unwrapped and `\|` unescaped.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|');
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cell.push('|');
                chars.next();
            }
            '|' => out.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    out.push(cell);
    out.into_iter().map(|c| unwrap_code(c.trim())).collect()
}

fn unwrap_code(cell: &str) -> String {
    if let Some(inner) = cell.strip_prefix("``").and_then(|c| c.strip_suffix("``")) {
        inner.trim().to_string()
    } else if let Some(inner) = cell.strip_prefix('`').and_then(|c| c.strip_suffix('`')) {
        inner.to_string()
    } else {
        cell.to_string()
    }
}

/// A `cli-*` row: | id | input | command | exit | stderr |.
#[derive(Debug)]
struct Row {
    id: String,
    command: String,
    exit: i32,
    stderr: String,
}

fn rows(doc: &str) -> Vec<Row> {
    let mut out = Vec::new();
    for line in doc.lines().filter(|l| l.starts_with("| `cli-")) {
        let c = cells(line);
        assert_eq!(c.len(), 5, "a cli row has 5 cells: {line}");
        out.push(Row {
            id: c[0].clone(),
            command: c[2].clone(),
            exit: c[3]
                .parse()
                .unwrap_or_else(|_| panic!("exit code of {}: {:?}", c[0], c[3])),
            stderr: c[4].clone(),
        });
    }
    out
}

/// The fixtures: a heading ``#### `name` `` and the fenced block after it.
fn fixtures(doc: &str) -> Vec<(String, String)> {
    let lines: Vec<&str> = doc.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let name = lines[i]
            .strip_prefix("#### `")
            .and_then(|l| l.strip_suffix('`'));
        if let Some(name) = name {
            let open = (i + 1..lines.len())
                .find(|&k| lines[k].starts_with("```"))
                .unwrap_or_else(|| panic!("fixture {name}: no code block"));
            let close = (open + 1..lines.len())
                .find(|&k| lines[k].starts_with("```"))
                .unwrap_or_else(|| panic!("fixture {name}: unclosed code block"));
            let body: String = lines[open + 1..close]
                .iter()
                .map(|l| format!("{l}\n"))
                .collect();
            out.push((name.to_string(), body));
            i = close;
        }
        i += 1;
    }
    out
}

/// Words of a command: white space separates, single quotes group (no escapes).
fn words(command: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut quoted = false;
    for c in command.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                in_word = true;
            }
            c if c.is_whitespace() && !quoted => {
                if in_word {
                    out.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            c => {
                word.push(c);
                in_word = true;
            }
        }
    }
    assert!(!quoted, "unbalanced quote in {command:?}");
    if in_word {
        out.push(word);
    }
    out
}

// -------------------------------------------------------------------------------------------
// Editing in.csv
// -------------------------------------------------------------------------------------------

/// `in.csv` as lines of fields (bytes, so that a field may be invalid UTF-8).
fn read_csv(dir: &Path) -> Vec<Vec<Vec<u8>>> {
    let text = fs::read(dir.join("in.csv")).unwrap();
    text.split(|&b| b == b'\n')
        .filter(|l| !l.is_empty())
        .map(|l| l.split(|&b| b == b',').map(<[u8]>::to_vec).collect())
        .collect()
}

fn write_csv(dir: &Path, lines: &[Vec<Vec<u8>>]) {
    let mut text = Vec::new();
    for l in lines {
        text.extend(l.join(&b","[..]));
        text.push(b'\n');
    }
    fs::write(dir.join("in.csv"), text).unwrap();
}

/// Sets field `field` of line `line` (both from 1).
fn set_field(dir: &Path, line: usize, field: usize, value: &[u8]) {
    let mut l = read_csv(dir);
    l[line - 1][field - 1] = value.to_vec();
    write_csv(dir, &l);
}

fn rename_column(dir: &Path, from: &str, to: &str) {
    let mut l = read_csv(dir);
    let k = l[0]
        .iter()
        .position(|f| f == from.as_bytes())
        .unwrap_or_else(|| panic!("no column {from}"));
    l[0][k] = to.as_bytes().to_vec();
    write_csv(dir, &l);
}

/// Inserts a column as field `at` (from 1; past the end appends): `name` in the header,
/// `value(line)` on every other line.
fn insert_column(dir: &Path, at: usize, name: &[u8], value: impl Fn(usize) -> Vec<u8>) {
    let mut l = read_csv(dir);
    for (k, fields) in l.iter_mut().enumerate() {
        let v = if k == 0 { name.to_vec() } else { value(k + 1) };
        let at = (at - 1).min(fields.len());
        fields.insert(at, v);
    }
    write_csv(dir, &l);
}

fn field_of(dir: &Path, column: &str) -> usize {
    read_csv(dir)[0]
        .iter()
        .position(|f| f == column.as_bytes())
        .unwrap_or_else(|| panic!("no column {column}"))
        + 1
}

// -------------------------------------------------------------------------------------------
// The cases
// -------------------------------------------------------------------------------------------

type Setup = fn(&Path);

fn nothing(_: &Path) {}

/// Every documented `cli-*` id and what its directory needs beyond the fixtures.
fn cases() -> Vec<(&'static str, Setup)> {
    vec![
        // Trajectory files.
        ("cli-missing-file", nothing),
        ("cli-input-directory", nothing),
        ("cli-empty-file", |d| {
            fs::write(d.join("in.csv"), "").unwrap()
        }),
        ("cli-blank-lines-only", |d| {
            fs::write(d.join("in.csv"), "\n\n\n").unwrap()
        }),
        ("cli-empty-stdin", nothing),
        ("cli-header-only", |d| {
            let l = read_csv(d);
            write_csv(d, &l[..1]);
        }),
        ("cli-too-many-fields", |d| {
            let mut l = read_csv(d);
            l[2].push(b"0.1".to_vec());
            write_csv(d, &l);
        }),
        ("cli-too-few-fields", |d| {
            let mut l = read_csv(d);
            l[2].pop();
            write_csv(d, &l);
        }),
        ("cli-header-semicolon", |d| {
            let text = fs::read_to_string(d.join("in.csv")).unwrap();
            fs::write(d.join("in.csv"), text.replace(',', ";")).unwrap();
        }),
        ("cli-empty-field", |d| set_field(d, 3, 3, b"")),
        ("cli-non-numeric", |d| set_field(d, 3, 3, b"abc")),
        ("cli-non-numeric-time", |d| set_field(d, 3, 1, b"x")),
        ("cli-nan", |d| set_field(d, 3, 3, b"NaN")),
        ("cli-nan-time", |d| set_field(d, 3, 1, b"nan")),
        ("cli-inf", |d| set_field(d, 3, 3, b"inf")),
        ("cli-minus-inf", |d| set_field(d, 3, 3, b"-inf")),
        ("cli-huge-value", |d| set_field(d, 3, 3, b"1e400")),
        ("cli-huge-negative-value", |d| set_field(d, 3, 3, b"-1e400")),
        ("cli-huge-result", huge_velocity),
        ("cli-huge-result-forward", |d| {
            let mut l = read_csv(d);
            for f in l[0].iter_mut() {
                if f.starts_with(b"qdd:") {
                    *f = [&b"tau:"[..], &f[4..]].concat();
                }
            }
            write_csv(d, &l);
            let k = field_of(d, "tau:CHEST_R_SFE_joint");
            set_field(d, 3, k, b"1e308");
        }),
        ("cli-huge-result-validate", huge_velocity),
        ("cli-not-utf8", |d| set_field(d, 3, 3, b"\xff")),
        ("cli-not-utf8-header", |d| {
            insert_column(d, 2, b"\xff", |_| b"0".to_vec())
        }),
        ("cli-unterminated-quote", |d| set_field(d, 3, 3, b"\"0.1")),
        ("cli-duplicate-column", |d| {
            rename_column(d, "time", "q:CHEST_R_SFE_joint")
        }),
        ("cli-duplicate-time", |d| {
            insert_column(d, 2, b"time", |_| b"0".to_vec())
        }),
        ("cli-missing-column", |d| {
            rename_column(d, "qdd:L_SHR_L_EB_joint", "qdd:L_SHR_L_EB_jointX")
        }),
        ("cli-unknown-joint-column", |d| {
            rename_column(d, "qdd:L_SHR_L_EB_joint", "qdd:NOPE_joint")
        }),
        ("cli-forward-without-tau", nothing),
        ("cli-unknown-column", comment_column),
        ("cli-unknown-column-strict", comment_column),
        ("cli-unknown-root-in-column", |d| {
            insert_column(d, usize::MAX, b"root", |line| {
                if line == 3 {
                    b"ELSEWHERE".to_vec()
                } else {
                    b"CHEST".to_vec()
                }
            })
        }),
        ("cli-no-input-terminal", nothing),
        ("cli-no-input-terminal-validate", nothing),
        ("cli-singular-aba", nothing),
        ("cli-singular-crba", nothing),
        ("cli-singular-validate", nothing),
        // Models and URDF files (the fixtures).
        ("cli-unknown-model", nothing),
        ("cli-builtin-typo", nothing),
        ("cli-urdf-missing-file", nothing),
        ("cli-urdf-directory", nothing),
        ("cli-urdf-empty-file", nothing),
        ("cli-urdf-not-xml", nothing),
        ("cli-urdf-unclosed-element", nothing),
        ("cli-urdf-mismatched-tag", nothing),
        ("cli-urdf-unquoted-attribute", nothing),
        ("cli-urdf-nested", nothing),
        ("cli-urdf-missing-element", nothing),
        ("cli-urdf-not-a-number", nothing),
        ("cli-urdf-short-vector", nothing),
        ("cli-urdf-unknown-joint-type", nothing),
        ("cli-urdf-floating", nothing),
        ("cli-urdf-planar", nothing),
        ("cli-urdf-spherical", nothing),
        ("cli-urdf-no-link", nothing),
        ("cli-urdf-several-roots", nothing),
        ("cli-urdf-cycle", nothing),
        ("cli-urdf-closed-loop", nothing),
        ("cli-urdf-duplicate-link", nothing),
        ("cli-urdf-duplicate-joint", nothing),
        ("cli-urdf-unknown-link", nothing),
        ("cli-urdf-zero-axis", nothing),
        ("cli-urdf-nan-axis", nothing),
        ("cli-urdf-inf-origin", nothing),
        ("cli-urdf-negative-mass", nothing),
        ("cli-urdf-nan-mass", nothing),
        ("cli-urdf-inf-inertia", nothing),
        ("cli-urdf-indefinite-inertia", nothing),
        ("cli-urdf-triangle-inequality", nothing),
        ("cli-urdf-limits-reversed", nothing),
        ("cli-urdf-nan-limit", nothing),
        ("cli-no-moving-joint", nothing),
        // Model options.
        ("cli-unknown-root", nothing),
        ("cli-root-typo", nothing),
        ("cli-empty-root", nothing),
        ("cli-lock-typo", nothing),
        ("cli-lock-unknown-joint", nothing),
        ("cli-floating-twice", nothing),
        ("cli-floating-inverse", nothing),
        ("cli-floating-quaternion", nothing),
        ("cli-contacts-forward", nothing),
        ("cli-contacts-unknown-frame", nothing),
        ("cli-contacts-twice", nothing),
        ("cli-contacts-empty-name", nothing),
        ("cli-contacts-fixed-base", nothing),
        ("cli-contacts-auto-unknown-frame", nothing),
        ("cli-contacts-auto-no-column", nothing),
        ("cli-contacts-singular", nothing),
        ("cli-contacts-inconsistent", nothing),
        ("cli-contact-tolerance-negative", nothing),
        ("cli-qp-not-hoap3", nothing),
        ("cli-qp-without-contacts", nothing),
        ("cli-qp-options-without-qp", nothing),
        ("cli-qp-3d", nothing),
        ("cli-qp-friction-negative", nothing),
        ("cli-qp-not-a-sole", nothing),
        ("cli-lock-syntax", nothing),
        ("cli-lock-not-a-number", nothing),
        ("cli-lock-nan", nothing),
        ("cli-lock-huge", nothing),
        ("cli-lock-twice", nothing),
        ("cli-gravity-count", nothing),
        ("cli-gravity-nan", nothing),
        ("cli-gravity-huge", nothing),
        // Usage.
        ("cli-no-model", nothing),
        ("cli-bad-algo", nothing),
        ("cli-unknown-command", nothing),
        ("cli-typo-command", nothing),
        ("cli-unknown-flag", nothing),
        ("cli-typo-flag", nothing),
        ("cli-threads-where-unused", nothing),
        ("cli-threads-zero", nothing),
        ("cli-threads-not-a-number", nothing),
        ("cli-bad-format", nothing),
        ("cli-tolerance-negative", nothing),
        ("cli-tolerance-nan", nothing),
        ("cli-tolerance-not-a-number", nothing),
        ("cli-bench-algo", nothing),
        ("cli-bench-contacts-fixed-base", nothing),
        ("cli-bench-contacts-unknown-frame", nothing),
        ("cli-bench-contacts-empty", nothing),
        ("cli-bench-contacts-singular", nothing),
        ("cli-bench-contact-algo-alone", nothing),
        // Outputs.
        ("cli-output-directory", nothing),
        ("cli-output-missing-directory", nothing),
        ("cli-output-read-only", |d| {
            use std::os::unix::fs::PermissionsExt;
            fs::write(d.join("ro.csv"), "old\n").unwrap();
            fs::set_permissions(d.join("ro.csv"), fs::Permissions::from_mode(0o444)).unwrap();
        }),
        ("cli-output-device", nothing),
        ("cli-output-symlink", |d| {
            fs::write(d.join("target.csv"), "old\n").unwrap();
            std::os::unix::fs::symlink("target.csv", d.join("link.csv")).unwrap();
        }),
        ("cli-export-output-directory", nothing),
        ("cli-figure-format", nothing),
        ("cli-plot-no-column", nothing),
        ("cli-plot-range", nothing),
        ("cli-plot-nan-range", nothing),
        ("cli-plot-from-past-the-data", nothing),
        ("cli-reproduce-out-is-a-file", nothing),
        ("cli-reproduce-output-is-a-file", nothing),
        ("cli-closed-stdout", nothing),
        ("cli-closed-stdout-info", nothing),
        ("cli-closed-stdout-validate", nothing),
        ("cli-closed-stdout-generate", nothing),
        // Generators.
        ("cli-walk-com-height", nothing),
        ("cli-walk-period", nothing),
        ("cli-walk-steps", nothing),
        ("cli-dance-rate", nothing),
        ("cli-dance-nan-gain", nothing),
    ]
}

fn huge_velocity(dir: &Path) {
    let k = field_of(dir, "qd:CHEST_R_SFE_joint");
    set_field(dir, 3, k, b"1e200");
}

fn comment_column(dir: &Path) {
    insert_column(dir, usize::MAX, b"comment", |_| b"0".to_vec())
}

/// The checks of the rows that are accepted (exit code 0).
fn check_accepted(id: &str, dir: &Path) -> Result<(), String> {
    use std::os::unix::fs::FileTypeExt;
    // Outputs that are not a regular file are written in place, never replaced.
    match id {
        "cli-output-device" => {
            let t = fs::metadata("/dev/null").map_err(|e| format!("/dev/null: {e}"))?;
            if !t.file_type().is_char_device() {
                return Err(format!("{id}: /dev/null is no longer a character device"));
            }
            let out = fs::read(dir.join("out.csv")).map_err(|e| format!("out.csv: {e}"))?;
            if out != EXISTING_OUTPUT {
                return Err(format!("{id}: out.csv changed"));
            }
            return Ok(());
        }
        "cli-output-symlink" => {
            let link = fs::symlink_metadata(dir.join("link.csv")).map_err(|e| format!("{e}"))?;
            if !link.file_type().is_symlink() {
                return Err(format!("{id}: link.csv is no longer a symbolic link"));
            }
        }
        _ => {}
    }
    let target = if id == "cli-output-symlink" {
        "target.csv"
    } else {
        "out.csv"
    };
    let out = fs::read_to_string(dir.join(target)).map_err(|e| format!("{target}: {e}"))?;
    let lines: Vec<&str> = out.lines().collect();
    // The floating hopper: its header, and two rows of numbers.
    let hopper = match id {
        "cli-floating-inverse" => Some(
            "time,tau:root_joint:nx,tau:root_joint:ny,tau:root_joint:nz,tau:root_joint:fx,\
             tau:root_joint:fy,tau:root_joint:fz,tau:hip",
        ),
        "cli-contacts-forward" => Some(
            "time,qdd:root_joint:wx,qdd:root_joint:wy,qdd:root_joint:wz,qdd:root_joint:vx,\
             qdd:root_joint:vy,qdd:root_joint:vz,qdd:hip,force:foot:nx,force:foot:ny,\
             force:foot:nz,force:foot:fx,force:foot:fy,force:foot:fz",
        ),
        _ => None,
    };
    if let Some(header) = hopper {
        let fields = header.split(',').count();
        let numeric = |line: &&str| {
            line.split(',').count() == fields
                && line
                    .split(',')
                    .all(|x| x.parse::<f64>().is_ok_and(f64::is_finite))
        };
        if lines.first() != Some(&header) || lines.len() != 3 || !lines[1..].iter().all(numeric) {
            return Err(format!(
                "{id}: expected the header {header:?} and 2 rows, got {out:?}"
            ));
        }
        return Ok(());
    }
    let header = "time,tau:CHEST_R_SFE_joint,tau:R_SFE_R_SAA_joint,tau:R_SAA_R_SHR_joint,\
                  tau:R_SHR_R_EB_joint,tau:CHEST_L_SFE_joint,tau:L_SFE_L_SAA_joint,\
                  tau:L_SAA_L_SHR_joint,tau:L_SHR_L_EB_joint";
    let want_rows = match id {
        "cli-header-only" => 0,
        "cli-unknown-column" | "cli-output-symlink" => 3,
        _ => return Err(format!("{id}: no check for an accepted row")),
    };
    if lines.first() != Some(&header) || lines.len() != 1 + want_rows {
        return Err(format!(
            "{id}: expected the torque header and {want_rows} rows, got {out:?}"
        ));
    }
    Ok(())
}

// -------------------------------------------------------------------------------------------
// Running
// -------------------------------------------------------------------------------------------

/// An existing output that an error must leave alone.
const EXISTING_OUTPUT: &[u8] = b"time,tau:j\n0,1.5\n";

/// A `<robot>` with 300 nested `<link>` elements (beyond the import's 256 levels).
fn nested_urdf() -> String {
    format!(
        "<robot name=\"r\">{}{}</robot>\n",
        "<link name=\"a\">".repeat(300),
        "</link>".repeat(300)
    )
}

fn prepare(dir: &Path, fixtures: &[(String, String)], setup: Setup) {
    let _ = fs::remove_dir_all(dir);
    fs::create_dir_all(dir.join("adir")).unwrap();
    for (name, text) in fixtures {
        fs::write(dir.join(name), text).unwrap();
    }
    fs::write(dir.join("nested.urdf"), nested_urdf()).unwrap();
    fs::write(dir.join("out.csv"), EXISTING_OUTPUT).unwrap();
    setup(dir);
}

/// Every file and directory under `dir` with its content.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().to_path_buf();
            if p.is_dir() {
                out.insert(rel, None);
                stack.push(p);
            } else {
                out.insert(rel, Some(fs::read(&p).unwrap()));
            }
        }
    }
    out
}

fn changes(
    before: &BTreeMap<PathBuf, Option<Vec<u8>>>,
    after: &BTreeMap<PathBuf, Option<Vec<u8>>>,
) -> Vec<String> {
    let names: BTreeSet<&PathBuf> = before.keys().chain(after.keys()).collect();
    names
        .into_iter()
        .filter(|n| before.get(*n) != after.get(*n))
        .map(|n| match (before.get(n), after.get(n)) {
            (None, _) => format!("{} created", n.display()),
            (_, None) => format!("{} removed", n.display()),
            _ => format!("{} changed", n.display()),
        })
        .collect()
}

/// How a row runs: standard input empty and standard output a pipe read to its end, or one of
/// them changed as the row's input column says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Plain,
    /// Standard input on a pseudo-terminal.
    Terminal,
    /// Standard output into a pipe whose reader is closed before the start.
    ClosedStdout,
}

fn mode(id: &str) -> Mode {
    if id.starts_with("cli-no-input-terminal") {
        Mode::Terminal
    } else if id.starts_with("cli-closed-stdout") {
        Mode::ClosedStdout
    } else {
        Mode::Plain
    }
}

fn run(dir: &Path, words: &[String], mode: Mode) -> Output {
    let args: Vec<&str> = words[1..].iter().map(String::as_str).collect();
    match mode {
        Mode::Plain => Command::new(bin())
            .args(&args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .output()
            .expect("run rigidtree"),
        Mode::Terminal => {
            let (child, _pty) = common::spawn_on_terminal(&args, dir);
            child.wait_with_output().expect("run rigidtree")
        }
        Mode::ClosedStdout => Command::new(bin())
            .args(&args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(common::closed_pipe())
            .stderr(Stdio::piped())
            .output()
            .expect("run rigidtree"),
    }
}

/// Compares one run with the row; returns the problems found.
fn check_run(row: &Row, out: &Output, what: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() != Some(row.exit) {
        problems.push(format!(
            "{} ({what}): exit code {:?}, documented {}",
            row.id,
            out.status.code(),
            row.exit
        ));
    }
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
        problems.push(format!("{} ({what}): a panic: {stderr}", row.id));
    }
    let quiet = row.exit == 0 || row.stderr.starts_with('—');
    let documented = if quiet {
        String::new()
    } else {
        format!("{}\n", row.stderr)
    };
    if stderr != documented {
        problems.push(format!(
            "{} ({what}): stderr differs\n  documented: {:?}\n  actual:     {:?}",
            row.id, documented, stderr
        ));
    }
    if !quiet && stderr.lines().count() != 1 {
        problems.push(format!("{} ({what}): stderr is not one line", row.id));
    }
    problems
}

#[test]
fn every_documented_command_line_error_is_exactly_what_the_command_line_says() {
    let doc = document();
    let rows = rows(&doc);
    let fixtures = fixtures(&doc);
    assert!(rows.len() > 50, "only {} cli rows found", rows.len());
    assert!(
        fixtures.iter().any(|(n, _)| n == "in.csv"),
        "no in.csv fixture"
    );
    let cases = cases();

    // Ids: unique, and the same in the document and here.
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for r in &rows {
        if !seen.insert(r.id.as_str()) {
            problems.push(format!("{}: documented twice", r.id));
        }
    }
    let case_ids: BTreeSet<&str> = cases.iter().map(|c| c.0).collect();
    assert_eq!(case_ids.len(), cases.len(), "a case id is listed twice");
    for id in seen.difference(&case_ids) {
        problems.push(format!(
            "{id}: documented in docs/ERRORS.md but has no test case"
        ));
    }
    for id in case_ids.difference(&seen) {
        problems.push(format!("{id}: a test case without a row in docs/ERRORS.md"));
    }

    let base = std::env::temp_dir().join(format!("rigidtree-errors-matrix-{}", std::process::id()));
    for row in &rows {
        let Some(&(_, setup)) = cases.iter().find(|c| c.0 == row.id) else {
            continue;
        };
        let w = words(&row.command);
        if w.first().map(String::as_str) != Some("rigidtree") {
            problems.push(format!("{}: the command must start with rigidtree", row.id));
            continue;
        }
        let dir = base.join(&row.id);
        prepare(&dir, &fixtures, setup);
        let before = snapshot(&dir);
        let out = run(&dir, &w, mode(&row.id));
        problems.extend(check_run(row, &out, "existing out.csv"));
        if row.exit == 0 {
            if let Err(e) = check_accepted(&row.id, &dir) {
                problems.push(e);
            }
            continue;
        }
        for c in changes(&before, &snapshot(&dir)) {
            problems.push(format!("{} (existing out.csv): {c}", row.id));
        }
        // Again without an existing output: none may appear.
        fs::remove_file(dir.join("out.csv")).unwrap();
        let before = snapshot(&dir);
        let out = run(&dir, &w, mode(&row.id));
        problems.extend(check_run(row, &out, "no out.csv"));
        for c in changes(&before, &snapshot(&dir)) {
            problems.push(format!("{} (no out.csv): {c}", row.id));
        }
    }
    let _ = fs::remove_dir_all(&base);
    assert!(
        problems.is_empty(),
        "{} problems with docs/ERRORS.md:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_table_reader_handles_escapes_and_code_spans() {
    assert_eq!(
        cells("| `a` | b \\| c | ``x `y` z`` |"),
        vec!["a", "b | c", "x `y` z"]
    );
    assert_eq!(
        words("rigidtree plot --columns 'tau:*' --root ''"),
        vec!["rigidtree", "plot", "--columns", "tau:*", "--root", ""]
    );
}
