//! How a case file or the command line names its world: a fridge (a bundled layout's name, such
//! as `top-freezer`, or a layout file) and a catalog file, resolved to a [`Home`]; and how a
//! written case file names the home it was made in, so that later commands need no flag.

use std::path::{Path, PathBuf};

use super::catalog::{self, Catalog};
use super::home::Home;
use super::layout::Layout;

/// A world as files and flags name it. Both parts are optional: no fridge is the paper's (or,
/// with a catalog, the catalog's own file merged over the bundled fridge's catalog).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WorldName {
    /// A bundled layout's name, or a layout file's path.
    pub fridge: Option<String>,
    /// A catalog file's path.
    pub catalog: Option<PathBuf>,
}

impl WorldName {
    pub fn is_default(&self) -> bool {
        self.fridge.is_none() && self.catalog.is_none()
    }

    /// This name with paths read relative to `dir` (a case file's folder) made whole; a bundled
    /// fridge's name stays as it is.
    pub fn relative_to(&self, dir: &Path) -> WorldName {
        let whole = |p: &Path| if p.is_absolute() { p.to_path_buf() } else { dir.join(p) };
        WorldName {
            fridge: self.fridge.as_ref().map(|f| match Home::bundled(f) {
                Some(_) => f.clone(),
                None => whole(Path::new(f)).display().to_string(),
            }),
            catalog: self.catalog.as_deref().map(whole),
        }
    }

    /// The name as a case file in folder `dir` writes it: paths relative to `dir` where they lie
    /// inside it, else whole.
    pub fn written_from(&self, dir: &Path) -> WorldName {
        let short = |p: &Path| {
            let dir = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
            let p = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
            p.strip_prefix(&dir).map(Path::to_path_buf).unwrap_or(p)
        };
        WorldName {
            fridge: self.fridge.as_ref().map(|f| match Home::bundled(f) {
                Some(_) => f.clone(),
                None => short(Path::new(f)).display().to_string(),
            }),
            catalog: self.catalog.as_deref().map(short),
        }
    }

    /// The home this names. A bundled fridge comes with its catalog, and a catalog file given
    /// beside it is merged over that one; a layout file needs a catalog file, which then stands
    /// on its own. Errors name the file and what is wrong.
    pub fn open(&self) -> Result<Home, String> {
        let bundled = |base: &Home| match self.catalog.as_deref() {
            None => Ok(base.clone()),
            Some(path) => base.with_catalog_file(path).map_err(|e| format!("catalog {e}")),
        };
        let mut home = match self.fridge.as_deref() {
            None => bundled(Home::paper())?,
            Some(name) => match Home::bundled(name) {
                Some(base) => bundled(base)?,
                None => {
                    let layout = read_layout(Path::new(name))?;
                    let Some(path) = self.catalog.as_deref() else {
                        return Err(format!(
                            "{name}: a fridge of your own needs its catalog (--catalog FILE, or \"catalog\" in the case file)"
                        ));
                    };
                    let (file, text) = catalog::read(path).map_err(|e| format!("catalog {e}"))?;
                    let catalog = Catalog::parse(&file, &text).map_err(|e| format!("catalog {e}"))?;
                    Home::new(layout, catalog).map_err(|e| format!("fridge {e}"))?
                }
            },
        };
        home.name = self.clone();
        Ok(home)
    }
}

/// A layout file, read and checked; a path that does not exist is named with the bundled
/// fridges one may have meant.
fn read_layout(path: &Path) -> Result<Layout, String> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        let bundled = Home::bundled_names().collect::<Vec<_>>().join(", ");
        format!("fridge {file}: cannot read ({e}); a fridge is a layout file or one of the bundled fridges: {bundled}")
    })?;
    Layout::parse(&file, &text).map_err(|e| format!("fridge {e}"))
}
