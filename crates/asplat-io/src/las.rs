//! ASPRS LAS 1.0–1.4 and LAZ (the `las` crate, with its `laz` feature).
//!
//! Coordinates are scaled integers; they are read in f64, re-centred on the
//! header's bounding-box centre (rounded to a whole unit, recorded in the
//! cloud's `offset`) and only then rounded to f32, so georeferenced
//! coordinates of millions of units keep their millimetres. Colour (8- or
//! 16-bit: 16-bit when any channel exceeds 255), intensity and
//! classification are kept. Aerial LiDAR sees surfaces from above: the
//! cloud's `up` is +z, which the orientation uses.
//!
//! Points are read in chunks, so memory is the cloud itself.
use crate::error::{IoError, Result};
use asplat_core::PointCloud;
use glam::{DVec3, Vec3};
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// Points read per chunk, at most.
const CHUNK: u64 = 1 << 16;
/// Bytes read per chunk, at most (records carry up to 64 KiB of extra
/// bytes; the `las` crate sizes its buffer as points × record length).
const CHUNK_BYTES: u64 = 1 << 24;

/// Checks what the `las` and `laz` crates would size allocations by,
/// before they read it (every fault here was found by the `las` fuzz
/// target):
/// * a LAS 1.4 extended VLR longer than the file (the `las` crate fills a
///   buffer of that length with zeros first);
/// * more chunks declared than the file has bytes: the crate sizes its
///   table from that count alone, so a corrupt one would exhaust memory (a
///   chunk holds at least one point, stored in at least one byte);
/// * variable-size chunks holding fewer points in all than the header
///   declares: the crate indexes past its table and panics.
///
/// The table sits where the 8 bytes at the start of the point data say,
/// or, when the writer could not go back, where the file's last 8 bytes
/// say. Anything else wrong is left for the `las` crate to report.
fn check_sizes<R: Read + Seek>(r: &mut R, path: &Path) -> Result<()> {
    let fault = size_fault(r).map_err(|e| IoError::os(path, e))?;
    r.seek(SeekFrom::Start(0))
        .map_err(|e| IoError::os(path, e))?;
    match fault {
        Some(m) => Err(IoError::format(path, format!("bad LAS/LAZ file: {m}"))),
        None => Ok(()),
    }
}

fn size_fault<R: Read + Seek>(r: &mut R) -> std::io::Result<Option<String>> {
    let le = |b: &[u8]| b.iter().rev().fold(0u64, |a, &x| (a << 8) | x as u64);
    let len = r.seek(SeekFrom::End(0))?;
    let mut head = vec![0u8; 375.min(len as usize)];
    r.seek(SeekFrom::Start(0))?;
    r.read_exact(&mut head)?;
    if head.len() < 227 || &head[..4] != b"LASF" {
        return Ok(None); // short or not LAS: the las crate says so
    }
    // LAS 1.4: the first extended VLR, whose length (u64) the las crate
    // allocates before reading it
    if head[25] >= 4 && head.len() >= 247 && le(&head[243..247]) > 0 {
        let start = le(&head[235..243]);
        if start.checked_add(60).is_none_or(|e| e > len) {
            return Ok(Some(format!(
                "its extended VLRs start at byte {start}, past the end ({len} bytes)"
            )));
        }
        let mut b = [0u8; 8];
        r.seek(SeekFrom::Start(start + 20))?;
        r.read_exact(&mut b)?;
        let size = u64::from_le_bytes(b);
        if size > len - start - 60 {
            return Ok(Some(format!(
                "its extended VLR of {size} bytes runs past the end ({len} bytes)"
            )));
        }
    }
    if head[104] & 0xC0 == 0 {
        return Ok(None); // not compressed
    }
    let header_size = le(&head[94..96]);
    let data = le(&head[96..100]);
    let points = if head[25] >= 4 && head.len() >= 255 {
        le(&head[247..255])
    } else {
        le(&head[107..111])
    };
    // the laszip VLR, among the VLRs after the header
    let mut vlr = None;
    let mut at = header_size;
    for _ in 0..le(&head[100..104]).min(1 << 16) {
        let mut h = [0u8; 54];
        if at + 54 > len {
            break;
        }
        r.seek(SeekFrom::Start(at))?;
        r.read_exact(&mut h)?;
        let size = le(&h[20..22]);
        if h[2..16].starts_with(b"laszip encoded")
            && le(&h[18..20]) == 22204
            && at + 54 + size <= len
        {
            let mut d = vec![0u8; size as usize];
            r.read_exact(&mut d)?;
            vlr = laz::LazVlr::read_from(&d[..]).ok();
            // the decompressor sizes its buffers by the items' sizes: a
            // corrupt item size (64 KiB for a 6-byte colour, found by the
            // fuzzer) would ask for gigabytes
            let record = le(&head[105..107]);
            if let Some(v) = vlr.as_ref().filter(|v| v.items_size() != record) {
                return Ok(Some(format!(
                    "its laszip items take {} bytes per point, the header's records {record}",
                    v.items_size()
                )));
            }
        }
        at += 54 + size;
    }
    let mut b8 = [0u8; 8];
    let mut table_at = |r: &mut R, from: SeekFrom| -> std::io::Result<u64> {
        r.seek(from)?;
        r.read_exact(&mut b8)?;
        Ok(i64::from_le_bytes(b8).max(0) as u64)
    };
    if data + 8 > len {
        return Ok(None);
    }
    let mut table = table_at(r, SeekFrom::Start(data))?;
    if table <= data {
        table = table_at(r, SeekFrom::End(-8))?;
    }
    if table <= data || table + 8 > len {
        return Ok(None); // no table: the laz crate says so
    }
    let mut b4 = [0u8; 8];
    r.seek(SeekFrom::Start(table))?;
    r.read_exact(&mut b4)?;
    let chunks = le(&b4[4..8]);
    if chunks > len {
        return Ok(Some(format!(
            "its chunk table declares {chunks} chunks in {len} bytes"
        )));
    }
    if let Some(vlr) = vlr.filter(|v| v.uses_variable_size_chunks()) {
        r.seek(SeekFrom::Start(data))?;
        if let Ok(t) = laz::laszip::ChunkTable::read_from(&mut *r, &vlr) {
            let held: u64 = t.as_ref().iter().map(|e| e.point_count).sum();
            if held < points {
                return Ok(Some(format!(
                    "its chunks hold {held} points, the header declares {points}"
                )));
            }
        }
    }
    Ok(None)
}

/// Reads a LAS or LAZ file.
pub fn read_las(path: &Path) -> Result<PointCloud> {
    let f = std::fs::File::open(path).map_err(|e| IoError::os(path, e))?;
    read_las_from(std::io::BufReader::new(f), path)
}

/// Reads LAS or LAZ from any seekable source; `path` names it in errors.
pub fn read_las_from<R: Read + Seek + Send + Sync + 'static>(
    source: R,
    path: &Path,
) -> Result<PointCloud> {
    // Decoding (the chunk table's check included) runs on its own thread, for two faults of the `laz` crate on
    // corrupt streams (both found by the `las` fuzz target):
    // * its GPS-time decoder recurses once per "switch sequence" symbol,
    //   which a corrupt stream can ask for over and over (an 8 KiB input
    //   overflowed an 8 MiB stack): the thread has a 512 MiB stack,
    //   reserved, and only touched as deep as the recursion goes;
    // * its arithmetic decoder can index past a model's table and panic:
    //   the panic ends the thread, not the program, and is reported as the
    //   file's error ([`quiet_decoder_panics`] keeps it off stderr).
    let owned = path.to_path_buf();
    std::thread::Builder::new()
        .name(DECODE_THREAD.into())
        .stack_size(DECODE_STACK)
        .spawn(move || decode_las(source, &owned))
        .map_err(|e| IoError::os(path, e))?
        .join()
        .unwrap_or_else(|panic| {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(IoError::format(
                path,
                format!("bad LAS/LAZ file: the decoder failed ({why})"),
            ))
        })
}

/// The name of the thread that decodes LAS/LAZ (see [`read_las_from`]).
pub const DECODE_THREAD: &str = "las-decode";

/// Installs a panic hook that stays silent for a panic on the decoding
/// thread (the reader reports it as the file's error, in one line) and
/// defers to the previous hook otherwise. For programs; the library never
/// installs it itself.
pub fn quiet_decoder_panics() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() != Some(DECODE_THREAD) {
            previous(info);
        }
    }));
}

/// The decoding thread's stack (see [`read_las_from`]).
const DECODE_STACK: usize = 512 << 20;

fn decode_las<R: Read + Seek + Send + Sync + 'static>(
    source: R,
    path: &Path,
) -> Result<PointCloud> {
    // a read error (a file cut short) as every reader reports it, from
    // the LAS reader or the LAZ decoder
    let bad = |e: las::Error| match e {
        las::Error::Io(e) | las::Error::LasZipError(laz::LasZipError::IoError(e)) => {
            IoError::os(path, e)
        }
        e => IoError::format(path, format!("bad LAS/LAZ file: {e}")),
    };
    let mut source = source;
    check_sizes(&mut source, path)?;
    let file_len = source
        .seek(SeekFrom::End(0))
        .and_then(|n| source.seek(SeekFrom::Start(0)).map(|_| n))
        .map_err(|e| IoError::os(path, e))?;
    let mut reader = las::Reader::new(source).map_err(bad)?;
    let header = reader.header().clone();
    let declared = header.number_of_points();
    let b = header.bounds();
    let centre = DVec3::new(
        (0.5 * (b.min.x + b.max.x)).round(),
        (0.5 * (b.min.y + b.max.y)).round(),
        (0.5 * (b.min.z + b.max.z)).round(),
    );
    let offset = if centre.is_finite() {
        centre
    } else {
        DVec3::ZERO
    };
    let has_color = header.point_format().has_color;
    // a hint only (the vectors grow past it): never more points than the
    // file has bytes, so a corrupt count in a small file costs nothing
    let cap = (declared.min(file_len) as usize).min(crate::points::MAX_PREALLOC);
    let mut positions = Vec::with_capacity(cap);
    let mut rgb16: Vec<[u16; 3]> = Vec::with_capacity(if has_color { cap } else { 0 });
    let mut intensity = Vec::with_capacity(cap);
    let mut class = Vec::with_capacity(cap);
    let record = header.point_format().len().max(1) as u64;
    let chunk = CHUNK.min(CHUNK_BYTES / record).max(1);
    let mut data = las::PointDataBuilder::new().for_header(&header).build();
    loop {
        let got = reader.fill_points(chunk, &mut data).map_err(bad)?;
        if got == 0 {
            break;
        }
        for ((x, y), z) in data.x().zip(data.y()).zip(data.z()) {
            positions.push((DVec3::new(x, y, z) - offset).as_vec3());
        }
        intensity.extend(data.intensity());
        class.extend(data.classification());
        if let Some(c) = data.rgb() {
            rgb16.extend(c.map(|(r, g, b)| [r, g, b]));
        }
    }
    if (positions.len() as u64) < declared {
        return Err(IoError::format(
            path,
            format!(
                "file is truncated: the header declares {declared} points, {} were read",
                positions.len()
            ),
        ));
    }
    if positions.is_empty() {
        return Err(IoError::format(path, "file holds no points"));
    }
    let colors = (has_color && rgb16.len() == positions.len()).then(|| {
        // 16-bit channels when any value needs them, else 8-bit stored wide
        let wide = rgb16.iter().any(|c| c.iter().any(|&v| v > 255));
        rgb16
            .iter()
            .map(|c| c.map(|v| if wide { (v >> 8) as u8 } else { v as u8 }))
            .collect()
    });
    Ok(PointCloud {
        positions,
        colors,
        offset,
        intensity: Some(intensity),
        classification: Some(class),
        up: Some(Vec3::Z),
        ..PointCloud::default()
    })
}
