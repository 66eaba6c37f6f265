//! Pivot-shift fits of every distinct hinge: the three components of ε(θ) of a sweep,
//! each a constrained polynomial in θ (see [`crate::hinge::polynomial`]), and its
//! parasitic rotation when it has one ([`crate::hinge::parasitic`]).

use crate::hinge::parasitic::{PARASITIC_LEVER, ParasiticFit, fit_parasitic};
use crate::hinge::polynomial::{FitError, FitOptions, Objective, Parity, PolyFit, fit_auto};
use crate::hinge::sweep::Sweep;
use flexfit_reference::geometry::Geometry;
use serde::{Deserialize, Serialize};

/// The fit of one hinge's pivot shift, SI units.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct HingeFit {
    /// Hinge type name in the geometry.
    pub name: String,
    /// Rotation axis in the arm frame: "x" or "y".
    pub axis: String,
    /// ε_x(θ), ε_y(θ), ε_z(θ) in the hinge base frame (aligned with the arm frame), m.
    pub components: [PolyFit; 3],
    /// Fitted range of θ, rad.
    pub range: (f64, f64),
    /// Largest fit error over the components, m.
    pub max_error: f64,
    /// The solver discretisation the sweep used (segments per leaf) and its estimated
    /// error (end position / leaf length + rotation, rad).
    pub segments: Vec<usize>,
    /// Estimated discretisation error of the sweep.
    pub discretisation_error: f64,
    /// The parasitic rotation about the other two axes, fitted to `max_error` /
    /// [`PARASITIC_LEVER`] rad; absent for a hinge whose sweep stays within that (a
    /// symmetric hinge, a TFCH, has none), and then not written to JSON.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parasitic: Option<ParasiticFit>,
}

/// How the parity of each component is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ParityChoice {
    /// From the geometry: a hinge symmetric about its mid-height (crossing fraction 0.5)
    /// has an even shift along the arm and odd shifts across it.
    Geometry,
    /// No parity constraint.
    None,
}

/// Why a hinge could not be fitted.
#[derive(Debug, Clone, thiserror::Error)]
#[error("hinge '{name}' about {axis}, component {quantity}_{component}: {source}")]
pub struct HingeFitError {
    /// Hinge type.
    pub name: String,
    /// Axis.
    pub axis: String,
    /// What was fitted: "ε" (the pivot shift) or "φ" (the parasitic rotation).
    pub quantity: &'static str,
    /// Component (x, y or z).
    pub component: char,
    /// Cause.
    pub source: FitError,
}

/// Fits the three shift components of `sweep`.
pub fn fit_sweep(
    geometry: &Geometry,
    sweep: &Sweep,
    objective: Objective,
    parity: ParityChoice,
    max_error: f64,
    max_degree: usize,
) -> Result<HingeFit, HingeFitError> {
    let theta: Vec<f64> = sweep.samples.iter().map(|s| s.theta).collect();
    let symmetric = geometry
        .hinge(&sweep.name)
        .is_some_and(|h| h.crossing_fraction == 0.5);
    let lateral = if sweep.axis == "x" { 1 } else { 0 };
    let mut comps = Vec::with_capacity(3);
    for (k, c) in ['x', 'y', 'z'].into_iter().enumerate() {
        let values: Vec<f64> = sweep.samples.iter().map(|s| s.eps[k]).collect();
        let parity = match parity {
            ParityChoice::None => Parity::Any,
            ParityChoice::Geometry if symmetric && k == 2 => Parity::Even,
            ParityChoice::Geometry if symmetric && k == lateral => Parity::Odd,
            ParityChoice::Geometry => Parity::Any,
        };
        let opts = FitOptions {
            objective,
            parity,
            max_error,
            max_degree,
            zero_at_origin: true,
        };
        let fit = fit_auto(&theta, &values, &opts).map_err(|source| HingeFitError {
            name: sweep.name.clone(),
            axis: sweep.axis.clone(),
            quantity: "ε",
            component: c,
            source,
        })?;
        comps.push(fit);
    }
    let components: [PolyFit; 3] = comps.try_into().expect("three components");
    let max_error = components.iter().fold(0.0f64, |a, c| a.max(c.max_error));
    let range = (
        theta.first().copied().unwrap_or(0.0),
        theta.last().copied().unwrap_or(0.0),
    );
    let parasitic = fit_parasitic(
        sweep,
        objective,
        parity == ParityChoice::Geometry,
        max_error / PARASITIC_LEVER,
        max_degree,
    )
    .map_err(|(j, source)| HingeFitError {
        name: sweep.name.clone(),
        axis: sweep.axis.clone(),
        quantity: "φ",
        component: match (sweep.axis.as_str(), j) {
            ("x", 0) => 'y',
            (_, 0) => 'x',
            _ => 'z',
        },
        source,
    })?;
    Ok(HingeFit {
        name: sweep.name.clone(),
        axis: sweep.axis.clone(),
        components,
        range,
        max_error,
        segments: sweep.segments.clone(),
        discretisation_error: sweep.discretisation_error,
        parasitic,
    })
}

/// Why the hinges of a geometry could not be swept and fitted.
#[derive(Debug, Clone, thiserror::Error)]
pub enum GeometryFitError {
    /// A sweep failed.
    #[error(transparent)]
    Sweep(#[from] flexfit_reference::hinge::HingeError),
    /// A fit failed.
    #[error(transparent)]
    Fit(#[from] HingeFitError),
}

/// Sweeps every distinct hinge of `geometry` over its `[fit]` range and number of angles
/// and fits the three shift components with `max_error` (m) and the geometry's degree cap:
/// what `flexfit fit`, `cargo xtask regenerate` and the tests all run.
pub fn fit_geometry(
    geometry: &Geometry,
    objective: Objective,
    parity: ParityChoice,
    max_error: f64,
    show_progress: bool,
) -> Result<(crate::hinge::sweep::Sweeps, Vec<HingeFit>), GeometryFitError> {
    let spec = geometry.fit();
    let sweeps =
        crate::hinge::sweep::sweep_all(geometry, None, spec.range, spec.points, show_progress)?;
    let fits = sweeps
        .hinges
        .iter()
        .map(|s| fit_sweep(geometry, s, objective, parity, max_error, spec.max_degree))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((sweeps, fits))
}
