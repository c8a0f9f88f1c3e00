//! The bad-input suite: a table of command lines a careless or hostile user might type, each
//! run against small files the test makes itself (a temporary fixture folder of good files and
//! a fresh work folder per case with the bad ones), each expected to fail with a given exit code
//! and a one-line message holding a given fragment, within a few seconds, with no panic, and
//! with nothing changed on disk: the fixture's and the work folder's listings and file hashes
//! are the same before and after (so no output, staging file or `MUJOCO_LOG.TXT` is left).

use std::collections::BTreeMap;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Longest a case may run.
const CASE_TIMEOUT: Duration = Duration::from_secs(10);

/// Longest one-line message, characters (`error: ` included).
const MAX_MESSAGE_CHARS: usize = 320;

/// The exit code of the command's own errors.
const ERROR: i32 = 1;

/// The exit code of clap's usage errors (which are allowed several lines).
const USAGE: i32 = 2;

fn dynatrack(args: &[String], cwd: &Path) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dynatrack"))
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > CASE_TIMEOUT {
            let _ = child.kill();
            panic!("`dynatrack {}` ran past {CASE_TIMEOUT:?}", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

fn run_ok(args: &[&str], cwd: &Path) {
    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    let output = dynatrack(&args, cwd);
    assert!(output.status.success(), "{}: {}", args.join(" "), String::from_utf8_lossy(&output.stderr));
}

/// Every file and folder under `dir` with a hash of each file's bytes (links and special files
/// by their kind).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, u64> {
    let mut out = BTreeMap::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            let kind = std::fs::symlink_metadata(&path).unwrap().file_type();
            let mut hasher = std::collections::hash_map::DefaultHasher::new();
            if kind.is_dir() {
                pending.push(path.clone());
                "dir".hash(&mut hasher);
            } else if kind.is_file() {
                std::fs::read(&path).unwrap().hash(&mut hasher);
            } else {
                format!("{kind:?}").hash(&mut hasher);
            }
            out.insert(path, hasher.finish());
        }
    }
    out
}

/// The fixture: good files made once by the command itself.
struct Fixture {
    dir: PathBuf,
}

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("dynatrack-bad-inputs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        run_ok(&["simulate", "--seconds", "0.2", "--fps", "30", "--out", "m.motion.json"], &dir);
        run_ok(&["synth", "--motion", "m.motion.json", "--rig", "ring4", "--out", "seq"], &dir);
        run_ok(&["export", "m.motion.json", "--bvh", "m.bvh", "--csv", "m.joints.csv"], &dir);
        let sequence: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("seq/sequence.json")).unwrap()).unwrap();
        std::fs::write(dir.join("cams.json"), serde_json::json!({ "cameras": sequence["cameras"] }).to_string()).unwrap();
        std::fs::create_dir_all(dir.join("frames")).unwrap();
        for f in 0..3 {
            std::fs::copy(dir.join(format!("seq/C1/{f:06}.png")), dir.join(format!("frames/{f:06}.png"))).unwrap();
        }
        std::fs::write(dir.join("good.toml"), "particles = 8\n").unwrap();
        Fixture { dir }
    })
}

/// What a case does to the fixture's folder and its work folder before it runs.
type Setup = fn(&Path, &Path);

/// One case: its command line (`{F}` is the fixture folder, `{W}` the case's work folder), the
/// files it writes into the work folder first, the exit code and a fragment of the message.
struct Case {
    args: Vec<String>,
    files: Vec<(String, Vec<u8>)>,
    setup: Option<Setup>,
    code: i32,
    fragment: String,
}

fn case(args: &str, fragment: &str) -> Case {
    Case { args: args.split_whitespace().map(str::to_string).collect(), files: Vec::new(), setup: None, code: ERROR, fragment: fragment.to_string() }
}

impl Case {
    fn file(mut self, name: &str, contents: impl AsRef<[u8]>) -> Case {
        self.files.push((name.to_string(), contents.as_ref().to_vec()));
        self
    }

    fn setup(mut self, setup: Setup) -> Case {
        self.setup = Some(setup);
        self
    }

    fn usage(mut self) -> Case {
        self.code = USAGE;
        self
    }
}

fn fixture_text(name: &str) -> String {
    std::fs::read_to_string(fixture().dir.join(name)).unwrap()
}

/// The fixture's sequence copied into `work/seq`.
fn copy_sequence(fixture: &Path, work: &Path) {
    let mut pending = vec![PathBuf::new()];
    while let Some(relative) = pending.pop() {
        std::fs::create_dir_all(work.join("seq").join(&relative)).unwrap();
        for entry in std::fs::read_dir(fixture.join("seq").join(&relative)).unwrap() {
            let entry = entry.unwrap();
            let path = relative.join(entry.file_name());
            if entry.file_type().unwrap().is_dir() {
                pending.push(path);
            } else {
                std::fs::copy(entry.path(), work.join("seq").join(&path)).unwrap();
            }
        }
    }
}

/// Edits `work/seq/sequence.json` (a copy of the fixture's) with `change`.
fn edit_sequence(work: &Path, change: impl FnOnce(&mut serde_json::Value)) {
    let path = work.join("seq/sequence.json");
    let mut value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    change(&mut value);
    std::fs::write(&path, value.to_string()).unwrap();
}

/// Edits the fixture's motion JSON into `work/bad.motion.json`.
fn motion_with(change: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut value: serde_json::Value = serde_json::from_str(&fixture_text("m.motion.json")).unwrap();
    change(&mut value);
    value.to_string()
}

/// The fixture's cameras with `change` applied to the first.
fn cameras_with(change: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut value: serde_json::Value = serde_json::from_str(&fixture_text("cams.json")).unwrap();
    change(&mut value["cameras"][0]);
    value.to_string()
}

const MINIMAL_BVH: &str = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0\n0 0 0\n";

const ASF: &str = ":version 1.10\n:name t\n:units\n  mass 1.0\n  length 1.0\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n  begin\n    id 1\n    name lfemur\n    direction 0 -1 0\n    length 1\n    axis 0 0 0 XYZ\n    dof rx ry rz\n  end\n:hierarchy\n  begin\n    root lfemur\n  end\n";

const CSV_HEADER: &str = "frame,time_s,pelvis_x,pelvis_y,pelvis_z,lhip_x,lhip_y,lhip_z\n";

fn deep_bvh(depth: usize) -> String {
    let mut text = String::from("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n");
    for i in 0..depth {
        text.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 0\n"));
    }
    text.push_str(&"}\n".repeat(depth + 1));
    text.push_str("MOTION\nFrames: 1\nFrame Time: 0.01\n\n");
    text
}

/// The cases of `import` on broken motion capture.
fn import_cases(cases: &mut Vec<Case>) {
    let good = fixture_text("m.bvh");
    let import = |file: &str| format!("import {{W}}/{file} --out {{W}}/out.motion.json");
    let bvh_cases: Vec<(&str, String, &str)> = vec![
        ("empty", String::new(), "unexpected end of file"),
        ("no-hierarchy", good.replacen("HIERARCHY", "HIERARCH", 1), "expected `HIERARCHY`"),
        ("frames-1e18", good.replacen("Frames: 7", "Frames: 1e18", 1), "past the bound of 1000000 frames"),
        ("frames-4e9", good.replacen("Frames: 7", "Frames: 4000000000", 1), "past the bound of 1000000 frames"),
        ("frames-negative", good.replacen("Frames: 7", "Frames: -3", 1), "positive whole number"),
        ("frames-fraction", good.replacen("Frames: 7", "Frames: 2.5", 1), "positive whole number"),
        ("frames-nan", good.replacen("Frames: 7", "Frames: nan", 1), "is not a number"),
        ("frames-more", good.replacen("Frames: 7", "Frames: 70", 1), "truncated"),
        ("frame-time-zero", good.replacen("Frame Time: 0.03333333", "Frame Time: 0", 1), "frame time"),
        ("frame-time-tiny", good.replacen("Frame Time: 0.03333333", "Frame Time: 1e-9", 1), "1000 fps"),
        ("frame-time-huge", good.replacen("Frame Time: 0.03333333", "Frame Time: 1e308", 1), "frame time"),
        ("offset-1e308", good.replacen("OFFSET ", "OFFSET 1e308 ", 1), "magnitude at most"),
        ("offset-nan", good.replacen("OFFSET ", "OFFSET nan ", 1), "is not a number"),
        ("offset-inf", good.replacen("OFFSET ", "OFFSET inf ", 1), "is not a number"),
        ("channels-7", MINIMAL_BVH.replacen("CHANNELS 3", "CHANNELS 7", 1), "0-6 allowed"),
        ("channel-name", MINIMAL_BVH.replacen("Zposition", "Wposition", 1), "is not a BVH channel"),
        ("value-count", MINIMAL_BVH.replacen("0 0 0\n0 0 0\n", "0 0 0\n0 0\n", 1), "line 15"),
        ("value-1e308", MINIMAL_BVH.replacen("0 0 0\n0 0 0\n", "0 0 0\n1e308 0 0\n", 1), "magnitude at most"),
        ("value-word", MINIMAL_BVH.replacen("0 0 0\n0 0 0\n", "0 0 0\nx 0 0\n", 1), "line 15"),
        ("no-motion", MINIMAL_BVH.split("MOTION").next().unwrap_or_default().to_string(), "unexpected end of file"),
        ("unclosed", MINIMAL_BVH.replacen("}\n}\nMOTION", "}\nMOTION", 1), "expected JOINT, End Site"),
        ("deep-100000", deep_bvh(100_000), "nested more than 10000 deep"),
        ("long-token", format!("HIERARCHY\nROOT {}\n{{\n", "x".repeat(1 << 20)), "unexpected end of file"),
        ("long-keyword", format!("{}\n", "Q".repeat(1 << 20)), "expected `HIERARCHY`"),
        ("binary", String::from_utf8_lossy(&[0u8, 159, 146, 150, 255, 1, 2]).into_owned(), "expected `HIERARCHY`"),
        ("one-joint", MINIMAL_BVH.to_string(), "bvh"),
    ];
    for (name, text, fragment) in bvh_cases {
        cases.push(case(&import(&format!("{name}.bvh")), fragment).file(&format!("{name}.bvh"), text));
    }
    cases.push(case(&import("not-utf8.bvh"), "not-utf8.bvh").file("not-utf8.bvh", [0xffu8, 0xfe, 0x00, 0x41]));
    cases.push(case(&import("missing.bvh"), "missing.bvh"));
    cases.push(case(&import("motion.xyz"), "unknown format").file("motion.xyz", "1 2 3"));

    // ASF/AMC (`t.asf` beside `t_01.amc`).
    let bad_axis = ASF.replace("axis 0 0 0 XYZ", "axis 0 0 0 XXZ");
    let amc_cases: Vec<(&str, &str, String, &str)> = vec![
        ("truncated-frame", ASF, ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nlfemur 0 0 0\n2\nroot 0 0 0 0 0 0\n".to_string(), "truncated"),
        ("unknown-bone", ASF, ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\ntail 1 2 3\n".to_string(), "unknown bone `tail`"),
        ("value-count", ASF, ":DEGREES\n1\nroot 0 0 0 0 0 0\nlfemur 0 0\n".to_string(), "its dof list has 3"),
        ("value-1e308", ASF, ":DEGREES\n1\nroot 0 0 0 0 0 0\nlfemur 1e308 0 0\n".to_string(), "is not a number"),
        ("value-nan", ASF, ":DEGREES\n1\nroot 0 0 0 0 0 0\nlfemur nan 0 0\n".to_string(), "is not a number"),
        ("before-frame", ASF, "root 0 0 0 0 0 0\n".to_string(), "before the first frame"),
        ("no-frames", ASF, ":DEGREES\n".to_string(), "no frames"),
        ("long-bone", ASF, format!(":DEGREES\n1\n{} 0 0 0\n", "b".repeat(1 << 20)), "unknown bone"),
        ("asf-no-bones", ":version 1.10\n:root\n  order TX TY TZ RX RY RZ\n", ":DEGREES\n1\nroot 0 0 0 0 0 0\n".to_string(), "no :bonedata bones"),
        ("asf-cycle", ":root\n  order TX TY TZ RX RY RZ\n:bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 1\n  end\n  begin\n    name b\n    direction 0 1 0\n    length 1\n  end\n:hierarchy\n  begin\n    a b\n    b a\n  end\n", ":DEGREES\n1\nroot 0 0 0 0 0 0\n".to_string(), "cycle"),
        ("asf-unknown-parent", ":root\n  order TX TY TZ RX RY RZ\n:bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 1\n  end\n:hierarchy\n  begin\n    zz a\n  end\n", ":DEGREES\n1\nroot 0 0 0 0 0 0\n".to_string(), "unknown bone `zz`"),
        ("asf-bad-dof", ":root\n  order TX TY TZ RX RY RZ\n:bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 1\n    dof rq\n  end\n", ":DEGREES\n1\n".to_string(), "unknown dof `rq`"),
        ("asf-bad-axis", &bad_axis, ":DEGREES\n1\n".to_string(), "not an order of X, Y, Z"),
    ];
    for (name, asf, amc, fragment) in amc_cases {
        let stem = name.replace('-', "");
        cases.push(case(&import(&format!("{stem}_01.amc")), fragment).file(&format!("{stem}.asf"), asf).file(&format!("{stem}_01.amc"), amc));
    }
    cases.push(case(&import("lonely_01.amc"), "lonely.asf").file("lonely_01.amc", ":DEGREES\n1\n"));

    // Joint-track CSV.
    let row = |t: &str, values: &str| format!("0,{t},{values}\n");
    let csv_cases: Vec<(&str, String, &str)> = vec![
        ("empty", String::new(), "no header line"),
        ("header", "time,frame\n".into(), "frame,time_s"),
        ("unknown-marker", "frame,time_s,nose_x,nose_y,nose_z\n0,0,1,2,3\n".into(), "nose_x"),
        ("no-markers", "frame,time_s\n0,0\n".into(), "no marker columns"),
        ("no-rows", CSV_HEADER.into(), "no frame rows"),
        ("all-nan", format!("{CSV_HEADER}{}{}", row("0", "nan,nan,nan,nan,nan,nan"), row("0.1", ",,,,,")), "never observed"),
        ("one-nan-marker", format!("{CSV_HEADER}{}{}", row("0", "0,0,1,nan,nan,nan"), row("0.1", "0,0,1,,,")), "`lhip` is never observed"),
        ("cells", format!("{CSV_HEADER}0,0,1,2\n"), "4 cells, the header has 8"),
        ("time-word", format!("{CSV_HEADER}{}", row("soon", "0,0,1,0,0,1")), "time_s `soon`"),
        ("time-decreasing", format!("{CSV_HEADER}{}{}", row("0.2", "0,0,1,0,0,1"), row("0.1", "0,0,1,0,0,1")), "not after"),
        ("time-repeated", format!("{CSV_HEADER}{}{}", row("0.1", "0,0,1,0,0,1"), row("0.1", "0,0,1,0,0,1")), "not after"),
        ("value-1e308", format!("{CSV_HEADER}{}", row("0", "1e308,0,1,0,0,1")), "magnitude at most"),
        ("value-inf", format!("{CSV_HEADER}{}", row("0", "inf,0,1,0,0,1")), "magnitude at most"),
        ("value-word", format!("{CSV_HEADER}{}", row("0", "x,0,1,0,0,1")), "`x` is not a number"),
        ("long-cell", format!("{CSV_HEADER}{}", row("0", &format!("{},0,1,0,0,1", "9".repeat(1 << 20)))), "magnitude at most"),
    ];
    for (name, text, fragment) in csv_cases {
        cases.push(case(&import(&format!("{name}.csv")), fragment).file(&format!("{name}.csv"), text));
    }

    // DeepMimic (`--skeleton` names the character).
    let character = r#"{"Skeleton": {"Joints": [{"ID": 0, "Name": "root", "Type": "none", "Parent": -1, "AttachX": 0, "AttachY": 0, "AttachZ": 0, "AttachThetaX": 0, "AttachThetaY": 0, "AttachThetaZ": 0, "LimLow0": 0, "LimHigh0": 0, "TorqueLim": 0, "IsEndEffector": 0, "DiffWeight": 1}]}}"#;
    let deepmimic = |name: &str| format!("import {{W}}/{name}.txt --skeleton {{W}}/character.txt --out {{W}}/out.motion.json");
    let dm_cases: Vec<(&str, String, &str)> = vec![
        ("not-json", "Frames".into(), "not a DeepMimic motion"),
        ("frames-type", r#"{"Frames": "many"}"#.into(), "not a DeepMimic motion"),
        ("one-frame", r#"{"Frames": [[0.1, 0, 0, 0, 1, 0, 0, 0]]}"#.into(), "at least 2 frames"),
        ("frame-length", r#"{"Frames": [[0.1, 0, 0], [0.1, 0, 0]]}"#.into(), "the character needs 8"),
        ("value-1e308", r#"{"Frames": [[0.1, 1e308, 0, 0, 1, 0, 0, 0], [0.1, 0, 0, 0, 1, 0, 0, 0]]}"#.into(), "magnitude at most"),
        ("durations", r#"{"Frames": [[0, 0, 0, 0, 1, 0, 0, 0], [0, 0, 0, 0, 1, 0, 0, 0]]}"#.into(), "positive and equal"),
        ("duration-tiny", r#"{"Frames": [[1e-9, 0, 0, 0, 1, 0, 0, 0], [1e-9, 0, 0, 0, 1, 0, 0, 0]]}"#.into(), "1000 fps"),
        ("long-string", format!(r#"{{"Frames": "{}"}}"#, "z".repeat(1 << 20)), "not a DeepMimic motion"),
    ];
    for (name, text, fragment) in dm_cases {
        cases.push(case(&deepmimic(name), fragment).file(&format!("{name}.txt"), text).file("character.txt", character));
    }
    cases.push(case(&deepmimic("m"), "not a DeepMimic character").file("m.txt", "{}").file("character.txt", "[1, 2"));
    cases.push(case(&deepmimic("m"), "the first joint must be the root").file("m.txt", "{}").file("character.txt", character.replace("\"none\"", "\"prismatic\"")));

    // Import options.
    cases.push(case("import {F}/m.bvh --fps 1e9 --out {W}/o.motion.json", "--fps = 1e9"));
    cases.push(case("import {F}/m.bvh --fps 0 --out {W}/o.motion.json", "--fps = 0"));
    cases.push(case("import {F}/m.bvh --fps nan --out {W}/o.motion.json", "--fps = NaN"));
    cases.push(case("import {F}/m.bvh --units furlongs --out {W}/o.motion.json", "--units `furlongs`"));
    cases.push(case("import {F}/m.bvh --map {W}/map.json --out {W}/o.motion.json", "a mapping is a JSON object").file("map.json", "[1, 2]"));
    cases.push(case("import {F}/m.bvh --up w --out {W}/o.motion.json", "--up").usage());
    cases.push(case("synth --motion {F}/m.motion.json --rig mono --noise loud --out {W}/out", "'loud' for '--noise").usage());
}

/// The cases of `--out` against inputs, existing files and special files, for every command.
fn output_cases(cases: &mut Vec<Case>) {
    let writers: Vec<(&str, &str, bool)> = vec![
        // (command line before the output, the output option, whether the output is a folder)
        ("import {F}/m.bvh", "--out", false),
        ("export {F}/m.motion.json", "--bvh", false),
        ("export {F}/m.motion.json", "--csv", false),
        ("simulate --seconds 0.1", "--out", false),
        ("cameras {F}/cams.json", "--out", false),
        ("figure", "--out", false),
        ("figure", "--mjcf", false),
        ("silhouettes --frames {F}/frames", "--out", true),
        ("synth --motion {F}/m.motion.json --rig mono", "--out", true),
        ("track {F}/seq --prior smooth --particles 4", "--out", true),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json", "--out", true),
        ("bench {F}/seq --train {F}/m.motion.json --methods pf-smooth --seeds 1 --particles 4", "--out", true),
    ];
    for (command, option, folder) in writers {
        let kind = if folder { "exists and holds files dynatrack did not write" } else { "is a folder, not a file" };
        let special = if folder { "exists and is not a folder" } else { "not a regular file" };
        cases.push(case(&format!("{command} {option} {{W}}/fifo"), special).setup(|_, w| make_fifo(&w.join("fifo"))));
        cases.push(case(&format!("{command} {option} {{W}}/link"), "symbolic link").setup(|_, w| std::os::unix::fs::symlink(w.join("elsewhere"), w.join("link")).unwrap()));
        cases.push(case(&format!("{command} {option} {{W}}/taken"), kind).setup(|_, w| {
            std::fs::create_dir_all(w.join("taken")).unwrap();
            std::fs::write(w.join("taken/notes.txt"), "mine").unwrap();
        }));
        if folder {
            cases.push(case(&format!("{command} {option} {{W}}/file"), "exists and is not a folder").file("file", "mine"));
            cases.push(case(&format!("{command} {option} {{W}}/empty"), "exists (empty) and was not written by dynatrack").setup(|_, w| std::fs::create_dir(w.join("empty")).unwrap()));
            cases.push(case(&format!("{command} {option} {{W}}"), "exists and holds files dynatrack did not write").file("keep.txt", "mine"));
            cases.push(case(&format!("{command} {option} {{W}}/forged"), "exists and holds files dynatrack did not write").setup(|_, w| {
                std::fs::create_dir_all(w.join("forged")).unwrap();
                std::fs::write(w.join("forged/.dynatrack-output"), r#"{"written_by": "dynatrack", "entries": []}"#).unwrap();
                std::fs::write(w.join("forged/thesis.tex"), "mine").unwrap();
            }));
        } else {
            cases.push(case(&format!("{command} {option} /dev/null"), "not a regular file"));
        }
    }
    // Inputs that are not regular files: reading a FIFO would block for ever.
    let fifo_inputs = [
        "import {W}/fifo.bvh --out {W}/o.motion.json",
        "import {W}/fifo.csv --out {W}/o.motion.json",
        "export {W}/fifo.motion.json --bvh {W}/o.bvh",
        "track {F}/seq --prior smooth --config {W}/fifo.toml --out {W}/out",
        "cameras {W}/fifo.json --out {W}/c.json",
        "simulate --seconds 0.1 --scene {W}/fifo.json --out {W}/o.motion.json",
        "synth --motion {F}/m.motion.json --cameras {W}/fifo.json --out {W}/out",
        "silhouettes --frames {W}/frames --out {W}/out",
        "silhouettes --frames {F}/frames --background {W}/fifo.png --out {W}/out",
        "track {W}/seq --prior smooth --out {W}/out",
    ];
    for line in fifo_inputs {
        cases.push(case(line, "not a regular file").setup(|f, w| {
            for name in ["fifo.bvh", "fifo.csv", "fifo.motion.json", "fifo.toml", "fifo.json", "fifo.png"] {
                make_fifo(&w.join(name));
            }
            std::fs::create_dir_all(w.join("frames")).unwrap();
            make_fifo(&w.join("frames/000000.png"));
            copy_sequence(f, w);
            std::fs::remove_file(w.join("seq/C2/000003.png")).unwrap();
            make_fifo(&w.join("seq/C2/000003.png"));
        }));
    }

    // Outputs on, inside or above inputs.
    let input_cases = [
        ("track {W}/seq --prior smooth --particles 4 --out {W}/seq", "the same as the input"),
        ("track {W}/seq --prior smooth --particles 4 --out {W}/seq/out", "inside the input"),
        ("track {W}/seq --prior smooth --particles 4 --out {W}", "a folder above the input"),
        ("track {W}/seq --prior smooth --particles 4 --out .", "a folder above the input"),
        ("track {W}/seq --prior smooth --particles 4 --out {W}/seq/..", "a folder above the input"),
        ("synth --motion {W}/seq/truth.motion.json --rig mono --out {W}/seq", "a folder above the input"),
        ("silhouettes --frames {W}/seq/C1 --out {W}/seq/C1", "the same as the input"),
        ("silhouettes --frames {W}/seq/C1 --out {W}/seq", "a folder above the input"),
        ("import {W}/seq/truth.joints.csv --out {W}/seq/truth.joints.csv", "the same as the input"),
        ("export {W}/seq/truth.motion.json --bvh {W}/seq/truth.motion.json", "the same as the input"),
        ("export {W}/seq/truth.motion.json --csv {W}/seq/truth.motion.json", "the same as the input"),
        ("simulate --seconds 0.1 --init {W}/seq/truth.motion.json --out {W}/seq/truth.motion.json", "the same as the input"),
        ("replay {W}/seq/truth.motion.json --train {W}/seq/truth.motion.json --seconds 0.1 --out {W}/seq/truth.motion.json", "the same as the input"),
        ("cameras {W}/cams.json --out {W}/cams.json", "the same as the input"),
        ("predict --train {W}/seq/truth.motion.json --test {W}/seq/truth.motion.json --out {W}/seq", "a folder above the input"),
        ("bench {W}/seq --train {F}/m.motion.json --methods pf-smooth --seeds 1 --particles 4 --out {W}/seq", "the same as the input"),
        ("track {W}/seq --prior smooth --particles 4 --config {W}/seq/c.toml --out {W}/seq/c.toml", "inside the input"),
        ("export {W}/seq/truth.motion.json --bvh {W}/a.bvh --csv {W}/a.bvh", "given as two outputs"),
        ("figure --out {W}/f.json --mjcf {W}/f.json", "given as two outputs"),
    ];
    for (line, fragment) in input_cases {
        cases.push(case(line, fragment).setup(|f, w| {
            copy_sequence(f, w);
            std::fs::copy(f.join("cams.json"), w.join("cams.json")).unwrap();
            std::fs::write(w.join("seq/c.toml"), "particles = 4\n").unwrap();
        }));
    }
}

fn make_fifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success());
}

/// The cases of broken sequences, cameras, scenes and motions.
fn data_cases(cases: &mut Vec<Case>) {
    let track = "track {W}/seq --prior smooth --particles 4 --overlay-every 0 --out {W}/out";
    let sequence_cases: Vec<(Setup, &str)> = vec![
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["views"][0]["masks"][0] = "../../../../etc/passwd".into()); }, "inside the sequence folder"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["views"][1]["masks"][2] = "/etc/passwd".into()); }, "inside the sequence folder"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["views"][0]["masks"][0] = "".into()); }, "inside the sequence folder"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["ground_truth"]["motion"] = "../m.motion.json".into()); }, "ground_truth.motion"),
        (|f, w| { copy_sequence(f, w); std::fs::write(w.join("seq/C1/000000.png"), b"\x89PNG\r\n\x1a\nbroken").unwrap(); }, "C1/000000.png"),
        (|f, w| { copy_sequence(f, w); std::fs::write(w.join("seq/C3/000004.png"), b"").unwrap(); }, "C3/000004.png"),
        (|f, w| { copy_sequence(f, w); std::fs::copy(w.join("seq/C1/000000.png"), w.join("seq/C2/000001.bmp")).unwrap(); edit_sequence(w, |v| v["views"][1]["masks"][1] = "C2/000001.bmp".into()); std::fs::write(w.join("seq/C2/000001.bmp"), b"BM garbage").unwrap(); }, "C2/000001.bmp"),
        (|f, w| { copy_sequence(f, w); std::fs::remove_file(w.join("seq/C4/000006.png")).unwrap(); }, "C4/000006.png"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["cameras"][0]["width"] = 320.into()); }, "mask is 640x480, camera C1 is 320x480"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["cameras"][1]["name"] = "C1".into()); }, "two cameras are named `C1`"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| { v["cameras"].as_array_mut().unwrap().pop(); }); }, "3 cameras for 4 views"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["views"][0]["camera"] = "C9".into()); }, "no camera named `C9`"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["views"] = serde_json::json!([])); }, "no views"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["times_s"][3] = 0.0.into()); }, "increasing"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["times_s"] = serde_json::json!([])); }, "masks for 0 frame times"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| { v["views"][2]["masks"].as_array_mut().unwrap().pop(); }); }, "6 masks for 7 frame times"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["scene"] = serde_json::json!({"ground": {"height_m": 0}, "boxes": [{"center_m": [0, 0], "half_extents_m": [1, 1, -1]}]})); }, "boxes[0]"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["scene"] = serde_json::json!({"ground": {"height_m": 1e308}})); }, "field `ground`"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["scene"] = serde_json::json!({"ground": {"height_m": 0}, "boxes": [{"center_m": [0, 0], "half_extents_m": [1e308, 1, 1]}]})); }, "boxes[0]"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["scene"] = serde_json::json!({"ground": {"height_m": "low"}})); }, "field `scene`"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["scene"] = "nowhere.json".into()); }, "nowhere.json"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["extra"] = 1.into()); }, "unknown field `extra`"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["cameras"][0]["name"] = "x".repeat(1 << 20).into()); }, "field `views[0].camera`"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["cameras"][0]["width"] = 100_000.into()); }, "out of bounds"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v["cameras"][0]["fx"] = (-5.0).into()); }, "focal lengths must be positive"),
        (|f, w| { copy_sequence(f, w); edit_sequence(w, |v| v.as_object_mut().unwrap().remove("ground_truth").map(drop).unwrap_or(())); }, "no initialization"),
        (|f, w| { copy_sequence(f, w); std::fs::write(w.join("seq/sequence.json"), "{").unwrap(); }, "sequence.json"),
        (|f, w| { copy_sequence(f, w); std::fs::remove_file(w.join("seq/sequence.json")).unwrap(); }, "sequence.json"),
        (|f, w| { copy_sequence(f, w); std::fs::write(w.join("seq/sequence.json"), format!("{{\"cameras\": \"{}\"}}", "q".repeat(1 << 20))).unwrap(); }, "sequence.json"),
    ];
    for (setup, fragment) in sequence_cases {
        cases.push(case(track, fragment).setup(setup));
    }

    // Motion JSON, through `export`.
    let export = "export {W}/bad.motion.json --bvh {W}/out.bvh";
    let motion_cases: Vec<(String, &str)> = vec![
        ("not json".into(), "bad.motion.json"),
        (String::new(), "bad.motion.json"),
        (motion_with(|v| v["fps"] = 0.into()), "fps = 0"),
        (motion_with(|v| v["fps"] = 1e9.into()), "fps = 1e9"),
        (motion_with(|v| v["fps"] = "fast".into()), "field `fps`"),
        (motion_with(|v| v["frames"] = serde_json::json!([])), "at least one frame"),
        (motion_with(|v| v["frames"][0] = serde_json::json!([1, 2])), "has 2 values, expected 31"),
        (motion_with(|v| v["frames"][1][0] = 1e308.into()), "magnitude at most"),
        (motion_with(|v| v["frames"][1][5] = "x".into()), "field `frames[1][5]`"),
        (motion_with(|v| v["dof_names"][0] = "nose".into()), "dof_names"),
        (motion_with(|v| v["figure"]["dimensions"]["height_m"] = 40.into()), "figure"),
        (motion_with(|v| v["figure"] = "tall".into()), "field `figure`"),
        (motion_with(|v| v["fps"] = "9".repeat(1 << 20).into()), "field `fps`"),
        (format!("{{\"fps\": {}", "1".repeat(1 << 20)), "bad.motion.json"),
    ];
    for (text, fragment) in motion_cases {
        cases.push(case(export, fragment).file("bad.motion.json", text));
    }
    cases.push(case("export {W}/missing.motion.json --bvh {W}/out.bvh", "missing.motion.json"));
    // Folders made for an output that is never published are removed again.
    cases.push(case("export {W}/missing.motion.json --bvh {W}/new/deeper/out.bvh", "missing.motion.json"));
    cases.push(case("figure --out {W}/a/b/f.json --mjcf {W}/a/b/f.json", "given as two outputs"));
    cases.push(case("track {F}/seq --prior physics --out {W}/new/run", "need training motions"));

    // Cameras: JSON through `synth`, .cal and YAML through `cameras`.
    let synth = "synth --motion {F}/m.motion.json --cameras {W}/c.json --out {W}/out";
    let camera_cases: Vec<(String, &str)> = vec![
        (cameras_with(|c| c["width"] = 100_000.into()), "pixels a side"),
        (cameras_with(|c| { c["width"] = 16_000.into(); c["height"] = 16_000.into(); }), "pixels a side"),
        (cameras_with(|c| c["width"] = 0.into()), "out of bounds"),
        (cameras_with(|c| c["fx"] = 1e308.into()), "magnitude at most"),
        (cameras_with(|c| c["name"] = "".into()), "empty name"),
        (cameras_with(|c| c["name"] = "C2".into()), "two cameras are named `C2`"),
        (cameras_with(|c| c["fy"] = 0.into()), "focal lengths must be positive"),
        (cameras_with(|c| c["camera_from_world"]["rotation"] = serde_json::json!([[2, 0, 0], [0, 1, 0], [0, 0, 1]])), "not orthonormal"),
        (cameras_with(|c| c["width"] = (-3).into()), "field `cameras[0].width`"),
        ("{\"cameras\": 3}".into(), "field `cameras`"),
        ("[".into(), "c.json"),
    ];
    for (text, fragment) in camera_cases {
        cases.push(case(synth, fragment).file("c.json", text));
    }
    let cal: Vec<String> = (0..22).map(|i| if [0, 1, 10, 14, 18].contains(&i) { "1".into() } else { "0".into() }).collect();
    let cal_text = |change: &dyn Fn(&mut Vec<String>)| {
        let mut numbers = cal.clone();
        change(&mut numbers);
        numbers.join("\n")
    };
    let cal_cases: Vec<(String, &str)> = vec![
        (cal_text(&|n| n.truncate(20)), "expected 22 or 25 numbers"),
        (cal_text(&|n| n[3] = "x".into()), "line 4: `x` is not a number"),
        (cal_text(&|n| n[0] = "-1".into()), "focal lengths must be positive"),
        (cal_text(&|n| n[10] = "5".into()), "not orthonormal"),
        (cal_text(&|n| n[19] = "1e308".into()), "magnitude at most"),
        (cal_text(&|n| n[2] = "y".repeat(1 << 20)), "is not a number"),
    ];
    for (text, fragment) in cal_cases {
        cases.push(case("cameras {W}/cam.cal --size 640x480 --out {W}/c.json", fragment).file("cam.cal", text));
    }
    cases.push(case("cameras {W}/cam.cal --size 100000x100000 --out {W}/c.json", "--size = 100000x100000").file("cam.cal", cal_text(&|_| {})));
    cases.push(case("cameras {W}/cam.cal --size 0x480 --out {W}/c.json", "--size = 0x480").file("cam.cal", cal_text(&|_| {})));
    cases.push(case("cameras {W}/cam.cal --size big --out {W}/c.json", "--size `big`").file("cam.cal", cal_text(&|_| {})));
    cases.push(case("cameras {W}/cam.cal --out {W}/c.json", "cam.cal: this format holds no image size").file("cam.cal", cal_text(&|_| {})));
    cases.push(case("cameras {W}/a/cam.cal {W}/b/cam.cal --size 640x480 --out {W}/c.json", "two cameras are named `cam`").file("a/cam.cal", cal_text(&|_| {})).file("b/cam.cal", cal_text(&|_| {})));
    cases.push(case("cameras {W}/notes.txt --out {W}/c.json", "not a calibration file").file("notes.txt", "hello"));
    let intri = "%YAML:1.0\n---\nK_01: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [ 500., 0., 320., 0., 510., 240., 0., 0., 1. ]\n";
    let extri = "%YAML:1.0\n---\nR_01: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.1, -0.2, 0.05 ]\nT_01: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.5, 0.2, 3.0 ]\n";
    let yaml_cases: Vec<(String, String, &str)> = vec![
        (intri.replace("0., 0., 1. ]", "0., 1. ]"), extri.into(), "has 8 values"),
        (intri.into(), extri.replace("T_01", "Q_01"), "no 3-vector `T_…`"),
        (intri.into(), extri.replace("R_01", "S_01"), "no `R_…` or `Rot_…`"),
        ("%YAML:1.0\n".into(), extri.into(), "no `K_<camera>` matrices"),
        (intri.replace("500.", "-500."), extri.into(), "focal lengths must be positive"),
        (intri.replace("320.", "1e308"), extri.into(), "magnitude at most"),
        (format!("{intri}{intri}"), extri.into(), "two cameras are named `01`"),
    ];
    for (i, e, fragment) in yaml_cases {
        cases.push(case("cameras {W}/intri.yml {W}/extri.yml --size 640x480 --out {W}/c.json", fragment).file("intri.yml", i).file("extri.yml", e));
    }
    cases.push(case("cameras {W}/intri.yml --out {W}/c.json", "need their extri.yml").file("intri.yml", intri));
    cases.push(case("cameras {W}/intri.yml {W}/extri.yml --out {W}/c.json", "intri.yml: this format holds no image size").file("intri.yml", intri).file("extri.yml", extri));
    let qca = "<calibration><cameras><camera model=\"none\" serial=\"c1\"><fov_video left=\"0\" right=\"639\" top=\"0\" bottom=\"479\"/><intrinsic focalLengthU=\"32000\" focalLengthV=\"32000\" centerPointU=\"20480\" centerPointV=\"15360\" radialDistortion1=\"0\" radialDistortion2=\"0\" radialDistortion3=\"0\" tangentalDistortion1=\"0\" tangentalDistortion2=\"0\"/><transform r11=\"1\" r12=\"0\" r13=\"0\" r21=\"0\" r22=\"1\" r23=\"0\" r31=\"0\" r32=\"0\" r33=\"1\" x=\"0\" y=\"0\" z=\"3000\"/></camera></cameras></calibration>";
    let qca_cases: Vec<(String, &str)> = vec![
        (qca.replace("focalLengthU=\"32000\"", ""), "camera `c1`: `<intrinsic>` has no `focalLengthU`"),
        (qca.replace("r11=\"1\"", "r11=\"x\""), "`<transform r11>` = `x` is not a number"),
        (qca.replace("r11=\"1\"", "r11=\"2\""), "not orthonormal"),
        (qca.replace("model=\"none\"", "model=\"Oqus\""), "no video camera"),
        (qca.replace("</calibration>", ""), "not Qualisys XML"),
    ];
    for (text, fragment) in qca_cases {
        cases.push(case("cameras {W}/c.qca.txt --out {W}/c.json", fragment).file("c.qca.txt", text));
    }
    let calib_toml = "[cam_01]\nname = \"c1\"\nsize = [640.0, 480.0]\nmatrix = [[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]]\ndistortions = [0.0, 0.0, 0.0, 0.0]\nrotation = [0.0, 0.0, 0.0]\ntranslation = [0.0, 0.0, 3.0]\nfisheye = false\n";
    let toml_cases: Vec<(String, &str)> = vec![
        (calib_toml.replace("size = [640.0, 480.0]\n", ""), "[cam_01]: missing field `size`"),
        (calib_toml.replace("[0.0, 0.0, 0.0, 0.0]", "[0.0]"), "`distortions` has 1 values"),
        (calib_toml.replace("fisheye = false", "fisheye = true"), "fisheye cameras are not supported"),
        (calib_toml.replace("640.0", "640.5"), "not a whole number of pixels"),
        (calib_toml.replace("matrix = [", "matrix = "), "Calib.toml"),
    ];
    for (text, fragment) in toml_cases {
        cases.push(case("cameras {W}/Calib.toml --out {W}/c.json", fragment).file("Calib.toml", text));
    }

    // Recordings through `sequence`: an unreadable video, fewer cameras than recordings, no person.
    let one_camera = "{\"cameras\": [{\"name\": \"C1\", \"width\": 640, \"height\": 480, \"fx\": 500, \"fy\": 500, \"cx\": 320, \"cy\": 240, \"camera_from_world\": {\"rotation\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], \"translation_m\": [0, 0, 3]}}]}";
    cases.push(case("sequence --videos {W}/C1.mp4 --calib {W}/c.json --out {W}/seq", "C1.mp4: not a readable video").file("C1.mp4", "not a video").file("c.json", one_camera));
    cases.push(case("sequence --videos {W}/missing.mp4 --calib {W}/c.json --out {W}/seq", "missing.mp4").file("c.json", one_camera));
    cases.push(case("sequence --videos {F}/frames {F}/frames --calib {W}/c.json --fps 30 --out {W}/seq", "c.json: 1 cameras for 2 recordings").file("c.json", one_camera));
    cases.push(
        case("sequence --videos {W}/C1 --calib {W}/c.json --fps 30 --out {W}/seq", "C1: no person found in any of its 2 frames")
            .file("c.json", one_camera)
            .setup(|_, w| {
                std::fs::create_dir_all(w.join("C1")).unwrap();
                for f in 0..2 {
                    vision::Mask::new(640, 480).save_png(&w.join(format!("C1/{f:06}.png"))).unwrap();
                }
            }),
    );
    cases.push(case("sequence --videos {F}/frames --calib {F}/cams.json --fps 30 --out {W}/seq", "4 cameras for 1 recordings: name each recording after its camera"));
    cases.push(case("sequence --videos {F}/frames --calib {W}/c.json --out {W}/seq", "a folder of frames has no frame rate: pass --fps").file("c.json", one_camera));

    // Scene files and names, through `simulate` and `figure --mjcf`.
    let simulate = "simulate --seconds 0.1 --scene {W}/s.json --out {W}/o.motion.json";
    let scene_cases: Vec<(&str, &str)> = vec![
        ("{", "s.json"),
        (r#"{"ground": {"height_m": 1e308}}"#, "field `ground`"),
        (r#"{"ground": {"height_m": 0, "friction": -1}}"#, "field `ground`"),
        (r#"{"ground": {"height_m": 0}, "boxes": [{"center_m": [0, 0], "half_extents_m": [1, 1, 0]}]}"#, "boxes[0]"),
        (r#"{"ground": {"height_m": 0}, "boxes": [{"center_m": [0, 0], "half_extents_m": [1e-300, 1, 1]}]}"#, "boxes[0]"),
        (r#"{"ground": {"height_m": 0}, "boxes": [{"center_m": [1e308, 0], "half_extents_m": [1, 1, 1]}]}"#, "boxes[0]"),
        (r#"{"ground": {"height_m": 0}, "boxes": [{"center_m": [0], "half_extents_m": [1, 1, 1]}]}"#, "boxes[0].center_m"),
        (r#"{"ground": 5}"#, "field `ground`"),
    ];
    for (text, fragment) in scene_cases {
        cases.push(case(simulate, fragment).file("s.json", text));
    }
    cases.push(case("simulate --seconds 0.1 --scene stairs:x --out {W}/o.motion.json", "step count `x`"));
    cases.push(case("simulate --seconds 0.1 --scene stairs:1000 --out {W}/o.motion.json", "whole number up to 100"));
    cases.push(case("simulate --seconds 0.1 --scene ledge:1e308 --out {W}/o.motion.json", "scene `ledge:1e308`"));
    cases.push(case("simulate --seconds 0.1 --scene ledge:-1 --out {W}/o.motion.json", "not a positive number"));
    cases.push(case("figure --mjcf {W}/f.xml --scene {W}/s.json", "boxes[0]").file("s.json", r#"{"ground": {"height_m": 0}, "boxes": [{"center_m": [0, 0], "half_extents_m": [1, 1, -2]}]}"#));
    cases.push(case("figure --mjcf {W}/f.xml --scene nowhere", "nowhere"));

    // Frames of `silhouettes`.
    cases.push(case("silhouettes --frames {W}/frames --out {W}/out", "no PNG or BMP frames").setup(|_, w| std::fs::create_dir_all(w.join("frames")).unwrap()));
    cases.push(case("silhouettes --frames {W}/missing --out {W}/out", "missing"));
    cases.push(case("silhouettes --frames {W}/frames --out {W}/out", "000000.png").file("frames/000000.png", b"\x89PNG\r\n\x1a\nnot really"));
    cases.push(case("silhouettes --frames {F}/frames --background {W}/empty.png --out {W}/out", "empty.png"));
    cases.push(case("silhouettes --frames {F}/frames --background {W}/bg.png --out {W}/out", "bg.png").file("bg.png", "not an image"));
}

/// The cases of options past their bounds, settings files and degenerate results.
fn option_cases(cases: &mut Vec<Case>) {
    let track = "track {F}/seq --overlay-every 0 --out {W}/out";
    cases.push(case(&format!("{track} --prior physics"), "need training motions"));
    let track = "track {F}/seq --prior smooth --overlay-every 0 --out {W}/out";
    for (option, fragment) in [
        ("--particles 18446744073709551615", "--particles = 18446744073709551615"),
        ("--particles 10000000", "--particles = 10000000"),
        ("--particles 0", "--particles = 0"),
        ("--filter apf --layers 1000000", "--layers = 1000000"),
        ("--filter apf --layers 0", "--layers = 0"),
        ("--init {W}/missing.motion.json", "missing.motion.json"),
        ("--init {F}/m.motion.json:99", "past the last frame"),
        ("--init {F}/m.motion.json:99999999999999999999999", "m.motion.json"),
        ("--figure {W}/fig.json", "fig.json"),
        ("--train {W}/nothing", "nothing"),
    ] {
        cases.push(case(&format!("{track} {option}"), fragment).file("fig.json", "{\"dimensions\": 3}"));
    }
    cases.push(case(&format!("{track} --particles many"), "--particles").usage());
    cases.push(case(&format!("{track} --particles 18446744073709551616"), "--particles").usage());
    let config = |toml: &str, fragment: &str| case(&format!("{track} --config {{W}}/c.toml"), fragment).file("c.toml", toml);
    let config_cases: Vec<(String, &str)> = vec![
        ("[likelihood]\ndownscale = 0\n".into(), "likelihood.downscale = 0"),
        ("[likelihood]\ndownscale = 1000\n".into(), "likelihood.downscale = 1000"),
        ("[likelihood]\ntemperature = -1\n".into(), "likelihood.temperature = -1"),
        ("[likelihood]\nkeypoint_weight = -1\n".into(), "likelihood.keypoint_weight = -1"),
        ("[likelihood]\nkeypoint_scale_px = 0\n".into(), "likelihood.keypoint_scale_px = 0"),
        ("[likelihood]\ncoarse_layers = 1000\n".into(), "likelihood.coarse_layers = 1000"),
        ("[likelihood]\ntemperature = 0\n".into(), "likelihood.temperature = 0"),
        ("[likelihood]\ntemperature = nan\n".into(), "likelihood.temperature = NaN"),
        ("[likelihood]\nalpha = 2\n".into(), "likelihood.alpha = 2"),
        ("particles = 0\n".into(), "particles = 0"),
        ("particles = 10000000\n".into(), "particles = 10000000"),
        ("noise_scale = 1e308\n".into(), "noise_scale = 1e308"),
        ("rho = -0.5\n".into(), "rho = -0.5"),
        ("survival_rate = 0\n".into(), "survival_rate = 0"),
        ("side_jump_share = 1.5\n".into(), "side_jump_share = 1.5"),
        ("turn_jump_rad = 4\n".into(), "turn_jump_rad = 4"),
        ("[switching]\np_active = nan\n".into(), "switching.p_active = NaN"),
        ("[switching]\np_active_after_impact = 3\n".into(), "switching.p_active_after_impact = 3"),
        ("[controller]\nc_alpha = inf\n".into(), "controller.c_alpha = inf"),
        ("[physics]\ntimestep_s = 1\n".into(), "physics.timestep_s = 1"),
        ("[resimulation]\ntarget_path = \"curvy\"\n".into(), "unknown variant `curvy`, expected `step` or `linear`"),
        ("[physics]\njoint_damping = -1\n".into(), "physics.joint_damping = -1"),
        ("[physics]\nbalance_support_m = [0.3, 0.1]\n".into(), "physics.balance_support_m[1] = 0.1"),
        ("filter = { kind = \"apf\", layers = 1000000 }\n".into(), "filter.layers = 1000000"),
        ("unknown = 1\n".into(), "line 1: unknown field `unknown`"),
        ("particles = \"many\"\n".into(), "line 1"),
        ("particles = [\n".into(), "c.toml"),
        (format!("# {}\nparticles = \"x\"\n", "z".repeat(54_000)), "line 2"),
        (format!("prior = \"{}\"\n", "p".repeat(54_000)), "line 1"),
    ];
    for (toml, fragment) in config_cases {
        cases.push(config(&toml, fragment));
    }
    cases.push(case(&format!("{track} --config {{W}}/missing.toml"), "missing.toml"));
    for (setting, fragment) in [
        ("nonsense", "--set `nonsense` is not KEY=VALUE"),
        ("likelihood.downscale=0", "likelihood.downscale = 0"),
        ("particles=many", "--set: line 1"),
        ("likelihood..alpha=1", "sections joined by dots"),
        ("particles.x=1", "--set: line 1: invalid type: map"),
        ("unknown=1", "unknown field `unknown`"),
    ] {
        cases.push(case(&format!("{track} --set {setting}"), fragment));
    }
    cases.push(case(&format!("{track} --config {{W}}/c.toml --set particles.x=1"), "`particles` is a setting, not a section").file("c.toml", "particles = 5\n"));
    // Nesting 100,000 deep in the JSON and TOML parsers: a limit, not a stack overflow.
    let deep = |open: &str, close: &str| format!("{}{}", open.repeat(100_000), close.repeat(100_000));
    cases.push(case(&format!("{track} --config {{W}}/deep.toml"), "recursion limit").file("deep.toml", format!("particles = {}\n", deep("[", "]"))));
    cases.push(case("simulate --seconds 0.1 --scene {W}/deep.json --out {W}/o.motion.json", "recursion limit").file("deep.json", format!("{{\"ground\": {}}}", deep("[", "]"))));
    cases.push(case("export {W}/deep.motion.json --bvh {W}/o.bvh", "field `fps`: invalid type: sequence").file("deep.motion.json", format!("{{\"fps\": {}}}", deep("[", "]"))));
    cases.push(case("cameras {W}/deep.json --out {W}/c.json", "recursion limit").file("deep.json", deep("[", "]")));
    cases.push(case("track {W}/seq --prior smooth --out {W}/out", "recursion limit").setup(|f, w| {
        copy_sequence(f, w);
        std::fs::write(w.join("seq/sequence.json"), format!("{{\"cameras\": {}}}", "[".repeat(100_000))).unwrap();
    }));
    cases.push(case("import {W}/deep.txt --skeleton {W}/deep.txt --out {W}/o.motion.json", "not a DeepMimic character").file("deep.txt", deep("{\"a\":", "}")));

    for (line, fragment) in [
        ("simulate --seconds 1e308 --out {W}/o.motion.json", "--seconds = 1e308"),
        ("simulate --seconds 0 --out {W}/o.motion.json", "--seconds = 0"),
        ("simulate --seconds=-1 --out {W}/o.motion.json", "--seconds = -1"),
        ("simulate --seconds NaN --out {W}/o.motion.json", "--seconds = NaN"),
        ("simulate --seconds inf --out {W}/o.motion.json", "--seconds = inf"),
        ("simulate --seconds 1 --fps 1e9 --out {W}/o.motion.json", "--fps = 1e9"),
        ("simulate --seconds 3600 --fps 1000 --out {W}/o.motion.json", "1000000 frames"),
        ("simulate --seconds 1 --fps 0 --out {W}/o.motion.json", "--fps = 0"),
        ("simulate --seconds 1 --drop=-5 --out {W}/o.motion.json", "--drop = -5"),
        ("simulate --seconds 1 --drop 1e308 --out {W}/o.motion.json", "--drop = 1e308"),
        ("simulate --seconds 1 --policy active --out {W}/o.motion.json", "needs training motions"),
        ("simulate --seconds 1 --init {W}/missing.motion.json --out {W}/o.motion.json", "missing.motion.json"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --seconds=-1", "--seconds = -1"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --seconds 0", "--seconds = 0"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --seconds NaN", "--seconds = NaN"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --seconds 1e308", "--seconds = 1e308"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --fps 1e9", "--fps = 1e9"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --fps=-30", "--fps = -30"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --turn-carry 1.5", "--turn-carry = 1.5"),
        ("replay {W}/missing.bvh --train {F}/m.motion.json", "missing.bvh"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --set regression.k", "is not KEY=VALUE"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --set regression.w=2", "regression.w"),
        ("replay {F}/m.motion.json --train {F}/m.motion.json --config {W}/missing.toml", "missing.toml"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --set controller.c_beta=-1 --out {W}/out", "controller.c_beta"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --set =1 --out {W}/out", "the key must be"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --set regression.posture_pull_s=-1 --out {W}/out", "regression.posture_pull_s"),
        ("synth --motion {F}/m.motion.json --rig mono --fps 1000000 --out {W}/out", "--fps = 1000000"),
        ("synth --motion {F}/m.motion.json --rig mono --fps 0 --out {W}/out", "--fps = 0"),
        ("synth --motion {F}/m.motion.json --rig mono --shape-jitter 5 --out {W}/out", "--shape-jitter = 5"),
        ("synth --motion {F}/m.motion.json --rig ring9 --out {W}/out", "--rig `ring9`"),
        ("synth --motion {F}/m.motion.json --rig mono --scene stairs:0.5 --out {W}/out", "whole number"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --horizons 0.1:0.2:1e-12 --out {W}/out", "past the bound of 1000"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --horizons 0:0.2:0.1 --out {W}/out", "--horizons FIRST = 0"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --horizons 0.2:0.1:0.1 --out {W}/out", "--horizons LAST = 0.1"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --horizons 0.1:1e308:0.1 --out {W}/out", "--horizons LAST = 1e308"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --horizons 0.1:0.2:nan --out {W}/out", "--horizons STEP = NaN"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --horizons 0.1:0.2 --out {W}/out", "is not FIRST:LAST:STEP"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --horizons a:b:c --out {W}/out", "is not FIRST:LAST:STEP"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --noise-levels 0,1e308 --out {W}/out", "--noise-levels = 1e308"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --noise-levels 0,x --out {W}/out", "not a list of numbers"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --stride 0 --out {W}/out", "--stride = 0"),
        ("predict --train {F}/m.motion.json --test {F}/m.motion.json --out {W}/out", "no starting poses"),
        ("predict --train {F}/m.motion.json --test {W}/one.motion.json --out {W}/out", "no starting poses"),
        ("bench {F}/seq --train {F}/m.motion.json --seeds 18446744073709551615 --out {W}/out", "--seeds = 18446744073709551615"),
        ("bench {F}/seq --train {F}/m.motion.json --seeds 0 --out {W}/out", "--seeds = 0"),
        ("bench {F}/seq --train {F}/m.motion.json --particles 10000000 --out {W}/out", "--particles = 10000000"),
        ("bench {F}/seq --train {F}/m.motion.json --methods apf1000000-smooth --out {W}/out", "layers = 1000000"),
        ("bench {F}/seq --train {F}/m.motion.json --methods pf-magic --out {W}/out", "`pf-magic`"),
        ("bench {W}/nowhere --train {F}/m.motion.json --out {W}/out", "nowhere"),
        ("demo --particles 0 --out {W}/out", "--particles = 0"),
        ("demo --particles 10000000 --out {W}/out", "--particles = 10000000"),
        ("demo --mocap {W}/nowhere --out {W}/out", "no cmu-asfamc/02/02_01.amc here"),
        ("figure --height 1e308", "height_m"),
        ("figure --height 4", "height_m"),
        ("figure --mass=-70", "mass_kg"),
        ("figure --mass NaN", "mass_kg"),
        ("eval {F}/m.motion.json --truth {W}/late.joints.csv", "do not overlap in time"),
        ("eval {F}/m.motion.json --truth {W}/nopelvis.joints.csv", "no pelvis marker"),
        ("eval {F}/m.motion.json --truth {W}/missing.joints.csv", "missing.joints.csv"),
        ("eval {W}/track --truth {F}/m.motion.json", "frame times for"),
        ("eval {W}/track2 --truth {F}/m.motion.json", "not after"),
        ("eval {F}/m.motion.json --truth {F}/m.motion.json --scene ledge:x", "scene `ledge:x`"),
    ] {
        cases.push(case(line, fragment).setup(|f, w| {
            let csv = std::fs::read_to_string(f.join("m.joints.csv")).unwrap();
            let mut late = String::new();
            for (n, row) in csv.lines().enumerate() {
                if n == 0 {
                    late.push_str(row);
                } else {
                    let (frame, rest) = row.split_once(',').unwrap();
                    let (time, values) = rest.split_once(',').unwrap();
                    late.push_str(&format!("\n{frame},{},{values}", time.parse::<f64>().unwrap() + 100.0));
                }
            }
            std::fs::write(w.join("late.joints.csv"), late).unwrap();
            let header = csv.lines().next().unwrap().to_string();
            let columns: Vec<usize> = header.split(',').enumerate().filter(|(_, c)| !c.starts_with("pelvis")).map(|(i, _)| i).collect();
            let no_pelvis: Vec<String> = csv.lines().map(|row| { let cells: Vec<&str> = row.split(',').collect(); columns.iter().map(|&i| cells[i]).collect::<Vec<_>>().join(",") }).collect();
            std::fs::write(w.join("nopelvis.joints.csv"), no_pelvis.join("\n")).unwrap();
            let mut motion: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(f.join("m.motion.json")).unwrap()).unwrap();
            motion["frames"].as_array_mut().unwrap().truncate(1);
            std::fs::write(w.join("one.motion.json"), motion.to_string()).unwrap();
            for track in ["track", "track2"] {
                std::fs::create_dir_all(w.join(track)).unwrap();
                std::fs::copy(f.join("m.motion.json"), w.join(track).join("track.motion.json")).unwrap();
            }
            let rows: Vec<&str> = csv.lines().collect();
            std::fs::write(w.join("track/track.joints.csv"), rows[..3].join("\n")).unwrap();
            let mut swapped: Vec<&str> = rows.clone();
            swapped.swap(2, 3);
            std::fs::write(w.join("track2/track.joints.csv"), swapped.join("\n")).unwrap();
        }));
    }
    cases.push(case("simulate --seconds 1", "--out").usage());
    cases.push(case("frobnicate", "frobnicate").usage());
}

/// Runs one case; returns what went wrong, if anything.
fn check(case: &Case, index: usize) -> Result<(), String> {
    let fixture = fixture();
    let work = fixture.dir.parent().unwrap().join(format!("dynatrack-bad-inputs-{}-case{index}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    for (name, contents) in &case.files {
        let path = work.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, contents).unwrap();
    }
    if let Some(setup) = case.setup {
        setup(&fixture.dir, &work);
    }
    let args: Vec<String> = case.args.iter().map(|a| a.replace("{F}", &fixture.dir.to_string_lossy()).replace("{W}", &work.to_string_lossy())).collect();
    let shown = args.join(" ");
    let shown = if shown.len() > 200 { format!("{}…", &shown[..shown.char_indices().nth(200).map_or(shown.len(), |(i, _)| i)]) } else { shown };
    let (fixture_before, work_before) = (snapshot(&fixture.dir), snapshot(&work));
    let output = dynatrack(&args, &work);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    let result = (|| {
        if output.status.code() != Some(case.code) {
            return Err(format!("exit {:?}, expected {}: {stderr}", output.status.code(), case.code));
        }
        if stderr.contains("panicked") {
            return Err(format!("panicked: {stderr}"));
        }
        if case.code == ERROR && (lines.len() != 1 || !lines[0].starts_with("error: ") || lines[0].chars().count() > MAX_MESSAGE_CHARS) {
            return Err(format!("not one short error line ({} lines, {} chars): {}", lines.len(), stderr.chars().count(), stderr.chars().take(600).collect::<String>()));
        }
        if !stderr.contains(&case.fragment) {
            return Err(format!("message lacks `{}`: {stderr}", case.fragment));
        }
        if snapshot(&fixture.dir) != fixture_before {
            return Err("the fixture changed".into());
        }
        let after = snapshot(&work);
        if after != work_before {
            let changed: Vec<_> = after.keys().chain(work_before.keys()).filter(|k| after.get(*k) != work_before.get(*k)).take(3).collect();
            return Err(format!("the work folder changed: {changed:?}"));
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&work);
    result.map_err(|e| format!("`dynatrack {shown}`: {e}"))
}

#[test]
fn every_bad_input_is_one_clear_error_and_changes_nothing() {
    let mut cases = Vec::new();
    import_cases(&mut cases);
    output_cases(&mut cases);
    data_cases(&mut cases);
    option_cases(&mut cases);
    assert!(cases.len() >= 200, "{} cases", cases.len());
    // Two runners share the cases (the machine has two cores).
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| loop {
                let index = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(case) = cases.get(index) else { break };
                if let Err(failure) = check(case, index) {
                    failures.lock().unwrap().push(failure);
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    let _ = std::fs::remove_dir_all(&fixture().dir);
    println!("bad inputs: {} cases, {} passed, {} failed", cases.len(), cases.len() - failures.len(), failures.len());
    assert!(failures.is_empty(), "{} of {} cases failed:\n{}", failures.len(), cases.len(), failures.join("\n"));
}
