//! Scrolling a pane of text (the console's log, candidates and plan): which of its rows the view
//! starts at, following the newest entry unless the operator scrolled away (a list's newest is
//! its first row, so a list stays at its top), moved by keys and judged against what the view
//! last drew. Rows are the pane's lines as fitted to its width; a line is one entry.

/// What a pane held when drawn: its rows, how many it showed, and the row its newest entry
/// starts at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extent {
    pub rows: usize,
    pub page: usize,
    pub newest: usize,
}

impl Extent {
    /// The first row of the view that ends the pane.
    fn end(self) -> usize {
        self.rows.saturating_sub(self.page)
    }
}

/// Where a pane's view stands.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Scroll {
    /// The first row shown, once scrolled; `None` follows the newest entry.
    top: Option<usize>,
    /// What the pane held when last drawn.
    drawn: Extent,
}

/// How a key moves the view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Move {
    /// A row towards the first rows.
    Up,
    /// A row towards the last rows.
    Down,
    /// A page towards the first rows.
    PageUp,
    /// A page towards the last rows.
    PageDown,
}

impl Scroll {
    /// The first row to show of a pane that holds `e`. Following, the view ends the pane, or
    /// starts at the newest entry where that entry alone is longer than the view (so that it
    /// reads from its beginning; PgDn shows the rest).
    pub fn first(&self, e: Extent) -> usize {
        self.top.unwrap_or(e.newest).min(e.end())
    }

    /// The pane was drawn holding `e`: keys are judged against it. A view at the pane's end
    /// follows again once a newer entry comes.
    pub fn drawn(&mut self, e: Extent) {
        if e.newest != self.drawn.newest && self.top.is_some_and(|t| t >= self.drawn.end()) {
            self.top = None;
        }
        self.drawn = e;
    }

    pub fn apply(&mut self, m: Move) {
        let e = self.drawn;
        let first = self.first(e);
        let step = match m {
            Move::Up | Move::Down => 1,
            Move::PageUp | Move::PageDown => e.page.max(1),
        };
        self.top = Some(match m {
            Move::Up | Move::PageUp => first.saturating_sub(step),
            Move::Down | Move::PageDown => (first + step).min(e.end()),
        });
    }

    /// Whether there are rows above those shown (older ones, in the log).
    pub fn can_go_up(&self) -> bool {
        self.first(self.drawn) > 0
    }

    /// Whether there are rows below those shown (newer ones, in the log).
    pub fn can_go_down(&self) -> bool {
        self.first(self.drawn) < self.drawn.end()
    }

    /// Whether the view moves at all when moved by `m`.
    pub fn can_move(&self, m: Move) -> bool {
        match m {
            Move::Up | Move::PageUp => self.can_go_up(),
            Move::Down | Move::PageDown => self.can_go_down(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn extent(rows: usize, page: usize) -> Extent {
        Extent { rows, page, newest: rows - 1 }
    }

    #[test]
    fn the_view_follows_the_newest_rows_until_scrolled_back_and_stays_put_as_rows_come() {
        let mut s = Scroll::default();
        s.drawn(extent(20, 5));
        assert_eq!(s.first(extent(20, 5)), 15);
        assert!(s.can_go_up() && !s.can_go_down());
        s.apply(Move::PageUp);
        assert_eq!(s.first(extent(20, 5)), 10);
        s.drawn(extent(30, 5)); // ten rows more: the view stays where the operator put it
        assert_eq!(s.first(extent(30, 5)), 10);
        assert!(s.can_go_down());
        for _ in 0..3 {
            s.apply(Move::PageUp);
        }
        assert_eq!(s.first(extent(30, 5)), 0, "never before the first row");
        assert!(!s.can_go_up());
        for _ in 0..6 {
            s.apply(Move::PageDown);
        }
        assert_eq!(s.first(extent(30, 5)), 25);
        assert!(!s.can_go_down());
        s.drawn(extent(40, 5));
        assert_eq!(s.first(extent(40, 5)), 35, "at the end, it follows again");
    }

    #[test]
    fn a_newest_entry_longer_than_the_view_reads_from_its_beginning() {
        let mut s = Scroll::default();
        let e = Extent { rows: 10, page: 1, newest: 7 };
        s.drawn(e);
        assert_eq!(s.first(e), 7);
        assert!(s.can_go_down());
        s.apply(Move::PageDown);
        s.apply(Move::PageDown);
        assert_eq!(s.first(e), 9);
        assert!(!s.can_go_down());
        let e = Extent { rows: 12, page: 1, newest: 10 };
        s.drawn(e);
        assert_eq!(s.first(e), 10, "a newer entry: followed, from its beginning");
    }

    #[test]
    fn a_list_starts_at_its_top_moves_a_row_or_a_page_and_reaches_its_last_row() {
        let mut s = Scroll::default();
        let e = Extent { rows: 12, page: 5, newest: 0 };
        s.drawn(e);
        assert_eq!(s.first(e), 0, "a list is read from its top");
        assert!(!s.can_move(Move::Up) && s.can_move(Move::Down));
        s.apply(Move::Down);
        assert_eq!(s.first(e), 1);
        s.apply(Move::PageDown);
        assert_eq!(s.first(e), 6);
        s.apply(Move::Down);
        s.apply(Move::Down);
        assert_eq!(s.first(e), 7, "the last view shows the last row (7 + 5 = 12)");
        assert!(!s.can_move(Move::Down) && !s.can_move(Move::PageDown));
        s.apply(Move::Up);
        assert_eq!(s.first(e), 6);
        s.apply(Move::PageUp);
        s.apply(Move::PageUp);
        assert_eq!(s.first(e), 0);
        // The list grows shorter (a category settles): the view never starts past its end.
        s.apply(Move::PageDown);
        let shorter = Extent { rows: 7, page: 5, newest: 0 };
        s.drawn(shorter);
        assert_eq!(s.first(shorter), 2);
        assert!(s.can_go_up() && !s.can_go_down());
    }

    #[test]
    fn a_pane_that_shows_everything_does_not_scroll() {
        let mut s = Scroll::default();
        let e = Extent { rows: 3, page: 5, newest: 2 };
        s.drawn(e);
        assert!(!s.can_go_up() && !s.can_go_down());
        s.apply(Move::PageUp);
        assert_eq!(s.first(e), 0);
    }
}
