//! The general 3-D cantilever under a dead tip force and moment.

use super::*;

/// Tip state of a 3-D cantilever.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodTip {
    /// Tip position r(L) [m] in the global frame (the root is at the
    /// origin).
    pub position: [f64; 3],
    /// Tip material frame R(L), row-major `rotation[row][col]`; column j is
    /// the tip's local axis j expressed in global coordinates (so
    /// `rotation · e1` is the tip tangent). R(0) = I.
    pub rotation: [[f64; 3]; 3],
    /// Internal moment at the root m(0) [N·m], global frame: the moment the
    /// rod exerts on the clamp about the origin, = M + r(L) × F. The clamp's
    /// reaction moment on the rod is its negative.
    pub moment_root: [f64; 3],
}

/// Non-dimensional rod data: lengths in units of L, moments in B/L and
/// forces in B/L², with B = max(EIy, EIz).
#[derive(Clone, Copy, Debug)]
pub(super) struct RodScaled {
    /// 1/(EA L²/B) (0 when inextensible).
    inv_ea: f64,
    /// (B/GJ, B/EIy, B/EIz).
    inv_c: [f64; 3],
    /// Scaled tip force.
    f: [f64; 3],
    /// Scaled tip moment.
    m: [f64; 3],
    /// Moment scale B/L [N·m] for converting back.
    moment_unit: f64,
}

pub(super) fn rod_scaled(
    l: f64,
    ea: f64,
    gj: f64,
    eiy: f64,
    eiz: f64,
    f: [f64; 3],
    m: [f64; 3],
) -> RodScaled {
    assert!(l > 0.0 && l.is_finite(), "rod: bad length {l}");
    assert!(ea > 0.0, "rod: bad EA {ea}");
    for (name, v) in [("GJ", gj), ("EIy", eiy), ("EIz", eiz)] {
        assert!(v > 0.0 && v.is_finite(), "rod: bad {name} {v}");
    }
    assert!(
        f.iter().chain(m.iter()).all(|v| v.is_finite()),
        "rod: non-finite load"
    );
    let b = eiy.max(eiz);
    RodScaled {
        inv_ea: b / (ea * l * l),
        inv_c: [b / gj, b / eiy, b / eiz],
        f: scale3(f, l * l / b),
        m: scale3(m, l / b),
        moment_unit: b / l,
    }
}

/// Derivatives of position and (unnormalised) quaternion for internal
/// moment `m` and force `f` (both scaled, global frame).
pub(super) fn rod_kinematics(
    q: &[f64],
    m: [f64; 3],
    f: [f64; 3],
    p: &RodScaled,
) -> ([f64; 3], [f64; 4]) {
    let r = quat_to_matrix(q);
    // Body-frame moment μ = Rᵀ m and curvature κ = C⁻¹ μ.
    let mu = [
        r[0][0] * m[0] + r[1][0] * m[1] + r[2][0] * m[2],
        r[0][1] * m[0] + r[1][1] * m[1] + r[2][1] * m[2],
        r[0][2] * m[0] + r[1][2] * m[1] + r[2][2] * m[2],
    ];
    let kappa = [mu[0] * p.inv_c[0], mu[1] * p.inv_c[1], mu[2] * p.inv_c[2]];
    let t = [r[0][0], r[1][0], r[2][0]];
    let stretch = 1.0 + dot3(t, f) * p.inv_ea;
    // q' = ½ q ⊗ (0, κ) is R' = R hat(κ) (κ is a body-frame rate).
    let (w, v) = (q[0], [q[1], q[2], q[3]]);
    let vxk = cross3(v, kappa);
    let dq = [
        -0.5 * dot3(v, kappa),
        0.5 * (w * kappa[0] + vxk[0]),
        0.5 * (w * kappa[1] + vxk[1]),
        0.5 * (w * kappa[2] + vxk[2]),
    ];
    (scale3(t, stretch), dq)
}

/// Integrates the full rod state y = (r, q, m) from the root with root
/// moment `m0` (scaled) under scaled force `f`.
pub(super) fn rod_integrate_full(
    p: &RodScaled,
    f: [f64; 3],
    m0: [f64; 3],
) -> Result<[f64; 10], IntegrationError> {
    let rhs = |_s: f64, y: &[f64; 10]| -> [f64; 10] {
        let m = [y[7], y[8], y[9]];
        let (dr, dq) = rod_kinematics(&y[3..7], m, f, p);
        // Moment balance m' + r' × n = 0 with n ≡ f.
        let dm = cross3(f, dr);
        [
            dr[0], dr[1], dr[2], dq[0], dq[1], dq[2], dq[3], dm[0], dm[1], dm[2],
        ]
    };
    let y0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, m0[0], m0[1], m0[2]];
    integrate_dop853(rhs, 0.0, 1.0, y0, ODE_TOL, [ODE_TOL; 10], |_, _| {}).map(|(y, _)| y)
}

/// Solves the 3×3 system `a x = b` by Gaussian elimination with partial
/// pivoting; `None` if singular.
pub(super) fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        if a[piv][col] == 0.0 || !a[piv][col].is_finite() {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..3 {
            let factor = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (ark, ack) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *ark -= factor * ack;
            }
            b[row] -= factor * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut acc = b[row];
        for k in row + 1..3 {
            acc -= a[row][k] * x[k];
        }
        x[row] = acc / a[row][row];
    }
    Some(x)
}

/// Newton iteration on the root moment for the load fraction `lam`,
/// starting from `guess`. Returns the converged root moment and the tip
/// state.
pub(super) fn rod_newton(
    p: &RodScaled,
    lam: f64,
    guess: [f64; 3],
) -> Option<([f64; 3], [f64; 10])> {
    let f = scale3(p.f, lam);
    let m_tip = scale3(p.m, lam);
    let scale = 1.0 + max_abs3(m_tip) + max_abs3(f);
    let residual = |m0: [f64; 3]| -> Option<([f64; 3], [f64; 10])> {
        let y = rod_integrate_full(p, f, m0).ok()?;
        Some((sub3([y[7], y[8], y[9]], m_tip), y))
    };
    let mut m0 = guess;
    let (mut res, mut y) = residual(m0)?;
    // The shooting map is only as smooth as the integration error (~1e-14
    // of the scale), so stop on a tiny residual, a tiny step, or when the
    // residual stops decreasing at the noise floor.
    let res_tol = 1e-13 * scale;
    let noise_floor = 1e-11 * scale;
    for _ in 0..15 {
        let nr = max_abs3(res);
        if nr <= res_tol {
            return Some((m0, y));
        }
        // Forward-difference Jacobian ∂(m(L))/∂(m(0)).
        let h = 1e-7 * scale;
        let mut jac = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut mp = m0;
            mp[j] += h;
            let (rp, _) = residual(mp)?;
            for i in 0..3 {
                jac[i][j] = (rp[i] - res[i]) / h;
            }
        }
        let step = solve3(jac, scale3(res, -1.0))?;
        let m_new = add3(m0, step);
        let (res_new, y_new) = residual(m_new)?;
        let nr_new = max_abs3(res_new);
        if nr_new.is_nan() || nr_new >= nr {
            // No progress: either converged to the noise floor or the
            // iterate is outside Newton's basin (the caller then takes a
            // smaller load step).
            return (nr <= noise_floor).then_some((m0, y));
        }
        m0 = m_new;
        res = res_new;
        y = y_new;
        if max_abs3(step) <= 1e-15 * scale && nr_new <= noise_floor {
            return Some((m0, y));
        }
    }
    None
}

/// General 3-D cantilever (Kirchhoff rod, see the module docs) clamped at
/// the origin with R(0) = I, under a dead tip force `f` [N] and a dead tip
/// moment `m` [N·m], both in global coordinates.
///
/// Arguments: length `l` [m], `ea` [N] (`f64::INFINITY` = inextensible),
/// `gj`, `eiy`, `eiz` [N·m²].
///
/// Method: shooting on the root moment m(0) so that m(L) = M, integrating
/// (r, quaternion, m) from the root with DOP853 at [`ODE_TOL`]; Newton with
/// a forward-difference Jacobian, inside a load continuation (all loads
/// scaled by λ: 0 → 1, adaptive increments, a single increment when Newton
/// converges close to the linear estimate). An increment is accepted only
/// if Newton's correction to the predictor is small, so the result is the
/// equilibrium branch connected to the unloaded state, not one of the
/// other roots of the shooting map (looped shapes) that exist at large
/// loads.
///
/// Accuracy: about 1e-13 (relative to L for positions, absolute for the
/// rotation matrix) for load parameters |F|L²/EI up to about 80, checked
/// against the planar elastica. The root-to-tip shooting amplifies
/// round-off roughly like exp(sqrt(|F|L²/EI)), so much larger loads lose
/// digits or stall.
///
/// # Panics
/// On invalid input, or if the continuation cannot reach the full load
/// (past a limit point or bifurcation of the branch, or at extreme loads).
/// Beyond buckling of a perfectly straight, axially compressed rod the
/// branch followed is the (unstable) straight one.
pub fn rod_3d_tip_loads(
    l: f64,
    ea: f64,
    gj: f64,
    eiy: f64,
    eiz: f64,
    f: [f64; 3],
    m: [f64; 3],
) -> RodTip {
    let p = rod_scaled(l, ea, gj, eiy, eiz, f, m);
    // Linear estimate of the root moment: M + L e1 × F.
    let linear_guess = |lam: f64| scale3(add3(p.m, cross3([1.0, 0.0, 0.0], p.f)), lam);
    let mut lam_done = 0.0;
    let mut m0_done = [0.0; 3];
    let mut previous: Option<(f64, [f64; 3])> = None;
    let mut tip: Option<[f64; 10]> = None;
    let mut dlam: f64 = 1.0;
    while lam_done < 1.0 {
        let lam = (lam_done + dlam).min(1.0);
        // Secant predictor along the branch once two points are known.
        let guess = match previous {
            Some((lp, mp)) => add3(
                m0_done,
                scale3(sub3(m0_done, mp), (lam - lam_done) / (lam_done - lp)),
            ),
            None => linear_guess(lam),
        };
        // Accept a step only if Newton converged close to the predictor:
        // a large correction means the iterate may have jumped to another
        // equilibrium branch (the shooting map has many roots at large
        // loads), so retry with a smaller load increment instead.
        let load_scale = 1.0 + lam * (max_abs3(p.m) + max_abs3(p.f));
        let branch_tol = 0.25 * max_abs3(sub3(guess, m0_done)) + 1e-3 * load_scale;
        let accepted =
            rod_newton(&p, lam, guess).filter(|(m0, _)| max_abs3(sub3(*m0, guess)) <= branch_tol);
        match accepted {
            Some((m0, y)) => {
                previous = Some((lam_done, m0_done));
                lam_done = lam;
                m0_done = m0;
                tip = Some(y);
                dlam = (2.0 * dlam).min(1.0);
            }
            None => {
                dlam *= 0.5;
                assert!(
                    dlam > 1e-6,
                    "rod_3d_tip_loads: continuation stalled at load fraction {lam_done}"
                );
            }
        }
    }
    let y = tip.unwrap_or([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    RodTip {
        position: [y[0] * l, y[1] * l, y[2] * l],
        rotation: quat_to_matrix(&y[3..7]),
        moment_root: scale3(m0_done, p.moment_unit),
    }
}

/// 3-D cantilever under a dead tip moment `m` [N·m] only (no force), as a
/// direct initial-value problem: the internal moment is then m(s) ≡ M, so
/// no shooting is needed. Axial stiffness is irrelevant (zero axial force).
///
/// Same frame conventions as [`rod_3d_tip_loads`]; `moment_root = m`.
/// Accuracy: position about 1e-13 L, rotation about 1e-13 times the total
/// rotation angle (checked against the closed-form helix).
pub fn rod_3d_pure_moment(l: f64, gj: f64, eiy: f64, eiz: f64, m: [f64; 3]) -> RodTip {
    let p = rod_scaled(l, f64::INFINITY, gj, eiy, eiz, [0.0; 3], m);
    let rhs = |_s: f64, y: &[f64; 7]| -> [f64; 7] {
        let (dr, dq) = rod_kinematics(&y[3..7], p.m, [0.0; 3], &p);
        [dr[0], dr[1], dr[2], dq[0], dq[1], dq[2], dq[3]]
    };
    let y0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let (y, _) = integrate_dop853(rhs, 0.0, 1.0, y0, ODE_TOL, [ODE_TOL; 7], |_, _| {})
        .unwrap_or_else(|e| panic!("rod_3d_pure_moment: integration failed: {e:?}"));
    RodTip {
        position: [y[0] * l, y[1] * l, y[2] * l],
        rotation: quat_to_matrix(&y[3..7]),
        moment_root: m,
    }
}

/// Exact closed-form solution of a rod with an isotropic section
/// (EIy = EIz = `ei`) under a dead tip moment `m` only: a helix.
///
/// With t = R e1 the tangent, t' = (m × t)/EI, so the tangent precesses
/// uniformly about m̂ at the rate |m|/EI; the frame is
/// R(s) = Rot(m̂, |m| s/EI) · Rot(e1, (m·e1) s (1/GJ − 1/EI)).
/// Includes the circle (m ⊥ e1) and pure torsion (m ∥ e1) as special
/// cases. Same conventions as [`rod_3d_tip_loads`]; accuracy a few ulps.
pub fn rod_3d_isotropic_pure_moment_exact(l: f64, gj: f64, ei: f64, m: [f64; 3]) -> RodTip {
    assert!(l > 0.0 && gj > 0.0 && ei > 0.0, "helix: bad input");
    let mn = norm3(m);
    let e1 = [1.0, 0.0, 0.0];
    if mn == 0.0 {
        return RodTip {
            position: [l, 0.0, 0.0],
            rotation: rotation_about(e1, 0.0),
            moment_root: m,
        };
    }
    let axis = scale3(m, 1.0 / mn);
    let omega = mn * l / ei; // total precession angle
    let a = dot3(e1, axis);
    let e_perp = sub3(e1, scale3(axis, a));
    let b_perp = cross3(axis, e_perp);
    // r(L) = a m̂ L + e⊥ sin(ω)/ω·L + (m̂ × e⊥)(1 − cos ω)/ω·L.
    let position = add3(
        add3(scale3(axis, a * l), scale3(e_perp, l * sinc(omega))),
        scale3(b_perp, l * versine_over_x(omega)),
    );
    let twist = m[0] * l * (1.0 / gj - 1.0 / ei);
    let rotation = mat3_mul(&rotation_about(axis, omega), &rotation_about(e1, twist));
    RodTip {
        position,
        rotation,
        moment_root: m,
    }
}

// ---------------------------------------------------------------------------
