//! The principal axes of a surface, the frame later stages work in.

use super::TriMesh;
use glam::{DMat3, DVec3, Mat3};

impl TriMesh {
    /// Principal axes of the surface (area-weighted covariance of the triangles),
    /// as the columns of a rotation, largest spread first. The frame turns with the
    /// mesh, so work done in it does not depend on how the input was oriented.
    pub fn principal_frame(&self) -> Mat3 {
        let mut total = 0.0f64;
        let mut mean = DVec3::ZERO;
        for t in &self.triangles {
            let a = self.triangle_area(*t) as f64;
            let c = t
                .iter()
                .map(|&v| self.positions[v as usize].as_dvec3())
                .sum::<DVec3>()
                / 3.0;
            mean += c * a;
            total += a;
        }
        if total <= 0.0 {
            return Mat3::IDENTITY;
        }
        mean /= total;
        // Exact second moment of each triangle: A/12 (Σ dᵢdᵢᵀ + (Σ dᵢ)(Σ dᵢ)ᵀ).
        let outer = |d: DVec3| DMat3::from_cols(d * d.x, d * d.y, d * d.z);
        let mut cov = DMat3::ZERO;
        for t in &self.triangles {
            let a = self.triangle_area(*t) as f64;
            let d = t.map(|v| self.positions[v as usize].as_dvec3() - mean);
            let sum = d[0] + d[1] + d[2];
            cov += (outer(d[0]) + outer(d[1]) + outer(d[2]) + outer(sum)) * (a / 12.0);
        }
        let axes = symmetric_eigenvectors(cov / total);
        let x = axes.x_axis.normalize_or(DVec3::X);
        let y = (axes.y_axis - x * axes.y_axis.dot(x)).normalize_or(x.any_orthonormal_vector());
        // An eigenvector's sign is arbitrary: point each axis towards the
        // heavier tail of the surface along it (positive third moment), so the
        // frame turns with the mesh instead of depending on its coordinates.
        let skew = |axis: DVec3| {
            let mut m3 = 0.0;
            for t in &self.triangles {
                let a = self.triangle_area(*t) as f64;
                let c = t
                    .iter()
                    .map(|&v| self.positions[v as usize].as_dvec3())
                    .sum::<DVec3>()
                    / 3.0;
                m3 += a * (c - mean).dot(axis).powi(3);
            }
            m3
        };
        let x = if skew(x) < 0.0 { -x } else { x };
        let y = if skew(y) < 0.0 { -y } else { y };
        Mat3::from_cols(x.as_vec3(), y.as_vec3(), x.cross(y).as_vec3())
    }
}

/// Eigenvectors of a symmetric positive semi-definite 3×3 matrix, as columns
/// sorted by decreasing eigenvalue: power iteration, then again on the matrix
/// with the first direction removed; the third is their cross product.
pub(crate) fn symmetric_eigenvectors(m: DMat3) -> DMat3 {
    let dominant = |m: DMat3, avoid: Option<DVec3>| {
        // Start from the column of largest norm, which is rarely orthogonal
        // to the answer (a zero matrix gives X).
        let mut v = [m.x_axis, m.y_axis, m.z_axis]
            .into_iter()
            .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
            .unwrap_or(DVec3::X);
        for _ in 0..500 {
            if let Some(a) = avoid {
                v -= a * v.dot(a);
            }
            let next = m * v;
            if next.length_squared() < 1e-300 {
                break;
            }
            v = next.normalize();
        }
        v.normalize_or(DVec3::X)
    };
    let first = dominant(m, None);
    let lambda = first.dot(m * first);
    let rest = m - DMat3::from_cols(first * first.x, first * first.y, first * first.z) * lambda;
    let mut second = dominant(rest, Some(first));
    second = (second - first * second.dot(first)).normalize_or(first.any_orthonormal_vector());
    DMat3::from_cols(first, second, first.cross(second))
}

#[cfg(test)]
mod tests {
    use crate::input::{load_obj, LoadLimits};
    use glam::Vec3;

    #[test]
    fn principal_frame_follows_a_long_box() {
        // A box long along (1, 1, 0): its first principal axis is that diagonal.
        let mut obj = String::new();
        let axis = Vec3::new(1.0, 1.0, 0.0).normalize();
        let side = Vec3::new(-1.0, 1.0, 0.0).normalize();
        for i in 0..8 {
            let p = axis * if i & 1 == 0 { -2.0 } else { 2.0 }
                + side * if i & 2 == 0 { -0.5 } else { 0.5 }
                + Vec3::Z * if i & 4 == 0 { -0.2 } else { 0.2 };
            obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
        }
        obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
        let mesh = load_obj(obj.as_bytes(), LoadLimits::default())
            .unwrap()
            .mesh;
        let frame = mesh.principal_frame();
        assert!(frame.x_axis.dot(axis).abs() > 0.999, "{:?}", frame);
        assert!(frame.y_axis.dot(side).abs() > 0.999, "{:?}", frame);
        assert!((frame.determinant() - 1.0).abs() < 1e-4);
    }
}
