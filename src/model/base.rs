//! The vibrated sawtooth base: profile geometry, contacts of a sub-grain with the virtual
//! wall, the fixed tip grains, and the vertical drive.
//!
//! Geometry in the base frame (the base moves rigidly by y_b(t) = A sin(ωt + φ)): the box of
//! width Λ holds N_s teeth of width w = Λ/N_s. Tooth k rises from the valley V_k = (k w, 0)
//! to the tip T_k = (k w + a_s w, h_s) and falls to V_{k+1}. With a_s = 0 the rising face is
//! vertical and the falling face is the 45° slope of the paper's default. `reversed` mirrors
//! the profile in x.
//!
//! Contacts (see docs/MODEL.md, "base"): a sub-grain in the air touches every face whose
//! interior its centre projects onto at a distance s < R, and a tip (convex vertex) when its
//! centre lies in the tip's normal cone within R: each such contact acts like the paper's
//! mirror monomer, with a repulsion k m (R − s) along the face normal. A centre that has gone
//! past the surface (signed distance s < 0) is pushed out along the direction to the true
//! closest point of the profile with the overlap R − s, so that no sub-grain can leak.

use serde::{Deserialize, Serialize};

/// The sawtooth profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaseParams {
    /// Number of teeth N_s across the box (default 16).
    pub teeth: usize,
    /// Tooth height h_s (default 1.25). h_s = 0 is a flat base.
    pub tooth_height: f64,
    /// Asymmetry a_s: width of the rising part of a tooth over the tooth width, in [0, 1)
    /// (default 0: a vertical rising face).
    pub asymmetry: f64,
    /// Mirror the teeth in x (default false).
    pub reversed: bool,
    /// Put a fixed grain, moving with the base, at every tooth tip (default true; ignored on
    /// a flat base).
    pub tip_grains: bool,
}

impl Default for BaseParams {
    fn default() -> Self {
        Self { teeth: 16, tooth_height: 1.25, asymmetry: 0.0, reversed: false, tip_grains: true }
    }
}

/// The vertical sinusoidal drive of the base.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveParams {
    /// Displacement amplitude A_d (default 0.75).
    pub amplitude: f64,
    /// Frequency in Hz, converted with the paper's time unit. Give either this or `omega`;
    /// with neither, 69 Hz (ω = 2.813), the paper's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Angular frequency in inverse simulation time units. Give either this or
    /// `frequency_hz`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// Phase φ of the drive at t = 0 (default 0).
    pub phase: f64,
}

impl Default for DriveParams {
    fn default() -> Self {
        Self { amplitude: 0.75, frequency_hz: None, omega: None, phase: 0.0 }
    }
}

impl DriveParams {
    /// ω in simulation units.
    pub fn omega(&self) -> f64 {
        match (self.omega, self.frequency_hz) {
            (Some(w), _) => w,
            (None, Some(f)) => crate::units::omega_from_hz(f),
            (None, None) => crate::units::omega_from_hz(69.0),
        }
    }
}

/// The drive at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveState {
    /// Base displacement y_b.
    pub y: f64,
    /// Base velocity.
    pub v: f64,
}

/// Drive evaluated by time: y_b(t) = A sin(ωt + φ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    pub amplitude: f64,
    pub omega: f64,
    pub phase: f64,
}

impl Drive {
    pub fn new(p: &DriveParams) -> Self {
        Self { amplitude: p.amplitude, omega: p.omega(), phase: p.phase }
    }

    #[inline]
    pub fn at(&self, t: f64) -> DriveState {
        let (s, c) = (self.omega * t + self.phase).sin_cos();
        DriveState { y: self.amplitude * s, v: self.amplitude * self.omega * c }
    }
}

/// A line segment of the profile in the base frame with its outward (air-side) normal.
#[derive(Clone, Copy, Debug)]
struct Face {
    x0: f64,
    y0: f64,
    ex: f64,
    ey: f64,
    len: f64,
}

impl Face {
    fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len = (dx * dx + dy * dy).sqrt();
        Self { x0, y0, ex: dx / len, ey: dy / len, len }
    }
    /// Outward normal: the tangent turned by +90° (air lies to the left of the direction of
    /// travel, which runs in +x along the profile).
    fn normal(&self) -> (f64, f64) {
        (-self.ey, self.ex)
    }
}

/// The profile, precomputed for contact queries.
#[derive(Clone, Debug)]
pub struct Profile {
    /// Box width Λ.
    pub width: f64,
    /// Tooth width w = Λ / N_s.
    pub tooth_width: f64,
    pub height: f64,
    pub asymmetry: f64,
    pub reversed: bool,
    pub tip_grains: bool,
    /// Faces of tooth 0 in its own frame: rising (V_0 → T_0) and falling (T_0 → V_1).
    rise: Face,
    fall: Face,
}

/// One contact of a sub-grain with the base: unit normal (lab orientation, pointing from the
/// base into the air), signed distance s of the centre along it, and whether it is the
/// tip vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseContact {
    pub nx: f64,
    pub ny: f64,
    pub s: f64,
    pub tip: Option<i64>,
    /// Which feature: 4 k + (0 rising face, 1 falling face, 2 tip vertex) of tooth k (0 on
    /// a flat base); the key of the contact's memory across steps.
    pub feature: i64,
}

impl Profile {
    pub fn new(p: &BaseParams, width: f64) -> Self {
        let w = width / p.teeth as f64;
        let h = p.tooth_height;
        let xt = p.asymmetry * w;
        Self {
            width,
            tooth_width: w,
            height: h,
            asymmetry: p.asymmetry,
            reversed: p.reversed,
            tip_grains: p.tip_grains && h > 0.0,
            rise: Face::new(0.0, 0.0, xt, h),
            fall: Face::new(xt, h, w, 0.0),
        }
    }

    pub fn is_flat(&self) -> bool {
        self.height == 0.0
    }

    /// x of the tip of tooth k (lab orientation, unwrapped).
    pub fn tip_x(&self, k: i64) -> f64 {
        let x = (k as f64 + self.asymmetry) * self.tooth_width;
        if self.reversed { -x } else { x }
    }

    /// Index of the cell containing x: cells run from one tip to the next, cell k between
    /// tip k and tip k+1 (in the mirrored frame when reversed, so that index still increases
    /// with x).
    pub fn cell_of(&self, x: f64) -> i64 {
        if self.is_flat() {
            return super::floor(x / self.tooth_width) as i64;
        }
        let xm = if self.reversed { -x } else { x };
        let k = super::floor((xm / self.tooth_width) - self.asymmetry) as i64;
        if self.reversed { -k - 1 } else { k }
    }

    /// An interval of x, slightly inside cell c, in which [`Profile::cell_of`] is certainly c
    /// (its ends are moved in by far more than the rounding of x / w), for cheap tests that
    /// a grain stayed in its cell.
    pub fn cell_interior(&self, c: i64) -> (f64, f64) {
        let w = self.tooth_width;
        let (lo, hi) = if self.is_flat() {
            (c as f64, c as f64 + 1.0)
        } else if self.reversed {
            (c as f64 - self.asymmetry, c as f64 + 1.0 - self.asymmetry)
        } else {
            (c as f64 + self.asymmetry, c as f64 + 1.0 + self.asymmetry)
        };
        let eps = 1e-9 * (1.0 + (c as f64).abs());
        ((lo + eps) * w, (hi - eps) * w)
    }

    /// Height of the profile above the base's reference line at x (the solid lies below).
    pub fn surface(&self, x: f64) -> f64 {
        if self.is_flat() {
            return 0.0;
        }
        self.surface_at(self.local(x).1)
    }

    /// Height of the surface at position u ∈ [0, w) inside a tooth (mirrored frame), as
    /// [`Profile::local`] gives it.
    #[inline]
    fn surface_at(&self, u: f64) -> f64 {
        let w = self.tooth_width;
        let xt = self.asymmetry * w;
        if u < xt { self.height * u / xt } else { self.height * (w - u) / (w - xt) }
    }

    /// Highest point a sub-grain centre can have and still touch the base or a tip grain,
    /// in the base frame.
    pub fn reach(&self, wall_range: f64, r_g: f64) -> f64 {
        self.height + if self.tip_grains { wall_range.max(r_g) } else { wall_range }
    }

    /// Signed distance of the point (x, y) (base frame) to the profile: positive in the air,
    /// negative inside the solid; with the unit normal pointing into the air at the closest
    /// point, and the closest point's tip index if it is a tip.
    pub fn signed_distance(&self, x: f64, y: f64) -> BaseContact {
        if self.is_flat() {
            return BaseContact { nx: 0.0, ny: 1.0, s: y, tip: None, feature: 0 };
        }
        let (k0, u) = self.local(x);
        let inside = y < self.surface_at(u);
        let mut best = BaseContact { nx: 0.0, ny: 1.0, s: f64::INFINITY, tip: None, feature: 0 };
        for dk in -1..=1 {
            let off = dk as f64 * self.tooth_width;
            for (face, is_rise) in [(&self.rise, true), (&self.fall, false)] {
                let (px, py) = (u - off - face.x0, y - face.y0);
                let tau = (px * face.ex + py * face.ey).clamp(0.0, face.len);
                let (cx, cy) = (face.x0 + tau * face.ex, face.y0 + tau * face.ey);
                let (dx, dy) = (u - off - cx, y - cy);
                let d = (dx * dx + dy * dy).sqrt();
                if d < best.s {
                    let at_tip = if is_rise { tau >= face.len } else { tau <= 0.0 };
                    let (nx, ny) = if d > 1e-12 {
                        let sgn = if inside { -1.0 } else { 1.0 };
                        (sgn * dx / d, sgn * dy / d)
                    } else {
                        face.normal()
                    };
                    let k = k0 + dk;
                    let feature = 4 * k + if at_tip { 2 } else if is_rise { 0 } else { 1 };
                    best = BaseContact { nx, ny, s: d, tip: at_tip.then_some(k), feature };
                }
            }
        }
        if inside {
            best.s = -best.s;
        }
        self.to_lab(best)
    }

    /// Calls `f` with every contact of a sub-grain centre at (x, y) (base frame) with the
    /// virtual wall of range `range` (see the module docs).
    #[inline]
    pub fn for_each_contact(&self, x: f64, y: f64, range: f64, f: impl FnMut(BaseContact)) {
        self.contacts_of(x, y, range, false, f);
    }

    /// [`Profile::for_each_contact`], looking at all three teeth around x when `all_teeth`
    /// (for the test that the near ones suffice).
    #[inline(always)]
    fn contacts_of(&self, x: f64, y: f64, range: f64, all_teeth: bool, mut f: impl FnMut(BaseContact)) {
        if self.is_flat() {
            if y < range {
                f(BaseContact { nx: 0.0, ny: 1.0, s: y, tip: None, feature: 0 });
            }
            return;
        }
        if y >= self.height + range {
            return;
        }
        let (k0, u) = self.local(x);
        // No point above the teeth's tops is inside the solid: the surface test, a division,
        // is skipped there (with a margin far above the surface's rounding, so that every
        // point it could place inside is still tested).
        if y < self.height * (1.0 + 1e-12) && y < self.surface_at(u) {
            f(self.signed_distance(x, y));
            return;
        }
        // A tooth's faces and tip lie within its own [0, w) of u, so every contact with the
        // tooth before (after) is at least u (w − u) away: that tooth is looked at only when
        // this is under `range`, with a margin far above the rounding of u and of the
        // distances, so that every contact the test of all three teeth finds is still found,
        // in the same order.
        let near = range + 1e-9 * (1.0 + self.tooth_width);
        let first = if all_teeth || u < near { -1 } else { 0 };
        let last = if all_teeth || self.tooth_width - u < near { 1 } else { 0 };
        for dk in first..=last {
            let off = dk as f64 * self.tooth_width;
            let (ux, uy) = (u - off, y);
            // Faces.
            let mut beyond_rise = false;
            let mut before_fall = false;
            for (face, is_rise) in [(&self.rise, true), (&self.fall, false)] {
                let (px, py) = (ux - face.x0, uy - face.y0);
                let tau = px * face.ex + py * face.ey;
                if is_rise {
                    beyond_rise = tau > face.len;
                } else {
                    before_fall = tau < 0.0;
                }
                if tau < 0.0 || tau > face.len {
                    continue;
                }
                let (nx, ny) = face.normal();
                let s = px * nx + py * ny;
                if (0.0..range).contains(&s) {
                    let feature = 4 * (k0 + dk) + if is_rise { 0 } else { 1 };
                    f(self.to_lab(BaseContact { nx, ny, s, tip: None, feature }));
                }
            }
            // The tip T_{k0+dk}, a convex vertex: only in its normal cone.
            if beyond_rise && before_fall {
                let (dx, dy) = (ux - self.fall.x0, uy - self.fall.y0);
                let d2 = dx * dx + dy * dy;
                if d2 < range * range {
                    let d = d2.sqrt();
                    let k = k0 + dk;
                    f(self.to_lab(BaseContact { nx: dx / d, ny: dy / d, s: d, tip: Some(k), feature: 4 * k + 2 }));
                }
            }
        }
    }

    /// Tooth index and position u ∈ [0, w) inside the tooth, in the mirrored frame.
    #[inline]
    fn local(&self, x: f64) -> (i64, f64) {
        let xm = if self.reversed { -x } else { x };
        let w = self.tooth_width;
        let k = super::floor(xm / w);
        (k as i64, xm - k * w)
    }

    #[inline]
    fn to_lab(&self, mut c: BaseContact) -> BaseContact {
        if self.reversed {
            c.nx = -c.nx;
        }
        c
    }

    /// Tip positions (base frame) of the teeth whose tip lies within `r` of x, in lab
    /// orientation: calls `f(k, x_tip)` for each.
    #[inline]
    pub fn for_each_tip_near(&self, x: f64, r: f64, mut f: impl FnMut(i64, f64)) {
        let w = self.tooth_width;
        let a = self.asymmetry;
        let xm = if self.reversed { -x } else { x };
        let k_lo = super::ceil((xm - r) / w - a) as i64;
        let k_hi = super::floor((xm + r) / w - a) as i64;
        for k in k_lo..=k_hi {
            f(k, self.tip_x(k));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn paper() -> Profile {
        Profile::new(&BaseParams::default(), 20.0)
    }

    /// Looking only at the teeth within range of a point finds the contacts (and their
    /// order, bits and features) that looking at all three teeth around it finds: random
    /// points near and on the profile, both orientations, upright and slanted rising faces,
    /// the wall's and a tip grain's range, and points right at a tooth's edges.
    #[test]
    fn the_near_teeth_give_every_contact() {
        let mut rng = crate::sim::rng::SplitMix64::new(11);
        let key = |c: &BaseContact| (c.nx.to_bits(), c.ny.to_bits(), c.s.to_bits(), c.tip, c.feature);
        let mut found = 0;
        for (reversed, asymmetry) in [(false, 0.0), (true, 0.0), (false, 0.3), (true, 0.6)] {
            let p = Profile::new(&BaseParams { reversed, asymmetry, ..BaseParams::default() }, 20.0);
            let w = p.tooth_width;
            for i in 0..200_000 {
                let x = if i % 10 == 0 {
                    // At a tooth edge, give or take a few ulp and the range.
                    let k = (rng.uniform() * 16.0).floor() - 8.0;
                    k * w + [-0.4, 0.0, 0.4][i % 3] + (rng.uniform() - 0.5) * 1e-14
                } else {
                    (rng.uniform() - 0.5) * 20.0
                };
                let y = rng.uniform() * (p.height + 0.6) - 0.1;
                for range in [0.2, 0.4] {
                    let (mut near, mut all) = (Vec::new(), Vec::new());
                    p.contacts_of(x, y, range, false, |c| near.push(key(&c)));
                    p.contacts_of(x, y, range, true, |c| all.push(key(&c)));
                    assert_eq!(near, all, "x {x}, y {y}, range {range}, reversed {reversed}, asymmetry {asymmetry}");
                    found += near.len();
                }
            }
        }
        assert!(found > 100_000, "only {found} contacts tested");
    }

    #[test]
    fn default_teeth_are_right_isosceles() {
        let p = paper();
        assert_relative_eq!(p.tooth_width, 1.25);
        assert_relative_eq!(p.surface(0.0), 1.25);
        assert_relative_eq!(p.surface(0.625), 0.625);
        assert_relative_eq!(p.surface(1.2499999), 0.0, epsilon = 1e-6);
        assert_relative_eq!(p.tip_x(3), 3.75);
    }

    #[test]
    fn signed_distance_on_the_slope_and_the_vertical_face() {
        let p = paper();
        // Above the middle of the 45° slope by 0.3 along its normal (1,1)/√2.
        let (x, y) = (0.625 + 0.3 / 2f64.sqrt(), 0.625 + 0.3 / 2f64.sqrt());
        let c = p.signed_distance(x, y);
        assert_relative_eq!(c.s, 0.3, epsilon = 1e-12);
        assert_relative_eq!(c.nx, 1.0 / 2f64.sqrt(), epsilon = 1e-12);
        // Left of the vertical face of tooth 1 (x = 1.25), low down.
        let c = p.signed_distance(1.25 - 0.1, 0.9);
        // The slope of tooth 0 is at height 0.1 there: the slope (distance ≈ 0.566) loses to
        // the vertical face at 0.1.
        assert_relative_eq!(c.s, 0.1, epsilon = 1e-12);
        assert_relative_eq!(c.nx, -1.0, epsilon = 1e-12);
        // Inside the solid, just under the slope.
        let c = p.signed_distance(0.625, 0.6);
        assert!(c.s < 0.0);
        assert_relative_eq!(c.s, -0.025 / 2f64.sqrt(), epsilon = 1e-12);
        assert!(c.nx > 0.0 && c.ny > 0.0, "pushed out through the slope");
    }

    #[test]
    fn corner_gives_two_face_contacts_and_tip_one_vertex_contact() {
        let p = paper();
        // In the valley at x = 1.25: 0.1 left of the vertical face, 0.25 above the floor.
        let mut n = 0;
        p.for_each_contact(1.15, 0.25, 0.4, |c| {
            n += 1;
            assert!(c.s >= 0.0 && c.s < 0.4);
            assert!(c.tip.is_none());
        });
        assert_eq!(n, 2);
        // Straight above a tip: only the vertex (the rising face is vertical, the slope's
        // projection is before its start).
        let mut got = vec![];
        p.for_each_contact(1.25 - 0.05, 1.25 + 0.3, 0.4, |c| got.push(c));
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].tip, Some(1));
        // Far above: nothing.
        p.for_each_contact(0.3, 3.0, 0.4, |_| panic!("contact far above"));
    }

    #[test]
    fn contact_distance_agrees_with_signed_distance_in_the_air() {
        // The smallest contact distance is the true closest-point distance, on a grid.
        for p in [
            paper(),
            Profile::new(&BaseParams { asymmetry: 0.3, ..Default::default() }, 20.0),
            Profile::new(&BaseParams { reversed: true, ..Default::default() }, 20.0),
        ] {
            for i in 0..400 {
                for j in 0..40 {
                    let (x, y) = (-2.5 + i as f64 * 0.0123, j as f64 * 0.041);
                    let sd = p.signed_distance(x, y);
                    let mut min = f64::INFINITY;
                    p.for_each_contact(x, y, 0.4, |c| min = min.min(c.s));
                    if sd.s >= 0.0 && sd.s < 0.4 {
                        assert_relative_eq!(min, sd.s, epsilon = 1e-12);
                    } else if sd.s >= 0.4 {
                        assert_eq!(min, f64::INFINITY);
                    } else {
                        assert_relative_eq!(min, sd.s, epsilon = 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn reversed_profile_is_the_mirror_image() {
        let a = paper();
        let b = Profile::new(&BaseParams { reversed: true, ..Default::default() }, 20.0);
        for i in 0..200 {
            let x = i as f64 * 0.1 - 10.0;
            assert_relative_eq!(a.surface(x), b.surface(-x), epsilon = 1e-12);
            let (ca, cb) = (a.signed_distance(x, 0.9), b.signed_distance(-x, 0.9));
            assert_relative_eq!(ca.s, cb.s, epsilon = 1e-12);
            assert_relative_eq!(ca.nx, -cb.nx, epsilon = 1e-12);
        }
        assert_eq!(a.cell_of(0.1), 0);
        assert_eq!(b.cell_of(-0.1), -1);
        assert_eq!(b.cell_of(0.1), 0);
        assert_eq!(a.cell_of(-0.1), -1);
    }

    #[test]
    fn cell_interiors_lie_in_their_cells() {
        for p in [
            paper(),
            Profile::new(&BaseParams { asymmetry: 0.3, ..Default::default() }, 20.0),
            Profile::new(&BaseParams { asymmetry: 0.3, reversed: true, ..Default::default() }, 20.0),
            Profile::new(&BaseParams { tooth_height: 0.0, ..Default::default() }, 20.0),
        ] {
            for i in 0..20_000 {
                let x = -5000.0 + i as f64 * 0.5123;
                let c = p.cell_of(x);
                let (lo, hi) = p.cell_interior(c);
                assert!(lo < hi && hi - lo > 0.99 * p.tooth_width);
                for v in [lo, hi, 0.5 * (lo + hi)] {
                    assert_eq!(p.cell_of(v), c, "x = {v}");
                }
                // Just outside the interior is within 1e-8 w of the cell's end.
                assert!(p.cell_of(lo - 1e-6 * p.tooth_width) == c || p.cell_of(lo - 1e-6 * p.tooth_width) == c - 1);
            }
        }
    }

    #[test]
    fn tips_near() {
        let p = paper();
        let mut ks = vec![];
        p.for_each_tip_near(1.3, 0.4, |k, x| ks.push((k, x)));
        assert_eq!(ks, vec![(1, 1.25)]);
    }
}
