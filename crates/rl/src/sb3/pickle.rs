//! Just enough of Python's pickle to read what `torch.save(module.state_dict())` writes: an
//! `OrderedDict` of tensors, each `torch._utils._rebuild_tensor_v2(storage, offset, size,
//! stride, ...)` over a persistent storage id `('storage', torch.FloatStorage, key, device,
//! numel)`. Nothing is called or imported: globals stay names, and a call of anything but
//! these two builds a placeholder. Protocols 2 to 5 (the opcodes those writers emit).

use std::collections::HashMap;

/// A value on the unpickler's stack.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Bytes(Vec<u8>),
    Tuple(Vec<Value>),
    List(Vec<Value>),
    /// A dict or `OrderedDict`, its items in order.
    Dict(Vec<(Value, Value)>),
    /// `module.name`, not resolved.
    Global(String, String),
    /// A persistent id (torch: the storage tuple).
    Persistent(Box<Value>),
    /// A tensor: `_rebuild_tensor_v2`'s arguments.
    Tensor(Tensor),
    /// The result of calling anything else (kept only to be ignored).
    Opaque,
    /// The MARK of a tuple, list or dict being built.
    Mark,
}

/// A tensor as a state dict pickles it: which storage, where in it, and its layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Tensor {
    /// The storage's key: the file `data/<key>` of the archive.
    pub storage: String,
    /// The storage class (`FloatStorage`, `DoubleStorage`, …).
    pub dtype: String,
    /// Offset into the storage, in elements.
    pub offset: usize,
    /// Shape.
    pub size: Vec<usize>,
    /// Strides, in elements.
    pub stride: Vec<usize>,
}

/// Unpickle `data`: the value `STOP` leaves, or what is wrong (with the byte offset).
pub fn load(data: &[u8]) -> Result<Value, String> {
    let mut m = Machine {
        data,
        pos: 0,
        stack: vec![],
        memo: HashMap::new(),
    };
    m.run()
}

struct Machine<'a> {
    data: &'a [u8],
    pos: usize,
    stack: Vec<Value>,
    memo: HashMap<u32, Value>,
}

impl Machine<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.data.len());
        let Some(end) = end else {
            return Err(format!("truncated at byte {}", self.pos));
        };
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().unwrap()))
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn line(&mut self) -> Result<String, String> {
        let rest = &self.data[self.pos..];
        let n = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| format!("unterminated line at byte {}", self.pos))?;
        let s = String::from_utf8_lossy(&rest[..n]).into_owned();
        self.pos += n + 1;
        Ok(s)
    }
    fn string(&mut self, n: usize) -> Result<String, String> {
        let at = self.pos;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| format!("bad UTF-8 at byte {at}"))
    }
    fn pop(&mut self) -> Result<Value, String> {
        self.stack
            .pop()
            .ok_or_else(|| format!("stack underflow at byte {}", self.pos))
    }
    /// The values above the topmost MARK, which is removed.
    fn pop_mark(&mut self) -> Result<Vec<Value>, String> {
        let k = self
            .stack
            .iter()
            .rposition(|v| *v == Value::Mark)
            .ok_or_else(|| format!("no MARK at byte {}", self.pos))?;
        let items = self.stack.split_off(k + 1);
        self.stack.pop();
        Ok(items)
    }
    fn top(&mut self) -> Result<&mut Value, String> {
        let pos = self.pos;
        self.stack
            .last_mut()
            .ok_or_else(|| format!("stack underflow at byte {pos}"))
    }
    fn push_items(&mut self, items: Vec<Value>) -> Result<(), String> {
        let pos = self.pos;
        match self.top()? {
            Value::List(l) => l.extend(items),
            _ => return Err(format!("APPEND(S) to a non-list at byte {pos}")),
        }
        Ok(())
    }
    fn set_items(&mut self, items: Vec<Value>) -> Result<(), String> {
        let pos = self.pos;
        if items.len() % 2 != 0 {
            return Err(format!("odd SETITEMS at byte {pos}"));
        }
        match self.top()? {
            Value::Dict(d) => {
                let mut it = items.into_iter();
                while let (Some(k), Some(v)) = (it.next(), it.next()) {
                    d.push((k, v));
                }
            }
            // Items of something opaque (a defaultdict, …): dropped.
            Value::Opaque => {}
            _ => return Err(format!("SETITEM(S) on a non-dict at byte {pos}")),
        }
        Ok(())
    }

    fn reduce(&mut self, f: Value, args: Value) -> Result<Value, String> {
        let Value::Tuple(args) = args else {
            return Err(format!(
                "REDUCE without an argument tuple at byte {}",
                self.pos
            ));
        };
        Ok(match f {
            Value::Global(m, n) if m == "collections" && n == "OrderedDict" => Value::Dict(vec![]),
            Value::Global(m, n) if m == "torch._utils" && n == "_rebuild_tensor_v2" => {
                tensor(&args).map_err(|e| format!("{e} (byte {})", self.pos))?
            }
            _ => Value::Opaque,
        })
    }

    fn run(&mut self) -> Result<Value, String> {
        loop {
            let at = self.pos;
            let op = self.u8()?;
            match op {
                0x80 => {
                    let p = self.u8()?;
                    if p > 5 {
                        return Err(format!("pickle protocol {p} is not supported"));
                    }
                }
                0x95 => {
                    self.take(8)?; // FRAME: its length; the bytes follow inline
                }
                b'.' => return self.pop(),
                b'(' => self.stack.push(Value::Mark),
                b')' => self.stack.push(Value::Tuple(vec![])),
                b']' => self.stack.push(Value::List(vec![])),
                b'}' => self.stack.push(Value::Dict(vec![])),
                b'N' => self.stack.push(Value::None),
                0x88 => self.stack.push(Value::Bool(true)),
                0x89 => self.stack.push(Value::Bool(false)),
                b'K' => {
                    let v = self.u8()?;
                    self.stack.push(Value::Int(v.into()))
                }
                b'M' => {
                    let v = self.u16()?;
                    self.stack.push(Value::Int(v.into()))
                }
                b'J' => {
                    let v = self.u32()? as i32;
                    self.stack.push(Value::Int(v.into()))
                }
                0x8a => {
                    let n = self.u8()? as usize;
                    let b = self.take(n)?;
                    if n > 8 {
                        return Err(format!("integer of {n} bytes at byte {at}"));
                    }
                    let mut v: i64 = 0;
                    for (i, &x) in b.iter().enumerate() {
                        v |= (x as i64) << (8 * i);
                    }
                    if n > 0 && n < 8 && b[n - 1] & 0x80 != 0 {
                        v -= 1i64 << (8 * n);
                    }
                    self.stack.push(Value::Int(v))
                }
                b'G' => {
                    let v = f64::from_be_bytes(self.take(8)?.try_into().unwrap());
                    self.stack.push(Value::Float(v))
                }
                b'X' => {
                    let n = self.u32()? as usize;
                    let s = self.string(n)?;
                    self.stack.push(Value::Str(s))
                }
                0x8c => {
                    let n = self.u8()? as usize;
                    let s = self.string(n)?;
                    self.stack.push(Value::Str(s))
                }
                b'U' => {
                    let n = self.u8()? as usize;
                    let b = self.take(n)?.to_vec();
                    self.stack
                        .push(Value::Str(String::from_utf8_lossy(&b).into_owned()))
                }
                b'T' => {
                    let n = self.u32()? as usize;
                    let b = self.take(n)?.to_vec();
                    self.stack
                        .push(Value::Str(String::from_utf8_lossy(&b).into_owned()))
                }
                b'C' => {
                    let n = self.u8()? as usize;
                    let b = self.take(n)?.to_vec();
                    self.stack.push(Value::Bytes(b))
                }
                b'B' => {
                    let n = self.u32()? as usize;
                    let b = self.take(n)?.to_vec();
                    self.stack.push(Value::Bytes(b))
                }
                b'c' => {
                    let m = self.line()?;
                    let n = self.line()?;
                    self.stack.push(Value::Global(m, n))
                }
                0x93 => {
                    let n = self.pop()?;
                    let m = self.pop()?;
                    match (m, n) {
                        (Value::Str(m), Value::Str(n)) => self.stack.push(Value::Global(m, n)),
                        _ => return Err(format!("STACK_GLOBAL of non-strings at byte {at}")),
                    }
                }
                b't' => {
                    let items = self.pop_mark()?;
                    self.stack.push(Value::Tuple(items))
                }
                0x85..=0x87 => {
                    let n = (op - 0x84) as usize;
                    if self.stack.len() < n {
                        return Err(format!("stack underflow at byte {at}"));
                    }
                    let items = self.stack.split_off(self.stack.len() - n);
                    self.stack.push(Value::Tuple(items))
                }
                b'l' => {
                    let items = self.pop_mark()?;
                    self.stack.push(Value::List(items))
                }
                b'd' => {
                    let items = self.pop_mark()?;
                    self.stack.push(Value::Dict(vec![]));
                    self.set_items(items)?
                }
                b'a' => {
                    let v = self.pop()?;
                    self.push_items(vec![v])?
                }
                b'e' => {
                    let items = self.pop_mark()?;
                    self.push_items(items)?
                }
                b's' => {
                    let v = self.pop()?;
                    let k = self.pop()?;
                    self.set_items(vec![k, v])?
                }
                b'u' => {
                    let items = self.pop_mark()?;
                    self.set_items(items)?
                }
                b'q' => {
                    let k = self.u8()? as u32;
                    let v = self.top()?.clone();
                    self.memo.insert(k, v);
                }
                b'r' => {
                    let k = self.u32()?;
                    let v = self.top()?.clone();
                    self.memo.insert(k, v);
                }
                0x94 => {
                    let k = self.memo.len() as u32;
                    let v = self.top()?.clone();
                    self.memo.insert(k, v);
                }
                b'h' | b'j' => {
                    let k = if op == b'h' {
                        self.u8()? as u32
                    } else {
                        self.u32()?
                    };
                    let v = self
                        .memo
                        .get(&k)
                        .cloned()
                        .ok_or_else(|| format!("memo {k} unset at byte {at}"))?;
                    self.stack.push(v)
                }
                b'Q' => {
                    let id = self.pop()?;
                    self.stack.push(Value::Persistent(Box::new(id)))
                }
                b'R' => {
                    let args = self.pop()?;
                    let f = self.pop()?;
                    let v = self.reduce(f, args)?;
                    self.stack.push(v)
                }
                0x81 => {
                    // NEWOBJ: cls.__new__(cls, *args)
                    let _args = self.pop()?;
                    let _cls = self.pop()?;
                    self.stack.push(Value::Opaque)
                }
                b'b' => {
                    // BUILD: set the state of the object below (a state dict's `_metadata`);
                    // what a state dict holds is its items, so the state is dropped.
                    self.pop()?;
                }
                b'0' => {
                    self.pop()?;
                }
                b'1' => {
                    self.pop_mark()?;
                }
                b'2' => {
                    let v = self.top()?.clone();
                    self.stack.push(v)
                }
                _ => {
                    return Err(format!(
                        "pickle opcode 0x{op:02x} at byte {at} is not supported"
                    ))
                }
            }
        }
    }
}

fn int(v: &Value, what: &str) -> Result<usize, String> {
    match v {
        Value::Int(i) if *i >= 0 => Ok(*i as usize),
        _ => Err(format!("tensor {what} is not a non-negative integer")),
    }
}

fn ints(v: &Value, what: &str) -> Result<Vec<usize>, String> {
    match v {
        Value::Tuple(t) => t.iter().map(|x| int(x, what)).collect(),
        _ => Err(format!("tensor {what} is not a tuple")),
    }
}

/// `_rebuild_tensor_v2(storage, storage_offset, size, stride, requires_grad, hooks[, meta])`.
fn tensor(args: &[Value]) -> Result<Value, String> {
    if args.len() < 4 {
        return Err("_rebuild_tensor_v2 with fewer than 4 arguments".into());
    }
    let Value::Persistent(id) = &args[0] else {
        return Err("a tensor whose storage is not a persistent id".into());
    };
    let Value::Tuple(id) = id.as_ref() else {
        return Err("a storage id that is not a tuple".into());
    };
    let (dtype, storage) = match id.as_slice() {
        [Value::Str(kind), Value::Global(_, dtype), Value::Str(key), ..] if kind == "storage" => {
            (dtype.clone(), key.clone())
        }
        _ => return Err("a storage id that is not ('storage', type, key, …)".into()),
    };
    Ok(Value::Tensor(Tensor {
        storage,
        dtype,
        offset: int(&args[1], "offset")?,
        size: ints(&args[2], "size")?,
        stride: ints(&args[3], "stride")?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_protocol_2_pickle_reads_back() {
        // pickle.dumps({'a': (1, -2, 3.5), 'b': [True, None, 'x']}, protocol=2)
        let bytes = b"\x80\x02}q\x00(X\x01\x00\x00\x00aq\x01K\x01J\xfe\xff\xff\xffG@\x0c\x00\x00\x00\x00\x00\x00\x87q\x02X\x01\x00\x00\x00bq\x03]q\x04(\x88NX\x01\x00\x00\x00xq\x05eu.";
        let v = load(bytes).unwrap();
        assert_eq!(
            v,
            Value::Dict(vec![
                (
                    Value::Str("a".into()),
                    Value::Tuple(vec![Value::Int(1), Value::Int(-2), Value::Float(3.5)])
                ),
                (
                    Value::Str("b".into()),
                    Value::List(vec![Value::Bool(true), Value::None, Value::Str("x".into())])
                ),
            ])
        );
    }

    #[test]
    fn truncated_and_unknown_input_are_errors_not_panics() {
        assert!(load(b"").unwrap_err().contains("truncated"));
        assert!(load(b"\x80\x02}").unwrap_err().contains("truncated"));
        assert!(load(b"\x80\x02\xff").unwrap_err().contains("0xff"));
        assert!(load(b"\x80\x07.").unwrap_err().contains("protocol 7"));
        assert!(load(b"\x80\x02a.").unwrap_err().contains("underflow"));
    }
}
