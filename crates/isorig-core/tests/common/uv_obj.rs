//! An OBJ writer with texture coordinates, shared by the core's GLB tests and
//! the CLI's (`tests/cli.rs` includes this file by path).

use glam::Vec3;
use isorig_core::TriMesh;

/// The mesh with cylindrical texture coordinates around the vertical axis,
/// per corner, so that triangles across the seam at the back carry u > 1 on
/// some corners: the vertices there are split in the GLB.
pub fn obj_text_with_uvs(mesh: &TriMesh, height: f32) -> String {
    let mut s = String::new();
    for p in &mesh.positions {
        s += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    let u_of = |p: Vec3| p.x.atan2(p.z) / std::f32::consts::TAU + 0.5;
    let mut vt = 0;
    let mut faces = String::new();
    for t in &mesh.triangles {
        let u = t.map(|v| u_of(mesh.positions[v as usize]));
        let wrap = u.iter().cloned().fold(f32::MIN, f32::max)
            - u.iter().cloned().fold(f32::MAX, f32::min)
            > 0.5;
        faces += "f";
        for k in 0..3 {
            let p = mesh.positions[t[k] as usize];
            let uu = if wrap && u[k] < 0.5 { u[k] + 1.0 } else { u[k] };
            s += &format!("vt {} {}\n", uu, p.y / height);
            vt += 1;
            faces += &format!(" {}/{}", t[k] + 1, vt);
        }
        faces += "\n";
    }
    s + &faces
}
