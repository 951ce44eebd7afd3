//! The loader never panics: random bytes, and real episode files mutated at
//! random (bytes and JSON values), either load or give an error.

use proptest::prelude::*;
use std::sync::{Arc, OnceLock};

use cobot::ai::{ModelKind, ModelParams};
use cobot::episode::{Episode, Header, HumanSpec, RecordingSession, parse};
use cobot::human::{HumanKind, HumanParams};
use cobot::shipped;
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;
use cobot::world::step;

/// A real episode with a model change, a pause and a restart.
fn sample() -> &'static [u8] {
    static SAMPLE: OnceLock<Vec<u8>> = OnceLock::new();
    SAMPLE.get_or_init(|| {
        let sl = shipped::find("03-split-the-work").unwrap();
        let solver = Arc::new(Solver::new(&shipped::load(sl).unwrap()));
        let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("episodes_fuzz");
        let _ = std::fs::remove_dir_all(&dir);
        let human = HumanSpec::Simulated { model: HumanKind::Boltzmann, params: HumanParams::default() };
        let h = Header::new(solver.level(), None, ModelKind::Goal, ModelParams::default(), human, 9, "2026-12-12T05:41:06Z".into());
        let mut rec = RecordingSession::create_in(&dir, solver.clone(), h).unwrap();
        let build = |model| Sim::build(solver.clone(), model, HumanKind::Boltzmann, &ModelParams::default(), &HumanParams::default(), 9);
        let mut sim = build(ModelKind::Goal);
        for _ in 0..4 {
            let p = sim.step(&mut untimed).unwrap();
            rec.step(p.action, &p.decision.explanation, 7).unwrap();
        }
        rec.pause().unwrap();
        rec.resume().unwrap();
        rec.restart().unwrap();
        // A real change of model, so that the sample has a model_change line.
        let mut sim = build(ModelKind::Replan);
        rec.set_model(ModelKind::Replan).unwrap();
        while let Some(p) = sim.step(&mut untimed) {
            rec.step(p.action, &p.decision.explanation, 7).unwrap();
        }
        let path = rec.path().to_path_buf();
        rec.finish().unwrap();
        let bytes = std::fs::read(path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        for kind in ["model_change", "pause", "resume", "restart"] {
            assert!(text.contains(&format!("\"event\":\"{kind}\"")), "the fuzz sample lacks a {kind} line");
        }
        bytes
    })
}

/// Whatever loads obeys the rules: every state follows from the one before.
fn assert_consistent(ep: &Episode) {
    for a in &ep.attempts {
        assert_eq!(a.states.len(), a.steps.len() + 1);
        for (k, s) in a.steps.iter().enumerate() {
            assert_eq!(step(&ep.level, &a.states[k], s.action()), a.states[k + 1]);
            assert_eq!(a.states[k + 1].hash64(), s.hash);
        }
    }
}

#[derive(Clone, Debug)]
enum ByteEdit {
    Flip(usize, u8),
    Delete(usize),
    Insert(usize, u8),
    Truncate(usize),
}

#[derive(Clone, Debug)]
enum Scalar {
    Int(i64),
    Big(u64),
    Float(f64),
    Str(String),
    Null,
    Bool(bool),
}

fn scalar() -> impl Strategy<Value = Scalar> {
    prop_oneof![
        (-5i64..300).prop_map(Scalar::Int),
        any::<u64>().prop_map(Scalar::Big),
        any::<f64>().prop_map(Scalar::Float),
        "[a-zA-Z_#.GRH\n]{0,12}".prop_map(Scalar::Str),
        Just(Scalar::Null),
        any::<bool>().prop_map(Scalar::Bool),
    ]
}

fn to_json(s: &Scalar) -> serde_json::Value {
    match s {
        Scalar::Int(i) => (*i).into(),
        Scalar::Big(u) => (*u).into(),
        Scalar::Float(f) => serde_json::Number::from_f64(*f).map_or(serde_json::Value::Null, serde_json::Value::Number),
        Scalar::Str(s) => s.clone().into(),
        Scalar::Null => serde_json::Value::Null,
        Scalar::Bool(b) => (*b).into(),
    }
}

/// Replaces the `pick`-th leaf (in depth-first order) of `v` by `with`.
fn replace_leaf(v: &mut serde_json::Value, pick: &mut usize, with: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Object(m) => m.values_mut().any(|c| replace_leaf(c, pick, with)),
        serde_json::Value::Array(a) => a.iter_mut().any(|c| replace_leaf(c, pick, with)),
        leaf => {
            if *pick == 0 {
                *leaf = with.clone();
                true
            } else {
                *pick -= 1;
                false
            }
        }
    }
}

fn byte_edit() -> impl Strategy<Value = ByteEdit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| ByteEdit::Flip(i, b)),
        any::<usize>().prop_map(ByteEdit::Delete),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| ByteEdit::Insert(i, b)),
        any::<usize>().prop_map(ByteEdit::Truncate),
    ]
}

fn mutate(bytes: &mut Vec<u8>, edits: Vec<ByteEdit>) {
    for e in edits {
        let n = bytes.len().max(1);
        match e {
            ByteEdit::Flip(i, b) => {
                if !bytes.is_empty() {
                    bytes[i % n] ^= b | 1;
                }
            }
            ByteEdit::Delete(i) => {
                if !bytes.is_empty() {
                    bytes.remove(i % n);
                }
            }
            ByteEdit::Insert(i, b) => bytes.insert(i % (bytes.len() + 1), b),
            ByteEdit::Truncate(i) => bytes.truncate(i % n),
        }
    }
}

#[test]
fn the_sample_loads_before_it_is_mutated() {
    let ep = parse(sample(), "sample.jsonl").unwrap();
    assert!(ep.is_complete());
    assert_eq!(ep.attempts.len(), 2);
    assert_consistent(&ep);
}

#[test]
fn edited_level_texts_reach_the_level_parser_without_panics() {
    let text = std::str::from_utf8(sample()).unwrap();
    let first = text.lines().next().unwrap();
    let level = serde_json::from_str::<serde_json::Value>(first).unwrap()["level"].as_str().unwrap().to_string();
    // Every prefix of the level text: most are invalid levels, none may panic.
    for cut in 0..=level.len() {
        let Some(part) = level.get(..cut) else { continue };
        let mut h: serde_json::Value = serde_json::from_str(first).unwrap();
        h["level"] = part.into();
        h["level_hash"] = format!("{:016x}", cobot::level::level_hash(part)).into();
        let file = format!("{}\n", serde_json::to_string(&h).unwrap());
        match parse(file.as_bytes(), "cut-level.jsonl") {
            Ok(ep) => assert_eq!(ep.level.source, part),
            Err(e) => assert!(e.to_string().starts_with("cut-level.jsonl:1: the embedded level is invalid"), "{e}"),
        }
    }
}

/// The hostile corpus of `tests/fixtures/hostile/`: each file and what the
/// loader must make of it (`Ok` for a file that loads, else the error's start).
const HOSTILE: [(&str, Result<(), &str>); 9] = [
    ("bom.jsonl", Ok(())),
    ("escape-name.jsonl", Ok(())),
    ("forged-c.jsonl", Ok(())),
    ("forged-t-star.jsonl", Ok(())),
    ("duplicate-key.jsonl", Err("duplicate-key.jsonl:12: the line is not JSON (the key \"C\" appears twice")),
    ("torn-then-more.jsonl", Err("torn-then-more.jsonl:6: the line is not JSON")),
    // A footer scored against bounds that contain T*; bounds that do not; a T* that is not its bounds' lower one.
    ("bounded-par.jsonl", Ok(())),
    ("forged-bounds.jsonl", Ok(())),
    ("bounds-not-t-star.jsonl", Err("bounds-not-t-star.jsonl:12: footer says T*=8 but its bounds are T* ≥ 7 ≤ 12")),
];

fn hostile(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/hostile").join(name)
}

#[test]
fn the_hostile_corpus_loads_or_is_refused_as_it_should() {
    for (name, expect) in HOSTILE {
        let got = cobot::episode::load(&hostile(name));
        match (got, expect) {
            (Ok(ep), Ok(())) => {
                assert_consistent(&ep);
                assert!(!ep.level.name.contains('\u{1b}'), "{name}: names arrive escaped");
                // The forged footers load (their steps are the rules'), and the check catches them.
                let checked = cobot::episode::check(&ep);
                assert_eq!(checked.is_ok(), !name.starts_with("forged"), "{name}: {checked:?}");
            }
            (Err(e), Err(start)) => assert!(e.to_string().starts_with(&format!("{}{start}", hostile("").display())), "{name}: {e}"),
            (got, _) => panic!("{name}: {:?}", got.map(|ep| ep.file)),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn byte_mutations_of_the_hostile_corpus_never_panic(pick in 0usize..HOSTILE.len(), edits in proptest::collection::vec(byte_edit(), 1..4)) {
        let mut bytes = std::fs::read(hostile(HOSTILE[pick].0)).unwrap();
        mutate(&mut bytes, edits);
        match parse(&bytes, "mutated.jsonl") {
            Ok(ep) => assert_consistent(&ep),
            Err(e) => prop_assert!(e.to_string().starts_with("mutated.jsonl")),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        if let Ok(ep) = parse(&bytes, "random.jsonl") {
            assert_consistent(&ep);
        }
    }

    #[test]
    fn random_lines_of_json_never_panic(lines in proptest::collection::vec("\\{\"kind\":\"(header|step|event|footer)\"[ -~]{0,40}\\}", 1..6)) {
        let text = lines.join("\n");
        if let Ok(ep) = parse(text.as_bytes(), "random.jsonl") {
            assert_consistent(&ep);
        }
    }

    #[test]
    fn byte_mutations_of_a_real_file_never_panic(edits in proptest::collection::vec(byte_edit(), 1..6)) {
        let mut bytes = sample().to_vec();
        mutate(&mut bytes, edits);
        match parse(&bytes, "mutated.jsonl") {
            Ok(ep) => assert_consistent(&ep),
            Err(e) => prop_assert!(e.to_string().starts_with("mutated.jsonl")),
        }
    }

    #[test]
    fn value_mutations_of_a_real_file_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<usize>(), scalar()), 1..4),
        shuffle in proptest::option::of((any::<usize>(), any::<usize>())),
    ) {
        let text = std::str::from_utf8(sample()).unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        for (line, leaf, with) in edits {
            let k = line % lines.len();
            let mut v: serde_json::Value = serde_json::from_str(&lines[k]).unwrap();
            let mut pick = leaf % 64;
            replace_leaf(&mut v, &mut pick, &to_json(&with));
            lines[k] = serde_json::to_string(&v).unwrap();
        }
        // Keep the level's hash in step with its text, so that edits reach
        // the level parser rather than stop at the hash.
        if let Ok(mut h) = serde_json::from_str::<serde_json::Value>(&lines[0])
            && let Some(level) = h.get("level").and_then(|l| l.as_str()).map(str::to_string)
        {
            h["level_hash"] = format!("{:016x}", cobot::level::level_hash(&level)).into();
            lines[0] = serde_json::to_string(&h).unwrap();
        }
        if let Some((a, b)) = shuffle {
            let n = lines.len();
            lines.swap(a % n, b % n);
        }
        let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
        match parse(text.as_bytes(), "mutated.jsonl") {
            Ok(ep) => assert_consistent(&ep),
            Err(e) => prop_assert!(e.to_string().starts_with("mutated.jsonl")),
        }
    }
}
