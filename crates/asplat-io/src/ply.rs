//! PLY reading (ascii, binary little and big endian) and writing.
//!
//! Any property order and scalar type; extra properties and extra elements
//! (lists included, e.g. `range_grid`) are skipped; faces come from a `face`
//! element (`vertex_indices` or `vertex_index`, polygons fan-triangulated)
//! or a `tristrips` element (−1 restarts). Binary elements of fixed-size
//! records are read in large chunks, so big files stream at disk speed.
use crate::error::{IoError, Result};
use std::io::{BufRead, Read};
use std::path::Path;

/// Scalar property types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    /// int8 / char
    I8,
    /// uint8 / uchar
    U8,
    /// int16 / short
    I16,
    /// uint16 / ushort
    U16,
    /// int32 / int
    I32,
    /// uint32 / uint
    U32,
    /// float32 / float
    F32,
    /// float64 / double
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    /// Size in bytes.
    pub fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    /// True for integer types.
    pub fn is_int(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }

    #[inline]
    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().unwrap();
                (if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self {
            Self::I8 => b[0] as i8 as f64,
            Self::U8 => b[0] as f64,
            Self::I16 => get!(i16, 2),
            Self::U16 => get!(u16, 2),
            Self::I32 => get!(i32, 4),
            Self::U32 => get!(u32, 4),
            Self::F32 => get!(f32, 4),
            Self::F64 => get!(f64, 8),
        }
    }
}

/// A property of an element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Property {
    /// A scalar.
    Scalar {
        /// Name.
        name: String,
        /// Type.
        ty: Scalar,
    },
    /// A list: a count then that many items.
    List {
        /// Name.
        name: String,
        /// Type of the count.
        count: Scalar,
        /// Type of the items.
        item: Scalar,
    },
}

impl Property {
    /// The property's name.
    pub fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
}

/// An element declaration.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Element {
    /// Name (`vertex`, `face`, `splat`, …).
    pub name: String,
    /// Number of records.
    pub count: usize,
    /// Properties in file order.
    pub props: Vec<Property>,
}

impl Element {
    /// Index among the scalar properties of the one named `name`.
    pub fn scalar_index(&self, name: &str) -> Option<usize> {
        self.props
            .iter()
            .filter(|p| matches!(p, Property::Scalar { .. }))
            .position(|p| p.name() == name)
    }
    /// Type of the scalar property named `name`.
    pub fn scalar_type(&self, name: &str) -> Option<Scalar> {
        self.props.iter().find_map(|p| match p {
            Property::Scalar { name: n, ty } if n == name => Some(*ty),
            _ => None,
        })
    }
}

/// Storage format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Text.
    Ascii,
    /// Binary little endian.
    BinaryLe,
    /// Binary big endian.
    BinaryBe,
}

/// A parsed header.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Storage format.
    pub format: Format,
    /// Elements in file order.
    pub elements: Vec<Element>,
    /// `comment` lines (without the keyword).
    pub comments: Vec<String>,
}

/// Reads the header, leaving `r` at the first byte of the body.
pub fn read_header<R: BufRead>(r: &mut R, path: &Path) -> Result<Header> {
    let mut line = Vec::new();
    let mut lineno = 0usize;
    let next_line = |r: &mut R, line: &mut Vec<u8>| -> Result<Option<String>> {
        line.clear();
        let n = r
            .read_until(b'\n', line)
            .map_err(|e| IoError::os(path, e))?;
        if n == 0 {
            return Ok(None);
        }
        if line.len() > 4096 {
            return Err(IoError::format(path, "PLY header line too long"));
        }
        Ok(Some(
            String::from_utf8_lossy(line)
                .trim_end_matches(['\n', '\r'])
                .to_string(),
        ))
    };
    let first = next_line(r, &mut line)?;
    lineno += 1;
    match first.as_deref() {
        None => return Err(IoError::format(path, "file is empty")),
        Some(l) if l.trim() == "ply" => {}
        Some(_) => {
            return Err(IoError::format(
                path,
                "not a PLY file (first line is not 'ply')",
            ))
        }
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut comments = Vec::new();
    loop {
        let Some(l) = next_line(r, &mut line)? else {
            return Err(IoError::format(path, "PLY header has no 'end_header'"));
        };
        lineno += 1;
        let toks: Vec<&str> = l.split_ascii_whitespace().collect();
        let bad = |m: &str| IoError::format(path, format!("header line {lineno}: {m}: '{l}'"));
        match toks.first().copied() {
            None => continue,
            Some("end_header") => break,
            Some("comment") | Some("obj_info") => {
                comments.push(l.split_once(' ').map(|x| x.1).unwrap_or("").to_string());
            }
            Some("format") => {
                format = Some(match toks.get(1).copied() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::BinaryLe,
                    Some("binary_big_endian") => Format::BinaryBe,
                    _ => return Err(bad("unknown format")),
                });
            }
            Some("element") => {
                let (Some(name), Some(count)) = (toks.get(1), toks.get(2)) else {
                    return Err(bad("element needs a name and a count"));
                };
                let count: usize = count.parse().map_err(|_| bad("bad element count"))?;
                if elements.iter().any(|e: &Element| e.name == *name) {
                    return Err(bad("an element is declared twice"));
                }
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(bad("property before any element"));
                };
                let prop = if toks.get(1) == Some(&"list") {
                    let (Some(c), Some(i), Some(n)) = (toks.get(2), toks.get(3), toks.get(4))
                    else {
                        return Err(bad("list property needs count type, item type and name"));
                    };
                    let count = Scalar::parse(c).ok_or_else(|| bad("unknown type"))?;
                    let item = Scalar::parse(i).ok_or_else(|| bad("unknown type"))?;
                    if !count.is_int() {
                        return Err(bad("list count type must be an integer"));
                    }
                    Property::List {
                        name: n.to_string(),
                        count,
                        item,
                    }
                } else {
                    let (Some(t), Some(n)) = (toks.get(1), toks.get(2)) else {
                        return Err(bad("property needs a type and a name"));
                    };
                    Property::Scalar {
                        name: n.to_string(),
                        ty: Scalar::parse(t).ok_or_else(|| bad("unknown type"))?,
                    }
                };
                el.props.push(prop);
            }
            Some(_) => return Err(bad("unknown header keyword")),
        }
    }
    let format = format.ok_or_else(|| IoError::format(path, "PLY header has no 'format' line"))?;
    if let Some(e) = elements.iter().find(|e| e.count > 0 && e.props.is_empty()) {
        // records of no bytes: nothing to read, and no end to them
        return Err(IoError::format(
            path,
            format!(
                "element `{}` has {} records but no properties",
                e.name, e.count
            ),
        ));
    }
    Ok(Header {
        format,
        elements,
        comments,
    })
}

/// Streams the records of one element: `f(record, scalars, lists)` gets the
/// scalar properties' values (in declaration order among scalars) and the
/// list properties' items.
pub struct BodyReader<'a, R: BufRead> {
    r: &'a mut R,
    path: &'a Path,
    format: Format,
    line: String,
    pos: usize,
    lineno: usize,
}

impl<'a, R: BufRead> BodyReader<'a, R> {
    /// A reader of the body that follows a header of `format`.
    pub fn new(r: &'a mut R, path: &'a Path, format: Format) -> Self {
        Self {
            r,
            path,
            format,
            line: String::new(),
            pos: 0,
            lineno: 0,
        }
    }

    fn token(&mut self) -> Result<Option<&str>> {
        loop {
            let rest = &self.line[self.pos..];
            let trimmed = rest.trim_start();
            if !trimmed.is_empty() {
                let start = self.line.len() - trimmed.len();
                let end = trimmed
                    .find(|c: char| c.is_ascii_whitespace())
                    .map_or(self.line.len(), |e| start + e);
                self.pos = end;
                return Ok(Some(&self.line[start..end]));
            }
            self.line.clear();
            self.pos = 0;
            let n = self
                .r
                .read_line(&mut self.line)
                .map_err(|e| IoError::os(self.path, e))?;
            self.lineno += 1;
            if n == 0 {
                return Ok(None);
            }
        }
    }

    fn ascii_value(&mut self, what: &dyn Fn() -> String) -> Result<f64> {
        let lineno = self.lineno;
        let path = self.path;
        match self.token()? {
            None => Err(IoError::format(
                path,
                format!("data ends early: {}", what()),
            )),
            Some(t) => t.parse::<f64>().map_err(|_| {
                IoError::format(
                    path,
                    format!("body line {lineno}: '{t}' is not a number ({})", what()),
                )
            }),
        }
    }

    /// Reads every record of `el`.
    pub fn read_element(
        &mut self,
        el: &Element,
        mut f: impl FnMut(usize, &[f64], &[Vec<f64>]) -> Result<()>,
    ) -> Result<()> {
        let n_scalar = el
            .props
            .iter()
            .filter(|p| matches!(p, Property::Scalar { .. }))
            .count();
        let n_list = el.props.len() - n_scalar;
        let mut scalars = vec![0.0f64; n_scalar];
        let mut lists: Vec<Vec<f64>> = vec![Vec::new(); n_list];
        let what = |rec: usize| move || format!("{} {} of {}", el.name, rec, el.count);
        match self.format {
            Format::Ascii => {
                for rec in 0..el.count {
                    let (mut si, mut li) = (0, 0);
                    for p in &el.props {
                        match p {
                            Property::Scalar { .. } => {
                                scalars[si] = self.ascii_value(&what(rec))?;
                                si += 1;
                            }
                            Property::List { .. } => {
                                let c = self.ascii_value(&what(rec))?;
                                if !(c >= 0.0 && c.fract() == 0.0) {
                                    return Err(IoError::format(
                                        self.path,
                                        format!("bad list count {c} in {}", what(rec)()),
                                    ));
                                }
                                let l = &mut lists[li];
                                l.clear();
                                for _ in 0..c as usize {
                                    let v = self.ascii_value(&what(rec))?;
                                    lists[li].push(v);
                                }
                                li += 1;
                            }
                        }
                    }
                    f(rec, &scalars, &lists)?;
                }
            }
            Format::BinaryLe | Format::BinaryBe => {
                let big = self.format == Format::BinaryBe;
                if n_list == 0 {
                    self.read_fixed_records(el, big, &mut scalars, &lists, &mut f)?;
                } else {
                    let mut b = [0u8; 8];
                    for rec in 0..el.count {
                        let (mut si, mut li) = (0, 0);
                        for p in &el.props {
                            match p {
                                Property::Scalar { ty, .. } => {
                                    read_exact_or(
                                        self.r,
                                        &mut b[..ty.size()],
                                        self.path,
                                        &what(rec)(),
                                    )?;
                                    scalars[si] = ty.decode(&b, big);
                                    si += 1;
                                }
                                Property::List { count, item, .. } => {
                                    read_exact_or(
                                        self.r,
                                        &mut b[..count.size()],
                                        self.path,
                                        &what(rec)(),
                                    )?;
                                    let c = count.decode(&b, big);
                                    if c < 0.0 {
                                        return Err(IoError::format(
                                            self.path,
                                            format!("negative list count in {}", what(rec)()),
                                        ));
                                    }
                                    lists[li].clear();
                                    for _ in 0..c as usize {
                                        read_exact_or(
                                            self.r,
                                            &mut b[..item.size()],
                                            self.path,
                                            &what(rec)(),
                                        )?;
                                        lists[li].push(item.decode(&b, big));
                                    }
                                    li += 1;
                                }
                            }
                        }
                        f(rec, &scalars, &lists)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Binary records of scalars only (fixed size), read in chunks of
    /// about a megabyte.
    fn read_fixed_records(
        &mut self,
        el: &Element,
        big: bool,
        scalars: &mut [f64],
        lists: &[Vec<f64>],
        f: &mut impl FnMut(usize, &[f64], &[Vec<f64>]) -> Result<()>,
    ) -> Result<()> {
        let what = |rec: usize| format!("{} {} of {}", el.name, rec, el.count);
        let types: Vec<Scalar> = el
            .props
            .iter()
            .filter_map(|p| match p {
                Property::Scalar { ty, .. } => Some(*ty),
                Property::List { .. } => None,
            })
            .collect();
        let rec_size: usize = types.iter().map(|t| t.size()).sum();
        let chunk_recs = (1 << 20) / rec_size.max(1) + 1;
        let mut buf = vec![0u8; chunk_recs * rec_size];
        let mut rec = 0;
        while rec < el.count {
            let take = chunk_recs.min(el.count - rec);
            let bytes = &mut buf[..take * rec_size];
            read_exact_or(self.r, bytes, self.path, &what(rec))?;
            for r in bytes.chunks_exact(rec_size) {
                let mut off = 0;
                for (s, t) in scalars.iter_mut().zip(&types) {
                    *s = t.decode(&r[off..], big);
                    off += t.size();
                }
                f(rec, scalars, lists)?;
                rec += 1;
            }
        }
        Ok(())
    }

    /// Checks that nothing but whitespace follows the last element.
    pub fn expect_end(&mut self) -> Result<()> {
        match self.format {
            Format::Ascii => {
                if let Some(t) = self.token()? {
                    let t = t.chars().take(20).collect::<String>();
                    return Err(IoError::format(
                        self.path,
                        format!("more data than the header declares (found '{t}' after the last element)"),
                    ));
                }
            }
            _ => {
                let mut extra = [0u8; 1];
                let n = self
                    .r
                    .read(&mut extra)
                    .map_err(|e| IoError::os(self.path, e))?;
                if n > 0 {
                    return Err(IoError::format(
                        self.path,
                        "more data than the header declares (bytes after the last element)",
                    ));
                }
            }
        }
        Ok(())
    }
}

fn read_exact_or<R: Read>(r: &mut R, buf: &mut [u8], path: &Path, what: &str) -> Result<()> {
    r.read_exact(buf).map_err(|e| {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            IoError::format(path, format!("file is truncated: data ends in {what}"))
        } else {
            IoError::os(path, e)
        }
    })
}
