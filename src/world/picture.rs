//! Drawing the fridge as a PNG: the shelves, the objects already there and the planned
//! placements coloured by category, each labelled (its name inside it, or a number whose name
//! the legend's key gives when the name does not fit), and a legend whose swatches look like
//! the objects they explain, with the objects that did not fit. Owns its own tiny 5 × 7 bitmap
//! font, so no font files or extra crates are needed. Every drawing primitive clips to the
//! image, so no input (objects outside the fridge, odd sizes, long names, unknown ids) can make
//! it panic.

use std::path::Path;

use image::{Rgb, RgbImage};

use crate::fridge::{Category, Home, Layout, ObjectId};

use super::{Placement, Rect, World};

/// Pixels of the square the fridge is drawn in: the layout's extent, scaled to fit it.
const SCALE: f64 = 600.0;
const MARGIN: i64 = 40;
const LEGEND_WIDTH: i64 = 340;
/// Width of the whole picture: margin, fridge, margin, legend.
pub const WIDTH: u32 = (MARGIN + SCALE as i64 + MARGIN + LEGEND_WIDTH) as u32;
/// Height of the whole picture: margin, fridge, margin.
pub const HEIGHT: u32 = (MARGIN + SCALE as i64 + MARGIN) as u32;
const LEGEND_X: i64 = MARGIN + SCALE as i64 + MARGIN;

/// Pixel coordinates are clamped to this range, so arithmetic on them cannot overflow.
const PX_LIMIT: f64 = 1.0e6;

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const BLACK: Rgb<u8> = Rgb([0, 0, 0]);
const DARK: Rgb<u8> = Rgb([60, 60, 60]);
const INTERIOR: Rgb<u8> = Rgb([244, 244, 244]);
const SPLIT: Rgb<u8> = Rgb([130, 130, 130]);
/// The colour of objects the catalog does not know.
const NEUTRAL: Rgb<u8> = Rgb([170, 170, 170]);

const WALL_THICKNESS: i64 = 3;
const FLOOR_THICKNESS: i64 = 4;
const DASH_ON: i64 = 8;
const DASH_OFF: i64 = 6;
const SPLIT_THICKNESS: i64 = 2;
/// Space between an object's edge and its label.
const LABEL_PAD: i64 = 6;
/// The one size of every label on the fridge (the font at 1×, so that most names fit inside
/// their object); the legend's text is at [`TEXT_SCALE`].
const LABEL_SCALE: i64 = 1;
const TEXT_SCALE: i64 = 2;
const SWATCH: i64 = 20;
/// The style swatches are wider: a stripe of each category's colour.
const STYLE_SWATCH: i64 = 40;
/// Space around a number drawn on its white tag.
const TAG_PAD: i64 = 2;
const LEGEND_ROW: i64 = 28;
const LEGEND_GAP: i64 = 16;
const LIST_INDENT: i64 = 12;

/// Category colours in the taxonomy's order (Okabe–Ito, chosen to stay distinct for
/// colour-blind viewers, then lighter and darker tones of them), repeating past the last.
const PALETTE: [Rgb<u8>; 14] = [
    Rgb([230, 159, 0]),
    Rgb([0, 158, 115]),
    Rgb([86, 180, 233]),
    Rgb([240, 228, 66]),
    Rgb([204, 121, 167]),
    Rgb([0, 114, 178]),
    Rgb([213, 94, 0]),
    Rgb([150, 200, 120]),
    Rgb([180, 140, 90]),
    Rgb([120, 120, 200]),
    Rgb([250, 160, 160]),
    Rgb([120, 210, 210]),
    Rgb([200, 170, 230]),
    Rgb([160, 160, 60]),
];

fn category_colour(c: Category) -> Rgb<u8> {
    PALETTE[c.index() % PALETTE.len()]
}

/// How an object is drawn: already standing in the fridge, or placed by the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Style {
    Before,
    Planned,
}

impl Style {
    /// The fill for an object of colour `c`: the colour itself, or a lighter tint if planned.
    fn fill(self, c: Rgb<u8>) -> Rgb<u8> {
        match self {
            Style::Before => c,
            Style::Planned => Rgb(c.0.map(|v| v + (255 - v) / 2)),
        }
    }

    fn outline(self) -> (Rgb<u8>, i64) {
        match self {
            Style::Before => (DARK, 2),
            Style::Planned => (BLACK, 4),
        }
    }
}

/// Renders the fridge: `before`'s shelves and objects, the `planned` placements on top and a
/// legend listing the `unplaced` objects.
pub fn render(home: &Home, before: &World, planned: &[Placement], unplaced: &[ObjectId]) -> RgbImage {
    let mut img = RgbImage::from_pixel(WIDTH, HEIGHT, WHITE);
    let view = View::of(&before.fridge);
    draw_fridge(&mut img, &view, &before.fridge);
    let drawn: Vec<(&Placement, Style)> =
        (before.placed.iter().map(|p| (p, Style::Before))).chain(planned.iter().map(|p| (p, Style::Planned))).collect();
    for &(p, style) in &drawn {
        draw_box(&mut img, view.rect_box(&p.rect), object_colour(home, p.object), style);
    }
    // Labels after every box, so that no box covers a number drawn above its neighbour.
    let mut key: Vec<String> = Vec::new();
    for &(p, _) in &drawn {
        let b = view.rect_box(&p.rect);
        let name = object_name(home, p.object);
        if let Label::Keyed(n) = draw_label(&mut img, b, name, key.len() + 1) {
            key.push(format!("{n} {name}"));
        }
    }
    let names: Vec<String> = unplaced.iter().map(|&id| object_name(home, id).to_string()).collect();
    draw_legend(&mut img, home, &key, &names);
    img
}

/// Writes `img` to `path` as a PNG.
pub fn save_png(path: &Path, img: &RgbImage) -> Result<(), String> {
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| format!("cannot write the picture to {}: {e}", path.display()))
}

// ---- catalog look-ups that tolerate unknown ids ----

fn object_name(home: &Home, id: ObjectId) -> &str {
    if (id.0 as usize) < home.catalog.len() { home.name(id) } else { "?" }
}

fn object_colour(home: &Home, id: ObjectId) -> Rgb<u8> {
    if (id.0 as usize) < home.catalog.len() { category_colour(home.category(id)) } else { NEUTRAL }
}

// ---- geometry: fridge units to pixels ----

/// A pixel box, half-open: columns `x0..x1`, rows `y0..y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PxBox {
    x0: i64,
    y0: i64,
    x1: i64,
    y1: i64,
}

impl PxBox {
    fn new(x: i64, y: i64, w: i64, h: i64) -> PxBox {
        PxBox { x0: x, y0: y, x1: x + w, y1: y + h }
    }

    fn width(&self) -> i64 {
        self.x1 - self.x0
    }

    fn height(&self) -> i64 {
        self.y1 - self.y0
    }

    fn grow(&self, by: i64) -> PxBox {
        PxBox { x0: self.x0 - by, y0: self.y0 - by, x1: self.x1 + by, y1: self.y1 + by }
    }
}

/// How the layout's frame maps to pixels: its extent scaled to fit the drawing square, the
/// extent's left edge at the margin and its top at the top margin.
struct View {
    scale: f64,
    left: f64,
    top: f64,
}

impl View {
    fn of(layout: &Layout) -> View {
        let (left, floor, right, top) = layout.extent();
        View { scale: SCALE / (right - left).max(top - floor).max(f64::MIN_POSITIVE), left, top }
    }

    /// A length in layout units as pixels, clamped (NaN becomes 0).
    fn px(&self, v: f64) -> i64 {
        (v * self.scale).round().clamp(-PX_LIMIT, PX_LIMIT) as i64
    }

    fn column(&self, x: f64) -> i64 {
        MARGIN + self.px(x - self.left)
    }

    /// The image row of height `y` (y points up in the fridge, rows point down).
    fn row(&self, y: f64) -> i64 {
        MARGIN + self.px(self.top) - self.px(y)
    }

    /// The pixel box of a rectangle in layout units; negative sizes are normalised.
    fn rect_box(&self, r: &Rect) -> PxBox {
        let (xa, xb) = (self.column(r.x), self.column(r.x + r.w));
        let (ya, yb) = (self.row(r.y), self.row(r.y + r.h));
        PxBox { x0: xa.min(xb), y0: ya.min(yb), x1: xa.max(xb), y1: ya.max(yb) }
    }
}

// ---- drawing primitives, all clipped to the image ----

fn fill(img: &mut RgbImage, b: PxBox, colour: Rgb<u8>) {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let (x0, x1) = (b.x0.clamp(0, w), b.x1.clamp(0, w));
    let (y0, y1) = (b.y0.clamp(0, h), b.y1.clamp(0, h));
    for y in y0..y1 {
        for x in x0..x1 {
            img.put_pixel(x as u32, y as u32, colour);
        }
    }
}

/// A frame `thickness` pixels wide just inside `b`.
fn frame(img: &mut RgbImage, b: PxBox, thickness: i64, colour: Rgb<u8>) {
    let t = thickness.min(b.width()).min(b.height()).max(0);
    fill(img, PxBox { y1: b.y0 + t, ..b }, colour);
    fill(img, PxBox { y0: b.y1 - t, ..b }, colour);
    fill(img, PxBox { x1: b.x0 + t, ..b }, colour);
    fill(img, PxBox { x0: b.x1 - t, ..b }, colour);
}

/// A dashed vertical line `thickness` wide, centred on column `x`, from row `top` to `bottom`.
fn dashed_vline(img: &mut RgbImage, x: i64, top: i64, bottom: i64, thickness: i64, colour: Rgb<u8>) {
    let (top, bottom) = (top.min(bottom), top.max(bottom).min(img.height() as i64));
    let period = DASH_ON + DASH_OFF;
    let first = top.max(-period);
    let mut y = first - (first - top).rem_euclid(period);
    while y < bottom {
        let dash = PxBox::new(x - thickness / 2, y, thickness, DASH_ON.min(bottom - y));
        fill(img, PxBox { y0: dash.y0.max(top), ..dash }, colour);
        y += period;
    }
}

/// An object's rectangle (or a legend swatch) in the given style.
fn draw_box(img: &mut RgbImage, b: PxBox, colour: Rgb<u8>, style: Style) {
    fill(img, b, style.fill(colour));
    let (edge, thickness) = style.outline();
    frame(img, b, thickness, edge);
}

// ---- the fridge and its objects ----

/// The layout's inside, each place's floor, and a dashed line where two places meet side by side.
fn draw_fridge(img: &mut RgbImage, view: &View, layout: &Layout) {
    let (left, floor, right, top) = layout.extent();
    let inside = view.rect_box(&Rect { x: left, y: floor, w: right - left, h: top - floor });
    fill(img, inside, INTERIOR);
    for l in layout.places() {
        let p = layout.place(l);
        let neighbour = layout.places().map(|m| layout.place(m)).find(|q| {
            (q.left - p.right).abs() < 1e-9 && (q.floor - p.floor).abs() < 1e-9 && (q.top() - p.top()).abs() < 1e-9
        });
        if neighbour.is_some() {
            dashed_vline(img, view.column(p.right), view.row(p.top()), view.row(p.floor), SPLIT_THICKNESS, SPLIT);
        }
        let y = view.row(p.floor);
        let (x0, x1) = (view.column(p.left), view.column(p.right));
        fill(img, PxBox { x0, x1, y0: y, y1: y + FLOOR_THICKNESS }, DARK);
    }
    frame(img, inside.grow(WALL_THICKNESS), WALL_THICKNESS, DARK);
}

/// How an object was labelled: its name inside it, or the number `n` the key explains.
#[derive(Clone, Debug, PartialEq)]
enum Label {
    Inside(Vec<String>),
    Keyed(usize),
}

/// Labels the object in `b`: its name inside, top-left and word-wrapped, where it fits, else
/// the number `next` on a white tag (inside the object if the tag fits there, else just above
/// it), so that no object is left without a label.
fn draw_label(img: &mut RgbImage, b: PxBox, name: &str, next: usize) -> Label {
    let inner = b.grow(-LABEL_PAD);
    if let Some(lines) = fit_label(name, inner.width(), inner.height()) {
        for (i, line) in lines.iter().enumerate() {
            draw_text(img, inner.x0, inner.y0 + i as i64 * line_height(LABEL_SCALE), line, LABEL_SCALE, BLACK);
        }
        return Label::Inside(lines);
    }
    let number = next.to_string();
    let (w, h) = (text_width(&number, LABEL_SCALE) + 2 * TAG_PAD, GLYPH_HEIGHT * LABEL_SCALE + 2 * TAG_PAD);
    let inside = w + 2 <= b.width() && h + 2 <= b.height();
    let tag = if inside {
        PxBox::new(b.x0 + (b.width() - w) / 2, b.y0 + 2, w, h)
    } else {
        PxBox::new(b.x0 + (b.width() - w) / 2, b.y0 - h - 1, w, h)
    };
    fill(img, tag, WHITE);
    frame(img, tag, 1, BLACK);
    draw_text(img, tag.x0 + TAG_PAD, tag.y0 + TAG_PAD, &number, LABEL_SCALE, BLACK);
    Label::Keyed(next)
}

/// `name` wrapped at spaces to fit a `w` × `h` pixel area at the label size, if it does.
fn fit_label(name: &str, w: i64, h: i64) -> Option<Vec<String>> {
    if name.trim().is_empty() || w <= 0 || h <= 0 {
        return None;
    }
    let lines = wrap(name, chars_that_fit(w, LABEL_SCALE))?;
    let height = lines.len() as i64 * line_height(LABEL_SCALE) - LINE_GAP * LABEL_SCALE;
    (height <= h).then_some(lines)
}

/// Greedy word wrap to lines of at most `max_chars` characters; `None` if a word is longer.
fn wrap(text: &str, max_chars: usize) -> Option<Vec<String>> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        let len = word.chars().count();
        if len > max_chars {
            return None;
        }
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + len <= max_chars => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    Some(lines)
}

// ---- the legend ----

fn draw_legend(img: &mut RgbImage, home: &Home, key: &[String], unplaced: &[String]) {
    let mut y = MARGIN;
    for c in home.categories() {
        draw_box(img, PxBox::new(LEGEND_X, y, SWATCH, SWATCH), category_colour(c), Style::Before);
        legend_text(img, LEGEND_X + SWATCH, y, home.category_name(c));
        y += LEGEND_ROW;
    }
    y += LEGEND_GAP;
    let colours: Vec<Rgb<u8>> = home.categories().map(category_colour).collect();
    for (style, text) in [(Style::Before, "already there"), (Style::Planned, "planned")] {
        draw_style_swatch(img, PxBox::new(LEGEND_X, y, STYLE_SWATCH, SWATCH), &colours, style);
        legend_text(img, LEGEND_X + STYLE_SWATCH, y, text);
        y += LEGEND_ROW;
    }
    y += LEGEND_GAP;
    if !key.is_empty() {
        y = draw_list(img, y, "key:", key) + LEGEND_GAP;
    }
    if unplaced.is_empty() {
        draw_text(img, LEGEND_X, y, "every object fits", TEXT_SCALE, BLACK);
    } else {
        draw_list(img, y, "did not fit:", unplaced);
    }
}

/// A legend row's words, beside its swatch ending at `x`, centred on the swatch's row `y`.
fn legend_text(img: &mut RgbImage, x: i64, y: i64, text: &str) {
    draw_text(img, x + 10, y + (SWATCH - GLYPH_HEIGHT * TEXT_SCALE) / 2, text, TEXT_SCALE, BLACK);
}

/// A swatch for a style that looks like the objects drawn in it: a stripe of each category's
/// colour, filled and outlined as the style fills and outlines an object.
fn draw_style_swatch(img: &mut RgbImage, b: PxBox, colours: &[Rgb<u8>], style: Style) {
    let n = colours.len().max(1) as i64;
    for (i, &c) in colours.iter().enumerate() {
        let i = i as i64;
        fill(img, PxBox { x0: b.x0 + b.width() * i / n, x1: b.x0 + b.width() * (i + 1) / n, ..b }, style.fill(c));
    }
    let (edge, thickness) = style.outline();
    frame(img, b, thickness, edge);
}

/// `title` and the `items` after it from row `y`, as many to a line as the legend is wide; when
/// they run past the bottom of the picture the last line counts the rest. The row after it.
fn draw_list(img: &mut RgbImage, y: i64, title: &str, items: &[String]) -> i64 {
    draw_text(img, LEGEND_X, y, title, TEXT_SCALE, BLACK);
    let step = line_height(TEXT_SCALE);
    let lines = pack(items, chars_that_fit(LEGEND_WIDTH - LIST_INDENT - MARGIN / 2, TEXT_SCALE));
    let first = y + step;
    let room = ((img.height() as i64 - MARGIN / 2 - first + LINE_GAP * TEXT_SCALE) / step).max(0) as usize;
    let shown = if lines.len() <= room { lines.len() } else { room.saturating_sub(1) };
    for (i, (line, _)) in lines.iter().take(shown).enumerate() {
        draw_text(img, LEGEND_X + LIST_INDENT, first + i as i64 * step, line, TEXT_SCALE, BLACK);
    }
    if shown < lines.len() && room > 0 {
        let rest: usize = lines[shown..].iter().map(|(_, n)| n).sum();
        let more = format!("(+{rest} more)");
        draw_text(img, LEGEND_X + LIST_INDENT, first + shown as i64 * step, &more, TEXT_SCALE, BLACK);
    }
    first + shown.max(1) as i64 * step
}

/// The items in lines of at most `max_chars` characters, two spaces between items on a line
/// (an item longer than a line has one of its own), each line with how many items it holds.
fn pack(items: &[String], max_chars: usize) -> Vec<(String, usize)> {
    let mut lines: Vec<(String, usize)> = Vec::new();
    for item in items {
        match lines.last_mut() {
            Some((line, n)) if line.chars().count() + 2 + item.chars().count() <= max_chars => {
                line.push_str("  ");
                line.push_str(item);
                *n += 1;
            }
            _ => lines.push((item.clone(), 1)),
        }
    }
    lines
}

// ---- the built-in bitmap font ----

const GLYPH_WIDTH: i64 = 5;
const GLYPH_HEIGHT: i64 = 7;
/// Blank columns between characters and blank rows between lines, before scaling.
const CHAR_GAP: i64 = 1;
const LINE_GAP: i64 = 3;

/// One glyph: seven rows top to bottom, the low five bits of each a row, bit 4 the leftmost.
type Glyph = [u8; 7];

/// Every character with a glyph of its own (besides the blank space); letters of either case
/// share one glyph.
#[cfg(test)]
const SUPPORTED: &str = "abcdefghijklmnopqrstuvwxyz0123456789:,.-()'/×+";

/// Drawn for any character the font lacks: a hollow box.
const PLACEHOLDER: Glyph = [0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111];

fn glyph(c: char) -> Glyph {
    letter_glyph(c.to_ascii_lowercase())
        .or_else(|| digit_glyph(c))
        .or_else(|| punctuation_glyph(c))
        .unwrap_or(PLACEHOLDER)
}

fn letter_glyph(c: char) -> Option<Glyph> {
    Some(match c {
        'a' => [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001],
        'b' => [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110],
        'c' => [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110],
        'd' => [0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11110],
        'e' => [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111],
        'f' => [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000],
        'g' => [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111],
        'h' => [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001],
        'i' => [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110],
        'j' => [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100],
        'k' => [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001],
        'l' => [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111],
        'm' => [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001],
        'n' => [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001],
        'o' => [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110],
        'p' => [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000],
        'q' => [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101],
        'r' => [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001],
        's' => [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110],
        't' => [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100],
        'u' => [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110],
        'v' => [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100],
        'w' => [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010],
        'x' => [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001],
        'y' => [0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00100],
        'z' => [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111],
        _ => return None,
    })
}

fn digit_glyph(c: char) -> Option<Glyph> {
    Some(match c {
        '0' => [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110],
        '1' => [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110],
        '2' => [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111],
        '3' => [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110],
        '4' => [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010],
        '5' => [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110],
        '6' => [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110],
        '7' => [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000],
        '8' => [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110],
        '9' => [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100],
        _ => return None,
    })
}

fn punctuation_glyph(c: char) -> Option<Glyph> {
    Some(match c {
        ' ' => [0; 7],
        ':' => [0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000],
        ',' => [0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000],
        '.' => [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100],
        '-' => [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000],
        '(' => [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010],
        ')' => [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000],
        '\'' => [0b00100, 0b00100, 0b01000, 0b00000, 0b00000, 0b00000, 0b00000],
        '/' => [0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000],
        '×' => [0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b00000],
        '+' => [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000],
        _ => return None,
    })
}

/// How wide `text` is drawn at `scale`, in pixels.
fn text_width(text: &str, scale: i64) -> i64 {
    (text.chars().count() as i64 * advance(scale) - CHAR_GAP * scale).max(0)
}

fn advance(scale: i64) -> i64 {
    (GLYPH_WIDTH + CHAR_GAP) * scale
}

fn line_height(scale: i64) -> i64 {
    (GLYPH_HEIGHT + LINE_GAP) * scale
}

/// How many characters fit on a line `w` pixels wide.
fn chars_that_fit(w: i64, scale: i64) -> usize {
    ((w + CHAR_GAP * scale) / advance(scale)).max(0) as usize
}

fn draw_glyph(img: &mut RgbImage, x: i64, y: i64, g: Glyph, scale: i64, colour: Rgb<u8>) {
    for (r, bits) in g.iter().enumerate() {
        for col in 0..GLYPH_WIDTH {
            if bits & (1 << (GLYPH_WIDTH - 1 - col)) != 0 {
                fill(img, PxBox::new(x + col * scale, y + r as i64 * scale, scale, scale), colour);
            }
        }
    }
}

/// Writes one line of text with its top-left corner at (`x`, `y`); clipped at the image edge.
fn draw_text(img: &mut RgbImage, x: i64, y: i64, text: &str, scale: i64, colour: Rgb<u8>) {
    let right = img.width() as i64;
    let mut cx = x;
    for c in text.chars() {
        if cx >= right {
            break;
        }
        draw_glyph(img, cx, y, glyph(c), scale, colour);
        cx += advance(scale);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Location;
    use crate::fridge::testing::*;

    fn home() -> &'static Home {
        Home::paper()
    }

    fn id(name: &str) -> ObjectId {
        home().id(name).unwrap()
    }

    fn placement(name: &str, location: Location, x: f64, y: f64) -> Placement {
        let info = home().get(id(name));
        Placement { object: id(name), location, rect: Rect { x, y, w: info.width, h: info.height } }
    }

    fn empty_world() -> World {
        World::empty(&Home::paper().layout)
    }

    /// A pixel well inside the rectangle, near its bottom-right corner (away from the label).
    fn inner_pixel(img: &RgbImage, r: &Rect) -> Rgb<u8> {
        let b = View::of(&Home::paper().layout).rect_box(r);
        *img.get_pixel((b.x1 - 10) as u32, (b.y1 - 10) as u32)
    }

    fn lit_pixels(text: &str) -> usize {
        let mut img = RgbImage::from_pixel(40, 20, WHITE);
        draw_text(&mut img, 2, 2, text, TEXT_SCALE, BLACK);
        img.pixels().filter(|p| **p == BLACK).count()
    }

    #[test]
    fn the_picture_has_the_fixed_size() {
        let img = render(home(), &empty_world(), &[], &[]);
        assert_eq!(img.dimensions(), (WIDTH, HEIGHT));
        assert_eq!((WIDTH, HEIGHT), (1020, 680));
    }

    #[test]
    fn a_planned_object_is_filled_with_its_category_colour() {
        let apple = placement("apple", MIDDLE_LEFT, 0.1, 0.33);
        let img = render(home(), &empty_world(), &[apple], &[]);
        let expected = Style::Planned.fill(category_colour(FRUITS));
        assert_eq!(inner_pixel(&img, &apple.rect), expected);
    }

    #[test]
    fn already_there_and_planned_objects_look_different() {
        let before = placement("apple", BOTTOM_LEFT, 0.1, 0.0);
        let planned = placement("orange", BOTTOM_LEFT, 0.3, 0.0);
        let mut world = empty_world();
        world.placed.push(before);
        let img = render(home(), &world, &[planned], &[]);
        assert_eq!(inner_pixel(&img, &before.rect), category_colour(FRUITS));
        assert_ne!(inner_pixel(&img, &before.rect), inner_pixel(&img, &planned.rect));
    }

    #[test]
    fn two_categories_get_different_colours() {
        let apple = placement("apple", TOP_LEFT, 0.1, 0.66);
        let tomato = placement("tomato", TOP_RIGHT, 0.6, 0.66);
        let img = render(home(), &empty_world(), &[apple, tomato], &[]);
        assert_ne!(inner_pixel(&img, &apple.rect), inner_pixel(&img, &tomato.rect));
        for (i, a) in CATEGORIES.iter().enumerate() {
            for b in &CATEGORIES[i + 1..] {
                assert_ne!(category_colour(*a), category_colour(*b), "{a:?} and {b:?}");
            }
        }
    }

    #[test]
    fn the_font_lights_every_supported_character_and_leaves_space_blank() {
        for c in SUPPORTED.chars().chain(SUPPORTED.to_uppercase().chars()) {
            assert_ne!(glyph(c), PLACEHOLDER, "'{c}' falls back to the placeholder");
            assert!(lit_pixels(&c.to_string()) > 0, "'{c}' renders nothing");
        }
        assert_eq!(lit_pixels(" "), 0);
    }

    #[test]
    fn an_unsupported_character_renders_a_visible_placeholder() {
        for c in ['#', 'é', '€', '\u{0}'] {
            assert_eq!(glyph(c), PLACEHOLDER);
            assert!(lit_pixels(&c.to_string()) > 0, "'{c}' renders nothing");
        }
    }

    #[test]
    fn labels_wrap_at_spaces_and_are_left_out_when_they_do_not_fit() {
        assert_eq!(wrap("cranberry juice", 9), Some(vec!["cranberry".to_string(), "juice".to_string()]));
        assert_eq!(wrap("oat milk", 8), Some(vec!["oat milk".to_string()]));
        assert_eq!(wrap("watermelon", 5), None);
        assert_eq!(fit_label("apple", 200, 100), Some(vec!["apple".to_string()]));
        assert_eq!(fit_label("apple", 29, 7), Some(vec!["apple".to_string()]));
        assert_eq!(fit_label("apple", 28, 7), None, "one label size: no smaller font to fall back to");
        assert_eq!(fit_label("apple", 10, 10), None);
    }

    #[test]
    fn an_object_too_small_for_its_name_gets_a_number_on_a_white_tag() {
        let mut img = RgbImage::from_pixel(200, 200, INTERIOR);
        let roomy = PxBox::new(10, 100, 60, 60);
        assert_eq!(draw_label(&mut img, roomy, "apple", 1), Label::Inside(vec!["apple".into()]));
        let small = PxBox::new(100, 100, 20, 20);
        assert_eq!(draw_label(&mut img, small, "cranberry juice", 1), Label::Keyed(1));
        assert_eq!(*img.get_pixel(110, 103), WHITE, "the tag is inside the object");
        let tiny = PxBox::new(150, 100, 6, 6);
        assert_eq!(draw_label(&mut img, tiny, "cherries", 2), Label::Keyed(2));
        assert_eq!(*img.get_pixel(153, (100 - GLYPH_HEIGHT * LABEL_SCALE - 2) as u32), WHITE, "above it");
        assert!(img.pixels().any(|p| *p == BLACK));
    }

    #[test]
    fn every_object_of_a_full_fridge_is_labelled_inside_or_in_the_key() {
        let mut img = RgbImage::from_pixel(WIDTH, HEIGHT, WHITE);
        let view = View::of(&Home::paper().layout);
        let (mut inside, mut keyed) = (0, 0);
        for (i, object) in home().ids().enumerate() {
            let info = home().get(object);
            let rect = Rect { x: 0.0, y: 0.0, w: info.width, h: info.height };
            match draw_label(&mut img, view.rect_box(&rect), home().name(object), keyed + 1) {
                Label::Inside(lines) => {
                    assert_eq!(lines.join(" "), home().name(object).split_whitespace().collect::<Vec<_>>().join(" "));
                    inside += 1;
                }
                Label::Keyed(n) => {
                    assert_eq!(n, keyed + 1, "object {i}");
                    keyed += 1;
                }
            }
        }
        assert!(inside > keyed, "most names fit inside their objects: {inside} inside, {keyed} keyed");
    }

    #[test]
    fn the_style_swatches_show_each_category_colour_as_its_objects_are_drawn() {
        let mut img = RgbImage::from_pixel(100, 40, WHITE);
        let colours = [category_colour(FRUITS), category_colour(DAIRY)];
        draw_style_swatch(&mut img, PxBox::new(0, 0, 40, 20), &colours, Style::Planned);
        assert_eq!(*img.get_pixel(8, 10), Style::Planned.fill(colours[0]));
        assert_eq!(*img.get_pixel(30, 10), Style::Planned.fill(colours[1]));
        for p in img.pixels() {
            assert!(*p != NEUTRAL, "no swatch colour that no object has");
        }
    }

    #[test]
    fn list_items_are_packed_into_lines_and_counted() {
        let items: Vec<String> = ["1 milk", "2 cranberry juice", "3 egg"].map(String::from).into();
        assert_eq!(pack(&items, 16), vec![("1 milk".into(), 1), ("2 cranberry juice".into(), 1), ("3 egg".into(), 1)]);
        assert_eq!(pack(&items, 30), vec![("1 milk  2 cranberry juice".into(), 2), ("3 egg".into(), 1)]);
    }

    #[test]
    fn odd_input_is_clipped_instead_of_panicking() {
        let mut world = empty_world();
        let mut outside = placement("watermelon", TOP_RIGHT, 0.95, 0.9);
        world.placed.push(outside);
        outside.rect = Rect { x: -5.0, y: f64::NAN, w: 1e300, h: -3.0 };
        let unknown = Placement { object: ObjectId(u16::MAX), ..outside };
        let mut all: Vec<ObjectId> = home().ids().collect();
        all.push(ObjectId(u16::MAX));
        let img = render(home(), &world, &[outside, unknown], &all);
        assert_eq!(img.dimensions(), (WIDTH, HEIGHT));
        let mut tiny = RgbImage::new(3, 3);
        draw_text(&mut tiny, -7, -3, &"long name ".repeat(1000), 2, BLACK);
        dashed_vline(&mut tiny, 1, i64::from(i32::MIN), i64::from(i32::MAX), 2, BLACK);
    }

    #[test]
    fn save_png_writes_a_file_that_reads_back() {
        let img = render(home(), &empty_world(), &[], &[id("apple")]);
        let path = std::env::temp_dir().join(format!("apricot-picture-test-{}.png", std::process::id()));
        save_png(&path, &img).unwrap();
        let read = image::open(&path).map(|r| (r.width(), r.height()));
        let _ = std::fs::remove_file(&path);
        assert_eq!(read.unwrap(), (WIDTH, HEIGHT));
    }

    #[test]
    fn save_png_names_the_path_it_cannot_write() {
        let img = RgbImage::new(2, 2);
        let path = std::env::temp_dir().join("apricot-no-such-dir").join("x").join("p.png");
        let err = save_png(&path, &img).unwrap_err();
        assert!(err.contains(&path.display().to_string()), "{err}");
    }
}
