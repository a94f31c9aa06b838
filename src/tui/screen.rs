//! The full-screen loop of the screens that wait only on keys (the case picker, the case
//! editor): the terminal taken and always given back, a redraw after every key, until the
//! screen says it is done. The console, which also waits on background work, has its own loop.
//! Also the smallest terminal a full screen draws in, which the console and the editor share.

use crossterm::event::{Event, EventStream, KeyEvent, KeyEventKind};
use futures::StreamExt;
use ratatui::Frame;

/// The smallest terminal the console and the editor draw in; below it they show one status line
/// and take only the keys that need no screen (`keys::WHEN_TOO_SMALL`).
pub const MIN_WIDTH: u16 = 80;
pub const MIN_HEIGHT: u16 = 24;

/// Whether a screen of `width`×`height` is below the minimum.
pub fn too_small(width: u16, height: u16) -> bool {
    width < MIN_WIDTH || height < MIN_HEIGHT
}

/// Draws `state` and hands it each key press until `key` returns what the screen ends with;
/// `None` if the terminal's events end first. After each draw `drawn` is told the size drawn
/// at, so that keys are judged against the screen the operator sees.
pub async fn run<S, T>(
    state: &mut S,
    draw: impl Fn(&mut Frame, &S),
    mut drawn: impl FnMut(&mut S, u16, u16),
    mut key: impl FnMut(&mut S, KeyEvent) -> Option<T>,
) -> anyhow::Result<Option<T>> {
    let mut terminal = ratatui::init();
    let mut events = EventStream::new();
    let result = loop {
        match terminal.draw(|f| draw(f, state)) {
            Ok(frame) => drawn(state, frame.area.width, frame.area.height),
            Err(e) => break Err(e.into()),
        }
        match events.next().await {
            Some(Ok(Event::Key(k))) if k.kind == KeyEventKind::Press => {
                if let Some(end) = key(state, k) {
                    break Ok(Some(end));
                }
            }
            Some(Ok(_)) => {}
            Some(Err(e)) => break Err(e.into()),
            None => break Ok(None),
        }
    };
    ratatui::restore();
    result
}
