//! The XML layer of the URDF reader: quick-xml's events into a flat tree of elements that keep
//! their byte offsets, so that every later error can say `line L, column C` and the element.
//!
//! One pass over quick-xml's pull parser, no recursion (the open elements are a `Vec`), no
//! unescaping until an attribute is read (an entity the dynamics never reads cannot refuse the
//! file). quick-xml checks the syntax of each piece of markup; the nesting (a closing tag that
//! closes nothing, or not the element that is open, an element not closed at the end) is checked
//! here, against the stack of open elements, so the message can name the open element and where
//! it starts.
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::borrow::Cow;

/// Real URDFs nest fewer than ten elements deep; a file nested deeper than this is not a robot
/// description (and would only make every later walk long).
pub(super) const MAX_NESTING: usize = 256;

/// One element: its name as written (with any prefix), where its `<` is, its attributes and its
/// child elements.
pub(super) struct Element<'a> {
    pub name: &'a str,
    pub at: usize,
    pub attributes: Vec<Attribute<'a>>,
    pub children: Vec<usize>,
}

/// An attribute: name, value as written (not unescaped), offset of the value's first byte.
pub(super) struct Attribute<'a> {
    pub name: &'a str,
    pub raw: &'a str,
    pub at: usize,
}

/// A parsed document: the elements in document order, `elements[0]` the root element.
pub(super) struct Document<'a> {
    text: &'a str,
    pub elements: Vec<Element<'a>>,
}

/// `line L, column C` (both from 1; columns count characters) of a byte offset of `text`.
pub(super) fn position(text: &str, at: usize) -> String {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |k| k + 1);
    let column = before[line_start..].chars().count() + 1;
    format!("line {line}, column {column}")
}

/// The byte offset of `part` (a slice borrowed from `text`) in `text`.
fn offset_in(text: &str, part: &[u8]) -> Option<usize> {
    let start = (part.as_ptr() as usize).checked_sub(text.as_ptr() as usize)?;
    (start + part.len() <= text.len()).then_some(start)
}

impl<'a> Document<'a> {
    /// Parses `text`; the error is one line naming the position (not yet "malformed URDF").
    pub fn parse(text: &'a str) -> Result<Self, String> {
        let mut reader = Reader::from_str(text);
        let config = reader.config_mut();
        config.check_end_names = false; // checked below, with the open element's position
        config.allow_unmatched_ends = true;
        let mut doc = Document {
            text,
            elements: Vec::new(),
        };
        let mut open: Vec<usize> = Vec::new();
        let mut closed_root = false;
        loop {
            let start = reader.buffer_position() as usize;
            let event = reader.read_event().map_err(|e| {
                let at = reader.error_position() as usize;
                format!("{}: {}", position(text, at), one_line(&e.to_string()))
            })?;
            match event {
                Event::Start(e) | Event::Empty(e) if closed_root => {
                    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    return Err(format!(
                        "{}: <{name}> after the end of the root element (a URDF is one <robot> element)",
                        position(text, start)
                    ));
                }
                Event::Start(e) => {
                    let index = doc.push(&e, start, open.last().copied())?;
                    open.push(index);
                    if open.len() > MAX_NESTING {
                        return Err(format!("elements nested deeper than {MAX_NESTING} levels"));
                    }
                }
                Event::Empty(e) => {
                    doc.push(&e, start, open.last().copied())?;
                    closed_root |= open.is_empty();
                }
                Event::End(e) => {
                    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    match open.pop() {
                        None => {
                            return Err(format!(
                                "{}: </{name}> closes no open element",
                                position(text, start)
                            ))
                        }
                        Some(o) if doc.elements[o].name != name => {
                            return Err(format!(
                                "{}: </{name}> does not close {} ({})",
                                position(text, start),
                                doc.label(o),
                                position(text, doc.elements[o].at)
                            ))
                        }
                        Some(_) => closed_root |= open.is_empty(),
                    }
                }
                Event::Eof => break,
                _ => {} // text, CDATA, comments, declarations, processing instructions, DOCTYPE
            }
        }
        if let Some(&o) = open.last() {
            return Err(format!(
                "{}: {} is not closed",
                position(text, doc.elements[o].at),
                doc.label(o)
            ));
        }
        if doc.elements.is_empty() {
            return Err("no XML element: a URDF is a <robot> element".into());
        }
        Ok(doc)
    }

    fn push(
        &mut self,
        e: &BytesStart<'_>,
        at: usize,
        parent: Option<usize>,
    ) -> Result<usize, String> {
        let text = self.text;
        let name_bytes = e.name().into_inner();
        let name = offset_in(text, name_bytes)
            .map(|o| &text[o..o + name_bytes.len()])
            .unwrap_or_default();
        if name.is_empty() {
            return Err(format!(
                "{}: \"<\" does not start a tag",
                position(text, at)
            ));
        }
        let mut attributes = Vec::new();
        for a in e.attributes().with_checks(false) {
            let a = a.map_err(|err| {
                use quick_xml::events::attributes::AttrError;
                // quick-xml counts from the byte after `<`.
                let (offset, what) = match err {
                    AttrError::ExpectedEq(p) => (p, "the attribute name is not followed by \"=\""),
                    AttrError::ExpectedValue(p) => (p, "\"=\" is not followed by a value"),
                    AttrError::UnquotedValue(p) => (p, "the attribute value is not quoted"),
                    AttrError::ExpectedQuote(p, _) => (p, "the quoted value is not closed"),
                    AttrError::Duplicated(p, _) => (p, "the attribute is given twice"),
                };
                format!("{}: <{name}>: {what}", position(text, at + 1 + offset))
            })?;
            let key = a.key.into_inner();
            let (Some(k), Some(v)) = (offset_in(text, key), offset_in(text, &a.value)) else {
                return Err(format!(
                    "{}: <{name}>: unreadable attribute",
                    position(text, at)
                ));
            };
            attributes.push(Attribute {
                name: &text[k..k + key.len()],
                raw: &text[v..v + a.value.len()],
                at: v,
            });
        }
        let index = self.elements.len();
        self.elements.push(Element {
            name,
            at,
            attributes,
            children: Vec::new(),
        });
        if let Some(p) = parent {
            self.elements[p].children.push(index);
        }
        Ok(index)
    }

    /// `line L, column C` of a byte offset.
    pub fn position(&self, at: usize) -> String {
        position(self.text, at)
    }

    /// `<joint name="j">`, or `<mass>` for an element without a name.
    pub fn label(&self, e: usize) -> String {
        let el = &self.elements[e];
        match el.attributes.iter().find(|a| a.name == "name") {
            Some(a) => format!("<{} name=\"{}\">", el.name, a.raw),
            None => format!("<{}>", el.name),
        }
    }

    /// `line L, column C: <element>: what`, at the element's `<`.
    pub fn error(&self, e: usize, what: impl std::fmt::Display) -> String {
        self.error_at(e, self.elements[e].at, what)
    }

    /// `line L, column C: <element>: what`, at a byte offset inside the element.
    pub fn error_at(&self, e: usize, at: usize, what: impl std::fmt::Display) -> String {
        format!("{}: {}: {what}", self.position(at), self.label(e))
    }

    /// The child elements of `e` named `name`, in document order.
    pub fn children<'d>(&'d self, e: usize, name: &'d str) -> impl Iterator<Item = usize> + 'd {
        self.elements[e]
            .children
            .iter()
            .copied()
            .filter(move |&c| self.elements[c].name == name)
    }

    /// The first child element of `e` named `name` (URDF readers take the first).
    pub fn child(&self, e: usize, name: &str) -> Option<usize> {
        self.children(e, name).next()
    }

    fn attribute(&self, e: usize, name: &str) -> Option<&Attribute<'a>> {
        self.elements[e].attributes.iter().find(|a| a.name == name)
    }

    /// The unescaped value of an attribute the dynamics reads; a xacro expression is an error.
    pub fn string(&self, e: usize, name: &str) -> Result<Option<Cow<'a, str>>, String> {
        let Some(a) = self.attribute(e, name) else {
            return Ok(None);
        };
        if a.raw.contains("${") || a.raw.contains("$(") {
            return Err(self.error_at(
                e,
                a.at,
                format_args!(
                    "{name}=\"{}\" is a xacro expression: expand the file with xacro first (xacro robot.urdf.xacro > robot.urdf)",
                    a.raw
                ),
            ));
        }
        quick_xml::escape::unescape(a.raw).map(Some).map_err(|err| {
            use quick_xml::escape::EscapeError;
            let what = match err {
                EscapeError::UnrecognizedEntity(_, entity) => format!("unknown entity &{entity};"),
                EscapeError::UnterminatedEntity(_) => "\"&\" without \";\" (write &amp;)".into(),
                EscapeError::InvalidCharRef(_) => "an invalid character reference".into(),
            };
            self.error_at(e, a.at, format_args!("{name}=\"{}\": {what}", a.raw))
        })
    }

    /// A required attribute.
    pub fn required(&self, e: usize, name: &str) -> Result<Cow<'a, str>, String> {
        self.string(e, name)?
            .ok_or_else(|| self.error(e, format_args!("no {name} attribute")))
    }

    /// An attribute holding one number.
    pub fn number(&self, e: usize, name: &str) -> Result<Option<f64>, String> {
        let Some(value) = self.string(e, name)? else {
            return Ok(None);
        };
        let at = self.attribute(e, name).map_or(0, |a| a.at);
        value
            .trim()
            .parse::<f64>()
            .map(Some)
            .map_err(|_| self.error_at(e, at, format_args!("{name}=\"{value}\" is not a number")))
    }

    /// An attribute holding three numbers separated by white space.
    pub fn vector3(&self, e: usize, name: &str) -> Result<Option<[f64; 3]>, String> {
        let Some(value) = self.string(e, name)? else {
            return Ok(None);
        };
        let at = self.attribute(e, name).map_or(0, |a| a.at);
        let mut v = [0.0; 3];
        let mut count = 0;
        for word in value.split_whitespace() {
            let x = word.parse::<f64>().map_err(|_| {
                self.error_at(e, at, format_args!("{name}=\"{value}\" is not a number"))
            })?;
            if count < 3 {
                v[count] = x;
            }
            count += 1;
        }
        if count != 3 {
            return Err(self.error_at(
                e,
                at,
                format_args!(
                    "{name}=\"{value}\": wrong vector element count, expected 3 found {count}"
                ),
            ));
        }
        Ok(Some(v))
    }

    /// Where the named attribute's value starts, or the element's `<`.
    pub fn at(&self, e: usize, name: &str) -> usize {
        self.attribute(e, name)
            .map_or(self.elements[e].at, |a| a.at)
    }
}

/// The message on one line (quick-xml's messages may hold line breaks).
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
