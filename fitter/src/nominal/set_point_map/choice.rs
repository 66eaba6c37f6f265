//! Which set-point map the generated crate gets, checked against the full flexure model.
//!
//! The generated `inverse` evaluates the set-point map inside the workspace box, so the
//! crate is as accurate as that map against the full flexure model. The generator first
//! takes the map of the improved model with its load correction ([`super::fit`]) and
//! measures the crate's worst set-point error over the comparison grid
//! (`crate::compare::grid`, solved by the reference). Where that meets
//! [`FLEXURE_MODEL_GOAL`], it is the crate's map. Where it does not (the load
//! correction's polynomial cannot follow the hinges' response), the map is fitted to the
//! full flexure model itself ([`flexure_model`]). A design that neither meets is refused
//! with what was measured and why, unless the caller accepts a larger error.

use super::flexure_model::{self, Compression, FLEXURE_MODEL_GOAL, FlexureMap, FlexureMapError};
use super::{Search, SetPointMapFit};
use crate::compare::grid;
use crate::nominal::{ModelKind, Nominal};
use flexfit_kinematics::{Actuators, Error, Manipulator, Model, Pose, set_point_map_in_box};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::{Inverse, MechanismError};
use flexfit_reference::solve::SolverOptions;

/// What the crate's map was fitted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapSource {
    /// The improved D-H model with its load correction (its Newton solution).
    ImprovedModel,
    /// The full flexure model (the reference solver's inverse analysis).
    FlexureModel,
}

/// The generator's choice.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// The crate's map (`map: None`: the crate solves the improved model everywhere).
    pub search: Search,
    /// What it was fitted to.
    pub source: MapSource,
    /// The crate's worst set-point error against the full flexure model, m: over the
    /// comparison grid, its `inverse` as it evaluates it (the map inside the box); for a
    /// map fitted to the full flexure model also over that map's unseen check poses.
    pub flexure_error: f64,
    /// The same for the improved model's map (the first one tried), m.
    pub improved_error: f64,
    /// The map fitted to the full flexure model, when one was tried.
    pub flexure: Option<FlexureMap>,
    /// Whether the crate misses [`FLEXURE_MODEL_GOAL`] and was accepted anyway.
    pub accepted: bool,
}

/// Why the generator refuses a design.
#[derive(Debug, thiserror::Error)]
pub enum ChoiceError {
    /// The full flexure model cannot be solved on the comparison grid.
    #[error(
        "the full flexure model cannot be solved on the comparison grid, so the generated model cannot be checked: {0} (the workspace box may reach beyond the design's stability limit: thicker leaves, a torsionally softer link or a smaller workspace)"
    )]
    Grid(Box<MechanismError>),
    /// The map fitted to the full flexure model could not be made.
    #[error(
        "the improved model with its load correction is {improved_um:.3} µm off the full flexure model over the comparison grid (goal {goal_um:.1} µm), and no set-point map could be fitted to the full flexure model instead: {source}"
    )]
    Flexure {
        /// The improved model's map's error, µm.
        improved_um: f64,
        /// The goal, µm.
        goal_um: f64,
        /// Why.
        source: FlexureMapError,
    },
    /// Neither map meets the goal.
    #[error("{0}")]
    Misses(Box<Miss>),
}

/// What a refused design measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Miss {
    /// The goal (or the accepted error), m.
    pub goal: f64,
    /// The improved model's map against the full flexure model over the grid, m.
    pub improved_error: f64,
    /// The best map fitted to the full flexure model, its worst error over the grid and
    /// its unseen checks, m, and its terms per arm.
    pub flexure_error: Option<(f64, usize)>,
    /// The largest leaf compression met.
    pub compression: Option<Compression>,
    /// How far the worst-fitted samples moved when solved again from rest, m.
    pub path_dependence: Option<f64>,
}

impl core::fmt::Display for Miss {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let best = self
            .flexure_error
            .map_or(self.improved_error, |(e, _)| e.min(self.improved_error));
        write!(
            f,
            "the generated model would be {:.3} µm off the full flexure model over the comparison grid, beyond the {:.3} µm allowed: the improved model with its load correction is {:.3} µm off",
            best * 1e6,
            self.goal * 1e6,
            self.improved_error * 1e6
        )?;
        if let Some((e, n)) = self.flexure_error {
            write!(
                f,
                ", the best set-point map fitted to the full flexure model ({n} terms per arm) {:.3} µm",
                e * 1e6
            )?;
        }
        if let Some(c) = self.compression {
            write!(
                f,
                "; the most compressed flexure member carries {:.2} times its sidesway buckling load pi^2 EI/L^2 (arm {} at ({:.3}, {:.3}, {:.3}) mm, ({:.1}, {:.1}, {:.1}) mrad)",
                c.ratio,
                c.arm,
                c.pose[0] * 1e3,
                c.pose[1] * 1e3,
                c.pose[2] * 1e3,
                c.pose[3] * 1e3,
                c.pose[4] * 1e3,
                c.pose[5] * 1e3
            )?;
            if c.ratio >= BUCKLING_WARNING {
                write!(
                    f,
                    ": near and past buckling the set-points are no smooth function of the pose (thicker leaves, a torsionally softer link or a smaller workspace move the design away from it)"
                )?;
            }
        }
        if let Some(d) = self.path_dependence.filter(|d| *d > 1e-9) {
            write!(
                f,
                "; solved again from the undeformed state, the worst-fitted samples move by {:.3} µm: the mechanism has more than one equilibrium there",
                d * 1e6
            )?;
        }
        if !best.is_finite() {
            return write!(
                f,
                "; the model has no solution at a grid pose, so no error can be accepted (`flexfit compare` names the pose)"
            );
        }
        // rounded up to two significant digits, so that it covers what was measured
        let scale = 10f64.powf(best.log10().floor() - 1.0);
        write!(
            f,
            "; regenerate with --accept-error {:.1e} (m) to write the crate anyway",
            (best / scale).ceil() * scale
        )
    }
}

/// The compression, relative to π²EI/L², from which a refusal names buckling as the
/// likely cause.
pub const BUCKLING_WARNING: f64 = 0.8;

/// The set-points the generated crate's `inverse` gives at `pose` (m, rad) for the map
/// `map` over the manipulator `m`: the first-order strut plus the map's correction inside
/// its box, `nominal`'s model outside (and everywhere without a map), m. The crate
/// evaluates the same polynomial by Horner's scheme (round-off apart, ~1e-19 m).
pub fn crate_inverse(
    m: &Manipulator,
    nominal: &Nominal,
    map: Option<&SetPointMapFit>,
    pose: &Pose,
) -> Result<Actuators, Error> {
    let p = pose.to_array();
    if let Some(f) = map {
        let u: [f64; 6] = core::array::from_fn(|k| p[k] * f.inv_half_range[k]);
        // the crate's own test of the box, face included
        if u.iter().all(|v| v.is_finite()) && set_point_map_in_box(&u) {
            let s = m.inverse(Model::FirstOrder, pose)?;
            let c = f.correction(&u);
            return Ok(core::array::from_fn(|i| s[i] + c[i]));
        }
    }
    nominal.inverse(pose)
}

/// The worst |set-point − reference| over `grid` of [`crate_inverse`], m (infinite where
/// it fails).
fn grid_error(
    m: &Manipulator,
    nominal: &Nominal,
    map: Option<&SetPointMapFit>,
    grid: &[([f64; 6], [f64; 6])],
) -> f64 {
    let mut worst = 0.0f64;
    for (p, r) in grid {
        match crate_inverse(m, nominal, map, &Pose::from_array(*p)) {
            Ok(s) => {
                for i in 0..6 {
                    worst = worst.max((s[i] - r[i]).abs());
                }
            }
            Err(_) => return f64::INFINITY,
        }
    }
    worst
}

/// The crate's map for `geometry` and its model `nominal` (with its load correction),
/// checked against the full flexure model; `accept` is the largest error the caller
/// accepts instead of [`FLEXURE_MODEL_GOAL`] (m).
pub fn choose(
    geometry: &Geometry,
    nominal: &Nominal,
    accept: Option<f64>,
) -> Result<Choice, ChoiceError> {
    let allowed = accept.unwrap_or(FLEXURE_MODEL_GOAL).max(FLEXURE_MODEL_GOAL);
    let m = &nominal.manipulator;
    let half_range = geometry.workspace().half_ranges();
    let loaded = nominal.reduced(ModelKind::ImprovedDhLoad);
    let loaded = loaded.as_ref().unwrap_or(nominal);
    let mut inverse = Inverse::new(geometry, SolverOptions::default())
        .map_err(|e| ChoiceError::Grid(Box::new(e)))?;
    let solved: Vec<([f64; 6], [f64; 6])> = grid(geometry)
        .iter()
        .map(|(p, _)| inverse.solve(p).map(|r| (*p, r.actuators)))
        .collect::<Result<_, _>>()
        .map_err(|e| ChoiceError::Grid(Box::new(e)))?;
    let search = super::fit(m, half_range);
    let improved_error = grid_error(m, loaded, search.map.as_ref(), &solved);
    if improved_error <= FLEXURE_MODEL_GOAL {
        return Ok(Choice {
            search,
            source: MapSource::ImprovedModel,
            flexure_error: improved_error,
            improved_error,
            flexure: None,
            accepted: false,
        });
    }
    let flexure = match flexure_model::fit(geometry, m, &solved) {
        Ok(f) => f,
        // the improved model's map is what the caller accepted anyway
        Err(_) if accept.is_some_and(|a| improved_error <= a) => {
            return Ok(Choice {
                search,
                source: MapSource::ImprovedModel,
                flexure_error: improved_error,
                improved_error,
                flexure: None,
                accepted: true,
            });
        }
        Err(source) => {
            return Err(ChoiceError::Flexure {
                improved_um: improved_error * 1e6,
                goal_um: FLEXURE_MODEL_GOAL * 1e6,
                source,
            });
        }
    };
    let flexure_error = flexure.best.as_ref().map(|b| {
        // over the grid and the unseen poses of its checks
        let e = grid_error(m, loaded, Some(b), &solved).max(b.max_error);
        (e, b.coefficients.len())
    });
    let Some(decision) = decide(improved_error, flexure_error.map(|(e, _)| e), accept) else {
        return Err(ChoiceError::Misses(Box::new(Miss {
            goal: allowed,
            improved_error,
            flexure_error,
            compression: Some(flexure.compression),
            path_dependence: flexure.path_dependence,
        })));
    };
    let (use_flexure, best) = match decision.source {
        MapSource::FlexureModel => (true, flexure_error.map_or(improved_error, |(e, _)| e)),
        MapSource::ImprovedModel => (false, improved_error),
    };
    let (search, source) = if use_flexure {
        let tried = flexure.tried.clone();
        (
            Search {
                map: flexure.best.clone(),
                tried,
                unreachable: None,
            },
            MapSource::FlexureModel,
        )
    } else {
        (search, MapSource::ImprovedModel)
    };
    Ok(Choice {
        search,
        source,
        flexure_error: best,
        improved_error,
        flexure: Some(flexure),
        accepted: decision.accepted,
    })
}

/// What [`decide`] chose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Decision {
    source: MapSource,
    accepted: bool,
}

/// The map a crate gets from the errors measured against the full flexure model (m): the
/// improved model's map where it meets the goal, else the more accurate of the two where
/// that meets the goal or the accepted error `accept`; `None`: refused.
fn decide(improved: f64, flexure: Option<f64>, accept: Option<f64>) -> Option<Decision> {
    let source = match flexure {
        _ if improved <= FLEXURE_MODEL_GOAL => MapSource::ImprovedModel,
        Some(f) if f < improved => MapSource::FlexureModel,
        _ => MapSource::ImprovedModel,
    };
    let best = match source {
        MapSource::FlexureModel => flexure.unwrap_or(improved),
        MapSource::ImprovedModel => improved,
    };
    if best <= FLEXURE_MODEL_GOAL {
        Some(Decision {
            source,
            accepted: false,
        })
    } else if accept.is_some_and(|a| best <= a) {
        Some(Decision {
            source,
            accepted: true,
        })
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NM: f64 = 1e-9;

    #[test]
    fn the_improved_models_map_where_it_meets_the_goal() {
        let d = decide(10.0 * NM, None, None).expect("written");
        assert_eq!(d.source, MapSource::ImprovedModel);
        assert!(!d.accepted);
    }

    #[test]
    fn the_flexure_map_where_only_it_meets_the_goal() {
        let d = decide(337.0 * NM, Some(11.0 * NM), None).expect("written");
        assert_eq!(d.source, MapSource::FlexureModel);
        assert!(!d.accepted);
    }

    #[test]
    fn a_miss_is_refused_unless_the_error_is_accepted() {
        assert_eq!(decide(6081.0 * NM, Some(7691.0 * NM), None), None);
        assert_eq!(decide(6081.0 * NM, Some(7691.0 * NM), Some(6e-6)), None);
        // accepted: the more accurate of the two maps, here the improved model's
        let d = decide(6081.0 * NM, Some(7691.0 * NM), Some(6.1e-6)).expect("accepted");
        assert_eq!(d.source, MapSource::ImprovedModel);
        assert!(d.accepted);
        let d = decide(900.0 * NM, Some(400.0 * NM), Some(0.5e-6)).expect("accepted");
        assert_eq!(d.source, MapSource::FlexureModel);
        assert!(d.accepted);
    }

    #[test]
    fn the_refusal_says_how_far_off_and_what_to_pass() {
        let miss = Miss {
            goal: FLEXURE_MODEL_GOAL,
            improved_error: 6081.2 * NM,
            flexure_error: Some((7691.0 * NM, 45)),
            compression: Some(Compression {
                ratio: 1.44,
                arm: 2,
                pose: [-3.1e-4, 0.0, 4.9e-4, -0.0318, 0.0318, 0.0038],
            }),
            path_dependence: Some(28e-6),
        };
        let text = miss.to_string();
        for part in [
            "6.081 µm off the full flexure model",
            "(45 terms per arm) 7.691 µm",
            "1.44 times its sidesway buckling load",
            "arm 2 at (-0.310, 0.000, 0.490) mm, (-31.8, 31.8, 3.8) mrad",
            "no smooth function of the pose",
            "move by 28.000 µm",
            "--accept-error 6.1e-6 (m)",
        ] {
            assert!(text.contains(part), "{part}: {text}");
        }
    }
}
