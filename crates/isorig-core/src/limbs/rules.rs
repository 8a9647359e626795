//! What a method decides, in one value: [`Rules::of`] reads the options once,
//! and the limb tracing, the joint search and the skeleton's assembly ask it.

use super::joints::Criterion;
use crate::options::{Method, Options};
use glam::DVec3;

/// Search range (distance from the tip, in body lengths) and criterion of one joint.
pub type JointRule = ((f32, f32), Criterion);

/// How the head, hands and feet are told among the extremities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RoleRule {
    /// The scored search over readings ([`crate::roles::ranked`]), its
    /// hands and feet sticking out as far as `limb_out` asks.
    Search {
        limb_out: crate::roles::score::LimbOut,
    },
    /// The paper's rule ([`crate::roles::paper_choice`]).
    Paper,
    /// As a person marked them ([`crate::roles::given`]), in the working frame.
    Given(crate::roles::given::Marks),
}

/// The method's rules for limbs and joints.
#[derive(Debug, Clone, Copy)]
pub struct Rules {
    /// How the head, hands and feet are named.
    pub roles: RoleRule,
    /// A limb's centreline may follow it past its region, up towards the
    /// armpit or the crotch (see [`super::limb_reach`]).
    pub reach_past_region: bool,
    /// Limbs are cut by the head's isolines, not their own tip's (Yu 2008).
    pub head_isolines: bool,
    /// An elbow the arm's straight runs do not show is placed by proportion.
    pub elbows_by_proportion: bool,
    /// Which way the body faces is also read from its face, the small
    /// pieces on its head (see [`crate::skeleton::face`]).
    pub reads_face: bool,
    /// The angle window, in levels.
    pub window: usize,
    /// Distal (wrist) and proximal (elbow) joint of an arm.
    pub arm: (JointRule, JointRule),
    /// Distal (ankle) and proximal (knee) joint of a leg.
    pub leg: (JointRule, JointRule),
}

impl Rules {
    /// The rules of `options`, on a working frame whose origin lies at
    /// `origin` in the input's (see [`crate::input::LoadedMesh::origin`]).
    pub fn of(options: &Options, origin: DVec3) -> Rules {
        let isorig = options.method == Method::Isorig;
        let roles = match options.ends {
            Some(ends) => RoleRule::Given(ends.all().map(|p| (p - origin).as_vec3())),
            None if isorig => RoleRule::Search {
                limb_out: Default::default(),
            },
            None => RoleRule::Paper,
        };
        Rules {
            roles,
            reach_past_region: isorig,
            head_isolines: options.method == Method::Circularity,
            elbows_by_proportion: isorig,
            reads_face: isorig,
            window: options.window,
            arm: joint_rules(options, true),
            leg: joint_rules(options, false),
        }
    }

    /// The head, hands and feet were marked by a person, not searched for.
    pub fn roles_marked(&self) -> bool {
        matches!(self.roles, RoleRule::Given(_))
    }

    /// The ends are searched for with hands and feet that barely stick out
    /// allowed ([`crate::roles::score::LimbOut::Stubs`]).
    pub fn stub_limbs(&self) -> bool {
        self.roles
            == RoleRule::Search {
                limb_out: crate::roles::score::LimbOut::Stubs,
            }
    }

    /// The distal and proximal joint rules of an arm or a leg.
    pub fn joints(&self, is_arm: bool) -> (JointRule, JointRule) {
        if is_arm {
            self.arm
        } else {
            self.leg
        }
    }
}

/// Search range (distance from the tip, in body lengths) and criterion for the
/// distal (wrist, ankle) and proximal (elbow, knee) joint of a limb.
///
/// The ranges are human proportions measured on artist rigs of several
/// characters in many poses (tip-to-wrist 0.10–0.14 of the head-to-foot
/// geodesic length, tip-to-elbow 0.22–0.29, toe-to-ankle 0.12–0.14,
/// toe-to-knee 0.30–0.35), widened by a margin.
fn joint_rules(options: &Options, is_arm: bool) -> (JointRule, JointRule) {
    let (mut distal_range, proximal_range) = if is_arm {
        ((0.085, 0.15), (0.20, 0.30))
    } else {
        ((0.10, 0.16), (0.27, 0.36))
    };
    let threshold_deg = options.angle_threshold_deg;
    let paper = Criterion::AngleThenCircularity { threshold_deg };
    let (distal, proximal) = match options.method {
        Method::Isorig => {
            // Straight-limb cues measured on the bench: the wrist is where the
            // flat hand turns into the round forearm (searched a little wider,
            // since the cue is sharp); an elbow is where the forearm's and the
            // upper arm's straight runs meet (armour plates make the angle at
            // one section zigzag), and a straight elbow shows nothing
            // reliable; a straight knee is the leg's waist between calf and
            // thigh, else least round. Ankles are always bent.
            let bent = Criterion::BendThenCircularity {
                threshold_deg: threshold_deg.max(170.0),
            };
            if is_arm {
                distal_range = (0.06, 0.17);
                (
                    Criterion::TurnsRound { threshold: 0.84 },
                    Criterion::TwoLinesThenAngle {
                        threshold_deg,
                        angle_threshold_deg: threshold_deg.max(170.0),
                        from: 0,
                    },
                )
            } else {
                (paper, bent)
            }
        }
        Method::Paper => (paper, paper),
        Method::Circularity => (Criterion::Circularity, Criterion::Circularity),
        Method::Perimeter => (Criterion::Perimeter, Criterion::Perimeter),
    };
    ((distal_range, distal), (proximal_range, proximal))
}
