//! The plausibility model of a humanoid: how well one assignment of head,
//! hands and feet among the candidate extremities fits a body, from
//! quantities that do not change with pose (geodesic distances between the
//! candidates, and the levels of the head's distance at which their regions
//! join).
//!
//! An assignment must pass the checks every human passes (each hand and foot
//! sticks out of the body; the arms leave the trunk nearer the head than the
//! legs do), and is then charged for what a body would not show: left and
//! right limbs unlike, proportions outside those of any figure from a chibi
//! to a long-legged adult, and candidates it leaves out that it cannot
//! explain (an end that is neither on the head nor on a limb: a sixth limb).

use crate::error::Refusal;

/// One assignment: indices into the candidates. `hands[i]` and `feet[i]` are
/// on the same side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Roles {
    pub head: usize,
    pub hands: [usize; 2],
    pub feet: [usize; 2],
}

impl Roles {
    fn limbs(&self) -> [usize; 4] {
        [self.hands[0], self.hands[1], self.feet[0], self.feet[1]]
    }

    fn holds(&self, c: usize) -> bool {
        c == self.head || self.limbs().contains(&c)
    }
}

/// What the model sees of the candidates from one head: their pairwise
/// geodesic distances, their persistence, and the head-field levels at which
/// each pair's regions join.
pub struct View<'a> {
    pub pair: &'a [Vec<f32>],
    pub persistence: &'a [f32],
    /// `join[i][j]`: the level of the head's distance at which the regions
    /// beyond it that hold candidates `i` and `j` first join.
    pub join: &'a [Vec<f32>],
}

/// The charges against one assignment (each 0 for a body that shows none of
/// what it measures; about 1 where it is as far off as the bench's figures
/// ever are).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Charges {
    /// Left and right limbs unlike.
    pub symmetry: f32,
    /// Proportions outside every figure's.
    pub proportion: f32,
    /// Candidates left out that are neither on the head nor on a limb: the
    /// largest one's share.
    pub unexplained: f32,
    /// A candidate on the head left out that lies farther from the feet than
    /// the one chosen: the head top is the head's end.
    pub head_end: f32,
}

impl Charges {
    pub fn total(&self) -> f32 {
        self.symmetry + self.proportion + self.unexplained + self.head_end
    }
}

/// Left-right differences (of a distance, as a share of the body's length)
/// this large cost 1, for each of [`Measures::differences`]. On the bench's
/// true assignments they are 0.01-0.04 (median per character) and up to
/// 0.16 (the soldier's armour plates, bridged where they touch); the
/// hand-foot distance, which a hand near the thigh shortens through a
/// bridge, up to 0.36.
const SYMMETRY: [f32; 4] = [0.1, 0.1, 0.2, 0.1];

/// The arms' length beyond the armpit over the legs' beyond the crotch: on
/// the bench's true assignments 0.35 (the soldier crouching) to 1.54 (the
/// chibi mage, whose legs are stubs).
const ARMS_TO_LEGS: (f32, f32) = (0.3, 2.5);

/// The head's share of the body's length, from the head top to where the
/// arms leave the trunk: 0.25-0.44 on the first six characters, 0.53-0.69
/// on the chibi ones.
const HEAD_SHARE: (f32, f32) = (0.1, 0.75);

/// A left-out candidate's length beyond where it joins the body, as a share
/// of the shortest limb's: the share that costs 1, and refuses the figure
/// when no assignment explains it (a sixth limb).
pub const SIXTH_LIMB: f32 = 0.75;

/// A candidate left out away from the head at least this persistent, as a
/// share of the weakest hand's or foot's chosen, is an end of its own.
const LIMB_SIZED: f32 = 0.75;

/// A candidate on the head leaves the body at least this share of the body's
/// length nearer the head than the arms do (hair, ears, a hat's brim).
const ON_HEAD: f32 = 0.02;

/// A head end this share of the body's length nearer the feet than another
/// candidate on the head costs 1.
const HEAD_END: f32 = 0.05;

/// Each hand and foot sticks out beyond where its limb leaves the body by
/// at least this share of the body's length (big shoulder armour makes arms
/// look short).
const LIMB_OUT: f32 = 0.12;

/// The same for a figure on stub limbs (see [`LimbOut::Stubs`]): the true
/// readings of the bench stick out 0.098 at the least (the cartoon boy
/// crouching, its boots short), the wrong readings the search ranks 0.064.
const STUB_LIMB_OUT: f32 = 0.06;

/// How far each hand and foot must stick out of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LimbOut {
    /// [`LIMB_OUT`]: five clear ends.
    #[default]
    Clear,
    /// [`STUB_LIMB_OUT`]: stub legs under a robe, a chibi's short boots.
    /// Asked for only once every surface has refused the figure with
    /// [`LimbOut::Clear`], so that wherever a figure is found with clear
    /// ends the search takes the same path (see
    /// `crate::pipeline::extract_loaded`).
    Stubs,
}

impl LimbOut {
    /// The least share of the body's length a hand or foot sticks out by.
    fn share(self) -> f32 {
        match self {
            LimbOut::Clear => LIMB_OUT,
            LimbOut::Stubs => STUB_LIMB_OUT,
        }
    }
}

/// Every chosen end stands out from the body's middle by at least this share
/// of the body's length: smaller ones are bumps (a nose, a knuckle).
const BUMP: f32 = 0.05;

/// The levels where each limb leaves the rest, from the head's view.
#[derive(Debug, Clone, Copy)]
pub struct Separations {
    /// Head-field level at which each limb's region (hands, then feet)
    /// first joins another limb's.
    pub limb: [f32; 4],
    /// The body's length: the mean head-to-foot distance.
    pub length: f32,
}

impl Separations {
    pub fn of(view: &View, roles: &Roles) -> Separations {
        let marks = roles.limbs();
        let mut limb = [f32::NEG_INFINITY; 4];
        for (i, &m) in marks.iter().enumerate() {
            for (j, &o) in marks.iter().enumerate() {
                if i != j {
                    limb[i] = limb[i].max(view.join[m][o]);
                }
            }
        }
        let reach = |c: usize| view.pair[roles.head][c];
        let length = 0.5 * (reach(roles.feet[0]) + reach(roles.feet[1]));
        Separations { limb, length }
    }

    fn arms(&self) -> [f32; 2] {
        [self.limb[0], self.limb[1]]
    }

    /// Where the legs join the trunk: the lower of the two feet's levels.
    pub fn legs(&self) -> f32 {
        self.limb[2].min(self.limb[3])
    }
}

/// The checks every human passes; the refusal says which one failed.
pub fn check(view: &View, roles: &Roles, limb_out: LimbOut) -> Result<Separations, Refusal> {
    let s = check_limbs(view, roles, limb_out)?;
    // The legs join each other (at the crotch) before either joins an arm.
    let crotch = view.join[roles.feet[0]][roles.feet[1]];
    let arm_to_leg = roles
        .hands
        .iter()
        .flat_map(|&a| roles.feet.iter().map(move |&f| view.join[a][f]))
        .fold(f32::NEG_INFINITY, f32::max);
    if arm_to_leg > crotch {
        return Err(Refusal::LimbsDoNotBranch);
    }
    // The hands' regions join each other where the second arm joins the
    // trunk, no farther out than either joins a leg's (through the trunk):
    // two hands named on one arm (a hand and a bump on its upper arm) join
    // each other nearer its tip.
    let hands = view.join[roles.hands[0]][roles.hands[1]];
    if hands > arm_to_leg {
        return Err(Refusal::LimbsDoNotBranch);
    }
    Ok(s)
}

/// The paper's checks: the five ends stand out, each hand and foot sticks
/// out of the body, and the arms leave the trunk nearer the head than the
/// legs do.
pub fn check_limbs(view: &View, roles: &Roles, limb_out: LimbOut) -> Result<Separations, Refusal> {
    let s = Separations::of(view, roles);
    let length = s.length;
    if !(length.is_finite() && length > 0.0) {
        return Err(Refusal::ExtremitiesApart);
    }
    let chosen = [
        roles.head,
        roles.hands[0],
        roles.hands[1],
        roles.feet[0],
        roles.feet[1],
    ];
    if chosen.iter().any(|&c| view.persistence[c] < BUMP * length) {
        return Err(Refusal::TooFewLimbs);
    }
    let names = ["hand", "hand", "foot", "foot"];
    let levels = [s.limb[0], s.limb[1], s.legs(), s.legs()];
    for ((&m, level), name) in roles.limbs().iter().zip(levels).zip(names) {
        let reach = view.pair[roles.head][m];
        if !level.is_finite() || reach - level < limb_out.share() * length {
            return Err(Refusal::NoClearLimb(name));
        }
    }
    if s.arms().iter().any(|&a| a >= s.legs()) {
        return Err(Refusal::LimbsDoNotBranch);
    }
    Ok(s)
}

/// What the model measures of an assignment that passed [`check`], as
/// shares of the body's length.
#[derive(Debug, Clone, PartialEq)]
pub struct Measures {
    /// Left minus right: head-hand, head-foot and hand-foot distances, and
    /// the arms' lengths beyond where they leave the trunk (the legs' is the
    /// head-foot difference: both leave it at the crotch).
    pub differences: [f32; 4],
    /// The arms' mean length beyond the armpit over the legs' beyond the crotch.
    pub arms_to_legs: f32,
    /// Head top to where the arms leave the trunk.
    pub head_share: f32,
    /// Where each candidate left out lies.
    pub left_out: Vec<(usize, Place)>,
    /// A candidate left out away from the head about as persistent as the
    /// weakest hand or foot chosen.
    pub sixth_end: bool,
    /// How far each hand and foot sticks out beyond where its limb leaves
    /// the body, as shares of the body's length (see [`LIMB_OUT`]).
    pub outs: [f32; 4],
}

/// Where a left-out candidate lies, from the head's view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Place {
    /// It lies nearer the head than the arms leave the trunk, or its region
    /// joins the body there: hair, an ear, a hat, a helmet's other corner.
    /// `nearer`: how much nearer the feet it is than the head chosen
    /// (negative: farther).
    Head { nearer: f32 },
    /// Its region joins a limb's in the limb's outer part: a heel, a thumb,
    /// a weapon in the hand, the other end of a hand pressed on a thigh.
    Limb,
    /// It joins none of the limbs (a piece the distances do not reach).
    Apart,
    /// It leaves the trunk itself, `out` beyond where it joins, as a share
    /// of the shortest limb's length beyond the trunk: a tail, a cape, a
    /// sixth limb.
    Body { out: f32 },
}

pub fn measure(view: &View, roles: &Roles, s: &Separations) -> Measures {
    let length = s.length;
    let d = |a: usize, b: usize| view.pair[a][b];
    let h = roles.head;
    let [a0, a1] = roles.hands;
    let [f0, f1] = roles.feet;
    let out = |i: usize, c: usize| d(h, c) - if i < 2 { s.limb[i] } else { s.legs() };
    let outs = [out(0, a0), out(1, a1), out(2, f0), out(3, f1)];
    let differences = [
        d(h, a0) - d(h, a1),
        d(h, f0) - d(h, f1),
        d(a0, f0) - d(a1, f1),
        outs[0] - outs[1],
    ]
    .map(|x| x / length);
    let shortest = outs.iter().copied().fold(f32::INFINITY, f32::min);
    let far = |c: usize| 0.5 * (d(c, f0) + d(c, f1));
    let left_out = (0..view.pair.len())
        .filter(|&c| !roles.holds(c))
        .map(|c| {
            let place = match place(view, roles, s, c) {
                Place::Head { .. } => Place::Head {
                    nearer: (far(h) - far(c)) / length,
                },
                Place::Body { out } => Place::Body {
                    out: out / shortest,
                },
                other => other,
            };
            (c, place)
        })
        .collect();
    // The old count of ends: a sixth end about as persistent as the weakest
    // of the five, away from the head. A candidate that does not stick out
    // from this head (its region joins a limb's no lower than its own
    // level: it lies on the way to that limb, not at an end of the body) is
    // no end from here, however far it stands from the body's middle: the
    // far corner of a big helmet resting on a shoulder, seen from its other
    // corner.
    let weakest = roles
        .limbs()
        .iter()
        .map(|&l| view.persistence[l])
        .fold(f32::INFINITY, f32::min);
    let sixth_end = (0..view.pair.len())
        .filter(|&c| !roles.holds(c))
        .filter(|&c| match place(view, roles, s, c) {
            Place::Head { .. } => false,
            Place::Body { out } => out > 0.0,
            Place::Limb | Place::Apart => true,
        })
        .any(|c| view.persistence[c] > LIMB_SIZED * weakest);
    Measures {
        outs: outs.map(|x| x / length),
        sixth_end,
        differences,
        arms_to_legs: (outs[0] + outs[1]) / (outs[2] + outs[3]),
        head_share: s.limb[0].min(s.limb[1]) / length,
        left_out,
    }
}

impl Measures {
    pub fn charges(&self) -> Charges {
        let symmetry = self
            .differences
            .iter()
            .zip(SYMMETRY)
            .map(|(x, tolerance)| (x / tolerance).powi(2))
            .sum();
        let proportion =
            outside(self.arms_to_legs, ARMS_TO_LEGS) + outside(self.head_share, HEAD_SHARE);
        let mut unexplained = 0.0f32;
        let mut head_end = 0.0f32;
        for (_, place) in &self.left_out {
            match *place {
                Place::Head { nearer } => {
                    head_end = head_end.max(((-nearer).max(0.0) / HEAD_END).powi(2));
                }
                Place::Body { out } => {
                    unexplained = unexplained.max((out / SIXTH_LIMB).powi(2));
                }
                Place::Limb | Place::Apart => {}
            }
        }
        if self.sixth_end {
            unexplained = unexplained.max(1.0);
        }
        Charges {
            symmetry,
            proportion,
            unexplained,
            head_end,
        }
    }
}

/// The charges against an assignment that passed [`check`].
pub fn charges(view: &View, roles: &Roles, s: &Separations) -> Charges {
    measure(view, roles, s).charges()
}

/// A candidate on a limb joins the limb's region at least this share of the
/// way from where the limb leaves the trunk to its tip.
const LIMB_PART: f32 = 0.5;

/// Zero inside the range, growing with the log of the ratio outside it (a
/// factor of 1.5 beyond a bound costs about 1).
fn outside(x: f32, (lo, hi): (f32, f32)) -> f32 {
    if !x.is_finite() || x <= 0.0 {
        return 10.0;
    }
    let beyond = if x < lo {
        (lo / x).ln()
    } else if x > hi {
        (x / hi).ln()
    } else {
        0.0
    };
    (beyond / 0.4).powi(2)
}

fn place(view: &View, roles: &Roles, s: &Separations, c: usize) -> Place {
    let limbs = roles.limbs();
    let levels = [s.limb[0], s.limb[1], s.legs(), s.legs()];
    let (base, at) = limbs
        .iter()
        .enumerate()
        .map(|(i, &m)| (view.join[c][m], i))
        .fold(
            (f32::NEG_INFINITY, 0),
            |best, x| if x.0 > best.0 { x } else { best },
        );
    if !base.is_finite() {
        return Place::Apart;
    }
    // On a limb: its region joins the limb's in the limb's outer part, as a
    // heel joins the foot, a thumb the hand (the head touching a raised arm
    // joins it near the shoulder).
    let tip = view.pair[roles.head][limbs[at]];
    if base > levels[at] + LIMB_PART * (tip - levels[at]) {
        return Place::Limb;
    }
    // On the head: nearer the head than the arms leave the trunk (the other
    // corner of a big helmet, a hat's brim), or hanging from it (long hair).
    let arms = s.limb[0].min(s.limb[1]);
    if view.pair[roles.head][c] < arms || base < arms - ON_HEAD * s.length {
        return Place::Head { nearer: 0.0 };
    }
    Place::Body {
        out: view.pair[roles.head][c] - base,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Six candidates seen from a head (0): hands 1 and 2, feet 3 and 4,
    /// and 5, an end that forks off arm 1 at its elbow (a weapon, a sleeve's
    /// corner). Levels of the head's distance: the armpits 0.30 and 0.28,
    /// the elbow 0.45, the crotch 0.55.
    fn forked_arm() -> (Vec<Vec<f32>>, Vec<f32>, Vec<Vec<f32>>) {
        with_sixth(0.7, 0.45)
    }

    /// As [`forked_arm`], candidate 5 at `reach_5` from the head, its
    /// region joining arm 1's at the level `joins_arm`.
    fn with_sixth(reach_5: f32, joins_arm: f32) -> (Vec<Vec<f32>>, Vec<f32>, Vec<Vec<f32>>) {
        let reach = [0.0, 0.75, 0.75, 1.0, 1.0, reach_5];
        let mut pair = vec![vec![0.0f32; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                pair[i][j] = if i == j { 0.0 } else { reach[i] + reach[j] };
            }
            pair[0][i] = reach[i];
            pair[i][0] = reach[i];
        }
        let mut join = vec![vec![f32::NEG_INFINITY; 6]; 6];
        let mut set = |i: usize, j: usize, level: f32| {
            join[i][j] = level;
            join[j][i] = level;
        };
        for f in [3, 4] {
            set(1, f, 0.30);
            set(5, f, 0.30);
            set(2, f, 0.28);
        }
        set(1, 2, 0.28);
        set(2, 5, 0.28);
        set(1, 5, joins_arm);
        set(3, 4, 0.55);
        (pair, vec![0.2; 6], join)
    }

    /// The body's reading of [`forked_arm`]'s candidates.
    const BODY: Roles = Roles {
        head: 0,
        hands: [1, 2],
        feet: [3, 4],
    };

    /// Feet that stick out 0.08 of the body's length beyond the crotch (stub
    /// legs under a robe): no clear feet, but a figure on stub limbs.
    #[test]
    fn stub_feet_pass_only_when_stub_limbs_are_asked_for() {
        let (pair, persistence, mut join) = forked_arm();
        join[3][4] = 0.92;
        join[4][3] = 0.92;
        let view = View {
            pair: &pair,
            persistence: &persistence,
            join: &join,
        };
        assert_eq!(
            check(&view, &BODY, LimbOut::Clear).err(),
            Some(Refusal::NoClearLimb("foot"))
        );
        let s = check(&view, &BODY, LimbOut::Stubs).expect("stub feet pass");
        let m = measure(&view, &BODY, &s);
        assert!((m.outs[2] - 0.08).abs() < 1e-5, "{:?}", m.outs);
    }

    #[test]
    fn two_hands_named_on_one_arm_are_no_reading() {
        let (pair, persistence, join) = forked_arm();
        let view = View {
            pair: &pair,
            persistence: &persistence,
            join: &join,
        };
        assert!(check(&view, &BODY, LimbOut::Clear).is_ok());
        // The fork and the hand of the same arm join each other at its
        // elbow, farther out than either joins a leg (at the armpit).
        let one_arm = Roles {
            head: 0,
            hands: [1, 5],
            feet: [3, 4],
        };
        assert!(check_limbs(&view, &one_arm, LimbOut::Clear).is_ok());
        assert_eq!(
            check(&view, &one_arm, LimbOut::Clear).err(),
            Some(Refusal::LimbsDoNotBranch)
        );
    }

    /// Candidate 5 as far from the body's middle as a limb (persistence 1)
    /// but, from the head, on the way to arm 1: its region joins the arm's
    /// above its own level (0.52 against 0.50), as a helmet's far corner
    /// resting on the shoulder does. The body's reading leaves it out
    /// without a sixth end; the same candidate sticking out of the arm's
    /// root (joining at 0.35) is one.
    #[test]
    fn a_candidate_on_the_way_to_a_limb_is_no_sixth_end() {
        let sixth = |joins_arm: f32| {
            let (pair, mut persistence, join) = with_sixth(0.5, joins_arm);
            persistence[5] = 1.0;
            let view = View {
                pair: &pair,
                persistence: &persistence,
                join: &join,
            };
            let s = check(&view, &BODY, LimbOut::Clear).expect("the body's reading passes");
            let m = measure(&view, &BODY, &s);
            (m.sixth_end, m.charges().unexplained)
        };
        let (on_the_way, unexplained) = sixth(0.52);
        assert!(!on_the_way && unexplained < 1.0, "{unexplained}");
        let (sticking_out, unexplained) = sixth(0.35);
        assert!(sticking_out && unexplained >= 1.0, "{unexplained}");
    }
}
