//! What the fuzz targets share: where the ogs MFront library is, and the
//! byte encoding of an in-memory MFront symbol table (the input of the
//! `mfront_metadata` target, written by the `mfront_seeds` example).
//!
//! # Encoding of a symbol table
//! ```text
//! input   := hyp:u8  blen:u8 behaviour[blen]  record*
//! record  := tag:u8  klen:u8 key[klen]  payload
//! ```
//! `hyp % 3` picks PlaneStrain, Axisymmetrical or PlaneStress; the symbol's
//! name is `<behaviour>_<key>`; `tag % 7` is its kind and its payload:
//! 0 `u16` (2 bytes), 1 `i32` (4), 2 `f64` (8), all little-endian; 3 a
//! string `str`; 4 a name table `n:u8 str[n]`; 5 a type table `n:u8 i32[n]`;
//! 6 a function (no payload). `str := len:u8 bytes[len]`, `len = 255` being
//! a null pointer (no bytes). A later record of the same name replaces an
//! earlier one; an incomplete last record is dropped. Names and strings are
//! read as UTF-8, invalid sequences replaced.

use std::path::PathBuf;
use std::sync::OnceLock;

use nspfem::material::mfront::symbols::{Symbol, SymbolMap};
use nspfem::material::Hypothesis;

/// The ogs library: `$NSPFEM_OGS_LIB`, else `.cache/ogs/` of the repository,
/// when the file exists.
pub fn ogs_lib() -> Option<PathBuf> {
    let p = std::env::var_os("NSPFEM_OGS_LIB")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.cache/ogs/libOgsMFrontBehaviour.so")
        });
    p.is_file().then_some(p)
}

/// Whether a target checks the known defect `name` (not fixed yet; its
/// reproducer is `fuzz/regressions/<target>/<name>`). Unchecked defects are
/// skipped, so that fuzzing can find others. `NSPFEM_FUZZ_KNOWN` names the
/// checked ones: `all`, or a comma-separated list of names.
pub fn check_known(name: &str) -> bool {
    static KNOWN: OnceLock<String> = OnceLock::new();
    let known = KNOWN.get_or_init(|| std::env::var("NSPFEM_FUZZ_KNOWN").unwrap_or_default());
    known == "all" || known.split(',').any(|k| k.trim() == name)
}

/// The hypotheses an input can pick.
pub const HYPOTHESES: [Hypothesis; 3] = [
    Hypothesis::PlaneStrain,
    Hypothesis::Axisymmetrical,
    Hypothesis::PlaneStress,
];

/// A decoded `mfront_metadata` input.
#[derive(Debug, Clone)]
pub struct MetadataInput {
    /// The hypothesis to read.
    pub hypothesis: Hypothesis,
    /// The behaviour name.
    pub behaviour: String,
    /// Its symbols.
    pub map: SymbolMap,
}

/// Reads bytes from the front of a slice.
struct Bytes<'a>(&'a [u8]);

impl<'a> Bytes<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if self.0.len() < n {
            return None;
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Some(a)
    }
    fn u8(&mut self) -> Option<u8> {
        self.take(1).map(|b| b[0])
    }
    fn array<const N: usize>(&mut self) -> Option<[u8; N]> {
        self.take(N).map(|b| b.try_into().expect("N bytes"))
    }
    fn text(&mut self) -> Option<String> {
        let n = usize::from(self.u8()?);
        self.take(n)
            .map(|b| String::from_utf8_lossy(b).into_owned())
    }
    fn c_string(&mut self) -> Option<Option<String>> {
        let n = self.u8()?;
        if n == 255 {
            return Some(None);
        }
        self.take(usize::from(n))
            .map(|b| Some(String::from_utf8_lossy(b).into_owned()))
    }
}

/// Decodes an input; `None` when it is too short for its header.
pub fn decode(data: &[u8]) -> Option<MetadataInput> {
    let mut b = Bytes(data);
    let hypothesis = HYPOTHESES[usize::from(b.u8()? % 3)];
    let behaviour = b.text()?;
    let mut map = SymbolMap::new("fuzz/libBehaviour.so");
    while let Some((key, value)) = record(&mut b) {
        map.insert(format!("{behaviour}_{key}"), value);
    }
    Some(MetadataInput {
        hypothesis,
        behaviour,
        map,
    })
}

fn record(b: &mut Bytes<'_>) -> Option<(String, Symbol)> {
    let tag = b.u8()? % 7;
    let key = b.text()?;
    let value = match tag {
        0 => Symbol::U16(u16::from_le_bytes(b.array()?)),
        1 => Symbol::I32(i32::from_le_bytes(b.array()?)),
        2 => Symbol::F64(f64::from_le_bytes(b.array()?)),
        3 => Symbol::Str(b.c_string()?),
        4 => {
            let n = b.u8()?;
            let mut v = Vec::with_capacity(usize::from(n));
            for _ in 0..n {
                v.push(b.c_string()?);
            }
            Symbol::StrArray(v)
        }
        5 => {
            let n = b.u8()?;
            let mut v = Vec::with_capacity(usize::from(n));
            for _ in 0..n {
                v.push(i32::from_le_bytes(b.array()?));
            }
            Symbol::IntArray(v)
        }
        _ => Symbol::Function,
    };
    Some((key, value))
}

fn push_text(out: &mut Vec<u8>, s: &str, max: usize) {
    let mut n = s.len().min(max);
    while !s.is_char_boundary(n) {
        n -= 1;
    }
    out.push(n as u8);
    out.extend_from_slice(&s.as_bytes()[..n]);
}

fn push_c_string(out: &mut Vec<u8>, s: &Option<String>) {
    match s {
        None => out.push(255),
        Some(s) => push_text(out, s, 254),
    }
}

/// Encodes the symbols of `map` whose names start with `<behaviour>_`
/// (strings longer than 254 bytes and tables longer than 255 entries are
/// cut). `hypothesis` is an index into [`HYPOTHESES`].
pub fn encode(hypothesis: u8, behaviour: &str, map: &SymbolMap) -> Vec<u8> {
    let mut out = vec![hypothesis];
    push_text(&mut out, behaviour, 255);
    let prefix = format!("{behaviour}_");
    for (name, value) in &map.symbols {
        let Some(key) = name.strip_prefix(&prefix) else {
            continue;
        };
        let tag = match value {
            Symbol::U16(_) => 0,
            Symbol::I32(_) => 1,
            Symbol::F64(_) => 2,
            Symbol::Str(_) => 3,
            Symbol::StrArray(_) => 4,
            Symbol::IntArray(_) => 5,
            Symbol::Function => 6,
        };
        out.push(tag);
        push_text(&mut out, key, 255);
        match value {
            Symbol::U16(v) => out.extend_from_slice(&v.to_le_bytes()),
            Symbol::I32(v) => out.extend_from_slice(&v.to_le_bytes()),
            Symbol::F64(v) => out.extend_from_slice(&v.to_le_bytes()),
            Symbol::Str(s) => push_c_string(&mut out, s),
            Symbol::StrArray(v) => {
                let v = &v[..v.len().min(255)];
                out.push(v.len() as u8);
                for s in v {
                    push_c_string(&mut out, s);
                }
            }
            Symbol::IntArray(v) => {
                let v = &v[..v.len().min(255)];
                out.push(v.len() as u8);
                for x in v {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
            Symbol::Function => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let mut m = SymbolMap::new("fuzz/libBehaviour.so");
        m.insert("B_n", Symbol::U16(3));
        m.insert("B_i", Symbol::I32(-7));
        m.insert("B_f", Symbol::F64(0.5));
        m.insert("B_s", Symbol::Str(Some("text".into())));
        m.insert("B_z", Symbol::Str(None));
        m.insert("B_a", Symbol::StrArray(vec![Some("x".into()), None]));
        m.insert("B_t", Symbol::IntArray(vec![1, 2]));
        m.insert("B_PlaneStrain", Symbol::Function);
        let bytes = encode(1, "B", &m);
        let d = decode(&bytes).unwrap();
        assert_eq!(d.behaviour, "B");
        assert_eq!(d.hypothesis, Hypothesis::Axisymmetrical);
        assert_eq!(d.map, m);
    }
}
