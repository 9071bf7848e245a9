//! The mesh export's files read back: asplat's own PLY and OBJ readers and
//! the `gltf` crate's validating loader find the vertices, normals,
//! colours and triangles that were written.
use asplat_core::tessellate::{tessellate, triangles_per_splat, vertices_per_splat, Trim};
use asplat_core::testing::fit_hole_free;
use asplat_core::{synth, PointCloud};
use asplat_io::mesh::write_mesh;
use asplat_io::{read_cloud, IoError};

fn coloured_mesh() -> PointCloud {
    let mut cloud = synth::blob(3000, 5);
    cloud.colors = Some(
        (0..cloud.len())
            .map(|i| [(i % 251) as u8, 90, (i % 7 * 30) as u8])
            .collect(),
    );
    let set = fit_hole_free(&cloud, 2);
    assert!(set.has_color);
    let mesh = tessellate(&set, 3, Trim::Whole);
    assert_eq!(mesh.positions.len(), set.len() * vertices_per_splat(3));
    assert_eq!(mesh.faces.len(), set.len() * triangles_per_splat(3));
    mesh
}

fn same_mesh(a: &PointCloud, b: &PointCloud, tol: f32) {
    assert_eq!(a.positions.len(), b.positions.len());
    assert_eq!(a.faces, b.faces);
    for (p, q) in a.positions.iter().zip(&b.positions) {
        assert!(p.distance(*q) <= tol, "{p} vs {q}");
    }
    let (na, nb) = (a.normals.as_ref().unwrap(), b.normals.as_ref().unwrap());
    for (p, q) in na.iter().zip(nb) {
        assert!(p.dot(*q) > 1.0 - 1e-5);
    }
    assert_eq!(a.colors, b.colors);
}

#[test]
fn ply_and_obj_read_back_with_asplats_readers() {
    let mesh = coloured_mesh();
    let dir = tempdir();
    for name in ["m.ply", "m.obj"] {
        let path = dir.join(name);
        write_mesh(&path, &mesh).unwrap();
        let (back, _) = read_cloud(&path).unwrap();
        // the PLY is binary f32: exact; the OBJ prints the shortest
        // decimal that reads back as the same f32: exact too
        same_mesh(&mesh, &back, 0.0);
    }
}

#[test]
fn glb_is_valid_gltf_with_the_counts_written() {
    let mesh = coloured_mesh();
    let dir = tempdir();
    let path = dir.join("m.glb");
    write_mesh(&path, &mesh).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let glb = gltf::Gltf::from_slice(&bytes).expect("a valid glTF binary");
    let blob = glb.blob.as_deref().expect("a BIN chunk");
    let prim = glb.meshes().next().unwrap().primitives().next().unwrap();
    assert_eq!(prim.mode(), gltf::mesh::Mode::Triangles);
    let r = prim.reader(|b| (b.index() == 0).then_some(blob));
    let pos: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
    let nrm: Vec<[f32; 3]> = r.read_normals().unwrap().collect();
    let col: Vec<[u8; 4]> = r.read_colors(0).unwrap().into_rgba_u8().collect();
    let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
    let back = PointCloud {
        positions: pos.iter().map(|p| glam::Vec3::from_array(*p)).collect(),
        normals: Some(nrm.iter().map(|p| glam::Vec3::from_array(*p)).collect()),
        colors: Some(col.iter().map(|c| [c[0], c[1], c[2]]).collect()),
        faces: idx.chunks(3).map(|t| [t[0], t[1], t[2]]).collect(),
        ..PointCloud::default()
    };
    same_mesh(&mesh, &back, 0.0);
    // the bounds glTF requires on POSITION are the vertices' box
    let acc = prim.get(&gltf::Semantic::Positions).unwrap();
    let (lo, hi) = asplat_core::cloud::bbox(&mesh.positions);
    assert_eq!(as_f32(acc.min().unwrap()), lo.to_array());
    assert_eq!(as_f32(acc.max().unwrap()), hi.to_array());
}

fn as_f32(v: gltf::json::Value) -> [f32; 3] {
    let a = v.as_array().unwrap();
    std::array::from_fn(|i| a[i].as_f64().unwrap() as f32)
}

#[test]
fn an_unknown_extension_is_refused_and_nothing_is_written() {
    let mesh = coloured_mesh();
    let dir = tempdir();
    let path = dir.join("m.stl");
    let e: IoError = write_mesh(&path, &mesh).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("m.stl") && msg.contains(".glb"), "{msg}");
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

fn tempdir() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "asplat-mesh-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
