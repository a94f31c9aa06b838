//! What a key asks the editor to do: the commands `keys.rs` binds to keys and `state.rs`
//! carries out, in a module of their own so that neither imports the other for them.

/// One command of the editor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    Up,
    Down,
    Left,
    Right,
    /// Open the catalog to add an object.
    Add,
    /// Pick the catalog's chosen object and go to the map.
    Pick,
    /// Put the object being placed on the chosen place: already there.
    Put,
    /// Put away: on the map, put it there as put away (the fridge to solve: to put away, not
    /// placed); in the list, mark or unmark the chosen object.
    PutAway,
    Earlier,
    Later,
    TakeOut,
    NextFridge,
    PreviousFridge,
    /// Take back a typed character (the filter, the case id).
    Erase,
    /// A character typed into the filter or the case id.
    Type,
    Undo,
    Id,
    Save,
    Help,
    /// Leave the catalog or the map, close help or a box.
    Back,
    Quit,
    QuitAnyway,
    KeepEditing,
    /// Set the case id typed.
    SetId,
    /// Start learning from the saved case.
    Learn,
    /// Take the case kept in the autosave found at open.
    Restore,
    /// Discard the autosave found at open and start empty.
    Discard,
    Interrupt,
}
