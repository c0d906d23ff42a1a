//! Rub classification of a run from one contact's normal force (or any
//! signal that is positive while in contact) over an analysis window.
//!
//! - no rub: never in contact in the window;
//! - full annular rub: in contact over (nearly) the whole window — the
//!   contact fraction is at least `full` (0.99 recommended: a continuous
//!   contact that opens for one sample at the window's edge still counts);
//! - partial rub: intermittent contact, reported with the contact fraction
//!   and the impacts (contact onsets) per revolution.
//!
//! The whirl direction comes separately from [`super::angular_momentum`].

/// Kind of rub.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RubForm {
    /// No contact in the window.
    None,
    /// Intermittent contact.
    Partial,
    /// Continuous contact.
    Full,
}

impl RubForm {
    /// `none`, `partial`, `full`.
    pub fn as_str(self) -> &'static str {
        match self {
            RubForm::None => "none",
            RubForm::Partial => "partial",
            RubForm::Full => "full",
        }
    }
}

/// Classification with its figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RubClass {
    /// Form.
    pub form: RubForm,
    /// Share of the samples in contact.
    pub contact_fraction: f64,
    /// Contact onsets per revolution (a contact closed at the window's start counts).
    pub impacts_per_rev: f64,
}

/// Classify `normal` (uniform samples over `revolutions` revolutions):
/// full when the contact fraction is ≥ `full`, none when no sample is in
/// contact, partial otherwise.
pub fn classify_rub(normal: &[f64], revolutions: f64, full: f64) -> RubClass {
    let n = normal.len();
    let touching = normal.iter().filter(|x| **x > 0.0).count();
    let onsets = (0..n)
        .filter(|&k| normal[k] > 0.0 && (k == 0 || normal[k - 1] <= 0.0))
        .count();
    let fraction = if n > 0 {
        touching as f64 / n as f64
    } else {
        0.0
    };
    let form = if touching == 0 {
        RubForm::None
    } else if fraction >= full {
        RubForm::Full
    } else {
        RubForm::Partial
    };
    RubClass {
        form,
        contact_fraction: fraction,
        impacts_per_rev: if revolutions > 0.0 {
            onsets as f64 / revolutions
        } else {
            f64::NAN
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn none_partial_full() {
        let none = vec![0.0; 100];
        assert_eq!(classify_rub(&none, 10.0, 0.99).form, RubForm::None);
        let full = vec![3.8; 100];
        let c = classify_rub(&full, 10.0, 0.99);
        assert_eq!(
            (c.form, c.contact_fraction, c.impacts_per_rev),
            (RubForm::Full, 1.0, 0.1)
        );
        // one impact per revolution lasting 3 of 10 samples
        let partial: Vec<f64> = (0..100)
            .map(|k| if k % 10 < 3 { 5.0 } else { 0.0 })
            .collect();
        let c = classify_rub(&partial, 10.0, 0.99);
        assert_eq!(c.form, RubForm::Partial);
        assert!(
            (c.contact_fraction - 0.3).abs() < 1e-15 && (c.impacts_per_rev - 1.0).abs() < 1e-15
        );
    }
}
