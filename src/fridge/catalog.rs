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
}

#[derive(Debug, thiserror::Error)]
#[error("objects.tsv line {line}: {message}")]
pub struct CatalogError {
    pub line: usize,
    pub message: String,
}

impl Catalog {
    /// The catalog shipped in `assets/objects.tsv`, parsed once.
    pub fn builtin() -> &'static Catalog {
        static CATALOG: OnceLock<Catalog> = OnceLock::new();
        CATALOG.get_or_init(|| {
            Catalog::parse(include_str!("../../assets/objects.tsv"))
                .expect("the bundled objects.tsv is valid (checked by a test)")
        })
    }

    /// Parses the tab-separated catalog: `name category subcategory width height`, header first.
    pub fn parse(text: &str) -> Result<Catalog, CatalogError> {
        let mut objects = Vec::new();
        let mut by_name = HashMap::new();
        for (i, line) in text.lines().enumerate().skip(1) {
            if line.trim().is_empty() {
                continue;
            }
            let err = |message: String| CatalogError { line: i + 1, message };
            let cols: Vec<&str> = line.split('\t').collect();
            if cols.len() != 5 {
                return Err(err(format!("expected 5 columns, found {}", cols.len())));
            }
            let category = Category::parse(cols[1]).ok_or_else(|| err(format!("unknown category '{}'", cols[1])))?;
            let subcategory = match cols[2].trim() {
                "" => None,
                s => Some(Subcategory::parse(s).ok_or_else(|| err(format!("unknown subcategory '{s}'")))?),
            };
            let number = |s: &str, what: &str| {
                s.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| *v > 0.0 && v.is_finite())
                    .ok_or_else(|| err(format!("{what} '{s}' is not a positive number")))
            };
            let info = ObjectInfo {
                name: cols[0].trim().to_string(),
                category,
                subcategory,
                width: number(cols[3], "width")?,
                height: number(cols[4], "height")?,
            };
            let id = ObjectId(objects.len() as u16);
            if by_name.insert(info.name.clone(), id).is_some() {
                return Err(err(format!("object '{}' listed twice", info.name)));
            }
            objects.push(info);
        }
        Ok(Catalog { objects, by_name })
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

    #[test]
    fn bad_catalog_lines_name_the_line() {
        let err = Catalog::parse("h\napple\tfruits\t\t0.1\n").unwrap_err();
        assert_eq!(err.line, 2);
        let err = Catalog::parse("h\napple\tmeat\t\t0.1\t0.1\n").unwrap_err();
        assert!(err.to_string().contains("unknown category 'meat'"), "{err}");
    }
}
