//! The goal of an arm's chain for a mirror pose, in the arm's local base frame.

use crate::lanes::{Num, P2};
use crate::linalg::{M3, V3, add, dot, mul_cols_t, mul_mv, sub};
use crate::{ArmParams, Real};

/// Per-arm constants of the goal, computed once per call.
#[derive(Clone, Copy)]
pub(crate) struct Neutral<T> {
    /// l1 + … + l6, m.
    pub length: T,
    /// 1 / length, 1/m.
    pub inv_length: T,
    /// R_bᵀ (p − b) − (0, 0, L): the neutral end point's offset from the
    /// chain's neutral end point, m (zero for a consistent geometry).
    pub offset: V3<T>,
    /// R_bᵀ R_a − I (zero unless there is a mounting rotation).
    pub rot: M3<T>,
    /// Whether R_b ≠ R_a (else `rot` is zero).
    pub mounted: bool,
}

/// Zeroes what is only rounding noise of the parameters, so that a geometry
/// whose constants were rounded (base = attach − L z to within ulps) still
/// maps the neutral pose to exactly zero set-points. 32 ulps of the arm's
/// coordinate scale is far below any physical offset (≈ 1e-15 m here).
#[inline(always)]
fn snap<T: Real>(v: T, tol: T) -> T {
    if v.abs() <= tol { T::ZERO } else { v }
}

impl<T: Real> Neutral<T> {
    #[inline(always)]
    pub fn of(arm: &ArmParams<T>) -> Self {
        let length = arm.length();
        let scale_ =
            length + crate::linalg::max_abs3(arm.attach) + crate::linalg::max_abs3(arm.base);
        let tol = T::from_f64(32.0) * T::EPSILON * scale_;
        let d = mul_cols_t(&arm.base_frame, sub(arm.attach, arm.base));
        let offset = [snap(d[0], tol), snap(d[1], tol), snap(d[2] - length, tol)];
        let mut rot = [[T::ZERO; 3]; 3];
        let mounted = arm.base_frame != arm.frame;
        if mounted {
            let tol = T::from_f64(32.0) * T::EPSILON;
            for (j, row) in rot.iter_mut().enumerate() {
                for (k, v) in row.iter_mut().enumerate() {
                    let id = if j == k { T::ONE } else { T::ZERO };
                    *v = snap(dot(arm.base_frame[j], arm.frame[k]) - id, tol);
                }
            }
        }
        Neutral {
            length,
            inv_length: T::ONE / length,
            offset,
            rot,
            mounted,
        }
    }
}

/// The chain's goal in the local base frame.
#[derive(Clone, Copy)]
pub(crate) struct Goal<T> {
    /// End point minus (0, 0, L), m.
    pub disp: V3<T>,
    /// End rotation minus I, row-major.
    pub k: M3<T>,
}

/// The goal of `arm` for the mirror pose with translation `t` \[m\],
/// rotation `rm1` = R − I and Euler parameters `q` (of R).
///
/// The rotation goal R_bᵀ R R_a − I = Q + N + Q N with N = R_bᵀ R_a − I
/// ([`Neutral::rot`]) and Q = R_bᵀ R R_b − I, the rotation of the Euler
/// parameters (λ0, R_bᵀ λ): a 3-vector rotated instead of two matrix products.
#[inline(always)]
pub(crate) fn goal<T: Real>(
    arm: &ArmParams<T>,
    n: &Neutral<T>,
    t: V3<T>,
    rm1: &M3<T>,
    q: &[T; 4],
) -> Goal<T> {
    let mut g = goal_unmounted(&arm.base_frame, arm.attach, n.offset, t, rm1, q);
    if n.mounted {
        g.k = mounted(&g.k, &n.rot);
    }
    g
}

/// [`goal`] of two arms, one per lane: lane for lane the same operations.
/// `frame` and `attach` are the arms' R_b and p, packed ([`pack_frames`]);
/// `t`, `rm1` and `q` are the pose's, the same in both lanes.
#[inline(always)]
pub(crate) fn goal_pair<T: Real>(
    frame: &[V3<P2<T>>; 3],
    attach: V3<P2<T>>,
    n: [&Neutral<T>; 2],
    t: V3<P2<T>>,
    rm1: &M3<P2<T>>,
    q: &[P2<T>; 4],
) -> Goal<P2<T>> {
    let offset = core::array::from_fn(|k| P2([n[0].offset[k], n[1].offset[k]]));
    let mut g = goal_unmounted(frame, attach, offset, t, rm1, q);
    for (l, n) in n.into_iter().enumerate() {
        if n.mounted {
            let k = mounted(&g.k.map(|row| row.map(|v| v.0[l])), &n.rot);
            for (row, kr) in g.k.iter_mut().zip(k) {
                for (v, kv) in row.iter_mut().zip(kr) {
                    v.0[l] = kv;
                }
            }
        }
    }
    g
}

/// The base frames R_b and attachment points p of two arms, lane by lane.
#[inline(always)]
pub(crate) fn pack_frames<T: Real>(arms: [&ArmParams<T>; 2]) -> ([V3<P2<T>>; 3], V3<P2<T>>) {
    let [a, b] = arms;
    let pack3 = |x: V3<T>, y: V3<T>| [P2([x[0], y[0]]), P2([x[1], y[1]]), P2([x[2], y[2]])];
    let frame = [
        pack3(a.base_frame[0], b.base_frame[0]),
        pack3(a.base_frame[1], b.base_frame[1]),
        pack3(a.base_frame[2], b.base_frame[2]),
    ];
    (frame, pack3(a.attach, b.attach))
}

/// [`goal`] without the mounting rotation: `frame` = R_b (columns),
/// `attach` = p, `offset` = [`Neutral::offset`].
#[inline(always)]
fn goal_unmounted<N: Num>(
    frame: &[V3<N>; 3],
    attach: V3<N>,
    offset: V3<N>,
    t: V3<N>,
    rm1: &M3<N>,
    q: &[N; 4],
) -> Goal<N> {
    let moved = add(t, mul_mv(rm1, attach));
    let disp = add(offset, mul_cols_t(frame, moved));
    let v = mul_cols_t(frame, [q[1], q[2], q[3]]);
    let k = crate::pose::rotation_minus_identity(&[q[0], v[0], v[1], v[2]]);
    Goal { disp, k }
}

/// Q + N + Q N for the rotation goal Q (minus I) and the mounting rotation N
/// (minus I) of [`goal`].
#[inline(always)]
fn mounted<T: Real>(qm: &M3<T>, rot: &M3<T>) -> M3<T> {
    let mut k = *qm;
    for (j, row) in k.iter_mut().enumerate() {
        for (kk, x) in row.iter_mut().enumerate() {
            let qn = qm[j][0] * rot[0][kk] + qm[j][1] * rot[1][kk] + qm[j][2] * rot[2][kk];
            *x = (*x + rot[j][kk]) + qn;
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ArmSequence, HingeShift, LoadCorrection};

    /// An arm along `z` from `base` with the mounting frame turned by `tilt` rad about
    /// x (0: none).
    fn arm(base: V3<f64>, tilt: f64) -> ArmParams<f64> {
        let frame = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let (s, c) = tilt.sin_cos();
        let lengths = [9.75e-3, 12.5e-3, 14.75e-3, 14.75e-3, 12.5e-3, 9.75e-3];
        let l: f64 = lengths.iter().sum();
        ArmParams {
            base,
            // a 3 µm offset from the chain's neutral end, so that `offset` is not zero
            attach: [base[0] + 3e-6, base[1], base[2] + l],
            frame: [frame[0], [0.0, c, s], [0.0, -s, c]],
            base_frame: frame,
            lengths,
            hinges: [HingeShift::IDEAL; 4],
            load_correction: LoadCorrection::NONE,
            sequence: ArmSequence::REFERENCE,
        }
    }

    #[test]
    fn the_pair_goal_is_the_scalar_goal_lane_for_lane() {
        let q = crate::Pose::new(1e-3, -2e-3, 3e-4, 0.02, -0.03, 0.01)
            .lambda()
            .unwrap()
            .q;
        let rm1 = crate::pose::rotation_minus_identity(&q);
        let t = [1e-3, -2e-3, 3e-4];
        let arms = [
            arm([0.025, 0.0, -0.074], 0.0),
            arm([0.0, 0.02, -0.07], 2e-3),
        ];
        let n = arms.map(|a| Neutral::of(&a));
        assert!(!n[0].mounted && n[1].mounted && n[0].offset[0] != 0.0);
        let s3 = |x: V3<f64>| x.map(P2::splat);
        for (a, b) in [(0, 1), (1, 0), (0, 0), (1, 1)] {
            let (frame, attach) = pack_frames([&arms[a], &arms[b]]);
            let g = goal_pair(
                &frame,
                attach,
                [&n[a], &n[b]],
                s3(t),
                &rm1.map(s3),
                &q.map(P2::splat),
            );
            for (lane, i) in [(0, a), (1, b)] {
                let s = goal(&arms[i], &n[i], t, &rm1, &q);
                for k in 0..3 {
                    assert_eq!(g.disp[k].0[lane].to_bits(), s.disp[k].to_bits());
                    for j in 0..3 {
                        assert_eq!(g.k[k][j].0[lane].to_bits(), s.k[k][j].to_bits());
                    }
                }
            }
        }
    }
}
