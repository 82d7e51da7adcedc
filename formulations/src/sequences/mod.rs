//! The search that the enumerated MILP and the DVZ share: the mode sequences (blocked and
//! one-switch, with or without stop), their rollouts (forward Euler or the exact arc), the
//! stage cost of (16) and the tie-break; and the move blocks they are made over.

mod blocks;

pub use blocks::{
    block_count, block_of_step, check_move_blocks, sequence_count, MAX_HORIZON, MAX_SEQUENCES,
};

use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::Scene;
use nalgebra::{UnitComplex, Vector2};

/// Every sequence of `modes` modes over the steps of `block_of_step` that keeps one mode per
/// block, in lexicographic order of the blocks' modes (the all-stop sequence first).
pub fn blocked_sequences(modes: usize, block_of_step: &[usize]) -> Vec<Vec<usize>> {
    let blocks = block_count(block_of_step);
    let count = modes.pow(blocks as u32);
    (0..count)
        .map(|mut code| {
            let mut per_block = vec![0; blocks];
            for b in (0..blocks).rev() {
                per_block[b] = code % modes;
                code /= modes;
            }
            block_of_step.iter().map(|&b| per_block[b]).collect()
        })
        .collect()
}

/// Adds every sequence that holds one mode for k steps and another for the rest
/// (k = 1..N-1) that the blocks of `block_of_step` cannot say, i.e. whose switch falls inside
/// a block: "act now, then stop" for any k (`docs/formulation.md`, section 5).
pub fn add_one_switch_sequences(
    sequences: &mut Vec<Vec<usize>>,
    modes: usize,
    block_of_step: &[usize],
) {
    let horizon = block_of_step.len();
    for a in 0..modes {
        for b in (0..modes).filter(|&b| b != a) {
            for k in (1..horizon).filter(|&k| block_of_step[k - 1] == block_of_step[k]) {
                sequences.push((0..horizon).map(|t| if t < k { a } else { b }).collect());
            }
        }
    }
}

/// The candidate sequences: every blocked one, and with `one_switch` the one-switch ones;
/// without `stop_in_sequences` only those that never stop (the paper's m = 2: stop is the
/// fallback of Remark 3.1, not a mode; `docs/formulation.md`, section 10).
pub fn candidate_sequences(
    modes: usize,
    block_of_step: &[usize],
    one_switch: bool,
    stop_in_sequences: bool,
) -> Vec<Vec<usize>> {
    let mut all = blocked_sequences(modes, block_of_step);
    if one_switch {
        add_one_switch_sequences(&mut all, modes, block_of_step);
    }
    if !stop_in_sequences {
        all.retain(|s| !s.contains(&STOP));
    }
    all
}

/// The distance cost (16) of one robot's predicted `poses` (p_{k+1} .. p_{k+N}) towards
/// `reference`: with `from_now` over t = k .. k+N-1 as the paper sums it (p_k, where the
/// robot stands, counts and p_{k+N} does not), else over t = k+1 .. k+N.
pub fn stage_cost(now: &Point, poses: &[Pose], reference: &Point, from_now: bool) -> f64 {
    let predicted = |ps: &[Pose]| -> f64 { ps.iter().map(|p| p.point().distance(reference)).sum() };
    match (from_now, poses.split_last()) {
        (true, Some((_, before_last))) => now.distance(reference) + predicted(before_last),
        _ => predicted(poses),
    }
}

/// Cost of waiting one step at step t, times N - t (m): far below any distance the modes
/// make in a sample, it only breaks ties.
pub const IDLE_COST_M: f64 = 1e-4;

/// Cost of one moving step (m): far below [`IDLE_COST_M`], it only breaks the ties that
/// are left.
pub const MOTION_COST_M: f64 = 1e-6;

/// The tie-break of a sequence (`docs/formulation.md`, section 5): [`IDLE_COST_M`] (N - t)
/// for every stop at step t that a move follows (waiting), so that of two sequences with the
/// same end the one that acts first is cheaper; and [`MOTION_COST_M`] per moving step, so
/// that a robot with nothing to gain stops rather than moves.
pub fn tie_break(sequence: &[usize]) -> f64 {
    let n = sequence.len();
    let last_move = sequence.iter().rposition(|&m| m != STOP);
    let waiting: f64 = sequence
        .iter()
        .enumerate()
        .filter(|&(t, &m)| m == STOP && last_move.is_some_and(|l| t < l))
        .map(|(t, _)| IDLE_COST_M * (n - t) as f64)
        .sum();
    let moving = sequence.iter().filter(|&&m| m != STOP).count();
    waiting + MOTION_COST_M * moving as f64
}

/// One mode's step: move by `advance` in the robot's frame, then turn by T omega. Forward
/// Euler (7) advances T v along the heading; the exact arc of the mode's constant wheel
/// speeds ends (v / omega) (sin T omega, 1 - cos T omega) away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeStep {
    /// The displacement in the robot's frame at the step's start (m).
    pub advance: Vector2<f64>,
    /// T omega (rad).
    pub turn_rad: f64,
    /// The turn as a rotation.
    pub rotation: UnitComplex<f64>,
}

impl ModeStep {
    /// The step of every mode of `scene`: forward Euler (7), or with `exact_arcs` the arc.
    pub fn of_modes(scene: &Scene, exact_arcs: bool) -> Vec<ModeStep> {
        let dt = scene.sample_time_s;
        scene
            .modes
            .unicycles(scene.robot.inter_wheel_m)
            .iter()
            .map(|u| {
                let turn = dt * u.omega_radps;
                let advance = if exact_arcs && turn.abs() > 1e-12 {
                    let r = u.v_mps / u.omega_radps;
                    Vector2::new(r * turn.sin(), r * (1.0 - turn.cos()))
                } else {
                    Vector2::new(dt * u.v_mps, 0.0)
                };
                ModeStep {
                    advance,
                    turn_rad: turn,
                    rotation: UnitComplex::from_cos_sin_unchecked(turn.cos(), turn.sin()),
                }
            })
            .collect()
    }
}

/// The exact rollout of (7) from `start` into `out`: the heading carried as a rotation, so
/// that a step needs no trigonometry.
pub fn rollout(start: &Pose, sequence: &[usize], steps: &[ModeStep], out: &mut Vec<Pose>) {
    let mut p = Vector2::new(start.x_m, start.y_m);
    let mut theta = start.theta_rad;
    let (s, c) = theta.sin_cos();
    let mut heading = UnitComplex::from_cos_sin_unchecked(c, s);
    out.clear();
    out.extend(sequence.iter().map(|&k| {
        let step = &steps[k];
        p += heading.transform_vector(&step.advance);
        theta += step.turn_rad;
        heading *= step.rotation;
        Pose::new(p.x, p.y, theta)
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{euler_step, RobotParams};
    use crate::modes::{ModeLibrary, ModePreset};

    fn paper_scene() -> Scene {
        let robot = RobotParams::default();
        Scene {
            modes: ModeLibrary::preset(ModePreset::Paper, &robot),
            ..Scene::robotarium(robot, Vec::new())
        }
    }

    #[test]
    fn without_stop_the_sequences_are_the_two_modes_only() {
        let blocks = [0, 1, 2, 3, 4];
        let with_stop = candidate_sequences(3, &blocks, false, true);
        let without = candidate_sequences(3, &blocks, false, false);
        assert_eq!(with_stop.len(), 243);
        assert_eq!(without.len(), 32);
        assert!(without.iter().all(|s| s.iter().all(|&m| m == 1 || m == 2)));
        assert_eq!(without[0], vec![1; 5]);
    }

    #[test]
    fn the_papers_cost_counts_where_the_robot_stands_and_not_the_last_position() {
        let now = Point::new(0.0, 0.0);
        let goal = Point::new(1.0, 0.0);
        let poses: Vec<Pose> = (1..=5)
            .map(|k| Pose::new(0.1 * k as f64, 0.0, 0.0))
            .collect();
        // t = k .. k+N-1: 1.0 + 0.9 + 0.8 + 0.7 + 0.6; t = k+1 .. k+N: 0.9 + ... + 0.5
        assert!((stage_cost(&now, &poses, &goal, true) - 4.0).abs() < 1e-12);
        assert!((stage_cost(&now, &poses, &goal, false) - 3.5).abs() < 1e-12);
    }

    #[test]
    fn exact_arcs_end_where_fine_integration_ends_and_euler_does_not() {
        let scene = paper_scene();
        let start = Pose::new(0.2, -0.1, 0.7);
        let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
        let seq = [2, 2, 1, 2, 2];
        let mut fine = start;
        for &m in &seq {
            for _ in 0..1000 {
                fine = euler_step(&fine, &speeds[m], scene.sample_time_s / 1000.0);
            }
        }
        let mut out = Vec::new();
        rollout(&start, &seq, &ModeStep::of_modes(&scene, true), &mut out);
        let exact = out[4];
        rollout(&start, &seq, &ModeStep::of_modes(&scene, false), &mut out);
        let euler = out[4];
        let off = |p: &Pose| p.point().distance(&fine.point());
        assert!(off(&exact) < 1e-6, "exact arc {} m off", off(&exact));
        assert!(
            off(&euler) > 10.0 * off(&exact),
            "euler {} m off",
            off(&euler)
        );
        assert!((exact.theta_rad - fine.theta_rad).abs() < 1e-9);
    }

    #[test]
    fn sequences_keep_one_mode_per_block_and_start_with_all_stop() {
        let blocks = [0, 1, 2, 2, 2];
        let seqs = blocked_sequences(6, &blocks);
        assert_eq!(seqs.len(), 216);
        assert_eq!(seqs[0], vec![0; 5]);
        let unique: std::collections::HashSet<_> = seqs.iter().collect();
        assert_eq!(unique.len(), 216);
        assert!(seqs.iter().all(|s| s[2] == s[3] && s[3] == s[4]));
        // "act now, then stop" for every k: 30 + 30 sequences the blocks cannot say
        let mut all = seqs.clone();
        add_one_switch_sequences(&mut all, 6, &blocks);
        assert_eq!(all.len(), 276);
        assert!(all.contains(&vec![3, 3, 3, 0, 0]) && all.contains(&vec![3, 3, 3, 3, 0]));
        let unique: std::collections::HashSet<_> = all.iter().collect();
        assert_eq!(unique.len(), all.len());
        // and between two sequences with the same end, acting first is cheaper
        assert!(tie_break(&[2, 0, 3, 3, 3]) < tie_break(&[0, 2, 3, 3, 3]));
        assert!(tie_break(&[3, 0, 0, 0, 0]) < tie_break(&[0, 0, 0, 3, 0]));
        // and with nothing to gain, stopping is the cheapest of all
        let stop = tie_break(&[0; 5]);
        assert_eq!(stop, 0.0);
        assert!(all
            .iter()
            .filter(|s| s.iter().any(|&m| m != 0))
            .all(|s| tie_break(s) > stop));
    }
}
