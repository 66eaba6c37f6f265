//! Key paths (`arms[3].x`, `hinge.tfch.gap`) and their mapping to and from the byte
//! spans of the TOML document, so that every message names both the key and its
//! line:column.

use std::ops::Range;

use super::error::{GeometryError, Location};

/// One segment of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Seg {
    Key(String),
    Index(usize),
}

impl Seg {
    pub(super) fn key(k: &str) -> Seg {
        Seg::Key(k.to_owned())
    }
}

pub(super) fn display_path(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                // Quote keys that are not bare TOML keys, so the path stays readable.
                if !k.is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                {
                    s.push_str(k);
                } else {
                    s.push_str(&format!("{k:?}"));
                }
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    if s.is_empty() {
        s.push_str("(document)");
    }
    s
}

type DeTable<'i> = toml::de::DeTable<'i>;
type DeValue<'i> = toml::de::DeValue<'i>;

/// The key path of the deepest key or value whose span contains `offset`.
pub(super) fn path_at(table: &DeTable<'_>, offset: usize) -> Vec<Seg> {
    let mut out = Vec::new();
    descend_table(table, offset, &mut out);
    out
}

fn descend_table(table: &DeTable<'_>, offset: usize, out: &mut Vec<Seg>) {
    // A key's own span first: a header `[hinge.tfch]` spans only its keys.
    for (k, v) in table.iter() {
        if k.span().contains(&offset) {
            out.push(Seg::Key(k.get_ref().to_string()));
            return;
        }
        if v.span().contains(&offset) {
            out.push(Seg::Key(k.get_ref().to_string()));
            descend_value(v.get_ref(), offset, out);
            return;
        }
    }
    // Tables opened by a header have their entries elsewhere in the file;
    // look inside every child table.
    for (k, v) in table.iter() {
        let mut inner = Vec::new();
        descend_value(v.get_ref(), offset, &mut inner);
        if !inner.is_empty() {
            out.push(Seg::Key(k.get_ref().to_string()));
            out.extend(inner);
            return;
        }
    }
}

fn descend_value(value: &DeValue<'_>, offset: usize, out: &mut Vec<Seg>) {
    match value {
        DeValue::Table(t) => descend_table(t, offset, out),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                if item.span().contains(&offset) {
                    out.push(Seg::Index(i));
                    descend_value(item.get_ref(), offset, out);
                    return;
                }
            }
            for (i, item) in items.iter().enumerate() {
                let mut inner = Vec::new();
                descend_value(item.get_ref(), offset, &mut inner);
                if !inner.is_empty() {
                    out.push(Seg::Index(i));
                    out.extend(inner);
                    return;
                }
            }
        }
        _ => {}
    }
}

/// The span of the value at `path`, or of its deepest existing ancestor
/// (defaulted keys have no span of their own). For tables the key's span is
/// used, so the location points at the `[table]` header line.
pub(super) fn span_of(table: &DeTable<'_>, path: &[Seg]) -> Option<Range<usize>> {
    let mut best = None;
    let mut current: Option<&DeValue<'_>> = None;
    let mut table = Some(table);
    for seg in path {
        match (seg, table, current) {
            (Seg::Key(k), Some(t), _) => {
                let Some((key, value)) = t.get_key_value(k.as_str()) else {
                    break;
                };
                best = Some(match value.get_ref() {
                    DeValue::Table(_) | DeValue::Array(_) => key.span(),
                    _ => value.span(),
                });
                current = Some(value.get_ref());
            }
            (Seg::Index(i), _, Some(DeValue::Array(items))) => {
                let Some(item) = items.get(*i) else {
                    break;
                };
                best = Some(item.span());
                current = Some(item.get_ref());
            }
            _ => break,
        }
        table = match current {
            Some(DeValue::Table(t)) => Some(t),
            _ => None,
        };
    }
    best
}

/// The field named in serde's "missing field `x`" / "unknown field `x`".
pub(super) fn field_named_in(message: &str) -> Option<String> {
    let rest = message
        .strip_prefix("missing field `")
        .or_else(|| message.strip_prefix("unknown field `"))?;
    rest.split('`').next().map(str::to_owned)
}

pub(super) fn syntax_error(text: &str, name: &str, e: &toml::de::Error) -> GeometryError {
    let offset = e.span().map(|s| s.start);
    // Best effort: the recovering parser usually still has the keys up to
    // the error, which names the statement being parsed.
    let path = offset.and_then(|off| {
        let (doc, _) = toml::de::DeTable::parse_recoverable(text);
        let p = path_at(doc.get_ref(), off);
        (!p.is_empty()).then(|| display_path(&p))
    });
    GeometryError::Syntax {
        file: name.to_owned(),
        location: offset.map(|o| Location::of_offset(text, o)),
        path,
        message: e.message().trim().to_owned(),
    }
}
