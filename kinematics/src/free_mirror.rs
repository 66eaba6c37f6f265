//! The free mirror's pose shift (beyond the paper).
//!
//! The kinematic models are fitted to the flexure model's inverse analysis,
//! which holds the mirror at the pose and leaves the sliders free. A real
//! mirror is free and the sliders are held: at the same set-points the arms'
//! elastic wrenches, which the holding fixture took, now have to balance on
//! the mirror, and it settles a little elsewhere (about 0.1 µm and 27 µrad at
//! ±30 mrad for the reference design). That displacement is a function of the
//! held pose alone, δp(p), fitted by the fitter (`flexfit_fitter::free_mirror`)
//! as a polynomial without constant term in the scaled pose coordinates, so
//! that
//!
//!   pose of the free mirror = p + δp(p), p = the model's forward kinematics.
//!
//! Calibration against a free-mirror measurement needs this; motion firmware
//! that wants the free mirror at a pose inverts it ([`FreeMirror::held_pose`]).

use crate::monomials::monomials_up_to;
use crate::{Error, Pose, Real};

/// Highest total degree of the pose-shift polynomial.
pub const FREE_MIRROR_MAX_DEGREE: usize = 4;

/// Monomials of total degree 1 … [`FREE_MIRROR_MAX_DEGREE`] in six variables.
pub const FREE_MIRROR_TERMS: usize = 209;

/// Iteration cap of [`FreeMirror::held_pose`] (the map is a contraction with
/// a factor of order 1e-3 for the reference design, so 5 iterations take a
/// 100 µrad shift to 1e-14).
pub const FREE_MIRROR_MAX_ITERATIONS: u8 = 8;

/// Number of monomials of total degree 1 … `degree` in six variables.
pub const fn free_mirror_terms(degree: usize) -> usize {
    monomials_up_to(6, degree, FREE_MIRROR_MAX_DEGREE)
}

/// δp(p) = Σ_n c_n m_n(u), u_k = p_k · `inverse_scale[k]`, per pose coordinate
/// (x, y, z in m; a, b, c in rad), over the monomials m_n in the order of
/// [`FreeMirror::monomials`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeMirror<T = f64> {
    /// Coefficients of each coordinate's polynomial (m or rad); those beyond
    /// [`terms`](Self::terms) are ignored.
    pub coefficients: [[T; FREE_MIRROR_TERMS]; 6],
    /// Total degree, 0 (no shift) … [`FREE_MIRROR_MAX_DEGREE`].
    pub degree: usize,
    /// 1 / s_k (1/m, 1/rad): each pose coordinate is scaled by it before the
    /// monomials are formed (s_k: the largest |p_k| of the fit's samples).
    pub inverse_scale: [T; 6],
}

impl<T: Real> FreeMirror<T> {
    /// No shift (δp ≡ 0): the held and the free mirror coincide.
    pub const NONE: Self = FreeMirror {
        coefficients: [[T::ZERO; FREE_MIRROR_TERMS]; 6],
        degree: 0,
        inverse_scale: [T::ONE; 6],
    };

    /// Number of monomials in use.
    pub const fn terms(&self) -> usize {
        free_mirror_terms(self.degree)
    }

    /// The monomials of the scaled pose u in coefficient order, depth first
    /// over i ≤ j ≤ k ≤ l: u_i, u_i u_i, u_i u_i u_i, u_i u_i u_i u_i,
    /// u_i u_i u_i u_{i+1}, …; returns how many were written
    /// ([`terms`](Self::terms)).
    pub fn monomials(&self, pose: &[T; 6], out: &mut [T; FREE_MIRROR_TERMS]) -> usize {
        let u: [T; 6] = core::array::from_fn(|k| pose[k] * self.inverse_scale[k]);
        let deg = self.degree.min(FREE_MIRROR_MAX_DEGREE);
        let mut n = 0;
        let mut push = |v: T| {
            if let Some(slot) = out.get_mut(n) {
                *slot = v;
            }
            n += 1;
        };
        if deg == 0 {
            return 0;
        }
        for i in 0..6 {
            let a = u[i];
            push(a);
            if deg < 2 {
                continue;
            }
            for j in i..6 {
                let b = a * u[j];
                push(b);
                if deg < 3 {
                    continue;
                }
                for k in j..6 {
                    let c = b * u[k];
                    push(c);
                    if deg < 4 {
                        continue;
                    }
                    for l in k..6 {
                        push(c * u[l]);
                    }
                }
            }
        }
        n
    }

    /// δp (x, y, z in m; a, b, c in rad) at the held pose `pose`; exactly 0
    /// with [`NONE`](Self::NONE) or at the neutral pose.
    pub fn shift(&self, pose: &Pose<T>) -> Result<[T; 6], Error> {
        pose.check_finite()?;
        if self.degree == 0 {
            return Ok([T::ZERO; 6]);
        }
        let mut m = [T::ZERO; FREE_MIRROR_TERMS];
        let n = self
            .monomials(&pose.to_array(), &mut m)
            .min(FREE_MIRROR_TERMS);
        let mut out = [T::ZERO; 6];
        for (o, c) in out.iter_mut().zip(&self.coefficients) {
            // four partial sums: a short dependency chain, in a fixed order
            let mut acc = [T::ZERO; 4];
            for t in 0..n {
                acc[t % 4] += c[t] * m[t];
            }
            *o = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
        if out.iter().all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(Error::Overflow { arm: None })
        }
    }

    /// The free mirror's pose when the model (fitted to the held mirror)
    /// puts it at `held`: `held` + δp(`held`).
    pub fn free_pose(&self, held: &Pose<T>) -> Result<Pose<T>, Error> {
        let d = self.shift(held)?;
        let p = held.to_array();
        Ok(Pose::from_array(core::array::from_fn(|k| p[k] + d[k])))
    }

    /// The held pose p with p + δp(p) = `free`: what to give the model's
    /// inverse kinematics so that the free mirror lands at `free`. Fixed-point
    /// iteration p ← free − δp(p) from p = free, converged when the update is
    /// below 1e-14 m / 1e-14 rad (f32: 1e-7; at most
    /// [`FREE_MIRROR_MAX_ITERATIONS`]).
    pub fn held_pose(&self, free: &Pose<T>) -> Result<Pose<T>, Error> {
        free.check_finite()?;
        if self.degree == 0 {
            return Ok(*free);
        }
        let f = free.to_array();
        let mut p = f;
        let tol = T::from_f64(if T::EPSILON.to_f64() < 1e-10 {
            1e-14
        } else {
            1e-7
        });
        for it in 0..FREE_MIRROR_MAX_ITERATIONS {
            let d = self.shift(&Pose::from_array(p))?;
            let next: [T; 6] = core::array::from_fn(|k| f[k] - d[k]);
            let mut change = T::ZERO;
            for k in 0..6 {
                let c = (next[k] - p[k]).abs();
                if c > change {
                    change = c;
                }
            }
            p = next;
            if change <= tol {
                return Ok(Pose::from_array(p));
            }
            if it + 1 == FREE_MIRROR_MAX_ITERATIONS {
                return Err(Error::FreeMirrorNotConverged {
                    iterations: FREE_MIRROR_MAX_ITERATIONS,
                    change: change.to_f64(),
                });
            }
        }
        Ok(Pose::from_array(p))
    }

    /// Whether every coefficient in use and every scale is finite and the
    /// degree is supported.
    pub fn is_valid(&self) -> bool {
        let n = self.terms();
        self.degree <= FREE_MIRROR_MAX_DEGREE
            && self.inverse_scale.iter().all(|s| s.is_finite())
            && self
                .coefficients
                .iter()
                .all(|c| c.iter().take(n).all(|v| v.is_finite()))
    }
}
