//! `rgb_array` frames: a top-down view centred on the ASV, drawn with tiny-skia, that explains
//! itself. Land, water, banks and the centreline; static obstacles with the ring inside which the
//! ASV is in a near miss; target ships coloured by their duty towards the ASV (must give way,
//! stands on, none yet); the rangefinder's rays when the observation has them; each decided
//! encounter labelled with its type, its rule and how it stands (the duty while it runs, kept or
//! broken once judged); the ASV's track and hull; a clock, the speed and the heading, a scale
//! bar and a legend. The colours are [`palette`]'s, shared with the Python figures. Only the part
//! of the river near the ASV is drawn, so a frame costs the same on any reach.

pub mod palette;
mod text;

use crate::colreg::{Duty, Encounter, EncounterRecord};
use crate::error::{Error, Result};
use crate::geom::{Vec2, unit};
use crate::task::{MultiTask, Task, TaskConfig};
use crate::world::{EndReason, World};
use palette::Swatch;
use std::collections::VecDeque;
use text::Font;
use tiny_skia::{FillRule, LineCap, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform};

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

fn paint(colour: Swatch) -> Paint<'static> {
    let mut p = Paint::default();
    let [r, g, b] = colour.rgb;
    p.set_color_rgba8(r, g, b, 255);
    p.anti_alias = true;
    p
}

fn stroke(width: f32) -> Stroke {
    Stroke {
        width,
        line_cap: LineCap::Round,
        ..Stroke::default()
    }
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

/// What a frame is drawn from: a world seen from one agent's side (the ASV's in a single-agent
/// task), with that agent's recent track, the step count and how its part ended.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    pub world: &'a World,
    pub config: &'a TaskConfig,
    /// The agent the frame is centred on and whose encounters it labels (0 the ASV, `i + 1`
    /// target ship `i`).
    pub own: usize,
    pub trail: &'a VecDeque<Vec2>,
    pub steps: u32,
    pub end: Option<EndReason>,
}

/// Renders the task's current state as `height × width` RGB bytes, `view_m` metres across.
pub fn render(task: &Task, width: u32, height: u32, view_m: f64) -> Result<Vec<u8>> {
    render_scene(
        &Scene {
            world: task.world(),
            config: task.config(),
            own: 0,
            trail: task.trail(),
            steps: task.steps(),
            end: task.end_reason(),
        },
        width,
        height,
        view_m,
    )
}

/// Renders agent `a` of a multi-agent task (by the index of [`MultiTask::agents`]) as
/// [`render`] renders the ASV.
pub fn render_agent(task: &MultiTask, a: usize, width: u32, height: u32, view_m: f64) -> Result<Vec<u8>> {
    let (own, trail) = task.trail(a)?;
    render_scene(
        &Scene {
            world: task.world(),
            config: task.config(),
            own,
            trail,
            steps: task.steps(),
            end: task.end_reason(a),
        },
        width,
        height,
        view_m,
    )
}

/// Renders `scene` as `height × width` RGB bytes, `view_m` metres across: centred on its agent,
/// every other vessel drawn as a ship coloured by its duty towards that agent.
pub fn render_scene(scene: &Scene<'_>, width: u32, height: u32, view_m: f64) -> Result<Vec<u8>> {
    check(width.into(), height.into(), view_m)?;
    let world = scene.world;
    let view = View {
        centre: world.vessel(scene.own).state.position(),
        scale: width as f64 / view_m,
        width: width as f64,
        height: height as f64,
    };
    let mut pix = Pixmap::new(width, height).ok_or_else(|| Error::invalid("render size", width, "cannot allocate"))?;
    let font = Font::for_frame(width, height);
    river(&mut pix, &view, world, view_m);
    things(&mut pix, &view, scene);
    rays(&mut pix, &view, scene);
    asv(&mut pix, &view, scene);
    labels(&mut pix, &view, scene, font);
    clock(&mut pix, scene, font);
    scale_bar(&mut pix, &view, font);
    if width >= 320 && height >= 240 {
        legend(&mut pix, scene.config.rays > 0, font);
    }
    let mut rgb = Vec::with_capacity((width * height * 3) as usize);
    for px in pix.data().chunks_exact(4) {
        rgb.extend_from_slice(&px[..3]);
    }
    Ok(rgb)
}

/// Land, the water between the banks, the banks and the centreline near the ASV.
fn river(pix: &mut Pixmap, view: &View, world: &World, view_m: f64) {
    let [r, g, b] = palette::LAND.rgb;
    pix.fill(tiny_skia::Color::from_rgba8(r, g, b, 255));
    let river = world.river();
    // The stretch of river that can be on screen.
    let reach = view_m * (1.0 + view.height / view.width);
    let s = river.frame(view.centre).s;
    let st = river.stations();
    let lo = st.partition_point(|&x| x < s - reach).saturating_sub(1);
    let hi = (st.partition_point(|&x| x <= s + reach) + 1).min(st.len());
    let (lw, rw) = river.bank_window(s - reach, s + reach);
    let (left, right) = (&river.left_bank()[lw], &river.right_bank()[rw]);
    let ident = Transform::identity();
    if let Some(water) = polyline(view, left.iter().chain(right.iter().rev())) {
        pix.fill_path(&water, &paint(palette::WATER), FillRule::Winding, ident, None);
    }
    for bank in [left, right] {
        if let Some(path) = polyline(view, bank.iter()) {
            pix.stroke_path(&path, &paint(palette::BANK), &stroke(2.5), ident, None);
        }
    }
    if let Some(c) = polyline(view, river.centreline()[lo..hi].iter()) {
        pix.stroke_path(&c, &paint(palette::CENTRELINE), &stroke(1.0), ident, None);
    }
}

/// The colour of a target ship with `duty` towards the ASV.
fn duty_colour(duty: Duty) -> Swatch {
    match duty {
        Duty::GiveWay => palette::GIVE_WAY,
        Duty::StandOn => palette::STAND_ON,
        Duty::None => palette::NO_DUTY,
    }
}

/// The static obstacles with their near-miss rings, and the other ships on the reach.
fn things(pix: &mut Pixmap, view: &View, scene: &Scene<'_>) {
    let (world, own) = (scene.world, scene.own);
    let ident = Transform::identity();
    let d_0 = world.planner_params().d_0;
    let asv_radius = world.vessel(own).radius;
    let mut ring = stroke(1.0);
    ring.dash = StrokeDash::new(vec![4.0, 3.0], 0.0);
    let n = world.obstacles().len();
    for o in world.obstacles() {
        let (x, y) = view.px(o.position);
        let near = ((o.radius + asv_radius + d_0) * view.scale) as f32;
        if let Some(c) = PathBuilder::from_circle(x, y, near.max(3.0)) {
            pix.stroke_path(&c, &paint(palette::NEAR_MISS), &ring, ident, None);
        }
        if let Some(c) = PathBuilder::from_circle(x, y, ((o.radius * view.scale) as f32).max(2.0)) {
            pix.fill_path(&c, &paint(palette::OBSTACLE), FillRule::Winding, ident, None);
        }
    }
    let records = world.records_of(own);
    for (k, record) in records.iter().enumerate().skip(n) {
        let Some(v) = world.thing_of(own, k).vessel().filter(|&v| !world.gone(v)) else {
            continue;
        };
        let vessel = world.vessel(v);
        let state = vessel.state;
        if let Some(h) = hull(view, state.position(), state.psi, vessel.radius, 5.0) {
            pix.fill_path(
                &h,
                &paint(duty_colour(record.other_duty())),
                FillRule::Winding,
                ident,
                None,
            );
        }
    }
    if records.len() == n {
        // A scripted ship keeps no records: every other ship is drawn with no duty.
        for v in world.others_present(own) {
            if let Some(h) = hull(view, v.state.position(), v.state.psi, v.radius, 5.0) {
                pix.fill_path(&h, &paint(duty_colour(Duty::None)), FillRule::Winding, ident, None);
            }
        }
    }
}

/// The rangefinder's rays from the ASV to what each hits, as the next observation reads them.
fn rays(pix: &mut Pixmap, view: &View, scene: &Scene<'_>) {
    let finder = scene.config.rangefinder();
    if finder.count == 0 {
        return;
    }
    let world = scene.world;
    let st = world.vessel(scene.own).state;
    let p = st.position();
    let circles: Vec<(Vec2, f64)> = world
        .obstacles()
        .iter()
        .map(|o| (o.position, o.radius))
        .chain(world.others_present(scene.own).map(|v| (v.state.position(), v.radius)))
        .collect();
    let mut distances = vec![0.0; finder.count];
    finder.scan(world.river(), p, st.psi, &circles, &mut distances);
    let ident = Transform::identity();
    for (i, d) in distances.iter().enumerate() {
        let end = p + unit(st.psi + finder.bearing(i)) * *d;
        if let Some(line) = polyline(view, [p, end].iter()) {
            pix.stroke_path(&line, &paint(palette::RAY), &stroke(1.0), ident, None);
        }
        if *d < finder.range {
            let (x, y) = view.px(end);
            if let Some(c) = PathBuilder::from_circle(x, y, 2.0) {
                pix.fill_path(&c, &paint(palette::RAY), FillRule::Winding, ident, None);
            }
        }
    }
}

/// The agent's recent track and its hull.
fn asv(pix: &mut Pixmap, view: &View, scene: &Scene<'_>) {
    let ident = Transform::identity();
    if let Some(trail) = polyline(view, scene.trail) {
        pix.stroke_path(&trail, &paint(palette::TRACK), &stroke(1.5), ident, None);
    }
    let asv = scene.world.vessel(scene.own);
    if let Some(h) = hull(view, asv.state.position(), asv.state.psi, asv.radius, 7.0) {
        pix.fill_path(&h, &paint(palette::ASV), FillRule::Winding, ident, None);
        pix.stroke_path(&h, &paint(palette::PAPER), &stroke(1.0), ident, None);
    }
}

/// The rule that judges an encounter of `kind`, if one does.
fn rule_of(kind: Encounter, record: &EncounterRecord) -> Option<&'static str> {
    match kind {
        Encounter::HeadOn => Some("R14"),
        Encounter::Overtaking => Some("R13"),
        Encounter::Overtaken => Some("R17"),
        Encounter::Crossing => Some("R15"),
        Encounter::Static => record.starboard_blocked.then_some("R2(b)"),
    }
}

/// How a decided encounter stands, in words and colour: the ASV's duty while it runs, the
/// verdict once judged (`None` for one no rule judges).
pub fn encounter_label(record: &EncounterRecord, d_0: f64) -> Option<(String, Swatch)> {
    record.decided_at?;
    let kind = record.encounter_type();
    let rule = rule_of(kind, record)?;
    if record.complete() {
        let v = record.verdicts(d_0);
        let verdict = v.rules().into_iter().flatten().next();
        return Some(match verdict {
            Some(true) => (format!("{} {rule} kept", kind.name()), palette::KEPT),
            Some(false) => (format!("{} {rule} broken", kind.name()), palette::BROKEN),
            None => (format!("{} {rule} no risk", kind.name()), palette::INK),
        });
    }
    let duty = if kind == Encounter::Static {
        "pass either side"
    } else if record.stand_on_role() {
        "stand on"
    } else {
        "give way"
    };
    let acted = match record.action_side {
        Some(side) => format!(", acted {}", side.name()),
        None => String::new(),
    };
    Some((format!("{} {rule}: {duty}{acted}", kind.name()), palette::INK))
}

/// A label beside each obstacle or ship whose encounter is decided.
fn labels(pix: &mut Pixmap, view: &View, scene: &Scene<'_>, font: Font) {
    let world = scene.world;
    let d_0 = world.planner_params().d_0;
    for (thing, record) in world.things_of(scene.own).zip(world.records_of(scene.own)) {
        let position = match thing.vessel() {
            None => world.obstacles()[thing.index()].position,
            Some(k) if !world.gone(k) => world.vessel(k).state.position(),
            Some(_) => continue,
        };
        let (x, y) = view.px(position);
        if !(0.0..view.width as f32).contains(&x) || !(0.0..view.height as f32).contains(&y) {
            continue;
        }
        if let Some((text, colour)) = encounter_label(record, d_0) {
            font.panel(pix, x + 10.0, y - 10.0 - font.line(), &[(&text, colour)]);
        }
    }
}

/// The clock, the step, the ASV's speed over ground and compass heading, and how the episode
/// ended once it has.
fn clock(pix: &mut Pixmap, scene: &Scene<'_>, font: Font) {
    let world = scene.world;
    let heading = (90.0 - world.vessel(scene.own).state.psi.to_degrees()).rem_euclid(360.0);
    let first = format!("t {:.0} s  step {}", world.time(), scene.steps);
    let second = format!("{:.1} m/s  heading {heading:03.0}°", world.velocity(scene.own).length());
    let mut lines = vec![(first.as_str(), palette::INK), (second.as_str(), palette::INK)];
    let ended = scene.end.map(|end| format!("ended: {}", end.name()));
    if let Some(text) = &ended {
        let colour = if text.ends_with("end-of-reach") {
            palette::KEPT
        } else {
            palette::BROKEN
        };
        lines.push((text.as_str(), colour));
    }
    font.panel(pix, 4.0, 4.0, &lines);
}

/// A scale bar of a round length about a fifth of the frame, bottom right.
fn scale_bar(pix: &mut Pixmap, view: &View, font: Font) {
    let target = view.width / view.scale / 5.0;
    let decade = 10f64.powf(target.log10().floor());
    let metres = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * decade)
        .rfind(|m| *m <= target)
        .unwrap_or(decade);
    let px = (metres * view.scale) as f32;
    let label = format!("{metres:.0} m");
    let (tw, th) = font.size(&label);
    let (w, h) = (px.max(tw) + 8.0, th + 12.0);
    let x = view.width as f32 - w - 4.0;
    let y = view.height as f32 - h - 4.0;
    text::shade(pix, x, y, w, h);
    let (x0, y0) = (x + (w - px) / 2.0, y + h - 4.0);
    let mut pb = PathBuilder::new();
    pb.move_to(x0, y0 - 4.0);
    pb.line_to(x0, y0);
    pb.line_to(x0 + px, y0);
    pb.line_to(x0 + px, y0 - 4.0);
    if let Some(path) = pb.finish() {
        pix.stroke_path(&path, &paint(palette::INK), &stroke(1.5), Transform::identity(), None);
    }
    font.draw(pix, x + (w - tw) / 2.0, y + 2.0, &label, palette::INK);
}

/// What each colour marks, bottom left.
fn legend(pix: &mut Pixmap, with_rays: bool, font: Font) {
    let entries: Vec<(Swatch, &str)> = [
        (palette::ASV, "ASV and its track"),
        (palette::GIVE_WAY, "ship that must give way"),
        (palette::STAND_ON, "ship that stands on"),
        (palette::NO_DUTY, "ship, no duty yet"),
        (palette::OBSTACLE, "obstacle, near-miss ring"),
    ]
    .into_iter()
    .chain(with_rays.then_some((palette::RAY, "rangefinder ray")))
    .collect();
    let line = font.line();
    let key = line - 4.0;
    let w = entries.iter().map(|(_, t)| font.size(t).0).fold(0.0, f32::max) + key + 10.0;
    let h = entries.len() as f32 * line + 4.0;
    let (x, y) = (4.0, pix.height() as f32 - h - 4.0);
    text::shade(pix, x, y, w, h);
    for (k, (colour, name)) in entries.iter().enumerate() {
        let top = y + 3.0 + k as f32 * line;
        if let Some(rect) = tiny_skia::Rect::from_xywh(x + 3.0, top, key, key) {
            pix.fill_rect(rect, &paint(*colour), Transform::identity(), None);
        }
        font.draw(pix, x + key + 7.0, top, name, palette::INK);
    }
}
