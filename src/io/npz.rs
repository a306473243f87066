//! `--format npz`: the diagram as named NumPy arrays in one uncompressed zip archive, the
//! `.npz` that `numpy.load` opens.
//!
//! Arrays (`n` input rows, `V` vertices, `E` edges, `D` duplicates; indices are `<u4`,
//! offsets `<i8`):
//!
//! | name | dtype, shape | content |
//! |---|---|---|
//! | `vertices` | `<f8 (V, 3)` | Voronoi vertices, unit vectors |
//! | `nonempty` | `\|b1 (n,)` | whether cell `i` is non-empty |
//! | `cell_offsets` | `<i8 (n + 1,)` | cell `i`'s vertices are `cell_vertices[cell_offsets[i]:cell_offsets[i + 1]]` |
//! | `cell_vertices` | `<u4` | counter-clockwise seen from outside |
//! | `neighbor_offsets` | `<i8 (n + 1,)` | the same for `cell_neighbors` (they differ only for a hemisphere, which has one neighbour and no vertex) |
//! | `cell_neighbors` | `<u4` | `cell_neighbors[k]` lies across the edge from vertex `k` to `k + 1` |
//! | `areas` | `<f8 (n,)` | cell areas in steradians, 0 for an empty cell |
//! | `edge_cells` | `<u4 (E, 2)` | the two cells of each edge, `i < j`, sorted |
//! | `edge_vertices` | `<u4 (E, 2)` | its ends, counter-clockwise around `edge_cells[:, 0]`; `4294967295` twice for a whole great circle |
//! | `edge_normals` | `<f8 (E, 3)` | unit normal of the edge's great circle, pointing into `edge_cells[:, 0]`'s side |
//! | `delaunay` | `<u4 (E, 2)` | the Laguerre Delaunay pairs (the same pairs as `edge_cells`) |
//! | `duplicates` | `<u4 (D, 2)` | `[k, i]`: row `k` repeats row `i` |
//!
//! The archive is written in one pass over the output (no seeking, so standard output works):
//! every array is generated twice, once for its CRC-32 and size, once to write it. Every entry
//! carries zip64 sizes and offsets, so archives beyond 4 GiB are valid.

use super::npy::{npy_header_len, write_npy_header};
use crate::diagram::Diagram;
use std::io::{self, BufWriter, Write};

/// The value of `edge_vertices` for an edge without vertices (a whole great circle).
const NO_VERTEX: u32 = u32::MAX;

/// One named array of the archive.
#[derive(Clone, Copy)]
enum Array {
    Vertices,
    Nonempty,
    CellOffsets,
    CellVertices,
    NeighborOffsets,
    CellNeighbors,
    Areas,
    EdgeCells,
    EdgeVertices,
    EdgeNormals,
    Delaunay,
    Duplicates,
}

const ARRAYS: [Array; 12] = [
    Array::Vertices,
    Array::Nonempty,
    Array::CellOffsets,
    Array::CellVertices,
    Array::NeighborOffsets,
    Array::CellNeighbors,
    Array::Areas,
    Array::EdgeCells,
    Array::EdgeVertices,
    Array::EdgeNormals,
    Array::Delaunay,
    Array::Duplicates,
];

impl Array {
    fn name(self) -> &'static str {
        match self {
            Array::Vertices => "vertices",
            Array::Nonempty => "nonempty",
            Array::CellOffsets => "cell_offsets",
            Array::CellVertices => "cell_vertices",
            Array::NeighborOffsets => "neighbor_offsets",
            Array::CellNeighbors => "cell_neighbors",
            Array::Areas => "areas",
            Array::EdgeCells => "edge_cells",
            Array::EdgeVertices => "edge_vertices",
            Array::EdgeNormals => "edge_normals",
            Array::Delaunay => "delaunay",
            Array::Duplicates => "duplicates",
        }
    }

    /// The dtype and shape of the array for `diagram`.
    fn layout(self, diagram: &Diagram) -> (&'static str, Vec<usize>) {
        let n = diagram.len();
        let e = diagram.edges().len();
        let cells = || (0..n as u32).filter_map(|i| diagram.cell(i));
        match self {
            Array::Vertices => ("<f8", vec![diagram.vertices().len(), 3]),
            Array::Nonempty => ("|b1", vec![n]),
            Array::CellOffsets | Array::NeighborOffsets => ("<i8", vec![n + 1]),
            Array::CellVertices => ("<u4", vec![cells().map(|c| c.vertices.len()).sum()]),
            Array::CellNeighbors => ("<u4", vec![cells().map(|c| c.neighbors.len()).sum()]),
            Array::Areas => ("<f8", vec![n]),
            Array::EdgeCells | Array::EdgeVertices | Array::Delaunay => ("<u4", vec![e, 2]),
            Array::EdgeNormals => ("<f8", vec![e, 3]),
            Array::Duplicates => ("<u4", vec![diagram.duplicates().len(), 2]),
        }
    }

    /// Write the array's `.npy` file (header and data).
    fn write<W: Write>(self, diagram: &Diagram, out: &mut W) -> io::Result<()> {
        let (descr, shape) = self.layout(diagram);
        write_npy_header(out, descr, &shape)?;
        let n = diagram.len() as u32;
        let f64s = |out: &mut W, values: &[f64]| -> io::Result<()> {
            values
                .iter()
                .try_for_each(|v| out.write_all(&v.to_le_bytes()))
        };
        let u32s = |out: &mut W, values: &[u32]| -> io::Result<()> {
            values
                .iter()
                .try_for_each(|v| out.write_all(&v.to_le_bytes()))
        };
        let offsets = |out: &mut W, length: &dyn Fn(u32) -> usize| -> io::Result<()> {
            let mut total = 0i64;
            out.write_all(&total.to_le_bytes())?;
            for i in 0..n {
                total += length(i) as i64;
                out.write_all(&total.to_le_bytes())?;
            }
            Ok(())
        };
        match self {
            Array::Vertices => diagram.vertices().iter().try_for_each(|v| f64s(out, v)),
            Array::Nonempty => {
                (0..n).try_for_each(|i| out.write_all(&[u8::from(diagram.cell(i).is_some())]))
            }
            Array::CellOffsets => {
                offsets(out, &|i| diagram.cell(i).map_or(0, |c| c.vertices.len()))
            }
            Array::NeighborOffsets => {
                offsets(out, &|i| diagram.cell(i).map_or(0, |c| c.neighbors.len()))
            }
            Array::CellVertices => (0..n)
                .filter_map(|i| diagram.cell(i))
                .try_for_each(|c| u32s(out, c.vertices)),
            Array::CellNeighbors => (0..n)
                .filter_map(|i| diagram.cell(i))
                .try_for_each(|c| u32s(out, c.neighbors)),
            Array::Areas => (0..n).try_for_each(|i| {
                let area = diagram.cell(i).map_or(0.0, |c| c.area);
                out.write_all(&area.to_le_bytes())
            }),
            Array::EdgeCells | Array::Delaunay => {
                diagram.edges().iter().try_for_each(|e| u32s(out, &e.cells))
            }
            Array::EdgeVertices => diagram
                .edges()
                .iter()
                .try_for_each(|e| u32s(out, &e.vertices.unwrap_or([NO_VERTEX; 2]))),
            Array::EdgeNormals => diagram
                .edges()
                .iter()
                .try_for_each(|e| f64s(out, &diagram.edge_normal(e))),
            Array::Duplicates => diagram.duplicates().iter().try_for_each(|d| u32s(out, d)),
        }
    }
}

/// Write `diagram` as an `.npz` archive of the arrays listed in the module documentation.
pub fn write_diagram_npz<W: Write>(diagram: &Diagram, out: W) -> io::Result<()> {
    let mut zip = ZipWriter {
        out: Counting {
            inner: BufWriter::with_capacity(1 << 20, out),
            count: 0,
        },
        entries: Vec::new(),
    };
    for array in ARRAYS {
        let mut sink = BufWriter::with_capacity(1 << 16, Checksum::default());
        array.write(diagram, &mut sink)?;
        let checksum = sink.into_inner().map_err(|e| e.into_error())?;
        let (descr, shape) = array.layout(diagram);
        let size = checksum.size;
        debug_assert!(size >= npy_header_len(descr, &shape) as u64);
        zip.start_entry(
            &format!("{}.npy", array.name()),
            checksum.crc.finalize(),
            size,
        )?;
        let mut body = BufWriter::with_capacity(1 << 16, &mut zip.out);
        array.write(diagram, &mut body)?;
        body.flush()?;
    }
    zip.finish()
}

/// A sink computing the CRC-32 and the length of what is written to it.
#[derive(Default)]
struct Checksum {
    crc: crc32fast::Hasher,
    size: u64,
}

impl Write for Checksum {
    fn write(&mut self, buffer: &[u8]) -> io::Result<usize> {
        self.crc.update(buffer);
        self.size += buffer.len() as u64;
        Ok(buffer.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// A writer that counts the bytes passed on (the offsets the zip directory records).
struct Counting<W: Write> {
    inner: W,
    count: u64,
}

impl<W: Write> Write for Counting<W> {
    fn write(&mut self, buffer: &[u8]) -> io::Result<usize> {
        let written = self.inner.write(buffer)?;
        self.count += written as u64;
        Ok(written)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// A zip entry already written, for the central directory.
struct Entry {
    name: String,
    crc: u32,
    size: u64,
    offset: u64,
}

/// A minimal zip writer: stored (uncompressed) entries with zip64 sizes, written in order.
struct ZipWriter<W: Write> {
    out: Counting<W>,
    entries: Vec<Entry>,
}

/// Version 4.5 of the zip format (zip64).
const VERSION: u16 = 45;
/// 1980-01-01, the earliest date a zip entry can carry (the archive content has no date).
const DOS_DATE: u16 = (1 << 5) | 1;
/// The 32-bit field value meaning "see the zip64 extra field".
const ZIP64: u32 = u32::MAX;

impl<W: Write> ZipWriter<W> {
    /// Write the local header of a stored entry of `size` bytes; its data must follow.
    fn start_entry(&mut self, name: &str, crc: u32, size: u64) -> io::Result<()> {
        let offset = self.out.count;
        let mut h = Vec::with_capacity(64);
        put32(&mut h, 0x0403_4b50);
        put16(&mut h, VERSION);
        put16(&mut h, 0); // flags
        put16(&mut h, 0); // stored
        put16(&mut h, 0); // time
        put16(&mut h, DOS_DATE);
        put32(&mut h, crc);
        put32(&mut h, ZIP64);
        put32(&mut h, ZIP64);
        put16(&mut h, name.len() as u16);
        put16(&mut h, 20);
        h.extend_from_slice(name.as_bytes());
        put16(&mut h, 0x0001); // zip64 extra field: sizes
        put16(&mut h, 16);
        put64(&mut h, size);
        put64(&mut h, size);
        self.out.write_all(&h)?;
        self.entries.push(Entry {
            name: name.to_string(),
            crc,
            size,
            offset,
        });
        Ok(())
    }

    /// Write the central directory and the end records (zip64 and classic).
    fn finish(mut self) -> io::Result<()> {
        let directory_start = self.out.count;
        let mut d = Vec::new();
        for e in &self.entries {
            put32(&mut d, 0x0201_4b50);
            put16(&mut d, VERSION);
            put16(&mut d, VERSION);
            put16(&mut d, 0);
            put16(&mut d, 0);
            put16(&mut d, 0);
            put16(&mut d, DOS_DATE);
            put32(&mut d, e.crc);
            put32(&mut d, ZIP64);
            put32(&mut d, ZIP64);
            put16(&mut d, e.name.len() as u16);
            put16(&mut d, 28);
            put16(&mut d, 0); // comment
            put16(&mut d, 0); // disk
            put16(&mut d, 0); // internal attributes
            put32(&mut d, 0); // external attributes
            put32(&mut d, ZIP64);
            d.extend_from_slice(e.name.as_bytes());
            put16(&mut d, 0x0001); // zip64 extra field: sizes and offset
            put16(&mut d, 24);
            put64(&mut d, e.size);
            put64(&mut d, e.size);
            put64(&mut d, e.offset);
        }
        let directory_size = d.len() as u64;
        let end64 = directory_start + directory_size;
        let count = self.entries.len() as u64;
        put32(&mut d, 0x0606_4b50); // zip64 end of central directory
        put64(&mut d, 44);
        put16(&mut d, VERSION);
        put16(&mut d, VERSION);
        put32(&mut d, 0);
        put32(&mut d, 0);
        put64(&mut d, count);
        put64(&mut d, count);
        put64(&mut d, directory_size);
        put64(&mut d, directory_start);
        put32(&mut d, 0x0706_4b50); // its locator
        put32(&mut d, 0);
        put64(&mut d, end64);
        put32(&mut d, 1);
        put32(&mut d, 0x0605_4b50); // end of central directory, pointing to the zip64 one
        put16(&mut d, 0);
        put16(&mut d, 0);
        put16(&mut d, u16::MAX);
        put16(&mut d, u16::MAX);
        put32(&mut d, ZIP64);
        put32(&mut d, ZIP64);
        put16(&mut d, 0);
        self.out.write_all(&d)?;
        self.out.flush()
    }
}

fn put16(b: &mut Vec<u8>, v: u16) {
    b.extend_from_slice(&v.to_le_bytes());
}

fn put32(b: &mut Vec<u8>, v: u32) {
    b.extend_from_slice(&v.to_le_bytes());
}

fn put64(b: &mut Vec<u8>, v: u64) {
    b.extend_from_slice(&v.to_le_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::{Cap, RadiusUnit};
    use crate::Method;

    fn u16_at(b: &[u8], at: usize) -> u16 {
        u16::from_le_bytes(b[at..at + 2].try_into().unwrap())
    }
    fn u32_at(b: &[u8], at: usize) -> u32 {
        u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }
    fn u64_at(b: &[u8], at: usize) -> u64 {
        u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
    }

    /// The entries of a zip archive written by [`write_diagram_npz`], read back through the
    /// end records and the central directory (an independent reading of the format), each
    /// checked against its local header and its CRC.
    fn entries(zip: &[u8]) -> Vec<(String, Vec<u8>)> {
        let end = zip.len() - 22;
        assert_eq!(u32_at(zip, end), 0x0605_4b50);
        let locator = end - 20;
        assert_eq!(u32_at(zip, locator), 0x0706_4b50);
        let end64 = u64_at(zip, locator + 8) as usize;
        assert_eq!(u32_at(zip, end64), 0x0606_4b50);
        let count = u64_at(zip, end64 + 32) as usize;
        let mut at = u64_at(zip, end64 + 48) as usize;
        let mut out = Vec::new();
        for _ in 0..count {
            assert_eq!(u32_at(zip, at), 0x0201_4b50);
            let crc = u32_at(zip, at + 16);
            let name_len = u16_at(zip, at + 28) as usize;
            let extra_len = u16_at(zip, at + 30) as usize;
            let name = String::from_utf8(zip[at + 46..at + 46 + name_len].to_vec()).unwrap();
            let extra = at + 46 + name_len;
            assert_eq!(u16_at(zip, extra), 1);
            let size = u64_at(zip, extra + 4) as usize;
            let offset = u64_at(zip, extra + 20) as usize;
            assert_eq!(u32_at(zip, offset), 0x0403_4b50);
            assert_eq!(u32_at(zip, offset + 14), crc);
            let local_name = u16_at(zip, offset + 26) as usize;
            let local_extra = u16_at(zip, offset + 28) as usize;
            let data = offset + 30 + local_name + local_extra;
            let bytes = zip[data..data + size].to_vec();
            assert_eq!(crc32fast::hash(&bytes), crc, "CRC of {name}");
            out.push((name, bytes));
            at = extra + extra_len;
        }
        out
    }

    /// The header dict and the data of a `.npy` file.
    fn npy(bytes: &[u8]) -> (String, &[u8]) {
        assert_eq!(&bytes[..6], b"\x93NUMPY");
        let length = u16_at(bytes, 8) as usize;
        let header = String::from_utf8(bytes[10..10 + length].to_vec()).unwrap();
        (header, &bytes[10 + length..])
    }

    #[test]
    fn archive_holds_every_array_of_the_diagram() {
        let deg = RadiusUnit::Degrees;
        let caps: Vec<Cap> = [
            (0.0, 90.0),
            (0.0, -30.0),
            (120.0, -30.0),
            (240.0, -30.0),
            (0.0, -30.0),
        ]
        .iter()
        .map(|&(lon, lat)| Cap::from_lon_lat(lon, lat, 30.0, deg).unwrap())
        .collect();
        let diagram = crate::diagram(&caps, Method::Hull).unwrap();
        let mut zip = Vec::new();
        write_diagram_npz(&diagram, &mut zip).unwrap();
        let entries = entries(&zip);
        let names: Vec<&str> = entries.iter().map(|(n, _)| n.as_str()).collect();
        let expected: Vec<String> = ARRAYS.iter().map(|a| format!("{}.npy", a.name())).collect();
        assert_eq!(names, expected);
        let get = |name: &str| npy(&entries.iter().find(|(n, _)| n == name).unwrap().1);
        let (header, data) = get("cell_offsets.npy");
        assert!(header.starts_with("{'descr': '<i8', 'fortran_order': False, 'shape': (6,), }"));
        let offsets: Vec<i64> = data
            .chunks(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(offsets, [0, 3, 6, 9, 12, 12]);
        let (header, data) = get("vertices.npy");
        assert!(header.contains("'shape': (4, 3)"));
        let first: Vec<f64> = data[..24]
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(first, diagram.vertices()[0]);
        let (header, data) = get("duplicates.npy");
        assert!(header.contains("'descr': '<u4'") && header.contains("(1, 2)"));
        assert_eq!(data, [4, 0, 0, 0, 1, 0, 0, 0]);
        let (_, data) = get("nonempty.npy");
        assert_eq!(data, [1, 1, 1, 1, 0]);
        let (_, data) = get("areas.npy");
        let total: f64 = data
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .sum();
        assert!((total - 4.0 * std::f64::consts::PI).abs() < 1e-12);
        let (header, data) = get("edge_cells.npy");
        assert!(header.contains("(6, 2)"));
        assert_eq!(data, get("delaunay.npy").1);
    }
}
