//! One arm's chain as a global transform, for callers that evaluate a single arm.

use super::{Angles, eval, hinge_shifts};
use crate::error::{check_finite, element_names};
use crate::linalg::{add, mul_cols, mul_mv, sub};
use crate::{ArmParams, Error, Joints, Real};

impl<T: Real> ArmParams<T> {
    /// T(q) of this arm's chain in the global frame: the mirror-frame pose
    /// (rotation row-major, translation \[m\]) the arm reaches at the joint
    /// vector `joints` = (r \[m\], θ1 … θ5 \[rad\]). `pivot_shift` selects the
    /// improved (true) or the basic (false) D–H joints.
    pub fn chain_transform(
        &self,
        pivot_shift: bool,
        joints: &Joints<T>,
    ) -> Result<([[T; 3]; 3], [T; 3]), Error> {
        check_finite(joints, &element_names!("joints"))?;
        let th = [joints[1], joints[2], joints[3], joints[4], joints[5]];
        let angles = Angles::from_angles(th);
        let ch = if self.sequence.is_reference() {
            eval::<_, false>(
                self,
                &hinge_shifts(self, pivot_shift, false),
                self.length(),
                joints[0],
                &angles,
            )
        } else {
            crate::general::eval(self, pivot_shift, self.length(), joints[0], &angles).chain
        };
        // Global rotation R_b Rc R_aᵀ, column j = R_b Rc (row j of R_a).
        let mut rot = [[T::ZERO; 3]; 3];
        for j in 0..3 {
            let ra_row = [self.frame[0][j], self.frame[1][j], self.frame[2][j]];
            let col = mul_cols(&self.base_frame, mul_cols(&ch.rot, ra_row));
            for (i, row) in rot.iter_mut().enumerate() {
                row[j] = col[i];
            }
        }
        let end = add(self.base, mul_cols(&self.base_frame, ch.end));
        let t = sub(end, mul_mv(&rot, self.attach));
        for v in rot.iter().flatten().chain(t.iter()) {
            if !v.is_finite() {
                return Err(Error::Overflow { arm: None });
            }
        }
        Ok((rot, t))
    }
}
