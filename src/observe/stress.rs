//! Stability checks after every step, for the stress matrix and the soak
//! (docs/RELIABILITY.md): non-finite state, how deep any sub-grain centre is inside the
//! base, the rigid spacing of the sub-grains, the fastest sub-grain and the kinetic energy.
//!
//! - **Depth**: every sub-grain centre, placed from its grain's pose after the step, is
//!   measured with `Profile::signed_distance` against the base at the step's time. The hard
//!   backstop holds centres at `model.wall_backstop` (r_g/2) below the surface; a centre
//!   deeper than that plus [`DEPTH_SLACK`] is a leak in the making (the run itself stops
//!   only past r_g).
//! - **Spacing**: neighbouring sub-grains of an n-mer are r_g apart by construction
//!   (positions come from the pose); the largest |d − r_g| is reported anyway.
//! - **Speed bound**: energy enters only through the base, whose peak speed is A ω; a grain
//!   dropped from the box height reaches at most √(2 g H) (less, with the drag). A sub-grain
//!   bounced off the moving base leaves at most 2 A ω + its speed in (an elastic bounce;
//!   every contact here dissipates), and equal masses pass no more than that along a chain.
//!   [`speed_bound`] is ten times A ω + √(2 g H): a margin of about 5 over the elastic
//!   single-bounce limit. In kinetic-energy terms each grain's KE/M stays below
//!   ½ · speed_bound².

use super::Observer;
use crate::sim::World;

/// Tolerance on the backstop depth (rounding: the backstop settles every pushed grain to
/// the depth against the true closest point, at the step's end).
pub const DEPTH_SLACK: f64 = 1e-9;

/// The speed no sub-grain may exceed in a scene (module docs): 10 (A ω + √(2 g H)).
pub fn speed_bound(world: &World) -> f64 {
    let d = &world.drive;
    let sc = &world.scene;
    10.0 * (d.amplitude * d.omega + (2.0 * sc.model.gravity * sc.container.height).sqrt())
}

/// What the checks saw over the steps observed.
#[derive(Clone, Debug, PartialEq)]
pub struct Stress {
    pub steps: u64,
    /// Some position or velocity was not finite.
    pub non_finite: bool,
    /// Smallest signed distance of a sub-grain centre to the base (negative: inside).
    pub deepest: f64,
    /// Steps after which some centre was deeper than the backstop depth + [`DEPTH_SLACK`].
    pub too_deep_steps: u64,
    /// Largest |spacing − r_g| of neighbouring sub-grains of one grain.
    pub spacing_error: f64,
    /// Largest sub-grain speed |V + ω × a|.
    pub max_speed: f64,
    /// Largest kinetic energy per unit mass of one grain, and of the whole system.
    pub max_ke_per_mass: f64,
    pub max_total_ke: f64,
    /// The bound of [`speed_bound`] and how many steps exceeded it.
    pub speed_bound: f64,
    pub too_fast_steps: u64,
    /// Step and grain of the first violation, if any.
    pub first_violation: Option<(u64, usize, &'static str)>,
    backstop_depth: f64,
}

impl Stress {
    pub fn new(world: &World) -> Self {
        Stress {
            steps: 0,
            non_finite: false,
            deepest: f64::INFINITY,
            too_deep_steps: 0,
            spacing_error: 0.0,
            max_speed: 0.0,
            max_ke_per_mass: 0.0,
            max_total_ke: 0.0,
            speed_bound: speed_bound(world),
            too_fast_steps: 0,
            first_violation: None,
            backstop_depth: world.model.wall_backstop,
        }
    }

    /// True if no check failed.
    pub fn ok(&self) -> bool {
        self.first_violation.is_none()
    }

    fn violation(&mut self, step: u64, grain: usize, what: &'static str) {
        self.first_violation.get_or_insert((step, grain, what));
    }
}

impl Observer for Stress {
    fn observe(&mut self, w: &World) {
        let (g, s) = (&w.grains, &w.subs);
        let base_y = w.drive_now().y;
        let reach = w.profile.reach(w.model.wall_range, w.model.r_g) + w.model.r_g;
        let r_g = w.model.r_g;
        let mut deep = false;
        let mut fast = false;
        let mut total = 0.0;
        for gi in 0..g.len() {
            let vals = [g.x[gi], g.y[gi], g.theta[gi], g.vx[gi], g.vy[gi], g.omega[gi]];
            if !vals.iter().all(|v| v.is_finite()) {
                if !self.non_finite {
                    self.violation(w.step, gi, "non-finite state");
                }
                self.non_finite = true;
                continue;
            }
            let n = g.n[gi] as usize;
            let f = g.first[gi] as usize;
            let (sn, cs) = crate::sim::trig::sin_cos(g.theta[gi]);
            for k in f..f + n {
                let a = s.arm[k];
                let (rx, ry) = if n == 1 { (0.0, 0.0) } else { (a * cs, a * sn) };
                let (x, y) = (g.x[gi] + rx, g.y[gi] + ry);
                if y - base_y < reach {
                    let d = w.profile.signed_distance(x, y - base_y).s;
                    if d < self.deepest {
                        self.deepest = d;
                    }
                    if d < -self.backstop_depth - DEPTH_SLACK {
                        deep = true;
                        self.violation(w.step, gi, "centre below the backstop depth");
                    }
                }
                let (vx, vy) = (g.vx[gi] - g.omega[gi] * ry, g.vy[gi] + g.omega[gi] * rx);
                let v = (vx * vx + vy * vy).sqrt();
                if v > self.max_speed {
                    self.max_speed = v;
                }
                if v > self.speed_bound {
                    fast = true;
                    self.violation(w.step, gi, "sub-grain faster than the speed bound");
                }
            }
            for k in f + 1..f + n {
                let d = ((s.x[k] - s.x[k - 1]).powi(2) + (s.y[k] - s.y[k - 1]).powi(2)).sqrt();
                let e = (d - r_g).abs();
                if e > self.spacing_error {
                    self.spacing_error = e;
                }
                if e > 1e-9 {
                    self.violation(w.step, gi, "sub-grain spacing off r_g");
                }
            }
            let inertia = if g.inv_inertia[gi] > 0.0 { 1.0 / g.inv_inertia[gi] } else { 0.0 };
            let ke = 0.5 * g.mass[gi] * (g.vx[gi].powi(2) + g.vy[gi].powi(2)) + 0.5 * inertia * g.omega[gi].powi(2);
            total += ke;
            let per_mass = ke / g.mass[gi];
            if per_mass > self.max_ke_per_mass {
                self.max_ke_per_mass = per_mass;
            }
        }
        if total > self.max_total_ke {
            self.max_total_ke = total;
        }
        self.too_deep_steps += deep as u64;
        self.too_fast_steps += fast as u64;
        self.steps += 1;
    }
}

/// One entry of the stress matrix.
#[derive(Clone, Debug)]
pub struct StressCase {
    pub name: String,
    pub scene: crate::scene::Scene,
}

/// The stress matrix (docs/RELIABILITY.md), each case running `duration` time units with
/// the whole of it measured after a transient of a tenth:
/// - 600 sub-grains of each species (600 monomers, 300 dimers, 200 trimers) and mixed
///   (198 + 99 + 68), at A_d = 0, 0.75, 1.5 and 3, default integrator and dt;
/// - tall piles: the mixture in a box of width Λ = 5 (4 teeth), at A_d = 0.75 and 3;
/// - each integrator at its refusal bound `Scene::max_dt()`, mixture, A_d = 0.75, 1.5, 3.
pub fn stress_matrix(duration: f64) -> Vec<StressCase> {
    use crate::scene::{IntegratorKind, Scene, Species};
    let sets: [(&str, &[(usize, usize)]); 4] = [
        ("monomers", &[(1, 600)]),
        ("dimers", &[(2, 300)]),
        ("trimers", &[(3, 200)]),
        ("mixed", &[(1, 198), (2, 99), (3, 68)]),
    ];
    let scene = |set: &[(usize, usize)], amplitude: f64| {
        let mut s = Scene::load("table1-5-mono-di").expect("preset");
        s.species = set.iter().map(|&(n, count)| Species { n, count }).collect();
        s.drive.amplitude = amplitude;
        s.run.duration = duration;
        s.run.transient = None;
        s
    };
    let mut out = Vec::new();
    for (name, set) in sets {
        for a in [0.0, 0.75, 1.5, 3.0] {
            let mut s = scene(set, a);
            s.name = format!("{name}-600-a{a}");
            out.push(StressCase { name: s.name.clone(), scene: s });
        }
    }
    for a in [0.75, 3.0] {
        let mut s = scene(sets[3].1, a);
        s.container.width = 5.0;
        s.base.teeth = 4;
        s.name = format!("tall-mixed-600-lambda5-a{a}");
        out.push(StressCase { name: s.name.clone(), scene: s });
    }
    for integrator in [IntegratorKind::Verlet, IntegratorKind::VerletEc, IntegratorKind::Gear5] {
        for a in [0.75, 1.5, 3.0] {
            let mut s = scene(sets[3].1, a);
            s.run.integrator = integrator;
            s.run.dt = s.max_dt();
            s.name = format!("mixed-600-a{a}-{}-dt{:.4}", integrator.name(), s.run.dt);
            out.push(StressCase { name: s.name.clone(), scene: s });
        }
    }
    out
}

/// Run a scene with the stress checks after every step. A blow-up is returned as the error
/// (the checks up to it are lost with it: a blow-up fails the case anyway).
pub fn run_stressed(scene: &crate::scene::Scene) -> crate::Result<(Stress, crate::run::Finished)> {
    let mut stress = super::OnFirst::new(Stress::new, false);
    let done = crate::run::simulate(scene, &mut [&mut stress], |_, _| {})?;
    Ok((stress.inner.expect("observed"), done))
}
