//! The full-screen loop of the screens that wait only on keys (the case picker, the case
//! editor): the terminal taken and always given back, a redraw after every key, until the
//! screen says it is done. The console, which also waits on background work, has its own loop.

use crossterm::event::{Event, EventStream, KeyEvent, KeyEventKind};
use futures::StreamExt;
use ratatui::Frame;

/// Draws `state` and hands it each key press until `key` returns what the screen ends with;
/// `None` if the terminal's events end first.
pub async fn run<S, T>(
    state: &mut S,
    draw: impl Fn(&mut Frame, &S),
    mut key: impl FnMut(&mut S, KeyEvent) -> Option<T>,
) -> anyhow::Result<Option<T>> {
    let mut terminal = ratatui::init();
    let mut events = EventStream::new();
    let result = loop {
        if let Err(e) = terminal.draw(|f| draw(f, state)) {
            break Err(e.into());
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
