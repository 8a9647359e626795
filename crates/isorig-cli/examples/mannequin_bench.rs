//! Write a bench folder of procedural mannequins, for `isorig eval`: the
//! project's own check, independent of `../shared/bench`, on poses and
//! surfaces the bench does not have (legs pressed together, hands resting on
//! the thighs or the hips, hands joined, the body in pieces).
//!
//! `cargo run --release -p isorig-cli --example mannequin_bench -- OUT_DIR`
//! writes `OUT_DIR/<resolution>_<whole|pieces>/<pose>.obj` with a `.json`
//! beside each in the bench's format (`../shared/bench/PROTOCOL.md`), then
//! `isorig eval OUT_DIR` scores them.

use glam::{Quat, Vec3};
use isorig_core::mannequin::{self, Mannequin, Pose, PoseName};
use isorig_core::skeleton::{joint_index, JOINT_NAMES};
use std::path::Path;

fn main() {
    let Some(out) = std::env::args().nth(1) else {
        eprintln!("usage: mannequin_bench OUT_DIR");
        std::process::exit(2);
    };
    if let Err(e) = write_bench(Path::new(&out)) {
        eprintln!("mannequin_bench: {e}");
        std::process::exit(1);
    }
}

fn write_bench(out: &Path) -> Result<(), String> {
    let poses = poses();
    for (cell, cell_name) in [(0.02f32, "coarse"), (0.012, "fine")] {
        for pieces in [false, true] {
            let model = format!("{cell_name}_{}", if pieces { "pieces" } else { "whole" });
            let dir = out.join(&model);
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            for (name, pose) in &poses {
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

fn write_pose(dir: &Path, name: &str, model: &str, m: &Mannequin) -> Result<(), String> {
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
    let json = serde_json::json!({
        "model": model,
        "pose": name,
        "has_ground_truth": true,
        "height": m.height,
        "vertices": m.mesh.positions.len(),
        "canonical": canonical,
    });
    write(format!("{name}.json"), json.to_string())
}
