//! Colours and styles of the console, read from `themes/*.toml` (semantic keys, ANSI colour names
//! or #rrggbb; the categories' colours are a palette, one for each category in the taxonomy's
//! order, used again from the start when there are more categories than colours). `default`
//! follows the terminal's palette, `light` suits pale backgrounds, and `mono` (chosen whenever
//! NO_COLOR is set) uses no colour: every panel also carries its meaning in glyphs, numbers and
//! modifiers, so nothing is lost.

use std::str::FromStr;

use ratatui::style::{Color, Modifier, Style};
use serde::Deserialize;

use crate::fridge::Category;

/// A theme file's keys; a file may leave any out (they fall back to `themes/default.toml`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThemeFile {
    #[serde(default)]
    monochrome: bool,
    border: String,
    title: String,
    accent: String,
    text: String,
    dim: String,
    bar_high: String,
    bar_low: String,
    error: String,
    /// The categories' colours, by category index.
    categories: Vec<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Theme {
    pub name: String,
    pub monochrome: bool,
    pub border: Color,
    pub title: Color,
    pub accent: Color,
    pub text: Color,
    pub dim: Color,
    pub bar_high: Color,
    pub bar_low: Color,
    pub error: Color,
    /// The categories' colours, by category index (cycling); never empty.
    categories: Vec<Color>,
}

/// The themes built into the binary, by name.
pub const BUILTIN: [(&str, &str); 3] = [
    ("default", include_str!("../../themes/default.toml")),
    ("light", include_str!("../../themes/light.toml")),
    ("mono", include_str!("../../themes/mono.toml")),
];

impl Theme {
    /// A built-in theme by name, or a theme file by path; `NO_COLOR` forces `mono`.
    pub fn choose(name: &str, no_color: bool) -> Result<Theme, String> {
        if no_color {
            return Theme::builtin("mono");
        }
        match BUILTIN.iter().find(|(n, _)| *n == name) {
            Some(_) => Theme::builtin(name),
            None => {
                let text = std::fs::read_to_string(name).map_err(|e| {
                    format!("theme '{name}': not a built-in theme (default, light, mono) and not a readable file: {e}")
                })?;
                Theme::parse(name, &text)
            }
        }
    }

    pub fn builtin(name: &str) -> Result<Theme, String> {
        let (_, text) =
            BUILTIN.iter().find(|(n, _)| *n == name).ok_or_else(|| format!("no built-in theme '{name}'"))?;
        Theme::parse(name, text)
    }

    /// A theme from its file's text; keys it leaves out are the default theme's.
    pub fn parse(name: &str, text: &str) -> Result<Theme, String> {
        let f: ThemeFile = super::config::merged(BUILTIN[0].1, text, &format!("theme {name}"), "key")?;
        let colour =
            |key: &str, v: &str| Color::from_str(v).map_err(|_| format!("theme {name}: {key} = '{v}' is not a colour"));
        Ok(Theme {
            name: name.to_string(),
            monochrome: f.monochrome,
            border: colour("border", &f.border)?,
            title: colour("title", &f.title)?,
            accent: colour("accent", &f.accent)?,
            text: colour("text", &f.text)?,
            dim: colour("dim", &f.dim)?,
            bar_high: colour("bar_high", &f.bar_high)?,
            bar_low: colour("bar_low", &f.bar_low)?,
            error: colour("error", &f.error)?,
            categories: palette(name, &f.categories)?,
        })
    }

    /// A category's colour: the palette's, by the category's index, from the start again past
    /// its end.
    pub fn category(&self, c: Category) -> Style {
        Style::default().fg(self.categories[c.index() % self.categories.len()])
    }

    pub fn border(&self) -> Style {
        Style::default().fg(self.border)
    }

    pub fn title(&self) -> Style {
        Style::default().fg(self.title).add_modifier(Modifier::BOLD)
    }

    /// What the operator should look at: the favoured candidate, the current question.
    pub fn accent(&self) -> Style {
        Style::default().fg(self.accent).add_modifier(Modifier::BOLD)
    }

    pub fn text(&self) -> Style {
        Style::default().fg(self.text)
    }

    pub fn dim(&self) -> Style {
        let s = Style::default().fg(self.dim);
        if self.monochrome { s.add_modifier(Modifier::DIM) } else { s }
    }

    pub fn error(&self) -> Style {
        Style::default().fg(self.error).add_modifier(Modifier::BOLD)
    }

    pub fn bar(&self, high: bool) -> Style {
        Style::default().fg(if high { self.bar_high } else { self.bar_low })
    }
}

/// The `categories` key's colours; an empty list or a bad colour is named with the key.
fn palette(name: &str, colours: &[String]) -> Result<Vec<Color>, String> {
    if colours.is_empty() {
        return Err(format!("theme {name}: categories = [] needs at least one colour"));
    }
    colours
        .iter()
        .enumerate()
        .map(|(i, v)| Color::from_str(v).map_err(|_| format!("theme {name}: categories[{i}] = '{v}' is not a colour")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_theme_parses_and_no_color_means_mono() {
        for (name, _) in BUILTIN {
            Theme::builtin(name).unwrap();
        }
        assert!(Theme::choose("default", true).unwrap().monochrome);
        assert!(!Theme::choose("default", false).unwrap().monochrome);
    }

    #[test]
    fn a_bad_theme_names_the_key() {
        let text = BUILTIN[0].1.replace("border = \"darkgray\"", "border = \"plaid\"");
        assert!(Theme::parse("t", &text).unwrap_err().contains("border = 'plaid'"));
        assert!(Theme::choose("no-such-theme", false).unwrap_err().contains("no-such-theme"));
        assert!(Theme::parse("t", "sparkle = \"red\"").unwrap_err().contains("sparkle"), "unknown keys are named");
        let bad = Theme::parse("t", "categories = [\"red\", \"plaid\"]\n").unwrap_err();
        assert_eq!(bad, "theme t: categories[1] = 'plaid' is not a colour");
        assert!(Theme::parse("t", "categories = []\n").unwrap_err().contains("categories = []"));
        let wrong = Theme::parse("t", "categories = \"red\"\n").unwrap_err();
        assert!(wrong.starts_with("theme t: ") && wrong.contains("categories"), "{wrong}");
    }

    #[test]
    fn the_categories_take_the_palette_in_order_and_cycle_past_its_end() {
        use crate::fridge::Category;
        let default = Theme::builtin("default").unwrap();
        let five = [Color::LightRed, Color::Green, Color::Blue, Color::Yellow, Color::Magenta];
        assert_eq!(default.categories, five, "the bundled themes keep their five colours in order");
        assert_eq!(default.category(Category(6)).fg, Some(Color::Green));
        let two = Theme::parse("two.toml", "categories = [\"red\", \"#00ff00\"]\n").unwrap();
        let colours: Vec<_> = (0..5).map(|i| two.category(Category(i)).fg.unwrap()).collect();
        let (red, green) = (Color::Red, Color::Rgb(0, 255, 0));
        assert_eq!(colours, [red, green, red, green, red]);
    }

    #[test]
    fn a_theme_file_names_only_what_it_changes() {
        let theme = Theme::parse("mine.toml", "accent = \"magenta\"\n").unwrap();
        let default = Theme::builtin("default").unwrap();
        assert_eq!(theme.accent, Color::Magenta);
        assert_eq!((theme.border, theme.categories), (default.border, default.categories));
    }
}
