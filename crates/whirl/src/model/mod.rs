//! Plain data types of a whirl model file (TOML, SI units), as parsed by serde.
//!
//! Nothing here knows about matrices or solvers. [`Model::from_toml_str`] and
//! [`Model::from_file`] parse *and validate*; a model that comes back `Ok` has
//! consistent references (materials, rotors, nodes, bodies) and physically
//! admissible numbers. Every field is documented in `docs/model-file.md`.
//!
//! Node numbering: the nodes of a rotor are numbered 1, 2, … from its first
//! section's left end (axial coordinate `rotor.start`, default 0) along +x; a
//! section with `n_elements = n` adds n nodes. A rotor of E elements has E + 1
//! nodes.

mod ball_bearing;
mod contact;
pub mod drive;
mod include;
pub mod limits;
mod locate;
mod lumped;
mod parse;
pub mod path;
mod run;
mod validate;

pub use ball_bearing::{BallBearingSpec, Raceways, BALL_BEARING_OUTPUTS};
pub use contact::{
    ContactSpec, DampingMode, FrictionModel, GapZone, GeometryKind, LawKind, Stop, CONTACT_OUTPUTS,
};
pub use lumped::{AbsorberSpec, Looseness, MatrixBlock, RadialSpring, ScalarDof, ShaftData};
pub use run::{
    Direction, Excitation, ExcitationKind, Initial, Method, ProbeSpec, Quantity, Ramp, Solver,
    Speed, SpeedTable, StartState,
};

use serde::{Deserialize, Serialize};

pub use parse::parse_error_to_input_error;
pub(crate) use validate::end_a as validate_end_a;

/// A complete model.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// Model files this one starts from (paths relative to this file); each
    /// top-level table this file defines replaces theirs. See docs/model-file.md.
    #[serde(default)]
    pub include: Vec<String>,
    /// Free-form description.
    #[serde(default)]
    pub meta: Meta,
    /// Materials, referenced by name.
    #[serde(default, rename = "material")]
    pub materials: Vec<Material>,
    /// Rotors (and non-rotating beams such as a casing, with `speed_ratio = 0`).
    #[serde(default, rename = "rotor")]
    pub rotors: Vec<Rotor>,
    /// Rigid disks at rotor nodes.
    #[serde(default, rename = "disk")]
    pub disks: Vec<Disk>,
    /// Linear bearings: a connection from a rotor node to ground, a body or another node.
    #[serde(default, rename = "bearing")]
    pub bearings: Vec<Connection>,
    /// Lumped bodies not on a rotor (stator ring, housing, pedestal).
    #[serde(default, rename = "body")]
    pub bodies: Vec<Body>,
    /// Pin stators: axial bars on a support spring (paper 001 appendix A.2).
    #[serde(default, rename = "pin")]
    pub pins: Vec<Pin>,
    /// Springs/dampers between any two points (rotor nodes or bodies) or to ground.
    #[serde(default, rename = "link")]
    pub links: Vec<Connection>,
    /// Named scalar DOFs (lumped and assumed-mode models).
    #[serde(default, rename = "dof")]
    pub scalar_dofs: Vec<ScalarDof>,
    /// Matrix blocks at named DOFs.
    #[serde(default, rename = "matrix")]
    pub matrices: Vec<MatrixBlock>,
    /// Rolling-element bearings with radial clearance (paper 003).
    #[serde(default, rename = "ball_bearing")]
    pub ball_bearings: Vec<BallBearingSpec>,
    /// Isotropic radial springs with an optional cubic term.
    #[serde(default, rename = "radial_spring")]
    pub radial_springs: Vec<RadialSpring>,
    /// Loose supports (piecewise-linear stiffness and damping).
    #[serde(default, rename = "looseness")]
    pub looseness: Vec<Looseness>,
    /// Nonlinear vibration absorbers on spinning disc bodies.
    #[serde(default, rename = "absorber")]
    pub absorbers: Vec<AbsorberSpec>,
    /// Unbalances (mass × eccentricity at a node).
    #[serde(default, rename = "unbalance")]
    pub unbalances: Vec<Unbalance>,
    /// Global damping.
    #[serde(default)]
    pub damping: Option<Damping>,
    /// Gravity (lateral components).
    #[serde(default)]
    pub gravity: Option<Gravity>,
    /// Imposed speed of transient runs.
    #[serde(default)]
    pub speed: Option<Speed>,
    /// Non-ideal drive: the spin is a state driven by a motor (instead of `[speed]`).
    #[serde(default)]
    pub drive: Option<drive::Drive>,
    /// Integrator and settings of transient runs.
    #[serde(default)]
    pub solver: Option<Solver>,
    /// External forces of transient runs (impulse, harmonic, constant).
    #[serde(default, rename = "excitation")]
    pub excitations: Vec<Excitation>,
    /// Recorded channels of transient runs.
    #[serde(default, rename = "probe")]
    pub probes: Vec<ProbeSpec>,
    /// Initial displacements/velocities of transient runs.
    #[serde(default, rename = "initial")]
    pub initial: Vec<Initial>,
    /// Rotor–stator contacts of transient runs.
    #[serde(default, rename = "contact")]
    pub contacts: Vec<ContactSpec>,
}

/// Descriptive metadata.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// Short name of the model.
    #[serde(default)]
    pub name: String,
    /// Longer description (source paper, what is reproduced).
    #[serde(default)]
    pub description: String,
}

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name used by rotors, sections and disks.
    pub name: String,
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio ν (give this or `shear_modulus`).
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Shear modulus G, Pa (give this or `poisson_ratio`).
    #[serde(default)]
    pub shear_modulus: Option<f64>,
}

impl Material {
    /// Shear modulus G (Pa), from G directly or from E and ν.
    pub fn shear_modulus(&self) -> f64 {
        match (self.shear_modulus, self.poisson_ratio) {
            (Some(g), _) => g,
            (None, Some(nu)) => self.youngs_modulus / (2.0 * (1.0 + nu)),
            (None, None) => f64::NAN,
        }
    }
    /// Poisson ratio ν, given or derived as E/(2G) − 1.
    pub fn poisson_ratio(&self) -> f64 {
        match (self.poisson_ratio, self.shear_modulus) {
            (Some(nu), _) => nu,
            (None, Some(g)) => self.youngs_modulus / (2.0 * g) - 1.0,
            (None, None) => f64::NAN,
        }
    }
}

/// A rotor: consecutive shaft sections of Timoshenko beam elements.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Rotor {
    /// Name, used by disks, bearings, links (default `rotor`, `rotor2`, … by position).
    #[serde(default)]
    pub name: Option<String>,
    /// Default material of the sections.
    #[serde(default)]
    pub material: Option<String>,
    /// Spin speed of this rotor relative to the analysis speed Ω (1 = the
    /// reference rotor, 0 = non-rotating structure such as a casing, negative =
    /// counter-rotating).
    #[serde(default = "one")]
    pub speed_ratio: f64,
    /// Axial coordinate of node 1, m.
    #[serde(default)]
    pub start: f64,
    /// Include shear deformation (Timoshenko, Cowper coefficient). `false` gives
    /// Euler–Bernoulli elements (rotary inertia kept).
    #[serde(default = "yes")]
    pub shear_deformation: bool,
    /// The sections, from node 1 along +x.
    #[serde(default, rename = "section")]
    pub sections: Vec<Section>,
}

/// One uniform shaft section, optionally subdivided into equal elements.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Length of the section, m.
    pub length: f64,
    /// Outer diameter, m.
    pub outer_diameter: f64,
    /// Inner diameter (bore), m; 0 for a solid shaft.
    #[serde(default)]
    pub inner_diameter: f64,
    /// Number of equal elements the section is divided into (default 1).
    #[serde(default = "one_usize")]
    pub n_elements: usize,
    /// Material (defaults to the rotor's).
    #[serde(default)]
    pub material: Option<String>,
    /// Element-level proportional damping C_e = α M_e + β K_e.
    #[serde(default)]
    pub rayleigh: Option<Rayleigh>,
    /// Axial force in the section, N (tension > 0, compression < 0): adds
    /// the geometric stiffness (a vertical rotor hanging from its top
    /// carries the weight below each section; default 0).
    #[serde(default)]
    pub axial_force: f64,
}

/// A rigid disk at a rotor node, by inertia values or by geometry.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Disk {
    /// Name for outputs.
    #[serde(default)]
    pub name: Option<String>,
    /// Rotor name (optional when the model has one rotor).
    #[serde(default)]
    pub rotor: Option<String>,
    /// Node number (1-based).
    pub node: usize,
    /// Mass, kg.
    #[serde(default)]
    pub mass: Option<f64>,
    /// Diametral (transverse) moment of inertia about the disk's centre, kg·m².
    #[serde(default)]
    pub diametral_inertia: Option<f64>,
    /// Polar moment of inertia, kg·m².
    #[serde(default)]
    pub polar_inertia: Option<f64>,
    /// Axial width for the geometric form, m.
    #[serde(default)]
    pub width: Option<f64>,
    /// Outer diameter for the geometric form, m.
    #[serde(default)]
    pub outer_diameter: Option<f64>,
    /// Bore diameter for the geometric form, m (default 0).
    #[serde(default)]
    pub bore_diameter: Option<f64>,
    /// Material for the geometric form.
    #[serde(default)]
    pub material: Option<String>,
}

/// One end of a connection: a rotor node, a body, or a pair of named DOFs
/// (`y`, `z`: DOF labels; a direction left out is fixed to ground).
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// Rotor name (optional when the model has one rotor).
    #[serde(default)]
    pub rotor: Option<String>,
    /// Rotor node number (1-based).
    #[serde(default)]
    pub node: Option<usize>,
    /// Body name (instead of `node`).
    #[serde(default)]
    pub body: Option<String>,
    /// Label of the DOF that moves this point along y (instead of
    /// `node`/`body`; ground when only `z` is given).
    #[serde(default)]
    pub y: Option<String>,
    /// Label of the DOF that moves this point along z.
    #[serde(default)]
    pub z: Option<String>,
}

/// A linear spring–damper between two points (or a point and ground), with a
/// full 2×2 lateral stiffness and damping, constant or tabulated over speed.
///
/// Forces on end `a`: f = −K (u_a − u_b) − C (u̇_a − u̇_b), with u = (y, z).
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Connection {
    /// Name for outputs (reactions).
    #[serde(default)]
    pub name: Option<String>,
    /// Shorthand for `a.node` (bearings are usually given this way).
    #[serde(default)]
    pub node: Option<usize>,
    /// Shorthand for `a.rotor`.
    #[serde(default)]
    pub rotor: Option<String>,
    /// First end (alternative to `node`/`rotor`).
    #[serde(default)]
    pub a: Option<Point>,
    /// Second end; ground when absent.
    #[serde(default)]
    pub b: Option<Point>,
    /// Stiffness coefficients, N/m.
    #[serde(default)]
    pub kyy: Option<f64>,
    /// Cross stiffness y-force per z-displacement, N/m.
    #[serde(default)]
    pub kyz: Option<f64>,
    /// Cross stiffness z-force per y-displacement, N/m.
    #[serde(default)]
    pub kzy: Option<f64>,
    /// Stiffness, N/m.
    #[serde(default)]
    pub kzz: Option<f64>,
    /// Damping, N·s/m.
    #[serde(default)]
    pub cyy: Option<f64>,
    /// Cross damping, N·s/m.
    #[serde(default)]
    pub cyz: Option<f64>,
    /// Cross damping, N·s/m.
    #[serde(default)]
    pub czy: Option<f64>,
    /// Damping, N·s/m.
    #[serde(default)]
    pub czz: Option<f64>,
    /// Coefficients tabulated over speed (instead of the constants above).
    #[serde(default)]
    pub table: Option<CoefficientTable>,
}

/// Speed-dependent coefficients, linearly interpolated in speed and held
/// constant outside the tabulated range. Each coefficient list, when given,
/// has one value per speed; a missing coefficient is zero.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CoefficientTable {
    /// Rotor speeds, rpm, strictly increasing.
    pub speed_rpm: Vec<f64>,
    /// N/m per speed.
    #[serde(default)]
    pub kyy: Vec<f64>,
    /// N/m per speed.
    #[serde(default)]
    pub kyz: Vec<f64>,
    /// N/m per speed.
    #[serde(default)]
    pub kzy: Vec<f64>,
    /// N/m per speed.
    #[serde(default)]
    pub kzz: Vec<f64>,
    /// N·s/m per speed.
    #[serde(default)]
    pub cyy: Vec<f64>,
    /// N·s/m per speed.
    #[serde(default)]
    pub cyz: Vec<f64>,
    /// N·s/m per speed.
    #[serde(default)]
    pub czy: Vec<f64>,
    /// N·s/m per speed.
    #[serde(default)]
    pub czz: Vec<f64>,
}

/// A lumped body with lateral translations y, z, optionally supported on
/// springs/dampers to ground.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Name referenced by connections.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Support stiffness to ground in y, N/m.
    #[serde(default)]
    pub ky: f64,
    /// Support stiffness to ground in z, N/m.
    #[serde(default)]
    pub kz: f64,
    /// Support damping to ground in y, N·s/m.
    #[serde(default)]
    pub cy: f64,
    /// Support damping to ground in z, N·s/m.
    #[serde(default)]
    pub cz: f64,
}

/// A pin stator (paper 001 appendix A.2): a bar along its own axis — the
/// direction `angle_deg` from the rotor centre — with only its axial DOFs
/// (tip, which the rotor touches, and root), consistent mass
/// ρAl[1/3 1/6; 1/6 1/3], stiffness EA/l[1 −1; −1 1], the root on a support
/// spring/damper to ground.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Pin {
    /// Name referenced by `[[contact]] stator`.
    pub name: String,
    /// Direction of the pin's axis from the rotor centre, degrees from +y towards +z.
    pub angle_deg: f64,
    /// Material (density, Young's modulus).
    pub material: String,
    /// Bar length l, m.
    pub length: f64,
    /// Cross-section area A, m².
    pub area: f64,
    /// Support stiffness at the root, N/m.
    pub support_stiffness: f64,
    /// Support damping at the root, N·s/m (default 0).
    #[serde(default)]
    pub support_damping: f64,
}

impl Pin {
    /// Unit vector of the pin's axis (y, z).
    pub fn axis(&self) -> [f64; 2] {
        let a = self.angle_deg.to_radians();
        [a.cos(), a.sin()]
    }
}

/// A mass unbalance at a rotor node, or on a body that spins with the
/// reference rotor (a lumped disc).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Unbalance {
    /// Rotor name (optional when the model has one rotor).
    #[serde(default)]
    pub rotor: Option<String>,
    /// Node number (1-based), or…
    #[serde(default)]
    pub node: Option<usize>,
    /// …a body (a lumped disc spinning at the reference speed).
    #[serde(default)]
    pub body: Option<String>,
    /// Unbalance m·e, kg·m.
    pub magnitude: f64,
    /// Angular position of the unbalance at spin angle 0, degrees, measured from +y towards +z.
    #[serde(default)]
    pub phase_deg: f64,
    /// Transient runs: time of a sudden change of this unbalance, s (or `change_rev`).
    #[serde(default)]
    pub change_time: Option<f64>,
    /// Transient runs: the change after this many revolutions of the reference rotor.
    #[serde(default)]
    pub change_rev: Option<f64>,
    /// Magnitude after the change as a multiple of `magnitude` (default 1).
    #[serde(default)]
    pub change_factor: Option<f64>,
    /// Phase after the change, degrees (default: unchanged).
    #[serde(default)]
    pub change_phase_deg: Option<f64>,
}

/// Rayleigh coefficients C = α M + β K.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Rayleigh {
    /// Mass-proportional coefficient α, 1/s.
    pub alpha: f64,
    /// Stiffness-proportional coefficient β, s.
    pub beta: f64,
}

/// Global damping: Rayleigh coefficients given directly, or derived from two
/// modal damping ratios (paper 001 eqs. 11–12).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// α and β directly.
    #[serde(default)]
    pub rayleigh: Option<Rayleigh>,
    /// Two damping ratios at two frequencies.
    #[serde(default)]
    pub modal: Option<ModalDamping>,
}

/// Rayleigh damping from damping ratios ξ1, ξ2 at ω1, ω2:
/// α = 2ω1ω2(ξ1ω2 − ξ2ω1)/(ω2² − ω1²), β = 2(ξ2ω2 − ξ1ω1)/(ω2² − ω1²).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModalDamping {
    /// Damping ratios [ξ1, ξ2].
    pub zeta: [f64; 2],
    /// Frequencies [f1, f2] in Hz. When absent, the first two forward critical
    /// speeds (1×) of the system without this damping are used.
    #[serde(default)]
    pub frequencies_hz: Option<[f64; 2]>,
}

/// Gravitational acceleration in the lateral plane, m/s² (y is usually
/// vertical: `y = -9.81`).
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Gravity {
    /// Component along y, m/s².
    #[serde(default)]
    pub y: f64,
    /// Component along z, m/s².
    #[serde(default)]
    pub z: f64,
}

fn one() -> f64 {
    1.0
}
fn one_usize() -> usize {
    1
}
fn yes() -> bool {
    true
}

impl Model {
    /// Parse and validate a model from TOML text. `file` names the source in errors.
    pub fn from_toml_str(src: &str, file: &str) -> Result<Model, crate::InputError> {
        let model: Model =
            toml::from_str(src).map_err(|e| parse_error_to_input_error(&e, src, file))?;
        if !model.include.is_empty() {
            return Err(crate::InputError {
                file: file.to_string(),
                field: "include".into(),
                position: locate::locate(src, "include"),
                reason: "`include` needs a model file on disk (paths are relative to it)".into(),
            });
        }
        model.validate().map_err(|mut e| {
            e.file = file.to_string();
            e.position = locate::locate(src, &e.field);
            e
        })?;
        Ok(model)
    }

    /// Read, parse and validate a model file, with its `include`s.
    pub fn from_file(path: &std::path::Path) -> Result<Model, crate::InputError> {
        let mut sources = Vec::new();
        let model = include::load(path, 0, &mut Vec::new(), &mut sources)?;
        model
            .validate()
            .map_err(|e| Self::place_in(&sources, path, e))?;
        Ok(model)
    }

    /// Put file and line/column on an error of a merged model: the file
    /// that defines the field's top-level table.
    fn place_in(
        sources: &[include::Source],
        path: &std::path::Path,
        mut e: crate::InputError,
    ) -> crate::InputError {
        match include::owner(sources, &e.field) {
            Some(s) => {
                e.file = s.path.display().to_string();
                e.position = locate::locate(&s.src, &e.field);
            }
            None => e.file = path.display().to_string(),
        }
        e
    }

    /// Fill in the file name and line/column of an error found after
    /// parsing (e.g. while setting up a run), by re-reading the file (and
    /// its includes).
    pub fn place_error(path: &std::path::Path, e: crate::InputError) -> crate::InputError {
        let mut sources = Vec::new();
        match include::load(path, 0, &mut Vec::new(), &mut sources) {
            Ok(_) => Self::place_in(&sources, path, e),
            Err(_) => {
                let mut e = e;
                e.file = path.display().to_string();
                e
            }
        }
    }

    /// Check references and numbers. Errors carry the field path; the file
    /// and position are filled in by the parser entry points.
    pub fn validate(&self) -> Result<(), crate::InputError> {
        validate::validate(self)
    }

    /// Name of contact `i` (given, or `contact` / `contact2`… by position).
    pub fn contact_name(&self, i: usize) -> String {
        match &self.contacts[i].name {
            Some(n) => n.clone(),
            None if i == 0 => "contact".to_string(),
            None => format!("contact{}", i + 1),
        }
    }

    /// Name of rotor `i` (given, or `rotor` / `rotor2`… by position).
    pub fn rotor_name(&self, i: usize) -> String {
        match &self.rotors[i].name {
            Some(n) => n.clone(),
            None if i == 0 => "rotor".to_string(),
            None => format!("rotor{}", i + 1),
        }
    }

    /// Stator slot of a body or pin name: its index among the two-DOF
    /// slots (bodies first, then pins) and, for a pin, its axis.
    pub fn stator_slot(&self, name: &str) -> Option<(usize, Option<[f64; 2]>)> {
        if let Some(k) = self.bodies.iter().position(|b| b.name == name) {
            return Some((k, None));
        }
        let k = self.pins.iter().position(|p| p.name == name)?;
        Some((self.bodies.len() + k, Some(self.pins[k].axis())))
    }

    /// Index of the rotor named `name`, or the only rotor when `name` is None.
    pub fn rotor_index(&self, name: Option<&str>) -> Option<usize> {
        match name {
            None if self.rotors.len() == 1 => Some(0),
            None => None,
            Some(n) => (0..self.rotors.len()).find(|&i| self.rotor_name(i) == n),
        }
    }

    /// Material by name.
    pub fn material(&self, name: &str) -> Option<&Material> {
        self.materials.iter().find(|m| m.name == name)
    }

    /// Number of nodes of rotor `i` (elements + 1; 0 for a rotor without sections).
    pub fn rotor_node_count(&self, i: usize) -> usize {
        let e: usize = self.rotors[i].sections.iter().map(|s| s.n_elements).sum();
        if e == 0 {
            0
        } else {
            e + 1
        }
    }
}
