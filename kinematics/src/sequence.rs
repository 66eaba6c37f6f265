//! The order of an arm's joints: one actuator and five rotational joints.

/// One joint of an arm's serial chain, acting about (or along) the arm's
/// local axes as they are at that point of the chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Joint {
    /// The actuated prismatic joint Tz(r), along the local z; r in m.
    Actuator,
    /// A flexure hinge about the local x, X(θ) = Trans(ε(θ)) · Rx(θ).
    HingeX,
    /// A flexure hinge about the local y, Y(θ) = Trans(ε(θ)) · Ry(θ).
    HingeY,
    /// The torsion link Rz(θ) about the arm's own axis (no pivot shift).
    Torsion,
}

impl Joint {
    /// Whether the joint rotates (every joint but the actuator).
    pub const fn is_rotational(self) -> bool {
        !matches!(self, Joint::Actuator)
    }

    /// Whether the joint is a flexure hinge (x or y), i.e. has a
    /// [`HingeShift`](crate::HingeShift).
    pub const fn is_hinge(self) -> bool {
        matches!(self, Joint::HingeX | Joint::HingeY)
    }
}

/// The joints J1 … J6 of an arm in chain order: the chain in the arm's base
/// frame is `J1(q1) · Tz(l1) · J2(q2) · Tz(l2) · … · J6(q6) · Tz(l6)`.
///
/// A valid sequence (no [`defect`](Self::defect)) has exactly one
/// [`Joint::Actuator`], one [`Joint::Torsion`], two [`Joint::HingeX`] and two
/// [`Joint::HingeY`]. The rotational joints are numbered θ1 … θ5 in sequence
/// order, the hinges 0 … 3 in sequence order (the slots of
/// [`ArmParams::hinges`](crate::ArmParams::hinges)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ArmSequence {
    /// J1 … J6.
    pub joints: [Joint; 6],
}

impl ArmSequence {
    /// The paper's arm: the actuator at the base, then hinge(x), hinge(y),
    /// the torsion link, hinge(x), hinge(y). The kinematics has a specialised
    /// path for it.
    pub const REFERENCE: Self = ArmSequence {
        joints: [
            Joint::Actuator,
            Joint::HingeX,
            Joint::HingeY,
            Joint::Torsion,
            Joint::HingeX,
            Joint::HingeY,
        ],
    };

    /// Whether this is [`REFERENCE`](Self::REFERENCE).
    #[inline(always)]
    pub const fn is_reference(&self) -> bool {
        let mut k = 0;
        while k < 6 {
            if self.joints[k] as u8 != Self::REFERENCE.joints[k] as u8 {
                return false;
            }
            k += 1;
        }
        true
    }

    /// What is wrong with the joints, or `None` when they are a permutation
    /// of {actuator, hinge(x), hinge(x), hinge(y), hinge(y), torsion link}
    /// ([`ArmParams::validate`](crate::ArmParams::validate) reports it as an
    /// error).
    pub const fn defect(&self) -> Option<&'static str> {
        let mut count = [0u8; 4];
        let mut k = 0;
        while k < 6 {
            count[self.joints[k] as usize] += 1;
            k += 1;
        }
        if count[Joint::Actuator as usize] != 1 {
            return Some("the sequence needs exactly one actuator");
        }
        if count[Joint::Torsion as usize] != 1 {
            return Some("the sequence needs exactly one torsion link");
        }
        if count[Joint::HingeX as usize] != 2 || count[Joint::HingeY as usize] != 2 {
            return Some("the sequence needs exactly two x-hinges and two y-hinges");
        }
        None
    }

    /// Index (0 … 5) of the actuator in the sequence (6 if there is none).
    #[inline(always)]
    pub const fn actuator(&self) -> usize {
        let mut k = 0;
        while k < 6 {
            if matches!(self.joints[k], Joint::Actuator) {
                return k;
            }
            k += 1;
        }
        6
    }

    /// The rotational joints θ1 … θ5: for each, its place in the sequence
    /// (0 … 5) and its hinge slot (0 … 3, or `None` for the torsion link).
    pub const fn rotational(&self) -> [(usize, Option<usize>); 5] {
        let mut out = [(0, None); 5];
        let (mut n, mut h, mut k) = (0, 0, 0);
        while k < 6 && n < 5 {
            let j = self.joints[k];
            if j.is_rotational() {
                out[n] = (k, if j.is_hinge() { Some(h) } else { None });
                if j.is_hinge() {
                    h += 1;
                }
                n += 1;
            }
            k += 1;
        }
        out
    }

    /// The local axis (0: x, 1: y) of each hinge slot 0 … 3, in sequence
    /// order (x for a missing slot of an invalid sequence).
    pub const fn hinge_axes(&self) -> [usize; 4] {
        let mut out = [0; 4];
        let (mut h, mut k) = (0, 0);
        while k < 6 {
            match self.joints[k] {
                Joint::HingeX if h < 4 => {
                    out[h] = 0;
                    h += 1;
                }
                Joint::HingeY if h < 4 => {
                    out[h] = 1;
                    h += 1;
                }
                _ => {}
            }
            k += 1;
        }
        out
    }

    /// The two points of the first-order model's rigid strut, as places
    /// along the arm (0 … 6: joint k's position, 6 the attachment point):
    /// with the actuator first or last, the arm's ends (0 and 6, the paper's
    /// |p′ − b| − |p − b|); with it inside the arm, the pivots of the nearest
    /// hinges on either side of it (the Gough–Stewart strut between its two
    /// universal joints), or an end of the arm where no hinge is on that
    /// side.
    pub const fn strut(&self) -> (usize, usize) {
        let a = self.actuator();
        if a == 0 || a >= 5 {
            return (0, 6);
        }
        let mut lower = 0;
        let mut k = a;
        while k > 0 {
            k -= 1;
            if self.joints[k].is_hinge() {
                lower = k;
                break;
            }
        }
        let mut upper = 6;
        let mut k = a + 1;
        while k < 6 {
            if self.joints[k].is_hinge() {
                upper = k;
                break;
            }
            k += 1;
        }
        (lower, upper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Joint::*;

    #[test]
    fn the_reference_is_valid_and_numbered_as_the_paper() {
        let s = ArmSequence::REFERENCE;
        assert!(s.defect().is_none() && s.is_reference());
        assert_eq!(s.actuator(), 0);
        assert_eq!(
            s.rotational(),
            [
                (1, Some(0)),
                (2, Some(1)),
                (3, None),
                (4, Some(2)),
                (5, Some(3))
            ]
        );
        assert_eq!(s.hinge_axes(), [0, 1, 0, 1]);
        assert_eq!(s.strut(), (0, 6));
    }

    #[test]
    fn a_strut_actuator_sits_between_the_nearest_hinges() {
        let s = ArmSequence {
            joints: [HingeY, HingeX, Torsion, Actuator, HingeY, HingeX],
        };
        assert!(s.defect().is_none() && !s.is_reference());
        assert_eq!(s.actuator(), 3);
        assert_eq!(s.strut(), (1, 4));
        assert_eq!(s.hinge_axes(), [1, 0, 1, 0]);
        assert_eq!(s.rotational()[2], (2, None));
    }

    #[test]
    fn wrong_joint_counts_are_refused() {
        for joints in [
            [HingeX, HingeX, HingeY, Torsion, HingeX, HingeY],
            [Actuator, Actuator, HingeY, Torsion, HingeX, HingeY],
            [Actuator, HingeX, HingeY, HingeY, HingeX, HingeY],
            [Actuator, HingeX, HingeX, Torsion, HingeX, HingeY],
        ] {
            assert!(ArmSequence { joints }.defect().is_some());
        }
    }
}
