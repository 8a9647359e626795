//! Seeded random mutations of OBJ files through the reader and the whole
//! pipeline: every input is rigged or refused with an error, never a panic.
//! The normal run tries a few hundred; the ignored one runs for a while
//! (`ISORIG_FUZZ_SECONDS`, 1800 unless told; `ISORIG_FUZZ_SEED`) and
//! reports what it saw:
//!
//! ```text
//! ISORIG_FUZZ_SECONDS=1800 cargo test --release -p isorig-core --test fuzz -- --ignored --nocapture
//! ```

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

use isorig_core::input::{load_obj, parse_obj, parse_obj_with_uvs, LoadLimits};
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::{Input, Options};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

/// A small deterministic generator (no dependency for a test's dice).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// The files the mutations start from: figures the pipeline rigs, whole and
/// in pieces, and small files using every statement the reader knows.
fn seeds() -> Vec<Vec<u8>> {
    let t = mannequin::build(&Pose::named(PoseName::T), 0.05);
    let a = mannequin::build_in_pieces(&Pose::named(PoseName::A), 0.05);
    let small =
        "# small\r\nmtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1 0.5 0.5 0.5\n\
        vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\no one\nusemtl m\ns off\nf 1/1/1 2/2/1 3/3/1 4/1/1\n\
        g two\nf -1/-1 -2/-2 -3/-3 \\\n 5/2\nl 1 2\np 3\n";
    vec![
        t.mesh.to_obj().into_bytes(),
        a.mesh.to_obj().into_bytes(),
        small.as_bytes().to_vec(),
    ]
}

/// Words and bytes that reach the reader's corners.
const SPICE: &[&[u8]] = &[
    b" nan",
    b" inf",
    b" -inf",
    b" -0",
    b" 1e38",
    b" 3e38",
    b" 1e39",
    b" 1e-38",
    b" 1e-45",
    b" 1e7",
    b" 99999999999",
    b" -99999999999",
    b" -1",
    b" 0",
    b" 1",
    b"/",
    b"//",
    b"/1/",
    b"#",
    b"\\\n",
    b"\\",
    b"\r",
    b"\n",
    b"\r\n",
    b"\t",
    b"\x0c",
    b"f ",
    b"v ",
    b"vt ",
    b"g x\n",
    b"o\n",
    b"\xEF\xBB\xBF",
    b"\xe9",
    b"\xff\xfe",
    b"\0",
    b"f 1 2 3\n",
    b"v 0 0 0\n",
    b"f 1 -1 2 -2 3\n",
    b"usemtl\n",
    b"\xc3\xa9",
    b" 1.#QNAN",
    b"e",
    b".",
    b"+",
    b"-",
];

/// `bytes` changed by one to eight random mutations (one in half the
/// inputs, two in a quarter, ...: most inputs stay close to a file that
/// rigs, and reach the later stages).
fn mutate(bytes: &[u8], rng: &mut Lcg) -> Vec<u8> {
    let mut out = bytes.to_vec();
    let count = 1 + (rng.next() | 1 << 7).trailing_zeros();
    for _ in 0..count {
        let at = rng.below(out.len() + 1);
        match rng.below(10) {
            0 => {
                if at < out.len() {
                    out[at] = rng.next() as u8;
                }
            }
            1 | 2 => {
                let spice = SPICE[rng.below(SPICE.len())];
                out.splice(at..at, spice.iter().copied());
            }
            3 => {
                let end = (at + 1 + rng.below(64)).min(out.len());
                out.drain(at.min(end)..end);
            }
            4 => {
                let (start, end) = line_around(&out, at);
                let line = out[start..end].to_vec();
                let to = rng.below(out.len() + 1);
                out.splice(to..to, line);
            }
            5 => out.truncate(at),
            6 => {
                // A number swapped for an extreme one.
                let (start, end) = word_around(&out, at);
                let spice = SPICE[rng.below(12)];
                out.splice(start..end, spice[1..].iter().copied());
            }
            7 => {
                // Every vertex scaled or moved: sizes and offsets the
                // pipeline must handle or refuse.
                let factor = 10f64.powi(rng.below(31) as i32 - 15);
                let shift = [0.0, 1e4, 1e7, -3e12][rng.below(4)];
                out = transformed(&out, |x| x * factor + shift);
            }
            8 => {
                // One long polygon over the first vertices.
                let corners = 3 + rng.below(20_000);
                let mut line = b"\nf".to_vec();
                for i in 0..corners {
                    line.extend_from_slice(format!(" {}", i % 4 + 1).as_bytes());
                }
                line.push(b'\n');
                out.splice(at..at, line);
            }
            _ => {
                let (a, b) = (
                    line_around(&out, at),
                    line_around(&out, rng.below(out.len() + 1)),
                );
                if a.1 <= b.0 {
                    let second = out[b.0..b.1].to_vec();
                    let first = out[a.0..a.1].to_vec();
                    out.splice(b.0..b.1, first);
                    out.splice(a.0..a.1, second);
                }
            }
        }
    }
    out
}

fn line_around(bytes: &[u8], at: usize) -> (usize, usize) {
    let at = at.min(bytes.len());
    let start = bytes[..at]
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let end = bytes[at..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |i| at + i + 1);
    (start, end)
}

fn word_around(bytes: &[u8], at: usize) -> (usize, usize) {
    let at = at.min(bytes.len());
    let blank = |b: &u8| b.is_ascii_whitespace();
    let start = bytes[..at].iter().rposition(blank).map_or(0, |i| i + 1);
    let end = bytes[at..]
        .iter()
        .position(blank)
        .map_or(bytes.len(), |i| at + i);
    (start, end)
}

/// The file with `f` applied to each coordinate of its `v` lines.
fn transformed(bytes: &[u8], f: impl Fn(f64) -> f64) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes);
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        match line.strip_prefix("v ") {
            Some(rest) => {
                let words: Vec<String> = rest
                    .split_whitespace()
                    .map(|w| w.parse::<f64>().map_or(w.to_string(), |x| f(x).to_string()))
                    .collect();
                out += &format!("v {}\n", words.join(" "));
            }
            None => out += line,
        }
    }
    out.into_bytes()
}

/// What a run saw.
#[derive(Default)]
struct Tally {
    inputs: usize,
    rigged: usize,
    outcomes: BTreeMap<String, usize>,
    panics: Vec<Vec<u8>>,
    slowest: (Duration, Vec<u8>),
}

impl Tally {
    /// Read `bytes`; with `pipeline`, extract its skeleton, and with `rig`
    /// its GLB too.
    fn run(&mut self, bytes: Vec<u8>, pipeline: bool, rig: bool) {
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let limits = LoadLimits::default();
            let plain = parse_obj(&bytes, limits);
            let with_uvs = parse_obj_with_uvs(&bytes, limits);
            assert_eq!(plain, with_uvs.map(|(mesh, _)| mesh), "UVs change nothing");
            let loaded = load_obj(&bytes, limits).map(|_| ());
            if !pipeline || loaded.is_err() {
                return loaded.err().map(|e| kind(&e));
            }
            let options = Options {
                keep_debug: false,
                ..Options::default()
            };
            let result = if rig {
                isorig_core::rig(Input::Obj(&bytes), &options).map(|_| ())
            } else {
                isorig_core::extract(Input::Obj(&bytes), &options).map(|_| ())
            };
            result.err().map(|e| kind(&e))
        }));
        let took = start.elapsed();
        self.inputs += 1;
        match outcome {
            Ok(None) => self.rigged += 1,
            Ok(Some(kind)) => *self.outcomes.entry(kind).or_default() += 1,
            Err(_) => self.panics.push(bytes.clone()),
        }
        if took > self.slowest.0 {
            self.slowest = (took, bytes);
        }
    }
}

/// The error's variant, for the tally.
fn kind(e: &isorig_core::Error) -> String {
    let debug = format!("{e:?}");
    debug
        .split(|c: char| !c.is_alphanumeric())
        .next()
        .unwrap_or("")
        .to_string()
}

/// Peak resident memory of this process, in MB (Linux; 0 elsewhere).
fn peak_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

fn save(name: &str, bytes: &[u8]) -> String {
    let path = std::env::temp_dir().join(name);
    std::fs::write(&path, bytes).unwrap();
    path.display().to_string()
}

#[test]
fn mutated_files_are_read_or_refused_without_a_panic() {
    let seeds = seeds();
    let mut rng = Lcg(2024);
    let mut tally = Tally::default();
    for i in 0..400 {
        let seed = &seeds[i % seeds.len()];
        // Through the pipeline one in twenty (it takes a tenth of a second
        // on the figures); all through the reader.
        tally.run(mutate(seed, &mut rng), i % 20 == 0, i % 40 == 0);
    }
    for (i, bytes) in tally.panics.iter().enumerate() {
        eprintln!(
            "panicked: {}",
            save(&format!("isorig-fuzz-panic-{i}.obj"), bytes)
        );
    }
    assert!(
        tally.panics.is_empty(),
        "{} inputs panicked",
        tally.panics.len()
    );
    assert!(
        tally.rigged > 0 && tally.outcomes.len() > 3,
        "{:?}",
        tally.outcomes
    );
}

#[test]
#[ignore]
fn mutated_files_for_a_while() {
    let seconds: u64 = std::env::var("ISORIG_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1800);
    let seed: u64 = std::env::var("ISORIG_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(7);
    let seeds = seeds();
    let mut rng = Lcg(seed);
    let mut tally = Tally::default();
    let start = Instant::now();
    let mut i = 0usize;
    while start.elapsed() < Duration::from_secs(seconds) {
        let bytes = mutate(&seeds[i % seeds.len()], &mut rng);
        tally.run(bytes, true, i % 8 == 0);
        i += 1;
        if i % 500 == 0 {
            eprintln!(
                "{i} inputs, {} rigged, {} panics, slowest {:.2} s, peak {:.0} MB",
                tally.rigged,
                tally.panics.len(),
                tally.slowest.0.as_secs_f64(),
                peak_mb()
            );
        }
    }
    eprintln!(
        "{} inputs in {:.0} s: {} rigged, refused {:?}; {} panics; slowest {:.2} s ({}); peak resident {:.0} MB",
        tally.inputs,
        start.elapsed().as_secs_f64(),
        tally.rigged,
        tally.outcomes,
        tally.panics.len(),
        tally.slowest.0.as_secs_f64(),
        save("isorig-fuzz-slowest.obj", &tally.slowest.1),
        peak_mb()
    );
    for (i, bytes) in tally.panics.iter().enumerate() {
        eprintln!(
            "panicked: {}",
            save(&format!("isorig-fuzz-panic-{i}.obj"), bytes)
        );
    }
    assert!(tally.panics.is_empty());
}
