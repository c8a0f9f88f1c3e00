//! Property tests of every parser: each starts from a good file of its format, made here, and
//! reads mutated copies of it (bytes deleted, inserted, replaced, ranges duplicated, tokens
//! such as `1e308`, `nan`, `{` or `JOINT` spliced in) and fully random bytes; the property is
//! that the parser returns (a value or an error) and never panics. [`CASES`] cases per parser
//! keep the whole file to a few seconds (a run of 20,000 per parser, about a minute, found no
//! panic either); a crash found is to be kept as a regression test at the end of this file
//! (proptest also records its seed under `proptest-regressions/`).

use body::Figure;
use synth::{synthesize, Noise, SynthOptions};
use mocap::{read_asf_amc, read_bvh, read_deepmimic, read_tracks, write_bvh, write_tracks, LengthUnit, Motion, UpAxis};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use vision::{
    cameras_to_json, cameras_to_pose2sim_toml, keypoint_track_to_json, load_bouguet_cal, load_cameras_json, load_keypoint_track, load_opencv_yaml, load_pose2sim_toml, load_qualisys, rig, Keypoint,
    KeypointTrack, Mask, Sequence,
};

/// Cases per parser.
const CASES: u32 = 1000;

/// Tokens that break parsers: huge, tiny and non-finite numbers, delimiters, keywords.
const TOKENS: [&str; 24] = [
    "1e308", "-1e308", "nan", "inf", "-0", "0", "-1", "4294967296", "18446744073709551616", "1e-300", "{", "}", "[", "]", "\"",
    ",", ":", "\n", "JOINT j\n{\nOFFSET 0 0 0\nCHANNELS 0\n", "End Site", "MOTION", "Frames: 1000000000", "\u{0}", "ü",
];

/// One edit of an input.
#[derive(Clone, Debug)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, bytes: Vec<u8> },
    Replace { at: usize, byte: u8 },
    Duplicate { at: usize, len: usize },
    Token { at: usize, token: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..64usize).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..16)).prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Replace { at, byte }),
        (any::<usize>(), 1..256usize).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, token)| Mutation::Token { at, token }),
    ]
}

/// `seed` after `mutations`, or random bytes when there are none.
fn mutate(seed: &[u8], mutations: &[Mutation], random: &[u8]) -> Vec<u8> {
    if mutations.is_empty() {
        return random.to_vec();
    }
    let mut bytes = seed.to_vec();
    for m in mutations {
        let at = |i: usize| if bytes.is_empty() { 0 } else { i % (bytes.len() + 1) };
        match m {
            Mutation::Delete { at: i, len } => {
                let start = at(*i);
                let end = (start + len).min(bytes.len());
                bytes.drain(start..end);
            }
            Mutation::Insert { at: i, bytes: new } => {
                let start = at(*i);
                bytes.splice(start..start, new.iter().copied());
            }
            Mutation::Replace { at: i, byte } => {
                if !bytes.is_empty() {
                    let index = i % bytes.len();
                    bytes[index] = *byte;
                }
            }
            Mutation::Duplicate { at: i, len } => {
                let start = at(*i);
                let end = (start + len).min(bytes.len());
                let copy: Vec<u8> = bytes[start..end].to_vec();
                bytes.splice(start..start, copy);
            }
            Mutation::Token { at: i, token } => {
                let start = at(*i);
                bytes.splice(start..start, TOKENS[*token].bytes());
            }
        }
    }
    bytes
}

/// An input: up to 8 mutations of the seed (none: 0-512 random bytes instead).
fn input() -> impl Strategy<Value = (Vec<Mutation>, Vec<u8>)> {
    (proptest::collection::vec(mutation(), 0..8), proptest::collection::vec(any::<u8>(), 0..512))
}

fn config() -> ProptestConfig {
    ProptestConfig { cases: CASES, max_shrink_iters: 200, ..ProptestConfig::default() }
}

/// A fresh scratch folder for one case.
fn scratch() -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("dynatrack-fuzz-{}-{}", std::process::id(), NEXT.fetch_add(1, Ordering::Relaxed)));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `bytes` to `dir/name` and returns the path.
fn file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A short motion of the default figure, waving its arms.
fn motion() -> &'static Motion {
    static MOTION: OnceLock<Motion> = OnceLock::new();
    MOTION.get_or_init(|| {
        let figure = Figure::default();
        let frames = (0..4)
            .map(|f| {
                let mut q = figure.neutral_pose();
                q[2] = 0.93;
                for (dof, v) in q.iter_mut().enumerate().skip(6) {
                    *v += 0.1 * ((dof + f) as f64).sin();
                }
                q
            })
            .collect();
        Motion::new(figure, 30.0, frames).unwrap()
    })
}

/// A two-frame, two-view sequence folder rendered once, its `sequence.json` text, and one mask's
/// PNG bytes.
fn sequence() -> &'static (PathBuf, Vec<u8>, Vec<u8>) {
    static SEQUENCE: OnceLock<(PathBuf, Vec<u8>, Vec<u8>)> = OnceLock::new();
    SEQUENCE.get_or_init(|| {
        let dir = scratch().join("seq");
        let cameras: Vec<_> = rig("ring4").unwrap().into_iter().take(2).collect();
        let options = SynthOptions { fps: 30.0, shape_jitter: 0.0, noise: Noise::None, seed: 1, scene: "flat".into(), keypoints: None };
        let two_frames = Motion::new(motion().figure().clone(), 30.0, motion().frames()[..2].to_vec()).unwrap();
        synthesize(&two_frames, &cameras, &options, &dir, |_, _| {}).unwrap();
        let json = std::fs::read(dir.join("sequence.json")).unwrap();
        let png = std::fs::read(dir.join("C1/000000.png")).unwrap();
        (dir, json, png)
    })
}

const ASF: &str = ":version 1.10\n:name t\n:units\n  mass 1.0\n  length 1.0\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n  begin\n    id 1\n    name lfemur\n    direction 0 -1 0\n    length 1\n    axis 0 0 0 XYZ\n    dof rx ry rz\n  end\n  begin\n    id 2\n    name ltibia\n    direction 0 -1 0\n    length 1\n    axis 0 0 0 XYZ\n    dof rx\n  end\n:hierarchy\n  begin\n    root lfemur\n    lfemur ltibia\n  end\n";

const AMC: &str = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nlfemur 10 0 0\nltibia 5\n2\nroot 0 0 1 0 0 0\nlfemur 12 0 0\nltibia 6\n";

const CHARACTER: &str = r#"{"Skeleton": {"Joints": [{"ID": 0, "Name": "root", "Type": "none", "Parent": -1, "AttachX": 0, "AttachY": 0, "AttachZ": 0, "AttachThetaX": 0, "AttachThetaY": 0, "AttachThetaZ": 0}, {"ID": 1, "Name": "chest", "Type": "spherical", "Parent": 0, "AttachX": 0, "AttachY": 0.2, "AttachZ": 0, "AttachThetaX": 0, "AttachThetaY": 0, "AttachThetaZ": 0}, {"ID": 2, "Name": "knee", "Type": "revolute", "Parent": 0, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0, "AttachThetaX": 0, "AttachThetaY": 0, "AttachThetaZ": 0}]}, "BodyDefs": []}"#;

const DEEPMIMIC: &str = r#"{"Loop": "wrap", "Frames": [[0.0333, 0, 0.9, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.1], [0.0333, 0.01, 0.9, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.2]]}"#;

const INTRI: &str = "%YAML:1.0\n---\nK_01: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [ 500., 0., 320.,\n 0., 510., 240., 0., 0., 1. ]\ndist_01: !!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n  data: [ -0.1, 0.01, 0., 0., 0. ]\n";

const EXTRI: &str = "%YAML:1.0\n---\nR_01: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.1, -0.2, 0.05 ]\nT_01: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.5, 0.2, 3.0 ]\n";

fn cal() -> String {
    (0..22).map(|i| if [0, 1].contains(&i) { "500" } else if [10, 14, 18].contains(&i) { "1" } else { "0.5" }).collect::<Vec<_>>().join("\n")
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn bvh_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let path = file(&dir, "m.bvh", &mutate(write_bvh(motion()).as_bytes(), &mutations, &random));
        let _ = read_bvh(&path, None, UpAxis::Y);
        let _ = read_bvh(&path, Some(LengthUnit::Metres), UpAxis::Z);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn bvh_import_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let path = file(&dir, "m.bvh", &mutate(write_bvh(motion()).as_bytes(), &mutations, &random));
        let _ = mocap::import(&path, &mocap::ImportOptions::default(), |_, _| {});
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn asf_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let asf = file(&dir, "t.asf", &mutate(ASF.as_bytes(), &mutations, &random));
        let amc = file(&dir, "t_01.amc", AMC.as_bytes());
        let _ = read_asf_amc(&asf, &amc, 120.0, None, UpAxis::Y);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn amc_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let asf = file(&dir, "t.asf", ASF.as_bytes());
        let amc = file(&dir, "t_01.amc", &mutate(AMC.as_bytes(), &mutations, &random));
        let _ = read_asf_amc(&asf, &amc, 120.0, None, UpAxis::Y);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn joint_csv_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let path = file(&dir, "m.csv", &mutate(write_tracks(motion()).as_bytes(), &mutations, &random));
        let _ = read_tracks(&path, UpAxis::Z, None);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn deepmimic_never_panics((mutations, random) in input(), character in any::<bool>()) {
        let dir = scratch();
        let (character_bytes, motion_bytes) = if character {
            (mutate(CHARACTER.as_bytes(), &mutations, &random), DEEPMIMIC.as_bytes().to_vec())
        } else {
            (CHARACTER.as_bytes().to_vec(), mutate(DEEPMIMIC.as_bytes(), &mutations, &random))
        };
        let character_path = file(&dir, "character.txt", &character_bytes);
        let motion_path = file(&dir, "motion.txt", &motion_bytes);
        let _ = read_deepmimic(&character_path, &motion_path, UpAxis::Y);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn motion_json_never_panics((mutations, random) in input()) {
        let bytes = mutate(motion().to_json().as_bytes(), &mutations, &random);
        let _ = Motion::from_json(&String::from_utf8_lossy(&bytes), Path::new("m.motion.json"));
    }

    #[test]
    fn camera_json_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let path = file(&dir, "c.json", &mutate(cameras_to_json(&rig("ring4").unwrap()).as_bytes(), &mutations, &random));
        let _ = load_cameras_json(&path);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn bouguet_cal_never_panics((mutations, random) in input(), width in 0..20_000u32, height in 0..20_000u32) {
        let dir = scratch();
        let path = file(&dir, "c.cal", &mutate(cal().as_bytes(), &mutations, &random));
        let _ = load_bouguet_cal(&path, "c", width, height);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn qualisys_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let seed = std::fs::read(testdata::fixture("real/pose2sim/Calib.qca.txt")).unwrap();
        let _ = load_qualisys(&file(&dir, "c.qca.txt", &mutate(&seed, &mutations, &random)));
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn pose2sim_toml_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let path = file(&dir, "Calib.toml", &mutate(cameras_to_pose2sim_toml(&rig("ring4").unwrap()).as_bytes(), &mutations, &random));
        let _ = load_pose2sim_toml(&path);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn keypoint_track_never_panics((mutations, random) in input()) {
        let dir = scratch();
        let track: KeypointTrack = vec![Some(vec![Keypoint { x: 1.5, y: 2.5, visibility: 0.9 }; 33]), None];
        let path = file(&dir, "k.json", &mutate(keypoint_track_to_json(&track).as_bytes(), &mutations, &random));
        let _ = load_keypoint_track(&path, 2);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn opencv_yaml_never_panics((mutations, random) in input(), intrinsics in any::<bool>()) {
        let dir = scratch();
        let (intri, extri) = if intrinsics {
            (mutate(INTRI.as_bytes(), &mutations, &random), EXTRI.as_bytes().to_vec())
        } else {
            (INTRI.as_bytes().to_vec(), mutate(EXTRI.as_bytes(), &mutations, &random))
        };
        let _ = load_opencv_yaml(&file(&dir, "intri.yml", &intri), &file(&dir, "extri.yml", &extri), 640, 480);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn sequence_json_never_panics((mutations, random) in input()) {
        let (dir, json, _) = sequence();
        let copy = scratch();
        for entry in ["C1", "C2"] {
            std::fs::create_dir_all(copy.join(entry)).unwrap();
            for frame in ["000000.png", "000001.png"] {
                std::fs::copy(dir.join(entry).join(frame), copy.join(entry).join(frame)).unwrap();
            }
        }
        file(&copy, "sequence.json", &mutate(json, &mutations, &random));
        if let Ok(sequence) = Sequence::load(&copy) {
            let _ = track::sequence_scene(&sequence);
            let _ = sequence.masks(0);
        }
        let _ = std::fs::remove_dir_all(copy);
    }

    #[test]
    fn scene_json_never_panics((mutations, random) in input(), stairs in any::<bool>()) {
        let dir = scratch();
        let seed = if stairs { physics::Scene::stairs(3, 0.17, 0.3, 1.0) } else { physics::Scene::ledge(0.5) };
        let path = file(&dir, "s.json", &mutate(seed.to_json().as_bytes(), &mutations, &random));
        if let Ok(scene) = physics::Scene::resolve(&path.to_string_lossy()) {
            let _ = physics::mjcf(&Figure::default(), &scene, &physics::PhysicsConfig::default());
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn scene_names_never_panic(name in "(flat|stairs|ledge)(:[-0-9.e]{0,8}){0,5}") {
        let _ = physics::Scene::resolve(&name);
    }

    #[test]
    fn config_toml_never_panics((mutations, random) in input()) {
        let seed = toml::to_string(&track::TrackConfig::default()).unwrap();
        let bytes = mutate(seed.as_bytes(), &mutations, &random);
        if let Ok(config) = toml::from_str::<track::TrackConfig>(&String::from_utf8_lossy(&bytes)) {
            let _ = config.validate();
        }
    }

    #[test]
    fn mask_images_never_panic((mutations, random) in input()) {
        let (_, _, png) = sequence();
        let dir = scratch();
        let path = file(&dir, "m.png", &mutate(png, &mutations, &random));
        let _ = Mask::load(&path);
        let _ = std::fs::remove_dir_all(dir);
    }
}
