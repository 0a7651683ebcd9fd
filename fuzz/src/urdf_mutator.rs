//! A structure-aware mutator for URDF text: it edits numbers, joint types, link references,
//! names and whole `<link>`/`<joint>` elements, so that most mutants stay well-formed XML and
//! reach the importer's checks (and the algorithms) instead of the XML parser's errors.
//!
//! Every function works on text (no XML library), finding attributes as ` name="value"` and
//! elements as `<tag ...>...</tag>` or `<tag .../>`: crude, but enough to keep the structure.
use crate::{pick, Rng};

/// Attributes whose values are numbers (or lists of three numbers).
const NUMERIC_ATTRS: &[&str] = &[
    "xyz",
    "rpy",
    "value",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "effort",
    "velocity",
    "multiplier",
    "offset",
];

/// Replacement numbers: edges of f64, non-finite spellings, signs, forms Rust's parser rejects.
const INTERESTING: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "0.5",
    "1e-12",
    "-1e-9",
    "1e-300",
    "5e-324",
    "2.2250738585072014e-308",
    "1e6",
    "1e12",
    "1e300",
    "1.7976931348623157e308",
    "1e309",
    "-1e309",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "3.141592653589793",
    "1.5707963267948966",
    "+1",
    ".5",
    "1.",
    "0x10",
    "1_0",
    "",
    "1 2",
    "1 2 3 4",
];

const JOINT_TYPES: &[&str] = &[
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
    "Revolute",
    "",
];

const ELEMENTS: &[&str] = &[
    "link", "joint", "inertial", "inertia", "origin", "axis", "limit", "mimic", "mass", "parent",
    "child",
];

/// Byte ranges of the values of attribute `attr` (` attr="value"`).
pub fn attribute_values(text: &str, attr: &str) -> Vec<(usize, usize)> {
    let pattern = format!("{attr}=\"");
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = text[from..].find(&pattern) {
        let at = from + k;
        let start = at + pattern.len();
        let preceded = at > 0 && bytes[at - 1].is_ascii_whitespace();
        match text[start..].find('"') {
            Some(len) => {
                if preceded {
                    out.push((start, start + len));
                }
                from = start + len + 1;
            }
            None => break,
        }
    }
    out
}

/// Byte ranges of whole elements `<tag …/>` or `<tag …>…</tag>` (no nesting of the same tag).
pub fn elements(text: &str, tag: &str) -> Vec<(usize, usize)> {
    let open = format!("<{tag}");
    let close = format!("</{tag}>");
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = text[from..].find(&open) {
        let start = from + k;
        let after = start + open.len();
        let next = bytes.get(after).copied();
        if !matches!(next, Some(b' ' | b'\t' | b'\n' | b'\r' | b'>' | b'/')) {
            from = after;
            continue;
        }
        let Some(gt) = text[after..].find('>') else {
            break;
        };
        let tag_end = after + gt + 1;
        let end = if bytes[tag_end - 2] == b'/' {
            tag_end
        } else {
            match text[tag_end..].find(&close) {
                Some(c) => tag_end + c + close.len(),
                None => tag_end,
            }
        };
        out.push((start, end));
        from = end;
    }
    out
}

/// The `name` attribute of every `<link>`.
pub fn link_names(text: &str) -> Vec<String> {
    elements(text, "link")
        .into_iter()
        .filter_map(|(s, e)| {
            let el = &text[s..e];
            attribute_values(el, "name")
                .first()
                .map(|&(a, b)| el[a..b].to_string())
        })
        .collect()
}

fn replace(text: &str, (s, e): (usize, usize), with: &str) -> String {
    let mut out = String::with_capacity(text.len() + with.len());
    out.push_str(&text[..s]);
    out.push_str(with);
    out.push_str(&text[e..]);
    out
}

fn number(rng: &mut Rng, old: &str) -> String {
    match rng.below(3) {
        0 => pick(rng, INTERESTING).to_string(),
        1 => {
            let x: f64 = old.trim().parse().unwrap_or(1.0);
            let factor = *pick(rng, &[-1.0, 2.0, 0.5, 1e6, 1e-6, 1.0 + 1e-9, 0.0, 1e150]);
            format!("{}", x * factor)
        }
        _ => {
            // A random value over many magnitudes.
            let mantissa = (rng.next_u64() % 2001) as f64 / 1000.0 - 1.0;
            let exponent = rng.below(41) as i32 - 20;
            format!("{:e}", mantissa * 10f64.powi(exponent))
        }
    }
}

fn mutate_number(text: &str, rng: &mut Rng) -> Option<String> {
    let candidates: Vec<(usize, usize)> = NUMERIC_ATTRS
        .iter()
        .flat_map(|a| attribute_values(text, a))
        .collect();
    if candidates.is_empty() {
        return None;
    }
    let range = *pick(rng, &candidates);
    let value = &text[range.0..range.1];
    let tokens: Vec<&str> = value.split_whitespace().collect();
    let new = if tokens.is_empty() || rng.below(8) == 0 {
        number(rng, value)
    } else {
        let k = rng.below(tokens.len());
        let mut t: Vec<String> = tokens.iter().map(|s| s.to_string()).collect();
        t[k] = number(rng, tokens[k]);
        t.join(" ")
    };
    Some(replace(text, range, &new))
}

fn swap_numbers(text: &str, rng: &mut Rng) -> Option<String> {
    let mut c: Vec<(usize, usize)> = NUMERIC_ATTRS
        .iter()
        .flat_map(|a| attribute_values(text, a))
        .collect();
    if c.len() < 2 {
        return None;
    }
    c.sort();
    let i = rng.below(c.len());
    let j = rng.below(c.len());
    let (a, b) = (c[i.min(j)], c[i.max(j)]);
    if a == b {
        return None;
    }
    let (va, vb) = (text[a.0..a.1].to_string(), text[b.0..b.1].to_string());
    // Replace the later one first so that the earlier range stays valid.
    let t = replace(text, b, &va);
    Some(replace(&t, a, &vb))
}

fn mutate_joint_type(text: &str, rng: &mut Rng) -> Option<String> {
    let joints = elements(text, "joint");
    if joints.is_empty() {
        return None;
    }
    let (s, e) = *pick(rng, &joints);
    let el = &text[s..e];
    let types = attribute_values(el, "type");
    let &(a, b) = types.first()?;
    let new = *pick::<&str>(rng, JOINT_TYPES);
    Some(replace(text, (s + a, s + b), new))
}

fn rewire(text: &str, rng: &mut Rng) -> Option<String> {
    let refs = attribute_values(text, "link");
    if refs.is_empty() {
        return None;
    }
    let range = *pick(rng, &refs);
    let names = link_names(text);
    let new = if names.is_empty() || rng.below(6) == 0 {
        "no_such_link".to_string()
    } else {
        pick(rng, &names).clone()
    };
    Some(replace(text, range, &new))
}

fn delete_element(text: &str, rng: &mut Rng) -> Option<String> {
    let tag = pick(rng, ELEMENTS);
    let found = elements(text, tag);
    if found.is_empty() {
        return None;
    }
    Some(replace(text, *pick(rng, &found), ""))
}

fn duplicate_element(text: &str, rng: &mut Rng) -> Option<String> {
    let tag = *pick(rng, &["link", "joint"]);
    let found = elements(text, tag);
    if found.is_empty() {
        return None;
    }
    let (s, e) = *pick(rng, &found);
    let mut copy = text[s..e].to_string();
    if rng.below(3) > 0 {
        // Rename the copy (and, for a joint, sometimes give it another child).
        if let Some(&(a, b)) = attribute_values(&copy, "name").first() {
            let renamed = format!("{}_dup{}", &copy[a..b], rng.below(100));
            copy = replace(&copy, (a, b), &renamed);
        }
    }
    let at = if rng.below(2) == 0 { e } else { s };
    Some(replace(text, (at, at), &copy))
}

fn add_body(text: &str, rng: &mut Rng) -> Option<String> {
    let end = text.rfind("</robot>")?;
    let names = link_names(text);
    let parent = if names.is_empty() {
        "base".to_string()
    } else {
        pick(rng, &names).clone()
    };
    let id = rng.below(1000);
    let axis = *pick(
        rng,
        &[
            "1 0 0",
            "0 1 0",
            "0 0 1",
            "0 0 0",
            "0.6 0.8 0",
            "1e-300 0 0",
        ],
    );
    let mass = *pick(rng, &["1", "0", "1e-9", "1e6", "0.1"]);
    let inertial = if rng.below(4) == 0 {
        String::new()
    } else {
        format!(
            "<inertial><origin xyz=\"0 0 {}\" rpy=\"0 0 0\"/><mass value=\"{mass}\"/>\
             <inertia ixx=\"{i}\" ixy=\"0\" ixz=\"0\" iyy=\"{i}\" iyz=\"0\" izz=\"{i}\"/></inertial>",
            number(rng, "0.1"),
            i = pick(rng, &["0.01", "0", "1e-12", "1"]),
        )
    };
    let new = format!(
        "<link name=\"fz{id}\">{inertial}</link>\n<joint name=\"fzj{id}\" type=\"{ty}\">\
         <parent link=\"{parent}\"/><child link=\"fz{id}\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>\
         <axis xyz=\"{axis}\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
        ty = pick(rng, JOINT_TYPES),
    );
    Some(replace(text, (end, end), &new))
}

fn rename(text: &str, rng: &mut Rng) -> Option<String> {
    let found = attribute_values(text, "name");
    if found.is_empty() {
        return None;
    }
    let range = *pick(rng, &found);
    let names = link_names(text);
    let new = match rng.below(5) {
        0 if !names.is_empty() => pick(rng, &names).clone(),
        1 => String::new(),
        2 => "a&amp;b&lt;c&quot;".to_string(),
        3 => "é ü\u{1F916}".to_string(),
        _ => format!("{}x", &text[range.0..range.1]),
    };
    Some(replace(text, range, &new))
}

/// One structure-aware mutation of URDF text; `None` when the chosen one does not apply.
pub fn mutate(text: &str, rng: &mut Rng) -> Option<String> {
    match rng.below(10) {
        0..=2 => mutate_number(text, rng),
        3 => swap_numbers(text, rng),
        4 => mutate_joint_type(text, rng),
        5 => rewire(text, rng),
        6 => delete_element(text, rng),
        7 => duplicate_element(text, rng),
        8 => add_body(text, rng),
        _ => rename(text, rng),
    }
}
