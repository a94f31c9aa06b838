//! The catalog: the taxonomy its file declares (categories and attributes, `taxonomy.rs`) and
//! every known object with its category, attribute and size, loaded from a TSV file. The paper's
//! catalog is the bundled `assets/objects.tsv`.

use std::collections::HashMap;
use std::fmt;
use std::sync::OnceLock;

use super::taxonomy::{Category, Declaration, Subcategory, Taxonomy};

/// An index into the catalog; cheap to copy and compare.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ObjectId(pub u16);

#[derive(Clone, Debug, PartialEq)]
pub struct ObjectInfo {
    pub name: String,
    pub category: Category,
    pub subcategory: Option<Subcategory>,
    /// Width and height in the benchmark fridge's units (the fridge is 1 × 1).
    pub width: f64,
    pub height: f64,
}

#[derive(Clone, Debug)]
pub struct Catalog {
    taxonomy: Taxonomy,
    objects: Vec<ObjectInfo>,
    by_name: HashMap<String, ObjectId>,
    /// The operator's own file merged over the builtin objects (`--catalog`), named in messages.
    own: Option<String>,
    /// How each attribute divides its category's objects, by attribute index: asked for every
    /// hypothesis of every question, so worked out once when the file is read.
    splits: Vec<Split>,
}

/// How an attribute divides the objects of its category.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Split {
    /// Some object of the category has the attribute.
    pub with: bool,
    /// Some object of the category lacks it.
    pub without: bool,
    /// The attribute that every object of the category without this one has, when there is
    /// one: the two then split the category (with the builtin catalog, sweet and savory).
    pub complement: Option<Subcategory>,
}

/// The columns of a catalog file's object rows, in order; the header line names them.
pub const COLUMNS: [&str; 5] = ["name", "category", "subcategory", "width", "height"];

/// Where the builtin objects come from, as messages name it.
const BUILTIN_FILE: &str = "assets/objects.tsv";

/// A catalog file that cannot be read: the file, the line (from 1; 0 when the file as a whole
/// cannot be read), the column when one is at fault (from 0, an index into [`COLUMNS`]) and what
/// is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct CatalogError {
    pub file: String,
    pub line: usize,
    pub column: Option<usize>,
    pub message: String,
}

impl fmt::Display for CatalogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ": line {}", self.line)?;
        }
        if let Some(c) = self.column {
            write!(f, ", column {} ({})", c + 1, COLUMNS.get(c).copied().unwrap_or("extra"))?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for CatalogError {}

impl Catalog {
    /// The paper's catalog shipped in `assets/objects.tsv`, parsed once: the default wherever
    /// no catalog file is given.
    pub fn builtin() -> &'static Catalog {
        static CATALOG: OnceLock<Catalog> = OnceLock::new();
        CATALOG.get_or_init(|| {
            Catalog::parse(BUILTIN_FILE, include_str!("../../assets/objects.tsv"))
                .expect("the bundled objects.tsv is valid (checked by a test)")
        })
    }

    /// Parses a catalog file on its own; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Catalog, CatalogError> {
        let empty = Catalog {
            taxonomy: Taxonomy::default(),
            objects: Vec::new(),
            by_name: HashMap::new(),
            own: None,
            splits: Vec::new(),
        };
        let cat = empty.merge(file, text)?;
        if cat.taxonomy.is_empty() {
            return Err(CatalogError {
                file: file.into(),
                line: 1,
                column: None,
                message: "the file declares no categories (a 'category<TAB>NAME' line before the header)".into(),
            });
        }
        Ok(cat)
    }

    /// The builtin catalog with the operator's file at `path` merged over it (see [`Catalog::with_file`]).
    pub fn load(path: &std::path::Path) -> Result<Catalog, CatalogError> {
        let (file, text) = read(path)?;
        Catalog::builtin().with_file(&file, &text)
    }

    /// This catalog with a catalog file merged over it: a category, attribute or object whose
    /// name it already holds is replaced and keeps its id (so cases read before still mean the
    /// same objects), a new name is appended. Messages about unknown objects then name `file`.
    pub fn with_file(&self, file: &str, text: &str) -> Result<Catalog, CatalogError> {
        let mut merged = self.clone().merge(file, text)?;
        merged.own = Some(file.to_string());
        Ok(merged)
    }

    fn merge(mut self, file: &str, text: &str) -> Result<Catalog, CatalogError> {
        let fail = |line: usize, column: Option<usize>, message: String| CatalogError {
            file: file.to_string(),
            line,
            column,
            message,
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l)).filter(|(_, l)| !l.trim().is_empty());
        let expected = format!("the header '{}' (tab-separated)", COLUMNS.join("<TAB>"));
        // Declarations first, then the header.
        loop {
            let Some((n, line)) = lines.next() else {
                return Err(fail(1, None, format!("the file is empty; expected {expected}")));
            };
            let cells: Vec<&str> = line.split('\t').map(str::trim).collect();
            if cells[0].starts_with('#') {
                continue;
            }
            match cells[0] {
                "category" | "attribute" => {
                    let d = declaration(&cells).map_err(|m| fail(n, None, m))?;
                    self.taxonomy.declare(d).map_err(|m| fail(n, None, m))?;
                }
                _ => {
                    if cells.len() != COLUMNS.len() {
                        return Err(fail(n, None, format!("expected {expected}, found '{line}'")));
                    }
                    if let Some(c) = (0..COLUMNS.len()).find(|&c| !cells[c].eq_ignore_ascii_case(COLUMNS[c])) {
                        return Err(fail(
                            n,
                            Some(c),
                            format!("expected '{}' in the header, found '{}'", COLUMNS[c], cells[c]),
                        ));
                    }
                    break;
                }
            }
        }
        let mut seen: HashMap<String, usize> = HashMap::new();
        for (line, row) in lines.filter(|(_, l)| !l.trim_start().starts_with('#')) {
            let info = self.row(row).map_err(|(column, message)| fail(line, column, message))?;
            let err = |message: String| fail(line, Some(0), message);
            if let Some(first) = seen.insert(info.name.clone(), line) {
                return Err(err(format!("object '{}' is listed twice (first on line {first})", info.name)));
            }
            match self.by_name.get(&info.name) {
                Some(&id) => self.objects[id.0 as usize] = info,
                None => {
                    let id = u16::try_from(self.objects.len())
                        .map(ObjectId)
                        .map_err(|_| err(format!("more than {} objects in all", u16::MAX as usize + 1)))?;
                    self.by_name.insert(info.name.clone(), id);
                    self.objects.push(info);
                }
            }
        }
        self.splits = self.taxonomy.all_attributes().map(|a| self.split_of(a.category, a)).collect();
        Ok(self)
    }

    /// How `attribute` divides the objects of category `own`, counted.
    fn split_of(&self, own: Category, attribute: Subcategory) -> Split {
        let members = || self.objects.iter().filter(|o| o.category == own);
        let mut others = members().filter(|o| o.subcategory != Some(attribute)).map(|o| o.subcategory);
        let without = others.clone().next().is_some();
        let complement = match others.next() {
            Some(Some(first)) => others.all(|s| s == Some(first)).then_some(first),
            _ => None,
        };
        Split { with: members().any(|o| o.subcategory == Some(attribute)), without, complement }
    }

    /// How `attribute` divides the objects of category `own` (its own category, read from the
    /// table made when the file was read; any other, counted now).
    pub fn split(&self, own: Category, attribute: Subcategory) -> Split {
        match self.splits.get(attribute.index as usize) {
            Some(&split) if attribute.category == own => split,
            _ => self.split_of(own, attribute),
        }
    }

    /// One object row: its columns separated by tabs; what is wrong names the column.
    fn row(&self, line: &str) -> Result<ObjectInfo, (Option<usize>, String)> {
        let at = |c: usize, message: String| (Some(c), message);
        let cols: Vec<&str> = line.split('\t').map(str::trim).collect();
        if cols.len() != COLUMNS.len() {
            let hint = if cols.len() == 1 { " (columns are separated by tabs)" } else { "" };
            return Err((None, format!("expected {} columns, found {}{hint}", COLUMNS.len(), cols.len())));
        }
        if cols[0].is_empty() {
            return Err(at(0, "the name is empty".into()));
        }
        let tax = &self.taxonomy;
        let category = tax.parse(cols[1]).ok_or_else(|| {
            let known: Vec<&str> = tax.categories().map(|c| tax.name(c)).collect();
            at(1, format!("unknown category '{}' (known: {})", cols[1], known.join(", ")))
        })?;
        let subcategory = match cols[2] {
            "" => None,
            s => match tax.parse_attribute(s) {
                Some(sub) if sub.category == category => Some(sub),
                _ => {
                    let own: Vec<&str> =
                        tax.subcategories(category).into_iter().map(|s| tax.attribute_name(s)).collect();
                    let listed = if own.is_empty() {
                        "it has none; leave it empty".to_string()
                    } else {
                        format!("{}, or empty for none", own.join(", "))
                    };
                    return Err(at(2, format!("'{s}' is not a subcategory of {} ({listed})", tax.name(category))));
                }
            },
        };
        let size = |c: usize| {
            let value = cols[c].parse::<f64>().map_err(|_| at(c, format!("'{}' is not a number", cols[c])))?;
            if value > 0.0 && value <= 1.0 {
                Ok(value)
            } else {
                Err(at(c, format!("{value} must be above 0 and at most 1 (in the fridge's units)")))
            }
        };
        let (width, height) = (size(3)?, size(4)?);
        Ok(ObjectInfo { name: cols[0].to_string(), category, subcategory, width, height })
    }

    /// The categories and attributes this catalog's file declared.
    pub fn taxonomy(&self) -> &Taxonomy {
        &self.taxonomy
    }

    /// What to say when a case names an object this catalog does not hold, and what to do.
    pub fn unknown(&self, name: &str) -> String {
        match &self.own {
            None => format!("unknown object '{name}' (not in the builtin catalog; add it with --catalog FILE)"),
            Some(file) => format!("unknown object '{name}' (not in the builtin catalog or {file}; add it to {file})"),
        }
    }

    pub fn id(&self, name: &str) -> Option<ObjectId> {
        self.by_name.get(name.trim()).copied()
    }

    pub fn get(&self, id: ObjectId) -> &ObjectInfo {
        &self.objects[id.0 as usize]
    }

    pub fn name(&self, id: ObjectId) -> &str {
        &self.get(id).name
    }

    pub fn category(&self, id: ObjectId) -> Category {
        self.get(id).category
    }

    pub fn len(&self) -> usize {
        self.objects.len()
    }

    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    pub fn ids(&self) -> impl Iterator<Item = ObjectId> + '_ {
        (0..self.objects.len()).map(|i| ObjectId(i as u16))
    }
}

/// A catalog file's name and text, or why it cannot be read.
pub fn read(path: &std::path::Path) -> Result<(String, String), CatalogError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| CatalogError {
        file: file.clone(),
        line: 0,
        column: None,
        message: format!("cannot read: {e}"),
    })?;
    Ok((file, text))
}

/// A declaration row: `category<TAB>NAME` with optional `singular=`, `short=` and `also=` (words
/// separated by commas) cells, or `attribute<TAB>NAME<TAB>of=CATEGORY` with an optional
/// `singular=` cell.
fn declaration<'a>(cells: &[&'a str]) -> Result<Declaration<'a>, String> {
    let kind = cells[0];
    let name = cells.get(1).copied().unwrap_or("");
    if name.is_empty() {
        return Err(format!("a {kind} line needs a name in its second cell"));
    }
    let mut fields: HashMap<&str, &str> = HashMap::new();
    for cell in cells[2..].iter().filter(|c| !c.is_empty()) {
        let (key, value) = cell.split_once('=').ok_or_else(|| format!("'{cell}' is not KEY=VALUE"))?;
        let allowed: &[&str] = if kind == "category" { &["singular", "short", "also"] } else { &["singular", "of"] };
        if !allowed.contains(&key.trim()) {
            return Err(format!("'{}' is not a field of a {kind} line ({})", key.trim(), allowed.join(", ")));
        }
        fields.insert(key.trim(), value.trim());
    }
    let get = |k: &str| fields.get(k).copied().filter(|v| !v.is_empty());
    Ok(match kind {
        "category" => Declaration::Category {
            plural: name,
            singular: get("singular"),
            short: get("short"),
            also: get("also").map(|a| a.split(',').map(str::trim).collect()).unwrap_or_default(),
        },
        _ => Declaration::Attribute {
            plural: name,
            singular: get("singular"),
            of: get("of").ok_or_else(|| format!("attribute '{name}' needs of=CATEGORY"))?,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;

    #[test]
    fn builtin_catalog_covers_the_shared_object_list() {
        let cat = Catalog::builtin();
        assert_eq!(cat.len(), 68);
        let milk = cat.get(cat.id("strawberry milk").unwrap());
        assert_eq!(milk.category, DRINKS);
        assert_eq!(milk.subcategory, None);
        let tomato = cat.get(cat.id("tomato").unwrap());
        assert_eq!(tomato.category, VEGETABLES);
        let melon = cat.get(cat.id("watermelon").unwrap());
        assert_eq!(melon.subcategory, Some(HEAVY_FRUITS));
        assert_eq!((melon.width, melon.height), (0.2, 0.25));
    }

    #[test]
    fn category_variants_parse() {
        let tax = Catalog::builtin().taxonomy();
        assert_eq!(tax.parse("Dairy Product"), Some(DAIRY));
        assert_eq!(tax.parse("drinks"), Some(DRINKS));
        assert_eq!(tax.parse_attribute("soft drink"), Some(SOFT_DRINKS));
        assert_eq!(tax.parse("meat"), None);
    }

    const HEADER: &str = "name\tcategory\tsubcategory\twidth\theight\n";

    fn own(rows: &str) -> Result<Catalog, CatalogError> {
        Catalog::builtin().with_file("mine.tsv", &format!("{HEADER}{rows}"))
    }

    #[test]
    fn an_own_file_overrides_by_name_and_appends_new_names() {
        let base = Catalog::builtin();
        let cat =
            own("kombucha\tjuice and soft drinks\tsoft drinks\t0.1\t0.25\n\napple\tfruits\t\t0.3\t0.1\n").unwrap();
        assert_eq!(cat.len(), base.len() + 1);
        let apple = base.id("apple").unwrap();
        assert_eq!((cat.id("apple"), cat.get(apple).width), (Some(apple), 0.3));
        assert_eq!(base.get(apple).width, 0.1, "the builtin catalog is left as it was");
        let kombucha = cat.id("kombucha").unwrap();
        assert_eq!(kombucha, ObjectId(base.len() as u16));
        assert_eq!(cat.get(kombucha).subcategory, Some(SOFT_DRINKS));
        assert_eq!(cat.name(base.id("tomato").unwrap()), "tomato");
        // Windows line ends and a byte-order mark, as spreadsheets write them.
        let crlf = format!("\u{feff}{}kombucha\tdrinks\t\t0.1\t0.25\r\n", HEADER.replace('\n', "\r\n"));
        assert_eq!(base.with_file("mine.tsv", &crlf).unwrap().get(kombucha).subcategory, None);
    }

    #[test]
    fn an_unknown_object_is_named_with_where_to_add_it() {
        assert_eq!(
            Catalog::builtin().unknown("kombucha"),
            "unknown object 'kombucha' (not in the builtin catalog; add it with --catalog FILE)"
        );
        assert_eq!(
            own("").unwrap().unknown("kefir"),
            "unknown object 'kefir' (not in the builtin catalog or mine.tsv; add it to mine.tsv)"
        );
    }

    #[test]
    fn bad_catalog_lines_name_the_file_line_and_column() {
        let err = |rows: &str| own(rows).unwrap_err().to_string();
        assert_eq!(err("apple\tfruits\t\t0.1\n"), "mine.tsv: line 2: expected 5 columns, found 4");
        assert_eq!(
            err("apple fruits 0.1 0.1\n"),
            "mine.tsv: line 2: expected 5 columns, found 1 (columns are separated by tabs)"
        );
        assert_eq!(
            err("\npear\tmeat\t\t0.1\t0.1\n"),
            "mine.tsv: line 3, column 2 (category): unknown category 'meat' (known: fruits, vegetables, juice and soft drinks, dairy products, condiments)"
        );
        assert_eq!(
            err("kombucha\tjuice and soft drinks\tmilk\t0.1\t0.25\n"),
            "mine.tsv: line 2, column 3 (subcategory): 'milk' is not a subcategory of juice and soft drinks (juice, soft drinks, or empty for none)"
        );
        assert_eq!(err("kombucha\tdrinks\t\t0,1\t0.25\n"), "mine.tsv: line 2, column 4 (width): '0,1' is not a number");
        assert_eq!(
            err("kombucha\tdrinks\t\t0.1\t0\n"),
            "mine.tsv: line 2, column 5 (height): 0 must be above 0 and at most 1 (in the fridge's units)"
        );
        assert!(err("kombucha\tdrinks\t\t0.1\tNaN\n").contains("column 5 (height): NaN must be above 0"));
        assert_eq!(err("\tdrinks\t\t0.1\t0.2\n"), "mine.tsv: line 2, column 1 (name): the name is empty");
        assert_eq!(
            err("kombucha\tdrinks\t\t0.1\t0.2\nkombucha\tdrinks\t\t0.1\t0.2\n"),
            "mine.tsv: line 3, column 1 (name): object 'kombucha' is listed twice (first on line 2)"
        );
        let no_header = Catalog::builtin().with_file("mine.tsv", "kombucha\tdrinks\t\t0.1\t0.25\n");
        assert_eq!(
            no_header.unwrap_err().to_string(),
            "mine.tsv: line 1, column 1 (name): expected 'name' in the header, found 'kombucha'"
        );
        assert!(
            Catalog::builtin()
                .with_file("mine.tsv", "")
                .unwrap_err()
                .to_string()
                .starts_with("mine.tsv: line 1: the file is empty")
        );
        let missing = Catalog::load(std::path::Path::new("/nonexistent/mine.tsv")).unwrap_err().to_string();
        assert!(missing.starts_with("/nonexistent/mine.tsv: cannot read:"), "{missing}");
    }
}
