//! A restricted reader for the Expression Dataset's `object_features_data.obj`.
//!
//! The file is a Python pickle (protocol 4) of `collections.defaultdict(dict)` whose values
//! are dicts of strings. Unpickling in general runs arbitrary code, so this reader is a small
//! pickle machine that knows only the opcodes such a file needs and exactly two globals,
//! `collections.defaultdict` and `builtins.dict`; anything else (another global, an object
//! build, a float, bytes, ...) is refused with the byte offset where it appeared.
//!
//! Written by hand because the Rust pickle crates resolve a fixed set of globals on their
//! own terms and cannot be told "these two and nothing else"; the whitelist is the point.

use std::collections::BTreeMap;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PickleError {
    #[error("not a pickle: the file is empty")]
    Empty,
    #[error("pickle protocol {0} is not supported (2 to 5 are)")]
    Protocol(u8),
    #[error("refused opcode 0x{opcode:02x} at byte {offset}: only a defaultdict of string dicts is accepted")]
    Opcode { opcode: u8, offset: usize },
    #[error("refused global '{module}.{name}' at byte {offset}: only collections.defaultdict and builtins.dict are accepted")]
    Global {
        module: String,
        name: String,
        offset: usize,
    },
    #[error("the pickle ends early (at byte {0}) without its STOP opcode")]
    Truncated(usize),
    #[error("malformed pickle at byte {offset}: {what}")]
    Malformed { offset: usize, what: String },
    #[error("the pickle holds {0}, not a dict of object ids to dicts of strings")]
    Shape(String),
}

#[derive(Debug, Clone, PartialEq)]
enum Value {
    Str(String),
    Int(i64),
    None,
    Bool(bool),
    Tuple(Vec<Value>),
    /// Dicts keep insertion order, as Python's do.
    Dict(Vec<(Value, Value)>),
    Global(Global),
    Mark,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Global {
    DefaultDict,
    Dict,
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Str(_) => "a string",
            Value::Int(_) => "an integer",
            Value::None => "None",
            Value::Bool(_) => "a bool",
            Value::Tuple(_) => "a tuple",
            Value::Dict(_) => "a dict",
            Value::Global(_) => "a class",
            Value::Mark => "a mark",
        }
    }
}

/// The object features: object id -> feature key -> value string.
pub type ObjectFeatureTable = BTreeMap<u32, BTreeMap<String, String>>;

struct Machine<'a> {
    data: &'a [u8],
    pos: usize,
    stack: Vec<Value>,
    memo: BTreeMap<u32, Value>,
}

impl<'a> Machine<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], PickleError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or(PickleError::Truncated(self.data.len()))?;
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, PickleError> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, PickleError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, PickleError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    fn utf8(&mut self, n: usize, at: usize) -> Result<String, PickleError> {
        let b = self.take(n)?;
        String::from_utf8(b.to_vec()).map_err(|_| PickleError::Malformed {
            offset: at,
            what: "string is not UTF-8".into(),
        })
    }
    fn line(&mut self, at: usize) -> Result<String, PickleError> {
        let rest = &self.data[self.pos..];
        let n = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or(PickleError::Truncated(self.data.len()))?;
        let s = self.utf8(n, at)?;
        self.pos += 1;
        Ok(s)
    }
    fn pop(&mut self, at: usize) -> Result<Value, PickleError> {
        self.stack.pop().ok_or(PickleError::Malformed {
            offset: at,
            what: "stack underflow".into(),
        })
    }
    /// Everything above the topmost mark, which is removed.
    fn pop_mark(&mut self, at: usize) -> Result<Vec<Value>, PickleError> {
        let m =
            self.stack
                .iter()
                .rposition(|v| *v == Value::Mark)
                .ok_or(PickleError::Malformed {
                    offset: at,
                    what: "no mark on the stack".into(),
                })?;
        let items = self.stack.split_off(m + 1);
        self.stack.pop();
        Ok(items)
    }
    fn top_dict(&mut self, at: usize) -> Result<&mut Vec<(Value, Value)>, PickleError> {
        match self.stack.last_mut() {
            Some(Value::Dict(d)) => Ok(d),
            other => Err(PickleError::Malformed {
                offset: at,
                what: format!(
                    "items set on {}",
                    other.map(|v| v.kind()).unwrap_or("an empty stack")
                ),
            }),
        }
    }
    fn global(&self, module: &str, name: &str, at: usize) -> Result<Value, PickleError> {
        match (module, name) {
            ("collections", "defaultdict") => Ok(Value::Global(Global::DefaultDict)),
            ("builtins" | "__builtin__", "dict") => Ok(Value::Global(Global::Dict)),
            _ => Err(PickleError::Global {
                module: module.into(),
                name: name.into(),
                offset: at,
            }),
        }
    }
    fn memo_get(&self, key: u32, at: usize) -> Result<Value, PickleError> {
        self.memo.get(&key).cloned().ok_or(PickleError::Malformed {
            offset: at,
            what: format!("memo key {key} was never stored"),
        })
    }

    fn run(&mut self) -> Result<Value, PickleError> {
        loop {
            let at = self.pos;
            let op = self.u8()?;
            match op {
                0x80 => {
                    let p = self.u8()?;
                    if !(2..=5).contains(&p) {
                        return Err(PickleError::Protocol(p));
                    }
                }
                0x95 => {
                    self.u64()?; // FRAME: a size hint only.
                }
                b'.' => return self.pop(at),
                b'(' => self.stack.push(Value::Mark),
                b'}' => self.stack.push(Value::Dict(Vec::new())),
                b')' => self.stack.push(Value::Tuple(Vec::new())),
                b'N' => self.stack.push(Value::None),
                0x88 => self.stack.push(Value::Bool(true)),
                0x89 => self.stack.push(Value::Bool(false)),
                b'K' => {
                    let v = self.u8()?;
                    self.stack.push(Value::Int(v.into()));
                }
                b'M' => {
                    let b = self.take(2)?;
                    self.stack
                        .push(Value::Int(u16::from_le_bytes([b[0], b[1]]).into()));
                }
                b'J' => {
                    let v = self.u32()? as i32;
                    self.stack.push(Value::Int(v.into()));
                }
                0x8c => {
                    let n = self.u8()? as usize;
                    let s = self.utf8(n, at)?;
                    self.stack.push(Value::Str(s));
                }
                b'X' => {
                    let n = self.u32()? as usize;
                    let s = self.utf8(n, at)?;
                    self.stack.push(Value::Str(s));
                }
                0x8d => {
                    let n = usize::try_from(self.u64()?).map_err(|_| PickleError::Malformed {
                        offset: at,
                        what: "string too long".into(),
                    })?;
                    let s = self.utf8(n, at)?;
                    self.stack.push(Value::Str(s));
                }
                0x94 => {
                    let v = self.stack.last().cloned().ok_or(PickleError::Malformed {
                        offset: at,
                        what: "memoize on an empty stack".into(),
                    })?;
                    let k = self.memo.len() as u32;
                    self.memo.insert(k, v);
                }
                b'q' | b'r' => {
                    let k = if op == b'q' {
                        self.u8()?.into()
                    } else {
                        self.u32()?
                    };
                    let v = self.stack.last().cloned().ok_or(PickleError::Malformed {
                        offset: at,
                        what: "put on an empty stack".into(),
                    })?;
                    self.memo.insert(k, v);
                }
                b'h' | b'j' => {
                    let k = if op == b'h' {
                        self.u8()?.into()
                    } else {
                        self.u32()?
                    };
                    let v = self.memo_get(k, at)?;
                    self.stack.push(v);
                }
                b'c' => {
                    let module = self.line(at)?;
                    let name = self.line(at)?;
                    let g = self.global(&module, &name, at)?;
                    self.stack.push(g);
                }
                0x93 => {
                    let name = self.pop(at)?;
                    let module = self.pop(at)?;
                    match (module, name) {
                        (Value::Str(m), Value::Str(n)) => {
                            let g = self.global(&m, &n, at)?;
                            self.stack.push(g);
                        }
                        _ => {
                            return Err(PickleError::Malformed {
                                offset: at,
                                what: "STACK_GLOBAL without two strings".into(),
                            })
                        }
                    }
                }
                0x85..=0x87 => {
                    let n = (op - 0x84) as usize;
                    if self.stack.len() < n {
                        return Err(PickleError::Malformed {
                            offset: at,
                            what: "stack underflow".into(),
                        });
                    }
                    let items = self.stack.split_off(self.stack.len() - n);
                    if items.contains(&Value::Mark) {
                        return Err(PickleError::Malformed {
                            offset: at,
                            what: "mark inside a tuple".into(),
                        });
                    }
                    self.stack.push(Value::Tuple(items));
                }
                b't' => {
                    let items = self.pop_mark(at)?;
                    self.stack.push(Value::Tuple(items));
                }
                b'R' => {
                    let args = self.pop(at)?;
                    let callable = self.pop(at)?;
                    let made = match (callable, args) {
                        // defaultdict(dict) or defaultdict(): an empty dict; the default
                        // factory matters only for later lookups, which we never make.
                        (Value::Global(Global::DefaultDict), Value::Tuple(a))
                            if a.is_empty()
                                || (a.len() == 1 && a[0] == Value::Global(Global::Dict)) =>
                        {
                            Value::Dict(Vec::new())
                        }
                        (Value::Global(Global::Dict), Value::Tuple(a)) if a.is_empty() => {
                            Value::Dict(Vec::new())
                        }
                        _ => {
                            return Err(PickleError::Opcode {
                                opcode: op,
                                offset: at,
                            })
                        }
                    };
                    self.stack.push(made);
                }
                b's' => {
                    let v = self.pop(at)?;
                    let k = self.pop(at)?;
                    self.top_dict(at)?.push((k, v));
                }
                b'u' => {
                    let items = self.pop_mark(at)?;
                    if items.len() % 2 != 0 {
                        return Err(PickleError::Malformed {
                            offset: at,
                            what: "odd number of items for SETITEMS".into(),
                        });
                    }
                    let mut it = items.into_iter();
                    let d = self.top_dict(at)?;
                    while let (Some(k), Some(v)) = (it.next(), it.next()) {
                        d.push((k, v));
                    }
                }
                _ => {
                    return Err(PickleError::Opcode {
                        opcode: op,
                        offset: at,
                    })
                }
            }
        }
    }
}

/// Reads the object feature table from pickle bytes, refusing anything but a dict (or
/// defaultdict) of integer ids to dicts of strings.
pub fn read_object_features(data: &[u8]) -> Result<ObjectFeatureTable, PickleError> {
    if data.is_empty() {
        return Err(PickleError::Empty);
    }
    let mut m = Machine {
        data,
        pos: 0,
        stack: Vec::new(),
        memo: BTreeMap::new(),
    };
    let top = m.run()?;
    let Value::Dict(objects) = top else {
        return Err(PickleError::Shape(top.kind().into()));
    };
    let mut out = ObjectFeatureTable::new();
    for (k, v) in objects {
        let id = match k {
            Value::Int(i) => {
                u32::try_from(i).map_err(|_| PickleError::Shape(format!("object id {i}")))?
            }
            other => {
                return Err(PickleError::Shape(format!(
                    "{} as an object id",
                    other.kind()
                )))
            }
        };
        let Value::Dict(fields) = v else {
            return Err(PickleError::Shape(format!("{} for object {id}", v.kind())));
        };
        let mut features = BTreeMap::new();
        for (fk, fv) in fields {
            match (fk, fv) {
                (Value::Str(a), Value::Str(b)) => {
                    features.insert(a, b);
                }
                (a, b) => {
                    return Err(PickleError::Shape(format!(
                        "{} -> {} in object {id}",
                        a.kind(),
                        b.kind()
                    )))
                }
            }
        }
        out.insert(id, features);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Protocol 4 bytes as Python writes them for
    /// `defaultdict(dict, {1: {"class": "fork", "room": "kitchen"}})`.
    fn sample() -> Vec<u8> {
        let mut b = vec![0x80, 4, 0x95];
        b.extend_from_slice(&0u64.to_le_bytes());
        let s = |b: &mut Vec<u8>, t: &str| {
            b.push(0x8c);
            b.push(t.len() as u8);
            b.extend_from_slice(t.as_bytes());
            b.push(0x94);
        };
        s(&mut b, "collections");
        s(&mut b, "defaultdict");
        b.extend_from_slice(&[0x93, 0x94]);
        s(&mut b, "builtins");
        s(&mut b, "dict");
        b.extend_from_slice(&[
            0x93, 0x94, 0x85, 0x94, b'R', 0x94, b'K', 1, b'}', 0x94, b'(',
        ]);
        s(&mut b, "class");
        s(&mut b, "fork");
        s(&mut b, "room");
        s(&mut b, "kitchen");
        b.extend_from_slice(b"us.");
        b
    }

    #[test]
    fn reads_a_defaultdict_of_string_dicts() {
        let t = read_object_features(&sample()).unwrap();
        assert_eq!(t.len(), 1);
        assert_eq!(t[&1]["class"], "fork");
        assert_eq!(t[&1]["room"], "kitchen");
    }

    #[test]
    fn refuses_other_globals() {
        let mut b = vec![0x80, 4];
        b.extend_from_slice(b"cos\nsystem\n");
        b.push(b'.');
        match read_object_features(&b) {
            Err(PickleError::Global { module, name, .. }) => {
                assert_eq!((module.as_str(), name.as_str()), ("os", "system"))
            }
            other => panic!("expected a refused global, got {other:?}"),
        }
    }

    #[test]
    fn refuses_unknown_opcodes_and_truncation() {
        let mut b = sample();
        b.truncate(b.len() - 3);
        assert!(matches!(
            read_object_features(&b),
            Err(PickleError::Truncated(_))
        ));
        // BUILD ('b') would set attributes on an object: refused.
        let b = vec![0x80, 4, b'}', b'b', b'.'];
        assert_eq!(
            read_object_features(&b),
            Err(PickleError::Opcode {
                opcode: b'b',
                offset: 3
            })
        );
        assert_eq!(read_object_features(&[]), Err(PickleError::Empty));
        assert_eq!(
            read_object_features(&[0x80, 9]),
            Err(PickleError::Protocol(9))
        );
    }

    #[test]
    fn refuses_wrong_shapes() {
        // A bare string at the top.
        let b = vec![0x80, 4, 0x8c, 1, b'x', b'.'];
        assert!(matches!(
            read_object_features(&b),
            Err(PickleError::Shape(_))
        ));
        // A dict whose value is an integer.
        let b = vec![0x80, 4, b'}', b'K', 1, b'K', 2, b's', b'.'];
        assert!(matches!(
            read_object_features(&b),
            Err(PickleError::Shape(_))
        ));
    }
}
