//! The paper 001 two-disk rotor (examples/two_disk_rotor.toml), issue 2 acceptance.

use crate::common::{example, rel};
use whirl::model::Model;
use whirl::solve::campbell::{campbell, linspace};
use whirl::solve::modal::Whirl;

fn load(name: &str) -> whirl::system::System {
    let m = Model::from_file(&example(name)).unwrap();
    whirl::build_system(&m).unwrap()
}

#[test]
fn rayleigh_from_modal_ratios_matches_issue_values() {
    let sys = load("two_disk_rotor.toml");
    let (a, b) = sys.rayleigh.expect("resolved");
    eprintln!("alpha {a} beta {b}");
    assert!(rel(a, 11.17) < 0.01, "alpha {a}");
    assert!(rel(b, 9.40e-5) < 0.01, "beta {b}");
}

#[test]
fn critical_speeds_and_frequencies_at_rest() {
    let sys = load("two_disk_rotor.toml");
    let rest = whirl::solve::modal::modes(&sys, 0.0, 4).unwrap();
    for m in &rest.modes {
        eprintln!("rest {:.3} Hz zeta {:.4} {:?}", m.natural_frequency_hz, m.damping_ratio, m.whirl);
    }
    let c = campbell(&sys, &linspace(0.0, 8000.0, 81), 6, 1.0).unwrap();
    for cs in &c.critical_speeds {
        eprintln!("critical {:.1} rpm {:?}", cs.speed_rpm, cs.whirl);
    }
    let fwd: Vec<f64> = c.critical_speeds.iter().filter(|s| s.whirl == Whirl::Forward).map(|s| s.speed_rpm).collect();
    let bwd: Vec<f64> = c.critical_speeds.iter().filter(|s| s.whirl == Whirl::Backward).map(|s| s.speed_rpm).collect();
    assert!(rel(fwd[0], 1680.0) < 0.01, "{fwd:?}");
    assert!(rel(fwd[1], 6450.0) < 0.01, "{fwd:?}");
    assert!(rel(bwd[0], 1665.0) < 0.01, "{bwd:?}");
    assert!(rel(bwd[1], 6316.0) < 0.01, "{bwd:?}");
    // natural frequencies at rest ≈ 27.87 and 106.35 Hz (issue 2)
    assert!(rel(rest.modes[0].natural_frequency_hz, 27.87) < 0.01);
    assert!(rel(rest.modes[2].natural_frequency_hz, 106.35) < 0.01);
}
