//! (sin, cos) of spin angles, memoised per thread.
//!
//! At every stage of an explicit step the unbalance loads and the elements
//! that turn with the rotor (blade tips, absorber rod) need the sine and
//! cosine of the same spin angle, and RK4's and DOPRI5's stages repeat
//! angles (RK4's two midpoint stages; the step end is the next step's
//! start and the angle its commit and recording see). [`sin_cos`] keeps the
//! last few angles it was asked for, keyed on their bits: a repeated angle
//! costs a few comparisons instead of a `sin_cos` (a fifth of a loose
//! pedestal run before), and the result is bit for bit `x.sin_cos()`, so
//! callers stay pure functions of their arguments. The memo is per thread
//! (sweep workers do not share it) and holds plain numbers.

use std::cell::Cell;

/// Angles remembered.
const SLOTS: usize = 4;

type Slots = [(u64, f64, f64); SLOTS];

thread_local! {
    /// Most recently used first: (bits of x, sin x, cos x); starts at x = 0.
    static MEMO: Cell<Slots> = const { Cell::new([(0, 0.0, 1.0); SLOTS]) };
}

/// `x.sin_cos()`, from the memo when x was one of the last angles asked for.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let bits = x.to_bits();
    MEMO.with(|m| {
        let mut slots = m.get();
        let (hit, entry) = match slots.iter().position(|e| e.0 == bits) {
            Some(k) => (k, slots[k]),
            None => {
                let (s, c) = x.sin_cos();
                (SLOTS - 1, (bits, s, c))
            }
        };
        // move to the front (the least recently used falls out on a miss)
        slots.copy_within(0..hit, 1);
        slots[0] = entry;
        m.set(slots);
        (entry.1, entry.2)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memoised_values_are_bitwise_those_of_sin_cos() {
        // a repeating pattern of more angles than slots, and zero (the
        // initial slots' key) and negative zero
        let angles = [0.0, -0.0, 1.0, 1e3 + 0.25, 0.5, -2.0, 7.0, 1.0, 0.5, 0.0];
        for _ in 0..3 {
            for &x in &angles {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                assert_eq!(
                    (s.to_bits(), c.to_bits()),
                    (s0.to_bits(), c0.to_bits()),
                    "{x}"
                );
            }
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
