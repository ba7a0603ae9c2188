//! `rgb_array` frames: a top-down view centred on the ASV, drawn with tiny-skia.
//!
//! Land is sand-coloured, water blue, banks brown; static obstacles are dark grey discs, target
//! ships red hulls, the ASV a blue hull pointing along its heading with its recent track behind
//! it. Only the part of the river near the ASV is drawn, so a frame costs the same on any reach.

use crate::error::{Error, Result};
use crate::geom::{Vec2, unit};
use crate::task::Task;
use tiny_skia::{Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Stroke, Transform};

struct View {
    centre: Vec2,
    scale: f64,
    width: f64,
    height: f64,
}

impl View {
    fn px(&self, p: Vec2) -> (f32, f32) {
        (
            ((p.x - self.centre.x) * self.scale + self.width / 2.0) as f32,
            (self.height / 2.0 - (p.y - self.centre.y) * self.scale) as f32,
        )
    }
}

fn paint(r: u8, g: u8, b: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(r, g, b, 255);
    p.anti_alias = true;
    p
}

fn polyline<'a>(view: &View, pts: impl IntoIterator<Item = &'a Vec2>) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    for (k, p) in pts.into_iter().enumerate() {
        let (x, y) = view.px(*p);
        if k == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
    }
    pb.finish()
}

/// A hull outline: a pointed shape of length `2 radius` along heading `psi`.
fn hull(view: &View, p: Vec2, psi: f64, radius: f64, min_px: f64) -> Option<tiny_skia::Path> {
    let r = radius.max(min_px / view.scale);
    let (f, s) = (unit(psi), unit(psi + std::f64::consts::FRAC_PI_2));
    let pts = [
        p + f * r,
        p + f * (0.2 * r) + s * (0.5 * r),
        p - f * r + s * (0.45 * r),
        p - f * r - s * (0.45 * r),
        p + f * (0.2 * r) - s * (0.5 * r),
    ];
    let mut pb = PathBuilder::new();
    for (k, q) in pts.iter().enumerate() {
        let (x, y) = view.px(*q);
        if k == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
    }
    pb.close();
    pb.finish()
}

/// Checks a frame size (pixels) and view (metres across), returning the size as `u32`s.
pub fn check(width: i64, height: i64, view_m: f64) -> Result<(u32, u32)> {
    if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
        return Err(Error::invalid(
            "render_size",
            format!("({width}, {height})"),
            "width and height must be 16 to 4096 pixels",
        ));
    }
    if !(view_m.is_finite() && view_m > 1.0 && view_m <= 1e6) {
        return Err(Error::invalid(
            "render_view_m",
            view_m,
            "must be a finite number of metres greater than 1 and at most 10^6",
        ));
    }
    Ok((width as u32, height as u32))
}

/// Renders the task's current state as `height × width` RGB bytes, `view` metres across.
pub fn render(task: &Task, width: u32, height: u32, view_m: f64) -> Result<Vec<u8>> {
    check(width.into(), height.into(), view_m)?;
    let world = task.world();
    let river = world.river();
    let asv = world.asv();
    let p = asv.state.position();
    let view = View {
        centre: p,
        scale: width as f64 / view_m,
        width: width as f64,
        height: height as f64,
    };
    let mut pix = Pixmap::new(width, height).ok_or_else(|| Error::invalid("render size", width, "cannot allocate"))?;
    pix.fill(Color::from_rgba8(214, 200, 160, 255));

    // The stretch of river that can be on screen.
    let reach = view_m * (1.0 + height as f64 / width as f64);
    let s = river.frame(p).s;
    let st = river.stations();
    let lo = st.partition_point(|&x| x < s - reach).saturating_sub(1);
    let hi = (st.partition_point(|&x| x <= s + reach) + 1).min(st.len());
    let (lw, rw) = river.bank_window(s - reach, s + reach);
    let (left, right) = (&river.left_bank()[lw], &river.right_bank()[rw]);
    let ident = Transform::identity();
    if let Some(water) = polyline(&view, left.iter().chain(right.iter().rev())) {
        pix.fill_path(&water, &paint(150, 196, 230), FillRule::Winding, ident, None);
    }
    let bank = Stroke {
        width: 2.5,
        line_cap: LineCap::Round,
        ..Stroke::default()
    };
    for b in [left, right] {
        if let Some(path) = polyline(&view, b.iter()) {
            pix.stroke_path(&path, &paint(120, 80, 40), &bank, ident, None);
        }
    }
    if let Some(c) = polyline(&view, river.centreline()[lo..hi].iter()) {
        pix.stroke_path(
            &c,
            &paint(120, 150, 175),
            &Stroke {
                width: 1.0,
                ..Stroke::default()
            },
            ident,
            None,
        );
    }
    for o in world.obstacles() {
        let (x, y) = view.px(o.position);
        if let Some(c) = PathBuilder::from_circle(x, y, ((o.radius * view.scale) as f32).max(2.0)) {
            pix.fill_path(&c, &paint(60, 60, 60), FillRule::Winding, ident, None);
        }
    }
    for (_, t) in world.present_targets() {
        if let Some(h) = hull(
            &view,
            t.vessel.state.position(),
            t.vessel.state.psi,
            t.vessel.radius,
            5.0,
        ) {
            pix.fill_path(&h, &paint(200, 40, 40), FillRule::Winding, ident, None);
        }
    }
    if let Some(trail) = polyline(&view, task.trail()) {
        pix.stroke_path(
            &trail,
            &paint(30, 80, 200),
            &Stroke {
                width: 1.5,
                ..Stroke::default()
            },
            ident,
            None,
        );
    }
    if let Some(h) = hull(&view, p, asv.state.psi, asv.radius, 7.0) {
        pix.fill_path(&h, &paint(20, 60, 220), FillRule::Winding, ident, None);
        pix.stroke_path(
            &h,
            &paint(255, 255, 255),
            &Stroke {
                width: 1.0,
                ..Stroke::default()
            },
            ident,
            None,
        );
    }
    let mut rgb = Vec::with_capacity((width * height * 3) as usize);
    for px in pix.data().chunks_exact(4) {
        rgb.extend_from_slice(&px[..3]);
    }
    Ok(rgb)
}
