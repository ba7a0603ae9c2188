//! Text on a frame: embedded-graphics' Latin-1 bitmap fonts drawn into the tiny-skia pixmap,
//! on translucent panels so that it reads over water and land alike.

use super::palette::{PAPER, Swatch};
use embedded_graphics::mono_font::iso_8859_1::{FONT_6X10, FONT_7X13, FONT_9X15, FONT_10X20};
use embedded_graphics::mono_font::{MonoFont, MonoTextStyle};
use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::*;
use embedded_graphics::text::{Baseline, Text};
use tiny_skia::{Paint, Pixmap, Rect, Transform};

/// The pixmap as an embedded-graphics target: each pixel drawn is set opaque.
struct Canvas<'a>(&'a mut Pixmap);

impl OriginDimensions for Canvas<'_> {
    fn size(&self) -> Size {
        Size::new(self.0.width(), self.0.height())
    }
}

impl DrawTarget for Canvas<'_> {
    type Color = Rgb888;
    type Error = std::convert::Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb888>>>(&mut self, pixels: I) -> Result<(), Self::Error> {
        let (w, h) = (self.0.width(), self.0.height());
        let data = self.0.data_mut();
        for Pixel(p, c) in pixels {
            if let (Ok(x), Ok(y)) = (u32::try_from(p.x), u32::try_from(p.y))
                && x < w
                && y < h
            {
                let i = (y as usize * w as usize + x as usize) * 4;
                data[i..i + 4].copy_from_slice(&[c.r(), c.g(), c.b(), 255]);
            }
        }
        Ok(())
    }
}

/// A font sized for a frame of `width × height` pixels.
#[derive(Clone, Copy)]
pub struct Font(&'static MonoFont<'static>);

impl Font {
    pub fn for_frame(width: u32, height: u32) -> Font {
        let side = width.min(height);
        Font(match side {
            0..360 => &FONT_6X10,
            360..720 => &FONT_7X13,
            720..1200 => &FONT_9X15,
            _ => &FONT_10X20,
        })
    }

    /// Width and height of `text` in pixels (one line).
    pub fn size(self, text: &str) -> (f32, f32) {
        let n = text.chars().count() as u32;
        let c = self.0.character_size;
        let w = n * c.width + n.saturating_sub(1) * self.0.character_spacing;
        (w as f32, c.height as f32)
    }

    /// Height of a line of text with its leading, pixels.
    pub fn line(self) -> f32 {
        self.0.character_size.height as f32 + 2.0
    }

    /// Draws `text` with its top-left corner at (`x`, `y`).
    pub fn draw(self, pix: &mut Pixmap, x: f32, y: f32, text: &str, colour: Swatch) {
        let [r, g, b] = colour.rgb;
        let style = MonoTextStyle::new(self.0, Rgb888::new(r, g, b));
        let at = Point::new(x.round() as i32, y.round() as i32);
        // Drawing into the canvas cannot fail (its error type is `Infallible`).
        let _ = Text::with_baseline(text, at, style, Baseline::Top).draw(&mut Canvas(pix));
    }

    /// Draws `lines`, each in its colour, on a panel whose top-left corner is (`x`, `y`)
    /// (moved inside the frame where it would leave it); returns the panel's size.
    pub fn panel(self, pix: &mut Pixmap, x: f32, y: f32, lines: &[(&str, Swatch)]) -> (f32, f32) {
        let pad = 3.0;
        let w = lines.iter().map(|(t, _)| self.size(t).0).fold(0.0, f32::max) + 2.0 * pad;
        let h = lines.len() as f32 * self.line() + 2.0 * pad - 2.0;
        let x = x.clamp(0.0, (pix.width() as f32 - w).max(0.0));
        let y = y.clamp(0.0, (pix.height() as f32 - h).max(0.0));
        shade(pix, x, y, w, h);
        for (k, (text, colour)) in lines.iter().enumerate() {
            self.draw(pix, x + pad, y + pad + k as f32 * self.line(), text, *colour);
        }
        (w, h)
    }
}

/// A translucent paper-coloured rectangle.
pub fn shade(pix: &mut Pixmap, x: f32, y: f32, w: f32, h: f32) {
    if let Some(rect) = Rect::from_xywh(x, y, w, h) {
        let mut paint = Paint::default();
        let [r, g, b] = PAPER.rgb;
        paint.set_color_rgba8(r, g, b, 210);
        pix.fill_rect(rect, &paint, Transform::identity(), None);
    }
}
