//! The cell-table file: versioned, checksummed, bound to its robot file.
//!
//! Layout (all integers and floats little-endian):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `RGCELLS\0` |
//! | 8 | 4 | format version (`u32`, [`FORMAT_VERSION`]) |
//! | 12 | 4 | joints `n` (`u32`) |
//! | 16 | 8 | robot-file hash ([`RobotModel::source_hash`], FNV-1a 64) |
//! | 24 | 8 | dynamics fingerprint ([`dynamics_fingerprint`](super::dynamics_fingerprint)) |
//! | 32 | 8 | cells (`u64`) |
//! | 40 | 4 | intervals per cell (`u32`) |
//! | 44 | 4 | friction flag (`u32`, informational: friction is evaluated online) |
//! | 48 | 32·n | per joint: cells `u32` (0 = not gridded), 4 zero bytes, `q_min`, `q_max`, evaluation point (`f64`, rad) |
//! | 48+32n | 8·entries·cells | per cell, per interval: `lo`, `hi` (`f32`) |
//! | end−8−8(n³+n²) | 8(n³+n²) | the largest slopes `|∂H/∂q|`, `|∂g/∂q|` over the cells (`f64`, [`CellTable::slope_bounds`]) |
//! | end−8 | 8 | FNV-1a 64 of every byte before it |
//!
//! [`CellTable::load`] checks, in order: magic, version, length against the
//! header (truncated or trailing data), checksum, robot-file hash, dynamics
//! fingerprint, then the content (grid valid for the model, bounds ordered).
//! [`CellTable::save`] writes a temporary file beside the target and renames it,
//! so a reader never sees half a table.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use super::dependence::JointDependence;
use super::error::TableFileError;
use super::grid::{Axis, Grid, GridSpec};
use super::layout::Layout;
use super::table::{CellTable, dynamics_fingerprint};
use crate::robot::{Fnv1a64, MAX_DOF, RobotModel, fnv1a64};

/// The file's first eight bytes.
pub const MAGIC: [u8; 8] = *b"RGCELLS\0";
/// The format version this build reads and writes.
pub const FORMAT_VERSION: u32 = 2;

const HEADER: usize = 48;
const PER_JOINT: usize = 32;
/// Bytes of cells read and decoded at a time by [`CellTable::load`].
const READ_CHUNK: usize = 1 << 20;

fn u32_at(b: &[u8], o: usize) -> u32 {
    u32::from_le_bytes(b[o..o + 4].try_into().expect("4 bytes"))
}

fn u64_at(b: &[u8], o: usize) -> u64 {
    u64::from_le_bytes(b[o..o + 8].try_into().expect("8 bytes"))
}

fn f64_at(b: &[u8], o: usize) -> f64 {
    f64::from_bits(u64_at(b, o))
}

impl CellTable {
    /// The file image of the table.
    pub fn to_bytes(&self) -> Vec<u8> {
        let n = self.dof();
        let mut b = Vec::with_capacity(HEADER + PER_JOINT * n + 4 * self.data.len() + 8);
        b.extend_from_slice(&MAGIC);
        b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        b.extend_from_slice(&(n as u32).to_le_bytes());
        b.extend_from_slice(&self.robot_hash.to_le_bytes());
        b.extend_from_slice(&self.params_hash.to_le_bytes());
        b.extend_from_slice(&(self.cell_count() as u64).to_le_bytes());
        b.extend_from_slice(&(self.layout.entries as u32).to_le_bytes());
        b.extend_from_slice(&u32::from(self.friction.is_some()).to_le_bytes());
        for (j, axis) in self.grid.axes.iter().enumerate() {
            let (count, point) = match axis {
                Axis::Cells(e) => ((e.len() - 1) as u32, 0.0),
                Axis::Point(p) => (0, *p),
            };
            let (lo, hi) = self.grid.limits[j];
            b.extend_from_slice(&count.to_le_bytes());
            b.extend_from_slice(&[0u8; 4]);
            for x in [lo, hi, point] {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        for &v in &self.data {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for &v in &self.slopes {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let sum = fnv1a64(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Writes the table to `path` (via a temporary file in the same directory
    /// and a rename). Returns the bytes written.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<u64, TableFileError> {
        let path = path.as_ref();
        let bytes = self.to_bytes();
        let mut tmp_name = path
            .file_name()
            .map(|s| s.to_os_string())
            .unwrap_or_default();
        tmp_name.push(format!(".tmp.{}", std::process::id()));
        let tmp = path.with_file_name(tmp_name);
        let io = |p: &Path| {
            let p = p.to_path_buf();
            move |source| TableFileError::Io { path: p, source }
        };
        let result = (|| {
            let mut f = std::fs::File::create(&tmp).map_err(io(&tmp))?;
            f.write_all(&bytes).map_err(io(&tmp))?;
            f.sync_all().map_err(io(&tmp))?;
            drop(f);
            std::fs::rename(&tmp, path).map_err(io(path))
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result.map(|()| bytes.len() as u64)
    }

    /// Reads a table from `path` for `model`; see [`CellTable::from_bytes`].
    /// The file is read in chunks and its cells go straight into the table:
    /// the process never holds the file image and the table at once (the
    /// default table's 43 MB, once instead of twice at start-up).
    pub fn load(path: impl AsRef<Path>, model: &RobotModel) -> Result<CellTable, TableFileError> {
        let path = path.as_ref();
        let io = |source| TableFileError::Io {
            path: PathBuf::from(path),
            source,
        };
        let mut f = std::fs::File::open(path).map_err(io)?;
        let len = f.metadata().map_err(io)?.len();
        CellTable::read_from(&mut f, len, model, READ_CHUNK, io)
    }

    /// Parses a file image for `model`, refusing a wrong magic or version, a
    /// truncated or over-long file, a bad checksum, another robot file or other
    /// dynamic parameters, and inconsistent content.
    pub fn from_bytes(b: &[u8], model: &RobotModel) -> Result<CellTable, TableFileError> {
        // (reading a slice of the length given cannot fail)
        let io = |source| TableFileError::Io {
            path: PathBuf::from("(file image in memory)"),
            source,
        };
        CellTable::read_from(&mut &b[..], b.len() as u64, model, READ_CHUNK, io)
    }

    /// The table of the `found` bytes `r` yields, in the order of the
    /// checks of [`CellTable::from_bytes`], the cells read `chunk` bytes at a
    /// time (rounded down to whole `f32`s, at least one); `io` names a read
    /// that fails.
    fn read_from(
        r: &mut impl Read,
        found: u64,
        model: &RobotModel,
        chunk: usize,
        io: impl Fn(std::io::Error) -> TableFileError,
    ) -> Result<CellTable, TableFileError> {
        let chunk = (chunk / 4).max(1) * 4;
        let header = read_header(r, found, &io)?;
        let body = read_body(r, &header, chunk, &io)?;
        check_binding(&header, model)?;
        table_of(model, &header, body)
    }
}

/// A header that passed the checks of its own: magic, version, joints, and a
/// file length that matches it.
struct Header {
    /// The header's bytes (hashed with the rest).
    bytes: [u8; HEADER],
    /// Joints `n`.
    joints: usize,
    /// Cells in the file.
    cells: u64,
    /// Intervals per cell.
    entries: usize,
    /// The file length the header implies, bytes.
    expected: u64,
}

/// The rest of the file, read and hashed, its checksum verified.
struct Body {
    /// Per joint: cells, zeros, `q_min`, `q_max`, evaluation point.
    joints: Vec<u8>,
    /// Per cell, per interval: `lo`, `hi`.
    data: Vec<f32>,
    /// The slope bounds (`f64`, little-endian).
    slope_bytes: Vec<u8>,
}

/// A file whose content does not make a table.
fn invalid(reason: String) -> TableFileError {
    TableFileError::Invalid { reason }
}

/// The header of a file of `found` bytes (all of the file when it is
/// shorter): magic, version, truncation, joints, and the length the header
/// implies against `found` (truncated or trailing data).
fn read_header(
    r: &mut impl Read,
    found: u64,
    io: &impl Fn(std::io::Error) -> TableFileError,
) -> Result<Header, TableFileError> {
    let mut header = [0u8; HEADER];
    let b = &mut header[..found.min(HEADER as u64) as usize];
    r.read_exact(b).map_err(io)?;
    let b = &*b;
    if b.len() < MAGIC.len() || b[..8] != MAGIC {
        if b.len() >= MAGIC.len() || !MAGIC.starts_with(b) {
            return Err(TableFileError::BadMagic {
                found: b[..b.len().min(8)].to_vec(),
                expected: MAGIC.to_vec(),
            });
        }
        return Err(TableFileError::Truncated {
            expected: (HEADER + 8) as u64,
            found,
        });
    }
    if b.len() < 12 {
        return Err(TableFileError::Truncated {
            expected: (HEADER + 8) as u64,
            found,
        });
    }
    let version = u32_at(b, 8);
    if version != FORMAT_VERSION {
        return Err(TableFileError::UnsupportedVersion {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    if b.len() < HEADER {
        return Err(TableFileError::Truncated {
            expected: (HEADER + 8) as u64,
            found,
        });
    }
    let n = u32_at(b, 12) as usize;
    let cells = u64_at(b, 32);
    let entries = u32_at(b, 40) as usize;
    if n == 0 || n > MAX_DOF {
        return Err(invalid(format!("{n} joints (1 to {MAX_DOF} allowed)")));
    }
    let expected = (entries as u64)
        .checked_mul(8)
        .and_then(|e| e.checked_mul(cells))
        .and_then(|d| {
            d.checked_add((HEADER + PER_JOINT * n + 8 + 8 * CellTable::slope_count(n)) as u64)
        })
        .ok_or_else(|| invalid(format!("{cells} cells of {entries} intervals overflow")))?;
    if found < expected {
        return Err(TableFileError::Truncated { expected, found });
    }
    if found > expected {
        return Err(TableFileError::TrailingData { expected, found });
    }
    Ok(Header {
        bytes: header,
        joints: n,
        cells,
        entries,
        expected,
    })
}

/// The rest after `header`, hashed as it comes: the joints, the cells
/// (decoded `chunk` bytes at a time, [`read_cells`]), the slopes, the
/// checksum — which must be the hash of everything before it.
fn read_body(
    r: &mut impl Read,
    header: &Header,
    chunk: usize,
    io: &impl Fn(std::io::Error) -> TableFileError,
) -> Result<Body, TableFileError> {
    let n = header.joints;
    let mut hash = Fnv1a64::new();
    hash.update(&header.bytes);
    let mut joints = vec![0u8; PER_JOINT * n];
    r.read_exact(&mut joints).map_err(io)?;
    hash.update(&joints);
    // (the length matched the header: the cells fit in the file read)
    let cell_bytes =
        (header.expected as usize) - HEADER - PER_JOINT * n - 8 * CellTable::slope_count(n) - 8;
    let data = read_cells(r, cell_bytes, chunk, &mut hash, io)?;
    let mut slope_bytes = vec![0u8; 8 * CellTable::slope_count(n)];
    r.read_exact(&mut slope_bytes).map_err(io)?;
    hash.update(&slope_bytes);
    let mut sum = [0u8; 8];
    r.read_exact(&mut sum).map_err(io)?;
    let stored = u64::from_le_bytes(sum);
    let computed = hash.finish();
    if stored != computed {
        return Err(TableFileError::Checksum { stored, computed });
    }
    Ok(Body {
        joints,
        data,
        slope_bytes,
    })
}

/// The `cell_bytes` bytes of cells as `f32`s, read and hashed `chunk` bytes
/// at a time (the file image is never held whole).
fn read_cells(
    r: &mut impl Read,
    cell_bytes: usize,
    chunk: usize,
    hash: &mut Fnv1a64,
    io: &impl Fn(std::io::Error) -> TableFileError,
) -> Result<Vec<f32>, TableFileError> {
    let mut data: Vec<f32> = Vec::with_capacity(cell_bytes / 4);
    let mut buf = vec![0u8; chunk.min(cell_bytes)];
    let mut left = cell_bytes;
    while left > 0 {
        let part = &mut buf[..chunk.min(left)];
        r.read_exact(part).map_err(io)?;
        hash.update(part);
        data.extend(
            part.chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))),
        );
        left -= part.len();
    }
    Ok(data)
}

/// The table was made for `model`: its robot-file hash and dynamics
/// fingerprint are the model's.
fn check_binding(header: &Header, model: &RobotModel) -> Result<(), TableFileError> {
    let b = &header.bytes;
    let robot_hash = u64_at(b, 16);
    if robot_hash != model.source_hash {
        return Err(TableFileError::RobotHashMismatch {
            table: robot_hash,
            robot: model.source_hash,
        });
    }
    let params_hash = u64_at(b, 24);
    let ours = dynamics_fingerprint(model);
    if params_hash != ours {
        return Err(TableFileError::ParameterMismatch {
            table: params_hash,
            robot: ours,
        });
    }
    Ok(())
}

/// The table of a checked header and body, once its content is consistent
/// with `model`: joints and intervals per cell, the grid (valid for the model,
/// its cell count, the joint limits bit for bit, finite evaluation points),
/// the slope bounds (finite, ≥ 0) and every interval ordered.
fn table_of(model: &RobotModel, header: &Header, body: Body) -> Result<CellTable, TableFileError> {
    let n = header.joints;
    if n != model.dof() {
        return Err(invalid(format!(
            "{n} joints, the robot has {}",
            model.dof()
        )));
    }
    let layout = Layout::new(n);
    if header.entries != layout.entries {
        return Err(invalid(format!(
            "{} intervals per cell, expected {}",
            header.entries, layout.entries
        )));
    }
    let (spec, grid) = grid_of(model, header.cells, &body.joints)?;
    let slopes: Vec<f64> = body
        .slope_bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    if let Some(x) = slopes.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(invalid(format!("a slope bound is {x}")));
    }
    for (e, pair) in body.data.chunks_exact(2).enumerate() {
        let (lo, hi) = (pair[0], pair[1]);
        if lo.is_nan() || hi.is_nan() || lo > hi || lo == f32::INFINITY || hi == f32::NEG_INFINITY {
            return Err(invalid(format!(
                "interval {e} (cell {}) is [{lo}, {hi}]",
                e / layout.entries
            )));
        }
    }
    let mut table = CellTable::from_parts(model, spec, grid, body.data, slopes);
    let b = &header.bytes;
    table.robot_hash = u64_at(b, 16);
    table.params_hash = u64_at(b, 24);
    Ok(table)
}

/// The grid of the per-joint records `joints` for `model`: the spec valid
/// for the model with `cells` cells, the limits the model's (bit for bit),
/// the evaluation points of the joints not gridded finite.
fn grid_of(
    model: &RobotModel,
    cells: u64,
    joints: &[u8],
) -> Result<(GridSpec, Grid), TableFileError> {
    let n = model.dof();
    let mut counts = Vec::with_capacity(n);
    let mut limits = Vec::with_capacity(n);
    let mut points = Vec::with_capacity(n);
    for j in 0..n {
        let o = PER_JOINT * j;
        counts.push(u32_at(joints, o));
        limits.push((f64_at(joints, o + 8), f64_at(joints, o + 16)));
        points.push(f64_at(joints, o + 24));
    }
    let spec = GridSpec::new(counts).map_err(|e| invalid(e.to_string()))?;
    spec.validate(n, &JointDependence::analyse(model))
        .map_err(|e| invalid(e.to_string()))?;
    if spec.total_cells() as u64 != cells {
        return Err(invalid(format!(
            "{cells} cells, the grid {spec} has {}",
            spec.total_cells()
        )));
    }
    for (j, (&(lo, hi), l)) in limits.iter().zip(&model.links).enumerate() {
        if lo.to_bits() != l.limits.q_min.to_bits() || hi.to_bits() != l.limits.q_max.to_bits() {
            return Err(invalid(format!(
                "limits of q{} differ from the robot's",
                j + 1
            )));
        }
    }
    let mut grid = Grid::new(&spec, model).map_err(|e| invalid(e.to_string()))?;
    for (axis, &p) in grid.axes.iter_mut().zip(&points) {
        if let Axis::Point(v) = axis {
            if !p.is_finite() {
                return Err(invalid(format!("evaluation point {p} is not finite")));
            }
            *v = p;
        }
    }
    Ok((spec, grid))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::GridSpec;

    fn io(source: std::io::Error) -> TableFileError {
        TableFileError::Io {
            path: PathBuf::from("test"),
            source,
        }
    }

    #[test]
    fn a_table_read_in_chunks_of_any_size_is_the_table() {
        let model = RobotModel::puma560();
        let spec = GridSpec::parse("3x2x2x2", &model).unwrap();
        let t = CellTable::build(&model, &spec, |_, _| {}).unwrap();
        let bytes = t.to_bytes();
        let read = |b: &[u8], found: usize, chunk: usize| {
            CellTable::read_from(&mut &b[..], found as u64, &model, chunk, io)
        };
        for chunk in [1, 4, 8, 12, 4096, READ_CHUNK] {
            let back = read(&bytes, bytes.len(), chunk).unwrap();
            assert_eq!(back.to_bytes(), bytes, "chunk {chunk}");
        }
        // a byte of a cell flipped: the checksum over the chunks refuses it
        let mut flipped = bytes.clone();
        // (in the second 12-byte chunk of the cells)
        flipped[HEADER + PER_JOINT * model.dof() + 13] ^= 0x10;
        for chunk in [4, 12, READ_CHUNK] {
            let e = read(&flipped, flipped.len(), chunk).unwrap_err();
            assert!(
                matches!(e, TableFileError::Checksum { .. }),
                "chunk {chunk}: {e}"
            );
        }
        // a file that shrinks while it is read: an I/O error, never a table
        let e = read(&bytes[..bytes.len() - 100], bytes.len(), 12).unwrap_err();
        assert!(
            matches!(&e, TableFileError::Io { source, .. } if source.kind() == std::io::ErrorKind::UnexpectedEof),
            "{e}"
        );
    }

    #[test]
    fn the_hash_of_parts_is_the_hash_of_the_whole() {
        let bytes: Vec<u8> = (0..1000u32).map(|i| (i * 7 + i / 13) as u8).collect();
        for cut in [0, 1, 499, 1000] {
            let mut h = Fnv1a64::new();
            h.update(&bytes[..cut]);
            h.update(&bytes[cut..]);
            assert_eq!(h.finish(), fnv1a64(&bytes), "cut at {cut}");
        }
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    }
}
