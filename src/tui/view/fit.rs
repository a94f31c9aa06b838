//! Fitting text into panels: the one place that cuts and wraps lines, used by every panel, so a
//! cut always ends in `…` and text that differs never looks the same after a cut. Widths are
//! terminal cells, not bytes or chars.

use ratatui::style::Style;
use ratatui::text::{Line, Span};

/// What marks the place where text was cut.
pub const MARK: char = '…';

fn cells(c: char) -> usize {
    let mut buf = [0; 4];
    Span::raw(&*c.encode_utf8(&mut buf)).width()
}

/// How many cells `text` takes.
pub fn width(text: &str) -> usize {
    text.chars().map(cells).sum()
}

/// `text` in at most `room` cells: as it is if it fits, else cut with `…` in its last cell.
pub fn cut(text: &str, room: usize) -> String {
    if width(text) <= room {
        return text.to_string();
    }
    let mut out = String::new();
    let mut used = 0;
    for c in text.chars() {
        if used + cells(c) + 1 > room {
            break;
        }
        used += cells(c);
        out.push(c);
    }
    if room > 0 {
        out.push(MARK);
    }
    out
}

/// One styled character cell of a line.
type Cell = (char, Style);

fn flatten(line: &Line) -> Vec<Cell> {
    line.spans.iter().flat_map(|s| s.content.chars().map(move |c| (c, line.style.patch(s.style)))).collect()
}

fn join(cells: &[Cell]) -> Line<'static> {
    let mut spans: Vec<Span<'static>> = Vec::new();
    for &(c, style) in cells {
        match spans.last_mut() {
            Some(last) if last.style == style => last.content.to_mut().push(c),
            _ => spans.push(Span::styled(c.to_string(), style)),
        }
    }
    Line::from(spans)
}

fn cells_width(cells: &[Cell]) -> usize {
    cells.iter().map(|&(c, _)| self::cells(c)).sum()
}

/// The cells that fit in `room` with the last one replaced by `…` (in the style of the text it
/// ends), whether or not they were already short enough: how a line says "there is more".
fn marked(cells: &[Cell], room: usize) -> Vec<Cell> {
    let mut out = Vec::new();
    let mut used = 0;
    for &(c, s) in cells {
        if used + self::cells(c) + 1 > room {
            break;
        }
        used += self::cells(c);
        out.push((c, s));
    }
    let style = out.last().or(cells.last()).map_or_else(Style::default, |&(_, s)| s);
    if room > 0 {
        out.push((MARK, style));
    }
    out
}

/// A line in at most `room` cells, cut like `cut`.
pub fn cut_line(line: Line, room: usize) -> Line {
    if line.width() <= room {
        return line;
    }
    join(&marked(&flatten(&line), room))
}

/// A line word-wrapped to `room` cells. Runs of spaces inside a line are kept, spaces at a
/// break are dropped, and a word longer than a whole line is broken (never lost).
pub fn wrap(line: Line, room: usize) -> Vec<Line> {
    if room == 0 || line.width() <= room {
        return vec![line];
    }
    let cells = flatten(&line);
    let mut lines: Vec<Vec<Cell>> = vec![Vec::new()];
    let mut i = 0;
    while i < cells.len() {
        let gap = cells[i..].iter().take_while(|c| c.0 == ' ').count();
        let word = cells[i + gap..].iter().take_while(|c| c.0 != ' ').count();
        let (spaces, letters) = (&cells[i..i + gap], &cells[i + gap..i + gap + word]);
        i += gap + word;
        let first = lines.len() == 1;
        let current = lines.last_mut().expect("one line at least");
        let first = first && current.is_empty();
        let lead = if current.is_empty() && !first { &[][..] } else { spaces };
        if cells_width(current) + cells_width(lead) + cells_width(letters) <= room {
            current.extend_from_slice(lead);
            current.extend_from_slice(letters);
            continue;
        }
        let mut rest = letters;
        if !current.is_empty() {
            lines.push(Vec::new());
        }
        // A word longer than a line goes on in pieces.
        while cells_width(rest) > room {
            let take = rest.iter().scan(0, |w, &(c, _)| {
                *w += self::cells(c);
                Some(*w)
            });
            let n = take.take_while(|&w| w <= room).count().max(1);
            lines.last_mut().expect("a line").extend_from_slice(&rest[..n]);
            lines.push(Vec::new());
            rest = &rest[n..];
        }
        lines.last_mut().expect("a line").extend_from_slice(rest);
    }
    lines.iter().map(|l| join(l)).collect()
}

/// `pieces` side by side, `gap` apart, in lines of at most `room` cells: a piece goes on the next
/// line rather than being split (one wider than a line is cut).
pub fn pack(pieces: Vec<Span<'static>>, gap: &str, room: usize) -> Vec<Line<'static>> {
    let mut lines: Vec<Vec<Span<'static>>> = Vec::new();
    for piece in pieces {
        let used = lines.last().map(|l| l.iter().map(Span::width).sum::<usize>());
        match (lines.last_mut(), used) {
            (Some(line), Some(used)) if used + width(gap) + piece.width() <= room => {
                line.push(Span::raw(gap.to_string()));
                line.push(piece);
            }
            _ => lines.push(vec![piece]),
        }
    }
    lines.into_iter().map(|l| cut_line(Line::from(l), room)).collect()
}

/// At most `height` lines of at most `room` cells; when lines are left out, the last one kept
/// ends in `…`.
pub fn clip(mut lines: Vec<Line>, room: usize, height: usize) -> Vec<Line> {
    if lines.len() <= height {
        return lines;
    }
    lines.truncate(height);
    if let Some(last) = lines.last_mut() {
        let cells = flatten(last);
        let keep = (cells_width(&cells) + 1).min(room);
        *last = join(&marked(&cells, keep));
    }
    lines
}

/// How a panel's lines meet its width.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Overflow {
    Wrap,
    Cut,
}

/// Lines for an inner area of `room` × `height` cells: each wrapped or cut to the width, then
/// clipped to the height.
pub fn fit(lines: Vec<Line>, room: usize, height: usize, overflow: Overflow) -> Vec<Line> {
    let lines = match overflow {
        Overflow::Wrap => lines.into_iter().flat_map(|l| wrap(l, room)).collect(),
        Overflow::Cut => lines.into_iter().map(|l| cut_line(l, room)).collect(),
    };
    clip(lines, room, height)
}

/// The first of `variants` that fits in `room` cells, else the last one cut.
pub fn first_fitting(variants: &[Line<'static>], room: usize) -> Line<'static> {
    variants
        .iter()
        .find(|l| l.width() <= room)
        .cloned()
        .unwrap_or_else(|| cut_line(variants.last().cloned().unwrap_or_default(), room))
}

fn common_prefix(a: &[char], b: &[char]) -> usize {
    a.iter().zip(b).take_while(|(x, y)| x == y).count()
}

/// Each of `texts` in at most `room` cells, such that texts that differ still differ once cut:
/// a text whose plain cut would look like another's keeps as much of its beginning as the room
/// allows (whole words), then `…`, then the words from the one before where it differs from the
/// others to its end (cut if even that is too long, keeping a third of the room for the start).
pub fn distinct(texts: &[String], room: usize) -> Vec<String> {
    let plain: Vec<String> = texts.iter().map(|t| cut(t, room)).collect();
    let chars: Vec<Vec<char>> = texts.iter().map(|t| t.chars().collect()).collect();
    (0..texts.len())
        .map(|i| {
            let alike = (0..texts.len()).filter(|&j| j != i && texts[j] != texts[i] && plain[j] == plain[i]);
            let Some(differs) = alike.map(|j| common_prefix(&chars[i], &chars[j])).max() else {
                return plain[i].clone();
            };
            middle_cut(&chars[i], differs, room)
        })
        .collect()
}

/// `text` in `room` cells keeping the words from the one before character `differs` to the end.
fn middle_cut(t: &[char], differs: usize, room: usize) -> String {
    let word_start = |k: usize| (0..=k.min(t.len())).rev().find(|&k| k == 0 || t[k - 1] == ' ').unwrap_or(0);
    let at = word_start(differs);
    // One word of context before the one that differs ("bot R", "than 3 objects").
    let from = if at >= 2 { word_start(at - 2) } else { at };
    let head_least = room / 3;
    let rest: String = t[from..].iter().collect();
    let rest = cut(rest.trim_start(), room.saturating_sub(head_least + 1));
    let head_room = room.saturating_sub(width(&rest) + 1);
    // The longest start that fits and ends at a word (else cut where the room ends).
    let (mut used, mut end, mut word_end) = (0, 0, None);
    for (k, &c) in t[..from].iter().enumerate() {
        if used + cells(c) > head_room {
            break;
        }
        used += cells(c);
        end = k + 1;
        if t.get(k + 1) == Some(&' ') && used >= head_least {
            word_end = Some(end);
        }
    }
    let start: String = t[..word_end.unwrap_or(end)].iter().collect();
    format!("{}{MARK}{rest}", start.trim_end())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(line: &Line) -> String {
        line.spans.iter().map(|s| s.content.as_ref()).collect()
    }

    #[test]
    fn a_cut_ends_in_the_mark_and_what_fits_is_left_alone() {
        assert_eq!(cut("left side of top shelf", 15), "left side of t…");
        assert_eq!(cut("top L", 5), "top L");
        assert_eq!(cut("top L", 0), "");
        assert_eq!(width(&cut("▶ █ 70% ≈ drinks", 7)), 7);
        let line = Line::from(vec![Span::raw("1. "), Span::styled("fanta", Style::new().bold()), Span::raw(" → top")]);
        let cut = cut_line(line, 8);
        assert_eq!(text(&cut), "1. fant…");
        assert_eq!(cut.spans.last().unwrap().style, Style::new().bold(), "the mark takes the cut text's style");
    }

    #[test]
    fn wrapping_keeps_every_word_and_clipping_marks_what_is_left_out() {
        let line = Line::from("Do all of your condiments always go on the left side of middle shelf?");
        let lines = wrap(line.clone(), 20);
        assert!(lines.iter().all(|l| l.width() <= 20));
        let joined: Vec<String> = lines.iter().map(text).collect();
        assert_eq!(joined.join(" "), text(&line));
        assert_eq!(text(&wrap(Line::from("abcdefghij"), 4)[2]), "ij", "a long word is broken, not lost");
        let clipped = clip(lines, 20, 2);
        assert_eq!(clipped.len(), 2);
        assert!(text(&clipped[1]).ends_with('…'), "{:?}", text(&clipped[1]));
    }

    #[test]
    fn texts_that_differ_still_differ_once_cut() {
        let texts: Vec<String> = [
            "on mid L if it holds fewer than 2 objects otherwise on bot R",
            "on mid L if it holds fewer than 3 objects otherwise on bot R",
            "on mid L if it holds fewer than 2 objects otherwise on top L",
            "on top R",
        ]
        .map(String::from)
        .to_vec();
        for room in [12, 25, 49] {
            let shown = distinct(&texts, room);
            for (i, a) in shown.iter().enumerate() {
                assert!(width(a) <= room, "{a:?} in {room}");
                assert!(shown[i + 1..].iter().all(|b| a != b), "{room}: {shown:?}");
            }
            assert_eq!(shown[3], "on top R");
        }
    }

    #[test]
    fn texts_alike_but_for_their_end_use_the_room_and_keep_the_words_that_differ() {
        let texts: Vec<String> = [
            "on mid L if it holds fewer than 2 objects otherwise on bot L",
            "on mid L if it holds fewer than 2 objects otherwise on bot R",
        ]
        .map(String::from)
        .to_vec();
        let shown = distinct(&texts, 49);
        assert_eq!(
            shown,
            ["on mid L if it holds fewer than 2 objects…bot L", "on mid L if it holds fewer than 2 objects…bot R"]
        );
        let shown = distinct(&texts, 20);
        assert_eq!(shown, ["on mid L if it…bot L", "on mid L if it…bot R"]);
    }
}
