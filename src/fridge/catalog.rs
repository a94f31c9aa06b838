//! Object facts: the five categories, the subcategories (attributes) used by exception rules,
//! and the catalog of every known object with its size, loaded from `assets/objects.tsv`.

use std::collections::HashMap;
use std::fmt;
use std::sync::OnceLock;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Category {
    Fruits,
    Vegetables,
    JuiceAndSoftDrinks,
    DairyProducts,
    Condiments,
}

/// An attribute that an exception rule can single out within its category.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Subcategory {
    HeavyFruits,
    Milk,
    Cheese,
    Juice,
    SoftDrinks,
    SweetCondiments,
    SavoryCondiments,
    HeavyVegetables,
}

impl Category {
    pub const ALL: [Category; 5] = [
        Category::Fruits,
        Category::Vegetables,
        Category::JuiceAndSoftDrinks,
        Category::DairyProducts,
        Category::Condiments,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Category::Fruits => "fruits",
            Category::Vegetables => "vegetables",
            Category::JuiceAndSoftDrinks => "juice and soft drinks",
            Category::DairyProducts => "dairy products",
            Category::Condiments => "condiments",
        }
    }

    /// Reads a category name, also the variants people write: singular forms and `drinks`.
    pub fn parse(text: &str) -> Option<Category> {
        let t = super::location::normalize(text);
        let found = match t.as_str() {
            "fruits" | "fruit" => Category::Fruits,
            "vegetables" | "vegetable" | "veggies" => Category::Vegetables,
            "juice and soft drinks" | "juices and soft drinks" | "drinks" | "beverages" => Category::JuiceAndSoftDrinks,
            "dairy products" | "dairy product" | "dairy" => Category::DairyProducts,
            "condiments" | "condiment" => Category::Condiments,
            _ => return None,
        };
        Some(found)
    }

    /// The attributes an exception rule may name for this category.
    pub fn subcategories(self) -> &'static [Subcategory] {
        match self {
            Category::Fruits => &[Subcategory::HeavyFruits],
            Category::Vegetables => &[Subcategory::HeavyVegetables],
            Category::JuiceAndSoftDrinks => &[Subcategory::Juice, Subcategory::SoftDrinks],
            Category::DairyProducts => &[Subcategory::Milk, Subcategory::Cheese],
            Category::Condiments => &[Subcategory::SweetCondiments, Subcategory::SavoryCondiments],
        }
    }
}

impl Subcategory {
    pub const ALL: [Subcategory; 8] = [
        Subcategory::HeavyFruits,
        Subcategory::Milk,
        Subcategory::Cheese,
        Subcategory::Juice,
        Subcategory::SoftDrinks,
        Subcategory::SweetCondiments,
        Subcategory::SavoryCondiments,
        Subcategory::HeavyVegetables,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Subcategory::HeavyFruits => "heavy fruits",
            Subcategory::Milk => "milk",
            Subcategory::Cheese => "cheese",
            Subcategory::Juice => "juice",
            Subcategory::SoftDrinks => "soft drinks",
            Subcategory::SweetCondiments => "sweet condiments",
            Subcategory::SavoryCondiments => "savory condiments",
            Subcategory::HeavyVegetables => "heavy vegetables",
        }
    }

    pub fn category(self) -> Category {
        Category::ALL
            .into_iter()
            .find(|c| c.subcategories().contains(&self))
            .expect("every subcategory belongs to a category")
    }

    /// Reads an attribute name, also singular forms (`heavy fruit`, `soft drink`).
    pub fn parse(text: &str) -> Option<Subcategory> {
        let t = super::location::normalize(text);
        Subcategory::ALL.into_iter().find(|s| {
            let name = s.name();
            t == name || format!("{t}s") == name || t == format!("{name}s")
        })
    }
}

impl fmt::Display for Category {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for Subcategory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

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
    objects: Vec<ObjectInfo>,
    by_name: HashMap<String, ObjectId>,
    /// The operator's own file merged over the builtin objects (`--catalog`), named in messages.
    own: Option<String>,
}

/// The columns of a catalog file, in order; its first line names them.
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
    /// The catalog shipped in `assets/objects.tsv`, parsed once: the default wherever no
    /// catalog file is given.
    pub fn builtin() -> &'static Catalog {
        static CATALOG: OnceLock<Catalog> = OnceLock::new();
        CATALOG.get_or_init(|| {
            Catalog::parse(BUILTIN_FILE, include_str!("../../assets/objects.tsv"))
                .expect("the bundled objects.tsv is valid (checked by a test)")
        })
    }

    /// Parses a catalog file on its own; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Catalog, CatalogError> {
        Catalog { objects: Vec::new(), by_name: HashMap::new(), own: None }.merge(file, text)
    }

    /// The builtin catalog with the operator's file at `path` merged over it (see [`Catalog::with_file`]).
    pub fn load(path: &std::path::Path) -> Result<Catalog, CatalogError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| CatalogError {
            file: file.clone(),
            line: 0,
            column: None,
            message: format!("cannot read: {e}"),
        })?;
        Catalog::builtin().with_file(&file, &text)
    }

    /// This catalog with the objects of a catalog file merged over it: an object whose name it
    /// already holds is replaced and keeps its id (so cases read before still mean the same
    /// objects), a new name is appended. Messages about unknown objects then name `file`.
    pub fn with_file(&self, file: &str, text: &str) -> Result<Catalog, CatalogError> {
        let mut merged = self.clone().merge(file, text)?;
        merged.own = Some(file.to_string());
        Ok(merged)
    }

    fn merge(mut self, file: &str, text: &str) -> Result<Catalog, CatalogError> {
        let mut seen: HashMap<String, usize> = HashMap::new();
        for (line, info) in rows(file, text)? {
            let err = |message: String| CatalogError { file: file.to_string(), line, column: Some(0), message };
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
        Ok(self)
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

/// The objects of a catalog file with their line numbers: the header naming [`COLUMNS`] first,
/// then one object a line, its columns separated by tabs; blank lines are skipped.
fn rows(file: &str, text: &str) -> Result<Vec<(usize, ObjectInfo)>, CatalogError> {
    let fail = |line: usize, column: Option<usize>, message: String| CatalogError {
        file: file.to_string(),
        line,
        column,
        message,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let expected = format!("the header '{}' (tab-separated)", COLUMNS.join("<TAB>"));
    match lines.next() {
        None => return Err(fail(1, None, format!("the file is empty; expected {expected}"))),
        Some((_, first)) => {
            let cols: Vec<&str> = first.split('\t').map(str::trim).collect();
            if cols.len() != COLUMNS.len() {
                return Err(fail(1, None, format!("expected {expected}, found '{first}'")));
            }
            if let Some(c) = (0..COLUMNS.len()).find(|&c| !cols[c].eq_ignore_ascii_case(COLUMNS[c])) {
                return Err(fail(1, Some(c), format!("expected '{}' in the header, found '{}'", COLUMNS[c], cols[c])));
            }
        }
    }
    let mut out = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let at = |c: usize, message: String| fail(n, Some(c), message);
        let cols: Vec<&str> = line.split('\t').map(str::trim).collect();
        if cols.len() != COLUMNS.len() {
            let hint = if cols.len() == 1 { " (columns are separated by tabs)" } else { "" };
            return Err(fail(n, None, format!("expected {} columns, found {}{hint}", COLUMNS.len(), cols.len())));
        }
        if cols[0].is_empty() {
            return Err(at(0, "the name is empty".into()));
        }
        let category = Category::parse(cols[1]).ok_or_else(|| {
            let known: Vec<&str> = Category::ALL.iter().map(|c| c.name()).collect();
            at(1, format!("unknown category '{}' (known: {})", cols[1], known.join(", ")))
        })?;
        let own: Vec<&str> = category.subcategories().iter().map(|s| s.name()).collect();
        let subcategory = match cols[2] {
            "" => None,
            s => match Subcategory::parse(s) {
                Some(sub) if sub.category() == category => Some(sub),
                _ => {
                    return Err(at(
                        2,
                        format!("'{s}' is not a subcategory of {category} ({}, or empty for none)", own.join(", ")),
                    ));
                }
            },
        };
        let size = |c: usize| {
            let value = cols[c].parse::<f64>().map_err(|_| at(c, format!("'{}' is not a number", cols[c])))?;
            if value > 0.0 && value <= 1.0 {
                Ok(value)
            } else {
                Err(at(c, format!("{value} must be above 0 and at most 1 (the fridge is 1 × 1)")))
            }
        };
        let (width, height) = (size(3)?, size(4)?);
        out.push((n, ObjectInfo { name: cols[0].to_string(), category, subcategory, width, height }));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_catalog_covers_the_shared_object_list() {
        let cat = Catalog::builtin();
        assert_eq!(cat.len(), 68);
        let milk = cat.get(cat.id("strawberry milk").unwrap());
        assert_eq!(milk.category, Category::JuiceAndSoftDrinks);
        assert_eq!(milk.subcategory, None);
        let tomato = cat.get(cat.id("tomato").unwrap());
        assert_eq!(tomato.category, Category::Vegetables);
        let melon = cat.get(cat.id("watermelon").unwrap());
        assert_eq!(melon.subcategory, Some(Subcategory::HeavyFruits));
        assert_eq!((melon.width, melon.height), (0.2, 0.25));
    }

    #[test]
    fn category_variants_parse() {
        assert_eq!(Category::parse("Dairy Product"), Some(Category::DairyProducts));
        assert_eq!(Category::parse("drinks"), Some(Category::JuiceAndSoftDrinks));
        assert_eq!(Subcategory::parse("soft drink"), Some(Subcategory::SoftDrinks));
        assert_eq!(Category::parse("meat"), None);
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
        assert_eq!(cat.get(kombucha).subcategory, Some(Subcategory::SoftDrinks));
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
            "mine.tsv: line 2, column 5 (height): 0 must be above 0 and at most 1 (the fridge is 1 × 1)"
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
