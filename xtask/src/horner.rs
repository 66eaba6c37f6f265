//! The set-point map's polynomial as straight-line Rust: the nested Horner
//! schemes of `flexfit_kinematics::SetPointMap` written out statement by
//! statement for the map's weights and degree, so that the firmware runs no
//! loop, no index and no branch for them. The statements are the kinematics'
//! own operations in its order (one multiply-then-add per coefficient), with the multiplications
//! and additions of structural zeros left out (which changes at most the sign
//! of a zero); a test checks the two agree.
//!
//! The code is generic over its lane type and reads coefficient `j` as `c(j)`:
//! the generated crate runs it once per lane pair (a two-wide vector) or once
//! per arm (a scalar), so that its Horner accumulators, one per nesting level,
//! stay in registers. Six arms at once need three registers per level and
//! spilled: a fifth of the instructions were stack traffic.

use std::fmt::Write;

/// A value of the generated code: a local's name or a coefficient `c[j]`.
type Name = String;

struct Emitter<'a> {
    weights: &'a [u8; 6],
    next: usize,
    fresh: usize,
    out: String,
}

impl Emitter<'_> {
    fn name(&mut self, what: &str) -> Name {
        self.fresh += 1;
        format!("{what}{}", self.fresh)
    }

    fn leaf(&mut self) -> Name {
        let j = self.next;
        self.next += 1;
        format!("c({j})")
    }

    fn top(&self, k: usize, b: u8) -> u8 {
        b.checked_div(self.weights[k]).unwrap_or(0)
    }

    /// The value of level `k` with budget `b`.
    fn value(&mut self, k: usize, b: u8) -> Name {
        if k == 6 {
            return self.leaf();
        }
        let n = self.top(k, b);
        let first = self.value(k + 1, b - n * self.weights[k]);
        if n == 0 {
            return first;
        }
        let acc = self.name("v");
        let _ = writeln!(self.out, "let mut {acc} = {first};");
        for p in (0..n).rev() {
            let child = self.value(k + 1, b - p * self.weights[k]);
            let _ = writeln!(self.out, "{acc} = {acc} * u[{k}] + {child};");
        }
        acc
    }

    /// The value and derivatives (`None`: a structural zero) of level `k`.
    fn dual(&mut self, k: usize, b: u8) -> (Name, [Option<Name>; 6]) {
        if k == 6 {
            return (self.leaf(), Default::default());
        }
        let n = self.top(k, b);
        let (first, mut d) = self.dual(k + 1, b - n * self.weights[k]);
        if n == 0 {
            return (first, d);
        }
        let v = self.name("v");
        let _ = writeln!(self.out, "let mut {v} = {first};");
        // the derivatives are locals of their own, so that they can be updated
        for dj in d.iter_mut().skip(k + 1) {
            if let Some(x) = dj.take() {
                let name = self.name("d");
                let _ = writeln!(self.out, "let mut {name} = {x};");
                *dj = Some(name);
            }
        }
        for p in (0..n).rev() {
            let (child, cd) = self.dual(k + 1, b - p * self.weights[k]);
            // d/du_k (v u_k + child) = d_k u_k + v, before v changes
            match &d[k] {
                None => {
                    let name = self.name("d");
                    let _ = writeln!(self.out, "let mut {name} = {v};");
                    d[k] = Some(name);
                }
                Some(dk) => {
                    let _ = writeln!(self.out, "{dk} = {dk} * u[{k}] + {v};");
                }
            }
            for j in (k + 1)..6 {
                match (&d[j], &cd[j]) {
                    (None, None) => {}
                    (Some(a), None) => {
                        let _ = writeln!(self.out, "{a} = {a} * u[{k}];");
                    }
                    (None, Some(c)) => {
                        let name = self.name("d");
                        let _ = writeln!(self.out, "let mut {name} = {c};");
                        d[j] = Some(name);
                    }
                    (Some(a), Some(c)) => {
                        let _ = writeln!(self.out, "{a} = {a} * u[{k}] + {c};");
                    }
                }
            }
            let _ = writeln!(self.out, "{v} = {v} * u[{k}] + {child};");
        }
        (v, d)
    }
}

/// The statements of the value (ending in the result's expression) for the
/// map of `weights` and `degree`, and how many coefficients they read.
pub fn value_body(weights: &[u8; 6], degree: u8) -> (String, usize) {
    let mut e = Emitter {
        weights,
        next: 0,
        fresh: 0,
        out: String::new(),
    };
    let v = e.value(0, degree);
    let _ = writeln!(e.out, "{v}");
    (e.out, e.next)
}

/// The statements of the value with its gradient, ending in the tuple (value,
/// derivatives). Like the value, run for a lane pair or an arm at a time: the six
/// arms' derivative accumulators of every nesting level at once overflow a
/// Cortex-M's 16 double registers many times over (the six-wide version took 2.4×
/// the value's instructions on x86-64 but ~10× on the Cortex-M7).
pub fn dual_body(weights: &[u8; 6], degree: u8) -> (String, usize) {
    let mut e = Emitter {
        weights,
        next: 0,
        fresh: 0,
        out: String::new(),
    };
    let (v, d) = e.dual(0, degree);
    let d: Vec<String> = d
        .iter()
        .map(|x| x.clone().unwrap_or_else(|| "zero".to_string()))
        .collect();
    let _ = writeln!(e.out, "({v}, [{}])", d.join(", "));
    (e.out, e.next)
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexfit_kinematics::set_point_map_terms;

    #[test]
    fn every_coefficient_is_read_once() {
        for (w, d) in [([1; 6], 4), ([1, 1, 2, 1, 1, 2], 6)] {
            assert_eq!(value_body(&w, d).1, set_point_map_terms(w, d));
            assert_eq!(dual_body(&w, d).1, set_point_map_terms(w, d));
        }
    }
}
