//! What the pipeline saw on the way, for inspection and drawing: isolines,
//! centrelines, profiles and the working surface, in the input's frame.

use crate::centreline::Centreline;
use crate::features::FeatureFields;
use crate::isolines;
use crate::limbs::{joints, Limb};
use crate::skeleton::limb_joint_names;
use crate::TriMesh;

/// What the pipeline saw on the way, for inspection and drawing (input frame).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct DebugData {
    /// Isolines from the head: (level index, closed polyline points).
    pub head_isolines: Vec<(usize, Vec<[f32; 3]>)>,
    /// Limb isolines, per limb (`arm_l`, `arm_r`, `leg_l`, `leg_r`: the character's sides).
    pub limb_isolines: Vec<(String, Vec<Vec<[f32; 3]>>)>,
    /// Centreline points per limb and for the torso.
    pub centrelines: Vec<(String, Vec<[f32; 3]>)>,
    /// Per limb and the torso: level, centreline angle (degrees), circularity and
    /// perimeter at each section.
    pub profiles: Vec<(String, Vec<[f32; 4]>)>,
    /// Per limb: its tip and its root (centre of the head isoline where it leaves the torso).
    pub limb_ends: Vec<(String, [f32; 3], [f32; 3])>,
    /// Per limb: the section index (row of `profiles`) of its distal and
    /// proximal joint, when a section was chosen: e.g. `("arm_l", [("wrist_l", 14), ("elbow_l", 32)])`.
    pub joint_rows: Vec<(String, Vec<(String, usize)>)>,
    /// Per limb joint, wrist, elbow, ankle and knee of each side: the rule
    /// that placed it, as `docs/rules.md` names it (`AngleMinimum`, `Waist`,
    /// `Proportion`, ...; see [`crate::limbs::joints::Rule`]), e.g.
    /// `("knee_l", "Waist")`. How often each rule lands within 5 % of the
    /// rig's joint is in `docs/rules.md`.
    pub joint_rules: Vec<(String, String)>,
    pub body_length: f32,
    pub leg_separation: f32,
    /// Head-field levels at which each arm's region separates from the rest.
    pub arm_separation: [f32; 2],
    /// Whether the working surface was the input or the solid proxy, and its size.
    pub surface: String,
    /// The working surface itself (input frame), for colouring by distance.
    pub surface_positions: Vec<[f32; 3]>,
    pub surface_triangles: Vec<[u32; 3]>,
    /// Geodesic distance from the head top at each vertex of the working
    /// surface (infinite where a piece was not reached).
    pub from_head: Vec<f32>,
    /// Isoline spacing: level k lies at distance k × step from the head.
    pub step: f32,
}

/// One attempt of the search over working surfaces
/// ([`crate::pipeline::Extraction::attempts`]), written with the debug data.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct AttemptRecord {
    /// The surface, as `docs/working-surfaces.md` names it, with its settings.
    pub surface: String,
    /// How long building and rigging it took, in milliseconds.
    pub ms: f64,
    /// What came of it, in words.
    pub outcome: String,
}

impl DebugData {
    /// Every position moved from the frame of a mesh re-centred on `origin`
    /// into the input's frame. The debug data stays in single precision, as
    /// the viewer draws it: far from the origin it is rounded to the spacing
    /// of single precision there (the skeleton file is not).
    pub fn in_input_frame(mut self, origin: glam::DVec3) -> DebugData {
        if origin == glam::DVec3::ZERO {
            return self;
        }
        let mv = |p: &mut [f32; 3]| {
            let q = crate::input::in_input_frame(glam::Vec3::from_array(*p), origin);
            *p = [q[0] as f32, q[1] as f32, q[2] as f32];
        };
        self.head_isolines
            .iter_mut()
            .flat_map(|(_, line)| line.iter_mut())
            .chain(
                self.limb_isolines
                    .iter_mut()
                    .flat_map(|(_, loops)| loops.iter_mut().flatten()),
            )
            .chain(self.centrelines.iter_mut().flat_map(|(_, l)| l.iter_mut()))
            .chain(self.surface_positions.iter_mut())
            .for_each(mv);
        for (_, tip, root) in &mut self.limb_ends {
            mv(tip);
            mv(root);
        }
        self
    }
}

/// Everything the viewer draws of one rigged surface.
pub fn debug_data(
    surface: &TriMesh,
    fields: &FeatureFields,
    limbs: &[Limb],
    names: [&'static str; 4],
    torso: &Centreline,
    step: f32,
    surface_note: String,
) -> DebugData {
    let all = 0..surface.triangles.len();
    let mut head_isolines = Vec::new();
    let max = fields
        .from_head
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f32::max);
    let levels = (max / step) as usize;
    for k in 1..=levels {
        for line in isolines::extract(surface, &fields.from_head, k as f32 * step, all.clone()) {
            head_isolines.push((k, line.points.iter().map(|p| p.to_array()).collect()));
        }
    }
    let limb_isolines = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            let loops = l
                .centreline
                .sections
                .iter()
                .flat_map(|s| {
                    s.loops
                        .iter()
                        .map(|lp| lp.points.iter().map(|p| p.to_array()).collect())
                })
                .collect();
            (n.to_string(), loops)
        })
        .collect();
    let mut centrelines: Vec<(String, Vec<[f32; 3]>)> = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            (
                n.to_string(),
                l.centreline.points().iter().map(|p| p.to_array()).collect(),
            )
        })
        .collect();
    centrelines.push((
        "torso".into(),
        torso.points().iter().map(|p| p.to_array()).collect(),
    ));
    let profile = |line: &Centreline| {
        let angles = joints::angles_deg(line, 4);
        line.sections
            .iter()
            .zip(angles)
            .map(|(s, a)| [s.level, a, s.circularity, s.perimeter])
            .collect()
    };
    let mut profiles: Vec<(String, Vec<[f32; 4]>)> = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| (n.to_string(), profile(&l.centreline)))
        .collect();
    profiles.push(("torso".into(), profile(torso)));
    let limb_ends = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            (
                n.to_string(),
                surface.positions[l.tip as usize].to_array(),
                l.root.to_array(),
            )
        })
        .collect();
    let joint_rows = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            let [distal, proximal] = limb_joint_names(n);
            let rows = [(distal, l.distal.section), (proximal, l.proximal.section)]
                .into_iter()
                .filter_map(|(j, row)| row.map(|r| (j, r)))
                .collect();
            (n.to_string(), rows)
        })
        .collect();
    let joint_rules = limbs
        .iter()
        .zip(names)
        .flat_map(|(l, n)| {
            let [distal, proximal] = limb_joint_names(n);
            [(distal, l.distal.rule), (proximal, l.proximal.rule)]
                .map(|(j, rule)| (j, rule.name().to_string()))
        })
        .collect();
    DebugData {
        joint_rows,
        joint_rules,
        head_isolines,
        limb_isolines,
        centrelines,
        profiles,
        limb_ends,
        body_length: fields.body_length,
        leg_separation: fields.leg_separation,
        arm_separation: fields.arm_separation,
        surface: surface_note,
        surface_positions: surface.positions.iter().map(|p| p.to_array()).collect(),
        surface_triangles: surface.triangles.clone(),
        from_head: fields.from_head.clone(),
        step,
    }
}

#[cfg(test)]
mod tests {
    use crate::mannequin::{self, Pose, PoseName};
    use crate::{Input, Options};

    fn arrays(mesh: &crate::TriMesh) -> (Vec<f32>, Vec<u32>) {
        (
            mesh.positions.iter().flat_map(|p| p.to_array()).collect(),
            mesh.triangles.iter().flatten().copied().collect(),
        )
    }

    #[test]
    fn debug_data_holds_what_the_viewer_draws() {
        let m = mannequin::build(&Pose::named(PoseName::T), 0.03);
        let (positions, indices) = arrays(&m.mesh);
        let options = Options {
            keep_debug: true,
            ..Options::default()
        };
        let arrays = Input::Arrays {
            positions: &positions,
            indices: &indices,
        };
        let debug = crate::extract(arrays, &options).unwrap().debug.unwrap();
        assert!(debug.head_isolines.len() > 50);
        assert_eq!(debug.centrelines.len(), 5, "four limbs and the torso");
        assert!(debug
            .centrelines
            .iter()
            .all(|(_, points)| points.len() > 10));
        assert_eq!(debug.profiles.len(), 5);
    }
}
