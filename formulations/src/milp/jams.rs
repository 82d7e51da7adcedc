//! The jam rule (`docs/formulation.md`, section 3, "Jams"): robots that have stood near each
//! other, away from their references, for a while; the later one backs away from the earlier
//! for a while, so that the earlier can pass.

use super::settings::MilpSettings;
use crate::model::Point;
use crate::problem::Scene;

/// A robot has stood when it moved less than this since the last sample (m).
const STOOD_M: f64 = 1e-3;

/// What the jam rule remembers between samples: where every robot stood, for how many
/// samples, and each robot's back-off.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Jams {
    last: Vec<Point>,
    stood: Vec<u32>,
    backing_off: Vec<Option<BackOff>>,
}

/// A robot's back-off: where to, the samples of it left, the samples it has turned on the
/// spot.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BackOff {
    to: Point,
    left: u32,
    turned: u32,
}

/// The jam rule's settings in samples of `sample_time_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JamRule {
    /// Samples two robots must have stood for.
    pub after: u32,
    /// Samples a robot backs away for.
    pub back_off: u32,
    /// Samples of turning on the spot a back-off may take on top of `back_off` (a half turn
    /// at the fastest turning mode): until then a sample the robot stood in does not count.
    pub turning: u32,
    /// Nearer than this, two standing robots are a jam; the back-off point lies this far (m).
    pub radius_m: f64,
    /// Within this of its reference a robot is where it should be, not stuck (m).
    pub home_m: f64,
}

impl JamRule {
    /// The rule of `settings` in `scene` (its sample time, robots and modes); `None` when off.
    pub fn of(settings: &MilpSettings, scene: &Scene) -> Option<Self> {
        let dt = scene.sample_time_s;
        let samples = |s: f64| (s / dt).round().max(1.0) as u32;
        let turn_radps = scene.modes.max_turn_radps(scene.robot.inter_wheel_m);
        let turning = if turn_radps > 0.0 {
            (std::f64::consts::PI / (turn_radps * dt)).ceil() as u32
        } else {
            0
        };
        (settings.jam_after_s > 0.0 && settings.jam_back_off_s > 0.0 && settings.jam_radius_m > 0.0)
            .then(|| JamRule {
                after: samples(settings.jam_after_s),
                back_off: samples(settings.jam_back_off_s),
                turning,
                radius_m: settings.jam_radius_m,
                home_m: scene.robot.radius_m,
            })
    }
}

impl Jams {
    /// The references to plan for at this sample, robots at `now` heading for `references`:
    /// each robot backing off heads for its back-off point instead; `None` when none is.
    /// A robot starts backing off when it and an earlier robot (a lower index) within
    /// `rule.radius_m` have both stood for `rule.after` samples away from their references:
    /// from the nearest such robot, straight away to `rule.radius_m`, for `rule.back_off`
    /// samples it moves in, and at most `rule.turning` more that it turns on the spot in.
    pub fn references(
        &mut self,
        rule: &JamRule,
        now: &[Point],
        references: &[Point],
    ) -> Option<Vec<Point>> {
        let n = now.len();
        if self.last.len() != n || references.len() != n {
            *self = Jams {
                last: now.to_vec(),
                stood: vec![0; n],
                backing_off: vec![None; n],
            };
            return None;
        }
        for i in 0..n {
            let still = now[i].distance(&self.last[i]) < STOOD_M
                && now[i].distance(&references[i]) > rule.home_m;
            self.stood[i] = if still { self.stood[i] + 1 } else { 0 };
        }
        self.last = now.to_vec();
        for i in 0..n {
            if let Some(b) = &mut self.backing_off[i] {
                if self.stood[i] > 0 && b.turned < rule.turning {
                    b.turned += 1;
                } else {
                    b.left = b.left.saturating_sub(1);
                }
                if b.left == 0 {
                    self.backing_off[i] = None;
                }
            } else if self.stood[i] >= rule.after {
                if let Some(to) = self.back_off_point(rule, now, i) {
                    self.backing_off[i] = Some(BackOff {
                        to,
                        left: rule.back_off,
                        turned: 0,
                    });
                    // standing on while backing off starts the count again
                    self.stood[i] = 0;
                }
            }
        }
        self.backing_off.iter().any(Option::is_some).then(|| {
            references
                .iter()
                .zip(&self.backing_off)
                .map(|(rf, b)| b.map_or(*rf, |b| b.to))
                .collect()
        })
    }

    /// Where robot `i` backs off to: `rule.radius_m` straight away from the nearest earlier
    /// robot that has stood as long within `rule.radius_m`; `None` without one.
    fn back_off_point(&self, rule: &JamRule, now: &[Point], i: usize) -> Option<Point> {
        let d = |j: usize| now[j].distance(&now[i]);
        let j = (0..i)
            .filter(|&j| self.stood[j] >= rule.after && d(j) < rule.radius_m)
            .min_by(|&a, &b| d(a).total_cmp(&d(b)))?;
        let away = now[i] - now[j];
        let norm = away.norm();
        (norm > 0.0).then(|| {
            Point::new(
                now[i].x_m + rule.radius_m * away.x / norm,
                now[i].y_m + rule.radius_m * away.y / norm,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RULE: JamRule = JamRule {
        after: 3,
        back_off: 2,
        turning: 0,
        radius_m: 0.3,
        home_m: 0.05,
    };

    fn step(jams: &mut Jams, now: &[Point], refs: &[Point]) -> Option<Vec<Point>> {
        jams.references(&RULE, now, refs)
    }

    /// Samples robot 1 heads for a back-off point under `rule`, standing while robot 0
    /// stands and moving by `moves_m` a sample once it backs off.
    fn backed_off_samples(rule: &JamRule, moves_m: f64) -> usize {
        let refs = [Point::new(1.0, 0.0), Point::new(-1.0, 0.0)];
        let mut now = [Point::new(0.0, 0.0), Point::new(0.2, 0.0)];
        let mut jams = Jams::default();
        let mut backed = 0;
        for _ in 0..40 {
            match jams.references(rule, &now, &refs) {
                Some(r) if r[1] != refs[1] => {
                    backed += 1;
                    now[1].x_m += moves_m;
                }
                _ if backed > 0 => break,
                _ => {}
            }
        }
        backed
    }

    #[test]
    fn of_two_robots_standing_together_the_later_backs_away_for_a_while() {
        let now = [Point::new(0.0, 0.0), Point::new(0.2, 0.0)];
        let refs = [Point::new(1.0, 0.0), Point::new(-1.0, 0.0)];
        let mut jams = Jams::default();
        // the first sample sees where they stand; three more of standing make a jam
        for _ in 0..3 {
            assert_eq!(step(&mut jams, &now, &refs), None);
        }
        let moved = step(&mut jams, &now, &refs).expect("a jam");
        assert_eq!(moved[0], refs[0], "the earlier robot keeps its reference");
        assert!(
            (moved[1].x_m - 0.5).abs() < 1e-12 && moved[1].y_m.abs() < 1e-12,
            "{moved:?}"
        );
        // backing off for two samples in all, then its reference again
        assert!(step(&mut jams, &now, &refs).is_some());
        assert_eq!(step(&mut jams, &now, &refs), None);
    }

    #[test]
    fn a_robot_that_turns_on_the_spot_to_back_off_has_up_to_its_turn_on_top() {
        let turning = JamRule { turning: 5, ..RULE };
        // moving from the first sample, it backs off for `back_off` samples
        assert_eq!(backed_off_samples(&turning, 0.01), 2);
        // turning on the spot throughout, for `back_off` and the turn on top
        assert_eq!(backed_off_samples(&turning, 0.0), 7);
        assert_eq!(backed_off_samples(&RULE, 0.0), 2);
    }

    #[test]
    fn robots_that_move_are_apart_or_are_home_are_no_jam() {
        let refs = [Point::new(1.0, 0.0), Point::new(-1.0, 0.0)];
        let apart = [Point::new(0.0, 0.0), Point::new(0.4, 0.0)];
        let home = [Point::new(1.0, 0.0), Point::new(1.2, 0.0)];
        for now in [apart, home] {
            let mut jams = Jams::default();
            for _ in 0..10 {
                assert_eq!(step(&mut jams, &now, &refs), None, "{now:?}");
            }
        }
        let mut jams = Jams::default();
        for k in 0..10 {
            let x = 0.002 * k as f64;
            let moving = [Point::new(x, 0.0), Point::new(0.2 + x, 0.0)];
            assert_eq!(step(&mut jams, &moving, &refs), None);
        }
    }
}
