//! Turning what the readers report (bytes that are not UTF-8, TOML syntax,
//! serde's type and key errors) into located messages: the file, the key as
//! a path (`vehicles[0].mass`, from `serde_path_to_error`), the line and
//! column (from the document's spans) and what was expected. Nothing here
//! reads the English of another crate's message.

use std::path::Path;

use toml::de::{DeTable, DeValue};

use super::raw::{self, RawCase};
use super::{CaseError, Location};

/// Longest key or source line shown in a message, in characters.
const MAX_SHOWN: usize = 120;

/// `s` cut to at most `max` characters, the cut marked with an ellipsis.
pub(crate) fn clip(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        return s.to_string();
    }
    let mut out: String = s.chars().take(max.saturating_sub(1)).collect();
    out.push('…');
    out
}

/// A key path cut for messages.
pub(crate) fn clip_key(key: &str) -> String {
    clip(key, MAX_SHOWN)
}

/// The file's bytes as text, or where they stop being UTF-8.
pub(crate) fn utf8(bytes: Vec<u8>, file: &Path) -> Result<String, CaseError> {
    String::from_utf8(bytes).map_err(|e| {
        let byte = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        // The prefix is valid UTF-8 by construction.
        let before = std::str::from_utf8(&bytes[..byte]).unwrap_or_default();
        let at = location(before, before.len());
        CaseError::Encoding {
            file: file.to_path_buf(),
            line: at.line,
            column: at.column,
            byte,
        }
    })
}

/// Line and column (1-based, the column in characters) of byte `pos` of `text`.
pub(crate) fn location(text: &str, pos: usize) -> Location {
    let before = text.get(..pos).unwrap_or(text);
    Location {
        line: before.matches('\n').count() + 1,
        column: before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
    }
}

/// Reads the TOML into the raw case.
pub(crate) fn deserialize(text: &str, file: &Path) -> Result<RawCase, CaseError> {
    let doc = DeTable::parse(text).map_err(|e| syntax(text, file, &e))?;
    let de = toml::Deserializer::parse(text).map_err(|e| syntax(text, file, &e))?;
    serde_path_to_error::deserialize(de).map_err(|e| structure(text, file, doc.get_ref(), e))
}

/// A syntax error: toml's description with the line, the source line cut
/// around the column, and a caret.
fn syntax(text: &str, file: &Path, e: &toml::de::Error) -> CaseError {
    let Some(start) = e.span().map(|s| s.start).or_else(|| unspanned_start(text)) else {
        return CaseError::Syntax {
            file: file.to_path_buf(),
            message: format!(
                "TOML parse error (position not known): {}",
                clip(e.message(), 4 * MAX_SHOWN)
            ),
        };
    };
    let at = location(text, start);
    let line = text.split('\n').nth(at.line - 1).unwrap_or_default();
    let chars: Vec<char> = line.trim_end_matches('\r').chars().collect();
    // A window of the line that keeps the caret in view.
    let first = (at.column - 1).saturating_sub(MAX_SHOWN / 2);
    let last = (first + MAX_SHOWN).min(chars.len());
    let mut shown: String = chars[first.min(last)..last].iter().collect();
    let mut caret = at.column - 1 - first;
    if first > 0 {
        shown.insert(0, '…');
        caret += 1;
    }
    if last < chars.len() {
        shown.push('…');
    }
    let gutter = " ".repeat(at.line.to_string().len());
    CaseError::Syntax {
        file: file.to_path_buf(),
        message: format!(
            "TOML parse error at line {}, column {}\n{gutter} |\n{} | {shown}\n{gutter} | {}^\n{}",
            at.line,
            at.column,
            at.line,
            " ".repeat(caret),
            clip(e.message(), 4 * MAX_SHOWN),
        ),
    }
}

/// Where a TOML error that comes without a span starts (toml gives none for
/// its limit on the parts of a dotted key): the first non-blank character of
/// the first line `l` such that the text up to the end of `l` fails with an
/// error without a span. The reader stops at its first error, so a prefix
/// fails so exactly when it holds the offending line: found by bisection.
fn unspanned_start(text: &str) -> Option<usize> {
    let fails = |end: usize| matches!(DeTable::parse(&text[..end]), Err(e) if e.span().is_none());
    let ends: Vec<usize> = text
        .match_indices('\n')
        .map(|(i, _)| i + 1)
        .chain([text.len()])
        .collect();
    if !fails(text.len()) {
        return None;
    }
    let (mut lo, mut hi) = (0, ends.len() - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if fails(ends[mid]) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let line_start = if lo == 0 { 0 } else { ends[lo - 1] };
    let line = &text[line_start..ends[lo]];
    Some(line_start + line.len() - line.trim_start_matches([' ', '\t']).len())
}

/// One step of a key path.
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// A value of the wrong type or an unknown key, found by serde: named by its
/// path, located by the document's spans, described from the document.
fn structure(
    text: &str,
    file: &Path,
    doc: &DeTable<'_>,
    e: serde_path_to_error::Error<toml::de::Error>,
) -> CaseError {
    use serde_path_to_error::Segment;
    let path = e.path().to_string();
    let mut steps = Vec::new();
    for s in e.path().iter() {
        match s {
            Segment::Map { key } => steps.push(Step::Key(key)),
            Segment::Seq { index } => steps.push(Step::Index(*index)),
            _ => break,
        }
    }
    // Walk the document along the path: the last key's span and value.
    let mut table = Some(doc);
    let mut value: Option<&toml::Spanned<DeValue<'_>>> = None;
    let mut start = e.inner().span().map(|s| s.start);
    let mut names = Vec::new();
    let mut element = false;
    let mut walked = 0;
    for s in &steps {
        match *s {
            Step::Key(k) => {
                let Some((key, v)) = table.and_then(|t| t.iter().find(|(n, _)| n.get_ref() == k))
                else {
                    break;
                };
                names.push(k);
                element = false;
                start = Some(key.span().start);
                value = Some(v);
            }
            Step::Index(i) => {
                let Some(v) = value.and_then(|v| v.get_ref().as_array()?.get(i)) else {
                    break;
                };
                element = true;
                start = Some(v.span().start);
                value = Some(v);
            }
        }
        table = value.and_then(|v| v.get_ref().as_table());
        walked += 1;
    }
    let at = start.map(|s| location(text, s));
    let complete = walked == steps.len() && !steps.is_empty();
    let message = match (complete, value) {
        (true, Some(v)) => {
            let parent = &names[..names.len() - usize::from(!element)];
            let last = names.last().copied().unwrap_or_default();
            match raw::keys_at(parent) {
                Some(keys) if !element && !keys.contains(&last) => {
                    let list: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
                    Some(format!("unknown key; expected one of {}", list.join(", ")))
                }
                _ => raw::expected_at(&names, element)
                    .map(|x| format!("expected {x}, found {}", describe(v.get_ref())))
                    .or_else(|| {
                        // A key of several forms takes any TOML value but an
                        // integer beyond 64 bits.
                        let i = v.get_ref().as_integer()?;
                        Some(format!(
                            "expected a number, found the integer {}, beyond the 64-bit range; write it as a float ({}.0)",
                            clip(i.as_str(), 40),
                            clip(i.as_str(), 40)
                        ))
                    }),
            }
        }
        _ => None,
    };
    // Where the path or the key's kind is not known here, serde's own words.
    let message = message.unwrap_or_else(|| clip(e.inner().message(), 4 * MAX_SHOWN));
    if steps.is_empty() {
        let at = at.map_or(String::new(), |l| {
            format!(" (line {}, column {})", l.line, l.column)
        });
        return CaseError::Syntax {
            file: file.to_path_buf(),
            message: format!("{message}{at}"),
        };
    }
    CaseError::invalid(file, path, message).at(at)
}

/// What the document holds, in the words of the case format.
fn describe(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("the string {:?}", clip(s, 60)),
        DeValue::Integer(i) => clip(&i.to_string(), 40),
        DeValue::Float(f) => clip(&f.to_string(), 40),
        DeValue::Boolean(b) => b.to_string(),
        DeValue::Datetime(d) => format!("the date {d}"),
        DeValue::Array(a) => format!("an array of {} elements", a.len()),
        DeValue::Table(_) => "a table".to_string(),
    }
}

/// Line and column of the key path `key` (`vehicles[0].mass`) in `text`, or
/// of its nearest enclosing key where it is missing.
pub(crate) fn locate(text: &str, key: &str) -> Option<Location> {
    let doc = DeTable::parse(text).ok()?;
    let mut table = Some(doc.get_ref());
    let mut start = None;
    for part in key.split('.') {
        let (name, indices) = match part.find('[') {
            Some(b) => (&part[..b], &part[b..]),
            None => (part, ""),
        };
        let Some(t) = table else { break };
        let Some((k, v)) = t.iter().find(|(k, _)| k.get_ref() == name) else {
            break;
        };
        start = Some(k.span().start);
        let mut value = v;
        for idx in indices.split(['[', ']']).filter(|x| !x.is_empty()) {
            let (Ok(i), Some(a)) = (idx.parse::<usize>(), value.get_ref().as_array()) else {
                break;
            };
            let Some(x) = a.get(i) else { break };
            start = Some(x.span().start);
            value = x;
        }
        table = value.get_ref().as_table();
    }
    Some(location(text, start?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_keeps_short_text_and_marks_a_cut() {
        assert_eq!(clip("abc", 3), "abc");
        assert_eq!(clip("abcd", 3), "ab…");
        assert_eq!(clip(&"é".repeat(200), 120).chars().count(), 120);
    }

    #[test]
    fn the_first_bad_byte_is_located_by_line_and_column() {
        // "a = 1\nbé = \xff": line 2, after "bé = " (5 characters, 6 bytes).
        let mut bytes = "a = 1\nbé = ".as_bytes().to_vec();
        bytes.push(0xff);
        let e = utf8(bytes, Path::new("x.toml")).unwrap_err();
        let CaseError::Encoding {
            line, column, byte, ..
        } = e
        else {
            panic!("{e}")
        };
        assert_eq!((line, column, byte), (2, 6, 12));
    }
}
