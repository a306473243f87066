//! A fuzz harness on the stable toolchain: seeded mutation of a small corpus, every target of
//! `spherical_laguerre::internal::TARGETS` in turn, for a given time.
//!
//! ```sh
//! scripts/fuzz 600                       # all targets, ten minutes in all
//! cargo run --release --features fuzz --example fuzz -- 60 --seed 7 --target csv
//! cargo run --release --features fuzz --example fuzz -- --replay fuzz/artifacts/csv/FILE
//! ```
//!
//! Seeds come from `fuzz/corpus/<target>/`; an input whose signature (what the target says it
//! exercised) is new joins the corpus in memory. A failed check, a panic or a case slower than
//! `SLOW` is written to `fuzz/artifacts/<target>/` (once per kind of failure) and printed; the
//! exit code is 1 when anything failed. The same seed and time give the same inputs, in the
//! same order, as far as the time allows (the time slices make the count vary).

mod mutate;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spherical_laguerre::internal::{Target, TARGETS};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A case slower than this is reported (a hang, or cost far beyond its size).
const SLOW: Duration = Duration::from_secs(5);

/// How long each target runs before the next one's turn.
const SLICE: Duration = Duration::from_millis(250);

/// The message of the last panic, recorded by the hook instead of printed.
static PANIC: Mutex<Option<String>> = Mutex::new(None);

struct Options {
    seconds: f64,
    seed: u64,
    targets: Vec<Target>,
    replay: Vec<PathBuf>,
    root: PathBuf,
}

fn usage() -> ! {
    eprintln!(
        "usage: fuzz [SECONDS] [--seed S] [--target csv|geojson|construction]... \
         [--replay FILE...]"
    );
    std::process::exit(2)
}

fn options() -> Options {
    let mut o = Options {
        seconds: 60.0,
        seed: 1,
        targets: Vec::new(),
        replay: Vec::new(),
        root: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz"),
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--seed" => {
                o.seed = args
                    .next()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or_else(|| usage())
            }
            "--target" => {
                let name = args.next().unwrap_or_else(|| usage());
                let t = TARGETS
                    .iter()
                    .find(|t| t.name == name)
                    .unwrap_or_else(|| usage());
                o.targets.push(*t);
            }
            "--replay" => o.replay.extend(args.by_ref().map(PathBuf::from)),
            s => o.seconds = s.parse().unwrap_or_else(|_| usage()),
        }
    }
    if o.targets.is_empty() {
        o.targets = TARGETS.to_vec();
    }
    o
}

/// What one run of a target gave.
enum Verdict {
    Passed(String),
    Failed(String),
    Panicked(String),
}

fn run(target: &Target, input: &[u8]) -> Verdict {
    match std::panic::catch_unwind(|| (target.check)(input)) {
        Ok(Ok(signature)) => Verdict::Passed(signature),
        Ok(Err(message)) => Verdict::Failed(message),
        Err(_) => {
            let message = PANIC.lock().unwrap_or_else(|e| e.into_inner()).take();
            Verdict::Panicked(message.unwrap_or_else(|| "a panic without a message".into()))
        }
    }
}

/// A failure's kind: its message without numbers, cut short (so that one bug is saved once).
fn kind(message: &str) -> String {
    message
        .chars()
        .filter(|c| !c.is_ascii_digit())
        .take(100)
        .collect()
}

/// A stable name for an input.
fn hash(input: &[u8]) -> String {
    let h = input.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    format!("{h:016x}")
}

fn read_corpus(dir: &Path) -> Vec<Vec<u8>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| entries.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    paths.sort();
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

/// One target's state during a run.
struct State {
    target: Target,
    corpus: Vec<Vec<u8>>,
    signatures: HashSet<String>,
    failures: HashSet<String>,
    cases: u64,
    slowest: Duration,
}

impl State {
    fn report(&mut self, root: &Path, input: &[u8], what: &str, message: &str) {
        if !self.failures.insert(kind(message)) {
            return;
        }
        let dir = root.join("artifacts").join(self.target.name);
        let path = dir.join(format!("{what}-{}", hash(input)));
        let saved = std::fs::create_dir_all(&dir)
            .and_then(|()| std::fs::write(&path, input))
            .map_or_else(
                |e| format!("not saved: {e}"),
                |()| path.display().to_string(),
            );
        println!("{} {what}: {message}\n  input: {saved}", self.target.name);
    }

    /// A fresh input or a mutant of a corpus entry, run and judged.
    fn step(&mut self, rng: &mut ChaCha8Rng, root: &Path) {
        let max_len = if self.target.text { 4096 } else { 512 };
        let input = match self.corpus.choose(rng) {
            Some(seed) if rng.gen_bool(0.9) => {
                mutate::mutate(rng, seed, &self.corpus, self.target.text, max_len)
            }
            _ => {
                let len = rng.gen_range(1..if self.target.text { 64 } else { 256 });
                let fresh: Vec<u8> = (0..len).map(|_| rng.gen()).collect();
                mutate::mutate(rng, &fresh, &self.corpus, self.target.text, max_len)
            }
        };
        let start = Instant::now();
        let verdict = run(&self.target, &input);
        let took = start.elapsed();
        self.cases += 1;
        self.slowest = self.slowest.max(took);
        match verdict {
            Verdict::Passed(signature) => {
                if self.signatures.insert(signature) {
                    self.corpus.push(input.clone());
                }
            }
            Verdict::Failed(message) => self.report(root, &input, "failure", &message),
            Verdict::Panicked(message) => self.report(root, &input, "panic", &message),
        }
        if took > SLOW {
            self.report(root, &input, "slow", &format!("{took:.1?} for one case"));
        }
    }
}

fn replay(o: &Options) -> bool {
    let mut ok = true;
    for path in &o.replay {
        let name = path
            .parent()
            .and_then(Path::file_name)
            .and_then(|n| n.to_str());
        let target = match (o.targets.as_slice(), name) {
            ([only], _) => *only,
            (_, Some(name)) => match TARGETS.iter().find(|t| t.name == name) {
                Some(t) => *t,
                None => {
                    eprintln!("{}: name the target with --target", path.display());
                    std::process::exit(2)
                }
            },
            _ => usage(),
        };
        let input = std::fs::read(path).unwrap_or_else(|e| {
            eprintln!("{}: {e}", path.display());
            std::process::exit(2)
        });
        match run(&target, &input) {
            Verdict::Passed(signature) => println!("{}: passed ({signature})", path.display()),
            Verdict::Failed(m) | Verdict::Panicked(m) => {
                println!("{}: FAILED: {m}", path.display());
                ok = false;
            }
        }
    }
    ok
}

fn main() {
    std::panic::set_hook(Box::new(|info| {
        *PANIC.lock().unwrap_or_else(|e| e.into_inner()) = Some(info.to_string());
    }));
    let o = options();
    if !o.replay.is_empty() {
        std::process::exit(if replay(&o) { 0 } else { 1 });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let mut states: Vec<State> = o
        .targets
        .iter()
        .map(|&target| State {
            target,
            corpus: read_corpus(&o.root.join("corpus").join(target.name)),
            signatures: HashSet::new(),
            failures: HashSet::new(),
            cases: 0,
            slowest: Duration::ZERO,
        })
        .collect();
    // The seeds' own signatures first, so that only new behaviour is kept.
    for s in &mut states {
        for seed in s.corpus.clone() {
            match run(&s.target, &seed) {
                Verdict::Passed(signature) => {
                    s.signatures.insert(signature);
                }
                Verdict::Failed(m) => s.report(&o.root, &seed, "failure", &m),
                Verdict::Panicked(m) => s.report(&o.root, &seed, "panic", &m),
            }
        }
    }
    // Equal time for every target, in slices.
    let deadline = Instant::now() + Duration::from_secs_f64(o.seconds);
    while Instant::now() < deadline {
        for s in &mut states {
            let slice = (Instant::now() + SLICE).min(deadline);
            while Instant::now() < slice {
                s.step(&mut rng, &o.root);
            }
        }
    }
    let mut failed = false;
    for s in &states {
        println!(
            "{}: {} cases, {} signatures, corpus {}, slowest case {:.2?}, {} kinds of failure",
            s.target.name,
            s.cases,
            s.signatures.len(),
            s.corpus.len(),
            s.slowest,
            s.failures.len()
        );
        failed |= !s.failures.is_empty();
    }
    std::process::exit(i32::from(failed));
}
