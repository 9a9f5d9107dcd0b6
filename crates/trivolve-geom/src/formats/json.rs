//! The JSON layer under the mesh and GeoJSON readers, on `serde_json`.
//!
//! A text is checked once as a whole (RFC 8259, and nesting limited to
//! [`MAX_DEPTH`], so hostile input cannot overflow the stack of the walk),
//! then walked as [`Node`]s: each one a `RawValue` borrowed from the text, so
//! it knows where it starts. serde_json reports a line and column for its own
//! errors but not for values, and the readers need the line of a value both
//! for errors ("line 40: triangles[4]: ...", where the fault is found after
//! parsing, e.g. an index past the end) and for valid input (the origin line
//! of every GeoJSON point).
//!
//! Numbers are read from their own text: a coordinate with Rust's correctly
//! rounded `str::parse::<f64>`, so it round-trips bit for bit; an index as an
//! integer only ("3.0" is not an index); a number of a value kept as it is (a
//! mesh's unknown keys) as `u64`, else `i64`, else `f64`. So this crate needs
//! neither serde_json's `float_roundtrip` (which, by feature unification,
//! would change how every crate of the workspace reads floats) nor its
//! `arbitrary_precision`; strings are decoded by serde_json.

use serde::de::{Deserializer as _, MapAccess, Visitor};
use serde_json::value::RawValue;

use super::{ParseError, Reason};

/// Values nested deeper than this (inside more arrays and objects) are
/// refused; a mesh needs 3 levels, GeoJSON a few more.
pub(crate) const MAX_DEPTH: usize = 128;

/// A whole JSON text, checked.
pub(crate) struct Document<'a> {
    text: Text<'a>,
    root: &'a RawValue,
}

/// The text with the offsets of its line breaks.
struct Text<'a> {
    text: &'a str,
    /// Byte offset of every `\n`, ascending: a value's line is found by bisection.
    newlines: Vec<usize>,
}

/// One value of a [`Document`].
#[derive(Clone, Copy)]
pub(crate) struct Node<'d> {
    text: &'d Text<'d>,
    raw: &'d RawValue,
}

/// Checks `text` as one JSON value (surrounded only by blanks).
pub(crate) fn parse(text: &str) -> Result<Document<'_>, ParseError> {
    // A UTF-8 byte-order mark is not JSON, but editors write it; skip it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let newlines = text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(i, _)| i).collect();
    let text = Text { text, newlines };
    match serde_json::from_str::<&RawValue>(text.text) {
        Ok(root) => {
            text.check_depth()?;
            Ok(Document { text, root })
        }
        Err(e) => Err(text.error(&e, 0)),
    }
}

/// serde_json's message without its " at line L column C" suffix (the
/// position is kept in [`ParseError`]'s own fields).
fn message(e: &serde_json::Error) -> String {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    if let Some(m) = full.strip_suffix(&suffix) {
        return m.to_string();
    }
    full
}

impl Document<'_> {
    pub fn root(&self) -> Node<'_> {
        Node { text: &self.text, raw: self.root }
    }
}

impl Text<'_> {
    /// Refuses a value inside more than [`MAX_DEPTH`] arrays and objects.
    /// serde_json skips a `RawValue` without a depth limit, and each level
    /// of the walk is a call (and a read of what it holds), so this bounds
    /// both its stack and its time. Runs on checked JSON, where a bracket
    /// outside a string is structure.
    fn check_depth(&self) -> Result<(), ParseError> {
        let (mut depth, mut in_string, mut escaped) = (0usize, false, false);
        for (i, b) in self.text.bytes().enumerate() {
            if in_string {
                match b {
                    _ if escaped => escaped = false,
                    b'\\' => escaped = true,
                    b'"' => in_string = false,
                    _ => {}
                }
                continue;
            }
            match b {
                b']' | b'}' => depth = depth.saturating_sub(1),
                b' ' | b'\t' | b'\r' | b'\n' | b',' | b':' => {}
                // Any other byte is (part of) a value at `depth`.
                _ if depth > MAX_DEPTH => {
                    let (line, column) = self.position(i);
                    let reason = Reason::Json(format!("nested deeper than {MAX_DEPTH} levels"));
                    return Err(ParseError::at(line, column, reason));
                }
                b'[' | b'{' => depth += 1,
                b'"' => in_string = true,
                _ => {}
            }
        }
        Ok(())
    }

    /// 1-based line and column (in characters) of a byte offset.
    fn position(&self, offset: usize) -> (usize, usize) {
        let line = self.line_at(offset);
        let start = self.line_start(line);
        (line, self.text.get(start..offset).map_or(1, |s| s.chars().count() + 1))
    }

    /// Byte offset in the text of a value borrowed from it.
    fn offset(&self, raw: &RawValue) -> usize {
        // A RawValue parsed from `self.text` is a slice of it.
        (raw.get().as_ptr() as usize).saturating_sub(self.text.as_ptr() as usize).min(self.text.len())
    }

    /// 1-based line of a byte offset.
    fn line_at(&self, offset: usize) -> usize {
        self.newlines.partition_point(|&nl| nl < offset) + 1
    }

    /// Byte offset where 1-based `line` starts.
    fn line_start(&self, line: usize) -> usize {
        match line {
            0 | 1 => 0,
            l => self.newlines.get(l - 2).map_or(self.text.len(), |nl| nl + 1),
        }
    }

    /// A serde_json error met while reading the part of the text that starts
    /// at byte `base`, placed in the whole text: the line and the column (in
    /// characters, as every reader counts them) of the token at fault.
    fn error(&self, e: &serde_json::Error, base: usize) -> ParseError {
        let reason = Reason::Json(message(e));
        if e.line() == 0 {
            return ParseError::at_line(self.line_at(base), reason);
        }
        // serde_json's column counts the bytes of its line up to and with the
        // token at fault; its lines are those of the part read.
        let line = self.line_at(base) + e.line() - 1;
        if e.column() == 0 && line > 1 && !e.is_eof() {
            // The fault is the line break itself (`-` then a new line): it
            // belongs to the line it ends. (An unexpected end after a last
            // line break is on the line after it, as every reader counts.)
            let line = line - 1;
            let start = self.line_start(line);
            let end = self.line_start(line + 1).saturating_sub(1).max(start);
            let column = self.text.get(start..end).map_or(1, |s| s.chars().count() + 1);
            return ParseError::at(line, column, reason);
        }
        let line_start = self.line_start(line);
        let start = if e.line() == 1 { base } else { line_start };
        let end = (start + e.column()).min(self.text.len());
        let column = self.text.get(line_start..end).map_or(e.column(), |s| s.chars().count()).max(1);
        ParseError::at(line, column, reason)
    }
}

impl<'d> Node<'d> {
    fn source(&self) -> &'d str {
        self.raw.get()
    }

    /// The 1-based line where this value starts.
    pub fn line(&self) -> usize {
        self.text.line_at(self.text.offset(self.raw))
    }

    fn kind(&self) -> Kind {
        // The text is one checked value, so its first byte says its type.
        match self.source().as_bytes().first() {
            Some(b'{') => Kind::Object,
            Some(b'[') => Kind::Array,
            Some(b'"') => Kind::String,
            Some(b't' | b'f') => Kind::Bool,
            Some(b'n') => Kind::Null,
            _ => Kind::Number,
        }
    }

    pub fn is_null(&self) -> bool {
        self.source() == "null"
    }

    pub fn is_object(&self) -> bool {
        self.source().starts_with('{')
    }

    fn is_number(&self) -> bool {
        self.kind() == Kind::Number
    }

    /// A serde_json error while decoding this value (a string that is not
    /// Unicode, such as a lone surrogate escape), placed in the whole text.
    fn decode_error(&self, e: &serde_json::Error) -> ParseError {
        self.text.error(e, self.text.offset(self.raw))
    }

    /// The members of an object in document order (repeated keys kept);
    /// `None` for any other value.
    pub fn members(&self) -> Result<Option<Vec<(String, Node<'d>)>>, ParseError> {
        if !self.is_object() {
            return Ok(None);
        }
        let mut de = serde_json::Deserializer::from_str(self.source());
        let members = de.deserialize_map(MembersVisitor).map_err(|e| self.decode_error(&e))?;
        Ok(Some(members.into_iter().map(|(k, raw)| (k, Node { text: self.text, raw })).collect()))
    }

    /// The value of member `key` of an object (the last one, if repeated, as
    /// `serde_json` does); `None` for a missing key or a non-object.
    pub fn get(&self, key: &str) -> Result<Option<Node<'d>>, ParseError> {
        Ok(self.members()?.and_then(|m| m.into_iter().rev().find(|(k, _)| k == key).map(|(_, v)| v)))
    }

    /// The items of an array; `None` for any other value.
    pub fn as_array(&self) -> Option<Vec<Node<'d>>> {
        if !self.source().starts_with('[') {
            return None;
        }
        let raws: Vec<&'d RawValue> = serde_json::from_str(self.source()).ok()?;
        Some(raws.into_iter().map(|raw| Node { text: self.text, raw }).collect())
    }

    /// The string; `None` for any other value (or a string that is not Unicode).
    pub fn as_str(&self) -> Option<String> {
        if self.kind() != Kind::String {
            return None;
        }
        self.string().ok()
    }

    /// The string of a string value, decoded by serde_json: an error for a
    /// lone surrogate escape, which no Rust string can hold.
    fn string(&self) -> Result<String, ParseError> {
        serde_json::from_str(self.source()).map_err(|e| self.decode_error(&e))
    }

    /// An error at this value's line about `element`.
    pub fn error(&self, element: &str, reason: Reason) -> ParseError {
        ParseError::at_line(self.line(), reason).in_element(element)
    }

    /// "expected `expected`, found an object" at this value.
    pub fn unexpected(&self, element: &str, expected: &str) -> ParseError {
        let found = match self.kind() {
            Kind::String => self.as_str().map_or_else(|| self.source().to_string(), |s| format!("\"{s}\"")),
            Kind::Number | Kind::Bool => self.source().to_string(),
            kind => kind.name().to_string(),
        };
        self.error(element, Reason::Expected { expected: expected.into(), found })
    }

    /// A finite coordinate, exactly as written.
    pub fn coordinate(&self, element: &str) -> Result<f64, ParseError> {
        if !self.is_number() {
            return Err(self.unexpected(element, "a number"));
        }
        match self.source().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.error(element, Reason::NotFinite { token: self.source().to_string() })),
        }
    }

    /// A vertex index: a non-negative integer below `count`.
    pub fn index(&self, element: &str, count: usize, items: &'static str) -> Result<u32, ParseError> {
        if !self.is_number() {
            return Err(self.unexpected(element, "a vertex index"));
        }
        let t = self.source();
        // Integers only; "3.0" or "3e0" is not an index.
        if !t.bytes().all(|b| b.is_ascii_digit() || b == b'-') {
            let reason = Reason::Expected { expected: "an integer vertex index".into(), found: t.to_string() };
            return Err(self.error(element, reason));
        }
        match t.parse::<u32>() {
            Ok(index) if (index as usize) < count => Ok(index),
            // Negative, too large for u32, or past the end.
            _ => Err(self.error(element, Reason::IndexOutOfRange { index: t.to_string(), count, items })),
        }
    }

    /// The value as a `serde_json::Value`, for keys kept as they are:
    /// numbers keep their integer form when they have one (`u64`, else
    /// `i64`) and are otherwise read exactly as `f64`. An error names the
    /// element inside the value, e.g. `criteria.a[2]`, after `element`.
    pub fn to_serde(self, element: &str) -> Result<serde_json::Value, ParseError> {
        use serde_json::Value;
        Ok(match self.kind() {
            Kind::Null => Value::Null,
            Kind::Bool => Value::Bool(self.source() == "true"),
            Kind::Number => {
                let t = self.source();
                if let Ok(u) = t.parse::<u64>() {
                    Value::from(u)
                } else if let Ok(i) = t.parse::<i64>() {
                    Value::from(i)
                } else {
                    match t.parse::<f64>().ok().and_then(serde_json::Number::from_f64) {
                        Some(n) => Value::Number(n),
                        None => return Err(self.error(element, Reason::NotFinite { token: t.to_string() })),
                    }
                }
            }
            Kind::String => Value::String(self.string().map_err(|e| e.in_element(element))?),
            Kind::Array => Value::Array(
                self.as_array()
                    .unwrap_or_default()
                    .iter()
                    .enumerate()
                    .map(|(i, item)| item.to_serde(&format!("{element}[{i}]")))
                    .collect::<Result<_, _>>()?,
            ),
            Kind::Object => {
                let mut map = serde_json::Map::new();
                // A repeated key: the last value wins, as in serde_json.
                for (key, value) in self.members()?.unwrap_or_default() {
                    let value = value.to_serde(&format!("{element}.{key}"))?;
                    map.insert(key, value);
                }
                Value::Object(map)
            }
        })
    }
}

/// The JSON type of a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Null,
    Bool,
    Number,
    String,
    Array,
    Object,
}

impl Kind {
    /// For "expected ..., found an array" messages.
    fn name(self) -> &'static str {
        match self {
            Kind::Null => "null",
            Kind::Bool => "a boolean",
            Kind::Number => "a number",
            Kind::String => "a string",
            Kind::Array => "an array",
            Kind::Object => "an object",
        }
    }
}

/// An object's members as borrowed raw values, in document order.
struct MembersVisitor;

impl<'de> Visitor<'de> for MembersVisitor {
    type Value = Vec<(String, &'de RawValue)>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut members = Vec::new();
        while let Some(member) = map.next_entry()? {
            members.push(member);
        }
        Ok(members)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_parse_correctly_rounded() {
        // Decimal strings whose nearest f64 a two-step (round, then scale) parse can miss.
        for t in
            ["0.12345678901234567", "9007199254740993", "1.7976931348623157e308", "5e-324", "2.2250738585072011e-308"]
        {
            let doc = parse(t).unwrap();
            assert_eq!(doc.root().coordinate("x").unwrap().to_bits(), t.parse::<f64>().unwrap().to_bits(), "{t}");
        }
        for x in crate::generate::uniform(2000, 5).iter().flat_map(|p| [p.x, p.y]) {
            let text = serde_json::to_string(&x).unwrap();
            assert_eq!(parse(&text).unwrap().root().coordinate("x").unwrap().to_bits(), x.to_bits());
        }
    }

    fn same_as_serde(text: &str) {
        let ours = parse(text).unwrap().root().to_serde("x").unwrap();
        let theirs: serde_json::Value = serde_json::from_str(text).unwrap();
        assert_eq!(ours, theirs, "{text}");
    }

    #[test]
    fn kept_values_read_as_serde_json_reads_them() {
        same_as_serde(r#"{"a": [1, -2, 3.5, 1e3, -0.0, true, false, null], "b": {"c": "d\n\u00e9\ud83d\ude00\"\\/"}}"#);
        same_as_serde("  [ ]  ");
        same_as_serde("{}");
        same_as_serde("\"\"");
        same_as_serde("18446744073709551615");
        same_as_serde("-9223372036854775808");
        same_as_serde(r#"{"k": 1, "k": 2}"#);
        // Correctly rounded, where serde_json without `float_roundtrip` may miss by one unit.
        let value = parse("[0.12345678901234567]").unwrap().root().to_serde("x").unwrap();
        assert_eq!(value[0].as_f64().unwrap().to_bits(), "0.12345678901234567".parse::<f64>().unwrap().to_bits());
        // The integer -0 stays the integer 0, as this reader has always read it.
        assert_eq!(parse("-0").unwrap().root().to_serde("x").unwrap(), serde_json::json!(0));
        let e = parse("{\"a\": [1,\n1e999]}").unwrap().root().to_serde("criteria").unwrap_err();
        assert_eq!(e.to_string(), "line 2: criteria.a[1]: coordinate is not finite ('1e999')");
    }

    #[test]
    fn values_know_their_line() {
        let doc = parse("\u{feff}{\n\"a\":\n[1,\n2]}").unwrap();
        let n = doc.root();
        assert_eq!(n.line(), 1);
        let a = n.get("a").unwrap().unwrap();
        assert_eq!(a.line(), 3);
        assert_eq!(a.as_array().unwrap()[1].line(), 4);
    }

    #[test]
    fn repeated_keys_keep_the_last_value() {
        let doc = parse(r#"{"k": 1, "k": 2}"#).unwrap();
        assert_eq!(doc.root().get("k").unwrap().unwrap().source(), "2");
        assert_eq!(doc.root().members().unwrap().unwrap().len(), 2);
    }

    #[test]
    fn malformed_json_is_refused_with_line_and_column() {
        for (text, line, column) in [
            ("[1, 2", 1, 5),
            ("{\n  \"a\": [1 2]\n}", 2, 11),
            ("[01]", 1, 3),
            ("[1.]", 1, 4),
            ("[-]", 1, 3),
            ("[NaN]", 1, 2),
            ("[Infinity]", 1, 2),
            ("{\"a\" 1}", 1, 6),
            ("{a: 1}", 1, 2),
            ("[\"\\x\"]", 1, 4),
            ("\"abc", 1, 4),
            ("[1] [2]", 1, 5),
            ("", 1, 1),
            ("[tru]", 1, 5),
            ("[\"é\", x]", 1, 7),
        ] {
            let e = parse(text).err().unwrap();
            assert_eq!((e.line, e.column), (Some(line), Some(column)), "{text:?}: {e}");
            assert!(matches!(e.reason, Reason::Json(_)), "{text:?}");
        }
        assert_eq!(parse("[1, 2").err().unwrap().to_string(), "line 1: invalid JSON: EOF while parsing a list");
    }

    #[test]
    fn strings_that_are_not_unicode_are_refused_where_they_are_read() {
        let doc = parse("{\"a\":\n[\"\\ud800\"]}").unwrap();
        let e = doc.root().to_serde("mesh").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert_eq!(e.element.as_deref(), Some("mesh.a[0]"));
        assert!(matches!(e.reason, Reason::Json(_)), "{e}");
        let doc = parse("{\"\\udc00\": 1}").unwrap();
        assert!(doc.root().get("a").is_err());
    }

    #[test]
    fn deep_nesting_is_refused_not_a_stack_overflow() {
        let nested = |levels: usize, inner: &str| format!("{}{inner}{}", "[".repeat(levels), "]".repeat(levels));
        let e = parse(&nested(100_000, "")).err().unwrap();
        assert_eq!(e.to_string(), "line 1: invalid JSON: nested deeper than 128 levels");
        assert_eq!(e.column, Some(MAX_DEPTH + 2));
        // As before: a value inside 128 arrays is read, one inside 129 is not.
        assert!(parse(&nested(MAX_DEPTH, "1")).is_ok());
        assert!(parse(&nested(MAX_DEPTH + 1, "")).is_ok());
        assert!(parse(&nested(MAX_DEPTH + 1, "1")).is_err());
        assert!(parse(&format!("[\"{}\"]", "[".repeat(1000))).is_ok(), "brackets in a string are not nesting");
    }

    #[test]
    fn indices_must_be_integers_in_range() {
        let idx = |t: &str| parse(t).unwrap().root().index("triangles[4][1]", 12, "points");
        assert_eq!(idx("11"), Ok(11));
        assert_eq!(idx("99").unwrap_err().to_string(), "line 1: triangles[4][1]: index 99 out of range (12 points)");
        assert!(matches!(idx("-1").unwrap_err().reason, Reason::IndexOutOfRange { ref index, .. } if index == "-1"));
        assert!(matches!(idx("-0").unwrap_err().reason, Reason::IndexOutOfRange { .. }));
        assert!(matches!(idx("1.0").unwrap_err().reason, Reason::Expected { .. }));
        assert!(matches!(
            idx("123456789012345678901234567890123456789012").unwrap_err().reason,
            Reason::IndexOutOfRange { .. }
        ));
        assert!(matches!(idx("\"3\"").unwrap_err().reason, Reason::Expected { .. }));
    }
}
