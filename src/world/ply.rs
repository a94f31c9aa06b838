//! PLY point clouds on disk: reads the vertex positions (`x`, `y`, `z` of element `vertex`) of
//! ASCII, binary little-endian and binary big-endian PLY 1.0 files, skipping every other
//! property and element (faces included), and writes point clouds as PLY. Every problem with a
//! file comes back as a [`PlyError`] naming the file and what is wrong; nothing here panics.

use std::fmt;
use std::path::Path;

use nalgebra::Point3;

/// How the data after the header is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

/// A problem with one PLY file: `file` is its path (or the name given to [`parse`]).
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{file}: {problem}")]
pub struct PlyError {
    pub file: String,
    pub problem: PlyProblem,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlyProblem {
    #[error("cannot read or write the file: {0}")]
    Io(String),
    #[error("bad header, line {line}: {message}")]
    Header { line: usize, message: String },
    #[error(
        "bad format line '{0}': expected 'format ascii 1.0', 'format binary_little_endian 1.0' \
         or 'format binary_big_endian 1.0'"
    )]
    Format(String),
    #[error("bad header: no 'element vertex' line")]
    NoVertices,
    #[error("missing property: element vertex has no '{0}'")]
    MissingProperty(&'static str),
    #[error("truncated data: {0}")]
    Truncated(String),
    #[error("bad value: {0}")]
    Value(String),
}

/// Reads the points of the PLY file at `path`.
pub fn read(path: &Path) -> Result<Vec<Point3<f64>>, PlyError> {
    let bytes = std::fs::read(path).map_err(|e| io_error(path, e))?;
    parse(&bytes, &path.display().to_string())
}

/// Reads the points of a PLY file already in memory; `file` names it in errors.
pub fn parse(bytes: &[u8], file: &str) -> Result<Vec<Point3<f64>>, PlyError> {
    let fail = |problem| PlyError { file: file.to_string(), problem };
    let header = parse_header(bytes).map_err(fail)?;
    let body = bytes.get(header.body_start..).unwrap_or_default();
    read_body(&header, body).map_err(fail)
}

/// Writes `points` to `path` as PLY with `float` x, y, z.
pub fn write(path: &Path, points: &[Point3<f64>], format: Format) -> Result<(), PlyError> {
    std::fs::write(path, encode(points, format)).map_err(|e| io_error(path, e))
}

/// The bytes of a PLY file holding `points` as `float` x, y, z (rounded to f32).
pub fn encode(points: &[Point3<f64>], format: Format) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat {} 1.0\ncomment written by apricot\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\nend_header\n",
        format.keyword(),
        points.len()
    )
    .into_bytes();
    for p in points {
        let xyz = [p.x as f32, p.y as f32, p.z as f32];
        match format {
            Format::Ascii => out.extend(format!("{} {} {}\n", xyz[0], xyz[1], xyz[2]).bytes()),
            Format::BinaryLittleEndian => xyz.iter().for_each(|v| out.extend(v.to_le_bytes())),
            Format::BinaryBigEndian => xyz.iter().for_each(|v| out.extend(v.to_be_bytes())),
        }
    }
    out
}

fn io_error(path: &Path, e: std::io::Error) -> PlyError {
    PlyError { file: path.display().to_string(), problem: PlyProblem::Io(e.to_string()) }
}

impl Format {
    fn keyword(self) -> &'static str {
        match self {
            Format::Ascii => "ascii",
            Format::BinaryLittleEndian => "binary_little_endian",
            Format::BinaryBigEndian => "binary_big_endian",
        }
    }

    fn parse_line(line: &str) -> Option<Format> {
        let words: Vec<&str> = line.split_whitespace().collect();
        let format = match words.get(1).copied() {
            Some("ascii") => Format::Ascii,
            Some("binary_little_endian") => Format::BinaryLittleEndian,
            Some("binary_big_endian") => Format::BinaryBigEndian,
            _ => return None,
        };
        (words.len() == 3 && words[2] == "1.0").then_some(format)
    }
}

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        let ty = match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        };
        Some(ty)
    }

    fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The range an integer type holds (floats are unbounded here).
    fn range(self) -> (f64, f64) {
        match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0.0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0.0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0.0, u32::MAX.into()),
            Scalar::F32 | Scalar::F64 => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }
}

impl fmt::Display for Scalar {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        };
        f.write_str(name)
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Property {
    Scalar { name: String, ty: Scalar },
    List { name: String, count: Scalar, item: Scalar },
}

impl Property {
    fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
}

#[derive(Clone, Debug, PartialEq)]
struct Header {
    format: Format,
    elements: Vec<Element>,
    /// Where the data starts: the byte after the `end_header` line.
    body_start: usize,
}

/// Reads the header lines up to `end_header`.
fn parse_header(bytes: &[u8]) -> Result<Header, PlyProblem> {
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let (mut pos, mut line_no) = (0, 0);
    loop {
        line_no += 1;
        let (line, next) = header_line(bytes, pos, line_no)?;
        pos = next;
        let bad = |message: String| PlyProblem::Header { line: line_no, message };
        let keyword = line.split_whitespace().next().unwrap_or("");
        match (line_no, keyword) {
            (1, "ply") if line.trim() == "ply" => {}
            (1, _) => return Err(bad("the file does not start with 'ply'".into())),
            (_, "format") if format.is_some() => return Err(bad("a second format line".into())),
            (_, "format") => format = Some(Format::parse_line(line).ok_or(PlyProblem::Format(line.into()))?),
            (_, "comment" | "obj_info") | (_, "") => {}
            (_, "element") => elements.push(parse_element(line).map_err(bad)?),
            (_, "property") => {
                let element = elements.last_mut().ok_or_else(|| bad("a property before any element".into()))?;
                element.properties.push(parse_property(line).map_err(bad)?);
            }
            (_, "end_header") => {
                let format = format.ok_or_else(|| bad("end_header before any format line".into()))?;
                return Ok(Header { format, elements, body_start: pos });
            }
            _ => return Err(bad(format!("unexpected line '{line}'"))),
        }
    }
}

/// The header line starting at `pos` (without its line ending) and where the next one starts.
fn header_line(bytes: &[u8], pos: usize, line_no: usize) -> Result<(&str, usize), PlyProblem> {
    let bad = |message: &str| PlyProblem::Header { line: line_no, message: message.into() };
    let rest = bytes.get(pos..).unwrap_or_default();
    let len = rest.iter().position(|&b| b == b'\n').ok_or_else(|| bad("the file ends before 'end_header'"))?;
    let line = std::str::from_utf8(&rest[..len]).map_err(|_| bad("the line is not text"))?;
    Ok((line.trim_end_matches('\r'), pos + len + 1))
}

fn parse_element(line: &str) -> Result<Element, String> {
    match line.split_whitespace().collect::<Vec<_>>()[..] {
        [_, name, count] => {
            let count = count.parse().map_err(|_| format!("element {name} has a bad count '{count}'"))?;
            Ok(Element { name: name.into(), count, properties: Vec::new() })
        }
        _ => Err(format!("expected 'element NAME COUNT', found '{line}'")),
    }
}

fn parse_property(line: &str) -> Result<Property, String> {
    let ty = |name: &str| Scalar::parse(name).ok_or_else(|| format!("unknown property type '{name}'"));
    match line.split_whitespace().collect::<Vec<_>>()[..] {
        [_, "list", count, item, name] => {
            let count = ty(count)?;
            if count.is_float() {
                return Err(format!("list {name} has a non-integer count type '{count}'"));
            }
            Ok(Property::List { name: name.into(), count, item: ty(item)? })
        }
        [_, t, name] if t != "list" => Ok(Property::Scalar { name: name.into(), ty: ty(t)? }),
        _ => Err(format!("expected 'property TYPE NAME' or 'property list COUNT ITEM NAME', found '{line}'")),
    }
}

/// Where x, y and z are among the vertex element's properties.
fn xyz_indices(vertex: &Element) -> Result<[usize; 3], PlyProblem> {
    let find = |axis: &'static str| {
        let i = vertex.properties.iter().position(|p| p.name() == axis).ok_or(PlyProblem::MissingProperty(axis))?;
        match &vertex.properties[i] {
            Property::Scalar { ty, .. } if ty.is_float() => Ok(i),
            Property::Scalar { ty, .. } => {
                Err(PlyProblem::Value(format!("vertex property {axis} is {ty}; expected float or double")))
            }
            Property::List { .. } => Err(PlyProblem::Value(format!("vertex property {axis} is a list"))),
        }
    };
    Ok([find("x")?, find("y")?, find("z")?])
}

fn read_body(header: &Header, body: &[u8]) -> Result<Vec<Point3<f64>>, PlyProblem> {
    let vertex = header.elements.iter().find(|e| e.name == "vertex").ok_or(PlyProblem::NoVertices)?;
    let xyz = xyz_indices(vertex)?;
    let mut data = Data { bytes: body, pos: 0, format: header.format };
    let mut points = Vec::new();
    for element in &header.elements {
        // Rows of no properties take no bytes: a huge count of them would only spin.
        if element.properties.is_empty() {
            if element.count > 0 && std::ptr::eq(element, vertex) {
                return Err(PlyProblem::MissingProperty("x"));
            }
            continue;
        }
        let is_vertex = std::ptr::eq(element, vertex);
        if is_vertex {
            points.reserve(element.count.min(body.len() as u64) as usize);
        }
        for row in 0..element.count {
            let values = read_row(&mut data, element, row)?;
            if is_vertex {
                points.push(point_of(&values, xyz, row)?);
            }
        }
    }
    Ok(points)
}

/// One row of an element: the value of each scalar property (lists are read and dropped, NaN
/// in their place).
fn read_row(data: &mut Data, element: &Element, row: u64) -> Result<Vec<f64>, PlyProblem> {
    let fail = |e: ReadFail| e.problem(element, row);
    let mut values = Vec::with_capacity(element.properties.len());
    for property in &element.properties {
        match property {
            Property::Scalar { ty, .. } => values.push(data.value(*ty).map_err(fail)?),
            Property::List { count, item, .. } => {
                let n = data.value(*count).map_err(fail)?;
                if n < 0.0 {
                    return Err(fail(ReadFail::Bad(format!("negative list length {n}"))));
                }
                for _ in 0..n as u64 {
                    data.value(*item).map_err(fail)?;
                }
                values.push(f64::NAN);
            }
        }
    }
    Ok(values)
}

fn point_of(values: &[f64], [x, y, z]: [usize; 3], row: u64) -> Result<Point3<f64>, PlyProblem> {
    let p = Point3::new(values[x], values[y], values[z]);
    if p.iter().all(|v| v.is_finite()) {
        Ok(p)
    } else {
        Err(PlyProblem::Value(format!("vertex {row} has a coordinate that is not a finite number")))
    }
}

/// Why a value could not be read.
enum ReadFail {
    End,
    Bad(String),
}

impl ReadFail {
    fn problem(self, element: &Element, row: u64) -> PlyProblem {
        match self {
            ReadFail::End => {
                PlyProblem::Truncated(format!("the data ends inside {} {row} of {}", element.name, element.count))
            }
            ReadFail::Bad(what) => PlyProblem::Value(format!("{} {row}: {what}", element.name)),
        }
    }
}

/// The data after the header, read value by value.
struct Data<'a> {
    bytes: &'a [u8],
    pos: usize,
    format: Format,
}

impl Data<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64, ReadFail> {
        match self.format {
            Format::Ascii => self.ascii_value(ty),
            Format::BinaryLittleEndian | Format::BinaryBigEndian => self.binary_value(ty),
        }
    }

    fn ascii_value(&mut self, ty: Scalar) -> Result<f64, ReadFail> {
        let token = self.token().ok_or(ReadFail::End)?;
        let bad = || ReadFail::Bad(format!("'{token}' is not a {ty}"));
        let value = match ty {
            Scalar::F32 => token.parse::<f32>().map(f64::from).map_err(|_| bad())?,
            Scalar::F64 => token.parse::<f64>().map_err(|_| bad())?,
            _ => token.parse::<i64>().map_err(|_| bad())? as f64,
        };
        let (lo, hi) = ty.range();
        if (lo..=hi).contains(&value) || value.is_nan() { Ok(value) } else { Err(bad()) }
    }

    /// The next whitespace-separated word, as text.
    fn token(&mut self) -> Option<String> {
        let rest = self.bytes.get(self.pos..)?;
        let start = rest.iter().position(|b| !b.is_ascii_whitespace())?;
        let len = rest[start..].iter().position(|b| b.is_ascii_whitespace()).unwrap_or(rest.len() - start);
        self.pos += start + len;
        Some(String::from_utf8_lossy(&rest[start..start + len]).into_owned())
    }

    fn binary_value(&mut self, ty: Scalar) -> Result<f64, ReadFail> {
        macro_rules! number {
            ($t:ty) => {{
                let bytes = self.take()?;
                let v = if self.format == Format::BinaryBigEndian {
                    <$t>::from_be_bytes(bytes)
                } else {
                    <$t>::from_le_bytes(bytes)
                };
                f64::from(v)
            }};
        }
        Ok(match ty {
            Scalar::I8 => number!(i8),
            Scalar::U8 => number!(u8),
            Scalar::I16 => number!(i16),
            Scalar::U16 => number!(u16),
            Scalar::I32 => number!(i32),
            Scalar::U32 => number!(u32),
            Scalar::F32 => number!(f32),
            Scalar::F64 => number!(f64),
        })
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], ReadFail> {
        let end = self.pos.checked_add(N).ok_or(ReadFail::End)?;
        let chunk = self.bytes.get(self.pos..end).ok_or(ReadFail::End)?;
        self.pos = end;
        <[u8; N]>::try_from(chunk).map_err(|_| ReadFail::End)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points() -> Vec<Point3<f64>> {
        vec![Point3::new(0.0, 0.5, -1.25), Point3::new(0.1, 0.29, 0.6), Point3::new(1e-3, 123.456, -0.07)]
    }

    fn rounded(points: &[Point3<f64>]) -> Vec<Point3<f64>> {
        points.iter().map(|p| p.map(|v| f64::from(v as f32))).collect()
    }

    /// An ASCII file whose vertices have x, y, z of type `ty`, with data `rows` (one per line).
    fn ascii_xyz(ty: &str, rows: &str) -> Vec<u8> {
        let n = rows.lines().count();
        let props: String = ["x", "y", "z"].iter().map(|a| format!("property {ty} {a}\n")).collect();
        format!("ply\nformat ascii 1.0\nelement vertex {n}\n{props}end_header\n{rows}").into_bytes()
    }

    fn problem(text: &[u8]) -> PlyProblem {
        parse(text, "bad.ply").expect_err("the file is malformed").problem
    }

    #[test]
    fn ascii_and_binary_round_trip_the_same_points() {
        let want = rounded(&points());
        for format in [Format::Ascii, Format::BinaryLittleEndian, Format::BinaryBigEndian] {
            let got = parse(&encode(&points(), format), "mem.ply").unwrap();
            assert_eq!(got, want, "{format:?}");
        }
    }

    #[test]
    fn a_written_file_reads_back() {
        let path = std::env::temp_dir().join(format!("apricot-ply-{}.ply", std::process::id()));
        write(&path, &points(), Format::BinaryLittleEndian).unwrap();
        let got = read(&path);
        let _ = std::fs::remove_file(&path);
        assert_eq!(got.unwrap(), rounded(&points()));
    }

    #[test]
    fn other_properties_and_elements_are_skipped() {
        let mut bin = b"ply\r\nformat binary_big_endian 1.0\r\nelement vertex 2\r\nproperty uchar red\r\n\
            property double z\r\nproperty float x\r\nproperty list uchar int extra\r\nproperty float y\r\n\
            element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
            .to_vec();
        for (z, x, list, y) in [(3.0f64, 1.0f32, &[7i32, 8][..], 2.0f32), (6.0, 4.0, &[], 5.0)] {
            bin.push(200);
            bin.extend(z.to_be_bytes());
            bin.extend(x.to_be_bytes());
            bin.push(list.len() as u8);
            list.iter().for_each(|v| bin.extend(v.to_be_bytes()));
            bin.extend(y.to_be_bytes());
        }
        bin.push(3);
        [0i32, 1, 1].iter().for_each(|v| bin.extend(v.to_be_bytes()));
        let ascii = b"ply\nformat ascii 1.0\ncomment hi\nelement face 1\nproperty list uchar int vertex_indices\n\
            element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar alpha\n\
            end_header\n3 0 1 1\n1 2 3 255\n4 5 6 0\n";
        let want = vec![Point3::new(1.0, 2.0, 3.0), Point3::new(4.0, 5.0, 6.0)];
        assert_eq!(parse(&bin, "bin.ply").unwrap(), want);
        assert_eq!(parse(ascii, "ascii.ply").unwrap(), want);
    }

    /// An element without properties takes no bytes, so even 2^64 − 1 of them end at once.
    #[test]
    fn a_huge_count_of_empty_rows_is_skipped_at_once() {
        let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement junk 18446744073709551615\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec();
        bytes.extend_from_slice(&[0u8; 12]);
        assert_eq!(parse(&bytes, "junk.ply").unwrap().len(), 1);
    }

    #[test]
    fn truncated_binary_data_is_an_error() {
        let bytes = encode(&points(), Format::BinaryLittleEndian);
        let err = parse(&bytes[..bytes.len() - 5], "cut.ply").unwrap_err();
        assert!(matches!(err.problem, PlyProblem::Truncated(_)), "{err}");
        let text = err.to_string();
        assert!(text.starts_with("cut.ply: truncated data") && text.contains("vertex 2 of 3"), "{text}");
        let ascii = encode(&points(), Format::Ascii);
        assert!(matches!(problem(&ascii[..ascii.len() - 8]), PlyProblem::Truncated(_)));
    }

    #[test]
    fn a_missing_coordinate_is_named() {
        let text = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float z\nend_header\n1 2\n";
        assert_eq!(problem(text), PlyProblem::MissingProperty("y"));
        assert!(parse(text, "f.ply").unwrap_err().to_string().contains("no 'y'"));
        assert!(problem(&ascii_xyz("int", "1 2 3\n")).to_string().contains("vertex property x is int"));
        let no_vertex = b"ply\nformat ascii 1.0\nelement face 0\nend_header\n";
        assert!(problem(no_vertex).to_string().contains("no 'element vertex'"));
    }

    #[test]
    fn bad_format_lines_and_headers_are_errors() {
        let bad_format = b"ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n";
        assert_eq!(problem(bad_format), PlyProblem::Format("format binary_middle_endian 1.0".into()));
        assert!(matches!(problem(b"ply\nformat ascii 2.0\nend_header\n"), PlyProblem::Format(_)));
        let header = |text: &[u8]| match problem(text) {
            PlyProblem::Header { line, message } => (line, message),
            other => panic!("expected a header problem, got {other}"),
        };
        assert_eq!(header(b"PLY\n").0, 1);
        assert!(header(b"ply\nformat ascii 1.0\nelement vertex 1\n").1.contains("ends before 'end_header'"));
        assert!(header(b"ply\nformat ascii 1.0\nelement vertex many\nend_header\n").1.contains("bad count"));
        assert!(header(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n").1.contains("before any element"));
        assert!(header(b"ply\nformat ascii 1.0\nelement v 1\nproperty quad x\nend_header\n").1.contains("'quad'"));
        assert!(header(b"ply\nelement vertex 0\nend_header\n").1.contains("format"));
    }

    #[test]
    fn bad_ascii_values_are_errors() {
        let err = parse(&ascii_xyz("float", "1 2 3\n4 five 6\n"), "v.ply").unwrap_err().to_string();
        assert!(err.contains("vertex 1: 'five' is not a float"), "{err}");
        assert!(problem(&ascii_xyz("float", "1 NaN 3\n")).to_string().contains("not a finite number"));
    }

    #[test]
    fn a_missing_file_is_named() {
        let err = read(Path::new("/nonexistent/cloud.ply")).unwrap_err();
        assert!(err.to_string().starts_with("/nonexistent/cloud.ply: cannot read"), "{err}");
    }
}
