//! Triangle mesh writers for the mesh export: binary PLY, Wavefront OBJ
//! and glTF 2.0 binary (`.glb`), each with per-vertex normals and, where
//! the mesh has them, colours. All are written atomically.
//!
//! The `.glb` writer is our own (about a hundred lines over `serde_json`)
//! rather than the `gltf` crate: that crate reads glTF, and writing through
//! its `gltf-json` types takes more code than the JSON itself for one
//! indexed triangle list. The tests read every file back with the `gltf`
//! crate's validating loader.
use crate::error::{IoError, Result};
use asplat_core::PointCloud;
use glam::Vec3;
use serde_json::json;
use std::io::Write;
use std::path::Path;

/// Mesh file formats, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// Binary little-endian PLY (`vertex` with `x y z nx ny nz [red green
    /// blue]`, `face` with `vertex_indices`).
    Ply,
    /// Wavefront OBJ (`v x y z [r g b]`, `vn`, `f a//a b//b c//c`).
    Obj,
    /// glTF 2.0 binary.
    Glb,
}

impl MeshFormat {
    /// The format a path's extension names, if any.
    pub fn of_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "ply" => Some(Self::Ply),
            "obj" => Some(Self::Obj),
            "glb" => Some(Self::Glb),
            _ => None,
        }
    }
}

/// Writes `mesh` (positions, normals, optional colours, faces) in the
/// format its extension names.
pub fn write_mesh(path: &Path, mesh: &PointCloud) -> Result<()> {
    let Some(format) = MeshFormat::of_path(path) else {
        return Err(IoError::format(
            path,
            "mesh export writes .ply, .obj or .glb; the extension names none of them",
        ));
    };
    let n = mesh.positions.len();
    if mesh.normals.as_ref().is_some_and(|v| v.len() != n)
        || mesh.colors.as_ref().is_some_and(|v| v.len() != n)
    {
        return Err(IoError::format(
            path,
            "normals or colours do not match the vertices",
        ));
    }
    if let Some(f) = mesh.faces.iter().flatten().find(|&&i| i as usize >= n) {
        return Err(IoError::format(
            path,
            format!("a face refers to vertex {f} of {n}"),
        ));
    }
    match format {
        MeshFormat::Ply => write_ply(path, mesh),
        MeshFormat::Obj => write_obj(path, mesh),
        MeshFormat::Glb => write_glb(path, mesh),
    }
}

fn write_ply(path: &Path, mesh: &PointCloud) -> Result<()> {
    let n = mesh.positions.len();
    let mut head = format!(
        "ply\nformat binary_little_endian 1.0\ncomment asplat mesh export\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
    );
    if mesh.normals.is_some() {
        head += "property float nx\nproperty float ny\nproperty float nz\n";
    }
    if mesh.colors.is_some() {
        head += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    }
    head += &format!(
        "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.faces.len()
    );
    crate::atomic::write_atomic(path, |w| {
        w.write_all(head.as_bytes())?;
        for i in 0..n {
            put_vec3(w, mesh.positions[i])?;
            if let Some(ns) = &mesh.normals {
                put_vec3(w, ns[i])?;
            }
            if let Some(cs) = &mesh.colors {
                w.write_all(&cs[i])?;
            }
        }
        for f in &mesh.faces {
            w.write_all(&[3])?;
            for i in f {
                w.write_all(&i.to_le_bytes())?;
            }
        }
        Ok(())
    })
}

fn put_vec3(w: &mut impl Write, v: Vec3) -> std::io::Result<()> {
    for x in v.to_array() {
        w.write_all(&x.to_le_bytes())?;
    }
    Ok(())
}

fn write_obj(path: &Path, mesh: &PointCloud) -> Result<()> {
    crate::atomic::write_atomic(path, |w| {
        writeln!(w, "# asplat mesh export")?;
        for (i, p) in mesh.positions.iter().enumerate() {
            write!(w, "v {} {} {}", p.x, p.y, p.z)?;
            if let Some(cs) = &mesh.colors {
                let c = cs[i].map(|x| x as f32 / 255.0);
                write!(w, " {} {} {}", c[0], c[1], c[2])?;
            }
            writeln!(w)?;
        }
        if let Some(ns) = &mesh.normals {
            for n in ns {
                writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
            }
        }
        let with_n = mesh.normals.is_some();
        for f in &mesh.faces {
            let [a, b, c] = f.map(|i| i + 1);
            if with_n {
                writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
            } else {
                writeln!(w, "f {a} {b} {c}")?;
            }
        }
        Ok(())
    })
}

// glTF 2.0 constants (glTF 2.0 specification, §5.1.3 and §5.11.4)
const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
/// The material's base colour where the mesh has no vertex colours: the
/// renderers' grey.
const GREY: f32 = 180.0 / 255.0;

/// glTF binary: one buffer holding positions (f32×3), normals (f32×3),
/// colours (normalised u8×4, where present) and u32 indices, one mesh of
/// one indexed triangle primitive, one node. The material is double-sided:
/// a patch soup seen from behind at a rim must not show holes.
fn write_glb(path: &Path, mesh: &PointCloud) -> Result<()> {
    let n = mesh.positions.len();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut attributes = serde_json::Map::new();
    let mut add_view = |bin: &mut Vec<u8>, bytes: &[u8], target: u32| {
        let offset = bin.len();
        bin.extend_from_slice(bytes);
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        views.push(
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}),
        );
        views.len() - 1
    };
    let (lo, hi) = asplat_core::cloud::bbox(&mesh.positions);
    let v = add_view(&mut bin, &vec3_bytes(&mesh.positions), ARRAY_BUFFER);
    accessors.push(
        json!({"bufferView": v, "componentType": FLOAT, "count": n, "type": "VEC3",
        "min": lo.to_array(), "max": hi.to_array()}),
    );
    attributes.insert("POSITION".into(), json!(accessors.len() - 1));
    if let Some(ns) = &mesh.normals {
        let v = add_view(&mut bin, &vec3_bytes(ns), ARRAY_BUFFER);
        accessors
            .push(json!({"bufferView": v, "componentType": FLOAT, "count": n, "type": "VEC3"}));
        attributes.insert("NORMAL".into(), json!(accessors.len() - 1));
    }
    if let Some(cs) = &mesh.colors {
        let bytes: Vec<u8> = cs.iter().flat_map(|c| [c[0], c[1], c[2], 255]).collect();
        let v = add_view(&mut bin, &bytes, ARRAY_BUFFER);
        accessors.push(
            json!({"bufferView": v, "componentType": UNSIGNED_BYTE, "normalized": true,
            "count": n, "type": "VEC4"}),
        );
        attributes.insert("COLOR_0".into(), json!(accessors.len() - 1));
    }
    let idx: Vec<u8> = mesh
        .faces
        .iter()
        .flatten()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let v = add_view(&mut bin, &idx, ELEMENT_ARRAY_BUFFER);
    accessors.push(json!({"bufferView": v, "componentType": UNSIGNED_INT,
        "count": mesh.faces.len() * 3, "type": "SCALAR"}));
    let base = if mesh.colors.is_some() { 1.0 } else { GREY };
    let doc = json!({
        "asset": {"version": "2.0", "generator": concat!("asplat ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": accessors.len() - 1,
            "material": 0, "mode": 4}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [base, base, base, 1.0],
            "metallicFactor": 0.0, "roughnessFactor": 1.0}, "doubleSided": true}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    let mut js = serde_json::to_vec(&doc).map_err(|e| IoError::format(path, e.to_string()))?;
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let Ok(total32) = u32::try_from(total) else {
        return Err(IoError::format(
            path,
            format!("a .glb holds at most 4 GiB; this mesh needs {total} bytes (use .ply)"),
        ));
    };
    crate::atomic::write_atomic(path, |w| {
        for x in [GLB_MAGIC, 2, total32, js.len() as u32, CHUNK_JSON] {
            w.write_all(&x.to_le_bytes())?;
        }
        w.write_all(&js)?;
        for x in [bin.len() as u32, CHUNK_BIN] {
            w.write_all(&x.to_le_bytes())?;
        }
        w.write_all(&bin)
    })
}

fn vec3_bytes(v: &[Vec3]) -> Vec<u8> {
    v.iter()
        .flat_map(|p| p.to_array())
        .flat_map(f32::to_le_bytes)
        .collect()
}
