//! The CLI commands: thin wrappers over library calls plus output writing.

use crate::figures;
use crate::outdir::{self, Files};
use crate::Failure;
use serde_json::json;
use std::path::Path;
use whirl::model::Model;
use whirl::solve::statics::Equilibrium;
use whirl::solve::{campbell as cb, modal, unbalance as ub};
use whirl::system::System;
use whirl_io::{num, write_json, Csv};

/// SHA-256 of the model file's bytes (hex).
pub(crate) fn model_hash(path: &Path) -> String {
    use sha2::{Digest, Sha256};
    format!(
        "{:x}",
        Sha256::digest(std::fs::read(path).unwrap_or_default())
    )
}

/// An input error found while building the system (a connection's damping
/// out of range, a modal-damping request), placed in the model file at its
/// field's line, as validation errors are.
pub(crate) fn placed(path: &Path) -> impl Fn(whirl::SolveError) -> whirl::SolveError + '_ {
    move |e| match e {
        whirl::SolveError::Input(i) => whirl::SolveError::Input(Model::place_error(path, i)),
        e => e,
    }
}

fn load(path: &Path) -> Result<(Model, System), Failure> {
    let model = Model::from_file(path)?;
    let sys = whirl::build_system(&model).map_err(placed(path))?;
    Ok((model, sys))
}

/// Force elements, as the library builds them.
type Elements = Vec<Box<dyn whirl::forces::ForceElement>>;

/// The model's ball bearings and their static equilibrium under gravity
/// (None without ball bearings).
fn ball_bearing_equilibrium(
    model: &Model,
    sys: &System,
) -> Result<Option<(Elements, Equilibrium)>, Failure> {
    if model.ball_bearings.is_empty() {
        return Ok(None);
    }
    let elements = whirl::solve::problem::ball_bearing_elements(model, sys)?;
    let eq = whirl::solve::statics::static_equilibrium(sys, &elements)?;
    Ok(Some((elements, eq)))
}

/// As `load`, for the linear analyses: ball bearings (no linear part)
/// linearised about the static equilibrium under gravity, said on stderr.
fn load_linear(path: &Path) -> Result<(Model, System), Failure> {
    let model = Model::from_file(path)?;
    let (lin, eq) = whirl::build_linear_system(&model).map_err(placed(path))?;
    let Some(eq) = eq else {
        return Ok((model, lin));
    };
    eprintln!(
        "note: the {} ball bearing(s) are linearised about the static equilibrium under gravity ({} Newton iterations, largest rotor deflection {:.4e} m){}",
        model.ball_bearings.len(),
        eq.iterations,
        eq.statics.max_deflection,
        if model.gravity.is_none() {
            "; without [gravity] they carry no load and add no stiffness"
        } else {
            ""
        }
    );
    Ok((model, lin))
}

/// A ball bearing at the static equilibrium.
struct BearingAtRest {
    name: String,
    /// Force on the inner ring, N.
    force: [f64; 2],
    loaded_balls: f64,
    /// Varying-compliance order (ball passes per revolution).
    vc_order: f64,
}

/// Each ball bearing's outputs at the static equilibrium (in model order).
fn ball_bearing_loads(
    model: &Model,
    elements: &[Box<dyn whirl::forces::ForceElement>],
    eq: &Equilibrium,
) -> Vec<BearingAtRest> {
    elements
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let q: Vec<f64> = e
                .dofs()
                .iter()
                .map(|&d| eq.statics.displacement[d])
                .collect();
            let v = vec![0.0; q.len()];
            let mut out = vec![0.0; e.output_names().len()];
            e.outputs(
                &whirl::forces::ElementState {
                    t: 0.0,
                    phi: 0.0,
                    omega: 0.0,
                    q: &q,
                    v: &v,
                },
                &mut out,
            );
            BearingAtRest {
                name: e.name().to_string(),
                force: [out[0], out[1]],
                loaded_balls: out[2],
                vc_order: model
                    .ball_bearing_raceways(i)
                    .varying_compliance_order(model.ball_bearings[i].balls),
            }
        })
        .collect()
}

/// `whirl check`.
pub fn check(path: &Path, json_out: bool) -> Result<(), Failure> {
    let (model, sys) = load(path)?;
    let rotors: Vec<_> = (0..model.rotors.len())
        .map(|r| {
            let x = &sys.node_x[r];
            json!({
                "name": sys.dofs.rotor_names[r],
                "nodes": sys.dofs.rotor_nodes[r],
                "elements": sys.elements_per_rotor[r],
                "length_m": x.last().unwrap_or(&0.0) - x.first().unwrap_or(&0.0),
                "speed_ratio": model.rotors[r].speed_ratio,
            })
        })
        .collect();
    let balls = ball_bearing_equilibrium(&model, &sys)?;
    // the mass a rigid translation moves, per direction: a lumped body
    // declared as a y and a z [[dof]] counts once in each
    let along = sys.mass_along();
    // a model that cannot stand (e.g. a fragment without its bearings) is
    // still a valid file: say why there is no static solution
    let mut static_error = None;
    let statics = match (&balls, model.gravity.is_some()) {
        (Some((_, eq)), _) => Some(eq.statics.clone()),
        (None, true) => match whirl::solve::statics::static_deflection(&sys) {
            Ok(s) => Some(s),
            Err(e) => {
                static_error = Some(e.to_string());
                None
            }
        },
        (None, false) => None,
    };
    let ball_loads = balls
        .as_ref()
        .map(|(e, eq)| ball_bearing_loads(&model, e, eq))
        .unwrap_or_default();
    let summary = json!({
        "model": path.display().to_string(),
        "name": model.meta.name,
        "dofs": sys.n(),
        "rotors": rotors,
        "disks": sys.disks.len(),
        "bearings": model.bearings.len(),
        "bodies": model.bodies.len(),
        "pins": model.pins.len(),
        "links": model.links.len(),
        "unbalances": model.unbalances.len(),
        "contacts": model.contacts.len(),
        "transient": model.solver.as_ref().map(|s| json!({"method": format!("{:?}", s.method).to_lowercase(), "t_end": s.t_end, "dt": s.dt})),
        "total_mass_kg": sys.total_mass,
        "mass_along_kg": { "y": along[0], "z": along[1] },
        "rayleigh": sys.rayleigh.map(|(a, b)| json!({"alpha": a, "beta": b})),
        "static": statics.as_ref().map(|s| json!({"max_deflection_m": s.max_deflection, "reactions": s.reactions})),
        "static_error": static_error,
        "ball_bearings_at_rest": ball_loads.iter().map(|b| json!({"name": b.name, "force_y_n": b.force[0], "force_z_n": b.force[1], "loaded_balls": b.loaded_balls, "varying_compliance_order": b.vc_order})).collect::<Vec<_>>(),
    });
    if json_out {
        say!(
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        );
        return Ok(());
    }
    say!("{}: ok", path.display());
    if !model.meta.name.is_empty() {
        say!("  name        {}", model.meta.name);
    }
    for r in 0..model.rotors.len() {
        let x = &sys.node_x[r];
        say!(
            "  rotor       {}: {} nodes, {} elements, length {:.4} m, speed ratio {}",
            sys.dofs.rotor_names[r],
            sys.dofs.rotor_nodes[r],
            sys.elements_per_rotor[r],
            x.last().unwrap_or(&0.0) - x.first().unwrap_or(&0.0),
            model.rotors[r].speed_ratio
        );
    }
    say!("  DOFs        {}", sys.n());
    say!("  disks       {}", sys.disks.len());
    say!("  bearings    {}", model.bearings.len());
    say!("  bodies      {}", model.bodies.len());
    if !model.pins.is_empty() {
        say!("  pins        {}", model.pins.len());
    }
    say!("  links       {}", model.links.len());
    if !model.ball_bearings.is_empty() {
        say!("  ball bearings {}", model.ball_bearings.len());
    }
    say!("  unbalances  {}", model.unbalances.len());
    if !model.contacts.is_empty() {
        say!("  contacts    {}", model.contacts.len());
    }
    if let Some(s) = &model.solver {
        say!(
            "  transient   {:?}, t_end {} s{}",
            s.method,
            s.t_end,
            s.dt.map(|d| format!(", dt {d} s")).unwrap_or_default()
        );
    }
    if along == [0.0, 0.0] {
        say!(
            "  total mass  {:.6} kg (no DOF translates along y or z)",
            sys.total_mass
        );
    } else if (along[0] - along[1]).abs() <= 1e-12 * along[0].abs().max(along[1].abs()) {
        say!(
            "  mass        {:.6} kg (moved by a rigid translation along y or z)",
            along[0]
        );
    } else {
        say!(
            "  mass        {:.6} kg along y, {:.6} kg along z (rigid translations)",
            along[0],
            along[1]
        );
    }
    if let Some((a, b)) = sys.rayleigh {
        say!("  Rayleigh    alpha = {a:.6e} 1/s, beta = {b:.6e} s");
    }
    if let Some(e) = &static_error {
        say!("  static deflection under gravity: not computed: {e}");
    }
    if let Some(s) = statics {
        say!(
            "  static deflection under gravity: max {:.6e} m",
            s.max_deflection
        );
        for r in s.reactions {
            say!(
                "    {:<10} Fy = {:>12.5e} N  Fz = {:>12.5e} N",
                r.name,
                r.force_y,
                r.force_z
            );
        }
        for b in &ball_loads {
            say!(
                "    {:<10} Fy = {:>12.5e} N  Fz = {:>12.5e} N  (ball bearing, {} balls loaded; varying compliance at {:.4}× the speed)",
                b.name,
                b.force[0],
                b.force[1],
                b.loaded_balls,
                b.vc_order
            );
        }
    }
    Ok(())
}

/// What `whirl sensitivity` differentiates.
pub enum Sensed {
    /// The natural frequencies at one speed (rpm, as given).
    Frequencies((f64, String)),
    /// The critical speeds of an order found on a Campbell grid (rpm).
    Criticals(Vec<f64>, f64),
}

/// `whirl sensitivity`: the natural frequencies of the lowest modes at one
/// speed, or the critical speeds on a Campbell grid, and their
/// sensitivities to the fields `params` ([`whirl::solve::sensitivity`]).
pub fn sensitivity(
    path: &Path,
    params: &[String],
    what: Sensed,
    n: Option<usize>,
    fd: bool,
    json_out: bool,
    out: Option<&Path>,
) -> Result<(), Failure> {
    use whirl::solve::sensitivity as sens;
    if n == Some(0) {
        return Err(Failure::Input("argument `--modes`: must be ≥ 1".into()));
    }
    let (model, sys) = load_linear(path)?;
    let n = n.unwrap_or(6.min(sys.n()));
    modal::partial::check_request(&sys, n, true)?;
    let in_file = |e: whirl::SolveError| -> Failure {
        match e {
            whirl::SolveError::Argument { name, reason } => {
                Failure::Input(format!("{}: field `{name}`: {reason}", path.display()))
            }
            e => e.into(),
        }
    };
    let method = if fd {
        "central differences"
    } else {
        "closed-form eigenvalue derivatives"
    };
    // one row per mode or critical speed: (label, its value, ∂/∂p, normalised)
    let (quantity, unit, labels, base, d, normalised, speed_given, values, names) = match what {
        Sensed::Frequencies((speed_rpm, given)) => {
            let w = whirl::rpm_to_rad_s(speed_rpm);
            let s = if fd {
                sens::frequency_sensitivities_fd(&model, params, w, n)
            } else {
                sens::frequency_sensitivities(&model, params, w, n)
            }
            .map_err(in_file)?;
            // a member of a repeated frequency: its row is the derivative for
            // an increase of each field (the pair splits)
            let labels: Vec<String> = (1..=s.frequencies_hz.len())
                .zip(&s.repeated)
                .map(|(k, r)| {
                    if *r {
                        format!("{k} (rep.)")
                    } else {
                        k.to_string()
                    }
                })
                .collect();
            let nrm = s.normalised();
            (
                "frequency_hz",
                "hz",
                labels,
                s.frequencies_hz,
                s.d,
                nrm,
                given,
                s.values,
                s.params,
            )
        }
        Sensed::Criticals(grid, order) => {
            let s = if fd {
                sens::critical_speed_sensitivities_fd(&model, params, &grid, n, order)
            } else {
                sens::critical_speed_sensitivities(&model, params, &grid, n, order)
            }
            .map_err(in_file)?;
            if s.critical.is_empty() {
                return Err(Failure::Input(format!(
                    "argument `--criticals-rpm`: no critical speed of order {order} between {} and {} rpm",
                    grid.first().copied().unwrap_or(0.0),
                    grid.last().copied().unwrap_or(0.0)
                )));
            }
            let labels = s
                .critical
                .iter()
                .zip(&s.repeated)
                .map(|(c, r)| {
                    let l = format!("{} {}", c.branch + 1, c.whirl.as_str());
                    if *r {
                        l + " (rep.)"
                    } else {
                        l
                    }
                })
                .collect();
            let nrm = s.normalised();
            let base = s.critical.iter().map(|c| c.speed_rpm).collect();
            let given = format!("critical speeds of order {order}");
            (
                "speed_rpm",
                "rpm",
                labels,
                base,
                s.d,
                nrm,
                given,
                s.values,
                s.params,
            )
        }
    };
    let doc = json!({
        "quantity": quantity,
        "method": method,
        "params": names,
        "values": values,
        "rows": labels,
        quantity: base,
        format!("d_{unit}_per_unit"): d,
        "normalised": normalised,
    });
    if let Some(dir) = out {
        outdir::prepare(dir)?;
        let mut files = Files::new();
        files.add("sensitivity.csv").add("summary.json");
        let dname = format!("d_{unit}_per_unit");
        let mut csv = Csv::new(&["row", quantity, "param", "value", &dname, "normalised"]);
        for (k, (row, nrow)) in d.iter().zip(&normalised).enumerate() {
            for (j, p) in names.iter().enumerate() {
                csv.row(vec![
                    labels[k].clone(),
                    num(base[k]),
                    p.clone(),
                    num(values[j]),
                    num(row[j]),
                    num(nrow[j]),
                ]);
            }
        }
        csv.write(&dir.join("sensitivity.csv"))?;
        let summary = json!({
            "model": path.display().to_string(),
            "name": model.meta.name,
            "model_sha256": model_hash(path),
            "whirl_version": env!("CARGO_PKG_VERSION"),
            "sensitivity": doc,
            "files": files.json(),
        });
        write_json(&dir.join("summary.json"), &summary)?;
    }
    if json_out {
        say!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        return Ok(());
    }
    say!(
        "sensitivities of {} at {speed_given} ({method}): normalised (∂q/∂p)·p/q",
        path.display()
    );
    if labels.iter().any(|l| l.ends_with("(rep.)")) {
        if quantity == "speed_rpm" {
            say!("(rep.): the critical speed of a repeated frequency (no gyroscopic splitting), which a field breaking the symmetry splits: not differentiable (NaN)");
        } else {
            say!("(rep.): one of a repeated frequency, which an increase of the field splits: the derivatives for an increase, the lower frequency the lower one");
        }
    }
    let tail = |p: &str| {
        let c: Vec<char> = p.chars().collect();
        c[c.len().saturating_sub(14)..].iter().collect::<String>()
    };
    let mut head = format!("{:>12} {:>12}", "row", quantity);
    for p in &names {
        head += &format!(" {:>14}", tail(p));
    }
    say!("{head}");
    for (k, row) in normalised.iter().enumerate() {
        let mut line = format!("{:>12} {:>12.4}", labels[k], base[k]);
        for v in row {
            line += &format!(" {v:>14.6}");
        }
        say!("{line}");
    }
    Ok(())
}

/// `whirl modal` (`speed`: rpm and as given, from `speeds::speed`).
pub fn modal(
    path: &Path,
    (speed_rpm, speed_given): (f64, String),
    n: Option<usize>,
    json_out: bool,
    dense: bool,
    out: Option<&Path>,
) -> Result<(), Failure> {
    if n == Some(0) {
        return Err(Failure::Input("argument `--modes`: must be ≥ 1".into()));
    }
    let (model, sys) = load_linear(path)?;
    let n = n.unwrap_or(8.min(sys.n()));
    modal::partial::check_request(&sys, n, dense)?;
    let w = whirl::rpm_to_rad_s(speed_rpm);
    let res = if dense {
        modal::modes_dense(&sys, w, n)?
    } else {
        modal::modes(&sys, w, n)?
    };
    let doc = json!({ "speed_rpm": speed_rpm, "modes": res.modes });
    if let Some(dir) = out {
        outdir::prepare(dir)?;
        let mut files = Files::new();
        files
            .add("modal.json")
            .add("mode_shapes.csv")
            .add("summary.json");
        write_json(&dir.join("modal.json"), &doc)?;
        let mut csv = Csv::new(&["mode", "dof", "label", "re", "im", "abs", "phase_deg"]);
        for (k, m) in res.modes.iter().enumerate() {
            for (i, v) in m.shape.iter().enumerate() {
                csv.row(vec![
                    (k + 1).to_string(),
                    i.to_string(),
                    sys.dofs.label(i),
                    num(v.re),
                    num(v.im),
                    num(v.norm()),
                    num(v.arg().to_degrees()),
                ]);
            }
        }
        csv.write(&dir.join("mode_shapes.csv"))?;
        let summary = json!({
            "model": path.display().to_string(),
            "name": model.meta.name,
            "model_sha256": model_hash(path),
            "whirl_version": env!("CARGO_PKG_VERSION"),
            "speed_rpm": speed_rpm,
            "modes": res.modes.len(),
            "dense": dense,
            "files": files.json(),
        });
        write_json(&dir.join("summary.json"), &summary)?;
    }
    if json_out {
        say!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        return Ok(());
    }
    say!("modes of {} at {speed_given}", path.display());
    say!(
        "{:>4} {:>14} {:>14} {:>10} {:>10}  whirl",
        "#",
        "f_n [Hz]",
        "f_d [Hz]",
        "zeta",
        "log dec"
    );
    for (k, m) in res.modes.iter().enumerate() {
        say!(
            "{:>4} {:>14.4} {:>14.4} {:>10.5} {:>10.5}  {}",
            k + 1,
            m.natural_frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio + 0.0, // print -0 as 0
            m.log_dec + 0.0,
            m.whirl.as_str()
        );
    }
    Ok(())
}

/// `whirl campbell` (`grid`: the speeds, rpm, as parsed by `speeds::GridArgs::grid`).
pub fn campbell(
    path: &Path,
    grid: &[f64],
    n: Option<usize>,
    order: f64,
    out: &Path,
    report: bool,
) -> Result<(), Failure> {
    if n == Some(0) {
        return Err(Failure::Input("argument `--modes`: must be ≥ 1".into()));
    }
    if !(order.is_finite() && order > 0.0) {
        return Err(Failure::Input(format!(
            "argument `--order`: must be > 0, got {order}"
        )));
    }
    let (model, sys) = load_linear(path)?;
    let n = n.unwrap_or(8.min(sys.n()));
    modal::partial::check_request(&sys, n, false)?;
    let c = cb::campbell(&sys, grid, n, order)?;
    outdir::prepare(out)?;
    let mut files = Files::new();
    files
        .add("campbell.csv")
        .add("campbell.png")
        .add("campbell.svg")
        .add("summary.json");
    if report {
        files.add("report.html");
    }
    let mut csv = Csv::new(&[
        "speed_rpm",
        "branch",
        "frequency_hz",
        "damping_ratio",
        "whirl",
    ]);
    for (b, br) in c.branches.iter().enumerate() {
        for (k, s) in c.speeds_rpm.iter().enumerate() {
            csv.row(vec![
                num(*s),
                (b + 1).to_string(),
                num(br.frequency_hz[k]),
                num(br.damping_ratio[k]),
                br.whirl[k].as_str().into(),
            ]);
        }
    }
    csv.write(&out.join("campbell.csv"))?;
    let fig = figures::campbell(&c, &figures::model_name(&model, path));
    let svg = whirl_plot::write_figure(&fig, out, "campbell")?;
    let by = |w: modal::Whirl| -> Vec<f64> {
        c.critical_speeds
            .iter()
            .filter(|s| s.whirl == w)
            .map(|s| s.speed_rpm)
            .collect()
    };
    let mut crit = serde_json::Map::new();
    crit.insert("forward".into(), json!(by(modal::Whirl::Forward)));
    crit.insert("backward".into(), json!(by(modal::Whirl::Backward)));
    for w in [
        modal::Whirl::Mixed,
        modal::Whirl::Planar,
        modal::Whirl::Unknown,
    ] {
        let v = by(w);
        if !v.is_empty() {
            crit.insert(w.as_str().into(), json!(v));
        }
    }
    let summary = json!({
        "model": path.display().to_string(),
        "name": model.meta.name,
        "model_sha256": model_hash(path),
        "whirl_version": env!("CARGO_PKG_VERSION"),
        "order": order,
        "speeds_rpm": {"from": grid[0], "to": grid[grid.len() - 1], "count": grid.len()},
        "critical_speeds_rpm": crit,
        "critical_speeds": c.critical_speeds,
        "rayleigh": sys.rayleigh.map(|(a, b)| json!({"alpha": a, "beta": b})),
        "files": files.json(),
    });
    write_json(&out.join("summary.json"), &summary)?;
    let page = report.then(|| {
        let f = whirl_plot::ReportFigure::new("campbell", whirl_plot::caption_of(&fig), svg);
        crate::report::campbell(&summary, vec![f])
    });
    if let Some(page) = &page {
        crate::report::write(page, out)?;
    }
    say!("critical speeds ({}×):", order);
    for s in &c.critical_speeds {
        say!(
            "  {:>10.1} rpm  {:>9.3} Hz  {}",
            s.speed_rpm,
            s.frequency_hz,
            s.whirl.as_str()
        );
    }
    say!(
        "wrote {}/campbell.csv, campbell.png, campbell.svg, summary.json{}",
        out.display(),
        if report { ", report.html" } else { "" }
    );
    Ok(())
}

fn parse_node(model: &Model, s: &str) -> Result<(usize, usize), Failure> {
    let bad = |why: String| Failure::Input(format!("argument `--node {s}`: {why}"));
    let (rotor, node) = match s.split_once(':') {
        Some((r, n)) => (Some(r), n),
        None => (None, s),
    };
    let node: usize = node
        .trim()
        .parse()
        .map_err(|_| bad("not a node number".into()))?;
    let r = model
        .rotor_index(rotor)
        .ok_or_else(|| bad("unknown rotor (use ROTOR:NODE in multi-rotor models)".into()))?;
    let count = model.rotor_node_count(r);
    if node == 0 || node > count {
        return Err(bad(format!(
            "node does not exist: rotor `{}` has nodes 1..={count}",
            model.rotor_name(r)
        )));
    }
    Ok((r, node))
}

/// `whirl unbalance` (`grid`: the speeds, rpm, as parsed by `speeds::GridArgs::grid`).
pub fn unbalance(
    path: &Path,
    grid: &[f64],
    nodes: &[String],
    out: &Path,
    report: bool,
) -> Result<(), Failure> {
    let (model, sys) = load_linear(path)?;
    let mut probe: Vec<(usize, usize)> = Vec::new();
    for s in nodes {
        probe.push(parse_node(&model, s)?);
    }
    if probe.is_empty() {
        probe.extend(sys.disks.iter().map(|d| (d.rotor, d.node)));
        // unbalances at rotor nodes (a body's unbalance has no rotor node)
        for u in &model.unbalances {
            if let Some(node) = u.node {
                probe.push((model.rotor_index(u.rotor.as_deref()).unwrap_or(0), node));
            }
        }
        probe.sort_unstable();
        probe.dedup();
    }
    let resp = ub::unbalance_response(&sys, grid, &probe)?;
    let peaks = ub::peaks(&sys, &resp, 0.01)?;
    outdir::prepare(out)?;
    let mut files = Files::new();
    files
        .add("unbalance.csv")
        .add("unbalance.png")
        .add("unbalance.svg")
        .add("summary.json");
    if report {
        files.add("report.html");
    }
    let mut csv = Csv::new(&[
        "speed_rpm",
        "node",
        "y_amplitude_m",
        "y_phase_deg",
        "z_amplitude_m",
        "z_phase_deg",
        "major_m",
        "minor_m",
        "whirl",
    ]);
    for (k, s) in resp.speeds_rpm.iter().enumerate() {
        for nr in &resp.nodes {
            let (y, z) = (nr.y[k], nr.z[k]);
            let e = ub::ellipse(y, z);
            csv.row(vec![
                num(*s),
                nr.label.clone(),
                num(y.norm()),
                num(y.arg().to_degrees()),
                num(z.norm()),
                num(z.arg().to_degrees()),
                num(e.major),
                num(e.minor),
                if e.forward {
                    "forward".into()
                } else {
                    "backward".into()
                },
            ]);
        }
    }
    csv.write(&out.join("unbalance.csv"))?;
    let fig = figures::unbalance(&resp, &peaks, &figures::model_name(&model, path));
    let svg = whirl_plot::write_figure(&fig, out, "unbalance")?;
    let summary = json!({
        "model": path.display().to_string(),
        "name": model.meta.name,
        "model_sha256": model_hash(path),
        "whirl_version": env!("CARGO_PKG_VERSION"),
        "speeds_rpm": {"from": grid[0], "to": grid[grid.len() - 1], "count": grid.len()},
        "peaks": peaks.iter().map(|p| json!({
            "node": p.node, "label": p.label, "direction": p.direction,
            "speed_rpm": p.speed_rpm, "frequency_hz": p.speed_rpm / 60.0, "amplitude_m": p.amplitude_m,
            "unbounded": p.unbounded,
        })).collect::<Vec<_>>(),
        "files": files.json(),
    });
    write_json(&out.join("summary.json"), &summary)?;
    if report {
        let f = whirl_plot::ReportFigure::new("unbalance", whirl_plot::caption_of(&fig), svg);
        crate::report::write(&crate::report::unbalance(&summary, vec![f]), out)?;
    }
    say!("peaks:");
    for p in &peaks {
        let amplitude = match p.amplitude_m {
            Some(a) => format!("{a:.4e} m"),
            None => {
                "unbounded: a critical speed of an undamped mode (add damping for a finite peak)"
                    .to_string()
            }
        };
        say!(
            "  {:<12} {}  {:>10.1} rpm ({:>8.3} Hz)  {amplitude}",
            p.label,
            p.direction,
            p.speed_rpm,
            p.speed_rpm / 60.0,
        );
    }
    say!(
        "wrote {}/unbalance.csv, unbalance.png, unbalance.svg, summary.json{}",
        out.display(),
        if report { ", report.html" } else { "" }
    );
    Ok(())
}
