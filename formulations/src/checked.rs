//! Settings checked once ([`Checked`]): made only by [`Settings::checked`], which runs every
//! check of the settings' own fields; whatever takes a `Checked` (the controllers, the
//! prepared caches, the service's fleets) reads the settings without checking them again.
//! What depends on a scene (how many sequences its modes give, the proximity radius it needs)
//! is checked when the scene is first seen ([`Settings::fits`]).

use crate::error::Result;
use crate::problem::Scene;
use serde::Serialize;

/// Settings with a check of their own fields and of their fit to a scene.
pub trait Settings: Sized {
    /// Checks every field, naming the first bad one (`settings.horizon`, ...).
    fn validate(&self) -> Result<()>;

    /// Checks what depends on the scene; the fields are checked already. Nothing by default.
    fn fits(&self, _scene: &Scene) -> Result<()> {
        Ok(())
    }

    /// The settings, checked.
    fn checked(self) -> Result<Checked<Self>> {
        self.validate()?;
        Ok(Checked(self))
    }
}

/// Settings that passed [`Settings::validate`]; read through `Deref`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Checked<S>(S);

impl<S: Settings> Checked<S> {
    /// Checks what depends on `scene` (the fields are not checked again).
    pub fn fits(&self, scene: &Scene) -> Result<()> {
        self.0.fits(scene)
    }
}

impl<S> Checked<S> {
    /// The settings themselves.
    pub fn into_inner(self) -> S {
        self.0
    }

    /// Settings valid by construction: made from checked ones by a change that keeps
    /// every check (the crate's own derivations, such as `pol`'s MILP settings).
    pub(crate) fn derived(settings: S) -> Self {
        Checked(settings)
    }
}

impl<S> std::ops::Deref for Checked<S> {
    type Target = S;
    fn deref(&self) -> &S {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Circle;
    use crate::milp::MilpSettings;
    use crate::model::RobotParams;

    #[test]
    fn a_bad_field_is_refused_by_its_check_naming_it() {
        let bad = MilpSettings {
            horizon: 0,
            ..Default::default()
        };
        let err = bad.checked().expect_err("horizon 0").to_string();
        assert!(err.contains("settings.horizon"), "{err}");
        let good = MilpSettings::default()
            .checked()
            .expect("the defaults are valid");
        assert_eq!(good.horizon, MilpSettings::default().horizon);
    }

    #[test]
    fn the_fit_to_a_scene_is_checked_apart_from_the_fields() {
        // checked settings whose proximity radius is too small for a long horizon
        let short_sight = MilpSettings {
            horizon: 20,
            ..Default::default()
        }
        .checked()
        .expect("every field is valid");
        let scene = Scene::robotarium(RobotParams::default(), vec![Circle::new(0.0, 0.0, 0.1)]);
        let err = short_sight
            .fits(&scene)
            .expect_err("r_prx too small")
            .to_string();
        assert!(err.contains("settings.proximity_radius_m"), "{err}");
    }
}
