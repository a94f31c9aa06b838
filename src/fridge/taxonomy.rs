//! A food taxonomy as data: the categories a preference gives rules for, and the attributes
//! (subcategories) an exception rule may single out within one, with the words a sentence or a
//! question may use for each. Declared at the top of a catalog file (`docs/fridge-format.md`);
//! the paper's five categories are the bundled `assets/objects.tsv`.

use super::layout::{collapse, normalize};

/// Most categories a taxonomy may have: a preference keeps one rule slot for each.
pub const MAX_CATEGORIES: usize = 32;

/// One category, by its index in the taxonomy (the order the catalog declares them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Category(pub u8);

/// An attribute an exception rule can single out within its category: its index among every
/// attribute of the taxonomy (the order declared), and the category it belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Subcategory {
    pub index: u8,
    pub category: Category,
}

impl Category {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl Subcategory {
    pub fn category(self) -> Category {
        self.category
    }
}

/// A category's words: `plural` is how sentences and questions name it ("dairy products"),
/// `short` how a tight view does ("dairy"); `words` are every form a reader accepts.
#[derive(Clone, Debug, PartialEq)]
pub struct CategoryInfo {
    pub plural: String,
    pub short: String,
    words: Vec<String>,
}

/// An attribute's words: `plural` names it in sentences ("heavy fruits", "milk"); `singular`
/// is the same as `plural` for a mass noun ("milk"), which a question then asks with "does".
#[derive(Clone, Debug, PartialEq)]
pub struct AttributeInfo {
    pub plural: String,
    pub singular: String,
    pub category: Category,
}

impl AttributeInfo {
    /// Whether the attribute names a mass ("milk", "cheese"), so a question says "Does your milk".
    pub fn is_mass(&self) -> bool {
        self.plural == self.singular
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Taxonomy {
    categories: Vec<CategoryInfo>,
    attributes: Vec<AttributeInfo>,
}

/// One declaration row of a catalog file, its cells after the first (`category` or `attribute`).
pub enum Declaration<'a> {
    Category { plural: &'a str, singular: Option<&'a str>, short: Option<&'a str>, also: Vec<&'a str> },
    Attribute { plural: &'a str, singular: Option<&'a str>, of: &'a str },
}

impl Taxonomy {
    pub fn categories(&self) -> impl Iterator<Item = Category> + use<> {
        (0..self.categories.len() as u8).map(Category)
    }

    pub fn len(&self) -> usize {
        self.categories.len()
    }

    pub fn is_empty(&self) -> bool {
        self.categories.is_empty()
    }

    pub fn category(&self, c: Category) -> &CategoryInfo {
        &self.categories[c.index()]
    }

    pub fn attribute(&self, a: Subcategory) -> &AttributeInfo {
        &self.attributes[a.index as usize]
    }

    /// How sentences name the category, e.g. `dairy products`.
    pub fn name(&self, c: Category) -> &str {
        &self.category(c).plural
    }

    pub fn attribute_name(&self, a: Subcategory) -> &str {
        &self.attribute(a).plural
    }

    /// Every attribute of the taxonomy, in declared order.
    pub fn all_attributes(&self) -> impl Iterator<Item = Subcategory> + '_ {
        self.attributes.iter().enumerate().map(|(i, a)| Subcategory { index: i as u8, category: a.category })
    }

    /// The attributes an exception rule may name for `c`, in declared order.
    pub fn subcategories(&self, c: Category) -> Vec<Subcategory> {
        self.all_attributes().filter(|a| a.category == c).collect()
    }

    /// Reads a category's name or any word declared for it (`dairy product`, `drinks`).
    pub fn parse(&self, text: &str) -> Option<Category> {
        let t = normalize(text);
        self.categories().find(|&c| self.category(c).words.contains(&t))
    }

    /// Reads an attribute's name, also its singular and a plain plural (`heavy fruit`, `cheeses`).
    pub fn parse_attribute(&self, text: &str) -> Option<Subcategory> {
        let t = normalize(text);
        self.all_attributes().find(|&a| {
            let info = self.attribute(a);
            let name = normalize(&info.plural);
            t == name || t == normalize(&info.singular) || t == format!("{name}s")
        })
    }

    /// Adds or (by plural name) replaces a declaration; the message says what is wrong.
    pub fn declare(&mut self, d: Declaration<'_>) -> Result<(), String> {
        match d {
            Declaration::Category { plural, singular, short, also } => {
                let plural = collapse(plural);
                if plural.is_empty() {
                    return Err("the category's name is empty".into());
                }
                let singular = singular.map(str::to_string).unwrap_or_else(|| singular_of(&plural));
                let mut words = vec![normalize(&plural), normalize(&singular)];
                words.extend(also.iter().map(|w| normalize(w)).filter(|w| !w.is_empty()));
                words.dedup();
                let existing = self.categories.iter().position(|c| normalize(&c.plural) == normalize(&plural));
                for w in &words {
                    if let Some(other) =
                        self.categories().find(|&c| Some(c.index()) != existing && self.category(c).words.contains(w))
                    {
                        return Err(format!("'{w}' already names the category {}", self.name(other)));
                    }
                }
                let info = CategoryInfo { short: short.unwrap_or(&plural).to_string(), plural, words };
                match existing {
                    Some(i) => self.categories[i] = info,
                    None if self.categories.len() == MAX_CATEGORIES => {
                        return Err(format!("more than {MAX_CATEGORIES} categories"));
                    }
                    None => self.categories.push(info),
                }
            }
            Declaration::Attribute { plural, singular, of } => {
                let plural = collapse(plural);
                if plural.is_empty() {
                    return Err("the attribute's name is empty".into());
                }
                let category = self.parse(of).ok_or_else(|| format!("unknown category '{of}' (declare it above)"))?;
                let singular = singular.map(str::to_string).unwrap_or_else(|| singular_of(&plural));
                let info = AttributeInfo { plural, singular, category };
                match self.attributes.iter().position(|a| normalize(&a.plural) == normalize(&info.plural)) {
                    Some(i) => self.attributes[i] = info,
                    None if self.attributes.len() == u8::MAX as usize => {
                        return Err(format!("more than {} attributes", u8::MAX));
                    }
                    None => self.attributes.push(info),
                }
            }
        }
        Ok(())
    }
}

/// A plural's plain singular: `fruits` → `fruit`; a word without a final `s` stays.
fn singular_of(plural: &str) -> String {
    plural.strip_suffix('s').unwrap_or(plural).to_string()
}
