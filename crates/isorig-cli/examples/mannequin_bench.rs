//! Write a bench folder of procedural mannequins, for `isorig eval`: the
//! project's own check, independent of `../shared/bench`, on poses and
//! surfaces the bench does not have (legs pressed together, hands resting on
//! the thighs or the hips, hands joined, the body in pieces).
//!
//! `cargo run --release -p isorig-cli --example mannequin_bench -- OUT_DIR`
//! writes `OUT_DIR/<resolution>_<whole|pieces>/<pose>.obj` with a `.json`
//! beside each in the bench's format (`../shared/bench/PROTOCOL.md`), then
//! `isorig eval OUT_DIR` scores them.
//!
//! `... -- OUT_DIR --random N` writes instead N random poses a body can take
//! (shoulders anywhere within 110° of the T-pose, elbows and knees bent one
//! way only, hips within human ranges, the spine a little), the same N for
//! the same N on every machine, at the coarse resolution, whole and in
//! pieces: `OUT_DIR/random_<whole|pieces>/random_<k>.obj`.
//!
//! `... -- OUT_DIR --varied N` writes instead N figures of other proportions
//! (`mannequin::Figure::from_seed(k)` for k in 0..N: chibi to long-legged,
//! thin to heavy, stub to long hands and feet, some with a skirt or a coat,
//! long hair or twin tails, a tail, the body in pieces), each in one named
//! pose, the poses taken in turn (standing, sitting, kneeling, crouching,
//! lying), as `OUT_DIR/varied/v<k>_<traits>_<pose>.obj`; the `.json` beside
//! each also holds the figure's traits, pose kind and proportions.

use glam::{Quat, Vec3};
use isorig_core::mannequin::{self, Figure, Mannequin, Pose, PoseName};
use isorig_core::skeleton::{joint_index, JOINT_NAMES};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = || {
        eprintln!("usage: mannequin_bench OUT_DIR [--random N | --varied N]");
        std::process::exit(2);
    };
    let (out, mode) = match args.as_slice() {
        [out] => (out, None),
        [out, flag, n] if flag == "--random" || flag == "--varied" => match n.parse::<usize>() {
            Ok(n) => (out, Some((flag.as_str(), n))),
            Err(_) => usage(),
        },
        _ => usage(),
    };
    let written = match mode {
        None => write_bench(
            Path::new(out),
            &poses(),
            &[(0.02, "coarse"), (0.012, "fine")],
        ),
        Some(("--random", n)) => write_bench(Path::new(out), &random_poses(n), &[(0.02, "random")]),
        Some((_, n)) => write_varied(Path::new(out), n),
    };
    if let Err(e) = written {
        eprintln!("mannequin_bench: {e}");
        std::process::exit(1);
    }
}

fn write_bench(out: &Path, poses: &[(String, Pose)], cells: &[(f32, &str)]) -> Result<(), String> {
    for &(cell, cell_name) in cells {
        for pieces in [false, true] {
            let model = format!("{cell_name}_{}", if pieces { "pieces" } else { "whole" });
            let dir = out.join(&model);
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            for (name, pose) in poses {
                let m = if pieces {
                    mannequin::build_in_pieces(pose, cell)
                } else {
                    mannequin::build(pose, cell)
                };
                write_pose(&dir, name, &model, &m)?;
            }
            eprintln!("{model}: {} poses", poses.len());
        }
    }
    Ok(())
}

/// The marching cell of the varied figures:
/// the coarse cell of the bench (about 20k vertices on the adult figure, up
/// to 80k on a heavy chibi in a coat).
const VARIED_CELL: f32 = 0.02;

/// `n` varied figures, figure k in pose k of `PoseName::EVERY` (in turn), or
/// the next one it can take without a limb through its body.
fn write_varied(out: &Path, n: usize) -> Result<(), String> {
    let dir = out.join("varied");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let every = PoseName::EVERY;
    for k in 0..n {
        let figure = Figure::from_seed(k as u64);
        let Some((name, pose)) = (0..every.len())
            .map(|i| every[(k + i) % every.len()])
            .find_map(|p| figure.pose(p).map(|pose| (p, pose)))
        else {
            eprintln!("varied figure {k}: no pose clears its body; skipped");
            continue;
        };
        let traits = figure.traits();
        let label = format!("v{k:03}_{}_{}", traits.join("_"), name.name());
        let m = figure.build(&pose, VARIED_CELL);
        let p = &figure.shape;
        let extra = serde_json::json!({
            "traits": traits,
            "pose_name": name.name(),
            "pose_kind": name.kind(),
            "proportions": {
                "head": p.head, "legs": p.legs, "arms": p.arms, "girth": p.girth,
                "hands": p.hands, "feet": p.feet, "neck": p.neck,
            },
        });
        write_pose_with(&dir, &label, "varied", &m, Some(extra))?;
    }
    eprintln!("varied: {n} figures");
    Ok(())
}

/// The seven named poses, and the contact cases.
fn poses() -> Vec<(String, Pose)> {
    let mut poses: Vec<(String, Pose)> = PoseName::ALL
        .iter()
        .map(|p| (p.name().to_string(), Pose::named(*p)))
        .collect();
    poses.push(("rest".into(), Pose::rest()));
    for deg in [4.0f32, 6.0] {
        poses.push((
            format!("legs_pressed_{deg}"),
            Pose::legs_pressed_together(deg),
        ));
    }
    // Arms lowered from the A pose towards (at 38°, onto; at 46°, into) the thighs.
    for extra_deg in [20.0f32, 30.0, 38.0, 46.0] {
        poses.push((
            format!("arms_down_{extra_deg}"),
            Pose::arms_lowered(extra_deg),
        ));
    }
    // Hands on the hips: each arm closes a loop through the body.
    poses.push(("hands_on_hips".into(), Pose::hands_on_hips(true)));
    poses.push(("hand_on_hip".into(), Pose::hands_on_hips(false)));
    // Hands joined in front and behind the back: the arms and chest close a loop.
    poses.push(("hands_joined_front".into(), Pose::hands_joined(true)));
    poses.push(("hands_joined_back".into(), Pose::hands_joined(false)));
    // The whole body turned: nothing may assume which way is up.
    for (name, turn) in [
        ("stride_on_side", Quat::from_rotation_z(90f32.to_radians())),
        (
            "bent_turned",
            Quat::from_euler(glam::EulerRot::XYZ, 0.7, 2.1, -0.4),
        ),
    ] {
        let base = if name.starts_with("stride") {
            PoseName::Stride
        } else {
            PoseName::Bent
        };
        let mut pose = Pose::named(base);
        // Turning the pelvis turns the whole body.
        if let Some(pelvis) = joint_index("pelvis") {
            pose.local[pelvis] = turn * pose.local[pelvis];
        }
        poses.push((name.into(), pose));
    }
    poses
}

/// `n` random poses a body can take, the same on every run (see the module
/// comment). Angles are in the mannequin's frame: +x its left, +y up, +z
/// forward; a knee bends its shank back about +x, an elbow its forearm
/// forward about the vertical.
fn random_poses(n: usize) -> Vec<(String, Pose)> {
    let mut rng = Xorshift(0x9e37_79b9_7f4a_7c15);
    let mut poses = Vec::new();
    for k in 0..n {
        let mut pose = Pose::rest();
        let mut set = |name: &str, q: Quat| {
            if let Some(i) = joint_index(name) {
                pose.local[i] = q;
            }
        };
        for (side, out) in [("l", 1.0f32), ("r", -1.0)] {
            let shoulder = Quat::from_axis_angle(rng.axis(), rng.angle(0.0, 110.0));
            set(&format!("shoulder_{side}"), shoulder);
            let elbow = Quat::from_rotation_y(-out * rng.angle(0.0, 140.0));
            set(&format!("elbow_{side}"), elbow);
            let hip = Quat::from_rotation_z(out * rng.angle(0.0, 40.0))
                * Quat::from_rotation_x(-rng.angle(-20.0, 100.0))
                * Quat::from_rotation_y(rng.angle(-20.0, 20.0));
            set(&format!("hip_{side}"), hip);
            set(
                &format!("knee_{side}"),
                Quat::from_rotation_x(rng.angle(0.0, 120.0)),
            );
        }
        set(
            "spine",
            Quat::from_axis_angle(rng.axis(), rng.angle(0.0, 25.0)),
        );
        poses.push((format!("random_{k:03}"), pose));
    }
    poses
}

/// xorshift64: small, and the same everywhere.
struct Xorshift(u64);

impl Xorshift {
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform between `lo` and `hi` degrees, in radians.
    fn angle(&mut self, lo: f32, hi: f32) -> f32 {
        (lo + (hi - lo) * self.unit()).to_radians()
    }

    /// A direction, from a point uniform in the cube [-1, 1]^3.
    fn axis(&mut self) -> Vec3 {
        let mut c = || 2.0 * self.unit() - 1.0;
        Vec3::new(c(), c(), c()).normalize_or(Vec3::X)
    }
}

fn write_pose(dir: &Path, name: &str, model: &str, m: &Mannequin) -> Result<(), String> {
    write_pose_with(dir, name, model, m, None)
}

/// As [`write_pose`], with `extra`'s fields added to the JSON.
fn write_pose_with(
    dir: &Path,
    name: &str,
    model: &str,
    m: &Mannequin,
    extra: Option<serde_json::Value>,
) -> Result<(), String> {
    let write = |file: String, text: String| {
        let path = dir.join(file);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    write(format!("{name}.obj"), m.mesh.to_obj())?;
    let canonical: serde_json::Map<String, serde_json::Value> = JOINT_NAMES
        .iter()
        .zip(&m.joints)
        .map(|(n, p): (&&str, &Vec3)| (n.to_string(), serde_json::json!({ "pos": p.to_array() })))
        .collect();
    let mut json = serde_json::json!({
        "model": model,
        "pose": name,
        "has_ground_truth": true,
        "height": m.height,
        "vertices": m.mesh.positions.len(),
        "canonical": canonical,
    });
    if let (Some(serde_json::Value::Object(extra)), Some(obj)) = (extra, json.as_object_mut()) {
        obj.extend(extra);
    }
    write(format!("{name}.json"), json.to_string())
}
