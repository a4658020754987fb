//! Run time against error: each integrator over a dt sweep, on the oracle's single-grain
//! cases and on a many-grain scene (error of ⟨v⟩ against a small-dt reference, in units of
//! the statistical error of a standard run). `ratchet accuracy` drives it.

use super::single_grain::{self as sg, Pose};
use crate::Result;
use crate::observe::mean_se;
use crate::scene::{IntegratorKind, Scene};
use crate::sim::World;
use oracle::params::{Contact, DragFrame, Env, Plate};
use rayon::prelude::*;
use std::time::Instant;

pub const ORACLE_CASES: [&str; 5] = ["free_flight", "wall_restitution", "pair_oblique", "plate_bounce", "permanent_contact"];

/// One oracle case at one (integrator, dt).
#[derive(Clone, Debug, PartialEq)]
pub struct OracleRow {
    pub integrator: IntegratorKind,
    pub dt: f64,
    pub case: &'static str,
    /// Largest absolute error of the case's compared quantities.
    pub error: f64,
}

fn contact_env(s: &Scene) -> (Contact, Env) {
    let m = &s.model;
    (
        Contact { k: m.k, gamma: m.gamma, gamma_s: m.gamma_s, range: m.wall_range, m: m.mass },
        Env { g: m.gravity, drag: m.drag, drag_frame: DragFrame::Lab },
    )
}

fn plate_of(w: &World) -> Plate {
    Plate { amplitude: w.drive.amplitude, omega: w.drive.omega, phase: w.drive.phase }
}

fn max_abs(a: [f64; 4], b: ([f64; 2], [f64; 2])) -> f64 {
    let b = [b.0[0], b.0[1], b.1[0], b.1[1]];
    (0..4).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

fn state(w: &World) -> [f64; 4] {
    let g = &w.grains;
    [g.x_unwrapped(0, w.width()), g.y[0], g.vx[0], g.vy[0]]
}

/// The error of one oracle case.
pub fn oracle_case(case: &str, integrator: IntegratorKind, dt: f64) -> Result<f64> {
    let base = sg::flat_scene(1, 0.0, integrator, dt);
    let (contact, env) = contact_env(&base);
    Ok(match case {
        "free_flight" => {
            let mut w = sg::place(&base, &[([5.0, 40.0], 0.0, [0.3, 0.8], 0.0)])?;
            w.run((60.0 / dt).round() as u64)?;
            max_abs(state(&w), oracle::flight::state_at(&env, [5.0, 40.0], [0.3, 0.8], w.time()))
        }
        "wall_restitution" => {
            let exact = oracle::contact::wall_head_on(&contact, &env, 1.0, 1.0, true).map_err(oracle_err)?;
            (sg::wall_bounce(Pose::Monomer, integrator, dt, 1.0, 0.0)?.restitution - exact.restitution).abs()
        }
        "pair_oblique" => {
            let pair = Contact { range: base.model.r_g, ..contact };
            let vac = Env { g: 0.0, drag: 0.0, ..env };
            let exact = oracle::pair::oblique_pair(&pair, &vac, 2.0, 0.8, 0.5, false).map_err(oracle_err)?;
            let b = sg::pair_collision(integrator, dt, 0.8, 0.5, 0.0)?;
            (b.restitution - exact.restitution).abs().max((b.tangential_ratio - exact.tangential_ratio).abs())
        }
        "plate_bounce" => {
            let s = sg::flat_scene(1, 0.05, integrator, dt);
            let r = s.model.wall_range;
            let mut w = sg::place(&s, &[([5.0, r], 0.0, [0.2, -0.3], 0.0)])?;
            let b = oracle::plate::bounce(&contact, &env, &plate_of(&w), 1.0, 0.0, [0.2, -0.3], 50.0).map_err(oracle_err)?;
            let e = sg::ride_contact(&mut w, 0, 50.0)?.ok_or_else(|| crate::Error::input("plate_bounce", dt, "a contact that ends"))?;
            (e.v[0] - b.vel_takeoff[0]).abs().max((e.v[1] - b.vel_takeoff[1]).abs())
        }
        "permanent_contact" => {
            let s = sg::flat_scene(1, 0.002, integrator, dt);
            let y0 = s.model.wall_range - s.model.gravity / s.model.k;
            let v0 = [0.1, s.drive.amplitude * s.drive.omega()];
            let mut w = sg::place(&s, &[([5.0, y0], 0.0, v0, 0.0)])?;
            w.run((20.0 / dt).round() as u64)?;
            let pc = oracle::plate::PlateContact::new(&contact, &env, &plate_of(&w), 1.0, 0.0, [5.0, y0], v0).map_err(oracle_err)?;
            max_abs(state(&w), pc.state_at(w.time()))
        }
        other => return Err(crate::Error::input("case", other, ORACLE_CASES.join(", "))),
    })
}

fn oracle_err(e: oracle::error::OracleError) -> crate::Error {
    crate::Error::input("oracle case", format!("{e:?}"), "a case the oracle solves")
}

/// Every oracle case for every (integrator, dt), in parallel; rows in a fixed order.
pub fn oracle_sweep(integrators: &[IntegratorKind], dts: &[f64]) -> Result<Vec<OracleRow>> {
    let jobs: Vec<(IntegratorKind, f64, &'static str)> = integrators
        .iter()
        .flat_map(|&i| dts.iter().flat_map(move |&dt| ORACLE_CASES.iter().map(move |&c| (i, dt, c))))
        .collect();
    jobs.par_iter()
        .map(|&(integrator, dt, case)| Ok(OracleRow { integrator, dt, case, error: oracle_case(case, integrator, dt)? }))
        .collect()
}

/// One (integrator, dt) point of the scene study.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneRow {
    pub integrator: IntegratorKind,
    pub dt: f64,
    pub seeds: usize,
    pub duration: f64,
    /// ⟨v⟩ of the first species, mean over seeds, and its standard error.
    pub v_mean: f64,
    pub v_se: f64,
    /// v_mean − v_mean(reference) and its standard error.
    pub bias: f64,
    pub bias_se: f64,
    /// Statistical error of one standard run (spread of the reference's per-seed ⟨v⟩).
    pub se_standard: f64,
    /// Wall-clock seconds per simulated time unit (one thread).
    pub seconds_per_time: f64,
    pub steps_per_second: f64,
}

impl SceneRow {
    /// |bias| in units of the statistical error of a standard run.
    pub fn ratio(&self) -> f64 {
        self.bias.abs() / self.se_standard
    }
    /// Upper 95% bound of that ratio.
    pub fn ratio_upper(&self) -> f64 {
        (self.bias.abs() + 2.0 * self.bias_se) / self.se_standard
    }
}

/// ⟨v⟩ of species 0 and run time of one run.
fn one_run(scene: &Scene) -> Result<(f64, f64, u64)> {
    let start = Instant::now();
    let done = crate::run::simulate(scene, &mut [], |_, _| {})?;
    Ok((done.drift.result()[0].0, start.elapsed().as_secs_f64(), done.world.step))
}

/// The scene study: `seeds` runs of `duration` per (integrator, dt) and for the reference.
pub fn scene_sweep(
    scene: &Scene,
    integrators: &[IntegratorKind],
    dts: &[f64],
    reference: (IntegratorKind, f64),
    seeds: usize,
    duration: f64,
) -> Result<(SceneRow, Vec<SceneRow>)> {
    let mut points: Vec<(IntegratorKind, f64)> = vec![reference];
    points.extend(integrators.iter().flat_map(|&i| dts.iter().map(move |&dt| (i, dt))));
    let jobs: Vec<Scene> = (0..points.len())
        .flat_map(|p| (0..seeds as u64).map(move |k| (p, k)))
        .map(|(p, k)| {
            let mut s = scene.clone();
            s.run.integrator = points[p].0;
            s.run.dt = points[p].1;
            s.run.duration = duration;
            s.run.seed = scene.run.seed + k;
            s
        })
        .collect();
    // (The reference's small dt makes its runs the longest by far: they start first.)
    let results: Vec<(f64, f64, u64)> = super::sweep::longest_first(&jobs, super::sweep::cost, one_run)?;
    let row = |p: usize, v_ref: Option<(f64, f64, f64)>| {
        let rs = &results[p * seeds..(p + 1) * seeds];
        let vs: Vec<f64> = rs.iter().map(|r| r.0).collect();
        let (m, se) = mean_se(&vs);
        let spread = se * (seeds as f64).sqrt();
        let secs: f64 = rs.iter().map(|r| r.1).sum();
        let steps: u64 = rs.iter().map(|r| r.2).sum();
        let (rm, rse, rspread) = v_ref.unwrap_or((m, se, spread));
        SceneRow {
            integrator: points[p].0,
            dt: points[p].1,
            seeds,
            duration,
            v_mean: m,
            v_se: se,
            bias: m - rm,
            bias_se: (se * se + rse * rse).sqrt(),
            se_standard: rspread,
            seconds_per_time: secs / (seeds as f64 * duration),
            steps_per_second: steps as f64 / secs,
        }
    };
    let reference_row = row(0, None);
    let r = (reference_row.v_mean, reference_row.v_se, reference_row.se_standard);
    let rows = (1..points.len()).map(|p| row(p, Some(r))).collect();
    Ok((reference_row, rows))
}

/// Largest restitution error of a monomer's wall bounce (gravity and drag on) over impact
/// speeds 0.2 to 1.7 in steps of 0.025, against the oracle.
pub fn restitution_envelope(integrator: IntegratorKind, dt: f64) -> Result<f64> {
    let s = sg::flat_scene(1, 0.0, integrator, dt);
    let (contact, env) = contact_env(&s);
    let mut worst = 0.0f64;
    for i in 0..61 {
        let v = 0.2 + 0.025 * i as f64;
        let exact = oracle::contact::wall_head_on(&contact, &env, 1.0, v, true).map_err(oracle_err)?.restitution;
        worst = worst.max((sg::wall_bounce(Pose::Monomer, integrator, dt, v, 0.0)?.restitution - exact).abs());
    }
    Ok(worst)
}

/// The bound on the restitution error at the default dt (issue 3).
pub const RESTITUTION_TOL: f64 = 1e-4;

/// The default is the cheapest (integrator, dt) that (a) the simulator accepts (dt within
/// the integrator's refusal bound, `IntegratorKind::dt_fraction`), (b) bounces a monomer off
/// the wall within `RESTITUTION_TOL` of the oracle at every impact speed, and (c) has a drift
/// error below a third of the statistical error of a standard run: its upper 95% bound if
/// some point qualifies that way (`strict` true), else its value.
pub fn choose<'a>(rows: &'a [SceneRow], scene: &Scene, envelopes: &[f64]) -> Option<(&'a SceneRow, bool)> {
    let ok = |r: &SceneRow, e: f64| {
        let mut s = scene.clone();
        s.run.integrator = r.integrator;
        r.dt <= s.max_dt() && e < RESTITUTION_TOL
    };
    let cheapest = |strict: bool| {
        rows.iter()
            .zip(envelopes)
            .filter(|(r, e)| ok(r, **e) && if strict { r.ratio_upper() < 1.0 / 3.0 } else { r.ratio() < 1.0 / 3.0 })
            .map(|(r, _)| r)
            .min_by(|a, b| a.seconds_per_time.total_cmp(&b.seconds_per_time))
    };
    cheapest(true).map(|r| (r, true)).or_else(|| cheapest(false).map(|r| (r, false)))
}
