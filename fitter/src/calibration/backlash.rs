//! Lost motion (backlash) of the actuators: friction and compliance between an
//! actuator's encoder and its output leave the output behind the encoder by b_i, on the
//! side it came from. The output sits at r − b_i after the actuator last moved toward
//! +r and at r + b_i after it last moved toward −r; which one follows from the order of
//! the moves, i.e. of the measurement rows.

/// The approach direction of an actuator: +1 (last moved toward +r), −1 (toward −r) or
/// 0 (not moved yet: the output is taken at r, the middle of its play).
pub type Direction = i8;

/// The approach directions of the six arms at each row: at row k the direction of arm i
/// is sign(r_k − r_{k−1}) with r = 0 before the first row, unchanged when equal (0 until
/// the arm first moves). `setpoints` (m) are in the order of the moves.
pub fn approach_directions<'a>(
    setpoints: impl IntoIterator<Item = &'a [f64; 6]>,
) -> Vec<[Direction; 6]> {
    let mut last = [0.0; 6];
    let mut dir: [Direction; 6] = [0; 6];
    setpoints
        .into_iter()
        .map(|q| {
            for i in 0..6 {
                if q[i] > last[i] {
                    dir[i] = 1;
                } else if q[i] < last[i] {
                    dir[i] = -1;
                }
                last[i] = q[i];
            }
            dir
        })
        .collect()
}

/// Where the actuators' outputs are (m) for the encoder readings `q` (m) approached from
/// `dir` with lost motion `b` (m): q_i − b_i · dir_i.
pub fn output_positions(q: &[f64; 6], dir: &[Direction; 6], b: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| q[i] - b[i] * f64::from(dir[i]))
}

/// The arms (0-based) that `dirs` approach from one side only (or never move): their
/// lost motion cannot be told from an offset of their set-point (Δz_i).
pub fn one_sided_arms(dirs: &[[Direction; 6]]) -> Vec<usize> {
    (0..6)
        .filter(|&i| {
            let up = dirs.iter().any(|d| d[i] > 0);
            let down = dirs.iter().any(|d| d[i] < 0);
            !(up && down)
        })
        .collect()
}

/// The six directions as text, arm 1 first: `+`, `−` written `-`, `0`.
pub fn pattern_text(dir: &[Direction; 6]) -> String {
    dir.iter()
        .map(|d| match d.signum() {
            1 => '+',
            -1 => '-',
            _ => '0',
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_follow_the_order_of_the_moves() {
        let q = [
            [1.0, -1.0, 0.0, 0.0, 2.0, 0.0],
            [1.0, -2.0, 1.0, 0.0, 1.0, 0.0],
            [0.5, -2.0, 1.0, 0.0, 3.0, 0.0],
        ];
        let d = approach_directions(&q);
        assert_eq!(d[0], [1, -1, 0, 0, 1, 0]);
        assert_eq!(d[1], [1, -1, 1, 0, -1, 0]);
        assert_eq!(d[2], [-1, -1, 1, 0, 1, 0]);
        assert_eq!(one_sided_arms(&d), vec![1, 2, 3, 5]);
        assert_eq!(pattern_text(&d[2]), "--+0+0");
        let b = [1e-5, 2e-5, 3e-5, 4e-5, 5e-5, 6e-5];
        let out = output_positions(&q[2], &d[2], &b);
        assert_eq!(out[0], 0.5 + 1e-5);
        assert_eq!(out[3], 0.0);
        assert_eq!(out[4], 3.0 - 5e-5);
    }
}
