//! Structure-aware fuzzing of the input parsers (robot descriptions,
//! scenarios, studies) and of the `dynamics` command's vectors: the shipped
//! files, mutated line by line and token by token (numbers swapped for
//! extremes, lines dropped, doubled or re-indented, brackets and bytes
//! inserted, text cut), must be accepted or refused with an error, never
//! panic or hang.
//!
//! The suite runs a short smoke run. The long run:
//! `SPACEARM_FUZZ_CASES=1000000 cargo test --release --test fuzz_inputs -- --nocapture`
//! (cases per target; it prints the count and every crash).

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::backend::Backend;
use spacearm::runtime::RobotDescription;
use spacearm::runtime::scenario::Scenario;
use spacearm::runtime::study::Study;

use common::workspace;

fn cases() -> usize {
    std::env::var("SPACEARM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
}

/// Values that break careless code: extremes, non-numbers, odd spellings.
const NASTY: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "1e999",
    ".nan",
    ".inf",
    "-.inf",
    "NaN",
    "inf",
    "18446744073709551615",
    "-9223372036854775808",
    "4294967297",
    "1e20",
    "pi/0",
    "0deg",
    "1e9deg",
    "3*pi/4",
    "\"\"",
    "~",
    "null",
    "[]",
    "{}",
    "[1, 2",
    "{a: 1",
    "*alias",
    "&anchor x",
    "!!binary AAAA",
    "'x'",
    "yes",
    "0x10",
    "1_000",
    "--- ",
    "? ",
    "- ",
    "\t",
    "\u{feff}",
    "é",
    "\u{0}",
];

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let i = rng.random_range(0..lines.len());
    match rng.random_range(0..9) {
        // A number (or a word) becomes a nasty value.
        0 | 1 => {
            let line = &lines[i];
            let spans: Vec<(usize, usize)> = token_spans(line);
            if let Some(&(a, b)) = spans.choose(rng) {
                let v = NASTY.choose(rng).unwrap();
                lines[i] = format!("{}{}{}", &line[..a], v, &line[b..]);
            }
        }
        2 => {
            lines.remove(i);
        }
        3 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        4 => {
            let indent = [" ", "  ", "    ", "\t"].choose(rng).unwrap();
            lines[i] = if rng.random_bool(0.5) {
                format!("{indent}{}", lines[i])
            } else {
                lines[i].trim_start().to_string()
            };
        }
        5 => {
            let j = rng.random_range(0..lines.len());
            lines.swap(i, j);
        }
        6 => {
            let junk = ["[", "{", "]", "}", ":", "- ", "#", "\"", "'", "&a", "*a", "<<: *a"];
            let line = &lines[i];
            let at = line.char_indices().map(|(k, _)| k).collect::<Vec<_>>();
            let k = at.choose(rng).copied().unwrap_or(0);
            lines[i] = format!("{}{}{}", &line[..k], junk.choose(rng).unwrap(), &line[k..]);
        }
        7 => {
            // Cut the text at a random byte (on a char boundary).
            let joined = lines.join("\n");
            let mut cut = rng.random_range(0..=joined.len());
            while !joined.is_char_boundary(cut) {
                cut -= 1;
            }
            return joined[..cut].to_string();
        }
        _ => {
            let line = lines[i].clone();
            let long = format!("{}{}", line, "x".repeat(rng.random_range(0..5000)));
            lines[i] = long;
        }
    }
    lines.join("\n") + "\n"
}

/// Byte spans of the values in a YAML line (after `: `, list items, numbers).
fn token_spans(line: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let bytes = line.as_bytes();
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k].is_ascii_digit() || bytes[k] == b'-' || bytes[k] == b'.' || bytes[k].is_ascii_alphabetic() {
            let start = k;
            while k < bytes.len() && !b" ,[]{}:#\"'".contains(&bytes[k]) {
                k += 1;
            }
            spans.push((start, k));
        } else {
            k += 1;
        }
    }
    spans
}

/// Runs `target` on `n` mutants (1 to 4 mutations each) of each seed text;
/// returns the panics, with the input that caused each.
fn fuzz(name: &str, seeds: &[String], n: usize, target: &dyn Fn(&str)) -> Vec<String> {
    let mut rng = ChaCha8Rng::seed_from_u64(fnv(name));
    let mut crashes = Vec::new();
    let start = Instant::now();
    for case in 0..n {
        let mut text = seeds[case % seeds.len()].clone();
        for _ in 0..rng.random_range(1..=4) {
            text = mutate(&text, &mut rng);
        }
        if catch_unwind(AssertUnwindSafe(|| target(&text))).is_err() {
            crashes.push(text);
        }
    }
    eprintln!(
        "{name}: {n} cases in {:.1} s, {} crashes",
        start.elapsed().as_secs_f64(),
        crashes.len()
    );
    crashes
}

fn fnv(s: &str) -> u64 {
    s.bytes()
        .fold(0xcbf29ce484222325, |h, b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

fn files(dir: &str) -> Vec<String> {
    let mut paths: Vec<_> = std::fs::read_dir(workspace().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    paths.sort();
    paths.iter().map(|p| std::fs::read_to_string(p).unwrap()).collect()
}

fn report(crashes: Vec<String>) {
    if let Some(first) = crashes.first() {
        let shown: String = first.chars().take(3000).collect();
        panic!("{} crash(es); the first input:\n{shown}", crashes.len());
    }
}

#[test]
fn robot_descriptions() {
    let seeds = files("robots");
    report(fuzz("robot", &seeds, cases(), &|t| {
        let _ = RobotDescription::from_yaml(t, "fuzz.yaml");
    }));
}

#[test]
fn scenarios() {
    let seeds = files("scenarios");
    let dir = workspace().join("scenarios");
    report(fuzz("scenario", &seeds, cases(), &|t| {
        let _ = Scenario::from_yaml(t, "fuzz.yaml", &dir);
    }));
}

#[test]
fn studies() {
    let seeds = vec![std::fs::read_to_string(workspace().join("scenarios/capture_study.yaml")).unwrap()];
    let dir = workspace().join("scenarios");
    report(fuzz("study", &seeds, cases(), &|t| {
        let _ = Study::from_text(t, "fuzz.yaml", &dir);
    }));
}

#[test]
fn dynamics_vectors() {
    let desc = RobotDescription::from_file(workspace().join("robots/one_arm_6dof.yaml")).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let values = [
        "0", "1", "-3.2", "1e200", "-1e200", "1e308", "nan", "inf", "", " 1 ", "1,2", "0x1", "1e-320", "é",
    ];
    let mut crashes = Vec::new();
    let n = cases();
    for _ in 0..n {
        let mut vector = |len: usize| -> Option<Vec<String>> {
            let len = match rng.random_range(0..4) {
                0 => len,
                1 => rng.random_range(0..20),
                _ => len,
            };
            rng.random_bool(0.9)
                .then(|| (0..len).map(|_| values.choose(&mut rng).unwrap().to_string()).collect())
        };
        let (q, eta) = (vector(6), vector(12));
        let backend = if rng.random_bool(0.5) {
            Backend::Generated
        } else {
            Backend::Generic
        };
        let call = || spacearm::cli::json_at(&desc, backend, q.clone(), eta.clone());
        if catch_unwind(AssertUnwindSafe(call)).is_err() {
            crashes.push(format!("q = {q:?}, eta = {eta:?}"));
        }
    }
    eprintln!("dynamics vectors: {n} cases, {} crashes", crashes.len());
    report(crashes);
}
