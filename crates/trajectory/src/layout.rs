//! What the caller asks for ([`Request`]) and how a header answers it ([`Layout`]).
use crate::error::{excerpt, Error, Result};
use crate::{column_name, CONTACTS, ROOT, TIME};
use std::collections::HashMap;

/// What the caller needs from an input file: the quantities (`q`, `qd`, `qdd`, `tau`, ...) and,
/// per quantity, the coordinate names (model order), each of which must be present.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    quantities: Vec<String>,
    /// The coordinate names of every quantity, `names[k]` for `quantities[k]`.
    names: Vec<Vec<String>>,
    strict: bool,
}

impl Request {
    /// Request columns `<quantity>:<joint>` for every quantity and joint: the same names for
    /// every quantity, as for a fixed-base model (see [`Request::with_names`] otherwise).
    ///
    /// # Panics
    /// If a joint or a quantity is listed twice (a caller bug).
    pub fn new<J: AsRef<str>, Q: AsRef<str>>(joints: &[J], quantities: &[Q]) -> Request {
        let groups: Vec<(&str, &[J])> = quantities.iter().map(|q| (q.as_ref(), joints)).collect();
        Request::with_names(&groups)
    }

    /// Request columns `<quantity>:<name>` for every `(quantity, names)` pair: each quantity
    /// with its own coordinate names, e.g. `q` with the model's configuration names and `qd`
    /// with its velocity names (a floating base: `q:<base>:x … q:<base>:qw` but
    /// `qd:<base>:wx … qd:<base>:vz`).
    ///
    /// # Panics
    /// If a quantity, or a name within one quantity, is listed twice (a caller bug).
    pub fn with_names<Q: AsRef<str>, N: AsRef<str>>(groups: &[(Q, &[N])]) -> Request {
        let quantities: Vec<String> = groups.iter().map(|(q, _)| q.as_ref().to_owned()).collect();
        assert_unique(&quantities, "quantity");
        let names: Vec<Vec<String>> = groups
            .iter()
            .map(|(_, names)| names.iter().map(|n| n.as_ref().to_owned()).collect())
            .collect();
        for n in &names {
            assert_unique(n, "joint");
        }
        Request {
            quantities,
            names,
            strict: false,
        }
    }

    /// In strict mode, columns other than `time`, `root`, `contacts` and the requested ones are
    /// an error.
    pub fn strict(mut self, strict: bool) -> Request {
        self.strict = strict;
        self
    }

    /// The coordinate names of quantity `quantity` (index into [`Request::quantities`]), in
    /// model order.
    pub fn names(&self, quantity: usize) -> &[String] {
        &self.names[quantity]
    }

    /// The requested quantities, in the order of [`Chunk::values`].
    pub fn quantities(&self) -> &[String] {
        &self.quantities
    }

    /// Whether unknown columns are an error.
    pub fn is_strict(&self) -> bool {
        self.strict
    }
}

/// The width shared by every group (0 without groups).
///
/// # Panics
/// If the widths differ.
pub(crate) fn common_width(widths: &[usize]) -> usize {
    let w = widths.first().copied().unwrap_or(0);
    assert!(
        widths.iter().all(|&x| x == w),
        "the quantities have different widths {widths:?}: use width(quantity)"
    );
    w
}

fn assert_unique(names: &[String], what: &str) {
    let mut seen = std::collections::HashSet::new();
    for n in names {
        assert!(seen.insert(n.as_str()), "{what} {n:?} listed twice");
    }
}

/// Where one input field goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    Skip,
    Time,
    Root,
    Contacts,
    /// Coordinate `offset` of quantity `group`, whose rows are `width` values wide.
    Value {
        group: usize,
        offset: usize,
        width: usize,
    },
}

/// What to pick from the header.
pub(crate) enum Wanted<'a> {
    Request(&'a Request),
    /// Every column other than `time`, `root` and `contacts`, as one group, in file order.
    AllNumeric,
}

/// The header of an input file matched against a [`Request`].
#[derive(Debug, Clone)]
pub struct Layout {
    pub(crate) file: String,
    pub(crate) header_line: u64,
    pub(crate) header: Vec<String>,
    pub(crate) targets: Vec<Target>,
    /// The fields that are read, with where they go.
    pub(crate) plan: Vec<(usize, Target)>,
    pub(crate) has_time: bool,
    pub(crate) has_root: bool,
    pub(crate) has_contacts: bool,
    pub(crate) quantities: Vec<String>,
    /// Values per row of every group.
    pub(crate) widths: Vec<usize>,
    /// Where every group's names start in `columns`.
    pub(crate) starts: Vec<usize>,
    /// Column names of every group, `columns[starts[group] + offset]`.
    pub(crate) columns: Vec<String>,
    pub(crate) ignored: Vec<String>,
}

impl Layout {
    /// The display name of the file.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The 1-based line of the header row.
    pub fn header_line(&self) -> u64 {
        self.header_line
    }

    /// The header's column names, as in the file (trimmed).
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The number of fields of every row.
    pub fn field_count(&self) -> usize {
        self.header.len()
    }

    /// Whether the file has a `time` column.
    pub fn has_time(&self) -> bool {
        self.has_time
    }

    /// Whether the file has a `root` column.
    pub fn has_root(&self) -> bool {
        self.has_root
    }

    /// Whether the file has a `contacts` column.
    pub fn has_contacts(&self) -> bool {
        self.has_contacts
    }

    /// The quantities, in the order of [`Chunk::values`].
    pub fn quantities(&self) -> &[String] {
        &self.quantities
    }

    /// The index of a quantity for [`Chunk::values`].
    pub fn quantity_index(&self, quantity: &str) -> Option<usize> {
        self.quantities.iter().position(|q| q == quantity)
    }

    /// Values per row of every quantity, when they all have the same number (a fixed-base
    /// model: the number of joints); see [`Layout::width`] otherwise.
    ///
    /// # Panics
    /// If the quantities have different widths.
    pub fn dof(&self) -> usize {
        common_width(&self.widths)
    }

    /// Values per row of quantity `quantity` (its number of coordinates).
    pub fn width(&self, quantity: usize) -> usize {
        self.widths[quantity]
    }

    /// The column name of coordinate `joint` of quantity `quantity`.
    pub fn column(&self, quantity: usize, joint: usize) -> &str {
        assert!(
            joint < self.widths[quantity],
            "joint index {joint} out of range"
        );
        &self.columns[self.starts[quantity] + joint]
    }

    /// Columns present in the file that nobody asked for (empty in strict mode).
    pub fn ignored_columns(&self) -> &[String] {
        &self.ignored
    }

    pub(crate) fn parse(file: &str, line: u64, fields: &[&[u8]], wanted: Wanted) -> Result<Layout> {
        let mut header = Vec::with_capacity(fields.len());
        for (i, field) in fields.iter().enumerate() {
            match std::str::from_utf8(field.trim_ascii()) {
                Ok(name) => header.push(name.to_owned()),
                Err(_) => {
                    return Err(Error::NotUtf8 {
                        file: file.to_owned(),
                        line,
                        field: i + 1,
                        column: None,
                        text: excerpt(field),
                    })
                }
            }
        }
        let mut position: HashMap<&str, usize> = HashMap::with_capacity(header.len());
        for (i, name) in header.iter().enumerate() {
            if let Some(first) = position.insert(name, i) {
                return Err(Error::DuplicateColumn {
                    file: file.to_owned(),
                    line,
                    column: name.clone(),
                    first: first + 1,
                    second: i + 1,
                });
            }
        }

        let mut targets = vec![Target::Skip; header.len()];
        let mut has_time = false;
        let mut has_root = false;
        let mut has_contacts = false;
        for (i, name) in header.iter().enumerate() {
            if name == TIME {
                targets[i] = Target::Time;
                has_time = true;
            } else if name == ROOT {
                targets[i] = Target::Root;
                has_root = true;
            } else if name == CONTACTS {
                targets[i] = Target::Contacts;
                has_contacts = true;
            }
        }

        let (quantities, widths, columns) = match wanted {
            Wanted::Request(request) => {
                let widths: Vec<usize> = request.names.iter().map(Vec::len).collect();
                let mut columns = Vec::with_capacity(widths.iter().sum());
                let mut missing = Vec::new();
                for (group, quantity) in request.quantities.iter().enumerate() {
                    for (offset, joint) in request.names[group].iter().enumerate() {
                        let name = column_name(quantity, joint);
                        match position.get(name.as_str()) {
                            Some(&i) if targets[i] == Target::Skip => {
                                targets[i] = Target::Value {
                                    group,
                                    offset,
                                    width: widths[group],
                                }
                            }
                            _ => missing.push(name.clone()),
                        }
                        columns.push(name);
                    }
                }
                if !missing.is_empty() {
                    let unmatched: Vec<&str> = header
                        .iter()
                        .zip(&targets)
                        .filter(|(_, t)| **t == Target::Skip)
                        .map(|(n, _)| n.as_str())
                        .collect();
                    let hints = missing_hints(&header, &unmatched, &missing);
                    return Err(Error::MissingColumns {
                        file: file.to_owned(),
                        line,
                        columns: missing,
                        hints,
                    });
                }
                (request.quantities.clone(), widths, columns)
            }
            Wanted::AllNumeric => {
                let mut columns = Vec::new();
                let width = targets.iter().filter(|t| **t == Target::Skip).count();
                for (i, name) in header.iter().enumerate() {
                    if targets[i] == Target::Skip {
                        targets[i] = Target::Value {
                            group: 0,
                            offset: columns.len(),
                            width,
                        };
                        columns.push(name.clone());
                    }
                }
                (vec![String::new()], vec![columns.len()], columns)
            }
        };

        let ignored: Vec<String> = header
            .iter()
            .zip(&targets)
            .filter(|(_, t)| **t == Target::Skip)
            .map(|(n, _)| n.clone())
            .collect();
        if let Wanted::Request(request) = wanted {
            if request.strict && !ignored.is_empty() {
                return Err(Error::UnknownColumns {
                    file: file.to_owned(),
                    line,
                    columns: ignored,
                });
            }
        }

        let plan = targets
            .iter()
            .enumerate()
            .filter(|(_, t)| **t != Target::Skip)
            .map(|(i, t)| (i, *t))
            .collect();
        let starts = widths
            .iter()
            .scan(0, |start, w| {
                let s = *start;
                *start += w;
                Some(s)
            })
            .collect();
        Ok(Layout {
            file: file.to_owned(),
            header_line: line,
            header,
            plan,
            targets,
            has_time,
            has_root,
            has_contacts,
            quantities,
            widths,
            starts,
            columns,
            ignored,
        })
    }
}

/// Most "did you mean" hints in one message.
const MAX_HINTS: usize = 3;

/// Why a header matched nothing, where a guess is possible: a one-field header holding another
/// separator, and header names spelled nearly like a missing column.
fn missing_hints(header: &[String], unmatched: &[&str], missing: &[String]) -> Vec<String> {
    let mut hints = Vec::new();
    if header.len() == 1 {
        let separator = [(';', "`;`"), ('\t', "tab"), ('|', "`|`")]
            .into_iter()
            .find(|(c, _)| header[0].contains(*c));
        if let Some((_, name)) = separator {
            hints.push(format!("header has 1 field: is the file {name}-separated?"));
            return hints;
        }
    }
    for name in unmatched {
        if hints.len() == MAX_HINTS {
            break;
        }
        let best = missing
            .iter()
            .map(|m| (edit_distance(name, m), m))
            .filter(|(d, m)| *d > 0 && *d <= 2 && *d * 4 <= m.chars().count())
            .min_by_key(|(d, _)| *d);
        if let Some((_, m)) = best {
            hints.push(format!("`{name}` ignored: did you mean `{m}`?"));
        }
    }
    hints
}

/// The Levenshtein distance between two names (case-insensitive: a difference of case only
/// counts one edit).
fn edit_distance(a: &str, b: &str) -> usize {
    if a.eq_ignore_ascii_case(b) {
        return usize::from(a != b);
    }
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}
