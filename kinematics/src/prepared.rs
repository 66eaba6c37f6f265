//! A manipulator with the per-arm constants of its inverse kinematics worked
//! out once.
//!
//! Every call of [`Manipulator::inverse`] derives, per arm, constants that
//! depend on the parameters only: the arm length and its reciprocal, the
//! neutral offset and mounting rotation, and which hinges shift and have the
//! fitted shape (zero along the hinge axis, odd lateral, even axial), and it
//! gathers each arm pair's coefficients into two-wide lanes. For parameters
//! that do not change — the generated crate's, or a calibrated set in
//! firmware — [`Prepared`] holds both ([`ArmConstants`], [`PairConstants`]),
//! and its inverse kinematics is bit for bit [`Manipulator::inverse`]'s
//! without that set-up. It is about 8 kB (f64) more than the parameters.

use crate::LOAD_CORRECTION_TERMS;
use crate::chain::Neutral;
use crate::hinge::{PARITY_TERMS, parity_slot};
use crate::lanes::P2;
use crate::{Actuators, ArmParams, Error, InverseSolution, Manipulator, Model, Pose, Real};

/// The constants of one arm's inverse kinematics (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmConstants<T = f64> {
    /// l1 + … + l6, m.
    pub length: T,
    /// 1 / length, 1/m.
    pub inv_length: T,
    /// R_bᵀ (p − b) − (0, 0, L): the neutral end point's offset from the
    /// chain's, m (zero, to 32 ulps, for a consistent geometry).
    pub offset: [T; 3],
    /// R_bᵀ R_a − I, row-major (zero unless the arm has a mounting rotation).
    pub rot: [[T; 3]; 3],
    /// Whether the arm has a mounting rotation (R_b ≠ R_a).
    pub mounted: bool,
    /// Per hinge θ1, θ2, θ4, θ5: whether its pivot shift is evaluated (it is
    /// not an ideal hinge).
    pub shifting: [bool; 4],
    /// Per hinge: whether its pivot shift has the parity of a symmetric hinge, evaluated in
    /// θ² (anything else takes the general, exact path).
    pub parity: [bool; 4],
}

impl<T: Real> ArmConstants<T> {
    /// The constants of `arm`.
    pub fn of(arm: &ArmParams<T>) -> Self {
        Self::for_model(arm, true)
    }

    /// The constants a model needs: without `pivot_shift` (the basic model,
    /// which never reads them) the hinge flags are left false instead of
    /// scanning the coefficients.
    #[inline(always)]
    pub(crate) fn for_model(arm: &ArmParams<T>, pivot_shift: bool) -> Self {
        let n = Neutral::of(arm);
        ArmConstants {
            length: n.length,
            inv_length: n.inv_length,
            offset: n.offset,
            rot: n.rot,
            mounted: n.mounted,
            shifting: core::array::from_fn(|k| pivot_shift && !arm.hinges[k].is_ideal()),
            parity: core::array::from_fn(|k| {
                pivot_shift && arm.hinges[k].off_structure(k & 1) == 0
            }),
        }
    }

    /// The chain's view of the constants.
    #[inline(always)]
    pub(crate) fn neutral(&self) -> Neutral<T> {
        Neutral {
            length: self.length,
            inv_length: self.inv_length,
            offset: self.offset,
            rot: self.rot,
            mounted: self.mounted,
        }
    }
}

/// The coefficients of arms 2p + 1 and 2p + 2 (p = 0, 1, 2) side by side,
/// `[arm 2p + 1, arm 2p + 2]`, in the order the inverse kinematics reads
/// them, which solves two arms at once in two-wide vector registers: each
/// coefficient pair is then one aligned load (or a memory operand) instead of
/// two loads and a shuffle. 16-byte aligned, so that every f64 pair is.
/// Copies of [`ArmParams`] entries only, made by the `const fn`
/// [`PairConstants::of`]; the geometry is there too, for the pair's goal.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub struct PairConstants<T = f64> {
    /// Per hinge θ1, θ2, θ4, θ5: the coefficients of its parity shape (see
    /// [`ArmConstants::parity`]), the lateral component's θ¹, θ³, θ⁵
    /// then ε_z's θ⁰, θ², θ⁴, θ⁶ (m / rad^i); read only for a hinge that has
    /// that shape in both arms.
    pub hinges: [[P2<T>; PARITY_TERMS]; 4],
    /// [`LoadCorrection::coefficients`](crate::LoadCorrection::coefficients) of both
    /// arms, m.
    pub load_correction: [P2<T>; LOAD_CORRECTION_TERMS],
    /// l1 … l6, m.
    pub lengths: [P2<T>; 6],
    /// Columns x, y, z of the base frame R_b.
    pub base_frame: [[P2<T>; 3]; 3],
    /// Attachment point p on the mirror, m.
    pub attach: [P2<T>; 3],
}

impl<T: Real> PairConstants<T> {
    /// The interleaved coefficients of the arms `a` and `b`.
    pub const fn of(a: &ArmParams<T>, b: &ArmParams<T>) -> Self {
        let arms = [a, b];
        let any = a.lengths[0];
        let mut hinges = [[P2([any; 2]); PARITY_TERMS]; 4];
        let mut load_correction = [P2([any; 2]); LOAD_CORRECTION_TERMS];
        let mut lengths = [P2([any; 2]); 6];
        let mut base_frame = [[P2([any; 2]); 3]; 3];
        let mut attach = [P2([any; 2]); 3];
        let mut l = 0;
        while l < 2 {
            let mut k = 0;
            while k < 4 {
                let c = &arms[l].hinges[k].coefficients;
                // x-hinges (θ1, θ4) shift along y, y-hinges along x
                let lateral = if k & 1 == 0 { 1 } else { 0 };
                let mut i = 0;
                while i < PARITY_TERMS {
                    let (axial, comp) = if i % 2 == 0 {
                        (true, 2)
                    } else {
                        (false, lateral)
                    };
                    hinges[k][parity_slot(axial, i)].0[l] = c[comp][i];
                    i += 1;
                }
                k += 1;
            }
            let mut j = 0;
            while j < 6 {
                lengths[j].0[l] = arms[l].lengths[j];
                j += 1;
            }
            let mut j = 0;
            while j < 3 {
                attach[j].0[l] = arms[l].attach[j];
                let mut i = 0;
                while i < 3 {
                    base_frame[j][i].0[l] = arms[l].base_frame[j][i];
                    i += 1;
                }
                j += 1;
            }
            let mut t = 0;
            while t < LOAD_CORRECTION_TERMS {
                load_correction[t].0[l] = arms[l].load_correction.coefficients[t];
                t += 1;
            }
            l += 1;
        }
        PairConstants {
            hinges,
            load_correction,
            lengths,
            base_frame,
            attach,
        }
    }

    /// The three pairs of `m`.
    pub const fn all(m: &Manipulator<T>) -> [Self; 3] {
        let a = &m.arms;
        [
            Self::of(&a[0], &a[1]),
            Self::of(&a[2], &a[3]),
            Self::of(&a[4], &a[5]),
        ]
    }
}

/// A [`Manipulator`] with its [`ArmConstants`] and [`PairConstants`]. Build it with
/// [`Prepared::new`]; a `const` written by a code generator must hold exactly
/// what `new` computes ([`Prepared::is_consistent`] checks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prepared<T = f64> {
    /// The parameters.
    pub manipulator: Manipulator<T>,
    /// The constants of each arm, from `manipulator`.
    pub arms: [ArmConstants<T>; 6],
    /// The coefficients of each arm pair, from `manipulator`
    /// ([`PairConstants::all`]).
    pub pairs: [PairConstants<T>; 3],
    /// Whether every arm has the reference sequence
    /// ([`Manipulator::is_reference_sequence`]), so that the specialised path
    /// evaluates it with these constants; decided once, here.
    pub specialised: bool,
    /// Whether a hinge has a parasitic rotation
    /// ([`Manipulator::has_parasitic_rotation`]), which sends the improved
    /// D–H model to the general path ([`Manipulator::takes_specialised_path`]).
    pub parasitic: bool,
}

impl<T: Real> Prepared<T> {
    /// `manipulator` with its constants.
    pub fn new(manipulator: &Manipulator<T>) -> Self {
        Prepared {
            manipulator: *manipulator,
            arms: core::array::from_fn(|i| ArmConstants::of(&manipulator.arms[i])),
            pairs: PairConstants::all(manipulator),
            specialised: manipulator.is_reference_sequence(),
            parasitic: manipulator.has_parasitic_rotation(),
        }
    }

    /// Whether the constants are those of the parameters (a stale or
    /// hand-edited `const` is not).
    pub fn is_consistent(&self) -> bool {
        *self == Prepared::new(&self.manipulator)
    }

    /// [`Manipulator::inverse`] of the parameters, bit for bit.
    ///
    /// The constants serve the specialised path of the reference arm
    /// sequence; a manipulator with another sequence, or the improved model
    /// of one with a parasitic rotation, takes the general path, which needs
    /// none (the same as [`Manipulator::inverse`]).
    pub fn inverse(&self, model: Model, pose: &Pose<T>) -> Result<Actuators<T>, Error> {
        if !self.takes_specialised_path(model) {
            return self.manipulator.inverse(model, pose);
        }
        self.inverse_specialised(model, pose)
    }

    /// [`Manipulator::takes_specialised_path`] from the flags decided once.
    #[inline(always)]
    fn takes_specialised_path(&self, model: Model) -> bool {
        self.specialised && !(model.pivot_shift() && self.parasitic)
    }

    /// [`inverse`](Self::inverse) by the specialised path, its own function
    /// so that its code does not depend on the general path's.
    #[inline(never)]
    fn inverse_specialised(&self, model: Model, pose: &Pose<T>) -> Result<Actuators<T>, Error> {
        let mut actuators = [T::ZERO; 6];
        self.manipulator
            .inverse_into(model, pose, Some(self), &mut actuators, None)?;
        Ok(actuators)
    }

    /// [`Manipulator::inverse_with_stats`] of the parameters, bit for bit
    /// (for another arm sequence than the reference, the general path).
    pub fn inverse_with_stats(
        &self,
        model: Model,
        pose: &Pose<T>,
    ) -> Result<InverseSolution<T>, Error> {
        if !self.takes_specialised_path(model) {
            return self.manipulator.inverse_with_stats(model, pose);
        }
        let mut out = InverseSolution::ZERO;
        let InverseSolution {
            actuators,
            joints,
            iterations,
        } = &mut out;
        self.manipulator.inverse_into(
            model,
            pose,
            Some(self),
            actuators,
            Some((joints, iterations)),
        )?;
        Ok(out)
    }
}
