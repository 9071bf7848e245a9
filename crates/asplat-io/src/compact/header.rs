//! The header fields every layout of the compact file shares, written and
//! read bounds-checked.
use asplat_core::SplatSet;
use glam::Vec3;

/// Little-endian f32s onto the header.
pub(super) fn put_f32s(out: &mut Vec<u8>, v: &[f32]) {
    for x in v {
        out.extend(x.to_le_bytes());
    }
}

/// The header's source box (a flag and six floats) and sensors (a count
/// and three floats each, at most 65,535).
pub(super) fn put_frame_and_sensors(out: &mut Vec<u8>, set: &SplatSet) {
    match set.source_bbox {
        Some((a, b)) => {
            out.push(1);
            put_f32s(out, &[a.x, a.y, a.z, b.x, b.y, b.z]);
        }
        None => {
            out.push(0);
            put_f32s(out, &[0.0; 6]);
        }
    }
    let sensors = &set.sensors[..set.sensors.len().min(u16::MAX as usize)];
    out.extend((sensors.len() as u16).to_le_bytes());
    for p in sensors {
        put_f32s(out, &[p.x, p.y, p.z]);
    }
}

/// Reads fields of the header in order, bounds-checked.
pub(super) struct Fields<'a> {
    pub(super) b: &'a [u8],
    pub(super) at: usize,
}

impl<'a> Fields<'a> {
    pub(super) fn take(&mut self, n: usize) -> std::result::Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.b.len());
        let end = end.ok_or("file is truncated (ends inside its header or body)")?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    pub(super) fn u8(&mut self) -> std::result::Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    pub(super) fn u16(&mut self) -> std::result::Result<u16, String> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().unwrap()))
    }
    pub(super) fn u32(&mut self) -> std::result::Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub(super) fn f32(&mut self) -> std::result::Result<f32, String> {
        let x = f32::from_le_bytes(self.take(4)?.try_into().unwrap());
        if x.is_finite() {
            Ok(x)
        } else {
            Err("a header number is not finite".into())
        }
    }
    pub(super) fn vec3(&mut self) -> std::result::Result<Vec3, String> {
        Ok(Vec3::new(self.f32()?, self.f32()?, self.f32()?))
    }
}

/// A source box and the sensor positions.
pub(super) type FrameAndSensors = (Option<(Vec3, Vec3)>, Vec<Vec3>);

/// The source box and sensors that [`put_frame_and_sensors`] wrote.
pub(super) fn read_frame_and_sensors(
    c: &mut Fields,
) -> std::result::Result<FrameAndSensors, String> {
    let has_box = c.u8()?;
    let (a, b) = (c.vec3()?, c.vec3()?);
    let source_bbox = (has_box == 1 && a.cmple(b).all()).then_some((a, b));
    let ns = c.u16()? as usize;
    let sensors = (0..ns)
        .map(|_| c.vec3())
        .collect::<std::result::Result<Vec<_>, _>>()?;
    Ok((source_bbox, sensors))
}
