//! Which of the console's panes that hold lists (the candidates, the plan, the log) the
//! operator's scrolling keys move: each has its own `Scroll`, judged against what the pane held
//! when last drawn; Tab and Shift-Tab move the focus among the panes on screen. The log has it
//! at first, so that PgUp and PgDn scroll the log until the operator moves it. Knows nothing of
//! what the panes show.

use super::scroll::{Extent, Move, Scroll};

/// A pane that scrolls, in the order Tab visits them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Pane {
    Candidates,
    Plan,
    #[default]
    Log,
}

impl Pane {
    pub const ALL: [Pane; 3] = [Pane::Candidates, Pane::Plan, Pane::Log];

    fn index(self) -> usize {
        Pane::ALL.iter().position(|&p| p == self).unwrap_or_default()
    }

    /// Whether the pane's view follows its newest entry (the log's last line); a list is read
    /// from its top.
    pub fn follows(self) -> bool {
        self == Pane::Log
    }
}

/// Which way Tab moves the focus.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Tab: the next pane.
    Next,
    /// Shift-Tab: the pane before.
    Back,
}

/// What each pane held when drawn; `None` for a pane not on screen, or holding no list yet
/// (the candidates before the engine has built them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extents(pub [Option<Extent>; 3]);

impl Extents {
    pub fn set(&mut self, pane: Pane, extent: Option<Extent>) {
        self.0[pane.index()] = extent;
    }

    fn get(&self, pane: Pane) -> Option<Extent> {
        self.0[pane.index()]
    }
}

/// How a pane is to be drawn: where its view stands, and whether it has the focus.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct View {
    pub scroll: Scroll,
    pub focused: bool,
    pub follows: bool,
}

/// The panes' views and the focus.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Panes {
    focus: Pane,
    views: [Scroll; 3],
    drawn: Extents,
}

impl Panes {
    pub fn focus(&self) -> Pane {
        self.focus
    }

    pub fn view(&self, pane: Pane) -> View {
        View { scroll: self.views[pane.index()], focused: pane == self.focus, follows: pane.follows() }
    }

    /// The screen was drawn holding `e`. A pane that was not drawn keeps where its view stood;
    /// where the focused pane is gone from a screen that shows the others, the log takes the
    /// focus (a terminal too small draws none, and changes nothing).
    pub fn drawn(&mut self, e: Extents) {
        for p in Pane::ALL {
            if let Some(extent) = e.get(p) {
                self.views[p.index()].drawn(extent);
            }
        }
        if e.get(self.focus).is_none() && e.get(Pane::Log).is_some() {
            self.focus = Pane::Log;
        }
        self.drawn = e;
    }

    /// The panes Tab visits now: those last drawn.
    fn on_screen(&self) -> Vec<Pane> {
        Pane::ALL.into_iter().filter(|&p| self.drawn.get(p).is_some()).collect()
    }

    /// Whether Tab has another pane to go to.
    pub fn can_cycle(&self) -> bool {
        self.on_screen().iter().any(|&p| p != self.focus)
    }

    /// Tab or Shift-Tab: the focus goes to the next (or previous) pane on screen, round.
    pub fn cycle(&mut self, step: Step) {
        let on = self.on_screen();
        let Some(at) = on.iter().position(|&p| p == self.focus) else {
            if let Some(&first) = on.first() {
                self.focus = first;
            }
            return;
        };
        let n = on.len();
        self.focus = on[match step {
            Step::Next => (at + 1) % n,
            Step::Back => (at + n - 1) % n,
        }];
    }

    /// Whether `m` moves the focused pane's view.
    pub fn can_move(&self, m: Move) -> bool {
        self.views[self.focus.index()].can_move(m)
    }

    /// Moves the focused pane's view.
    pub fn apply(&mut self, m: Move) {
        self.views[self.focus.index()].apply(m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn list(rows: usize) -> Option<Extent> {
        Some(Extent { rows, page: 4, newest: 0 })
    }

    fn log(rows: usize) -> Option<Extent> {
        Some(Extent { rows, page: 3, newest: rows.saturating_sub(1) })
    }

    fn extents(candidates: Option<Extent>, plan: Option<Extent>, log: Option<Extent>) -> Extents {
        Extents([candidates, plan, log])
    }

    #[test]
    fn the_log_has_the_focus_first_and_tab_goes_round_the_panes_on_screen() {
        let mut p = Panes::default();
        p.drawn(extents(list(10), list(6), log(20)));
        assert_eq!(p.focus(), Pane::Log);
        assert!(p.can_cycle());
        p.cycle(Step::Next);
        assert_eq!(p.focus(), Pane::Candidates, "round, from the last to the first");
        p.cycle(Step::Next);
        assert_eq!(p.focus(), Pane::Plan);
        p.cycle(Step::Back);
        p.cycle(Step::Back);
        assert_eq!(p.focus(), Pane::Log);
        // No candidates yet: Tab skips them.
        p.drawn(extents(None, list(6), log(20)));
        p.cycle(Step::Next);
        assert_eq!(p.focus(), Pane::Plan);
        p.cycle(Step::Next);
        assert_eq!(p.focus(), Pane::Log);
        // The log alone: Tab has nowhere to go.
        p.drawn(extents(None, None, log(20)));
        assert!(!p.can_cycle());
    }

    #[test]
    fn each_pane_scrolls_apart_and_only_the_focused_one_moves() {
        let mut p = Panes::default();
        let e = extents(list(10), list(6), log(20));
        p.drawn(e);
        assert!(p.can_move(Move::Up) && !p.can_move(Move::Down), "the log follows its newest lines");
        p.cycle(Step::Next);
        assert!(!p.can_move(Move::Up) && p.can_move(Move::Down), "a list is read from its top");
        p.apply(Move::Down);
        p.apply(Move::PageDown);
        p.drawn(e);
        assert_eq!(p.view(Pane::Candidates).scroll.first(list(10).unwrap()), 5);
        assert!(p.view(Pane::Candidates).focused && !p.view(Pane::Log).focused);
        assert_eq!(p.view(Pane::Log).scroll.first(log(20).unwrap()), 17, "the log did not move");
        assert_eq!(p.view(Pane::Plan).scroll.first(list(6).unwrap()), 0, "nor the plan");
        p.apply(Move::Down);
        assert_eq!(p.view(Pane::Candidates).scroll.first(list(10).unwrap()), 6);
        assert!(!p.can_move(Move::Down), "the candidates' last row shows (6 + 4 = 10)");
    }

    #[test]
    fn a_focused_pane_gone_from_the_screen_gives_the_focus_back_to_the_log() {
        let mut p = Panes::default();
        p.drawn(extents(list(10), list(6), log(20)));
        p.cycle(Step::Next);
        assert_eq!(p.focus(), Pane::Candidates);
        // Too small to draw: nothing changes.
        p.drawn(Extents::default());
        assert_eq!(p.focus(), Pane::Candidates);
        // The candidates are gone (a new session prepares): the log has it.
        p.drawn(extents(None, list(6), log(20)));
        assert_eq!(p.focus(), Pane::Log);
    }
}
