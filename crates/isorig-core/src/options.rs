//! What a user can set, defined once: [`Options`] for the pipeline, and
//! [`OPTION_SPECS`], the table of the settings a person chooses (their names
//! on the command line and in the page, defaults and ranges). The CLI parses
//! its flags and prints its help from the table; the page reads its ranges
//! from it through the wasm module; [`Options::validate`] checks them.

use crate::input::LoadLimits;
use crate::Error;
use glam::DVec3;
use std::str::FromStr;

pub use crate::geodesic::GeodesicSolver;

/// Which method places the limb joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The default: the paper's centrelines and angle minima, with the cue that
    /// marks each joint best where the limb is straight (for wrists where the flat
    /// hand turns round into the forearm, for elbows where the forearm's and the
    /// upper arm's straight runs meet, for knees the leg's waist between calf and
    /// thigh, else the least round section). See
    /// [`crate::limbs::rules`].
    Isorig,
    /// Hao et al. 2011: isolines from each limb end, angle minima, else circularity minima.
    Paper,
    /// Yu 2008: isolines from the head only, circularity minima.
    Circularity,
    /// Ju 2000: perimeter minima along the limb.
    Perimeter,
}

impl Method {
    pub const ALL: [Method; 4] = [
        Method::Isorig,
        Method::Paper,
        Method::Circularity,
        Method::Perimeter,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Isorig => "isorig",
            Method::Paper => "paper",
            Method::Circularity => "circularity",
            Method::Perimeter => "perimeter",
        }
    }

    pub fn from_name(name: &str) -> Option<Method> {
        name.parse().ok()
    }
}

/// How the working surface is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceMode {
    /// The input itself when it is one clean closed piece, else the solid proxy.
    Auto,
    /// Always the solid proxy.
    Proxy,
}

impl SurfaceMode {
    pub const ALL: [SurfaceMode; 2] = [SurfaceMode::Auto, SurfaceMode::Proxy];

    pub fn name(self) -> &'static str {
        match self {
            SurfaceMode::Auto => "auto",
            SurfaceMode::Proxy => "proxy",
        }
    }

    pub fn from_name(name: &str) -> Option<SurfaceMode> {
        name.parse().ok()
    }
}

impl GeodesicSolver {
    pub fn from_name(name: &str) -> Option<GeodesicSolver> {
        name.parse().ok()
    }
}

/// Why a name is not one of a choice's: "unknown method 'x' (expected isorig,
/// paper, circularity or perimeter)".
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownName(pub String);

impl std::fmt::Display for UnknownName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UnknownName {}

/// "a, b or c".
fn one_of(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => one.to_string(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

pub(crate) fn parse_named<T: Copy>(
    what: &str,
    text: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) -> Result<T, UnknownName> {
    all.iter()
        .copied()
        .find(|&x| name(x) == text)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|&x| name(x)).collect();
            UnknownName(format!(
                "unknown {what} '{text}' (expected {})",
                one_of(&names)
            ))
        })
}

impl FromStr for Method {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_named("method", s, &Method::ALL, Method::name)
    }
}

impl FromStr for GeodesicSolver {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_named(
            "geodesic solver",
            s,
            &GeodesicSolver::ALL,
            GeodesicSolver::name,
        )
    }
}

impl FromStr for SurfaceMode {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_named("surface", s, &SurfaceMode::ALL, SurfaceMode::name)
    }
}

/// Naming convention of the exported joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoneNames {
    /// `pelvis`, `spine`, `elbow_l`, … exactly the 22 joints of
    /// [`crate::skeleton::JOINT_NAMES`].
    Canonical,
    /// `mixamorig:Hips`, `mixamorig:LeftForeArm`, … with `Spine` and the two
    /// `Shoulder` (clavicle) joints added: 25 joints.
    Mixamo,
    /// VRM 1.0 humanoid names (`hips`, `leftLowerArm`, …) with the optional
    /// `leftShoulder` / `rightShoulder`; the tips are `headEnd`, `leftHandEnd`,
    /// `leftFootEnd`, … (not humanoid bones). 24 joints.
    Vrm,
}

impl BoneNames {
    pub const ALL: [BoneNames; 3] = [BoneNames::Canonical, BoneNames::Mixamo, BoneNames::Vrm];

    pub fn name(self) -> &'static str {
        match self {
            BoneNames::Canonical => "canonical",
            BoneNames::Mixamo => "mixamo",
            BoneNames::Vrm => "vrm",
        }
    }

    pub fn from_name(name: &str) -> Option<BoneNames> {
        name.parse().ok()
    }
}

impl std::str::FromStr for BoneNames {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_named("bone names", s, &BoneNames::ALL, BoneNames::name)
    }
}

/// Influences kept per vertex (what glTF's `JOINTS_0` / `WEIGHTS_0` hold).
pub const MAX_INFLUENCES: usize = 4;

/// Settings of the binding.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinOptions {
    /// Voxels along the longest side of the mesh (in its principal frame).
    pub resolution: usize,
    /// The exponent k of `w ∝ (1/d)^k`: higher gives narrower blends at the joints.
    pub falloff: f32,
    /// Influences kept per vertex, 1 to [`MAX_INFLUENCES`].
    pub max_influences: usize,
    /// Distances are softened to `sqrt(d² + s²)` with `s` this many voxels, so
    /// a bone just under the skin (the front of the ankle, the wrist) does not
    /// make the blend there sharper than an edge.
    pub softness_voxels: f32,
}

impl Default for SkinOptions {
    fn default() -> Self {
        SkinOptions {
            resolution: SKIN_VOXELS.default,
            falloff: 4.0,
            max_influences: MAX_INFLUENCES,
            softness_voxels: 1.0,
        }
    }
}

impl SkinOptions {
    pub(crate) fn validate(&self) -> Result<(), Error> {
        if !SKIN_VOXELS.contains(self.resolution) {
            return Err(Error::BadOption(format!(
                "the skinning resolution must be between {} voxels, not {}",
                SKIN_VOXELS.range(""),
                self.resolution
            )));
        }
        if !(self.falloff >= 1.0 && self.falloff <= 16.0) {
            return Err(Error::BadOption(format!(
                "the weight falloff must be between 1 and 16, not {}",
                self.falloff
            )));
        }
        if !(self.softness_voxels >= 0.0 && self.softness_voxels <= 10.0) {
            return Err(Error::BadOption(format!(
                "the weight softness must be between 0 and 10 voxels, not {}",
                self.softness_voxels
            )));
        }
        if !(1..=MAX_INFLUENCES).contains(&self.max_influences) {
            return Err(Error::BadOption(format!(
                "influences per vertex must be between 1 and {MAX_INFLUENCES}, not {}",
                self.max_influences
            )));
        }
        Ok(())
    }
}

#[derive(Debug, Clone)]
pub struct Options {
    pub method: Method,
    pub solver: GeodesicSolver,
    /// Number of isoline levels between the head and the feet.
    pub levels: usize,
    /// Angle window, in levels.
    pub window: usize,
    /// Above this smallest centreline angle a joint counts as unbent (degrees).
    pub angle_threshold_deg: f32,
    pub surface: SurfaceMode,
    /// Proxy voxel size as a fraction of the diagonal of the box along the mesh's principal axes.
    pub proxy_cell: f32,
    /// Pieces closer than this (fraction of the principal-axes box diagonal) are joined
    /// by bridges on the bridged surface.
    pub bridge_radius: f32,
    /// Gaps up to twice this many voxels between pieces are closed in the proxy.
    pub proxy_close_voxels: usize,
    /// The proxy is simplified to one vertex per cell of this many voxels.
    pub proxy_cluster: f32,
    /// Inputs with more vertices than this go through the proxy, for speed.
    pub max_direct_vertices: usize,
    /// The work the search over working surfaces may spend on proxies and
    /// cuts, in the vertices of the surfaces it rigs, beyond room for every
    /// surface made of the input itself (see [`crate::surfaces::Budget`]): a
    /// surface that would take it past its budget is not rigged, and the
    /// best skeleton of those rigged is kept.
    pub search_budget: usize,
    pub limits: LoadLimits,
    /// Keep the isolines and centrelines for inspection.
    pub keep_debug: bool,
    /// How the mesh is bound to its skeleton ([`crate::rig`], [`crate::bind`]).
    pub skin: SkinOptions,
    /// The bone names of the rigged file.
    pub bones: BoneNames,
    /// The head, hands and feet as a person marked them, for a figure the
    /// search names wrongly; `None` finds them.
    pub ends: Option<GivenEnds>,
    /// Left and right the other way round in the result, and the skin bound
    /// to that: for a figure whose sides come out wrong (see
    /// [`crate::skeleton::Skeleton::swap_sides`]).
    pub swap_sides: bool,
}

/// The head top, the two hand tips and the two toe tips as a person marked
/// them, in the input's frame and units. A mark need not be exact: each goes
/// to the nearest point of the surface, then to the tip of its part. Which
/// hand and foot is left or right need not be said; the body's sides are
/// found from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GivenEnds {
    pub head: DVec3,
    pub hands: [DVec3; 2],
    pub feet: [DVec3; 2],
}

impl GivenEnds {
    /// Fifteen numbers: x, y, z of the head top, a hand, the other hand, a
    /// foot and the other foot.
    pub fn from_flat(xyz: &[f64]) -> Result<GivenEnds, Error> {
        if xyz.len() != 15 {
            return Err(Error::BadOption(format!(
                "the marked ends are five points, 15 numbers (head, hand, hand, foot, foot), not {}",
                xyz.len()
            )));
        }
        let at = |i: usize| DVec3::new(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        Ok(GivenEnds {
            head: at(0),
            hands: [at(1), at(2)],
            feet: [at(3), at(4)],
        })
    }

    /// Head, hand, hand, foot, foot.
    pub fn all(&self) -> [DVec3; 5] {
        [
            self.head,
            self.hands[0],
            self.hands[1],
            self.feet[0],
            self.feet[1],
        ]
    }
}

impl FromStr for GivenEnds {
    type Err = Error;
    /// `x,y,z;x,y,z;x,y,z;x,y,z;x,y,z`: head, hand, hand, foot, foot.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let numbers: Result<Vec<f64>, _> = text
            .split([';', ','])
            .map(|n| n.trim().parse::<f64>())
            .collect();
        let numbers = numbers.map_err(|_| {
            Error::BadOption(format!(
                "the marked ends '{text}' are not numbers: give x,y,z;x,y,z;x,y,z;x,y,z;x,y,z (head, hand, hand, foot, foot)"
            ))
        })?;
        GivenEnds::from_flat(&numbers)
    }
}

/// The defaults of the settings in [`OPTION_SPECS`].
const LEVELS: Whole = Whole {
    default: 150,
    min: 20,
    max: 1000,
};
const WINDOW: Whole = Whole {
    default: 4,
    min: 1,
    max: 50,
};
const ANGLE_THRESHOLD: Number = Number {
    default: 160.0,
    min: 90.0,
    max: 180.0,
};
/// Voxels along the skinning grid's longest side (see [`crate::skin::SkinOptions`]).
pub(crate) const SKIN_VOXELS: Whole = Whole {
    default: 96,
    min: 16,
    max: 512,
};

/// The default [`Options::search_budget`]: about five proxies of a chibi
/// (36-100k vertices each), about 1.3 s of rigging on the 2-core machine
/// it was measured on. Measured 2026-12-21: at 250k no skeleton of the
/// bench or of the 100 varied mannequins changes; at 200k one robot pose
/// takes another; at 150k six robot poses move both ways, and the cut that
/// rigs the realistic avatar bending sideways is left out (1.5 -> 4.7 % of
/// the height).
pub const SEARCH_BUDGET: usize = 250_000;

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Isorig,
            solver: GeodesicSolver::Unfolding,
            levels: LEVELS.default,
            window: WINDOW.default,
            angle_threshold_deg: ANGLE_THRESHOLD.default as f32,
            surface: SurfaceMode::Auto,
            proxy_cell: 1.0 / 220.0,
            proxy_close_voxels: 1,
            bridge_radius: 0.004,
            proxy_cluster: 1.0,
            max_direct_vertices: 60_000,
            search_budget: SEARCH_BUDGET,
            limits: LoadLimits::default(),
            keep_debug: false,
            skin: SkinOptions::default(),
            bones: BoneNames::Canonical,
            ends: None,
            swap_sides: false,
        }
    }
}

impl Options {
    /// Every setting within its range (see [`OPTION_SPECS`]).
    pub fn validate(&self) -> Result<(), Error> {
        let out_of_range = |what: &str, range: String, value: String| {
            Err(Error::BadOption(format!(
                "{what} must be between {range}, not {value}"
            )))
        };
        if !LEVELS.contains(self.levels) {
            return out_of_range("levels", LEVELS.range(""), self.levels.to_string());
        }
        if !WINDOW.contains(self.window) {
            return out_of_range(
                "the angle window",
                WINDOW.range(""),
                self.window.to_string(),
            );
        }
        if !ANGLE_THRESHOLD.contains(self.angle_threshold_deg as f64) {
            return out_of_range(
                "the angle threshold",
                ANGLE_THRESHOLD.range(" degrees"),
                self.angle_threshold_deg.to_string(),
            );
        }
        if let Some(ends) = &self.ends {
            if !ends.all().iter().all(|p| p.is_finite()) {
                return Err(Error::BadOption(
                    "the marked ends must be finite numbers".to_string(),
                ));
            }
        }
        if !(self.proxy_cell > 0.0005 && self.proxy_cell < 0.05) {
            return Err(Error::BadOption(format!(
                "proxy cell {} is out of range",
                self.proxy_cell
            )));
        }
        Ok(())
    }

    /// The distance between isolines on a body of this length (head to feet):
    /// level k lies at k × step from the head.
    pub fn step(&self, body_length: f32) -> f32 {
        body_length / self.levels as f32
    }

    /// Set one setting of [`OPTION_SPECS`] by its key or its flag, from text
    /// (as typed on the command line). A value out of range is refused.
    pub fn set(&mut self, key: &str, text: &str) -> Result<(), OptionError> {
        let spec = OptionSpec::find(key).ok_or_else(|| OptionError::Unknown(key.to_string()))?;
        let bad = |why: String| OptionError::BadValue {
            flag: spec.flag,
            why,
        };
        match spec.key {
            "method" => self.method = text.parse().map_err(|e: UnknownName| bad(e.0))?,
            "solver" => self.solver = text.parse().map_err(|e: UnknownName| bad(e.0))?,
            "surface" => self.surface = text.parse().map_err(|e: UnknownName| bad(e.0))?,
            "levels" => self.levels = LEVELS.parse(spec.flag, text)?,
            "window" => self.window = WINDOW.parse(spec.flag, text)?,
            "angleThresholdDeg" => {
                self.angle_threshold_deg = ANGLE_THRESHOLD.parse(spec.flag, text)? as f32
            }
            "voxels" => self.skin.resolution = SKIN_VOXELS.parse(spec.flag, text)?,
            "bones" => self.bones = text.parse().map_err(|e: UnknownName| bad(e.0))?,
            _ => return Err(OptionError::Unknown(key.to_string())),
        }
        Ok(())
    }
}

/// Why [`Options::set`] refused a setting.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionError {
    /// No setting has this key or flag.
    Unknown(String),
    /// The value is not one the setting takes.
    BadValue { flag: &'static str, why: String },
}

impl std::fmt::Display for OptionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OptionError::Unknown(key) => write!(f, "unknown option '{key}'"),
            OptionError::BadValue { why, .. } => f.write_str(why),
        }
    }
}

impl std::error::Error for OptionError {}

/// A whole-number setting: its default and inclusive range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Whole {
    pub default: usize,
    pub min: usize,
    pub max: usize,
}

impl Whole {
    fn contains(&self, value: usize) -> bool {
        (self.min..=self.max).contains(&value)
    }

    fn range(&self, unit: &str) -> String {
        format!("{} and {}{unit}", self.min, self.max)
    }

    pub fn parse(&self, flag: &'static str, text: &str) -> Result<usize, OptionError> {
        match text.parse::<usize>() {
            Ok(n) if self.contains(n) => Ok(n),
            _ => Err(OptionError::BadValue {
                flag,
                why: format!(
                    "{flag} needs a whole number between {}, not '{text}'",
                    self.range("")
                ),
            }),
        }
    }
}

/// A number setting: its default and inclusive range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number {
    pub default: f64,
    pub min: f64,
    pub max: f64,
}

impl Number {
    fn contains(&self, value: f64) -> bool {
        (self.min..=self.max).contains(&value)
    }

    fn range(&self, unit: &str) -> String {
        format!("{} and {}{unit}", self.min, self.max)
    }

    fn parse(&self, flag: &'static str, text: &str) -> Result<f64, OptionError> {
        match text.parse::<f64>() {
            Ok(x) if self.contains(x) => Ok(x),
            _ => Err(OptionError::BadValue {
                flag,
                why: format!(
                    "{flag} needs a number between {}, not '{text}'",
                    self.range("")
                ),
            }),
        }
    }
}

/// What a setting takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ValueSpec {
    Choice {
        choices: &'static [&'static str],
        default: &'static str,
    },
    Whole(Whole),
    Number(Number),
}

/// One setting a person chooses, as the command line and the page name it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptionSpec {
    /// The key in the page's and the JavaScript library's options object.
    pub key: &'static str,
    /// The command-line flag.
    pub flag: &'static str,
    /// What the value stands for on the command line (`N`, `DEG`).
    pub metavar: &'static str,
    pub help: &'static str,
    pub value: ValueSpec,
}

const METHODS: [&str; 4] = ["isorig", "paper", "circularity", "perimeter"];
const SOLVERS: [&str; 2] = ["unfolding", "dijkstra"];
const SURFACES: [&str; 2] = ["auto", "proxy"];
const BONES: [&str; 3] = ["canonical", "mixamo", "vrm"];

/// The settings a person chooses, in the order the help lists them. `voxels`
/// and `bones` are the rigged file's (`isorig rig`); the others are the
/// extraction's.
pub const OPTION_SPECS: [OptionSpec; 8] = [
    OptionSpec {
        key: "method",
        flag: "--method",
        metavar: "M",
        help: "how limb joints are placed",
        value: ValueSpec::Choice {
            choices: &METHODS,
            default: "isorig",
        },
    },
    OptionSpec {
        key: "solver",
        flag: "--geodesic",
        metavar: "G",
        help: "geodesic distance solver",
        value: ValueSpec::Choice {
            choices: &SOLVERS,
            default: "unfolding",
        },
    },
    OptionSpec {
        key: "levels",
        flag: "--levels",
        metavar: "N",
        help: "number of isolines from the head",
        value: ValueSpec::Whole(LEVELS),
    },
    OptionSpec {
        key: "window",
        flag: "--window",
        metavar: "T",
        help: "angle window, in levels",
        value: ValueSpec::Whole(WINDOW),
    },
    OptionSpec {
        key: "angleThresholdDeg",
        flag: "--angle-threshold",
        metavar: "DEG",
        help: "above this centreline angle a joint counts as unbent",
        value: ValueSpec::Number(ANGLE_THRESHOLD),
    },
    OptionSpec {
        key: "surface",
        flag: "--surface",
        metavar: "S",
        help: "proxy always works on a solid rebuilt from the voxelised mesh; auto uses the input itself when it is one closed piece",
        value: ValueSpec::Choice {
            choices: &SURFACES,
            default: "auto",
        },
    },
    OptionSpec {
        key: "voxels",
        flag: "--voxels",
        metavar: "N",
        help: "skinning grid: voxels along the mesh's longest side",
        value: ValueSpec::Whole(SKIN_VOXELS),
    },
    OptionSpec {
        key: "bones",
        flag: "--bones",
        metavar: "NAMES",
        help: "the bone names of the rigged file",
        value: ValueSpec::Choice {
            choices: &BONES,
            default: "canonical",
        },
    },
];

impl OptionSpec {
    /// The setting with this key or flag.
    pub fn find(key_or_flag: &str) -> Option<&'static OptionSpec> {
        OPTION_SPECS
            .iter()
            .find(|s| s.key == key_or_flag || s.flag == key_or_flag)
    }

    /// Whether the extraction reads it (the others are the rigged file's).
    pub fn applies_to_extraction(&self) -> bool {
        !matches!(self.key, "voxels" | "bones")
    }

    /// The default, as text.
    pub fn default_text(&self) -> String {
        match self.value {
            ValueSpec::Choice { default, .. } => default.to_string(),
            ValueSpec::Whole(w) => w.default.to_string(),
            ValueSpec::Number(n) => n.default.to_string(),
        }
    }

    /// The table as JSON, for the page: `[{"key", "flag", "help", "type",
    /// "default", "min", "max" | "choices"}]`.
    pub fn table_json() -> serde_json::Value {
        use serde_json::json;
        let rows: Vec<serde_json::Value> = OPTION_SPECS
            .iter()
            .map(|s| {
                let mut row = json!({ "key": s.key, "flag": s.flag, "help": s.help });
                let extra = match s.value {
                    ValueSpec::Choice { choices, default } => {
                        json!({ "type": "choice", "choices": choices, "default": default })
                    }
                    ValueSpec::Whole(w) => {
                        json!({ "type": "whole", "default": w.default, "min": w.min, "max": w.max })
                    }
                    ValueSpec::Number(n) => {
                        json!({ "type": "number", "default": n.default, "min": n.min, "max": n.max })
                    }
                };
                if let (Some(row), Some(extra)) = (row.as_object_mut(), extra.as_object()) {
                    row.extend(extra.clone());
                }
                row
            })
            .collect();
        serde_json::Value::Array(rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_and_the_defaults_agree() {
        let d = Options::default();
        let text = |key: &str| OptionSpec::find(key).map(OptionSpec::default_text);
        assert_eq!(text("method").as_deref(), Some(d.method.name()));
        assert_eq!(text("--geodesic").as_deref(), Some(d.solver.name()));
        assert_eq!(text("surface").as_deref(), Some(d.surface.name()));
        assert_eq!(text("levels"), Some(d.levels.to_string()));
        assert_eq!(text("window"), Some(d.window.to_string()));
        assert_eq!(
            text("angleThresholdDeg"),
            Some(d.angle_threshold_deg.to_string())
        );
        assert_eq!(text("voxels"), Some(d.skin.resolution.to_string()));
        assert_eq!(text("bones").as_deref(), Some(d.bones.name()));
        for (choices, all) in [
            (METHODS.to_vec(), Method::ALL.map(Method::name).to_vec()),
            (
                SOLVERS.to_vec(),
                GeodesicSolver::ALL.map(|s| s.name()).to_vec(),
            ),
            (
                SURFACES.to_vec(),
                SurfaceMode::ALL.map(SurfaceMode::name).to_vec(),
            ),
        ] {
            assert_eq!(choices, all);
        }
    }

    #[test]
    fn set_takes_keys_and_flags_and_refuses_what_validate_refuses() {
        let mut o = Options::default();
        o.set("--levels", "80").unwrap();
        o.set("angleThresholdDeg", "150.5").unwrap();
        o.set("--geodesic", "dijkstra").unwrap();
        o.set("method", "perimeter").unwrap();
        assert_eq!(o.levels, 80);
        assert_eq!(o.angle_threshold_deg, 150.5);
        assert_eq!(o.solver, GeodesicSolver::Dijkstra);
        assert_eq!(o.method, Method::Perimeter);
        assert!(o.validate().is_ok());
        for (key, text) in [
            ("levels", "19"),
            ("levels", "1001"),
            ("window", "0"),
            ("--angle-threshold", "45"),
            ("--angle-threshold", "nan"),
            ("method", "guess"),
            ("voxels", "8"),
            ("bones", "unreal"),
            ("bogus", "1"),
        ] {
            let mut o = Options::default();
            assert!(o.set(key, text).is_err(), "{key} {text}");
        }
        let e = Options::default().set("method", "guess").unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown method 'guess' (expected isorig, paper, circularity or perimeter)"
        );
    }

    #[test]
    fn validate_says_the_range() {
        let o = Options {
            angle_threshold_deg: 200.0,
            ..Options::default()
        };
        assert_eq!(
            o.validate().unwrap_err().to_string(),
            "bad option: the angle threshold must be between 90 and 180 degrees, not 200"
        );
    }
}
