//! The table of inputs of the firmware tests, one copy for the Rust images' tests
//! (`tests/tests/firmware_harness`) and the C interface's tests (`generated/capi/tests/`),
//! which include this file with `#[path]`: deterministic (a grid, the workspace corners,
//! SplitMix64 points, bad inputs; set-points are the host's `inverse` of the poses).
//! Needs nothing but `std` and `flexfit_generated`.

/// Half ranges of the reference design's workspace (x, y, z in m; a, b, c in rad).
pub const LIMITS: [f64; 6] = [2.5e-3, 2.5e-3, 5e-4, 45e-3, 45e-3, 10e-3];

/// SplitMix64 (Steele, Lea, Flood 2014): a fixed, platform-independent sequence.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1) (exact: 53 random bits times a power of two).
    pub fn symmetric(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }
}

/// Poses in the workspace of half ranges `limits` (x, y, z in m; a, b, c in rad):
/// neutral, the 12 single-axis extremes, the 64 corners and `random` pseudo-random points.
pub fn workspace_poses(limits: &[f64; 6], random: usize) -> Vec<[f64; 6]> {
    let mut out = vec![[0.0; 6]];
    for k in 0..6 {
        for s in [-1.0, 1.0] {
            let mut p = [0.0; 6];
            p[k] = s * limits[k];
            out.push(p);
        }
    }
    for corner in 0..64u32 {
        out.push(std::array::from_fn(|k| {
            if corner >> k & 1 == 1 {
                limits[k]
            } else {
                -limits[k]
            }
        }));
    }
    let mut rng = SplitMix64(0x000f_1e8f_17f1_4e00);
    for _ in 0..random {
        out.push(std::array::from_fn(|k| limits[k] * rng.symmetric()));
    }
    out
}

/// Inputs that must fail (or at least not panic) the same way on both sides.
pub fn bad_inputs() -> Vec<[f64; 6]> {
    let z = 0.0;
    vec![
        [f64::NAN, z, z, z, z, z],
        [z, z, z, z, z, f64::INFINITY],
        [z, z, f64::NEG_INFINITY, z, z, z],
        [1e300, z, z, z, z, z],
        [z, z, z, -1e300, z, z],
        [f64::MAX; 6],
        [1.0, z, z, z, z, z],
        [0.02, -0.02, 0.01, z, z, z],
        [z, z, z, 3.0, 3.0, 3.0],
        [z, z, z, 0.5, z, z],
        [5e-324; 6],
        [-0.0; 6],
    ]
}

/// The inputs: poses for the inverse, set-points for the forward kinematics.
pub struct Table {
    /// Poses (x, y, z in m; a, b, c in rad).
    pub poses: Vec<[f64; 6]>,
    /// Set-points, m.
    pub setpoints: Vec<[f64; 6]>,
    /// How many leading entries of each list are inside the workspace.
    pub workspace_poses: usize,
    /// As `workspace_poses`, for `setpoints`.
    pub workspace_setpoints: usize,
}

/// The table of a crate whose workspace has half ranges `limits`, with `random`
/// pseudo-random poses: the workspace poses and the bad inputs; set-points are the
/// crate's `inverse` of the workspace poses (on the host), the bad inputs and one more.
/// `label` names the crate when a workspace pose does not solve.
pub fn table_of<E: std::fmt::Debug>(
    limits: &[f64; 6],
    random: usize,
    inverse: &dyn Fn(&flexfit_generated::Pose) -> Result<[f64; 6], E>,
    label: &str,
) -> Table {
    let mut poses = workspace_poses(limits, random);
    let workspace_poses = poses.len();
    let mut setpoints: Vec<[f64; 6]> = poses
        .iter()
        .map(|p| {
            inverse(&flexfit_generated::Pose::from_array(*p))
                .unwrap_or_else(|e| panic!("{label}: workspace pose {p:?}: {e:?}"))
        })
        .collect();
    let workspace_setpoints = setpoints.len();
    poses.extend(bad_inputs());
    setpoints.extend(bad_inputs());
    setpoints.push([1e-3, -1e-3, 1e-3, -1e-3, 1e-3, -1e-3]);
    Table {
        poses,
        setpoints,
        workspace_poses,
        workspace_setpoints,
    }
}

/// The committed crate's table: the reference workspace, 48 pseudo-random poses.
pub fn table() -> Table {
    table_of(
        &LIMITS,
        48,
        &flexfit_generated::inverse,
        "flexfit-generated",
    )
}
