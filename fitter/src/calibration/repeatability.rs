//! Repeatability: the spread of the measured pose where the same pose was commanded
//! more than once (the paper's return-to-origin test), grouped by the arms' approach
//! directions. A model that predicts one pose per command cannot do better than this
//! spread; lost motion in the actuators shows as a spread between approach patterns
//! much larger than the spread within one.

use super::backlash::{Direction, pattern_text};
use super::setup::SetupKind;
use serde::Serialize;

/// The rows of one approach-direction pattern at a repeated command.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatternGroup {
    /// The six arms' directions, arm 1 first (`+`, `-`, `0`: not moved yet).
    pub pattern: String,
    /// The rows (1-based, in measurement order).
    pub rows: Vec<usize>,
    /// Largest minus smallest measured coordinate over these rows, in
    /// [`SetupKind::coordinates`] order (m, rad; zero for a single row).
    pub spread: Vec<f64>,
}

/// A commanded pose that occurs more than once.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RepeatedPose {
    /// The commanded pose [x, y, z, a, b, c] (m, rad).
    pub commanded: [f64; 6],
    /// The rows (1-based).
    pub rows: Vec<usize>,
    /// Largest minus smallest measured coordinate over all its rows
    /// ([`SetupKind::coordinates`] order, m, rad).
    pub spread: Vec<f64>,
    /// The rows by approach pattern.
    pub groups: Vec<PatternGroup>,
}

/// The repeatability of a measurement file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Repeatability {
    /// Largest spread of x or y over the repeated poses, m.
    pub max_xy: f64,
    /// Largest spread of a or b, rad.
    pub max_ab: f64,
    /// Largest spread of x or y within one approach pattern, m.
    pub within_pattern_max_xy: f64,
    /// Largest spread of a or b within one approach pattern, rad.
    pub within_pattern_max_ab: f64,
    /// The repeated poses.
    pub poses: Vec<RepeatedPose>,
}

fn spread(rows: &[usize], values: &[[f64; 6]], n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let (lo, hi) = rows
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &r| {
                    (l.min(values[r][k]), h.max(values[r][k]))
                });
            hi - lo
        })
        .collect()
}

/// The spread of `values` (per row, [`SetupKind::coordinates`] order: the measured
/// coordinates, or a residual) at equal `commanded` poses (compared exactly, as read),
/// grouped by the rows' approach `directions`; `None` when no pose is commanded twice.
pub fn repeatability(
    commanded: &[[f64; 6]],
    values: &[[f64; 6]],
    directions: &[[Direction; 6]],
    kind: SetupKind,
) -> Option<Repeatability> {
    let n = kind.rows();
    let mut poses: Vec<RepeatedPose> = Vec::new();
    let mut seen: Vec<([f64; 6], Vec<usize>)> = Vec::new();
    for (i, c) in commanded.iter().enumerate() {
        match seen.iter_mut().find(|(p, _)| p == c) {
            Some((_, rows)) => rows.push(i),
            None => seen.push((*c, vec![i])),
        }
    }
    for (c, rows) in seen.into_iter().filter(|(_, r)| r.len() > 1) {
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for &r in &rows {
            let p = pattern_text(&directions[r]);
            match groups.iter_mut().find(|(q, _)| *q == p) {
                Some((_, g)) => g.push(r),
                None => groups.push((p, vec![r])),
            }
        }
        poses.push(RepeatedPose {
            commanded: c,
            spread: spread(&rows, values, n),
            rows: rows.iter().map(|r| r + 1).collect(),
            groups: groups
                .into_iter()
                .map(|(pattern, g)| PatternGroup {
                    pattern,
                    spread: spread(&g, values, n),
                    rows: g.iter().map(|r| r + 1).collect(),
                })
                .collect(),
        });
    }
    if poses.is_empty() {
        return None;
    }
    let xy = |s: &[f64]| s[0].max(s[1]);
    let ab = |s: &[f64]| s[2].max(s[3]);
    let max = |f: &dyn Fn(&[f64]) -> f64, within: bool| {
        poses
            .iter()
            .flat_map(|p| {
                if within {
                    p.groups.iter().map(|g| f(&g.spread)).collect::<Vec<_>>()
                } else {
                    vec![f(&p.spread)]
                }
            })
            .fold(0.0, f64::max)
    };
    Some(Repeatability {
        max_xy: max(&xy, false),
        max_ab: max(&ab, false),
        within_pattern_max_xy: max(&xy, true),
        within_pattern_max_ab: max(&ab, true),
        poses,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_at_equal_commands_by_pattern() {
        let o = [0.0; 6];
        let p = [1e-3, 0.0, 0.0, 0.0, 0.0, 0.0];
        let commanded = [o, p, o, p, o];
        let values = [
            [1e-6, 2e-6, 10e-6, 0.0, 0.0, 0.0],
            [5.0, 5.0, 5.0, 5.0, 0.0, 0.0],
            [4e-6, 0.0, 30e-6, 1e-6, 0.0, 0.0],
            [5.0, 5.0, 5.0, 5.0, 0.0, 0.0],
            [2e-6, 1e-6, 12e-6, 0.0, 0.0, 0.0],
        ];
        let up = [1, 1, 1, 1, 1, 1];
        let down = [-1, 1, 1, 1, 1, 1];
        let dirs = [up, up, down, up, up];
        let r = repeatability(&commanded, &values, &dirs, SetupKind::TwoPsd).unwrap();
        assert_eq!(r.poses.len(), 2);
        assert_eq!(r.poses[0].rows, vec![1, 3, 5]);
        assert!((r.poses[0].spread[0] - 3e-6).abs() < 1e-18);
        assert!((r.poses[0].spread[2] - 20e-6).abs() < 1e-18);
        assert_eq!(r.poses[0].groups.len(), 2);
        assert_eq!(r.poses[0].groups[0].pattern, "++++++");
        assert_eq!(r.poses[0].groups[0].rows, vec![1, 5]);
        assert_eq!(r.poses[0].groups[1].pattern, "-+++++");
        assert!((r.max_xy - 3e-6).abs() < 1e-18);
        assert!((r.max_ab - 20e-6).abs() < 1e-18);
        assert!((r.within_pattern_max_xy - 1e-6).abs() < 1e-18);
        assert!((r.within_pattern_max_ab - 2e-6).abs() < 1e-18);
        assert!(repeatability(&[o, p], &values[..2], &dirs[..2], SetupKind::TwoPsd).is_none());
    }
}
