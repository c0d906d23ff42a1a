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

/// The remembered angles, (bits of x, sin x, cos x), replaced in turn
/// (`next` is the oldest); they start at x = 0.
struct Memo {
    slots: [Cell<(u64, f64, f64)>; SLOTS],
    next: Cell<usize>,
}

thread_local! {
    static MEMO: Memo = const {
        Memo {
            slots: [const { Cell::new((0, 0.0, 1.0)) }; SLOTS],
            next: Cell::new(0),
        }
    };
}

/// `x.sin_cos()`, from the memo when x was one of the last angles asked for.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let bits = x.to_bits();
    MEMO.with(|m| {
        // every slot compared and the match selected without a branch per
        // slot: which slot holds an angle changes from call to call, and a
        // chain of branches mispredicted there (the load after it was a
        // fifth of the contact element's time in a DOPRI5 rub run). In
        // place: moving the table to keep it in recency order cost more
        // (wide reloads of entries just stored). A key held twice (the
        // initial zeros) holds the same values.
        let mut hit = SLOTS;
        for (k, slot) in m.slots.iter().enumerate() {
            hit = if slot.get().0 == bits { k } else { hit };
        }
        if let Some(slot) = m.slots.get(hit) {
            let (_, s, c) = slot.get();
            return (s, c);
        }
        let (s, c) = x.sin_cos();
        let k = m.next.get();
        m.slots[k].set((bits, s, c));
        m.next.set((k + 1) % SLOTS);
        (s, c)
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
