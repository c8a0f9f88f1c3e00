//! C3D marker files (the binary format of Vicon, Qualisys and most motion-capture systems):
//! writing marker tracks and reading markers back as tracks.
//!
//! Written: Intel byte order (processor type 84), floating-point data (`POINT:SCALE` −1), one
//! 512-byte header block, the parameter blocks (groups `POINT` and `ANALOG`), then for every
//! frame `x y z residual` of every marker as 32-bit floats; millimetres, z up (the figure's
//! world, and the usual C3D convention); labels are the figure's marker names; a marker not seen
//! in a frame has residual −1. No analog channels, no events.
//!
//! Read: Intel files of either data format (floats, or 16-bit integers times `POINT:SCALE`),
//! analog samples skipped; lengths in `POINT:UNITS` (`mm`, `cm` or `m`, mm when absent) unless
//! the caller names the unit; labels matched to the figure's markers by name (case ignored, a
//! `Subject:` prefix dropped), others ignored; points with a negative residual are not seen.

use crate::source::{LengthUnit, UpAxis};
use crate::{MocapError, Tracks};
use body::markers::{marker_index, marker_names};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// Bytes in a C3D block.
const BLOCK: usize = 512;
/// The processor type of Intel byte order.
const INTEL: u8 = 84;
/// The second byte of the header and of the parameter section.
const KEY: u8 = 0x50;
/// Millimetres per metre: C3D files are written in mm.
const MM_PER_M: f64 = 1000.0;

/// A parameter's value as stored.
#[derive(Clone, Debug)]
enum Value {
    Chars { dims: Vec<usize>, bytes: Vec<u8> },
    Int(Vec<i16>),
    Float(Vec<f32>),
}

impl Value {
    /// A single string.
    fn text(s: &str) -> Value {
        Value::Chars { dims: vec![s.len()], bytes: s.as_bytes().to_vec() }
    }

    /// An array of strings padded with spaces to the longest.
    fn texts(items: &[&str]) -> Value {
        let width = items.iter().map(|s| s.len()).max().unwrap_or(0).max(1);
        let bytes = items.iter().flat_map(|s| format!("{s:<width$}").into_bytes()).collect();
        Value::Chars { dims: vec![width, items.len()], bytes }
    }

    /// The strings of a character parameter (its first dimension is the length of each).
    fn strings(&self) -> Vec<String> {
        match self {
            Value::Chars { dims, bytes } if !dims.is_empty() && dims[0] > 0 => {
                bytes.chunks(dims[0]).map(|c| String::from_utf8_lossy(c).trim().to_string()).collect()
            }
            _ => Vec::new(),
        }
    }
}

/// Parameters of a C3D file by (group, name), upper case.
type Parameters = HashMap<(String, String), Value>;

fn push_parameter(out: &mut Vec<u8>, group: i8, name: &str, value: &Value) {
    let (kind, dims, data): (i8, Vec<usize>, Vec<u8>) = match value {
        Value::Chars { dims, bytes } => (-1, dims.clone(), bytes.clone()),
        Value::Int(v) => (2, if v.len() == 1 { vec![] } else { vec![v.len()] }, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        Value::Float(v) => (4, if v.len() == 1 { vec![] } else { vec![v.len()] }, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
    };
    out.push(name.len() as u8);
    out.push(group as u8);
    out.extend(name.as_bytes());
    // Offset from this word to the next record: itself, type, dimension count, dimensions, data,
    // and the (empty) description's length byte.
    let offset = 2 + 1 + 1 + dims.len() + data.len() + 1;
    out.extend((offset as i16).to_le_bytes());
    out.push(kind as u8);
    out.push(dims.len() as u8);
    out.extend(dims.iter().map(|&d| d as u8));
    out.extend(data);
    out.push(0);
}

fn push_group(out: &mut Vec<u8>, id: i8, name: &str) {
    out.push(name.len() as u8);
    out.push((-id) as u8);
    out.extend(name.as_bytes());
    out.extend(3i16.to_le_bytes());
    out.push(0);
}

/// Marker tracks as a C3D file (see the module doc). The frame rate is the tracks' median; the
/// file can hold at most 65535 frames and marker names of at most 255 bytes.
pub fn write_c3d(tracks: &Tracks) -> Result<Vec<u8>, MocapError> {
    let frames = tracks.frames.len();
    if frames == 0 || frames > u16::MAX as usize {
        return Err(MocapError::Invalid(format!("a C3D file holds 1 to 65535 frames, not {frames}")));
    }
    let names = tracks.names();
    let rate = tracks.fps() as f32;
    let mut parameters = vec![0x01, KEY, 0, INTEL];
    push_group(&mut parameters, 1, "POINT");
    let point = [
        ("USED", Value::Int(vec![names.len() as i16])),
        ("SCALE", Value::Float(vec![-1.0])),
        ("RATE", Value::Float(vec![rate])),
        ("FRAMES", Value::Int(vec![frames as u16 as i16])),
        ("UNITS", Value::text("mm")),
        ("LABELS", Value::texts(&names)),
        ("DESCRIPTIONS", Value::texts(&vec![""; names.len()])),
    ];
    for (name, value) in &point {
        push_parameter(&mut parameters, 1, name, value);
    }
    // DATA_START goes last in POINT so that its value, known once the size is, is easy to patch.
    let data_start_record = parameters.len();
    push_parameter(&mut parameters, 1, "DATA_START", &Value::Int(vec![0]));
    push_group(&mut parameters, 2, "ANALOG");
    push_parameter(&mut parameters, 2, "USED", &Value::Int(vec![0]));
    // No analog channels: a rate of 0, so that `ANALOG:RATE / POINT:RATE` is the header's 0 samples per frame.
    push_parameter(&mut parameters, 2, "RATE", &Value::Float(vec![0.0]));
    parameters.push(0); // a record with an empty name ends the section
    let blocks = parameters.len().div_ceil(BLOCK);
    if blocks > u8::MAX as usize {
        return Err(MocapError::Invalid("too many markers for a C3D parameter section".into()));
    }
    parameters.resize(blocks * BLOCK, 0);
    parameters[2] = blocks as u8;
    let data_start = 2 + blocks;
    let value_at = data_start_record + 2 + "DATA_START".len() + 2 + 2;
    parameters[value_at..value_at + 2].copy_from_slice(&(data_start as i16).to_le_bytes());

    let mut header = vec![0u8; BLOCK];
    header[0] = 2;
    header[1] = KEY;
    let mut word = |n: usize, bytes: &[u8]| header[2 * (n - 1)..2 * (n - 1) + bytes.len()].copy_from_slice(bytes);
    word(2, &(names.len() as u16).to_le_bytes());
    word(3, &0u16.to_le_bytes());
    word(4, &1u16.to_le_bytes());
    word(5, &(frames as u16).to_le_bytes());
    word(6, &0u16.to_le_bytes());
    word(7, &(-1.0f32).to_le_bytes());
    word(9, &(data_start as u16).to_le_bytes());
    word(10, &0u16.to_le_bytes());
    word(11, &rate.to_le_bytes());

    let mut out = header;
    out.extend(parameters);
    for frame in &tracks.frames {
        for point in frame {
            let (p, residual) = match point {
                Some(p) => (p * MM_PER_M, 0.0f32),
                None => (Vector3::zeros(), -1.0),
            };
            for v in [p.x as f32, p.y as f32, p.z as f32, residual] {
                out.extend(v.to_le_bytes());
            }
        }
    }
    out.resize(out.len().div_ceil(BLOCK) * BLOCK, 0);
    Ok(out)
}

/// A little-endian reader over a file's bytes that names the file in its errors.
struct Bytes<'a> {
    data: &'a [u8],
    path: &'a Path,
}

impl Bytes<'_> {
    fn slice(&self, at: usize, len: usize) -> Result<&[u8], MocapError> {
        self.data.get(at..at + len).ok_or_else(|| MocapError::format(self.path, format!("truncated at byte {at}")))
    }
    fn u8(&self, at: usize) -> Result<u8, MocapError> {
        Ok(self.slice(at, 1)?[0])
    }
    fn i16(&self, at: usize) -> Result<i16, MocapError> {
        let b = self.slice(at, 2)?;
        Ok(i16::from_le_bytes([b[0], b[1]]))
    }
    fn u16(&self, at: usize) -> Result<u16, MocapError> {
        Ok(self.i16(at)? as u16)
    }
    fn f32(&self, at: usize) -> Result<f32, MocapError> {
        let b = self.slice(at, 4)?;
        Ok(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
}

fn read_parameters(bytes: &Bytes, start: usize) -> Result<Parameters, MocapError> {
    let mut groups: HashMap<i8, String> = HashMap::new();
    let mut records: Vec<(i8, String, Value)> = Vec::new();
    let mut at = start + 4;
    loop {
        let length = (bytes.u8(at)? as i8).unsigned_abs() as usize;
        if length == 0 {
            break;
        }
        let id = bytes.u8(at + 1)? as i8;
        let name = String::from_utf8_lossy(bytes.slice(at + 2, length)?).to_ascii_uppercase();
        let offset_at = at + 2 + length;
        let offset = bytes.i16(offset_at)?;
        if id < 0 {
            groups.insert(-id, name);
        } else {
            let kind = bytes.u8(offset_at + 2)? as i8;
            let count = bytes.u8(offset_at + 3)? as usize;
            let dims: Vec<usize> = bytes.slice(offset_at + 4, count)?.iter().map(|&d| d as usize).collect();
            let n: usize = dims.iter().product();
            let data = offset_at + 4 + count;
            let value = match kind {
                -1 => Value::Chars { dims, bytes: bytes.slice(data, n)?.to_vec() },
                1 => Value::Int(bytes.slice(data, n)?.iter().map(|&b| b as i16).collect()),
                2 => Value::Int((0..n).map(|k| bytes.i16(data + 2 * k)).collect::<Result<_, _>>()?),
                4 => Value::Float((0..n).map(|k| bytes.f32(data + 4 * k)).collect::<Result<_, _>>()?),
                _ => return Err(MocapError::format(bytes.path, format!("parameter {name}: unknown type {kind}"))),
            };
            records.push((id, name, value));
        }
        if offset <= 0 {
            break;
        }
        at = offset_at + offset as usize;
    }
    Ok(records.into_iter().map(|(id, name, value)| ((groups.get(&id).cloned().unwrap_or_default(), name), value)).collect())
}

/// The figure marker of a C3D label: its name, case ignored, after any `Subject:` prefix.
fn figure_marker(label: &str) -> Option<usize> {
    let name = label.rsplit(':').next().unwrap_or(label).trim().to_ascii_lowercase();
    marker_index(&name)
}

/// Reads the figure's markers from a C3D file as tracks (see the module doc); `up` is the
/// file's up axis (C3D files are usually z up), `unit` overrides `POINT:UNITS`.
pub fn read_c3d(path: &Path, up: UpAxis, unit: Option<LengthUnit>) -> Result<Tracks, MocapError> {
    let data = std::fs::read(path).map_err(|e| MocapError::io(path, e))?;
    let bytes = Bytes { data: &data, path };
    let parameter_block = bytes.u8(0)? as usize;
    if bytes.u8(1)? != KEY || parameter_block == 0 {
        return Err(MocapError::format(path, "not a C3D file (its second byte is not 0x50)"));
    }
    let start = (parameter_block - 1) * BLOCK;
    let processor = bytes.u8(start + 3)?;
    if processor != INTEL {
        let kind = match processor {
            85 => "DEC",
            86 => "MIPS",
            _ => "unknown",
        };
        return Err(MocapError::format(path, format!("processor type {processor} ({kind}): only Intel-format (84) C3D files are read")));
    }
    let parameters = read_parameters(&bytes, start)?;
    let points = bytes.u16(2)? as usize;
    let analog_per_frame = bytes.u16(4)? as usize;
    let (first, last) = (bytes.u16(6)? as usize, bytes.u16(8)? as usize);
    let scale = bytes.f32(12)?;
    let data_start = bytes.u16(16)? as usize;
    let rate = bytes.f32(20)? as f64;
    if last < first || rate.is_nan() || rate <= 0.0 || data_start == 0 {
        return Err(MocapError::format(path, format!("header: frames {first}..{last} at {rate} Hz, data at block {data_start}")));
    }
    let labels = parameters.get(&("POINT".into(), "LABELS".into())).map(Value::strings).unwrap_or_default();
    let columns: Vec<(usize, usize)> = labels.iter().take(points).enumerate().filter_map(|(k, l)| Some((k, figure_marker(l)?))).collect();
    if columns.is_empty() {
        let expected: Vec<&str> = marker_names().collect();
        return Err(MocapError::Invalid(format!(
            "{}: none of the labels [{}] is a figure marker ({})",
            path.display(),
            labels.join(", "),
            expected.join(", ")
        )));
    }
    let metres = match unit {
        Some(unit) => unit.metres(),
        None => match parameters.get(&("POINT".into(), "UNITS".into())).map(Value::strings).and_then(|s| s.first().cloned()).as_deref() {
            None | Some("") | Some("mm") => 0.001,
            Some("cm") => 0.01,
            Some("m") => 1.0,
            Some(other) => return Err(MocapError::format(path, format!("POINT:UNITS `{other}` is not mm, cm or m (pass the unit)"))),
        },
    };
    let float = scale < 0.0;
    let word = if float { 4 } else { 2 };
    let read_value = |at: usize| -> Result<f64, MocapError> { if float { Ok(bytes.f32(at)? as f64) } else { Ok(bytes.i16(at)? as f64 * scale.abs() as f64) } };
    let frame_bytes = word * (4 * points + analog_per_frame);
    let count = last - first + 1;
    let mut frames = Vec::with_capacity(count);
    for f in 0..count {
        let base = (data_start - 1) * BLOCK + f * frame_bytes;
        let frame = columns
            .iter()
            .map(|&(k, _)| {
                let at = base + 4 * word * k;
                let residual = if float { bytes.f32(at + 3 * word)? as f64 } else { bytes.i16(at + 3 * word)? as f64 };
                if residual < 0.0 {
                    return Ok(None);
                }
                let p = Vector3::new(read_value(at)?, read_value(at + word)?, read_value(at + 2 * word)?);
                Ok(Some(up.to_z_up(p) * metres))
            })
            .collect::<Result<Vec<_>, MocapError>>()?;
        frames.push(frame);
    }
    Ok(Tracks { markers: columns.iter().map(|&(_, m)| m).collect(), times_s: (0..count).map(|f| f as f64 / rate).collect(), frames })
}

#[cfg(test)]
mod tests {
    use super::*;
    use body::Figure;

    fn written(name: &str, edit: impl FnOnce(&mut Vec<u8>)) -> std::path::PathBuf {
        let figure = Figure::default();
        let tracks = Tracks::of_poses(&figure, &[figure.neutral_pose()], &[0.0]);
        let mut bytes = write_c3d(&tracks).unwrap();
        edit(&mut bytes);
        let path = std::env::temp_dir().join(format!("dynatrack-c3d-{}-{name}.c3d", std::process::id()));
        std::fs::write(&path, bytes).unwrap();
        path
    }

    #[test]
    fn bad_files_are_one_clear_error() {
        type Case = (&'static str, fn(&mut Vec<u8>), &'static str);
        let cases: [Case; 4] = [
            ("text", |b| *b = b"HIERARCHY".to_vec(), "not a C3D file"),
            ("dec", |b| b[BLOCK + 3] = 85, "processor type 85 (DEC)"),
            ("truncated", |b| b.truncate(2 * BLOCK + 10), "truncated at byte"),
            ("labels", |b| {
                let at = b.windows(6).position(|w| w == b"pelvis").unwrap();
                b[at..at + 6].copy_from_slice(b"LASI  ");
                for m in 1..19 {
                    let name = marker_names().nth(m).unwrap();
                    let at = b.windows(name.len()).position(|w| w == name.as_bytes()).unwrap();
                    b[at] = b'_';
                }
            }, "none of the labels"),
        ];
        for (name, edit, expected) in cases {
            let path = written(name, edit);
            let error = read_c3d(&path, UpAxis::Z, None).unwrap_err().to_string();
            std::fs::remove_file(&path).unwrap();
            assert!(error.contains(expected), "{name}: {error}");
        }
    }

    #[test]
    fn written_c3d_reads_back_with_missing_markers() {
        let figure = Figure::default();
        let poses = vec![figure.neutral_pose(); 3];
        let mut tracks = Tracks::of_poses(&figure, &poses, &[0.0, 0.01, 0.02]);
        tracks.frames[1][4] = None;
        let path = std::env::temp_dir().join(format!("dynatrack-c3d-{}.c3d", std::process::id()));
        std::fs::write(&path, write_c3d(&tracks).unwrap()).unwrap();
        let back = read_c3d(&path, UpAxis::Z, None).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(back.markers, tracks.markers);
        assert_eq!(back.fps(), 100.0);
        assert!(back.frames[1][4].is_none());
        for (a, b) in back.frames.iter().flatten().zip(tracks.frames.iter().flatten()) {
            if let (Some(a), Some(b)) = (a, b) {
                assert!((a - b).norm() < 1e-6, "{a} vs {b}");
            }
        }
    }
}
