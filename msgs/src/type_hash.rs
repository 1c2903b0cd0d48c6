//! RIHS01 type hashes (REP-2011), as rosidl_generator_type_description computes them: the
//! `.msg` text becomes a type description (each field's name, type id, capacities and nested
//! type name; constants, comments and default values are not part of it), the referenced
//! descriptions sorted by name are appended, the whole is written as JSON with Python's
//! `json.dumps` separators (`", "`, `": "`), and the SHA-256 of that text is the hash.
//! ROS 2 Jazzy and later compare these hashes to match a topic's publishers and subscribers.

use std::collections::BTreeMap;

use sha2::{Digest, Sha256};

/// Why a type description could not be made; names the type and line.
#[derive(Debug, Clone, PartialEq)]
pub struct TypeHashError(pub String);

impl std::fmt::Display for TypeHashError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TypeHashError {}

/// One field of a type description (type_description_interfaces/msg/Field without its
/// default value, which the hash leaves out).
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Field name.
    pub name: String,
    /// FieldType.type_id: element type id, +48 fixed array, +96 bounded, +144 unbounded sequence.
    pub type_id: u8,
    /// Array size or sequence bound (0 if none).
    pub capacity: u64,
    /// String bound (0 if none).
    pub string_capacity: u64,
    /// "pkg/msg/Name" of a nested type, else empty.
    pub nested_type_name: String,
}

/// One individual type description: full name "pkg/msg/Name" and fields.
#[derive(Debug, Clone, PartialEq)]
pub struct TypeDescription {
    /// "pkg/msg/Name".
    pub type_name: String,
    /// Fields in definition order.
    pub fields: Vec<Field>,
}

/// FieldType ids of the element types (type_description_interfaces/msg/FieldType).
fn element_id(base: &str) -> Option<u8> {
    Some(match base {
        "int8" => 2,
        "uint8" | "char" => 3,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float32" => 10,
        "float64" => 11,
        "bool" => 15,
        "byte" => 16,
        "string" => 17,
        "wstring" => 18,
        _ => return None,
    })
}

fn parse_bound(s: &str, what: &str, place: &str) -> Result<u64, TypeHashError> {
    s.parse::<u64>()
        .map_err(|_| TypeHashError(format!("{place}: {what} {s:?} is not a number")))
}

/// The field a .msg line declares, None for blank lines, comments and constants.
fn parse_line(pkg: &str, line: &str, place: &str) -> Result<Option<Field>, TypeHashError> {
    let line = line.trim();
    if line.is_empty() || line.starts_with('#') {
        return Ok(None);
    }
    let (ty, rest) = line
        .split_once(char::is_whitespace)
        .ok_or_else(|| TypeHashError(format!("{place}: {line:?} has a type but no name")))?;
    let rest = rest.trim_start();
    let name_end = rest
        .find(|c: char| c.is_whitespace() || c == '=' || c == '#')
        .unwrap_or(rest.len());
    let (name, after) = rest.split_at(name_end);
    if after.trim_start().starts_with('=') {
        return Ok(None); // a constant
    }
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(TypeHashError(format!("{place}: bad field name {name:?}")));
    }
    let (base, suffix) = match ty.find('[') {
        Some(i) if ty.ends_with(']') => (&ty[..i], Some(&ty[i + 1..ty.len() - 1])),
        Some(_) => return Err(TypeHashError(format!("{place}: bad array type {ty:?}"))),
        None => (ty, None),
    };
    let (offset, capacity) = match suffix {
        None => (0, 0),
        Some("") => (144, 0),
        Some(b) => match b.strip_prefix("<=") {
            Some(n) => (96, parse_bound(n, "sequence bound", place)?),
            None => (48, parse_bound(b, "array size", place)?),
        },
    };
    let (element, string_capacity, nested) = match base.split_once("<=") {
        Some(("string", n)) => (21, parse_bound(n, "string bound", place)?, String::new()),
        Some(("wstring", n)) => (22, parse_bound(n, "string bound", place)?, String::new()),
        Some(_) => return Err(TypeHashError(format!("{place}: bad bounded type {base:?}"))),
        None => match element_id(base) {
            Some(id) => (id, 0, String::new()),
            None => (1, 0, nested_name(pkg, base, place)?),
        },
    };
    Ok(Some(Field {
        name: name.to_string(),
        type_id: element + offset,
        capacity,
        string_capacity,
        nested_type_name: nested,
    }))
}

/// "pkg/Name", "pkg/msg/Name" or "Name" (same package) → "pkg/msg/Name".
fn nested_name(pkg: &str, base: &str, place: &str) -> Result<String, TypeHashError> {
    let ok = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    let parts: Vec<&str> = base.split('/').collect();
    match parts.as_slice() {
        [n] if ok(n) => Ok(format!("{pkg}/msg/{n}")),
        [p, n] if ok(p) && ok(n) => Ok(format!("{p}/msg/{n}")),
        [p, "msg", n] if ok(p) && ok(n) => Ok(format!("{p}/msg/{n}")),
        _ => Err(TypeHashError(format!("{place}: unknown type {base:?}"))),
    }
}

/// The description of `type_name` ("pkg/msg/Name") from its .msg text.
pub fn parse_msg(type_name: &str, text: &str) -> Result<TypeDescription, TypeHashError> {
    let pkg = match type_name.split('/').collect::<Vec<_>>().as_slice() {
        [p, "msg", _] => p.to_string(),
        _ => {
            return Err(TypeHashError(format!(
                "type name {type_name:?} is not pkg/msg/Name"
            )))
        }
    };
    let mut fields = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let place = format!("{type_name} line {}", i + 1);
        if let Some(f) = parse_line(&pkg, line, &place)? {
            fields.push(f);
        }
    }
    if fields.is_empty() {
        // rosidl gives an empty message one placeholder member (C structs cannot be empty).
        fields.push(Field {
            name: "structure_needs_at_least_one_member".into(),
            type_id: 3,
            capacity: 0,
            string_capacity: 0,
            nested_type_name: String::new(),
        });
    }
    Ok(TypeDescription {
        type_name: type_name.to_string(),
        fields,
    })
}

/// `type_name` and every type it references, by name, each parsed once; `lookup` gives the
/// .msg text of a "pkg/msg/Name".
pub fn describe(
    type_name: &str,
    lookup: &dyn Fn(&str) -> Option<String>,
) -> Result<(TypeDescription, Vec<TypeDescription>), TypeHashError> {
    let text =
        |n: &str| lookup(n).ok_or_else(|| TypeHashError(format!("no .msg definition of {n}")));
    let top = parse_msg(type_name, &text(type_name)?)?;
    let mut refs: BTreeMap<String, TypeDescription> = BTreeMap::new();
    let mut queue: Vec<String> = top
        .fields
        .iter()
        .map(|f| f.nested_type_name.clone())
        .collect();
    while let Some(n) = queue.pop() {
        if n.is_empty() || refs.contains_key(&n) {
            continue;
        }
        let d = parse_msg(&n, &text(&n)?)?;
        queue.extend(d.fields.iter().map(|f| f.nested_type_name.clone()));
        refs.insert(n, d);
    }
    // BTreeMap order is byte order of the names, as Python's sorted() on ASCII names.
    Ok((top, refs.into_values().collect()))
}

fn json_str(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_ascii() && !c.is_ascii_control() => out.push(c),
            c => out.push_str(&format!("\\u{:04x}", c as u32)),
        }
    }
    out.push('"');
}

fn json_individual(out: &mut String, d: &TypeDescription) {
    out.push_str("{\"type_name\": ");
    json_str(out, &d.type_name);
    out.push_str(", \"fields\": [");
    for (i, f) in d.fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str("{\"name\": ");
        json_str(out, &f.name);
        out.push_str(&format!(
            ", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": ",
            f.type_id, f.capacity, f.string_capacity
        ));
        json_str(out, &f.nested_type_name);
        out.push_str("}}");
    }
    out.push_str("]}");
}

/// The text that is hashed: the description of `top` and its sorted references as Python's
/// `json.dumps(..., separators=(', ', ': '))` writes them, default values removed.
pub fn hashable_json(top: &TypeDescription, refs: &[TypeDescription]) -> String {
    let mut out = String::from("{\"type_description\": ");
    json_individual(&mut out, top);
    out.push_str(", \"referenced_type_descriptions\": [");
    for (i, d) in refs.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        json_individual(&mut out, d);
    }
    out.push_str("]}");
    out
}

/// `RIHS01_<sha256 hex>` of `type_name` ("pkg/msg/Name"), definitions from `lookup`.
pub fn type_hash(
    type_name: &str,
    lookup: &dyn Fn(&str) -> Option<String>,
) -> Result<String, TypeHashError> {
    let (top, refs) = describe(type_name, lookup)?;
    let digest = Sha256::digest(hashable_json(&top, &refs).as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    Ok(format!("RIHS01_{hex}"))
}

/// The RIHS01 hash of a type in [`crate::definitions::DEFINITIONS`] ("pkg/msg/Name").
pub fn known_type_hash(type_name: &str) -> Result<String, TypeHashError> {
    type_hash(type_name, &|n| {
        crate::definitions::definition(&n.replacen("/msg/", "/", 1)).map(str::to_string)
    })
}

/// The RIHS01 hash of `type_name` ("pkg/msg/Name") from a `ros2msg` schema text as bags carry
/// it (the type's definition, then each dependency after a line of `=` and `MSG: pkg/Name`).
pub fn schema_type_hash(type_name: &str, schema: &str) -> Result<String, TypeHashError> {
    let mut sections: Vec<(String, String)> = vec![(type_name.to_string(), String::new())];
    for line in schema.lines() {
        if line.len() >= 3 && line.chars().all(|c| c == '=') {
            sections.push((String::new(), String::new()));
            continue;
        }
        let (name, text) = sections.last_mut().expect("one section at least");
        match line.strip_prefix("MSG: ") {
            Some(n) if name.is_empty() => {
                let n = n.trim();
                *name = nested_name("", n, "schema").map_err(|_| {
                    TypeHashError(format!("{type_name} schema: bad MSG line {n:?}"))
                })?;
            }
            _ => {
                text.push_str(line);
                text.push('\n');
            }
        }
    }
    type_hash(type_name, &|n| {
        sections
            .iter()
            .find(|(s, _)| s == n)
            .map(|(_, t)| t.clone())
    })
}
