//! The sole learned from real walks: where the rigid foot of the paper's figure meets the floor
//! in the capture itself.

use body::markers::SOLES;
use mocap::{import, with_learned_sole, ImportOptions, Motion};
use testdata::fixture;

fn walk(path: &str) -> Motion {
    import(&fixture(path), &ImportOptions::default(), |_, _| {}).unwrap_or_else(|e| panic!("{e}")).motion
}

/// Per foot and frame, the heights of its heel and of its lowest sole point above the floor, m.
fn heel_and_lowest(figure: &body::Figure, motion: &Motion) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for q in motion.frames() {
        let frames = figure.forward(q);
        for side in 0..2 {
            let shank = [body::Segment::LShank, body::Segment::RShank][side];
            let lowest = (0..body::SOLE_SAMPLES).map(|i| frames.point(shank, &figure.sole().point(figure.dimensions(), i)).z).fold(f64::INFINITY, f64::min);
            let heel = frames.point(shank, &figure.markers()[SOLES[side][1]].offset).z;
            out.push((heel, lowest));
        }
    }
    out
}

#[test]
fn a_walk_stands_on_its_learned_sole_heel_and_toe() {
    for path in ["mocap/cmu-asfamc/02/02_01.amc", "mocap/bvh/16_11.bvh", "mocap/bvh/16_15_snu.bvh"] {
        let motion = walk(path);
        let flat = heel_and_lowest(motion.figure(), &motion);
        let learned_figure = with_learned_sole(motion.figure().clone(), std::slice::from_ref(&motion));
        let learned = heel_and_lowest(&learned_figure, &motion);
        let share = |v: &[(f64, f64)], test: &dyn Fn(&(f64, f64)) -> bool| v.iter().filter(|x| test(x)).count() as f64 / v.len() as f64;
        // On the foot box's flat bottom the heel of these walks never reaches the floor (their
        // stance shanks lean forward over a foot rigid with them); on the learned sole it
        // lands, and the feet are on the floor as often.
        let heel_down = |x: &(f64, f64)| x.0 < 0.01;
        let planted = |x: &(f64, f64)| x.1 < 0.01;
        assert!(share(&flat, &heel_down) == 0.0, "{path}: flat heel down {:.3}", share(&flat, &heel_down));
        assert!(share(&learned, &heel_down) > 0.03, "{path}: learned heel down {:.3}", share(&learned, &heel_down));
        assert!(share(&learned, &planted) >= 0.9 * share(&flat, &planted), "{path}: planted {:.3} against {:.3}", share(&learned, &planted), share(&flat, &planted));
        // The sole is the envelope of the floor: no frame's foot is more than 1 cm through it.
        let through = learned.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        assert!(through > -0.01, "{path}: a foot {:.1} mm through the floor", -1000.0 * through);
    }
}
