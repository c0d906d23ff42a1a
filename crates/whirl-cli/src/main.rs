//! `whirl` — command-line face of the whirl library.
//!
//! Exit codes: 0 success, 1 an analysis failed, 2 bad input (model file or
//! arguments). Every error is one line naming the file, field and reason.

/// `println!` that ignores a closed stdout (e.g. `whirl … | head`) instead of panicking.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

mod analysis;
mod branch;
mod commands;
mod figures;
mod interrupt;
mod outdir;
mod report;
mod simulate;
mod speeds;
mod sweep;
mod validate;

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Rotor–stator dynamics: FE rotors, linear rotordynamics, rub simulation.
#[derive(Parser)]
#[command(name = "whirl", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a model file and print a summary.
    #[command(after_help = "Example:\n  whirl check examples/two_disk_rotor.toml")]
    Check {
        /// Model file (TOML).
        model: PathBuf,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Modes at one spin speed: frequencies, damping, whirl direction.
    #[command(
        allow_negative_numbers = true,
        after_help = "The speed in rpm, rad/s or Hz: --speed-rpm 3000, --speed-rad-s 314.16 or --speed-hz 50.\n\nExample:\n  whirl modal examples/two_disk_rotor.toml --speed-rpm 3000 --json\n  whirl modal examples/two_disk_rotor.toml --speed-hz 50"
    )]
    Modal {
        /// Model file (TOML).
        model: PathBuf,
        /// Spin speed, rpm [default: 0]. Or give it in rad/s or Hz (one of the three).
        #[arg(long, value_name = "RPM")]
        speed_rpm: Option<f64>,
        /// Spin speed, rad/s.
        #[arg(long, value_name = "RAD_S")]
        speed_rad_s: Option<f64>,
        /// Spin speed, Hz (revolutions per second).
        #[arg(long, value_name = "HZ")]
        speed_hz: Option<f64>,
        /// Number of modes [default: 8, or the model's DOF count if it has fewer]
        #[arg(long)]
        modes: Option<usize>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Use the dense reference eigen-solver instead of the fast path.
        #[arg(long)]
        dense: bool,
        /// Also write modal.json (and the mode shapes as CSV) into DIR.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Sensitivities of the natural frequencies to model fields: ∂f/∂p and (∂f/∂p)·p/f.
    #[command(
        allow_negative_numbers = true,
        after_help = "Each --param is a numeric field by its dotted path, as in whirl sweep (bearing[0].kyy, rotor[0].section[1].outer_diameter, disk[0].mass, …). The eigenvalue derivatives are in closed form with the system matrices' derivatives by central differences of the assembly; --fd differences the frequencies themselves (the cross-check). See docs/sensitivity.md.\n\nExample:\n  whirl sensitivity examples/two_disk_rotor.toml --param bearing[0].kyy --param rotor[0].section[1].outer_diameter --speed-rpm 3000 --modes 4\n  whirl sensitivity examples/two_disk_rotor.toml --param disk[1].polar_inertia --criticals-rpm 0:8000:81"
    )]
    Sensitivity {
        /// Model file (TOML).
        model: PathBuf,
        /// A numeric field by its dotted path (repeat for more, or comma-separate).
        #[arg(
            long = "param",
            value_name = "PATH",
            required = true,
            value_delimiter = ','
        )]
        params: Vec<String>,
        /// Spin speed, rpm [default: 0]. Or give it in rad/s or Hz (one of the three).
        #[arg(long, value_name = "RPM")]
        speed_rpm: Option<f64>,
        /// Spin speed, rad/s.
        #[arg(long, value_name = "RAD_S")]
        speed_rad_s: Option<f64>,
        /// Spin speed, Hz (revolutions per second).
        #[arg(long, value_name = "HZ")]
        speed_hz: Option<f64>,
        /// Number of modes [default: 6, or the model's DOF count if it has fewer]
        #[arg(long)]
        modes: Option<usize>,
        /// The critical speeds found on this Campbell grid, rpm (A:B:N), instead of the frequencies at one speed.
        #[arg(long, value_name = "A:B:N")]
        criticals_rpm: Option<String>,
        /// Excitation order of the critical speeds (1: synchronous).
        #[arg(long, default_value_t = 1.0)]
        order: f64,
        /// Central differences of the frequencies instead of the closed form.
        #[arg(long)]
        fd: bool,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Also write sensitivity.csv and summary.json into DIR.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Campbell diagram and critical speeds over a speed range.
    #[command(
        after_help = "Speeds in rpm, rad/s or Hz: --speeds-rpm 0:8000:81, --speeds-rad-s 0:837.76:81 or\n--speeds-hz 0:133.33:81 are the same grid (default 0:10000:101 rpm). DIR/summary.json lists the files written (`files`);\na later run into DIR first removes those.\n\nExample:\n  whirl campbell examples/two_disk_rotor.toml --speeds-rpm 0:8000:81 --out out/campbell\n  whirl campbell examples/two_disk_rotor.toml --speeds-hz 0:133.33:81 --out out/campbell"
    )]
    Campbell {
        /// Model file (TOML).
        model: PathBuf,
        #[command(flatten)]
        speeds: speeds::GridArgs,
        /// Number of modes (branches) [default: 8, or the model's DOF count if it has fewer]
        #[arg(long)]
        modes: Option<usize>,
        /// Excitation order for the critical speeds (1 = synchronous).
        #[arg(long, default_value_t = 1.0)]
        order: f64,
        /// Output directory (campbell.csv, campbell.png, campbell.svg, summary.json).
        #[arg(long)]
        out: PathBuf,
        /// Also write DIR/report.html: critical speeds and the diagram on one
        /// self-contained page.
        #[arg(long)]
        report: bool,
    },
    /// Steady unbalance response over a speed range.
    #[command(
        after_help = "Speeds in rpm, rad/s or Hz (--speeds-rpm, --speeds-rad-s or --speeds-hz A:B:N; default\n100:10000:1000 rpm).\n\nExample:\n  whirl unbalance examples/two_disk_rotor.toml --speeds-rpm 300:9000:1000 --out out/unbalance\n  whirl unbalance examples/two_disk_rotor.toml --speeds-hz 5:150:1000 --out out/unbalance"
    )]
    Unbalance {
        /// Model file (TOML).
        model: PathBuf,
        #[command(flatten)]
        speeds: speeds::GridArgs,
        /// Rotor node to report (repeatable; `ROTOR:NODE` for multi-rotor
        /// models). Default: disk and unbalance nodes.
        #[arg(long = "node")]
        nodes: Vec<String>,
        /// Output directory (unbalance.csv, unbalance.png, unbalance.svg, summary.json).
        #[arg(long)]
        out: PathBuf,
        /// Also write DIR/report.html: response peaks and the figure on one
        /// self-contained page.
        #[arg(long)]
        report: bool,
    },
    /// Transient run of a model with a [solver] section (time integration).
    #[command(
        after_help = "Writes DIR/timeseries.parquet (t and one column per probe; model hash, whirl version\nand solver settings in the file metadata), DIR/summary.json (solver statistics, energy\nbalance, contact statistics, rub classification, spectral peaks), DIR/events.csv (adaptive\nruns with events), with --csv DIR/timeseries.csv, with --plots waveform, spectrum,\nfull_spectrum (forward/backward whirl vs ±frequency), waterfall (colour map of sliding-window\nspectra vs time, or vs speed in a run-up), orbit, poincare (y vs z once per revolution),\ncontact_force, stator_acceleration and spin_speed as PNG and SVG, and with --report also\nDIR/report.html: one self-contained page (inline SVG, no script, no network) with the run\nsummary, contact statistics, rub classification, spectral lines and every figure.\nCtrl-C, SIGTERM (what Slurm and Kubernetes send before a kill) and SIGHUP stop the run cleanly:\nwhat it computed is written with status \"interrupted\". A diverging run stops with a diagnosis\nand status \"diverged\". DIR/summary.json lists the files the run wrote (`files`); a later run into\nDIR first removes those, so DIR never mixes two runs' outputs (other files are left alone).\nExit codes: 0 completed, 1 diverged or failed, 2 bad input, 130 interrupted.\n\nExample:\n  whirl simulate examples/rub_forms/case3.toml --out out/case3 --csv\n  whirl simulate examples/rub_forms/case3.toml --out out/case3 --report"
    )]
    Simulate {
        /// Model file (TOML) with [solver] (and [speed], [[probe]], [[excitation]]…).
        model: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Also write timeseries.csv.
        #[arg(long)]
        csv: bool,
        /// Also draw the run (PNG + SVG): waveform, spectrum, orbit, contact
        /// forces, stator accelerations.
        #[arg(long)]
        plots: bool,
        /// Also write DIR/report.html, the run report (implies --plots): run
        /// summary, contacts and rub classification, spectral lines and every
        /// figure inline, in one self-contained file.
        #[arg(long)]
        report: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Sweep numeric model fields over a grid (or a list of cases) of
    /// transient runs: steady-state results per case into a resumable
    /// Parquet store, in parallel.
    #[command(
        allow_negative_numbers = true,
        after_help = "Each --set PATH=A:B:N (N values from A to B), PATH=v1,v2,… or PATH=v adds a grid\ndimension (the first varies fastest); PATH is the model file's field name with indices from 0:\nspeed.rpm, contact[0].clearance, unbalance[1].magnitude, rotor[0].section[2].length (see\ndocs/sweeps.md). Per case: the model's transient run (or --discard-revs/--record-revs at the\nconstant speed), reduced to amplitudes, orbit, spectral lines, contact statistics and rub\nform; Poincaré samples and spectra in long tables.\n\nWrites DIR/sweep.json (the sweep), DIR/results/part-*.parquet (one row per case),\nDIR/poincare/part-*.parquet, DIR/spectra/part-*.parquet, DIR/run.json, with --timeseries\nDIR/timeseries/case-*.parquet, with --plots DIR/plots. Rerunning the same command into DIR skips the\nstored cases (kill it any time: Ctrl-C, SIGTERM or SIGHUP stop the running cases and exit 130, the\nstored ones stay); --shard I/N runs a deterministic 1/N of the cases for job\narrays, `whirl merge` joins the shards. A failed case is a row with its status and error.\n\nExamples:\n  whirl sweep examples/sweeps/jeffcott_ring.toml --set speed.rpm=465:2327:41 --discard-revs 100 --record-revs 20 --steps-per-rev 200 --continue both --out out/jeffcott --plots\n  whirl sweep examples/rub_forms/fixed_point.toml --cases examples/sweeps/fixed_point_cascade.csv --discard-revs 100 --record-revs 100 --out out/cascade --plots"
    )]
    Sweep {
        /// Model file (TOML) with a [solver] section.
        model: PathBuf,
        /// Output directory (the store).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        #[command(flatten)]
        options: sweep::Options,
    },
    /// Periodic steady states over a speed (or excitation-frequency) range
    /// by harmonic balance and arclength continuation: stable and unstable
    /// branches, Floquet multipliers, folds, period doublings and
    /// Neimark–Sacker points.
    #[command(
        after_help = "Writes DIR/branch.parquet (one row per point: the parameter, arclength, stability, the largest\n|multiplier|, per probe the largest |x|, RMS and harmonic magnitudes over the period, per contact\nthe share of the period in contact and the largest normal force), DIR/summary.json (points,\nbifurcations with their parameter, kind and multiplier, Newton iterations, wall time, the\ntruncation check), with --csv DIR/branch.csv, with --plots DIR/branch.png and .svg (with
--overlay SWEEP_DIR the transient sweep's amplitudes drawn over it), with --orbits V1,V2 the
orbits solved where the branch passes each value as time series over one period
(DIR/orbits.parquet, .csv, and the orbits figure), with --report DIR/report.html. Elements\nwith a history (Hunt–Crossley/Lankarani–Nikravesh/Flores latches, stick–slip, augmented\nLagrangian, a non-ideal drive, the absorber, ball bearings) are refused with the reason. A branch\nthat stops before the range's end exits 1 with the converged part written. See docs/harmonic-balance.md.\n\nExample:\n  whirl branch examples/sweeps/jeffcott_ring.toml --param speed.rpm=465:2800 --out out/ring_branch --plots\n  whirl branch examples/sweeps/jeffcott_ring.toml --param speed.rpm=465:2800 --orbits 1500 --report --out out/ring_branch"
    )]
    Branch {
        /// Model file (TOML); [solver] is not needed.
        model: PathBuf,
        /// Output directory.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        #[command(flatten)]
        options: branch::Options,
    },
    /// Merge the stores of a sharded sweep into one.
    #[command(after_help = "Example:\n  whirl merge out/s0 out/s1 out/s2 --out out/all")]
    Merge {
        /// Shard directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Draw the merged sweep's figures into DIR/plots.
        #[arg(long)]
        plots: bool,
    },
    /// Run the shipped validation cases; prints case / quantity / expected /
    /// computed / tolerance / pass and exits non-zero on any failure.
    #[command(
        after_help = "Example:\n  whirl validate --json out/validation.json\n  whirl validate --case run_up_peak_shift"
    )]
    Validate {
        /// Run only this case (repeatable).
        #[arg(long = "case")]
        cases: Vec<String>,
        /// Also write the table as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

/// An error with its exit code.
pub enum Failure {
    /// Bad input (exit 2).
    Input(String),
    /// Analysis or output failure (exit 1).
    Failed(String),
    /// Stopped by Ctrl-C after writing what was computed (exit 130).
    Interrupted(String),
}

impl From<whirl::InputError> for Failure {
    fn from(e: whirl::InputError) -> Self {
        Failure::Input(e.to_string())
    }
}

impl From<whirl::SolveError> for Failure {
    fn from(e: whirl::SolveError) -> Self {
        match e {
            whirl::SolveError::Input(i) => Failure::Input(i.to_string()),
            whirl::SolveError::Argument { .. } => Failure::Input(e.to_string()),
            other => Failure::Failed(other.to_string()),
        }
    }
}

impl From<whirl_io::WriteError> for Failure {
    fn from(e: whirl_io::WriteError) -> Self {
        Failure::Failed(e.to_string())
    }
}

impl From<whirl_plot::PlotError> for Failure {
    fn from(e: whirl_plot::PlotError) -> Self {
        Failure::Failed(e.to_string())
    }
}

/// Run the parsed command line.
fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Check { model, json } => commands::check(&model, json),
        Command::Modal {
            model,
            speed_rpm,
            speed_rad_s,
            speed_hz,
            modes,
            json,
            dense,
            out,
        } => {
            let speed = speeds::speed(speed_rpm, speed_rad_s, speed_hz)?;
            if let Some(o) = &out {
                outdir::check(o, false)?;
            }
            commands::modal(&model, speed, modes, json, dense, out.as_deref())
        }
        Command::Sensitivity {
            model,
            params,
            speed_rpm,
            speed_rad_s,
            speed_hz,
            modes,
            criticals_rpm,
            order,
            fd,
            json,
            out,
        } => {
            let speed = speeds::speed(speed_rpm, speed_rad_s, speed_hz)?;
            let criticals = match &criticals_rpm {
                Some(g) => Some(speeds::parse_grid(g, "--criticals-rpm")?),
                None => None,
            };
            if let Some(o) = &out {
                outdir::check(o, false)?;
            }
            let what = match criticals {
                Some(grid) => commands::Sensed::Criticals(grid, order),
                None => commands::Sensed::Frequencies(speed),
            };
            commands::sensitivity(&model, &params, what, modes, fd, json, out.as_deref())
        }
        Command::Campbell {
            model,
            speeds,
            modes,
            order,
            out,
            report,
        } => {
            let grid = speeds.grid("0:10000:101")?;
            outdir::check(&out, false)?;
            commands::campbell(&model, &grid, modes, order, &out, report)
        }
        Command::Unbalance {
            model,
            speeds,
            nodes,
            out,
            report,
        } => {
            let grid = speeds.grid("100:10000:1000")?;
            outdir::check(&out, false)?;
            commands::unbalance(&model, &grid, &nodes, &out, report)
        }
        Command::Simulate {
            model,
            out,
            csv,
            plots,
            report,
            quiet,
        } => {
            outdir::check(&out, false)?;
            simulate::simulate(
                &model,
                &out,
                simulate::Outputs { csv, plots, report },
                quiet,
            )
        }
        Command::Validate { cases, json } => validate::validate(&cases, json.as_deref()),
        Command::Sweep {
            model,
            out,
            options,
        } => {
            outdir::check(&out, true)?;
            sweep::sweep(&model, &out, &options)
        }
        Command::Branch {
            model,
            out,
            options,
        } => {
            outdir::check(&out, false)?;
            branch::branch(&model, &out, &options)
        }
        Command::Merge { dirs, out, plots } => {
            outdir::check(&out, true)?;
            sweep::merge(&dirs, &out, plots)
        }
    }
}

fn main() -> ExitCode {
    let result = run(Cli::parse());
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => {
            let _ = writeln!(std::io::stderr(), "error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Failed(msg)) => {
            let _ = writeln!(std::io::stderr(), "error: {msg}");
            ExitCode::from(1)
        }
        Err(Failure::Interrupted(msg)) => {
            let _ = writeln!(std::io::stderr(), "interrupted: {msg}");
            ExitCode::from(130)
        }
    }
}
