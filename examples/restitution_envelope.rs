//! Envelope of the wall-restitution error over impact speeds 0.2..1.7, per dt, for an
//! integrator (default verlet_ec): the restitution bound at the default dt (issue 3).
//!
//! cargo run --release --example restitution_envelope -- [verlet|verlet_ec|gear5]

use grain_ratchet::analysis::single_grain::{self as sg, Pose};
use grain_ratchet::scene::IntegratorKind;
use oracle::params::{Contact, DragFrame, Env};

fn main() {
    let integrator = match std::env::args().nth(1).as_deref() {
        Some("verlet") => IntegratorKind::Verlet,
        Some("gear5") => IntegratorKind::Gear5,
        _ => IntegratorKind::VerletEc,
    };
    let s = sg::flat_scene(1, 0.0, integrator, 0.001);
    let m = &s.model;
    let c = Contact { k: m.k, gamma: m.gamma, gamma_s: m.gamma_s, range: m.wall_range, m: m.mass };
    let e = Env { g: m.gravity, drag: m.drag, drag_frame: DragFrame::Lab };
    for dt in [0.001, 0.002, 0.004, 0.005, 0.006, 0.00625, 0.0065, 0.007, 0.008, 0.01, 0.0125, 0.016, 0.02] {
        let (mut worst, mut at) = (0.0f64, 0.0);
        for i in 0..61 {
            let v = 0.2 + i as f64 * 0.025;
            let exact = oracle::contact::wall_head_on(&c, &e, 1.0, v, true).expect("oracle").restitution;
            let got = sg::wall_bounce(Pose::Monomer, integrator, dt, v, 0.0).expect("bounce").restitution;
            if (got - exact).abs() > worst {
                worst = (got - exact).abs();
                at = v;
            }
        }
        println!(
            "{} dt {dt}: worst restitution error over v_in 0.2..1.7: {worst:.2e} (at v_in {at:.3}); /dt = {:.3}, /dt² = {:.2}",
            integrator.name(),
            worst / dt,
            worst / dt / dt
        );
    }
}
