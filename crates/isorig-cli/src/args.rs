//! Command-line parsing (hand-rolled: two subcommands, a dozen flags).
//!
//! Flags take their value as the next argument or after `=` (`--levels 150`,
//! `--levels=150`); `--` ends the flags.

use isorig_core::options::{GeodesicSolver, GivenEnds, Method, OptionSpec, Options, ValueSpec};
use std::ffi::OsString;
use std::path::PathBuf;

/// What the user asked for.
#[derive(Debug)]
pub enum Command {
    /// Print this text on stdout and exit 0.
    Help(String),
    Version,
    Extract(ExtractArgs),
    Eval(EvalArgs),
    Rig(RigArgs),
}

/// Where `extract` writes the skeleton.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    Stdout,
    File(PathBuf),
}

#[derive(Debug)]
pub struct ExtractArgs {
    pub input: PathBuf,
    /// `None`: IN's stem + `.skeleton.json`, beside IN.
    pub output: Option<Output>,
    pub dump: Option<PathBuf>,
    pub options: Options,
    pub quiet: bool,
}

/// `isorig rig`: skeleton, skin weights and a GLB.
#[derive(Debug)]
pub struct RigArgs {
    pub input: PathBuf,
    /// `None`: IN's stem + `.glb` (`.vrm` for VRM names), beside IN.
    pub output: Option<Output>,
    /// The extraction's settings, the skinning's and the bone names.
    pub options: Options,
    pub quiet: bool,
}

#[derive(Debug)]
pub struct EvalArgs {
    /// `None`: `../shared/bench` if it exists.
    pub dir: Option<PathBuf>,
    /// Never empty; the first one gets the per-model table and the worst list.
    pub methods: Vec<Method>,
    pub model: Option<String>,
    pub json: bool,
    pub out_dir: Option<PathBuf>,
    pub options: Options,
    pub quiet: bool,
    /// Each pose's head, hands and feet marked where its ground truth has
    /// them: the joints' placement scored apart from the naming of ends.
    pub ends_from_truth: bool,
}

/// A usage error: exit code 2, the message on one line.
#[derive(Debug, PartialEq)]
pub struct UsageError(pub String);

pub const ALL_METHODS: [Method; 4] = Method::ALL;

pub fn method_name(m: Method) -> &'static str {
    m.name()
}

pub fn solver_name(s: GeodesicSolver) -> &'static str {
    s.name()
}

fn parse_methods(s: &str) -> Result<Vec<Method>, UsageError> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let m = part
            .parse::<Method>()
            .map_err(|e| UsageError(e.to_string()))?;
        if !out.contains(&m) {
            out.push(m);
        }
    }
    if out.is_empty() {
        return Err(UsageError("--methods needs at least one method".into()));
    }
    Ok(out)
}

pub fn main_usage() -> String {
    "isorig: extract a named 22-joint human skeleton from a triangle mesh (OBJ).

Usage:
  isorig extract IN.obj [-o OUT.json] [options]   write the skeleton of one mesh
  isorig rig IN.obj [-o OUT.glb] [options]        write a rigged, skinned GLB
  isorig eval [DIR] [options]                     score every method on a bench folder
  isorig --help | --version

Run 'isorig extract --help', 'isorig rig --help' or 'isorig eval --help' for the options.
"
    .to_string()
}

/// Where the help of a flag starts, and how wide the text is.
const HELP_COLUMN: usize = 29;
const HELP_WIDTH: usize = 80;

/// The help lines of one setting of the core's table.
fn option_help(key: &str) -> String {
    let Some(spec) = OptionSpec::find(key) else {
        return String::new();
    };
    let text = match spec.value {
        ValueSpec::Choice { choices, default } => {
            format!("{}: {} (default {default})", choices.join(" | "), spec.help)
        }
        ValueSpec::Whole(w) => format!(
            "{} (default {}; {} to {})",
            spec.help, w.default, w.min, w.max
        ),
        ValueSpec::Number(n) => format!(
            "{} (default {}; {} to {})",
            spec.help, n.default, n.min, n.max
        ),
    };
    // The flag, then the text from the help column on, wrapped.
    let mut help = format!(
        "{:<HELP_COLUMN$}",
        format!("      {} {}", spec.flag, spec.metavar)
    );
    let mut width = HELP_COLUMN;
    for (i, word) in text.split(' ').enumerate() {
        if i > 0 && width + 1 + word.len() > HELP_WIDTH {
            help.push('\n');
            help.push_str(&" ".repeat(HELP_COLUMN));
            width = HELP_COLUMN;
        } else if i > 0 {
            help.push(' ');
            width += 1;
        }
        help.push_str(word);
        width += word.len();
    }
    help
}

/// The pipeline's settings shared by every subcommand.
fn pipeline_options_help() -> String {
    ["solver", "levels", "window", "angleThresholdDeg", "surface"]
        .map(option_help)
        .join("\n")
}

pub fn extract_usage() -> String {
    format!(
        "Usage: isorig extract IN.obj [-o OUT.json] [options]

Extract the 22-joint skeleton of a human mesh and write it as JSON (format
isorig-skeleton, version 1; positions in the input's own frame and units).
The output is written whole or not at all.

Options:
  -o, --output PATH          output file (default: IN's stem + .skeleton.json,
                             beside IN); '-' writes to stdout
{}
{}
{ENDS_HELP}
      --dump DEBUG.json      also write the isolines and centrelines as JSON
  -q, --quiet                no summary line on stderr
  -h, --help                 this text

Exit status: 0 on success, 1 if the mesh could not be rigged (one line on
stderr says why), 2 for a usage error.
",
        option_help("method"),
        pipeline_options_help()
    )
}

pub fn rig_usage() -> String {
    format!(
        "Usage: isorig rig IN.obj [-o OUT.glb] [options]

Extract the skeleton of a human mesh, compute skin weights (geodesic voxel
binding, at most 4 joints per vertex) and write a rigged binary glTF 2.0 file:
the mesh in the input's frame and units, its texture coordinates if it has
any, and the joint hierarchy. With --bones vrm the file is VRM 1.0 (.vrm): in
metres, +Y up, facing +Z, feet on y = 0, its arms and legs turned to VRM's
T-pose. The output is written whole or not at all.

Options:
  -o, --output PATH          output file (default: IN's stem + .glb, or .vrm
                             with --bones vrm, beside IN); '-' writes to stdout
      --bones NAMES          canonical | mixamo | vrm (default canonical)
{}
{}
{}
{ENDS_HELP}
  -q, --quiet                no summary line on stderr
  -h, --help                 this text

Exit status: 0 on success, 1 if the mesh could not be rigged (one line on
stderr says why), 2 for a usage error.
",
        option_help("voxels"),
        option_help("method"),
        pipeline_options_help()
    )
}

pub fn eval_usage() -> String {
    format!(
        "Usage: isorig eval [DIR] [options]

Run every pose of a bench folder (DIR/MODEL/POSE.obj with POSE.json beside it;
default DIR: ../shared/bench) through each method and score it: error =
|predicted - true| / height x 100 (% of height) per canonical joint; a missing
joint or a failed pose is a miss, counted apart.

Options:
      --methods LIST         comma-separated, first one gets the per-model table
                             (default isorig,paper,circularity,perimeter)
      --model NAME           only this model folder
      --json                 print the whole report as one JSON object
      --out-dir DIR          write each predicted skeleton as
                             DIR/METHOD/MODEL__POSE.skeleton.json
      --ends-from-truth      mark each pose's head, hands and feet where its
                             ground truth has them (as a person would with
                             --ends): scores the joints' placement apart from
                             the naming of the ends
{}
  -q, --quiet                no progress lines on stderr
  -h, --help                 this text
",
        pipeline_options_help()
    )
}

/// Splits `--flag=value` and hands out values.
struct Cursor {
    args: std::vec::IntoIter<OsString>,
    /// The value after `=` of the flag just read, if any.
    inline: Option<String>,
}

impl Cursor {
    fn value(&mut self, flag: &str) -> Result<OsString, UsageError> {
        if let Some(v) = self.inline.take() {
            return Ok(v.into());
        }
        self.args
            .next()
            .ok_or_else(|| UsageError(format!("{flag} needs a value")))
    }

    fn str_value(&mut self, flag: &str) -> Result<String, UsageError> {
        self.value(flag)?
            .into_string()
            .map_err(|_| UsageError(format!("the value of {flag} is not valid text")))
    }
}

/// One argument: a flag (with `=value` split off) or a positional.
enum Arg {
    Flag(String),
    Positional(OsString),
}

fn next_arg(c: &mut Cursor, flags_done: &mut bool) -> Result<Option<Arg>, UsageError> {
    if let Some(v) = c.inline.take() {
        return Err(UsageError(format!("unexpected value '{v}'")));
    }
    loop {
        let Some(raw) = c.args.next() else {
            return Ok(None);
        };
        if *flags_done {
            return Ok(Some(Arg::Positional(raw)));
        }
        let Some(s) = raw.to_str() else {
            return Ok(Some(Arg::Positional(raw)));
        };
        if s == "--" {
            *flags_done = true;
            continue;
        }
        if s.len() > 1 && s.starts_with('-') {
            if let Some((name, value)) = s.split_once('=') {
                c.inline = Some(value.to_string());
                return Ok(Some(Arg::Flag(name.to_string())));
            }
            return Ok(Some(Arg::Flag(s.to_string())));
        }
        return Ok(Some(Arg::Positional(raw)));
    }
}

/// A setting of the core's table given as a flag. Returns false if `flag`
/// is not one of the extraction's.
fn pipeline_flag(c: &mut Cursor, flag: &str, o: &mut Options) -> Result<bool, UsageError> {
    if !OptionSpec::find(flag).is_some_and(|s| s.flag == flag && s.applies_to_extraction()) {
        return Ok(false);
    }
    let value = c.str_value(flag)?;
    o.set(flag, &value).map_err(|e| UsageError(e.to_string()))?;
    Ok(true)
}

/// `--ends`: the head top, hand tips and toe tips a person marked.
fn ends_value(c: &mut Cursor, flag: &str) -> Result<GivenEnds, UsageError> {
    c.str_value(flag)?
        .parse()
        .map_err(|e: isorig_core::Error| UsageError(format!("{flag}: {e}")))
}

/// The `--ends` line of the help.
const ENDS_HELP: &str = "      --ends HEAD;HAND;HAND;FOOT;FOOT
                             the head top, both hand tips and both toe tips,
                             each x,y,z in the input's frame (either hand or
                             foot first), for a figure whose ends come out
                             wrong: they are taken as given, not searched for
      --swap-sides           left and right the other way round (each _l joint
                             takes its _r twin's place), for a figure whose
                             sides come out wrong: the warning \"its left and
                             right may be swapped\"";

fn unknown(flag: &str, command: &str) -> UsageError {
    UsageError(format!(
        "unknown option '{flag}' for '{command}' (see 'isorig {command} --help')"
    ))
}

/// Parse the arguments after the program name.
pub fn parse(args: Vec<OsString>) -> Result<Command, UsageError> {
    let mut c = Cursor {
        args: args.into_iter(),
        inline: None,
    };
    let mut flags_done = false;
    let command = match next_arg(&mut c, &mut flags_done)? {
        None => return Err(UsageError("no command given (try 'isorig --help')".into())),
        Some(Arg::Flag(f)) => match f.as_str() {
            "-h" | "--help" => return Ok(Command::Help(main_usage())),
            "-V" | "--version" => return Ok(Command::Version),
            _ => {
                return Err(UsageError(format!(
                    "unknown option '{f}' (try 'isorig --help')"
                )))
            }
        },
        Some(Arg::Positional(p)) => p.to_string_lossy().into_owned(),
    };
    match command.as_str() {
        "extract" => parse_extract(c),
        "eval" => parse_eval(c),
        "rig" => parse_rig(c),
        "help" => Ok(Command::Help(main_usage())),
        other => Err(UsageError(format!(
            "unknown command '{other}' (expected extract, rig or eval)"
        ))),
    }
}

fn parse_extract(mut c: Cursor) -> Result<Command, UsageError> {
    let mut flags_done = false;
    let mut input: Option<PathBuf> = None;
    let mut output = None;
    let mut dump = None;
    let mut options = Options::default();
    let mut quiet = false;
    while let Some(arg) = next_arg(&mut c, &mut flags_done)? {
        match arg {
            Arg::Positional(p) => {
                if input.is_some() {
                    return Err(UsageError(format!(
                        "extract takes one input file; '{}' is one too many",
                        p.to_string_lossy()
                    )));
                }
                input = Some(PathBuf::from(p));
            }
            Arg::Flag(f) => match f.as_str() {
                "-h" | "--help" => return Ok(Command::Help(extract_usage())),
                "-o" | "--output" => {
                    let v = c.value(&f)?;
                    output = Some(if v == "-" {
                        Output::Stdout
                    } else {
                        Output::File(PathBuf::from(v))
                    });
                }
                "--dump" => dump = Some(PathBuf::from(c.value(&f)?)),
                "--ends" => options.ends = Some(ends_value(&mut c, &f)?),
                "--swap-sides" => options.swap_sides = true,
                "-q" | "--quiet" => quiet = true,
                _ => {
                    if !pipeline_flag(&mut c, &f, &mut options)? {
                        return Err(unknown(&f, "extract"));
                    }
                }
            },
        }
    }
    let input = input
        .ok_or_else(|| UsageError("extract needs an input file: isorig extract IN.obj".into()))?;
    options.keep_debug = dump.is_some();
    Ok(Command::Extract(ExtractArgs {
        input,
        output,
        dump,
        options,
        quiet,
    }))
}

fn parse_rig(mut c: Cursor) -> Result<Command, UsageError> {
    let mut flags_done = false;
    let mut input: Option<PathBuf> = None;
    let mut output = None;
    let mut options = Options::default();
    let mut quiet = false;
    while let Some(arg) = next_arg(&mut c, &mut flags_done)? {
        match arg {
            Arg::Positional(p) => {
                if input.is_some() {
                    return Err(UsageError(format!(
                        "rig takes one input file; '{}' is one too many",
                        p.to_string_lossy()
                    )));
                }
                input = Some(PathBuf::from(p));
            }
            Arg::Flag(f) => match f.as_str() {
                "-h" | "--help" => return Ok(Command::Help(rig_usage())),
                "-o" | "--output" => {
                    let v = c.value(&f)?;
                    output = Some(if v == "-" {
                        Output::Stdout
                    } else {
                        Output::File(PathBuf::from(v))
                    });
                }
                "--bones" | "--voxels" => {
                    let value = c.str_value(&f)?;
                    options
                        .set(&f, &value)
                        .map_err(|e| UsageError(e.to_string()))?;
                }
                "--ends" => options.ends = Some(ends_value(&mut c, &f)?),
                "--swap-sides" => options.swap_sides = true,
                "-q" | "--quiet" => quiet = true,
                _ => {
                    if !pipeline_flag(&mut c, &f, &mut options)? {
                        return Err(unknown(&f, "rig"));
                    }
                }
            },
        }
    }
    let input =
        input.ok_or_else(|| UsageError("rig needs an input file: isorig rig IN.obj".into()))?;
    Ok(Command::Rig(RigArgs {
        input,
        output,
        options,
        quiet,
    }))
}

fn parse_eval(mut c: Cursor) -> Result<Command, UsageError> {
    let mut flags_done = false;
    let mut dir: Option<PathBuf> = None;
    let mut methods = ALL_METHODS.to_vec();
    let mut model = None;
    let mut json = false;
    let mut out_dir = None;
    let mut ends_from_truth = false;
    let mut options = Options::default();
    let mut quiet = false;
    while let Some(arg) = next_arg(&mut c, &mut flags_done)? {
        match arg {
            Arg::Positional(p) => {
                if dir.is_some() {
                    return Err(UsageError(format!(
                        "eval takes one folder; '{}' is one too many",
                        p.to_string_lossy()
                    )));
                }
                dir = Some(PathBuf::from(p));
            }
            Arg::Flag(f) => match f.as_str() {
                "-h" | "--help" => return Ok(Command::Help(eval_usage())),
                "--methods" | "--method" => methods = parse_methods(&c.str_value(&f)?)?,
                "--model" => model = Some(c.str_value(&f)?),
                "--json" => json = true,
                "--out-dir" => out_dir = Some(PathBuf::from(c.value(&f)?)),
                "--ends-from-truth" => ends_from_truth = true,
                "-q" | "--quiet" => quiet = true,
                _ => {
                    if !pipeline_flag(&mut c, &f, &mut options)? {
                        return Err(unknown(&f, "eval"));
                    }
                }
            },
        }
    }
    Ok(Command::Eval(EvalArgs {
        dir,
        methods,
        model,
        json,
        out_dir,
        options,
        quiet,
        ends_from_truth,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use isorig_core::gltf::BoneNames;
    use isorig_core::options::SurfaceMode;

    fn parse_strs(args: &[&str]) -> Result<Command, UsageError> {
        parse(args.iter().map(OsString::from).collect())
    }

    #[test]
    fn extract_with_flags_in_both_spellings() {
        let Ok(Command::Extract(a)) = parse_strs(&[
            "extract",
            "m.obj",
            "-o",
            "-",
            "--levels=80",
            "--window",
            "3",
            "--method",
            "perimeter",
            "--geodesic=dijkstra",
            "--angle-threshold",
            "150.5",
            "--dump",
            "d.json",
            "--surface",
            "proxy",
        ]) else {
            panic!("should parse");
        };
        assert_eq!(a.options.surface, SurfaceMode::Proxy);
        assert_eq!(a.input, PathBuf::from("m.obj"));
        assert_eq!(a.output, Some(Output::Stdout));
        assert_eq!(a.options.levels, 80);
        assert_eq!(a.options.window, 3);
        assert_eq!(a.options.method, Method::Perimeter);
        assert_eq!(a.options.solver, GeodesicSolver::Dijkstra);
        assert_eq!(a.options.angle_threshold_deg, 150.5);
        assert!(a.options.keep_debug);
    }

    #[test]
    fn usage_errors() {
        assert!(parse_strs(&[]).is_err());
        assert!(parse_strs(&["frobnicate"]).is_err());
        assert!(parse_strs(&["extract"]).is_err());
        assert!(parse_strs(&["extract", "a.obj", "b.obj"]).is_err());
        assert!(parse_strs(&["extract", "a.obj", "--bogus"]).is_err());
        assert!(parse_strs(&["extract", "a.obj", "--levels", "0"]).is_err());
        assert!(parse_strs(&["extract", "a.obj", "--levels"]).is_err());
        assert!(parse_strs(&["extract", "a.obj", "--angle-threshold", "nan"]).is_err());
        assert!(parse_strs(&["extract", "a.obj", "--quiet=yes"]).is_err());
        assert!(parse_strs(&["eval", "--methods", "paper,nope"]).is_err());
        assert!(parse_strs(&["eval", "--surface", "voxels"]).is_err());
    }

    #[test]
    fn eval_methods_keep_order_and_drop_repeats() {
        let Ok(Command::Eval(a)) =
            parse_strs(&["eval", "bench", "--methods", "perimeter,paper,perimeter"])
        else {
            panic!("should parse");
        };
        assert_eq!(a.methods, vec![Method::Perimeter, Method::Paper]);
        assert_eq!(a.dir, Some(PathBuf::from("bench")));
    }

    #[test]
    fn rig_takes_bone_names_voxels_and_the_pipeline_flags() {
        let Ok(Command::Rig(a)) = parse_strs(&[
            "rig",
            "m.obj",
            "--bones=mixamo",
            "--voxels",
            "64",
            "--levels",
            "90",
            "-o",
            "x.glb",
        ]) else {
            panic!("should parse");
        };
        assert_eq!(a.options.bones, BoneNames::Mixamo);
        assert_eq!(a.options.skin.resolution, 64);
        assert_eq!(a.options.levels, 90);
        assert_eq!(a.output, Some(Output::File(PathBuf::from("x.glb"))));
        assert!(parse_strs(&["rig"]).is_err());
        assert!(parse_strs(&["rig", "m.obj", "--bones", "unreal"]).is_err());
        assert!(parse_strs(&["rig", "m.obj", "--dump", "d.json"]).is_err());
    }

    #[test]
    fn marked_ends_are_five_points() {
        let ends = "0,1.7,0; 0.8,1.4,0;-0.8,1.4,0;0.1,0,0.1;-0.1,0,0.1";
        let Ok(Command::Rig(a)) = parse_strs(&["rig", "m.obj", "--ends", ends]) else {
            panic!("should parse");
        };
        let given = a.options.ends.unwrap();
        assert_eq!(given.head.to_array(), [0.0, 1.7, 0.0]);
        assert_eq!(given.feet[1].to_array(), [-0.1, 0.0, 0.1]);
        let four = parse_strs(&["extract", "m.obj", "--ends=0,1,0;1,1,0;2,1,0;3,1,0"]);
        let Err(UsageError(e)) = four else {
            panic!("four points taken");
        };
        assert!(e.starts_with("--ends: ") && e.contains("not 12"), "{e}");
        assert!(parse_strs(&["extract", "m.obj", "--ends", "a,b,c"]).is_err());
    }

    #[test]
    fn double_dash_makes_a_dash_name_a_file() {
        let Ok(Command::Extract(a)) = parse_strs(&["extract", "--", "-odd.obj"]) else {
            panic!("should parse");
        };
        assert_eq!(a.input, PathBuf::from("-odd.obj"));
    }
}
